# The paper's scenario (section 4.2) on the ideal test-bed: the robot follows the commanded joint
# velocities exactly (no dynamics, no delay, no limits), so the run checks the control law
# itself. With K = identity the pose error should decay like exp(-t) (reference notes), reaching
# the desired pose well within the 20 s; the paper's residual error comes from the test-bed side.
name: ideal
description: >-
  Paper's scenario (section 4.2) on the ideal test-bed with the exact pseudo-inverse (eq. 9):
  checks that the law alone gives an exp(-t) decay of the pose error

robot: iiwa14

initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]

desired:
  r_ee_m: [0.948, -0.225, 0.094]
  Theta_ee_deg: [-88.38, -37.27, -56.99]

controller:
  K_v: 1
  K_omega: 1
  orientation_error: euler_zyx     # eq. 10
  pseudo_inverse: exact            # eq. 9, undamped

testbed:
  kind: ideal
  velocity_limits: false           # no clipping: the law exactly as written

faults:
  profile: none

duration_s: 20
control_period_s: 0.001
