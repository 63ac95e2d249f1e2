// `spacehil export RUN.h5 --csv DIR` run as a user runs it: the built binary through popen.
#include <gtest/gtest.h>

#include "support/cli.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <charconv>
#include <cstring>
#include <map>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/io/run_log.hpp"
#include "spacehil/io/run_log_reader.hpp"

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

namespace {
// Independent reader: every dataset through h5py, as float64 (exact for float32, uint32 and the
// cycle counts), one raw file each, plus its dtype.
const char* kDumpScript = R"PY(
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
with open(sys.argv[2] + "/dtypes.txt", "w") as out:
    for name, ds in f.items():
        np.asarray(ds[()], dtype=np.float64).tofile(sys.argv[2] + "/" + name + ".bin")
        out.write(name + " " + str(ds.dtype) + "\n")
)PY";

std::vector<double> read_doubles(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<double> v;
  double x = 0.0;
  while (in.read(reinterpret_cast<char*>(&x), sizeof x)) v.push_back(x);
  return v;
}
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}
}  // namespace

// A real run's log (the MuJoCo test-bed's noisy measurements, compressed, float32 columns) reads
// the same, bit for bit, through the project's reader, h5py and `spacehil export`.
TEST(CliExport, ARunsCompressedLogReadsIdenticallyThroughTheReaderH5pyAndTheExport) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const fs::path dir = temp_dir() / "identity";
  fs::remove_all(dir);
  fs::create_directories(dir / "h5py");
  ASSERT_EQ(run_cli("run --duration 2 --quiet --out '" + dir.string() + "'").exit_code, 0);
  const std::string path = (dir / "paper.h5").string();
  const io::RunLog log = io::read_run_log(path);
  ASSERT_TRUE(log.complete);
  ASSERT_EQ(log.records, 2001u);
  EXPECT_FALSE(log.single_precision.empty());

  // The project's reader against h5py.
  std::ofstream(dir / "dump.py") << kDumpScript;
  ASSERT_EQ(std::system(("/usr/bin/python3 '" + (dir / "dump.py").string() + "' '" + path + "' '" +
                         (dir / "h5py").string() + "'")
                            .c_str()),
            0);
  std::map<std::string, std::string> dtypes;
  {
    std::ifstream in(dir / "h5py" / "dtypes.txt");
    std::string name, dtype;
    while (in >> name >> dtype) dtypes[name] = dtype;
  }
  std::size_t present = 0;
  for (const io::LogField& f : io::log_fields()) present += io::log_field_present(f, log.n_end_effectors);
  ASSERT_EQ(dtypes.size(), present);
  for (const io::LogField& f : io::log_fields()) {
    if (!io::log_field_present(f, log.n_end_effectors)) continue;
    std::vector<double> ours;
    if (log.scalars.count(f.name)) {
      ours = log.scalar(f.name);
    } else {  // h5py's bytes are row-major
      const Eigen::MatrixXd& a = log.array(f.name);
      for (Eigen::Index r = 0; r < a.rows(); ++r)
        for (Eigen::Index c = 0; c < a.cols(); ++c) ours.push_back(a(r, c));
    }
    const std::vector<double> theirs = read_doubles(dir / "h5py" / (std::string(f.name) + ".bin"));
    ASSERT_EQ(ours.size(), theirs.size()) << f.name;
    EXPECT_EQ(std::memcmp(ours.data(), theirs.data(), sizeof(double) * ours.size()), 0) << f.name;
    EXPECT_EQ(dtypes[f.name] == "float32", log.single_precision.count(f.name) == 1) << f.name;
  }

  // The export: every cell of every CSV file parses back to the reader's value (float32
  // columns: to the same float, from its shortest form).
  const fs::path csv = dir / "csv";
  ASSERT_EQ(run_cli("export '" + path + "' --csv '" + csv.string() + "'").exit_code, 0);
  long cells = 0, bad = 0;
  for (const std::string& group : io::csv_group_names()) {
    // The columns in the order the export writes them: t first (timing: cycle first), then the
    // group's fields.
    std::vector<std::pair<std::string, Eigen::Index>> columns;
    auto add = [&](const io::LogField& f) {
      const int n = io::log_field_columns(f, log.n_joints);
      for (int c = 0; c < (f.columns == 1 ? 1 : n); ++c) columns.emplace_back(f.name, f.columns == 1 ? -1 : c);
    };
    if (group != "timing") add(*io::find_log_field("t"));
    for (const io::LogField& f : io::log_fields())
      if (group == f.group && io::log_field_present(f, log.n_end_effectors)) add(f);
    std::ifstream in(csv / (group + ".csv"));
    std::string line;
    ASSERT_TRUE(std::getline(in, line)) << group;
    ASSERT_EQ(split_csv(line).size(), columns.size()) << group;
    for (std::size_t row = 0; std::getline(in, line); ++row) {
      const std::vector<std::string> cellv = split_csv(line);
      ASSERT_EQ(cellv.size(), columns.size()) << group << " row " << row;
      for (std::size_t k = 0; k < columns.size(); ++k) {
        const auto& [name, col] = columns[k];
        const double ours = col < 0 ? log.scalar(name)[row]
                                    : log.array(name)(static_cast<Eigen::Index>(row), col);
        const char* b = cellv[k].data();
        const char* e = b + cellv[k].size();
        bool same = false;
        if (log.single_precision.count(name)) {
          float v = 0.0f;
          const auto res = std::from_chars(b, e, v);
          same = res.ec == std::errc() && res.ptr == e && static_cast<double>(v) == ours;
        } else {
          double v = 0.0;
          const auto res = std::from_chars(b, e, v);
          same = res.ec == std::errc() && res.ptr == e && std::memcmp(&v, &ours, sizeof v) == 0;
        }
        ++cells;
        if (!same && ++bad <= 5)
          ADD_FAILURE() << group << ".csv row " << row << " " << name << "[" << col
                        << "]: " << cellv[k] << " vs " << ours;
      }
    }
  }
  EXPECT_EQ(bad, 0);
  EXPECT_GT(cells, 2001L * 90);
  fs::remove_all(dir);
}
