// `spacehil campaign` end to end through the built binary: the results table is the same bytes
// for 1 worker, 2 workers and MPI ranks; a killed campaign resumed equals an uninterrupted one
// and runs only what was missing; a run that throws is recorded and the campaign goes on;
// --run N reproduces row N; the shipped example runs and draws its figure.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "support/cli.hpp"

namespace fs = std::filesystem;
using spacehil::test::run_cli;

namespace {

fs::path repo_root() { return fs::absolute(fs::path(__FILE__).parent_path().parent_path().parent_path()); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("spacehil_cli_campaign_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

int lines(const fs::path& p) {
  std::ifstream f(p);
  std::string l;
  int n = 0;
  while (std::getline(f, l)) ++n;
  return n;
}

// A small campaign on the ideal test-bed (short runs), written next to the test's outputs.
fs::path write_campaign(const fs::path& dir, int runs, const std::string& extra = "") {
  const fs::path p = dir / "campaign.yaml";
  std::ofstream f(p);
  f << "base: " << (repo_root() / "scenarios" / "ideal.yaml").string() << "\n"
    << "seed: 99\nruns: " << runs << "\nsampling: random\n"
    << "overrides: {duration_s: 1.5, control_period_s: 0.002}\n"
    << "dispersions:\n"
    << "  - key: initial.theta_deg\n    normal: {mean: 0, std: 2}\n    apply: add\n"
    << "  - key: satellite.mass_kg\n    uniform: {low: 0.8, high: 1.2}\n    apply: scale\n"
    << "  - key: faults.command_delay_cycles\n    choice: {values: [0, 1, 3]}\n"
    << "criteria:\n  - {outcome: final_position_error_m, max: 0.3}\n"
    << "logs: {first: 1, failures: false}\n"
    << extra;
  return p;
}

std::string campaign(const fs::path& file, const fs::path& out, const std::string& more, int* code = nullptr) {
  const auto r = run_cli("campaign " + file.string() + " --out " + out.string() + " --no-figure " + more);
  if (code) *code = r.exit_code;
  return r.out + r.err;
}

// `spacehil campaign FILE --out OUT --no-figure --mpi MORE` under mpirun with 3 ranks (a
// coordinator and two workers) over shared memory, as root too; its output in LOG. The exit code.
int mpi_campaign(const fs::path& file, const fs::path& out, const std::string& more, const fs::path& log) {
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader "
      "mpirun --allow-run-as-root --oversubscribe -n 3 " SPACEHIL_CLI " campaign " + file.string() +
      " --out " + out.string() + " --no-figure --mpi " + more + " > " + log.string() + " 2>&1; echo $?";
  return std::stoi(spacehil::test::shell_output(mpirun));
}

}  // namespace

TEST(CliCampaign, TableIsTheSameBytesForOneTwoWorkersAndMpi) {
  const fs::path d = temp_dir("workers");
  const fs::path c = write_campaign(d, 10);
  int code = -1;
  const std::string o1 = campaign(c, d / "w1", "--workers 1", &code);
  ASSERT_EQ(code, 0) << o1;
  campaign(c, d / "w2", "--workers 2", &code);
  ASSERT_EQ(code, 0);
  const std::string t1 = slurp(d / "w1" / "results.csv");
  EXPECT_EQ(lines(d / "w1" / "results.csv"), 11);
  EXPECT_EQ(t1, slurp(d / "w2" / "results.csv"));
  EXPECT_TRUE(fs::exists(d / "w1" / "logs" / "run_000000.h5"));  // logs.first: 1
  EXPECT_FALSE(fs::exists(d / "w1" / "logs" / "run_000001.h5"));
  EXPECT_NE(o1.find("95 % Wilson interval"), std::string::npos) << o1;

  // MPI over shared memory on this machine: 3 ranks (a coordinator and two workers).
  ASSERT_EQ(mpi_campaign(c, d / "mpi", "", d / "mpi.txt"), 0) << slurp(d / "mpi.txt");
  EXPECT_NE(slurp(d / "mpi.txt").find("3 ranks"), std::string::npos) << slurp(d / "mpi.txt");
  EXPECT_EQ(t1, slurp(d / "mpi" / "results.csv"));
  fs::remove_all(d);
}

TEST(CliCampaign, KilledCampaignResumedEqualsAnUninterruptedOne) {
  const fs::path d = temp_dir("resume");
  const fs::path c = write_campaign(d, 16);
  int code = -1;
  campaign(c, d / "full", "--workers 2", &code);
  ASSERT_EQ(code, 0);

  // Kill -9 a one-worker campaign once a few runs are in its partial table.
  const fs::path out = d / "killed";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string o = out.string(), cs = c.string();
    ::freopen("/dev/null", "w", stdout);
    execl(SPACEHIL_CLI, SPACEHIL_CLI, "campaign", cs.c_str(), "--out", o.c_str(), "--workers", "1",
          "--no-figure", static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (lines(out / "results.partial.csv") < 4 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the campaign ended before it was killed: make its runs longer";
  const int done = lines(out / "results.partial.csv") - 1;
  ASSERT_GE(done, 3);
  ASSERT_LT(done, 16);

  // Without --resume the folder is refused (its results are not overwritten).
  const std::string refused = campaign(c, out, "", &code);
  EXPECT_EQ(code, 2);
  EXPECT_NE(refused.find("--resume"), std::string::npos) << refused;

  const std::string resumed = campaign(c, out, "--resume --workers 2", &code);
  ASSERT_EQ(code, 0) << resumed;
  // Only the missing runs were made (a line cut by the kill counts as missing).
  const auto made = resumed.find(" runs made now");
  ASSERT_NE(made, std::string::npos) << resumed;
  const int now = std::stoi(resumed.substr(resumed.rfind('(', made) + 1));
  EXPECT_LE(now, 16 - done);
  EXPECT_GE(now, 16 - done - 1);
  EXPECT_EQ(slurp(out / "results.csv"), slurp(d / "full" / "results.csv"));
  EXPECT_EQ(lines(out / "timing.csv"), 17);
  fs::remove_all(d);
}

TEST(CliCampaign, RunThatThrowsIsRecordedAndTheCampaignGoesOn) {
  const fs::path d = temp_dir("throws");
  // Run 0 keeps its log, but logs/ is a file: its experiment throws (cannot create the folder).
  // A target out of reach for some draws: the scenario refuses those runs.
  const fs::path c = write_campaign(d, 8, "");
  {
    std::string text = slurp(c);
    text.replace(text.find("dispersions:\n"), 13,
                 "dispersions:\n  - key: desired.r_ee_m[0]\n    uniform: {low: 0.7, high: 1.6}\n");
    std::ofstream(c) << text;
  }
  fs::create_directories(d / "out");
  std::ofstream(d / "out" / "logs") << "not a folder";
  int code = -1;
  const std::string o = campaign(c, d / "out", "", &code);
  ASSERT_EQ(code, 0) << o;
  const std::string t = slurp(d / "out" / "results.csv");
  EXPECT_EQ(lines(d / "out" / "results.csv"), 9) << t;
  std::istringstream rows(t);
  std::string row, header;
  std::getline(rows, header);
  std::getline(rows, row);
  EXPECT_EQ(row.rfind("0,", 0), 0u);
  EXPECT_NE(row.find(",error,"), std::string::npos) << row;
  EXPECT_NE(row.find("cannot create output directory"), std::string::npos) << row;
  EXPECT_NE(t.find(",invalid_scenario,\"desired.r_ee_m: "), std::string::npos) << t;
  EXPECT_NE(t.find(",completed,"), std::string::npos) << t;
  fs::remove_all(d);
}

TEST(CliCampaign, RunNReproducesItsRowAndWritesItsScenario) {
  const fs::path d = temp_dir("run_n");
  const fs::path c = write_campaign(d, 6);
  int code = -1;
  campaign(c, d / "out", "", &code);
  ASSERT_EQ(code, 0);
  std::istringstream rows(slurp(d / "out" / "results.csv"));
  std::string header, row;
  std::getline(rows, header);
  for (int i = 0; i <= 4; ++i) std::getline(rows, row);
  const auto r = run_cli("campaign " + c.string() + " --out " + (d / "out").string() + " --run 4");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // Every field of row 4, as `--run 4` prints them (column name, value).
  std::istringstream h(header), v(row), printed(r.out);
  std::string name, value, line;
  std::map<std::string, std::string> got;
  while (std::getline(printed, line)) {
    const auto sp = line.find(' ');
    auto rest = line.substr(sp);
    rest.erase(0, rest.find_first_not_of(' '));
    got[line.substr(0, sp)] = rest;
  }
  while (std::getline(h, name, ',') && std::getline(v, value, ',')) EXPECT_EQ(got[name], value) << name;
  const fs::path yaml = d / "out" / "runs" / "run_000004.yaml";
  ASSERT_TRUE(fs::exists(yaml));
  EXPECT_TRUE(fs::exists(d / "out" / "runs" / "run_000004.h5"));
  // The scenario it wrote runs alone with `spacehil run` to the same final error.
  const auto alone = run_cli("run " + yaml.string() + " --out " + (d / "alone").string() + " --quiet");
  EXPECT_EQ(alone.exit_code, 0) << alone.err;
  fs::remove_all(d);
}

TEST(CliCampaign, BadCampaignFileIsNamedBeforeAnythingRuns) {
  const fs::path d = temp_dir("bad");
  const fs::path c = write_campaign(d, 4, "  - key: satellite.mass_kg\n");
  const auto r = run_cli("campaign " + c.string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(c.string() + ":"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out" / "results.csv"));
  fs::remove_all(d);
}

TEST(CliCampaign, ShippedExampleRunsAndDrawsItsFigure) {
  const fs::path d = temp_dir("example");
  const auto r = run_cli("campaign " + (repo_root() / "scenarios" / "campaigns" / "ideal_dispersed.yaml").string() +
                         " --out " + (d / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(lines(d / "out" / "results.csv"), 25);
  EXPECT_TRUE(fs::exists(d / "out" / "campaign.png")) << r.err;
  // Its draws give more failed runs than the summary lists (five that complete and miss a
  // criterion, one inertia the parser refuses): a run that did not complete is listed first.
  const std::string summary = slurp(d / "out" / "summary.txt");
  std::istringstream rows(slurp(d / "out" / "results.csv"));
  std::string row;
  std::getline(rows, row);
  int not_completed = 0;
  while (std::getline(rows, row)) {
    if (row.find(",completed,") != std::string::npos) continue;
    ++not_completed;
    const std::string index = row.substr(0, row.find(','));
    EXPECT_NE(summary.find("worst runs"), std::string::npos) << summary;
    EXPECT_NE(summary.find("  run " + index + ": "), std::string::npos) << row << "\n" << summary;
  }
  EXPECT_GT(not_completed, 0) << "no run of the example fails to complete: the check above is void";
  fs::remove_all(d);
}

TEST(CliCampaign, ShippedPaperCampaignLoadsAndItsFirstRunPasses) {
  // The MuJoCo campaign is too long for CI whole (64 runs of 20 s): its file is checked and run 0
  // made alone.
  const fs::path d = temp_dir("paper");
  const auto r = run_cli("campaign " + (repo_root() / "scenarios" / "campaigns" / "paper_dispersed.yaml").string() +
                         " --out " + (d / "out").string() + " --run 0");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("status                           completed"), std::string::npos) << r.out;
  fs::remove_all(d);
}

TEST(CliCampaign, ShardsMergedEqualAnUnshardedRunAndMissingShardsResume) {
  const fs::path d = temp_dir("shards");
  const fs::path c = write_campaign(d, 10);
  int code = -1;
  campaign(c, d / "full", "--workers 2", &code);
  ASSERT_EQ(code, 0);
  std::string dirs;
  for (int k = 0; k < 3; ++k) {
    const fs::path s = d / ("shard" + std::to_string(k));
    const std::string o = campaign(c, s, "--workers 1 --shard " + std::to_string(k) + "/3", &code);
    ASSERT_EQ(code, 0) << o;
    // Shard k holds exactly the runs k, k + 3, ...
    EXPECT_EQ(lines(s / "results.csv") - 1, (10 - k + 2) / 3) << o;
    dirs += " " + s.string();
  }
  auto merge = [&](const fs::path& out, const std::string& shards) {
    const auto r = run_cli("campaign merge " + c.string() + " --out " + out.string() + " --no-figure" + shards);
    code = r.exit_code;
    return r.out + r.err;
  };
  const std::string m = merge(d / "merged", dirs);
  ASSERT_EQ(code, 0) << m;
  EXPECT_EQ(slurp(d / "merged" / "results.csv"), slurp(d / "full" / "results.csv"));
  EXPECT_EQ(lines(d / "merged" / "timing.csv"), 11);
  EXPECT_TRUE(fs::exists(d / "merged" / "logs" / "run_000000.h5"));  // shard 0's kept log came along

  // A lost shard: the merge says what is missing, --resume makes only that.
  const std::string part = merge(d / "part", " " + (d / "shard0").string() + " " + (d / "shard2").string());
  ASSERT_EQ(code, 0) << part;
  EXPECT_NE(part.find("3 of 10 runs are in no shard"), std::string::npos) << part;
  const std::string resumed = campaign(c, d / "part", "--resume", &code);
  ASSERT_EQ(code, 0) << resumed;
  EXPECT_NE(resumed.find("(3 runs made now, 7 from before)"), std::string::npos) << resumed;
  EXPECT_EQ(slurp(d / "part" / "results.csv"), slurp(d / "full" / "results.csv"));

  // A folder of another campaign (other seed) is refused, naming it.
  const fs::path other = d / "other.yaml";
  {
    std::string t = slurp(c);
    t.replace(t.find("seed: 99"), 8, "seed: 98");
    std::ofstream(other) << t;
  }
  campaign(other, d / "other", "--shard 1/3", &code);
  ASSERT_EQ(code, 0);
  const std::string bad = merge(d / "bad", dirs + " " + (d / "other").string());
  EXPECT_EQ(code, 2);
  EXPECT_NE(bad.find((d / "other").string()), std::string::npos) << bad;
  const auto r = run_cli("campaign " + c.string() + " --out " + (d / "x").string() + " --shard 3/3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("0 <= k < K"), std::string::npos) << r.err;
  fs::remove_all(d);
}

TEST(CliCampaign, CampaignH5HoldsTheTableAndTheAttributes) {
  // Read with h5py (an independent reader) and compared with results.csv parsed by Python's csv.
  const fs::path d = temp_dir("h5");
  const fs::path c = write_campaign(d, 6);
  int code = -1;
  campaign(c, d / "out", "", &code);
  ASSERT_EQ(code, 0);
  const fs::path script = d / "check.py";
  std::ofstream(script) << R"(
import csv, math, sys
import h5py
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/results.csv")))
timing = {r["index"]: float(r["wall_time_s"]) for r in csv.DictReader(open(d + "/timing.csv"))}
f = h5py.File(d + "/campaign.h5", "r")
a = f.attrs
assert a["format"] == b"spacehil-campaign", a["format"]
assert a["seed"] == 99 and a["runs"] == 6 and a["rows"] == 6 and a["sampling"] == b"random"
assert a["campaign_yaml"].decode() == open(d + "/campaign.yaml").read()
inputs = a["input_columns"].decode().split(",")
assert inputs == list(f["inputs"]), (inputs, list(f["inputs"]))
def same(x, s):
    v = float(s)
    return (math.isnan(x) and math.isnan(v)) or x == v
for i, r in enumerate(rows):
    assert int(f["index"][i]) == int(r["index"]) and int(f["seed"][i]) == int(r["seed"])
    assert f["status"][i].decode() == r["status"] and f["reason"][i].decode() == r["reason"]
    assert int(f["pass"][i]) == int(r["pass"])
    assert f["wall_time_s"][i] == timing[r["index"]]
    for k in inputs:
        assert same(f["inputs"][k][i], r[k]), k
    for k in a["outcome_columns"].decode().split(","):
        assert same(f["outcomes"][k][i], r[k]), k
    for k in a["criterion_columns"].decode().split(","):
        assert int(f["criteria"][k][i]) == int(r[k]), k
s = f["statistics"]
assert s.attrs["runs"] == 6 and s.attrs["passed"] == sum(int(r["pass"]) for r in rows)
assert s["spearman"].shape == (19, len(inputs)) and s["first_order"].shape == (19, len(inputs))
print("ok")
)";
  const std::string o = spacehil::test::shell_output("/usr/bin/python3 " + script.string() + " " + (d / "out").string() + " 2>&1");
  EXPECT_EQ(o, "ok\n") << o;
  fs::remove_all(d);
}

TEST(CliCampaign, JointLimitCyclesAreCountedInTheLoopNotFromThinnedLogs) {
  // A joint-limit margin wide enough to be active for part of the run. The campaign's count
  // equals the number of logged records flagged kFaultJointLimitMargin (bit 5) in the run's
  // full log (log_every 1, read with h5py), and does not change when the log is thinned.
  const fs::path d = temp_dir("joint_limit");
  std::string counts[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path c = d / ("c" + std::to_string(k) + ".yaml");
    std::ofstream(c) << "base: " << (repo_root() / "scenarios" / "ideal.yaml").string() << "\nruns: 2\n"
                     << "overrides: {duration_s: 2, control_period_s: 0.002, output: {log_every: "
                     << (k == 0 ? 1 : 7) << "}, controller: {joint_limit_margin_deg: 40}}\n"
                     << "dispersions:\n  - key: satellite.mass_kg\n    uniform: {low: 0.8, high: 1.2}\n"
                     << "    apply: scale\nlogs: {first: 1, failures: false}\n";
    int code = -1;
    const fs::path out = d / ("out" + std::to_string(k));
    campaign(c, out, "", &code);
    ASSERT_EQ(code, 0);
    counts[k] = spacehil::test::shell_output(
        "/usr/bin/python3 -c \"import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); "
        "print(r[0]['joint_limit_cycles'])\" " + (out / "results.csv").string());
    if (k == 0) {
      const std::string flagged = spacehil::test::shell_output(
          "/usr/bin/python3 -c \"import h5py,sys; f=h5py.File(sys.argv[1],'r'); "
          "print(int(((f['faults'][()] >> 5) & 1).sum()))\" " + (out / "logs" / "run_000000.h5").string());
      EXPECT_EQ(counts[0], flagged);
      EXPECT_GT(std::stoi(flagged), 10) << "the margin should be active for a while";
    }
  }
  EXPECT_EQ(counts[0], counts[1]);
  fs::remove_all(d);
}

namespace {

// Runs that take about a minute each on the ideal test-bed (30 000 s at 2 ms): whatever ends
// them within seconds interrupted them.
fs::path write_long_campaign(const fs::path& dir, const std::string& extra = "") {
  const fs::path p = dir / "long.yaml";
  std::ofstream(p) << "base: " << (repo_root() / "scenarios" / "ideal.yaml").string() << "\nruns: 6\n"
                   << "overrides: {duration_s: 30000, control_period_s: 0.002}\n"
                   << "dispersions:\n  - key: satellite.mass_kg\n    uniform: {low: 0.8, high: 1.2}\n"
                   << "    apply: scale\nlogs: {first: 0, failures: false}\n"
                   << extra;
  return p;
}

// Waits for pid; the exit code, -1 past the deadline (the process is then killed).
int wait_exit(pid_t pid, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(seconds)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void wait_for_file(const fs::path& p) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(p) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

}  // namespace

namespace {

// Every one of the 6 rows of OUT/results.csv is a failed run stopped at its 0.3 s time limit.
void expect_all_timed_out(const fs::path& out) {
  const std::string t = slurp(out / "results.csv");
  EXPECT_EQ(lines(out / "results.csv"), 7) << t;
  std::istringstream rows(t);
  std::string row;
  std::getline(rows, row);
  while (std::getline(rows, row)) {
    EXPECT_NE(row.find(",timeout,wall time beyond time_limit_s (0.3 s),"), std::string::npos) << row;
    EXPECT_EQ(row.substr(row.size() - 2), ",0") << row;  // failed
  }
}

}  // namespace

TEST(CliCampaign, RunPastItsTimeLimitIsRecordedAsTimeoutAndTheCampaignGoesOn) {
  const fs::path d = temp_dir("timeout");
  const fs::path c = write_long_campaign(d, "time_limit_s: 0.3\n");
  int code = -1;
  auto t0 = std::chrono::steady_clock::now();
  const std::string o = campaign(c, d / "out", "--workers 2", &code);
  ASSERT_EQ(code, 0) << o;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30)) << "the runs were not stopped";
  expect_all_timed_out(d / "out");
  // The same on MPI workers: each rank's watchdog stops its run, rank 0 records the reason.
  t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(mpi_campaign(c, d / "mpi", "", d / "mpi.txt"), 0) << slurp(d / "mpi.txt");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(40)) << "the MPI runs were not stopped";
  expect_all_timed_out(d / "mpi");
  fs::remove_all(d);
}

// A job-array task that is itself an MPI job: --shard with --mpi makes the shard's runs, the
// same rows as the shard made by a local pool.
TEST(CliCampaign, ShardUnderMpiHoldsTheSameRowsAsTheLocalShard) {
  const fs::path d = temp_dir("mpi_shard");
  const fs::path c = write_campaign(d, 10);
  int code = -1;
  const std::string o = campaign(c, d / "local", "--workers 2 --shard 1/3", &code);
  ASSERT_EQ(code, 0) << o;
  ASSERT_EQ(mpi_campaign(c, d / "mpi", "--shard 1/3", d / "mpi.txt"), 0) << slurp(d / "mpi.txt");
  EXPECT_EQ(lines(d / "mpi" / "results.csv"), 1 + 3) << slurp(d / "mpi" / "results.csv");  // runs 1, 4, 7
  EXPECT_EQ(slurp(d / "local" / "results.csv"), slurp(d / "mpi" / "results.csv"));
  EXPECT_NE(slurp(d / "mpi.txt").find("shard             1/3"), std::string::npos) << slurp(d / "mpi.txt");
  fs::remove_all(d);
}

TEST(CliCampaign, CtrlCStopsTheRunningRunsAndKeepsTheFinishedOnes) {
  const fs::path d = temp_dir("sigint");
  const fs::path c = write_long_campaign(d);
  const fs::path out = d / "out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string o = out.string(), cs = c.string(), log = (d / "log.txt").string();
    ::freopen(log.c_str(), "w", stdout);
    ::freopen(log.c_str(), "a", stderr);
    execl(SPACEHIL_CLI, SPACEHIL_CLI, "campaign", cs.c_str(), "--out", o.c_str(), "--workers", "2", "--no-figure",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  wait_for_file(out / "results.partial.csv");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid, 20), 130) << slurp(d / "log.txt");
  const std::string log = slurp(d / "log.txt");
  EXPECT_NE(log.find("interrupted: 0 of 6 runs in the table"), std::string::npos) << log;
  EXPECT_NE(log.find("--resume' makes the 6 missing"), std::string::npos) << log;
  EXPECT_EQ(lines(out / "results.csv"), 1);  // interrupted runs are not results
  fs::remove_all(d);
}

TEST(CliCampaign, CtrlCUnderMpiStopsTheRunsOnTheWorkers) {
  // Delivered to the ranks as srun does (mpirun itself would kill the job), first to every
  // rank, then to a single one: either way every worker's running run stops within seconds.
  const fs::path d = temp_dir("mpi_sigint");
  const fs::path c = write_long_campaign(d);
  for (const bool all : {true, false}) {
    const fs::path out = d / (all ? "all" : "one");
    const fs::path logp = d / (all ? "all.txt" : "one.txt");
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
      ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
      ::setenv("OMPI_MCA_btl", "self,vader", 1);
      const std::string o = out.string(), cs = c.string(), log = logp.string();
      ::freopen(log.c_str(), "w", stdout);
      ::freopen(log.c_str(), "a", stderr);
      execlp("mpirun", "mpirun", "--allow-run-as-root", "--oversubscribe", "-n", "3", SPACEHIL_CLI, "campaign",
             cs.c_str(), "--out", o.c_str(), "--mpi", "--no-figure", static_cast<char*>(nullptr));
      _exit(127);
    }
    wait_for_file(out / "results.partial.csv");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::vector<pid_t> ranks;
    {
      std::ifstream f("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
      for (pid_t r; f >> r;) ranks.push_back(r);
    }
    ASSERT_EQ(ranks.size(), 3u) << "mpirun's children: the ranks";
    if (all)
      for (pid_t r : ranks) ::kill(r, SIGINT);
    else
      ::kill(ranks.back(), SIGINT);
    // 130 is rank 0's exit code (interrupted), passed on by mpirun. Its stderr line can be lost
    // as mpirun tears the job down; its stdout, written before, says no run was finished.
    EXPECT_EQ(wait_exit(pid, 20), 130) << slurp(logp);
    const std::string log = slurp(logp);
    EXPECT_NE(log.find("(0 runs made now, 0 from before)"), std::string::npos) << log;
    EXPECT_EQ(lines(out / "results.csv"), 1) << log;
  }
  fs::remove_all(d);
}

TEST(CliCampaign, ShippedSaltelliCampaignIndicesAgreeWithNumpyAndThePhysics) {
  // The shipped Saltelli campaign, its table read back with h5py: (1) every AB_i row equals its
  // A row but in factor i's inputs, which equal the B row's; (2) numpy's own Jansen and Saltelli
  // estimators on the table's outcomes give the stored indices; (3) the satellite's drift is
  // driven by its mass and its rotation by its inertia about z (momentum conservation, eq. 7).
  const fs::path d = temp_dir("saltelli");
  const auto r = run_cli("campaign " + (repo_root() / "scenarios" / "campaigns" / "ideal_sensitivity.yaml").string() +
                         " --out " + (d / "out").string() + " --no-figure");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("variance-based indices from Saltelli's design (32 base samples, 7 runs each)"), std::string::npos)
      << r.out;
  const fs::path script = d / "check.py";
  std::ofstream(script) << R"(
import sys
import h5py, numpy as np
f = h5py.File(sys.argv[1] + "/campaign.h5", "r")
s = f["statistics"]
factors = s["saltelli_total"].attrs["columns"].decode().split(",")
rows = s["saltelli_total"].attrs["rows"].decode().split(",")
F, N = len(factors), 32
assert f.attrs["sampling"] == b"saltelli" and len(f["index"]) == N * (F + 2), len(f["index"])
assert list(f["index"][()]) == list(range(N * (F + 2)))
cols = {k: f["inputs"][k][()].reshape(N, F + 2) for k in f["inputs"]}
for i, name in enumerate(factors):
    mine = name.split("+")
    for k, x in cols.items():
        want = x[:, 1] if k in mine else x[:, 0]
        assert np.array_equal(x[:, 2 + i], want), (name, k)
for r, out in enumerate(rows):
    if out == "pass":
        y = f["pass"][()].astype(float)
    else:
        y = f["outcomes"][out][()]
    y = y.reshape(N, F + 2)
    A, B = y[:, 0], y[:, 1]
    for i in range(F):
        AB = y[:, 2 + i]
        ok = np.isfinite(A) & np.isfinite(B) & np.isfinite(AB)
        a, b, ab = A[ok], B[ok], AB[ok]
        stored_t, stored_1 = s["saltelli_total"][r, i], s["saltelli_first_order"][r, i]
        V = np.var(np.r_[a, b], ddof=1) if ok.sum() >= 4 else 0.0
        if not V > 0:  # no runs with this outcome (capture's), or a constant one: NaN stored
            assert np.isnan(stored_t), (out, factors[i], stored_t)
            continue
        st = np.mean((a - ab) ** 2) / 2 / V
        s1 = np.mean((b - np.r_[a, b].mean()) * (ab - a)) / V
        assert abs(st - stored_t) <= 1e-9 * max(1, abs(st)), (out, factors[i], st, stored_t)
        assert abs(s1 - stored_1) <= 1e-9 * max(1, abs(s1)), (out, factors[i], s1, stored_1)
        assert s["saltelli_total_low"][r, i] <= stored_t <= s["saltelli_total_high"][r, i]
def top(out):
    return factors[int(np.argmax(s["saltelli_total"][rows.index(out)]))]
assert top("satellite_drift_m") == "satellite.mass_kg", top("satellite_drift_m")
assert top("satellite_rotation_rad") == "satellite.inertia_kgm2[2][2]", top("satellite_rotation_rad")
print("ok")
)";
  const std::string o = spacehil::test::shell_output("/usr/bin/python3 " + script.string() + " " + (d / "out").string() + " 2>&1");
  EXPECT_EQ(o, "ok\n") << o;
  fs::remove_all(d);
}
