# Capture of a target in a flat spin (issue 14, docs/capture.md): a prolate body turning about
# its major axis, which is perpendicular to the fixture's approach axis, so the fixture 0.3 m off
# the spin axis sweeps a circle and the end effector has to translate and turn with it.
name: capture_flat_spin
description: >-
  Capture on the ideal test-bed of a 60 kg prolate target in a 2 deg/s flat spin about its
  major axis, across the fixture axis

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
  inertia_kgm2: [3.0, 3.5, 1.2]        # prolate along body z; major axis body y
  r_m: [1.376, 0.148, 0.318]           # fixture 0.02 m ahead of the end effector at the start
  Theta_deg: [-91.27, -38.38, -92.26]  # body axes = the end effector's at the start
  v_m_s: [0.0, 0.001, 0.0]
  omega_deg_s: [0.0, 2.0, 0.0]         # body axes: a flat spin about y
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
