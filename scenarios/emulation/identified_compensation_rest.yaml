# identified_compensation.yaml with the arm held at its start pose: the at-rest half of the
# gravity-compensation figure (`spacehil compensation` of both logs, docs/emulation.md).
name: emulation_identified_compensation_rest
description: >-
  The identified-compensation example held at rest

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [1.056715, 0.162972, 0.327988]      # the start: the arm held at rest
  Theta_ee_deg: [-91.269054, -38.384355, -92.264062]  # the start orientation
testbed:
  kind: mujoco
  physics_step_s: 0.0005
  torque_noise_std_Nm: 0.05
  robot: {urdf: ../robots/iiwa14_payload.urdf, base_link: base_link, tip_link: flange}
emulation:
  controller: jt
  external_torque: joint_torque
  compensation: dynamics
  compensation_model: {urdf: ../robots/iiwa14_payload.urdf, base_link: base_link, tip_link: flange}
duration_s: 1
control_period_s: 0.001
