# The paper's experiment (scenarios/paper.yaml) over FRI in the TORQUE client command mode:
# besides the joint positions of the law, the client adds a constant 5 N m on A4 (a payload the
# law does not know of), and it provides the frame "PBase" the robot application requests.
# Run against the test-bed with scenarios/fri_torque_loopback.sh (docs/fri_testbed.md).
name: fri_torque
description: >-
  Paper's experiment over FRI, TORQUE mode with 5 N m on A4 and a transformation provider

robot: iiwa14

satellite:
  mass_kg: 100
  inertia_kgm2: [2.83, 6.08, 7.42]
  r_q_m: [0, 0, 0]
  mount_rotation_deg: [0, 90, 0]

initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
  r_s_m: [0, 0, 0]
  Theta_s_deg: [0, 0, 0]

desired:
  r_ee_m: [0.948, -0.225, 0.094]
  Theta_ee_deg: [-88.38, -37.27, -56.99]

fri:
  client_port: 30452
  receive_timeout_ms: 100          # a shared machine stalls longer than 5 send periods
  connect_timeout_s: 10
  command_mode: torque
  joint_torque_Nm: [0, 0, 0, 5, 0, 0, 0]   # model convention, like every joint quantity here
  transformations:
    - {name: PBase, translation_m: [0, 0, 0.1], rotation_deg: [0, 0, 0]}
