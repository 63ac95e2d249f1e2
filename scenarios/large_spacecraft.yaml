# A large spacecraft with a long arm, from one URDF whose root link is the spacecraft:
# robots/large_spacecraft.urdf, a 5000 kg bus with an 8-joint, 9 m arm whose second boom
# telescopes (a prismatic joint, its rate in m/s). The arm is light next to the bus (375 kg),
# so the bus barely moves: the free-floating case close to a fixed base.
name: large_spacecraft
description: >-
  An 8-joint, 9 m arm with a telescoping boom (prismatic joint) on a 5000 kg spacecraft (URDF
  tree, spacecraft as root), ideal test-bed: the joint-speed limits of the file slow the first
  seconds, then the pose error decays like exp(-t/2)

robot:
  urdf: robots/large_spacecraft.urdf
  root_is_spacecraft: true

initial:
  # SI units per joint: shoulder roll, yaw, pitch, elbow [rad], telescope [m], wrist pitch, yaw,
  # roll [rad] (with a prismatic joint theta_deg is refused: its entry would not be an angle).
  theta_rad: [0.3, 0.2, 0.8, -1.6, 0.5, 0.7, -0.3, 0.2]

desired:
  # About 1.4 m and 20 deg from where the end effector starts (0.51, -0.95, 9.90 m).
  r_ee_m: [1.5, -0.4, 9.0]
  Theta_ee_deg: [40, -10, 5]

controller:
  K_v: 0.5
  K_omega: 0.5
  orientation_error: rotation_matrix
  pseudo_inverse: damped

testbed:
  kind: ideal
  velocity_limits: false

duration_s: 12
control_period_s: 0.001
