# A robot controller that numbers and orients its axes otherwise than the model file: the iiwa 14
# of robots/iiwa14_payload.urdf (its joints A1..A7 base to flange, in the paper's DH senses)
# behind a controller that counts its axes from the flange (controller axis A1 is the file's
# wrist joint A7, ..., axis A7 the base joint A1) and turns joints 2, 4 and 6 the other way, as
# KUKA's readings do against the paper's table. controller_joint_order lists, per controller axis,
# the file's joint; controller_joint_sign is per FILE joint (docs/conventions.md, "Joint sign
# maps"). The FRI client (spacehil run --robot fri) applies both at its wire and nowhere else:
# the log, the controller and the validation stay in the file's joints. Run over loopback with
# scenarios/fri_joint_map_loopback.sh: the MuJoCo test-bed plays this scenario as the
# controller, with the same map at its wire. The test tests/apps/test_e2e_fri.cpp runs it with and
# without the map and finds the same logged trajectory.
name: fri_joint_map
description: >-
  iiwa 14 over FRI behind a controller that numbers its axes from the flange and flips joints
  2, 4, 6: the paper's experiment, the map applied at the wire only

robot:
  urdf: robots/iiwa14_payload.urdf
  base_link: base_link
  tip_link: flange
  controller_joint_order: [A7, A6, A5, A4, A3, A2, A1]   # controller axis A1 reads the file's A7
  controller_joint_sign: [1, -1, 1, -1, 1, -1, 1]       # per file joint: 2, 4, 6 flip

satellite:
  mass_kg: 100
  inertia_kgm2: [2.83, 6.08, 7.42]
  r_q_m: [0, 0, 0]
  mount_rotation_deg: [0, 90, 0]

initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]   # the file's joints (paper 4.2)
  r_s_m: [0, 0, 0]
  Theta_s_deg: [0, 0, 0]

desired:
  r_ee_m: [0.948, -0.225, 0.094]
  Theta_ee_deg: [-88.38, -37.27, -56.99]

testbed:
  kind: mujoco
  friction: false   # the test-bed's friction data are the built-in iiwa's only

fri:
  client_port: 30472
  receive_timeout_ms: 100          # a shared machine stalls longer than 5 send periods
  connect_timeout_s: 10
