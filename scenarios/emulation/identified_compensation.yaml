# Gravity compensation with an identified model (issue 15, docs/emulation.md): the MuJoCo
# test-bed plays robots/iiwa14_payload.urdf (testbed.robot: the paper's iiwa with inertias off by
# up to 20 % and a 1.5 kg payload, the arm scenarios/identification_example.sh identifies) while
# the emulated free-floating arm is the paper's iiwa. The external torque estimate takes that
# URDF as the ground arm's model (emulation.compensation_model: here the true one, standing for
# what `spacehil identify` writes), so the Jacobian-transpose space controller's slow motion
# leaves only the torque sensors' noise; `spacehil compensation` on the log compares it with
# the paper's model, whose residual is the payload's weight and the inertia errors.
name: emulation_identified_compensation
description: >-
  Emulated free-floating iiwa on a test-bed arm that differs from it, compensated with the
  test-bed arm's own (identified) model; 0.05 N m torque-sensor noise

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [1.026715, 0.122972, 0.357988]      # 5.8 cm from the start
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
duration_s: 3
control_period_s: 0.001
