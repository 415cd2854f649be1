<?xml version="1.0"?>
<!--
  A free body with one arm, for the moving bases of twbr import-urdf (planar, floating)
  against Pinocchio: the root link has mass, an offset centroid and a non-principal inertia
  turned by its inertial rpy; the arm hangs from a joint about x whose origin is turned.
-->
<robot name="free_pair">
  <link name="base_link">
    <inertial>
      <origin xyz="0.05 -0.02 0.03" rpy="0.2 0 0.1"/>
      <mass value="3.0"/>
      <inertia ixx="0.04" ixy="0.002" ixz="-0.001" iyy="0.05" iyz="0.003" izz="0.06"/>
    </inertial>
    <visual>
      <geometry><box size="0.3 0.2 0.1"/></geometry>
    </visual>
  </link>

  <link name="arm">
    <inertial>
      <origin xyz="0 0 -0.2"/>
      <mass value="1.0"/>
      <inertia ixx="0.014" ixy="0" ixz="0" iyy="0.014" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="arm"/>
    <origin xyz="0.1 0.05 -0.05" rpy="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="10"/>
    <dynamics damping="0.2"/>
  </joint>
</robot>
