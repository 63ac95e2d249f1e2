# One robot playing one arm of a tree: the two-arm servicer of two_arm_servicer.yaml with its
# LEFT arm on the MuJoCo test-bed (the fixed-base 7-joint chain of left_tcp, servo, torque
# sensors) while the right arm, the solar array and the antenna follow their commands exactly:
# what a lab with one KUKA iiwa does with a two-arm spacecraft (`hardware_arm`). The same key
# with `--robot fri` puts the left arm on a real iiwa.
name: two_arm_hil
description: >-
  The two-arm servicer with its left arm on the MuJoCo test-bed (hardware_arm: left_tcp) and the
  other joints ideal; both tool points driven by the stacked Dynamic Jacobian law

robot:
  urdf: robots/two_arm_servicer.urdf
  root_is_spacecraft: true
  end_effectors: [left_tcp, right_tcp]

hardware_arm: left_tcp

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
  kind: mujoco
  friction: false          # the test-bed's friction is the built-in iiwa's identification

duration_s: 10
control_period_s: 0.001
