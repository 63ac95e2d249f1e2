# Friction at the contact in microgravity emulation (issue 15, docs/emulation.md): the mock-up of
# contact_mockup.yaml with a friction coefficient of 0.3, and a target 8 cm down and 6 cm
# sideways, so the tip presses on the box and slides along its face. The tangential force stays
# within mu times the normal force; the pure MuJoCo simulation with the same friction agrees
# within 1 mm (tests/validation/test_emulation_moving.cpp).
name: emulation_contact_friction
description: >-
  Emulated free-floating iiwa pressed and slid by a Jacobian-transpose space controller along a
  mock-up fixed to the base with friction, on the MuJoCo test-bed

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.976715, 0.222972, 0.327988]      # 8 cm along the base's -z (inertial +x), 6 cm along inertial +y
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
    friction_mu: 0.3
    friction_damping_Ns_m: 2000
emulation:
  controller: jt
  external_torque: sensors
  compensation: dynamics
duration_s: 2
control_period_s: 0.001
