# Capture of a target in a slow spin about its major axis (issue 14, docs/capture.md). The
# target's grasp fixture sits on the spin axis, 0.3 m from the CoM: it does not translate, only
# turns about its approach axis, so the end effector has to roll with it. The servicer starts
# at rest; the target carries the momentum that the grasp hands over to the whole system.
name: capture_major_axis_spin
description: >-
  Capture on the ideal test-bed of a 60 kg target spinning at 3 deg/s about its major axis,
  the fixture on the spin axis: approach, synchronise, final approach, grasp, detumble

robot: iiwa14

initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]

controller:
  K_v: 2
  K_omega: 2
  orientation_error: rotation_matrix
  pseudo_inverse: damped

testbed:
  kind: ideal

target:
  mass_kg: 60
  inertia_kgm2: [2.0, 2.5, 3.5]        # body z: the major axis
  r_m: [1.376, 0.148, 0.318]           # fixture 0.02 m ahead of the end effector at the start
  Theta_deg: [-91.27, -38.38, -92.26]  # body axes = the end effector's at the start
  v_m_s: [0.0, 0.001, 0.0]
  omega_deg_s: [0.0, 0.0, -3.0]        # body axes (joint 7 rolls away from its limit)
  fixture:
    r_m: [0.0, 0.0, -0.3]              # on the -z face, approach along body +z
    Theta_deg: [0, 0, 0]
  half_extents_m: [0.25, 0.25, 0.3]

capture:
  standoff_m: 0.15
  approach_speed_m_s: 0.03
  sync_time_s: 1.0
  timeout_s: 30

duration_s: 40
control_period_s: 0.005
