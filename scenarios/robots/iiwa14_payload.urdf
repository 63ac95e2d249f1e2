<?xml version="1.0"?>
<!--
  The iiwa 14 of the paper (Table 1 kinematics, Stuerz 2017 dynamics) with masses, CoMs and
  inertias changed by up to 20 % and a 1.5 kg payload on the flange: the virtual test-bed's
  'true' arm of the identification example (scenarios/identification_example.sh) and of
  tests/identification (true_arm(seed 5)). Not a real robot.
-->
<robot name="iiwa14_payload">
  <link name="base_link"/>
  <joint name="A1" type="revolute">
    <parent link="base_link"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.4835298641951802" effort="320"/>
  </joint>
  <link name="iiwa_link_1">
    <inertial>
      <origin xyz="0.0035272874173119906 -0.010828457722085594 0.31014978443230712" rpy="0 -0 0"/>
      <mass value="4.2534877977954952"/>
      <inertia ixx="0.0059312116379978417" ixy="0" ixz="0" iyy="0.00592285017043938" iyz="8.3614675584617454e-06" izz="0.0023692264580931384"/>
    </inertial>
  </link>
  <joint name="A2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.35999999999999999" rpy="1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.4835298641951802" effort="320"/>
  </joint>
  <link name="iiwa_link_2">
    <inertial>
      <origin xyz="0.0040889921813364299 0.1742011664322736 -0.018356975185755641" rpy="0 -0 0"/>
      <mass value="3.7757223488289382"/>
      <inertia ixx="0.0021719646842199188" ixy="0" ixz="0" iyy="0.0019766436494081012" iyz="0" izz="0.0022607467863279391"/>
    </inertial>
  </link>
  <joint name="A3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.7453292519943295" effort="176"/>
  </joint>
  <link name="iiwa_link_3">
    <inertial>
      <origin xyz="0.014730643246572341 -0.043732340122906076 0.39634716888515242" rpy="0 -0 0"/>
      <mass value="2.0151956345630824"/>
      <inertia ixx="0.0030439780462889056" ixy="-4.5658749529313102e-05" ixz="6.3922249341038338e-05" iyy="0.0030074510466654553" iyz="6.3922249341038338e-05" izz="0.0016742155604095124"/>
    </inertial>
  </link>
  <joint name="A4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.41999999999999998" rpy="-1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.3089969389957472" effort="176"/>
  </joint>
  <link name="iiwa_link_4">
    <inertial>
      <origin xyz="0.018876391862985419 -0.05496255168813053 0.024073294966291708" rpy="0 -0 0"/>
      <mass value="2.4026503536196597"/>
      <inertia ixx="0.045107543356177393" ixy="0.0010008838318846019" ixz="-0.0012582839927117236" iyy="0.014384626072483928" iyz="-0.0012580348041750136" izz="0.057963507018980932"/>
    </inertial>
  </link>
  <joint name="A5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.2689280275926285" effort="110"/>
  </joint>
  <link name="iiwa_link_5">
    <inertial>
      <origin xyz="0.00059252189960167195 -0.018925414901265637 0.20014347999889981" rpy="0 -0 0"/>
      <mass value="3.3063550399776438"/>
      <inertia ixx="0.0041641092461525836" ixy="-9.0647354735153857e-06" ixz="9.0647354735153857e-06" iyy="0.0042275623944671914" iyz="0" izz="0.0017619543456710066"/>
    </inertial>
  </link>
  <joint name="A6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.40000000000000002" rpy="1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.3561944901923448" effort="40"/>
  </joint>
  <link name="iiwa_link_6">
    <inertial>
      <origin xyz="-0.017678851334997109 0.019794436766657177 -0.03910576479866467" rpy="0 -0 0"/>
      <mass value="3.7035538293787509"/>
      <inertia ixx="0.0023894050848241731" ixy="-5.376281701347975e-05" ixz="-3.2257690208087847e-05" iyy="0.0048732472308469369" iyz="-4.3010253610783798e-05" izz="0.0043463716241148361"/>
    </inertial>
  </link>
  <joint name="A7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 1.2246467991473532e-16 3.1415926535897931"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" velocity="2.3561944901923448" effort="40"/>
  </joint>
  <link name="iiwa_link_7">
    <inertial>
      <origin xyz="0.0056864354630145643 0.0011631665251196795 0.15809983508455169" rpy="0 -0 0"/>
      <mass value="1.9044679469923786"/>
      <inertia ixx="0.013937591505214115" ixy="0.00013694478232598978" ixz="0.0013650176163852207" iyy="0.016611925612851863" iyz="0.00047282246823143992" izz="0.0044434072813707304"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.126" rpy="0 -0 0"/>
  </joint>
  <link name="flange"/>
</robot>
