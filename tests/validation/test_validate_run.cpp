// `spacehil validate` end to end on real runs: the issue's acceptance numbers (ideal test-bed:
// the simulation agrees with the HIL log; noise and delay make the differences grow and the
// summary says so; the torque analysis reproduces the test-bed's sensed torques), the file
// layout read back by an independent reader (h5py), and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/validation/validate_run.hpp"
#include "support/cli.hpp"

namespace spacehil::validation {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

fs::path repo_root() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("spacehil_validate_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs a scenario (file or text) and returns the log path.
fs::path run_scenario(const fs::path& dir, const std::string& scenario, const std::string& name) {
  fs::path file = scenario;
  if (scenario.find('\n') != std::string::npos) {
    file = dir / (name + ".yaml");
    std::ofstream(file) << scenario;
  }
  const auto r = test::run_cli("run '" + file.string() + "' --out '" + dir.string() + "' --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir / (name + ".h5");
}

nlohmann::json summary(const ValidationResult& r) { return nlohmann::json::parse(r.summary_json); }

struct Runs {
  fs::path dir = temp_dir("runs");
  fs::path ideal = run_scenario(dir, (repo_root() / "scenarios/ideal.yaml").string(), "ideal");
  fs::path paper = run_scenario(dir, (repo_root() / "scenarios/paper.yaml").string(), "paper");
};
Runs& runs() {
  static Runs r;
  return r;
}

TEST(Validate, IdealTestbedRunAgreesWithTheSimulation) {
  const ValidationResult r = validate_run(io::read_run_log(runs().ideal.string()));
  const auto s = summary(r);
  const double ee_pos = s["verdict"]["ee_position_max_m"], ee_rot = s["verdict"]["ee_rotation_max_rad"],
               sat_rot = s["verdict"]["sat_rotation_max_rad"];
  std::printf("[validate] ideal: ee %.4f mm %.4f deg, satellite %.4f deg, momentum %.2e\n", ee_pos * 1e3,
              ee_rot / kDeg, sat_rot / kDeg, s["free_floating"]["momentum_max"].get<double>());
  EXPECT_LT(ee_pos, 0.5e-3);
  EXPECT_LT(ee_rot, 0.05 * kDeg);
  EXPECT_LT(sat_rot, 0.05 * kDeg);
  // Zero momentum, to the integrator's accuracy (BS3 conserves it only to O(h^3)).
  EXPECT_LT(s["free_floating"]["momentum_max"].get<double>(), 1e-5);
  // The simulation drove 20 s on the 5 ms grid, from the log's first to last sample.
  EXPECT_EQ(r.free_floating.sim.sim.t.size(), 4001u);
  EXPECT_NEAR(r.free_floating.sim.sim.t.back(), 20.0, 1e-9);
  // The paper's polynomial cannot follow the run's fast start: errors of degrees, as in figure 9.
  const auto poly = s["approximation"]["polynomial"]["max_abs_rad"].get<std::vector<double>>();
  EXPECT_GT(*std::max_element(poly.begin(), poly.end()), 3.0 * kDeg);
  EXPECT_GT(s["free_floating_polynomial"]["ee_position_max_m"].get<double>(), 10 * ee_pos);
  // An ideal robot measures no torques, and the summary says so rather than comparing zeros.
  EXPECT_FALSE(s["torque"]["measured"].get<bool>());
}

TEST(Validate, NoiseAndDelayMakeTheDifferencesGrowAndTheSummarySaysSo) {
  std::ifstream in(repo_root() / "scenarios/paper.yaml");
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto replace = [&](const std::string& a, const std::string& b) {
    const auto p = yaml.find(a);
    ASSERT_NE(p, std::string::npos) << a;
    yaml.replace(p, a.size(), b);
  };
  replace("name: paper", "name: paper_noisy");
  replace("encoder_noise_std_deg: 0", "encoder_noise_std_deg: 0.02");
  replace("command_delay_cycles: 0", "command_delay_cycles: 5");
  const fs::path noisy = run_scenario(runs().dir, yaml, "paper_noisy");
  // Baseline: the ideal test-bed (no noise, no delay, no servo dynamics).
  const auto clean = summary(validate_run(io::read_run_log(runs().ideal.string())));
  const ValidationResult rn = validate_run(io::read_run_log(noisy.string()));
  const auto dirty = summary(rn);
  const double c_pos = clean["verdict"]["ee_position_max_m"], d_pos = dirty["verdict"]["ee_position_max_m"];
  const double c_rot = clean["verdict"]["ee_rotation_max_rad"], d_rot = dirty["verdict"]["ee_rotation_max_rad"];
  std::printf("[validate] ee %.3f mm %.3f deg on the ideal test-bed, %.3f mm %.3f deg on the MuJoCo test-bed "
              "with 0.02 deg encoder noise and 5 ms command delay\n",
              c_pos * 1e3, c_rot / kDeg, d_pos * 1e3, d_rot / kDeg);
  EXPECT_GT(d_pos, c_pos);
  EXPECT_GT(d_rot, c_rot);
  EXPECT_TRUE(dirty["verdict"]["noise_injected"].get<bool>());
  EXPECT_TRUE(dirty["verdict"]["delay_injected"].get<bool>());
  EXPECT_FALSE(clean["verdict"]["noise_injected"].get<bool>());
  bool said = false;
  for (const auto& n : rn.notes) said |= n.find("measurement noise and injected delay") != std::string::npos;
  EXPECT_TRUE(said) << rn.summary_json;
  // The noise estimate recovers the injected encoder noise (0.02 deg).
  for (double sigma : dirty["approximation"]["noise_sigma_rad"].get<std::vector<double>>())
    EXPECT_NEAR(sigma, 0.02 * kDeg, 0.1 * 0.02 * kDeg);
}

// Without friction or noise the model torques are the test-bed's sensed torques, except within a
// few samples of the commanded velocity's jumps (the start from rest and the end of velocity
// limiting), which a C2 spline through 1 kHz samples cannot follow.
TEST(Validate, TorqueAnalysisReproducesTheTestbedTorques) {
  const io::RunLog log = io::read_run_log(runs().paper.string());
  const ValidationResult r = validate_run(log);
  const auto& d = r.torque.diff;
  const std::vector<double>& faults = log.scalar("faults");
  std::vector<double> jumps = {0.0};  // velocity limiting switching on or off
  for (std::size_t k = 1; k < faults.size(); ++k)
    if ((static_cast<unsigned>(faults[k]) & 16u) != (static_cast<unsigned>(faults[k - 1]) & 16u))
      jumps.push_back(r.t_log[k]);
  std::vector<double> all;
  double worst_away = 0.0;
  for (Eigen::Index k = 0; k < d.rows(); ++k) {
    const double e = d.row(k).cwiseAbs().maxCoeff();
    all.push_back(e);
    bool near_jump = false;
    for (double tj : jumps) near_jump |= std::abs(r.t_log[static_cast<std::size_t>(k)] - tj) < 0.02;
    if (!near_jump) worst_away = std::max(worst_away, e);
  }
  std::sort(all.begin(), all.end());
  const double p50 = all[all.size() / 2], p99 = all[all.size() * 99 / 100];
  std::printf("[validate] torques: |measured - ID| p50 %.2e, p99 %.2e, max away from %zu command jumps %.3f N m\n",
              p50, p99, jumps.size(), worst_away);
  EXPECT_LT(p50, 1e-3);
  EXPECT_LT(p99, 0.05);
  EXPECT_LT(worst_away, 0.5);
  EXPECT_LT((r.torque.tau_mujoco - r.torque.tau_id).cwiseAbs().maxCoeff(), 1e-9);
  // The friction model adds what this sensor does not see (it sits between friction and link).
  ASSERT_TRUE(r.torque.diff_friction.has_value());
  EXPECT_GT(r.torque.diff_friction->cwiseAbs().maxCoeff(), 0.05);
}

// A capture (docs/capture.md): after the grasp the system carries the target's momentum and
// the target as a payload. Validation simulates the servicer alone up to the grasp and the
// servicer + welded target with that momentum after it; on the ideal robot the simulation then
// agrees with the HIL log as closely as on a paper run, while the zero-momentum simulation of
// the bare servicer (the paper's assumption) departs by degrees. Independent checks: the logged
// momentum (eq. 6 of the capture's own at each state) is conserved after the grasp, and the
// simulated state keeps the logged momentum.
TEST(Validate, CaptureRunUsesTheMomentumAndPayloadAfterTheGrasp) {
  const fs::path dir = temp_dir("capture");
  // A slow detumble (1 deg/s^2), so that the stack moves for a few seconds after the grasp.
  std::ifstream in(repo_root() / "scenarios/capture/major_axis_spin.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("\ncapture:\n");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 10, "  joint_deceleration_deg_s2: 1\n");
  const fs::path path = run_scenario(dir, text, "capture_major_axis_spin");
  const io::RunLog log = io::read_run_log(path.string());
  ValidationOptions o;
  o.polynomial_simulation = false;
  const ValidationResult r = validate_run(log, o);
  const auto s = summary(r);
  ASSERT_TRUE(s["free_floating"].contains("grasp")) << r.summary_json;
  const double t_grasp = s["free_floating"]["grasp"]["t_s"];
  const auto h_grasp = s["free_floating"]["grasp"]["momentum"].get<std::vector<double>>();
  const double h_norm = std::hypot(std::hypot(h_grasp[0], h_grasp[1], h_grasp[2]),
                                   std::hypot(h_grasp[3], h_grasp[4], h_grasp[5]));
  ASSERT_GT(h_norm, 1e-3);
  // The logged momentum after the grasp stays the grasp's (conservation in the HIL run).
  const Eigen::MatrixXd& h_log = log.array("momentum");
  double drift = 0.0;
  for (Eigen::Index k = 0; k < h_log.rows(); ++k) {
    if (r.t_log[static_cast<std::size_t>(k)] < t_grasp) continue;
    for (int j = 0; j < 6; ++j) drift = std::max(drift, std::abs(h_log(k, j) - h_grasp[static_cast<std::size_t>(j)]));
  }
  EXPECT_LT(drift, 1e-6 * h_norm);
  // The simulation keeps it too (to the 3rd-order integrator's accuracy).
  EXPECT_LT(s["free_floating"]["momentum_max"].get<double>(), 1e-5 * h_norm);
  const double ee_pos = s["verdict"]["ee_position_max_m"], sat_rot = s["verdict"]["sat_rotation_max_rad"];
  std::printf("[validate] capture: grasp at %.3f s, |h| %.3g, ee %.4f mm, satellite %.4f deg\n", t_grasp, h_norm,
              ee_pos * 1e3, sat_rot / kDeg);
  EXPECT_LT(ee_pos, 1e-3);
  EXPECT_LT(sat_rot, 0.05 * kDeg);
  // The paper's zero-momentum simulation of the bare servicer over the whole run does not.
  SmoothingSplineTrajectory spline(r.t_log, r.theta_measured, [] {
    SplineOptions so;
    so.cutoff_hz = 10.0;
    return so;
  }());
  SatellitePose initial;
  initial.r_s_ine = log.array("r_s_ine").row(0).transpose();
  const Eigen::MatrixXd& q0 = log.array("q_ine_sat");
  initial.R_ine_sat = Eigen::Quaterniond(q0(0, 0), q0(0, 1), q0(0, 2), q0(0, 3)).normalized().toRotationMatrix();
  const auto naive = simulate_free_floating(r.scenario.system, spline, initial, r.t_log.front(), r.t_log.back());
  const Eigen::Index last = static_cast<Eigen::Index>(naive.sim.t.size()) - 1;
  const Eigen::Quaterniond qn(naive.sim.q_ine_sat(last, 0), naive.sim.q_ine_sat(last, 1), naive.sim.q_ine_sat(last, 2),
                              naive.sim.q_ine_sat(last, 3));
  const Eigen::Index end = q0.rows() - 1;
  const Eigen::Quaterniond ql(q0(end, 0), q0(end, 1), q0(end, 2), q0(end, 3));
  const double naive_rot = Eigen::AngleAxisd(qn.conjugate() * ql.normalized()).angle();
  std::printf("[validate] capture, zero-momentum bare servicer: satellite %.3f deg at the end\n", naive_rot / kDeg);
  EXPECT_GT(naive_rot, 20.0 * sat_rot);
}

TEST(Validate, FileLayoutReadsBackWithH5py) {
  const fs::path out = runs().dir / "paper.validation.h5";
  const auto r = test::run_cli("validate '" + runs().paper.string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(out.string()), std::string::npos) << r.out;
  const fs::path script = runs().dir / "check.py";
  std::ofstream(script) << R"(import sys, json, h5py
f = h5py.File(sys.argv[1], 'r')
s = json.loads(f.attrs['summary_json'])
need = ['approximation/t', 'approximation/theta_measured', 'approximation/polynomial/error',
        'approximation/spline/ddtheta', 'approximation/noise_sigma', 'free_floating/t',
        'free_floating/tau_drive', 'free_floating/sim/r_ee_ine', 'free_floating/hil/Theta_s_ine',
        'free_floating/diff/ee_rotation_angle', 'torque/tau_id', 'torque/tau_mujoco',
        'torque/tau_measured', 'torque/diff', 'torque/peaks/t', 'torque/period']
for n in need:
    assert n in f, n
    assert 'unit' in f[n].attrs and 'description' in f[n].attrs, n
N = f['approximation/t'].shape[0]
K = f['free_floating/t'].shape[0]
assert f['approximation/polynomial/error'].shape == (N, 7)
assert f['free_floating/diff/r_ee_ine'].shape == (K, 3)
d = f['free_floating/sim/r_ee_ine'][:] - f['free_floating/hil/r_ee_ine'][:]
assert abs(abs(d).max() - s['free_floating']['ee_position_max_m']) < 1e-3 or abs(d).max() <= s['free_floating']['ee_position_max_m'] + 1e-12
assert abs(abs(f['torque/diff'][:]).max(axis=0) - s['torque']['diff']['max_abs_Nm']).max() < 1e-12
print('ok', N, K)
)";
  EXPECT_EQ(std::system(("/usr/bin/python3 '" + script.string() + "' '" + out.string() + "'").c_str()), 0);
}

// An emulation run is validated against the same system simulated in microgravity (one MuJoCo
// model with the mock-up, no robot, no loop): at no delay the emulated contact is that
// system's to a fraction of a millimetre; at 25 ms each way the naive emulation departs by
// centimetres and ends with thousands of times the pure kinetic energy (docs/emulation.md).
// h5py recomputes the distances from the run log and the file's pure trajectory.
TEST(Validate, EmulationRunIsComparedWithThePureSimulationInMicrogravity) {
  const fs::path dir = temp_dir("emulation");
  const fs::path scen = repo_root() / "scenarios/emulation";
  const fs::path good = run_scenario(dir, (scen / "contact_mockup.yaml").string(), "emulation_contact_mockup");
  const fs::path naive = run_scenario(dir, (scen / "contact_delay25_naive.yaml").string(), "emulation_contact_delay25_naive");
  const auto v = test::run_cli("validate '" + good.string() + "'");
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(v.out.find("emulation - pure simulation in microgravity (with the mock-up's contact)"),
            std::string::npos) << v.out;
  const ValidationResult rg = validate_run(io::read_run_log(good.string()));
  const ValidationResult rn = validate_run(io::read_run_log(naive.string()));
  ASSERT_TRUE(rg.emulation && rn.emulation);
  const EmulationComparison& g = *rg.emulation;
  const EmulationComparison& b = *rn.emulation;
  std::printf("[validate] emulation vs pure: delay 0 %.3f mm (force %.1f N), 25 ms naive %.2f mm, "
              "kinetic energy at the end %.3g J vs %.3g J\n", g.ee_distance_max * 1e3, g.peak_force_pure,
              b.ee_distance_max * 1e3, b.kinetic_energy_emulated.back(), b.kinetic_energy_pure.back());
  EXPECT_EQ(g.t.size(), 2001u);  // every record of the 2 s run
  // The robot's clock does not pair the records: FRI stamps jitter (1.9e-7 s seen over
  // loopback) and a skipped message puts `t` a period ahead, while the emulation steps once per
  // cycle. The same log with such a clock compares the same records to the same numbers.
  io::RunLog jittered = io::read_run_log(good.string());
  std::vector<double>& t = jittered.scalars.at("t");
  for (std::size_t k = 0; k < t.size(); ++k) t[k] += 2e-7 * std::sin(0.37 * static_cast<double>(k)) + (k > 1000 ? 1e-3 : 0.0);
  const EmulationComparison gj = compare_emulation_with_reference(jittered, rg.scenario);
  ASSERT_EQ(gj.t.size(), g.t.size());
  EXPECT_EQ(gj.ee_distance, g.ee_distance);
  EXPECT_EQ(gj.t, g.t);
  EXPECT_GT(g.peak_force_pure, 5.0) << "the pure simulation should touch the mock-up";
  EXPECT_LT(g.ee_distance_max, 0.5e-3);
  EXPECT_GT(b.ee_distance_max, 10e-3);
  EXPECT_GT(b.kinetic_energy_emulated.back(), 100.0 * b.kinetic_energy_pure.back());
  EXPECT_NE(summary(rn)["verdict"]["notes"].dump().find("emulation vs the pure simulation"), std::string::npos);
  const fs::path script = dir / "check_emulation.py";
  std::ofstream(script) << R"(import sys, json, h5py, numpy as np
log = h5py.File(sys.argv[1], 'r')
f = h5py.File(sys.argv[2], 'r')
g = f['emulation_reference']
for n in ['t', 'theta_emulated', 'theta_pure', 'r_ee_pure_ine', 'ee_distance', 'joint_error',
          'normal_force_pure', 'kinetic_energy_emulated', 'kinetic_energy_pure']:
    assert 'unit' in g[n].attrs and 'description' in g[n].attrs, n
# Every record, by its cycle (the robot's clock `t` may jitter; the emulation steps per cycle).
assert g['t'].shape[0] == log['cycle'].shape[0]
T = g['t'][1] - g['t'][0]
assert np.abs(g['t'][:] - log['cycle'][:] * T).max() < 1e-12
idx = np.arange(log['cycle'].shape[0])
r_ee = log['r_ee_ine'][:][idx]
d = np.linalg.norm(r_ee - g['r_ee_pure_ine'][:], axis=1)
assert np.abs(d - g['ee_distance'][:]).max() < 1e-15, np.abs(d - g['ee_distance'][:]).max()
th = log['theta_emulated'][:][idx]
assert np.abs(np.abs(th - g['theta_pure'][:]).max(axis=1) - g['joint_error'][:]).max() < 1e-15
s = json.loads(f.attrs['summary_json'])['emulation_reference']
assert abs(d.max() - s['ee_distance_max_m']) < 1e-15 and abs(d[-1] - s['ee_distance_final_m']) < 1e-15
print('ok', len(d), d.max())
)";
  write_validation_file(rn, validation_path_for(naive.string()));
  EXPECT_EQ(std::system(("/usr/bin/python3 '" + script.string() + "' '" + naive.string() + "' '" +
                         validation_path_for(naive.string()) + "'").c_str()), 0);
}

TEST(Validate, BadLogsGetAClearErrorAndExitCode2) {
  const fs::path dir = temp_dir("bad");
  const fs::path junk = dir / "junk.h5";
  std::ofstream(junk) << "this is not an HDF5 file";
  auto r = test::run_cli("validate '" + junk.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("junk.h5"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("terminate"), std::string::npos);
  // A truncated copy of a real log (a copy cut short) still names the file.
  const fs::path cut = dir / "cut.h5";
  {
    std::ifstream src(runs().paper, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, 4000);
  }
  r = test::run_cli("validate '" + cut.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cut.h5"), std::string::npos) << r.err;
  r = test::run_cli("validate '" + (dir / "missing.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.h5"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace spacehil::validation
