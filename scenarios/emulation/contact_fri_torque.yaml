# The contact emulation (contact_mockup.yaml) on a robot over FRI in the TORQUE client command
# mode (issue 15, docs/emulation.md "The real robot's side"): the emulated joints are the joint
# impedance's setpoint, the ground arm's inverse dynamics along the emulated motion minus FRI's
# external torque go on top, and the external torque comes from FRI's externalTorque field (the
# controller's own model minus its sensors). Against the test-bed with
# scenarios/emulation/fri_loopback.sh; on a real iiwa: spacehil run THIS --robot fri:HOST with a
# Sunrise application in joint impedance control and a TORQUE overlay.
name: emulation_contact_fri_torque
description: >-
  Emulated free-floating iiwa pressed against a mock-up, over FRI in TORQUE mode with FRI's
  external torque

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.976715, 0.162972, 0.327988]      # 8 cm along the base's -z (inertial -x)
  Theta_ee_deg: [-91.269054, -38.384355, -92.264062]
testbed:
  kind: mujoco
  physics_step_s: 0.0005
  mockup:
    center_m: [-0.327988, 0.162972, 0.956715]  # base frame: 0.1 m below the tip's centre
    half_extents_m: [0.3, 0.3, 0.05]
    tip_radius_m: 0.03
    stiffness_N_m: 5000
    damping_Ns_m: 20
emulation:
  controller: jt
  external_torque: fri             # FRI's externalTorque (torque mode needs it)
fri:
  client_port: 30462
  receive_timeout_ms: 100          # a shared machine stalls longer than 5 send periods
  connect_timeout_s: 10
  command_mode: torque
duration_s: 2
control_period_s: 0.001
