# The paper's experiment (section 4.2) on the ideal test-bed with dispersed initial joint angles,
# target, satellite mass and inertia and a command delay: what the control law alone does with
# "various initial conditions and disturbances" (the paper's closing words). Small enough for CI:
#   spacehil campaign scenarios/campaigns/ideal_dispersed.yaml --out out/campaign
name: ideal_dispersed
base: ../ideal.yaml
seed: 2024
runs: 24
sampling: latin_hypercube
time_limit_s: 60
overrides:
  duration_s: 8              # exp(-t): the error is below 1 mm well before 8 s
  control_period_s: 0.002
dispersions:
  - key: initial.theta_deg             # every joint, independently: +-3 deg
    uniform: {low: -3, high: 3}
    apply: add
  - keys: ["desired.r_ee_m[0]", "desired.r_ee_m[1]"]   # the target, correlated in x and y
    correlated_normal:
      mean: [0, 0]
      std: [0.02, 0.02]
      correlation: [[1, 0.5], [0.5, 1]]
    apply: add
  - key: satellite.mass_kg             # +-20 % around the base scenario's
    uniform: {low: 0.8, high: 1.2}
    apply: scale
  - keys: ["satellite.inertia_kgm2[0][0]", "satellite.inertia_kgm2[1][1]",
           "satellite.inertia_kgm2[2][2]"]   # each principal moment, +-20 % at most
    truncated_normal: {mean: 1, std: 0.1, low: 0.8, high: 1.2}
    apply: scale                        # (a draw that breaks A + B >= C, run 22, is refused: invalid_scenario)
  - key: faults.command_delay_cycles
    choice: {values: [0, 1, 2], weights: [2, 1, 1]}
convergence: {position_m: 0.001, orientation_deg: 0.1}
criteria:
  - {outcome: final_position_error_m, max: 0.001}
  - {outcome: time_to_converge_s, max: 7}
  - {outcome: satellite_rotation_rad, max: 0.55}
logs: {first: 2, failures: true}
