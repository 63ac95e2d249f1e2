<?xml version="1.0"?>
<!-- A large spacecraft with a long arm, for spacehil (SPART convention: the root link is the
     spacecraft). A 5000 kg bus (4 x 4 x 6 m) carries an 8-joint arm of about 9 m reach: a
     shoulder (roll, yaw, pitch), a 4 m boom, an elbow (pitch), a second boom that telescopes
     by a prismatic joint (0 to 1.5 m), and a wrist (pitch, yaw, roll). Invented for tests and
     examples; released with spacehil under its licence. -->
<robot name="large_spacecraft">
  <link name="bus">
    <inertial>
      <origin xyz="0.05 0.0 -0.1"/>
      <mass value="5000"/>
      <inertia ixx="21666.7" ixy="0" ixz="0" iyy="21666.7" iyz="0" izz="13333.3"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><box size="4 4 6"/></geometry>
    </visual>
  </link>
  <link name="shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="40"/>
      <inertia ixx="0.7" ixy="0" ixz="0" iyy="0.7" iyz="0" izz="0.8"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15"/>
      <geometry><cylinder radius="0.2" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="shoulder_roll" type="revolute">
    <parent link="bus"/>
    <child link="shoulder_roll_link"/>
    <origin xyz="0 0 3.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="0.1" effort="1000"/>
  </joint>
  <link name="shoulder_yaw_link">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="40"/>
      <inertia ixx="0.7" ixy="0" ixz="0" iyy="0.7" iyz="0" izz="0.8"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15"/>
      <geometry><cylinder radius="0.2" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="shoulder_roll_link"/>
    <child link="shoulder_yaw_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.05" upper="3.05" velocity="0.1" effort="1000"/>
  </joint>
  <link name="boom_1">
    <inertial>
      <origin xyz="0 0 2.0"/>
      <mass value="120"/>
      <inertia ixx="160.972" ixy="0" ixz="0" iyy="160.972" iyz="0" izz="1.944"/>
    </inertial>
    <visual>
      <origin xyz="0 0 2.0"/>
      <geometry><cylinder radius="0.18" length="4.0"/></geometry>
    </visual>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_yaw_link"/>
    <child link="boom_1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="0.1" effort="1000"/>
  </joint>
  <link name="boom_2">
    <inertial>
      <origin xyz="0 0 1.5"/>
      <mass value="80"/>
      <inertia ixx="60.45" ixy="0" ixz="0" iyy="60.45" iyz="0" izz="0.9"/>
    </inertial>
    <visual>
      <origin xyz="0 0 1.5"/>
      <geometry><cylinder radius="0.15" length="3.0"/></geometry>
    </visual>
  </link>
  <joint name="elbow_pitch" type="revolute">
    <parent link="boom_1"/>
    <child link="boom_2"/>
    <origin xyz="0 0 4.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="2.8" velocity="0.15" effort="800"/>
  </joint>
  <link name="boom_2_extension">
    <inertial>
      <origin xyz="0 0 1.0"/>
      <mass value="30"/>
      <inertia ixx="10.108" ixy="0" ixz="0" iyy="10.108" iyz="0" izz="0.216"/>
    </inertial>
    <visual>
      <origin xyz="0 0 1.0"/>
      <geometry><cylinder radius="0.12" length="2.0"/></geometry>
    </visual>
  </link>
  <joint name="telescope" type="prismatic">
    <parent link="boom_2"/>
    <child link="boom_2_extension"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.5" velocity="0.05" effort="2000"/>
  </joint>
  <link name="wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="20"/>
      <inertia ixx="0.222" ixy="0" ixz="0" iyy="0.222" iyz="0" izz="0.144"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15"/>
      <geometry><cylinder radius="0.12" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="wrist_pitch" type="revolute">
    <parent link="boom_2_extension"/>
    <child link="wrist_pitch_link"/>
    <origin xyz="0 0 2.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="0.2" effort="300"/>
  </joint>
  <link name="wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="20"/>
      <inertia ixx="0.222" ixy="0" ixz="0" iyy="0.222" iyz="0" izz="0.144"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15"/>
      <geometry><cylinder radius="0.12" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="wrist_yaw" type="revolute">
    <parent link="wrist_pitch_link"/>
    <child link="wrist_yaw_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.6" upper="2.6" velocity="0.2" effort="300"/>
  </joint>
  <link name="wrist_roll_link">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="25"/>
      <inertia ixx="0.473958" ixy="0" ixz="0" iyy="0.473958" iyz="0" izz="0.28125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.15" length="0.4"/></geometry>
    </visual>
  </link>
  <joint name="wrist_roll" type="revolute">
    <parent link="wrist_yaw_link"/>
    <child link="wrist_roll_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="0.2" effort="300"/>
  </joint>
  <link name="end_effector"/>
  <joint name="end_effector_mount" type="fixed">
    <parent link="wrist_roll_link"/>
    <child link="end_effector"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
  </joint>
</robot>
