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
      <origin xyz="0 0 -0.61875" rpy="0 0 0" />
      <mass value="1.125" />
      <inertia ixx="0.143569336" iyy="0.143569336" izz="0.000143569336" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.61875" rpy="0 0 0" />
      <geometry>
        <cylinder length="1.2375" radius="0.01" />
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
      <origin xyz="0 0 -0.48125" rpy="0 0 0" />
      <mass value="0.875" />
      <inertia ixx="0.0675504557" iyy="0.0675504557" izz="6.75504557e-05" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.48125" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.9625" radius="0.01" />
      </geometry>
      <material name="rgba_050_050_055_100">
        <color rgba="0.5 0.5 0.55 1" />
      </material>
    </visual>
  </link>
  <joint name="chain_2" type="continuous">
    <parent link="rope_1" />
    <child link="rope_2" />
    <origin xyz="0 0 -1.2375" rpy="0 0 0" />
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
    <origin xyz="0 0 -0.9625" rpy="0 0 0" />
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
      <mass value="38.0686518" />
      <inertia ixx="1.61330906" iyy="1.61330906" izz="0.0193597088" ixy="0" ixz="0" iyz="0" />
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
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 -0.183383234" rpy="0 0 0" />
      <mass value="4.45822994" />
      <inertia ixx="0.0499758814" iyy="0.0499758814" izz="0.000599710576" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.183383234" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.366766467" radius="0.04" />
      </geometry>
      <material name="rgba_090_075_060_100">
        <color rgba="0.9 0.75 0.6 1" />
      </material>
    </visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="trunk" />
    <child link="upper_arm" />
    <origin xyz="0 0 0.5705" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="-1.04719755" upper="3.14159265" effort="100" velocity="10000" />
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.157185629" rpy="0 0 0" />
      <mass value="3.32919768" />
      <inertia ixx="0.0274185196" iyy="0.0274185196" izz="0.000329022235" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.157185629" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.314371257" radius="0.04" />
      </geometry>
      <material name="rgba_090_075_060_100">
        <color rgba="0.9 0.75 0.6 1" />
      </material>
    </visual>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm" />
    <child link="forearm" />
    <origin xyz="0 0 -0.366766467" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="0" upper="2.61799388" effort="100" velocity="10000" />
  </joint>
</robot>
