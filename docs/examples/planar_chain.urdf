<?xml version="1.0"?>
<!-- A planar chain of four rods hanging from a fixed base: joints about y, each angle
     relative to the link above; the worked example of docs/models.md (twbr import-urdf). -->
<robot name="planar_chain">
  <link name="base"/>
  <joint name="joint_1" type="revolute">
    <parent link="base"/>
    <child link="rod_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="20" velocity="10"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <link name="rod_1">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.02548" ixy="0" ixz="0" iyy="0.02548" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.5"/></geometry>
    </visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="rod_1"/>
    <child link="rod_2"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="16" velocity="10"/>
    <dynamics damping="0.2" friction="0.0"/>
  </joint>
  <link name="rod_2">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0137333" ixy="0" ixz="0" iyy="0.0137333" iyz="0" izz="0.0008"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </visual>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="rod_2"/>
    <child link="rod_3"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="12" velocity="10"/>
    <dynamics damping="0.3" friction="0.0"/>
  </joint>
  <link name="rod_3">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0109867" ixy="0" ixz="0" iyy="0.0109867" iyz="0" izz="0.00064"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.4"/></geometry>
    </visual>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="rod_3"/>
    <child link="rod_4"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="8" velocity="10"/>
    <dynamics damping="0.4" friction="0.0"/>
  </joint>
  <link name="rod_4">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00395" ixy="0" ixz="0" iyy="0.00395" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="rod_4"/>
    <child link="tip"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="tip">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.03"/></geometry>
    </visual>
  </link>
</robot>
