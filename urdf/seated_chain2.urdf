<?xml version="1.0"?>
<robot name="swingbullet_seated">
  <link name="pivot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0" />
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0" />
      <geometry>
        <box size="0.3 0.6 0.05" />
      </geometry>
      <material name="rgba_030_030_030_100">
        <color rgba="0.3 0.3 0.3 1" />
      </material>
    </visual>
  </link>
  <link name="rope_1">
    <inertial>
      <origin xyz="0 0 -0.55" rpy="0 0 0" />
      <mass value="1" />
      <inertia ixx="0.100833333" iyy="0.100833333" izz="0.000100833333" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.55" rpy="0 0 0" />
      <geometry>
        <cylinder length="1.1" radius="0.01" />
      </geometry>
      <material name="rgba_050_050_055_100">
        <color rgba="0.5 0.5 0.55 1" />
      </material>
    </visual>
  </link>
  <joint name="pivot" type="continuous">
    <parent link="pivot" />
    <child link="rope_1" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit effort="0" velocity="10000" />
  </joint>
  <link name="rope_2">
    <inertial>
      <origin xyz="0 0 -0.55" rpy="0 0 0" />
      <mass value="1" />
      <inertia ixx="0.100833333" iyy="0.100833333" izz="0.000100833333" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.55" rpy="0 0 0" />
      <geometry>
        <cylinder length="1.1" radius="0.01" />
      </geometry>
      <material name="rgba_050_050_055_100">
        <color rgba="0.5 0.5 0.55 1" />
      </material>
    </visual>
  </link>
  <joint name="chain_2" type="continuous">
    <parent link="rope_1" />
    <child link="rope_2" />
    <origin xyz="0 0 -1.1" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit effort="0" velocity="10000" />
  </joint>
  <link name="seat">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0" />
      <mass value="2" />
      <inertia ixx="0.00693333333" iyy="0.0340166667" izz="0.0404166667" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0" />
      <geometry>
        <box size="0.45 0.2 0.04" />
      </geometry>
      <material name="rgba_055_035_020_100">
        <color rgba="0.55 0.35 0.2 1" />
      </material>
    </visual>
  </link>
  <joint name="seat_fix" type="fixed">
    <parent link="rope_2" />
    <child link="seat" />
    <origin xyz="0 0 -1.1" rpy="0 0 0" />
  </joint>
  <link name="thigh">
    <inertial>
      <origin xyz="0.203 0 0" rpy="0 0 0" />
      <mass value="15.1985112" />
      <inertia ixx="0.00250526179" iyy="0.208771816" izz="0.208771816" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0.203 0 0" rpy="0 1.57079633 0" />
      <geometry>
        <cylinder length="0.406" radius="0.04" />
      </geometry>
      <material name="rgba_020_045_070_100">
        <color rgba="0.2 0.45 0.7 1" />
      </material>
    </visual>
  </link>
  <joint name="seat_thigh" type="fixed">
    <parent link="seat" />
    <child link="thigh" />
    <origin xyz="-0.12 0 0.05" rpy="0 0 0" />
  </joint>
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.3565625" rpy="0 0 0" />
      <mass value="45.8560794" />
      <inertia ixx="1.94333198" iyy="1.94333198" izz="0.0233199838" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.3565625" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.713125" radius="0.04" />
      </geometry>
      <material name="rgba_080_030_030_100">
        <color rgba="0.8 0.3 0.3 1" />
      </material>
    </visual>
  </link>
  <joint name="hip" type="revolute">
    <parent link="thigh" />
    <child link="trunk" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="-1.22173048" upper="0.523598776" effort="300" velocity="10000" />
  </joint>
  <link name="shank">
    <inertial>
      <origin xyz="0.216125 0 0" rpy="0 0 0" />
      <mass value="8.94540943" />
      <inertia ixx="0.00167136086" iyy="0.139280071" izz="0.139280071" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0.216125 0 0" rpy="0 1.57079633 0" />
      <geometry>
        <cylinder length="0.43225" radius="0.04" />
      </geometry>
      <material name="rgba_020_045_070_100">
        <color rgba="0.2 0.45 0.7 1" />
      </material>
    </visual>
  </link>
  <joint name="knee" type="revolute">
    <parent link="thigh" />
    <child link="shank" />
    <origin xyz="0.406 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="0" upper="2.26892803" effort="150" velocity="10000" />
  </joint>
</robot>
