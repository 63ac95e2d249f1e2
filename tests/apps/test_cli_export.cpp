// `spacehil export RUN.h5 --csv DIR` run as a user runs it: the built binary through popen.
#include <gtest/gtest.h>

#include "support/cli.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/io/run_log.hpp"

namespace {

namespace fs = std::filesystem;
using namespace spacehil;

using spacehil::test::CliRun;
using spacehil::test::run_cli;

fs::path temp_dir() {
  const fs::path dir =
      fs::temp_directory_path() / ("spacehil_cli_export_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

class RemoveTempFiles : public testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() /
                       ("spacehil_cli_export_" + std::to_string(::getpid())),
                   ec);
  }
};
[[maybe_unused]] testing::Environment* const kRemoveTempFiles =
    testing::AddGlobalTestEnvironment(new RemoveTempFiles);

std::string first_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

std::size_t line_count(const fs::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

// A complete 7-joint log of `records` records; theta_measured[j] = i / 1024 + j / 8.
// With `open_writer`, the log is left as a crashed run leaves it (flushed, never closed) and
// its still-open writer handed back.
std::string make_log(const std::string& name, std::size_t records,
                     std::unique_ptr<io::RunLogWriter>* open_writer = nullptr) {
  const std::string path = (temp_dir() / name).string();
  io::RunLogAttributes a;
  a.scenario_name = "cli";
  a.scenario_yaml = "name: cli\n";
  auto w = std::make_unique<io::RunLogWriter>(path, 7, a);
  EXPECT_TRUE(w->healthy()) << w->error();
  for (std::size_t i = 0; i < records; ++i) {
    LogRecord r;
    r.cycle = i;
    r.t = static_cast<double>(i) * 0.001;
    for (std::size_t j = 0; j < 7; ++j) {
      r.theta_measured[j] = static_cast<double>(i) / 1024.0 + static_cast<double>(j) / 8.0;
    }
    while (!w->push(r)) std::this_thread::yield();
  }
  if (open_writer == nullptr) {
    EXPECT_TRUE(w->close({{"rms", 0.5}})) << w->error();
  } else {
    std::this_thread::sleep_for(std::chrono::milliseconds(800));  // > flush interval
    EXPECT_EQ(w->written(), records);
    *open_writer = std::move(w);
  }
  return path;
}

}  // namespace

TEST(CliExport, WritesOneCsvPerGroupWithUnitsAndTheScenario) {
  const std::string log = make_log("export_ok.h5", 1234);
  const fs::path out = temp_dir() / "csv_ok";
  fs::remove_all(out);
  const CliRun r = run_cli("export '" + log + "' --csv '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("exported 1234 records"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("complete"), std::string::npos) << r.out;
  for (const char* f : {"timing.csv", "joints.csv", "satellite.csv", "end_effector.csv",
                        "control.csv"}) {
    ASSERT_TRUE(fs::exists(out / f)) << f;
    EXPECT_EQ(line_count(out / f), 1235u) << f;  // header + one row per record
  }
  EXPECT_EQ(first_line(out / "joints.csv").rfind("t [s],theta_measured_1 [rad],theta_measured_2 [rad]", 0),
            0u)
      << first_line(out / "joints.csv");
  EXPECT_EQ(first_line(out / "timing.csv").rfind("cycle [1],t [s],t_robot [s]", 0), 0u);
  std::ifstream joints(out / "joints.csv");
  std::string line;
  for (int k = 0; k <= 1025; ++k) std::getline(joints, line);  // row of cycle 1024
  EXPECT_EQ(line.rfind("1.024,1,1.125,1.25,", 0), 0u) << line;
  std::ifstream yaml(out / "scenario.yaml");
  std::stringstream ss;
  ss << yaml.rdbuf();
  EXPECT_EQ(ss.str(), "name: cli\n");
  EXPECT_TRUE(fs::exists(out / "attributes.csv"));
}

TEST(CliExport, IncompleteLogIsExportedWithAWarning) {
  std::unique_ptr<io::RunLogWriter> writer;
  const std::string log = make_log("export_incomplete.h5", 300, &writer);
  const fs::path out = temp_dir() / "csv_incomplete";
  const CliRun r = run_cli("export '" + log + "' --csv '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("INCOMPLETE"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_EQ(line_count(out / "joints.csv"), 301u);
  EXPECT_TRUE(writer->close()) << writer->error();
}

TEST(CliExport, MissingFileExitsWith2AndNamesIt) {
  const std::string missing = (temp_dir() / "no_such_run.h5").string();
  const CliRun r = run_cli("export '" + missing + "' --csv '" + (temp_dir() / "x").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliExport, GarbageFileExitsWith2AndNamesIt) {
  const fs::path garbage = temp_dir() / "garbage.h5";
  std::ofstream(garbage) << "t,theta\n0,1\n";
  const CliRun r =
      run_cli("export '" + garbage.string() + "' --csv '" + (temp_dir() / "y").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(garbage.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not an HDF5 file"), std::string::npos) << r.err;
}

TEST(CliExport, BadCommandLinesExitWith2) {
  const std::string log = make_log("export_args.h5", 10);
  EXPECT_EQ(run_cli("export '" + log + "'").exit_code, 2);  // --csv missing
  EXPECT_EQ(run_cli("export --csv '" + (temp_dir() / "x").string() + "'").exit_code, 2);  // file missing
  EXPECT_EQ(run_cli("export '" + log + "' --csv ''").exit_code, 2);
  // An output "directory" that is a file.
  const CliRun r = run_cli("export '" + log + "' --csv '" + log + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--csv"), std::string::npos) << r.err;
}
