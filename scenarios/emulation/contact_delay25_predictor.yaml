# contact_delay25_naive.yaml with the delay-compensating contact predictor (issue 15,
# runtime/emulation_predictor.hpp): the delayed external torque is carried from the robot's
# configuration when it was measured to the emulated arm's configuration now, through the
# contact's stiffness, estimated online by recursive least squares from the robot's own contact.
# The delayed spring becomes one without lag: the energy stays bounded and the end effector
# follows the pure simulation closer than with the passivity controller (docs/emulation.md).
name: emulation_contact_delay25_predictor
description: >-
  Emulated free-floating iiwa pressed against a mock-up fixed to the base by a
  Jacobian-transpose space controller, on the MuJoCo test-bed, 25 ms on the sensing and the command path,
  with the delay-compensating contact predictor (stiffness estimated online)

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.976715, 0.162972, 0.327988]      # 8 cm along the base's -z (inertial +x)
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
  external_torque: sensors
  compensation: dynamics
  sensing_delay_ms: 25
  command_delay_ms: 25
  passivity: observer
  predictor: on
  predictor_stiffness_N_m: 0                 # estimated online from the robot's contact
duration_s: 3
control_period_s: 0.001
