# A servicer described in MJCF (robots/mjcf_servicer.xml), read by MuJoCo's own parser: the bus
# is the top-level body (root_is_spacecraft), the arm's masses come from its geometry as MuJoCo
# computes them, and the solar-array drive is a jointed appendage that the controller holds
# (joints: task moves only the joints that move the tool).
name: mjcf_servicer
description: >-
  A 6-joint arm on an 800 kg bus with a solar array on a drive hinge, from an MJCF file; ideal
  test-bed, the tool's pose error decays like exp(-t)

robot:
  mjcf: robots/mjcf_servicer.xml
  root_is_spacecraft: true
  end_effectors: [tool]

initial:
  # shoulder yaw, shoulder pitch, elbow, wrist pitch, wrist yaw, wrist roll, array drive
  theta_deg: [10, -30, 60, -20, 10, 0, 0]

desired:
  r_ee_m: [2.0, 0.6, 1.6]
  Theta_ee_deg: [30, 10, 10]

controller:
  orientation_error: rotation_matrix
  pseudo_inverse: damped

testbed:
  kind: ideal

duration_s: 8
control_period_s: 0.001
