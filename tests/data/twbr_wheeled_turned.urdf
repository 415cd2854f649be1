<?xml version="1.0"?>
<!--
  tests/data/twbr_wheeled.urdf turned by -90 degrees about z in every frame: the same robot,
  its axle along the root link's x (the left wheel at +x) instead of y, the chassis' and
  the trunk's inertias and boxes turned with it. Its import with the balancing base must turn
  the root link by +90 degrees onto the heading frame and give the same dynamics
  (derive/tests/test_urdf_import.py).
-->
<robot name="hominid_1_turned">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.1416666666666667" ixy="0" ixz="0" iyy="0.2666666666666667" iyz="0" izz="0.1416666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2"/>
      <geometry><box size="0.4 0.1 0.4"/></geometry>
    </visual>
  </link>

  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.060416666666666674" ixy="0" ixz="0" iyy="0.1854166666666667" iyz="0" izz="0.1416666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125"/>
      <geometry><box size="0.4 0.1 0.25"/></geometry>
    </visual>
  </link>

  <joint name="waist" type="revolute">
    <parent link="base_link"/>
    <child link="trunk"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0" upper="1.0" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="wheel_left">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.016875" ixy="0" ixz="0" iyy="0.0084375" iyz="0" izz="0.0084375"/>
    </inertial>
    <collision>
      <origin rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.15" length="0.03"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="20" velocity="40"/>
  </joint>

  <link name="wheel_right">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.0084375" ixy="0" ixz="0" iyy="0.0084375" iyz="0" izz="0.016875"/>
    </inertial>
    <collision>
      <geometry><cylinder radius="0.15" length="0.03"/></geometry>
    </collision>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right"/>
    <origin xyz="-0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="40"/>
  </joint>
</robot>
