# A robot from a file: the hand-made 6-joint arm of robots/arm6.urdf (no real robot) on the
# paper's satellite, on the ideal test-bed. The URDF path is relative to this file's folder; the
# run log embeds the URDF text, so `spacehil validate/report/render` need only the log. The
# example ships its own URDF rather than tests/data's iiwa: a user's scenario should not depend on
# the test inputs, and a 6-joint arm shows that nothing assumes the iiwa's seven joints.
name: file_arm
description: >-
  A hand-made 6-joint arm loaded from a URDF file (scenarios/robots/arm6.urdf) on the paper's
  100 kg satellite, ideal test-bed: the law on a non-iiwa arm, pose error decaying like exp(-t)

robot:
  urdf: robots/arm6.urdf
  base_link: base_link
  tip_link: link_ee
  controller_joint_sign: [1, 1, 1, 1, 1, 1]   # the URDF's joint senses are the controller's

satellite:
  mass_kg: 100
  inertia_kgm2: [2.83, 6.08, 7.42]
  r_q_m: [0, 0, 0]
  mount_rotation_deg: [0, 90, 0]               # the arm's z axis along the satellite's x axis

initial:
  theta_deg: [0, 30, 60, 0, 45, 0]             # elbow and wrist bent: away from singularities

desired:
  # The flange at theta = [25, 45, 45, 20, 60, -15] deg with the satellite held still (rounded).
  r_ee_m: [0.43, 0.37, -0.71]
  Theta_ee_deg: [-142, -46.5, 118.5]

controller:
  K_v: 1
  K_omega: 1
  orientation_error: euler_zyx
  pseudo_inverse: damped

testbed:
  kind: ideal
  velocity_limits: false

duration_s: 10
control_period_s: 0.001
