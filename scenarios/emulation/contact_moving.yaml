# A moving contact partner in microgravity emulation (issue 15, docs/emulation.md): the box of
# contact_mockup.yaml is now a free rigid body (the capture's torque-free target model) drifting
# towards the arm at 2 cm/s and tumbling slowly, in the inertial frame. The Jacobian-transpose
# space controller drives the end effector 8 cm down against it. The emulation moves the
# test-bed's mock-up where the box is relative to the emulated satellite's arm base, and, the
# partner being outside the servicer, passes the contact wrench recovered from the external joint
# torques on to the satellite (satellite_reaction: auto). The pure MuJoCo simulation with the same
# moving body agrees within 1 mm (tests/validation/test_emulation_moving.cpp).
name: emulation_contact_moving
description: >-
  Emulated free-floating iiwa pressed by a Jacobian-transpose space controller against a drifting,
  tumbling mock-up, on the MuJoCo test-bed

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
    center_m: [-0.327988, 0.162972, 0.956715]  # base frame at t = 0: 0.1 m below the tip's centre
    half_extents_m: [0.3, 0.3, 0.05]
    tip_radius_m: 0.03
    stiffness_N_m: 5000
    damping_Ns_m: 20
    motion:                                    # base axes at t = 0
      velocity_m_s: [0, 0, 0.02]               # towards the tip
      omega_deg_s: [3, 0, 10]
      inertia_kg_m2: [2, 2.5, 3]
emulation:
  controller: jt
  external_torque: sensors
  compensation: dynamics
duration_s: 2
control_period_s: 0.001
