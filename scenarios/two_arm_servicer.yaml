# Two arms on one spacecraft, from one URDF whose root link is the spacecraft (SPART's
# convention): robots/two_arm_servicer.urdf, a 612 kg bus with two 7-joint arms, a solar array
# drive and a two-axis antenna. Both tool points are driven at once (the stacked task of the
# Dynamic Jacobian law, eq. 9 with both J_d stacked); the array and the antenna hold still, and
# the bus drifts and turns in reaction to both arms (eq. 7 over the whole tree).
name: two_arm_servicer
description: >-
  Two 7-joint arms on a 612 kg servicer (URDF tree, spacecraft as root), both tool points driven
  by the stacked Dynamic Jacobian law, ideal test-bed: both pose errors decaying like exp(-t)

robot:
  urdf: robots/two_arm_servicer.urdf
  root_is_spacecraft: true
  end_effectors: [left_tcp, right_tcp]

initial:
  # left arm A1..A7, right arm A1..A7, solar array drive, antenna azimuth and elevation
  theta_deg: [10, 40, 0, -70, 0, 50, 0,   -10, 40, 0, -70, 0, 50, 0,   0, 20, 10]

desired:
  # Both tool points about 0.2 m and 15-25 deg from where they start (1.078, +-0.58, -0.917 m).
  left_tcp:
    r_ee_m: [1.20, 0.64, -0.75]
    Theta_ee_deg: [-140, -60, 165]
  right_tcp:
    r_ee_m: [1.22, -0.50, -0.80]
    Theta_ee_deg: [140, -60, -140]

controller:
  end_effectors: [left_tcp, right_tcp]
  joints: task                                  # the two arms; array and antenna hold
  K_v: 1
  K_omega: 1
  orientation_error: rotation_matrix
  pseudo_inverse: damped

testbed:
  kind: ideal
  velocity_limits: false

duration_s: 10
control_period_s: 0.001
