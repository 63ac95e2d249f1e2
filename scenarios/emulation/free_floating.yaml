# Microgravity emulation on the ideal robot, no external torque (issue 15, docs/emulation.md):
# the model plant integrates eq. 4 of the free-floating iiwa on the paper's 100 kg satellite
# under the Jacobian-transpose space controller toward a pose 14 cm from the start, and the
# robot follows the emulated joints. This is the pure free-floating simulation in the loop: the
# satellite reacts to the arm, the system's momentum stays zero.
name: emulation_free_floating
description: >-
  Free-floating iiwa driven by a Jacobian-transpose space controller, emulated on the ideal robot
  without external torque

robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.926715, 0.122972, 0.357988]      # 14 cm from the start (-13, -4, +3 cm)
  Theta_ee_deg: [-91.269054, -38.384355, -92.264062]  # the start orientation
testbed:
  kind: ideal
emulation:
  controller: jt
  external_torque: none
duration_s: 3
control_period_s: 0.001
