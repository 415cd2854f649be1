<?xml version="1.0"?>
<!--
  Hominid 1, the flexible two-wheeled balancing robot of the paper (Table 1), described by
  hand the URDF way: not written by any twbr code.

  base_link is body1, the chassis: its origin on the wheel axle midway between the wheels
  (the paper's P0), z up along the chassis. The trunk (body2) hangs from it by the waist
  joint at H_b1 = 0.4 m above the axle; the waist's spring (k) cannot be said in URDF, its
  damping c = 1 N*m*s/rad can. The wheels are continuous joints on the axle at +-L_b1/2 =
  0.2 m (the left wheel at +y); the left one the plain way (axis along y, its cylinder turned
  onto y), the right one the ROS way (the joint frame turned so that its z is the axle).

  Inertias as in derive/models/flexible_twbr.py: solid cuboids 0.1 m deep, L_b1 wide, H tall
  (J = m (a^2 + b^2) / 12), the wheels solid discs of radius R_w = 0.15 m.

  tests/data/twbr_wheeled.py is its import with the balancing base, the wheels as rolling
  discs and the wheel joints actuated (the command is in docs/models.md).
-->
<robot name="hominid_1">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.2666666666666667" ixy="0" ixz="0" iyy="0.1416666666666667" iyz="0" izz="0.1416666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2"/>
      <geometry><box size="0.1 0.4 0.4"/></geometry>
    </visual>
  </link>

  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.1854166666666667" ixy="0" ixz="0" iyy="0.060416666666666674" iyz="0" izz="0.1416666666666667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125"/>
      <geometry><box size="0.1 0.4 0.25"/></geometry>
    </visual>
  </link>

  <joint name="waist" type="revolute">
    <parent link="base_link"/>
    <child link="trunk"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="0" velocity="10"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>

  <link name="wheel_left">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.0084375" ixy="0" ixz="0" iyy="0.016875" iyz="0" izz="0.0084375"/>
    </inertial>
    <visual>
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.03"/></geometry>
    </visual>
    <collision>
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.03"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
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
    <origin xyz="0 -0.2 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="40"/>
  </joint>
</robot>
