# Contact in microgravity emulation on the MuJoCo virtual test-bed (issue 15, docs/emulation.md):
# the Jacobian-transpose space controller drives the free-floating arm's end effector 8 cm
# along the robot base's -z axis; a box fixed to the base stands in the way, its top face 2 cm
# below the tip sphere. MuJoCo finds the contact, the test-bed's torque sensors see it, the
# external torque (measured torques minus the ground arm's inverse dynamics) moves the emulated
# arm, and the robot follows the emulated joints. The same experiment as one pure MuJoCo
# simulation agrees within 0.2 mm (tests/validation/test_emulation_contact.cpp).
name: emulation_contact_mockup
description: >-
  Emulated free-floating iiwa pressed against a mock-up fixed to the base by a
  Jacobian-transpose space controller, on the MuJoCo test-bed, no added delay

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.976715, 0.162972, 0.327988]      # 8 cm along inertial -x from the start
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
duration_s: 2
control_period_s: 0.001
