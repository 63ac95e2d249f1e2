# Capture of the flat-spinning target (scenarios/capture/flat_spin.yaml) over a range of spin
# rates and target masses: up to which rate does the capture succeed, and what does it cost the
# servicer's attitude? Runs in a few seconds:
#   spacehil campaign scenarios/campaigns/capture_spin_rates.yaml --out out/capture_campaign
name: capture_spin_rates
base: ../capture/flat_spin.yaml
seed: 14
runs: 8
sampling: latin_hypercube
time_limit_s: 60
dispersions:
  - key: "target.omega_deg_s[1]"       # the flat spin's rate
    uniform: {low: 0.5, high: 8}
  - key: target.mass_kg
    uniform: {low: 0.5, high: 2}
    apply: scale
criteria:
  - {outcome: capture_success, min: 1}
  - {outcome: time_to_grasp_s, max: 20}
  - {outcome: residual_rate_rad_s, max: 1e-6}
  - {outcome: attitude_excursion_rad, max: 0.4}
  - {outcome: detumble_torque_ratio, max: 1}    # the space robot could detumble within its joint torques
logs: {first: 1, failures: false}
