// `spacehil run` end to end through the built binary: exit codes, the log it writes (read
// back with the run-log reader), determinism, bad input named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/experiment/run_experiment.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "support/cli.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code;
  std::string output;
};

// `spacehil run <args>`, stdout and stderr together.
Result sh(const std::string& args) {
  const spacehil::test::CliRun r = spacehil::test::run_cli("run " + args);
  return {r.exit_code, r.out + r.err};
}

fs::path repo_root() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("spacehil_cli_run_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(CliRun, IdealScenarioCompletesAndWritesALog) {
  const fs::path out = temp_dir("ideal");
  const Result r = sh((repo_root() / "scenarios/ideal.yaml").string() + " --out " + out.string() +
                      " --duration 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("status            completed"), std::string::npos) << r.output;
  const spacehil::io::RunLog log = spacehil::io::read_run_log((out / "ideal.h5").string());
  EXPECT_TRUE(log.complete);
  EXPECT_EQ(log.records, 2001u);
  EXPECT_EQ(log.n_joints, 7);
  // The end effector approached the target: error shrinks like exp(-t) over 2 s.
  const Eigen::MatrixXd& e = log.array("error");
  EXPECT_LT(e.row(2000).head(3).norm(), 0.2 * e.row(0).head(3).norm());
  EXPECT_GT(log.summary.at("satellite_drift"), 1e-3);
  EXPECT_FALSE(log.scenario_yaml.empty());
}

TEST(CliRun, SameSeedSameLog) {
  const fs::path a = temp_dir("det_a"), b = temp_dir("det_b");
  const std::string sc = (repo_root() / "scenarios/paper_latency.yaml").string();
  ASSERT_EQ(sh(sc + " --out " + a.string() + " --duration 3 --quiet").code, 0);
  ASSERT_EQ(sh(sc + " --out " + b.string() + " --duration 3 --quiet").code, 0);
  const auto la = spacehil::io::read_run_log((a / "paper_latency.h5").string());
  const auto lb = spacehil::io::read_run_log((b / "paper_latency.h5").string());
  for (const char* name : {"theta_measured", "tau_measured", "r_s_ine", "r_ee_ine", "dtheta_desired"})
    EXPECT_EQ(la.array(name), lb.array(name)) << name;
  EXPECT_EQ(la.scalar("faults"), lb.scalar("faults"));
}

TEST(CliRun, BadInputExitsTwoAndNamesTheProblem) {
  const fs::path out = temp_dir("bad");
  const fs::path bad = out / "bad.yaml";
  {
    std::FILE* f = std::fopen(bad.c_str(), "w");
    std::fputs("name: bad\ncontroller:\n  K_v: [1, 1]\n", f);
    std::fclose(f);
  }
  Result r = sh(bad.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("controller.K_v"), std::string::npos) << r.output;
  r = sh((out / "missing.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.yaml"), std::string::npos) << r.output;
}

TEST(CliRun, CtrlCStopsSafelyAndLeavesAClosedLog) {
  const fs::path out = temp_dir("sigint");
  // 60 s of simulated MuJoCo test-bed paced in real time (after the 1 s bare reference loop);
  // SIGINT after 3.5 s (a loaded machine starts slowly: at least 0.2 s of the run must be logged).
  const spacehil::test::CliRun r = spacehil::test::run_cli("run --realtime --duration 60 --quiet --out " +
                                                           out.string() + " & pid=$!; sleep 3.5; kill -INT $pid; wait $pid");
  EXPECT_EQ(r.exit_code, 130) << r.out << r.err;
  EXPECT_NE(r.out.find("status            interrupted"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bare sleep loop   p50"), std::string::npos) << r.out;  // the reference
  const spacehil::io::RunLog log = spacehil::io::read_run_log((out / "paper.h5").string());
  EXPECT_TRUE(log.complete);  // closed cleanly by the run, not only flushed
  EXPECT_GT(log.records, 200u);
  EXPECT_LT(log.records, 10000u);
}

TEST(CliRun, FileArmScenarioConvergesAndItsLogStandsAlone) {
  const fs::path out = temp_dir("file_arm");
  const fs::path scenario = repo_root() / "scenarios/file_arm.yaml";
  const Result r = sh(scenario.string() + " --out " + out.string() + " --duration 3 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const spacehil::io::RunLog log = spacehil::io::read_run_log((out / "file_arm.h5").string());
  EXPECT_TRUE(log.complete);
  EXPECT_EQ(log.n_joints, 6);
  EXPECT_EQ(log.records, 3001u);
  // Position and orientation error fall every second, to below a fifth in 3 s (exp(-3) = 0.05
  // for K = 1 on the ideal test-bed).
  const Eigen::MatrixXd& e = log.array("error");
  for (int part : {0, 3}) {
    double previous = e.row(0).segment(part, 3).norm();
    ASSERT_GT(previous, 0.05) << part;  // the target is not where the arm starts
    for (int row = 1000; row <= 3000; row += 1000) {
      const double now = e.row(row).segment(part, 3).norm();
      EXPECT_LT(now, 0.7 * previous) << "error part " << part << " at row " << row;
      previous = now;
    }
    EXPECT_LT(previous, 0.2 * e.row(0).segment(part, 3).norm()) << part;
  }
  // The log's scenario needs no URDF file: it loads with the arm embedded.
  const spacehil::Scenario original = spacehil::io::load_scenario_file(scenario.string());
  const spacehil::Scenario logged =
      spacehil::io::load_scenario_string(log.scenario_yaml, (out / "elsewhere.yaml").string());
  EXPECT_EQ(logged.arm_source.kind, spacehil::ArmSourceKind::Urdf);
  EXPECT_EQ(logged.arm_source.urdf_text, original.arm_source.urdf_text);
  ASSERT_EQ(logged.system.arm.n, 6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(logged.system.arm.links[i].p_parent_link, original.system.arm.links[i].p_parent_link);
    EXPECT_EQ(logged.system.arm.links[i].inertia.I_com_F,
              original.system.arm.links[i].inertia.I_com_F);
  }
}

namespace {
// A tmpfs of `size` mounted on a fresh folder for the test's life; skipped where mounting is
// not permitted (not root).
struct SmallFileSystem {
  fs::path dir;
  bool mounted = false;
  explicit SmallFileSystem(const std::string& size) : dir(temp_dir("small_fs_" + size)) {
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
  }
  ~SmallFileSystem() {
    if (mounted) ::umount(dir.c_str());
    fs::remove_all(dir);
  }
};
}  // namespace

TEST(CliRun, ALogThatCannotFitIsRefusedBeforeAnythingMovesAndOneThatMayNotIsWarnedOf) {
  {
    const SmallFileSystem small("2m");
    if (!small.mounted) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
    // The paper's 20 s log: 20001 records, 23.4 MB before compression (1168 B per record, the
    // capture and emulation columns included).
    const spacehil::test::CliRun r =
        spacehil::test::run_cli("run --quiet --out " + small.dir.string());
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("not enough space"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("23.4 MB"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" MB free"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(small.dir)) << "no log, no run";
  }
  // 16 MB: less than the uncompressed bound, more than the compressed log needs.
  const SmallFileSystem medium("16m");
  const spacehil::test::CliRun r =
      spacehil::test::run_cli("run --quiet --out " + medium.dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: the log may not fit"), std::string::npos) << r.err;
  const spacehil::io::RunLog log = spacehil::io::read_run_log((medium.dir / "paper.h5").string());
  EXPECT_TRUE(log.complete);
  EXPECT_EQ(log.records, 20001u);
}

// The URDF-tree examples (spacecraft as root): every end effector the task drives reaches its
// target, computed from the logged joints and satellite pose by forward kinematics of the
// logged scenario, which loads without the URDF file.
class CliTreeExample : public ::testing::TestWithParam<std::string> {};

TEST_P(CliTreeExample, EveryDrivenEndEffectorConvergesAndTheLogStandsAlone) {
  const std::string name = GetParam();
  const fs::path out = temp_dir(name);
  const fs::path scenario = repo_root() / "scenarios" / (name + ".yaml");
  const Result r = sh(scenario.string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const spacehil::io::RunLog log = spacehil::io::read_run_log((out / (name + ".h5")).string());
  ASSERT_TRUE(log.complete);
  const spacehil::Scenario sc =
      spacehil::io::load_scenario_string(log.scenario_yaml, (out / "elsewhere.yaml").string());
  const spacehil::Scenario original = spacehil::io::load_scenario_file(scenario.string());
  EXPECT_TRUE(sc.arm_source.satellite_from_file());
  EXPECT_EQ(sc.arm_source.kind, original.arm_source.kind);
  EXPECT_EQ(sc.system.satellite.mass, original.system.satellite.mass);
  EXPECT_EQ(sc.system.satellite.I_com_sat, original.system.satellite.I_com_sat);
  EXPECT_EQ(sc.controller.task_n_ee, original.controller.task_n_ee);
  EXPECT_EQ(sc.controller.active_joints, original.controller.active_joints);
  const int n = sc.system.arm.n;
  ASSERT_EQ(log.n_joints, n);
  const Eigen::MatrixXd& theta = log.array("theta_measured");
  const Eigen::MatrixXd& r_s = log.array("r_s_ine");
  const Eigen::MatrixXd& q = log.array("q_ine_sat");
  auto ee_errors = [&](Eigen::Index row) {
    spacehil::SatellitePose pose;
    pose.r_s_ine = r_s.row(row).transpose();
    pose.R_ine_sat =
        Eigen::Quaterniond(q(row, 0), q(row, 1), q(row, 2), q(row, 3)).normalized().toRotationMatrix();
    spacehil::VectorJ th(n);
    for (int i = 0; i < n; ++i) th[i] = theta(row, i);
    spacehil::Data d(sc.system);
    spacehil::forward_kinematics(sc.system, d, pose, th);
    std::vector<double> e;
    for (int t = 0; t < sc.controller.task_n_ee; ++t) {
      const int k = sc.controller.task_ee[static_cast<std::size_t>(t)];
      e.push_back((d.ee[k].r_ee_ine - sc.target(k).r_ee_des_ine).norm());
    }
    return e;
  };
  const std::vector<double> first = ee_errors(0), last = ee_errors(log.records - 1);
  for (std::size_t t = 0; t < first.size(); ++t) {
    EXPECT_GT(first[t], 0.1) << "end effector " << t << " starts at its target";
    EXPECT_LT(last[t], 0.01 * first[t]) << "end effector " << t;
  }
  // Held joints do not move.
  for (int i = 0; i < n; ++i)
    if (!(sc.controller.active_joints >> i & 1u))
      EXPECT_EQ(theta(log.records - 1, i), theta(0, i)) << sc.system.arm.links[i].joint_name;
  // With a hardware_arm the test-bed moves that chain only: its joints have torque sensors
  // (gravity holds them), the ideal joints report none.
  EXPECT_EQ(sc.hardware_ee, original.hardware_ee);
  if (sc.hardware_ee >= 0) {
    const Eigen::MatrixXd& tau = log.array("tau_measured");
    for (int i = 0; i < n; ++i) {
      const bool on_robot =
          sc.system.arm.supports(i, sc.system.arm.end_effectors[sc.hardware_ee].link);
      const double peak = tau.col(i).cwiseAbs().maxCoeff();
      if (on_robot) {
        EXPECT_GT(peak, 1e-3) << sc.system.arm.links[i].joint_name;
      } else {
        EXPECT_EQ(peak, 0.0) << sc.system.arm.links[i].joint_name;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, CliTreeExample,
                         ::testing::Values("two_arm_servicer", "large_spacecraft",
                                           "mjcf_servicer", "two_arm_hil"));
namespace {
// `spacehil ARGS` in a child process (stdout and stderr to /dev/null); its exit code and its
// peak resident set (getrusage's ru_maxrss of that child alone, kB).
struct PeakRss {
  int exit_code = -1;
  long max_rss_kb = 0;
};
PeakRss peak_rss_of(const std::vector<std::string>& args) {
  std::vector<std::string> argv_s{SPACEHIL_CLI};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  PeakRss r;
  int status = 0;
  rusage usage{};
  if (pid > 0 && ::wait4(pid, &status, 0, &usage) == pid) {
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.max_rss_kb = usage.ru_maxrss;
  }
  return r;
}

// Nearest-rank percentile of the samples (exact, sorting them all).
double exact_percentile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double rank = std::max(1.0, std::ceil(q * static_cast<double>(x.size())));
  return x[std::min(x.size(), static_cast<std::size_t>(rank)) - 1];
}
}  // namespace

// Issue 17: what a run costs must not grow with its length. The same scenario for 20 s and
// 10 minutes of simulated time (600 001 records, every one logged): the longer run's peak RSS
// within 4 MB of the shorter's. It fails if the loop kept a sample per cycle (16 B: 9.6 MB) or
// the writer let HDF5's caches grow with the file (20 MB with HDF5's default chunk caches).
TEST(CliRun, PeakMemoryOfATenMinuteRunIsWithinAFewMegabytesOfA20SecondOne) {
  const std::string scenario = (repo_root() / "scenarios/ideal.yaml").string();
  std::map<int, long> rss;
  for (const int duration : {20, 600}) {
    const fs::path out = temp_dir("rss_" + std::to_string(duration));
    const PeakRss r = peak_rss_of({"run", scenario, "--duration", std::to_string(duration),
                                   "--out", out.string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << duration << " s";
    const spacehil::io::RunLog log = spacehil::io::read_run_log((out / "ideal.h5").string());
    EXPECT_TRUE(log.complete);
    EXPECT_EQ(log.records, static_cast<std::size_t>(duration) * 1000 + 1) << "every cycle logged";
    EXPECT_EQ(log.numbers.at("dropped_count"), 0.0);
    rss[duration] = r.max_rss_kb;
    fs::remove_all(out);
  }
  std::cout << "[ measure  ] peak RSS: 20 s run " << rss[20] / 1000.0 << " MB, 600 s run "
            << rss[600] / 1000.0 << " MB\n";
  EXPECT_LT(rss[600] - rss[20], 4000) << "kB";
}

// The summary's percentiles come from bounded histograms (util/log_histogram.hpp): against the
// exact nearest-rank percentiles of the compute times the same run logged, cycle by cycle
// (float32: rounding keeps the order, so the exact ones are those of the logged values).
TEST(CliRun, SummaryPercentilesAgreeWithTheExactOnesOfTheRecordedSamples) {
  const fs::path out = temp_dir("quantiles");
  const Result r = sh((repo_root() / "scenarios/ideal.yaml").string() + " --out " + out.string() +
                      " --duration 5 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const spacehil::io::RunLog log = spacehil::io::read_run_log((out / "ideal.h5").string());
  ASSERT_EQ(log.records, 5001u);
  const std::vector<double>& x = log.scalar("compute_time");
  const double f32 = 1e-7;  // float32's relative rounding, both ways
  for (const auto& [q, key] : {std::pair{0.5, "compute_p50"}, std::pair{0.99, "compute_p99"}}) {
    const double exact = exact_percentile(x, q), got = log.summary.at(key);
    EXPECT_GE(got, exact * (1 - f32)) << key;
    EXPECT_LE(got, exact * 1.02 * (1 + f32)) << key << ": the stated error bound is +2 %";
  }
  EXPECT_NEAR(log.summary.at("compute_max"), *std::max_element(x.begin(), x.end()),
              f32 * log.summary.at("compute_max"));
}

// output.log_every: every k-th cycle only (cycles 0, k, 2k, ...), the estimate before the run
// counting those; the shipped hour-long scenario uses it.
TEST(CliRun, LogEveryKeepsEveryKthCycle) {
  const fs::path out = temp_dir("log_every");
  const fs::path scenario = repo_root() / "scenarios/paper_hour.yaml";
  const Result r = sh(scenario.string() + " --out " + out.string() + " --duration 3 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const spacehil::Scenario sc = spacehil::io::load_scenario_file(scenario.string());
  ASSERT_EQ(sc.output.log_every, 10);
  EXPECT_EQ(sc.duration, 3600.0);
  const spacehil::io::RunLog log = spacehil::io::read_run_log((out / "paper_hour.h5").string());
  EXPECT_TRUE(log.complete);
  ASSERT_EQ(log.records, 301u);
  const std::vector<double>& cycle = log.scalar("cycle");
  const std::vector<double>& t = log.scalar("t");
  for (std::size_t i = 0; i < log.records; ++i) {
    EXPECT_EQ(cycle[i], 10.0 * static_cast<double>(i)) << i;
    EXPECT_NEAR(t[i], 0.01 * static_cast<double>(i), 1e-9) << i;
  }
  // The hour the scenario plans, before anything moves: 360 001 records.
  spacehil::Scenario hour = sc;
  hour.output.directory = out.string();
  const spacehil::LogSpace space = spacehil::check_log_space(hour);
  EXPECT_EQ(space.records, 360001u);
}
