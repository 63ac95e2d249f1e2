<?xml version="1.0"?>
<!-- Two-arm servicer for spacehil (SPART convention: the root link is the spacecraft).
     A 600 kg bus (1.6 x 1.4 x 1.2 m) with two 7-joint arms of S-R-S kinematics like the
     LBR iiwa (axes z y z -y z y z, straight at zero angles; 0.36 + 0.42 + 0.40 + 0.126 m), a tool on each flange
     (fixed joint: merged into the last link), a one-axis solar array drive, a two-axis
     antenna pointing mechanism and a camera fixed on the bus. Invented for tests and
     examples; released with spacehil under its licence. -->
<robot name="two_arm_servicer">
  <link name="bus">
    <inertial>
      <origin xyz="0.02 -0.01 0.0" rpy="0 0 0"/>
      <mass value="600"/>
      <inertia ixx="170" ixy="0" ixz="0" iyy="200" iyz="0" izz="226"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><box size="1.6 1.4 1.2"/></geometry>
    </visual>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00291667" ixy="0" ixz="0" iyy="0.00291667" iyz="0" izz="0.0025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </visual>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="bus"/>
    <child link="camera"/>
    <origin xyz="0.8 0.0 0.5" rpy="0 0 0"/>
  </joint>
  <link name="left_base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0166667" ixy="0" ixz="0" iyy="0.0166667" iyz="0" izz="0.025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.1" length="0.1"/></geometry>
    </visual>
  </link>
  <joint name="left_mount" type="fixed">
    <parent link="bus"/>
    <child link="left_base"/>
    <origin xyz="0.8 0.45 -0.2" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="left_link_1">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0169333" ixy="0" ixz="0" iyy="0.0169333" iyz="0" izz="0.0072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="left_A1" type="revolute">
    <parent link="left_base"/>
    <child link="left_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.48" effort="320"/>
  </joint>
  <link name="left_link_2">
    <inertial>
      <origin xyz="0 -0.03 0.06" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0169333" ixy="0" ixz="0" iyy="0.0169333" iyz="0" izz="0.0072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="left_A2" type="revolute">
    <parent link="left_link_1"/>
    <child link="left_link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.48" effort="320"/>
  </joint>
  <link name="left_link_3">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0127" ixy="0" ixz="0" iyy="0.0127" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="left_A3" type="revolute">
    <parent link="left_link_2"/>
    <child link="left_link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.75" effort="176"/>
  </joint>
  <link name="left_link_4">
    <inertial>
      <origin xyz="0 -0.03 0.06" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.01143" iyz="0" izz="0.00486"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="left_A4" type="revolute">
    <parent link="left_link_3"/>
    <child link="left_link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.31" effort="176"/>
  </joint>
  <link name="left_link_5">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.00719667" ixy="0" ixz="0" iyy="0.00719667" iyz="0" izz="0.00306"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="left_A5" type="revolute">
    <parent link="left_link_4"/>
    <child link="left_link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.27" effort="110"/>
  </joint>
  <link name="left_link_6">
    <inertial>
      <origin xyz="0 -0.03 0.06" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00762" ixy="0" ixz="0" iyy="0.00762" iyz="0" izz="0.00324"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="left_A6" type="revolute">
    <parent link="left_link_5"/>
    <child link="left_link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.36" effort="40"/>
  </joint>
  <link name="left_link_7">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00127" ixy="0" ixz="0" iyy="0.00127" iyz="0" izz="0.00054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="left_A7" type="revolute">
    <parent link="left_link_6"/>
    <child link="left_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" velocity="2.36" effort="40"/>
  </joint>
  <link name="left_tool">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00192" ixy="0" ixz="0" iyy="0.00192" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06"/>
      <geometry><cylinder radius="0.04" length="0.12"/></geometry>
    </visual>
  </link>
  <joint name="left_flange" type="fixed">
    <parent link="left_link_7"/>
    <child link="left_tool"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="left_tcp">
  </link>
  <joint name="left_tcp_joint" type="fixed">
    <parent link="left_tool"/>
    <child link="left_tcp"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="right_base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0166667" ixy="0" ixz="0" iyy="0.0166667" iyz="0" izz="0.025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.1" length="0.1"/></geometry>
    </visual>
  </link>
  <joint name="right_mount" type="fixed">
    <parent link="bus"/>
    <child link="right_base"/>
    <origin xyz="0.8 -0.45 -0.2" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="right_link_1">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0169333" ixy="0" ixz="0" iyy="0.0169333" iyz="0" izz="0.0072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="right_A1" type="revolute">
    <parent link="right_base"/>
    <child link="right_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.48" effort="320"/>
  </joint>
  <link name="right_link_2">
    <inertial>
      <origin xyz="0 -0.03 0.06" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0169333" ixy="0" ixz="0" iyy="0.0169333" iyz="0" izz="0.0072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="right_A2" type="revolute">
    <parent link="right_link_1"/>
    <child link="right_link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.48" effort="320"/>
  </joint>
  <link name="right_link_3">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0127" ixy="0" ixz="0" iyy="0.0127" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="right_A3" type="revolute">
    <parent link="right_link_2"/>
    <child link="right_link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.75" effort="176"/>
  </joint>
  <link name="right_link_4">
    <inertial>
      <origin xyz="0 -0.03 0.06" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.01143" ixy="0" ixz="0" iyy="0.01143" iyz="0" izz="0.00486"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="right_A4" type="revolute">
    <parent link="right_link_3"/>
    <child link="right_link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.31" effort="176"/>
  </joint>
  <link name="right_link_5">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.00719667" ixy="0" ixz="0" iyy="0.00719667" iyz="0" izz="0.00306"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="right_A5" type="revolute">
    <parent link="right_link_4"/>
    <child link="right_link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.27" effort="110"/>
  </joint>
  <link name="right_link_6">
    <inertial>
      <origin xyz="0 -0.03 0.06" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00762" ixy="0" ixz="0" iyy="0.00762" iyz="0" izz="0.00324"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="right_A6" type="revolute">
    <parent link="right_link_5"/>
    <child link="right_link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.36" effort="40"/>
  </joint>
  <link name="right_link_7">
    <inertial>
      <origin xyz="0 0.0 0.06" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00127" ixy="0" ixz="0" iyy="0.00127" iyz="0" izz="0.00054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </visual>
  </link>
  <joint name="right_A7" type="revolute">
    <parent link="right_link_6"/>
    <child link="right_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" velocity="2.36" effort="40"/>
  </joint>
  <link name="right_tool">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00192" ixy="0" ixz="0" iyy="0.00192" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06"/>
      <geometry><cylinder radius="0.04" length="0.12"/></geometry>
    </visual>
  </link>
  <joint name="right_flange" type="fixed">
    <parent link="right_link_7"/>
    <child link="right_tool"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="right_tcp">
  </link>
  <joint name="right_tcp_joint" type="fixed">
    <parent link="right_tool"/>
    <child link="right_tcp"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="solar_array">
    <inertial>
      <origin xyz="0 -1.6 0" rpy="0 0 0"/>
      <mass value="25.0"/>
      <inertia ixx="18.7519" ixy="0" ixz="0" iyy="3.00187" iyz="0" izz="21.75"/>
    </inertial>
    <visual>
      <origin xyz="0 -1.6 0"/>
      <geometry><box size="1.2 3.0 0.03"/></geometry>
    </visual>
  </link>
  <joint name="sada" type="continuous">
    <parent link="bus"/>
    <child link="solar_array"/>
    <origin xyz="0 -0.7 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="antenna_yoke">
    <inertial>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.008275" ixy="0" ixz="0" iyy="0.008275" iyz="0" izz="0.00375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.08"/>
      <geometry><cylinder radius="0.05" length="0.16"/></geometry>
    </visual>
  </link>
  <joint name="antenna_azimuth" type="revolute">
    <parent link="bus"/>
    <child link="antenna_yoke"/>
    <origin xyz="-0.5 0.3 0.6" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" velocity="0.5" effort="20"/>
  </joint>
  <link name="antenna_dish">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.24125" ixy="0" ixz="0" iyy="0.24125" iyz="0" izz="0.48"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1"/>
      <geometry><cylinder radius="0.4" length="0.05"/></geometry>
    </visual>
  </link>
  <joint name="antenna_elevation" type="revolute">
    <parent link="antenna_yoke"/>
    <child link="antenna_dish"/>
    <origin xyz="0 0 0.16" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" velocity="0.5" effort="20"/>
  </joint>
</robot>
