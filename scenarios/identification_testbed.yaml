# The base scenario of the identification example (scenarios/identification_example.sh,
# docs/identification.md): the MuJoCo test-bed plays robots/iiwa14_payload.urdf, an iiwa 14 whose
# masses and inertias differ from the paper's (Stuerz 2017) by up to 20 % and that carries a
# 1.5 kg payload, with a noisy torque sensor. `spacehil excite` adds the
# excitation trajectory (key `trajectory`); `spacehil identify --prior iiwa14` then starts from
# the paper's parameters and must find the test-bed's.
name: identification_testbed
description: >-
  iiwa 14 with changed inertias and a 1.5 kg payload on the MuJoCo test-bed, 0.3 N m
  torque-sensor noise: the arm to identify
robot:
  urdf: robots/iiwa14_payload.urdf
  base_link: base_link
  tip_link: flange
  controller_joint_sign: [1, -1, 1, -1, 1, -1, 1]   # the paper's DH vs KUKA's joint senses
satellite:
  mass_kg: 100
  inertia_kgm2: [2.83, 6.08, 7.42]
  r_q_m: [0, 0, 0]
  mount_rotation_deg: [0, 90, 0]
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.948, -0.225, 0.094]
  Theta_ee_deg: [-88.38, -37.27, -56.99]
testbed:
  kind: mujoco
  # The test-bed's friction data are the built-in iiwa's only (a file arm may not take them);
  # the link-side torque sensor would not see them anyway. tests/identification runs the same
  # arm with friction on.
  friction: false
  torque_noise_std_Nm: 0.3
  encoder_resolution_deg: 0.0001
duration_s: 10
