# Capture of a target tumbling next to its intermediate axis (issue 14, docs/capture.md): the
# spin about body y (the intermediate moment) carries small components about x and z, so the
# motion is unstable and the body nutates; the fixture moves on a curve that is neither a circle
# nor a fixed point.
name: capture_intermediate_axis_nutation
description: >-
  Capture on the ideal test-bed of a 60 kg target spinning at 3 deg/s next to its intermediate
  axis (body y), with nutation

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
  inertia_kgm2: [2.0, 2.5, 3.5]        # body y: the intermediate axis
  r_m: [1.376, 0.148, 0.318]           # fixture 0.02 m ahead of the end effector at the start
  Theta_deg: [-91.27, -38.38, -92.26]  # body axes = the end effector's at the start
  v_m_s: [0.0, 0.001, 0.0]
  omega_deg_s: [0.3, 3.0, -0.4]        # body axes: near the intermediate axis
  fixture:
    r_m: [0.0, 0.0, -0.3]              # on the -z face, approach along body +z
    Theta_deg: [0, 0, 0]
  half_extents_m: [0.25, 0.25, 0.3]

capture:
  standoff_m: 0.15
  approach_speed_m_s: 0.03
  sync_time_s: 1.0
  timeout_s: 30
  attitude_excursion_limit_deg: 30     # the nutating target pulls the arm further

duration_s: 40
control_period_s: 0.005
