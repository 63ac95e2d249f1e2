# The paper's experiment (section 4.2, the MuJoCo test-bed at 1 kHz) with the "various initial
# conditions and disturbances" its discussion asks for: dispersed initial joint angles,
# satellite mass and inertia (+-20 %), arm mounting error, encoder noise, command delay and
# jitter, long loop iterations. 64 Sobol points; each 20 s run takes a few seconds on one core:
#   spacehil campaign scenarios/campaigns/paper_dispersed.yaml --out out/paper_dispersed
#   mpirun -n 9 spacehil campaign scenarios/campaigns/paper_dispersed.yaml --out out/paper_dispersed --mpi
name: paper_dispersed
base: ../paper.yaml
seed: 1
runs: 64
sampling: sobol
time_limit_s: 300
dispersions:
  - key: initial.theta_deg                 # each joint +-2 deg (1 sigma) around the paper's
    normal: {mean: 0, std: 2}
    apply: add
  - key: satellite.mass_kg                 # +-20 %
    uniform: {low: 0.8, high: 1.2}
    apply: scale
  - keys: ["satellite.inertia_kgm2[0]", "satellite.inertia_kgm2[1]", "satellite.inertia_kgm2[2]"]
    uniform: {low: 0.8, high: 1.2}         # each principal moment +-20 % (the scenario checks
    apply: scale                           # the triangle inequality: runs it refuses are recorded)
  - key: satellite.mount_rotation_deg      # mounting error, 0.5 deg (1 sigma) about each axis
    normal: {mean: 0, std: 0.5}
    apply: add
  - key: testbed.encoder_noise_std_deg     # encoder noise, median 0.0025 deg
    log_normal: {mu: -6, sigma: 0.7}
  - key: faults.command_delay_cycles       # command delay 0-3 ms at 1 kHz
    choice: {values: [0, 1, 2, 3], weights: [4, 3, 2, 1]}
  - key: faults.command_delay_jitter_cycles
    choice: {values: [0, 1, 2]}
  - key: faults.long_iteration_probability # the paper's long iterations (section 4.3)
    uniform: {low: 0, high: 0.002}
overrides:
  faults: {long_iteration_min_s: 0.02, long_iteration_max_s: 0.1}
convergence: {position_m: 0.005, orientation_deg: 0.5}
criteria:
  - {outcome: final_position_error_m, max: 0.01}
  - {outcome: final_orientation_error_rad, max: 0.0175}
  - {outcome: time_to_converge_s, max: 15}
logs: {first: 1, failures: true}
