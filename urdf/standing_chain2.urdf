<?xml version="1.0"?>
<robot name="swingbullet_standing">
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
      <origin xyz="0 0 -0.15" rpy="0 0 0" />
      <mass value="0.272727273" />
      <inertia ixx="0.00204545455" iyy="0.00204545455" izz="2.04545455e-06" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.3" radius="0.01" />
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
      <origin xyz="0 0 -0.95" rpy="0 0 0" />
      <mass value="1.72727273" />
      <inertia ixx="0.519621212" iyy="0.519621212" izz="0.000519621212" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.95" rpy="0 0 0" />
      <geometry>
        <cylinder length="1.9" radius="0.01" />
      </geometry>
      <material name="rgba_050_050_055_100">
        <color rgba="0.5 0.5 0.55 1" />
      </material>
    </visual>
  </link>
  <joint name="chain_2" type="continuous">
    <parent link="rope_1" />
    <child link="rope_2" />
    <origin xyz="0 0 -0.3" rpy="0 0 0" />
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
    <origin xyz="0 0 -1.9" rpy="0 0 0" />
  </joint>
  <link name="shank">
    <inertial>
      <origin xyz="0 0 0.230538922" rpy="0 0 0" />
      <mass value="8.99031259" />
      <inertia ixx="0.159272961" iyy="0.159272961" izz="0.00191127553" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.230538922" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.461077844" radius="0.04" />
      </geometry>
      <material name="rgba_020_045_070_100">
        <color rgba="0.2 0.45 0.7 1" />
      </material>
    </visual>
  </link>
  <joint name="ankle" type="revolute">
    <parent link="seat" />
    <child link="shank" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="-0.34906585" upper="0.785398163" effort="300" velocity="10000" />
  </joint>
  <link name="thigh">
    <inertial>
      <origin xyz="0 0 0.251497006" rpy="0 0 0" />
      <mass value="15.5617697" />
      <inertia ixx="0.328097837" iyy="0.328097837" izz="0.00393717405" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.251497006" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.502994012" radius="0.04" />
      </geometry>
      <material name="rgba_020_045_070_100">
        <color rgba="0.2 0.45 0.7 1" />
      </material>
    </visual>
  </link>
  <joint name="knee" type="revolute">
    <parent link="shank" />
    <child link="thigh" />
    <origin xyz="0 0 0.461077844" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="-0.261799388" upper="2.26892803" effort="600" velocity="10000" />
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.340568862" rpy="0 0 0" />
      <mass value="32.1721762" />
      <inertia ixx="1.24385301" iyy="1.24385301" izz="0.0149262361" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.340568862" rpy="0 0 0" />
      <geometry>
        <cylinder length="0.681137725" radius="0.04" />
      </geometry>
      <material name="rgba_080_030_030_100">
        <color rgba="0.8 0.3 0.3 1" />
      </material>
    </visual>
  </link>
  <joint name="hip" type="revolute">
    <parent link="thigh" />
    <child link="torso" />
    <origin xyz="0 0 0.502994012" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="-0.523598776" upper="2.0943951" effort="600" velocity="10000" />
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="5.75352042" />
      <inertia ixx="0.00631795916" iyy="0.00631795916" izz="0.00631795916" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.0523952096" />
      </geometry>
      <material name="rgba_090_075_060_100">
        <color rgba="0.9 0.75 0.6 1" />
      </material>
    </visual>
  </link>
  <joint name="neck" type="fixed">
    <parent link="torso" />
    <child link="head" />
    <origin xyz="0 0 0.733532934" rpy="0 0 0" />
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 -0.183383234" rpy="0 0 0" />
      <mass value="4.30640168" />
      <inertia ixx="0.0482739164" iyy="0.0482739164" izz="0.000579286996" ixy="0" ixz="0" iyz="0" />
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
    <parent link="torso" />
    <child link="upper_arm" />
    <origin xyz="0 0 0.681137725" rpy="0 0 0" />
    <axis xyz="0 -1 0" />
    <dynamics damping="0" friction="0" />
    <limit lower="-1.04719755" upper="3.14159265" effort="150" velocity="10000" />
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.157185629" rpy="0 0 0" />
      <mass value="3.21581943" />
      <inertia ixx="0.026484762" iyy="0.026484762" izz="0.000317817144" ixy="0" ixz="0" iyz="0" />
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
    <limit lower="0" upper="2.61799388" effort="150" velocity="10000" />
  </joint>
</robot>
