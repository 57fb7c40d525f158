<?xml version="1.0"?>
<robot name="swingbullet_pendulum">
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
  <link name="rope">
    <inertial>
      <origin xyz="0 0 -1.25" rpy="0 0 0" />
      <mass value="0.01" />
      <inertia ixx="0.00520833333" iyy="0.00520833333" izz="1e-09" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -1.25" rpy="0 0 0" />
      <geometry>
        <cylinder length="2.5" radius="0.01" />
      </geometry>
      <material name="rgba_050_050_055_100">
        <color rgba="0.5 0.5 0.55 1" />
      </material>
    </visual>
  </link>
  <joint name="pivot" type="continuous">
    <parent link="pivot" />
    <child link="rope" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit effort="0" velocity="10000" />
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="70" />
      <inertia ixx="1e-06" iyy="1e-06" izz="1e-06" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.15" />
      </geometry>
      <material name="rgba_085_030_025_100">
        <color rgba="0.85 0.3 0.25 1" />
      </material>
    </visual>
  </link>
  <joint name="length" type="prismatic">
    <parent link="rope" />
    <child link="bob" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 -1" />
    <dynamics damping="0" friction="0" />
    <limit lower="2.5" upper="3.5" effort="5000" velocity="10000" />
  </joint>
  <link name="flywheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="10" />
      <inertia ixx="0.1" iyy="0.2" izz="0.1" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.57079633 0 0" />
      <geometry>
        <cylinder length="0.03" radius="0.2" />
      </geometry>
      <material name="rgba_020_040_080_100">
        <color rgba="0.2 0.4 0.8 1" />
      </material>
    </visual>
  </link>
  <joint name="flywheel" type="continuous">
    <parent link="bob" />
    <child link="flywheel" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit effort="50" velocity="10000" />
  </joint>
</robot>
