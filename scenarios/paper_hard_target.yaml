# The paper's experiment with a harder target: 0.67 m from the initial end-effector position
# (the paper's is 0.47 m away) and an 82 deg rotation (the paper's: 37 deg). The target is the
# flange pose of joints [27.9, 95.0, -11.3, 80.6, -86.6, -64.6, 141.3] deg with the satellite at
# its initial pose: 0.67 m from the shoulder (reach 0.946 m), well away from singularities.
# The satellite drifts while the arm moves, so the joints that reach this pose differ from those.
# Everything not given here is the paper's scenario (paper.yaml).
name: paper_hard_target
description: >-
  Paper's scenario (section 4.2) with a target 0.67 m away (paper: 0.47 m) and an 82 deg
  rotation (paper: 37 deg)

robot: iiwa14

initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]   # section 4.2

desired:
  r_ee_m: [0.734, -0.421, 0.368]
  Theta_ee_deg: [-157.26, -15.08, -115.66]   # ZYX; theta_y far from +-90 deg (eq. 10 is regular)

controller:
  K_v: 1                                     # eq. 10, as in section 4.2
  K_omega: 1
  orientation_error: euler_zyx

duration_s: 20
control_period_s: 0.001
