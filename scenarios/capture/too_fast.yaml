# A target spinning faster than the arm can follow (issue 14, docs/capture.md): a 40 deg/s flat
# spin moves the fixture at 0.2 m/s on a circle and turns it by 40 deg/s. The capture must end
# in a clean abort (the arm stopped at a bounded deceleration), not in a fault.
name: capture_too_fast
description: >-
  A 60 kg target in a 40 deg/s flat spin: the capture aborts cleanly and the arm stops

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
  inertia_kgm2: [3.0, 3.5, 1.2]
  r_m: [1.376, 0.148, 0.318]           # fixture 0.02 m ahead of the end effector at the start
  Theta_deg: [-91.27, -38.38, -92.26]  # body axes = the end effector's at the start
  v_m_s: [0.0, 0.001, 0.0]
  omega_deg_s: [0.0, 40.0, 0.0]
  fixture:
    r_m: [0.0, 0.0, -0.3]              # on the -z face, approach along body +z
    Theta_deg: [0, 0, 0]
  half_extents_m: [0.25, 0.25, 0.3]

capture:
  standoff_m: 0.15
  approach_speed_m_s: 0.03
  sync_time_s: 1.0
  timeout_s: 30
  limit_time_s: 1.0

duration_s: 40
control_period_s: 0.005
