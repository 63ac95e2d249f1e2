# Contact in microgravity emulation sensed by a wrist force/torque sensor (issue 15,
# docs/emulation.md): contact_mockup.yaml's experiment (the Jacobian-transpose space controller
# drives the end effector 8 cm toward a box 2 cm below the tip sphere), with the test-bed's
# wrist sensor (MuJoCo force and torque sensors at the flange) as the input: the external joint
# torques are J_m^T w of its wrench (docs/conventions.md), not the joint torque sensors'
# residual. Against the pure MuJoCo simulation of the same experiment both agree within 0.5 mm
# (tests/validation/test_emulation_sensing.cpp).
name: emulation_contact_wrist_wrench
description: >-
  Emulated free-floating iiwa pressed against a mock-up fixed to the base, the external torque
  from the test-bed's wrist force/torque sensor

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.976715, 0.162972, 0.327988]      # 8 cm along the base's -z (inertial +x)
  Theta_ee_deg: [-91.269054, -38.384355, -92.264062]
testbed:
  kind: mujoco
  physics_step_s: 0.0005
  wrist_sensor: true
  mockup:
    center_m: [-0.327988, 0.162972, 0.956715]  # base frame: 0.1 m below the tip's centre
    half_extents_m: [0.3, 0.3, 0.05]
    tip_radius_m: 0.03
    stiffness_N_m: 5000
    damping_Ns_m: 20
emulation:
  controller: jt
  external_torque: wrist_wrench
duration_s: 2
control_period_s: 0.001
