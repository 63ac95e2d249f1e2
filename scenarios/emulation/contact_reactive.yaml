# A reactive contact partner in microgravity emulation (docs/emulation.md "A reactive target"):
# the drifting, tumbling box of contact_moving.yaml is now a light free-flying target of 5 kg
# (the inertia of a uniform 0.6 x 0.6 x 0.1 m plate) that the contact pushes back, as on a
# dual-robot facility whose second robot moves the target as its free-body dynamics under the
# wrench a force/torque sensor at its mount measures. The Jacobian-transpose space controller
# drives the end effector 8 cm down against it; the emulation integrates the target's body under
# the test-bed's mount wrench and the servicer under the external joint torques (and their
# wrench on the satellite, satellite_reaction: auto), so what the arm gives the target the
# servicer loses. `spacehil validate` compares the run with the pure MuJoCo simulation in which
# the target is a free body of the same model (tests/validation/test_emulation_reactive.cpp).
name: emulation_contact_reactive
description: >-
  Emulated free-floating iiwa pushing a light (5 kg) drifting, tumbling target away with a
  Jacobian-transpose space controller, the target's motion reacting to the contact, on the MuJoCo
  test-bed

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
      reactive: true                           # the contact acts back on the target
      mass_kg: 5
      inertia_kg_m2: [0.154167, 0.154167, 0.3] # m (b^2 + c^2) / 12 of the plate
emulation:
  controller: jt
  external_torque: sensors
  compensation: dynamics
duration_s: 2
control_period_s: 0.001
