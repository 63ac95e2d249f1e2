# The paper's experiment at the loop rate it actually achieved: "the average model plant loop
# time of evaluation was about 0.025 s, which is equivalent to the frequency of 40 Hz"
# (section 5, Figure 14), with occasional much longer iterations ("at some time occurrences, the
# time of evaluation was significantly higher"). During a long iteration the robot keeps
# executing the previous command, which the paper links to the torque peaks of Figure 15.
name: paper_latency
description: >-
  Paper's scenario (section 4.2) with the paper's ~40 Hz loop (0.025 s period) and random long
  iterations of 0.05 to 0.3 s (section 5, Figure 14)

robot: iiwa14

initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]

desired:
  r_ee_m: [0.948, -0.225, 0.094]
  Theta_ee_deg: [-88.38, -37.27, -56.99]

controller:
  K_v: 1
  K_omega: 1

plant:
  derivative_cutoff_hz: 0          # must stay below the loop's Nyquist frequency (20 Hz)

testbed:
  kind: mujoco
  physics_step_s: 0.0005           # 50 MuJoCo steps per control period

faults:
  profile: paper
  command_delay_cycles: 0          # the 0.025 s period itself is the main lag
  command_delay_jitter_cycles: 0
  drop_probability: 0
  long_iteration_probability: 0.01 # about 8 of the 800 iterations in 20 s ("several occurrences")
  long_iteration_min_s: 0.05
  long_iteration_max_s: 0.3

duration_s: 20
control_period_s: 0.025            # 40 Hz
seed: 1
