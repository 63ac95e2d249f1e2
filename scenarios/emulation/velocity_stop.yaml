# A safety stop in microgravity emulation (issue 15, docs/emulation.md): the Jacobian-transpose
# space controller aims the free-floating arm at the paper's desired pose, far from the start,
# and the light wrist would soon spin faster than the robot may move. The emulation stops the
# robot (it holds its position) and the run ends with status "emulation safety stop" naming the
# joint, its speed and the limit (exit code 3).
name: emulation_velocity_stop
description: >-
  A space controller that would drive the emulated arm beyond the robot's joint velocity limits:
  the robot is stopped cleanly

robot: iiwa14
testbed:
  kind: ideal
emulation:
  controller: jt
  external_torque: none
  K_position_N_m: 400
  K_orientation_Nm_rad: 20
  velocity_limit_fraction: 0.5
duration_s: 5
control_period_s: 0.001
