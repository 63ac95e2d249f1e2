# The soak test's scenario (scripts/soak-test, `make soak`): the paper's experiment (section 4.2)
# over KUKA FRI against the virtual test-bed (`spacehil testbed`), at 1 kHz in real time, held for
# an hour: the arm reaches the desired pose within the first 20 s and then holds it under the
# law while the satellite model keeps integrating. Every key not given takes the value of the
# embedded paper scenario (scenarios/paper.yaml lists them all).
name: soak
description: >-
  The paper's experiment for one hour over FRI against the virtual test-bed at 1 kHz, every
  cycle logged (the soak test checks that the log is complete)

fri:
  receive_timeout_ms: 500           # a shared machine stalls SCHED_FIFO threads for 100 ms at times;
                                    # the soak counts such stalls (deadline misses) instead of ending

output:
  directory: out/soak
  log_every: 1                      # every cycle: 3 600 001 records, 65 MB compressed (the arm holds its pose)

duration_s: 3600
