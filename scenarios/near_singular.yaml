# A start next to the elbow and wrist singularities: theta_4 = 2 deg (upper arm and forearm almost
# aligned, the flange 0.946 m from the shoulder, at the arm's full reach) and theta_6 = 0.5 deg
# (joints 5 and 7 almost aligned). The smallest singular value of the manipulator Jacobian is
# about 1e-4 there, so the exact pseudo-inverse of eq. 9 would ask for huge joint velocities;
# damped least squares (lambda^2 = (1 - (s/eps)^2) lambda_max^2 for s < eps) keeps them bounded.
# The target is the paper's desired pose (section 4.2), closer to the shoulder.
name: near_singular
description: >-
  Start with the elbow stretched (theta_4 = 2 deg) and the wrist aligned (theta_6 = 0.5 deg);
  damped least squares drives the end effector to the paper's desired pose

robot: iiwa14

initial:
  theta_deg: [-26.25, 40.0, 0.72, 2.0, -63.15, 0.5, 140.79]

desired:
  r_ee_m: [0.948, -0.225, 0.094]             # section 4.2
  Theta_ee_deg: [-88.38, -37.27, -56.99]

controller:
  K_v: 1
  K_omega: 1
  pseudo_inverse: damped
  dls_epsilon: 0.1                           # damping starts below this singular value
  dls_lambda_max: 0.1                        # damping at the singularity itself
  orientation_error: rotation_matrix         # no Euler-angle singularity either

testbed:
  kind: mujoco
  velocity_limits: true

duration_s: 20
control_period_s: 0.001
