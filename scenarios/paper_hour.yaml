# An hour-long run of the paper's experiment (section 4.2) on the MuJoCo test-bed at 1 kHz, with
# a decimated log. Every key not given takes the value of the embedded paper scenario
# (scenarios/paper.yaml lists them all).
#
# What an hour costs (docs/performance.md, "Long runs"): the loop's memory does not depend on
# the duration; the log does. Every cycle logged: 3 600 001 records, at most 4.2 GB before
# compression (1168 B per record with the capture and emulation columns; the paper's 20 s
# compress to 6.1 MB). With log_every: 10 below, every 10th cycle (100 Hz; the pose error decays
# like exp(-t), K = 1): 360 001 records, at most 0.42 GB before compression, 25 MB as written
# (the arm at rest after the first seconds compresses well). Before the robot moves, the
# run compares that estimate with the output's free space (refused when not even half fits).
# Decimation applies to the whole record: all datasets keep one row per logged cycle.
name: paper_hour
description: >-
  The paper's experiment for one hour on the MuJoCo test-bed at 1 kHz, logging every 10th cycle

output:
  directory: out
  log_every: 10                     # keep cycles 0, 10, 20, ...; 1: every cycle

duration_s: 3600
