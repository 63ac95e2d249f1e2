# Which dispersed condition drives each outcome, with interactions: Saltelli's design for
# first-order and total-effect (Sobol) indices, on the paper's experiment (section 4.2) with the
# ideal test-bed. base_samples N makes N (factors + 2) runs: here 32 x 7 = 224 short runs.
#   spacehil campaign scenarios/campaigns/ideal_sensitivity.yaml --out out/sensitivity
name: ideal_sensitivity
base: ../ideal.yaml
seed: 7
sampling: saltelli
base_samples: 32
time_limit_s: 60
overrides:
  duration_s: 8              # exp(-t): the error is below 1 mm well before 8 s
  control_period_s: 0.002
dispersions:
  - key: initial.theta_deg[1]          # shoulder and elbow: +-3 deg
    uniform: {low: -3, high: 3}
    apply: add
  - key: initial.theta_deg[3]
    uniform: {low: -3, high: 3}
    apply: add
  - keys: ["desired.r_ee_m[0]", "desired.r_ee_m[1]"]   # the target in x and y: one factor
    correlated_normal:
      mean: [0, 0]
      std: [0.02, 0.02]
      correlation: [[1, 0.5], [0.5, 1]]
    apply: add
  - key: satellite.mass_kg             # +-20 % around the base scenario's
    uniform: {low: 0.8, high: 1.2}
    apply: scale
  - key: satellite.inertia_kgm2[2][2]
    uniform: {low: 0.8, high: 1.2}
    apply: scale
convergence: {position_m: 0.001, orientation_deg: 0.1}
criteria:
  - {outcome: final_position_error_m, max: 0.001}
  - {outcome: time_to_converge_s, max: 7}
logs: {first: 0, failures: false}
