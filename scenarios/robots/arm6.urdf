<?xml version="1.0"?>
<!-- A 6-joint arm made by hand for the example scenario scenarios/file_arm.yaml: no real robot.
     Shoulder (joints 1-2), elbow (3), wrist roll-pitch-roll (4-6); the links are solid
     cylinders along their z axis (upright at zero angles), the flange 5 cm past joint 6.
     Drawn (spacehil render) by COLLADA meshes in arm6_meshes/, written in millimetres: one
     12-sided prism scaled to each link's radius and length by <mesh scale>, and the base's
     column and foot plate. -->
<robot name="arm6">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0125" ixy="0" ixz="0" iyy="0.0125" iyz="0" izz="0.018"/>
    </inertial>
    <visual>
      <geometry><mesh filename="arm6_meshes/base.dae" scale="1 1 1"/></geometry>
      <material name="base_link_colour"><color rgba="0.3 0.3 0.35 1"/></material>
    </visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="2.0" effort="150"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.008325" ixy="0" ixz="0" iyy="0.008325" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <geometry><mesh filename="arm6_meshes/link.dae" scale="0.6 0.6 0.15"/></geometry>
      <material name="link_1_colour"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="2.0" effort="150"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.055833" ixy="0" ixz="0" iyy="0.055833" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <geometry><mesh filename="arm6_meshes/link.dae" scale="0.5 0.5 0.4"/></geometry>
      <material name="link_2_colour"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.617994" upper="2.617994" velocity="2.5" effort="80"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.026521" ixy="0" ixz="0" iyy="0.026521" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <geometry><mesh filename="arm6_meshes/link.dae" scale="0.4 0.4 0.35"/></geometry>
      <material name="link_3_colour"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="3.0" effort="30"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00148" ixy="0" ixz="0" iyy="0.00148" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <geometry><mesh filename="arm6_meshes/link.dae" scale="0.4 0.4 0.1"/></geometry>
      <material name="link_4_colour"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="3.0" effort="30"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00084" ixy="0" ixz="0" iyy="0.00084" iyz="0" izz="0.0006125"/>
    </inertial>
    <visual>
      <geometry><mesh filename="arm6_meshes/link.dae" scale="0.35 0.35 0.08"/></geometry>
      <material name="link_5_colour"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.054326" upper="3.054326" velocity="3.5" effort="10"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00013" ixy="0" ixz="0" iyy="0.00013" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <geometry><mesh filename="arm6_meshes/link.dae" scale="0.4 0.4 0.02"/></geometry>
      <material name="link_6_colour"><color rgba="0.3 0.3 0.35 1"/></material>
    </visual>
  </link>
  <joint name="flange" type="fixed">
    <parent link="link_6"/>
    <child link="link_ee"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="link_ee"/>
</robot>
