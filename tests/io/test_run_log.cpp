// Run logs: the SPSC queue under real threads, the HDF5 writer (exact round trip, drops,
// allocation-free push, SIGKILL mid-run, write errors), the reader's errors and recovery,
// CSV export, and h5py as an independent reader.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/io/run_log.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/util/spsc_queue.hpp"
#include "support/allocation_counter.hpp"

using namespace spacehil;
using namespace spacehil::io;
namespace fs = std::filesystem;

namespace {

// ---- Synthetic records: every field an exact function of the cycle index ----
// Products are by powers of two or single operations, so the values are the same bit for bit
// whatever the compiler contracts, and Python (h5py check) computes them identically.
LogRecord synthetic_record(std::uint64_t i) {
  const double x = static_cast<double>(i);
  LogRecord r;
  r.cycle = i;
  r.t = x * 0.001;
  r.t_robot = x * 0.001 + 0.5;
  r.period = 0.001 + static_cast<double>(i % 5) * 1e-6;
  r.compute_time = 1e-4 + static_cast<double>(i % 7) * 1e-5;
  r.wake_lateness = static_cast<double>(i % 13) * 1e-6;
  r.faults = static_cast<std::uint32_t>(i % 64);
  r.deadline_misses = static_cast<std::uint32_t>(i / 1000);
  for (int j = 0; j < kMaxJoints; ++j) {
    const double jj = j;
    const auto u = static_cast<std::size_t>(j);
    r.theta_measured[u] = x * 0.0009765625 + jj * 0.125;
    r.theta_commanded[u] = x * 0.0009765625 + jj * 0.125 + 0.5;
    r.dtheta_estimated[u] = 0.1 - x / (jj + 3.0);
    r.dtheta_desired[u] = -0.1 + (x + 0.3) / (jj + 7.0);  // C++-only check (rounded)
    r.tau_measured[u] = 10.0 * (jj + 1.0) - x * 0.25;
  }
  for (std::size_t k = 0; k < 3; ++k) {
    const double kk = static_cast<double>(k);
    r.r_s_ine[k] = x * 0.0078125 + kk;
    r.Theta_s_ine[k] = -x / 1024.0 - kk;
    r.v_s_ine[k] = kk - x;
    r.omega_s_ine[k] = x * 2.0 + kk * 0.5;
    r.r_ee_ine[k] = 1.0 + kk + x / 8.0;
    r.Theta_ee_ine[k] = 2.0 + kk - x / 16.0;
    r.r_ee_base[k] = 3.0 + kk + x / 32.0;
    r.Theta_ee_base[k] = 4.0 + kk - x / 64.0;
    r.r_ee_desired_ine[k] = 5.0 + kk;
    r.Theta_ee_desired_ine[k] = -5.0 - kk;
  }
  for (std::size_t k = 0; k < 4; ++k) r.q_ine_sat[k] = static_cast<double>(k) * 0.25 + x * 0.5;
  for (std::size_t k = 0; k < 6; ++k) r.error[k] = static_cast<double>(k) - x * 0.0625;
  r.manipulability = 1.0 / (x + 1.0);
  r.sigma_min = x * 0.5;
  r.damping = static_cast<double>(i % 3) * 0.25;
  r.velocity_scale = 1.0 - static_cast<double>(i % 4) * 0.125;
  r.capture_phase = static_cast<std::uint32_t>(i % 9);
  r.capture_abort = static_cast<std::uint32_t>(i % 5);
  for (std::size_t k = 0; k < 3; ++k) {
    const double kk = static_cast<double>(k);
    r.r_target_ine[k] = 6.0 + kk + x / 128.0;
    r.v_target_ine[k] = -6.0 - kk + x / 256.0;
    r.omega_target_ine[k] = 7.0 + kk - x / 512.0;
    r.r_fixture_ine[k] = -7.0 - kk - x / 8.0;
    r.Theta_fixture_ine[k] = 8.0 + kk + x * 0.25;
  }
  for (std::size_t k = 0; k < 4; ++k) r.q_ine_target[k] = static_cast<double>(k) * 0.5 - x * 0.25;
  for (std::size_t k = 0; k < 6; ++k) {
    r.capture_pose_error[k] = static_cast<double>(k) + x * 0.125;
    r.capture_twist_error[k] = -static_cast<double>(k) + x * 0.03125;
    r.momentum[k] = static_cast<double>(k) * 2.0 - x;
  }
  r.standoff = x * 0.001953125;
  r.kinetic_energy = x * 4.0;
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    const double jj = static_cast<double>(j);
    r.theta_emulated[j] = x * 0.00048828125 - jj * 0.25;
    r.tau_external[j] = jj - x * 0.125;
    r.tau_external_applied[j] = -jj + x * 0.0625;
    r.tau_space[j] = 0.5 * jj + x * 0.25;
    r.tau_passivity[j] = -0.25 * jj - x * 0.5;
  }
  r.emulation_kinetic_energy = x * 0.0078125;
  r.work_environment = -x * 0.5;
  r.work_model = x * 0.25;
  r.work_space = x * 0.125 + 1.0;
  r.dissipated_passivity = x * 0.03125;
  r.passivity_observer = -x * 0.015625;
  r.passivity_alpha = static_cast<double>(i % 5) * 0.5;
  for (std::size_t k = 0; k < 6; ++k) r.emulation_momentum[k] = static_cast<double>(k) * 0.125 - x;
  for (std::size_t k = 0; k < 3 * kMaxEndEffectors; ++k) {
    const double kk = static_cast<double>(k);
    r.r_ees_ine[k] = kk + x * 0.0625;
    r.Theta_ees_ine[k] = -kk + x * 0.001953125;
    r.r_ees_desired_ine[k] = 0.5 * kk - x * 0.25;
    r.Theta_ees_desired_ine[k] = 0.25 * kk;
  }
  return r;
}

// Every LogRecord member by name, written out by hand (independent of the writer's table):
// (columns, accessor), columns 0 for a scalar (1-D dataset).
using Accessor = std::function<double(const LogRecord&, int)>;
// n_ee > 1: also the per-end-effector fields (3 n_ee columns).
const std::map<std::string, std::pair<int, Accessor>>& accessors(int n, int n_ee = 1) {
  static std::map<std::pair<int, int>, std::map<std::string, std::pair<int, Accessor>>> cache;
  auto& m = cache[{n, n_ee}];
  if (!m.empty()) return m;
  auto j = [](const JointArray LogRecord::*member) {
    return Accessor([member](const LogRecord& r, int c) {
      return (r.*member)[static_cast<std::size_t>(c)];
    });
  };
  auto v3 = [](const Vec3Array LogRecord::*member) {
    return Accessor([member](const LogRecord& r, int c) {
      return (r.*member)[static_cast<std::size_t>(c)];
    });
  };
  m["cycle"] = {0, [](const LogRecord& r, int) { return static_cast<double>(r.cycle); }};
  m["t"] = {0, [](const LogRecord& r, int) { return r.t; }};
  m["t_robot"] = {0, [](const LogRecord& r, int) { return r.t_robot; }};
  m["period"] = {0, [](const LogRecord& r, int) { return r.period; }};
  m["compute_time"] = {0, [](const LogRecord& r, int) { return r.compute_time; }};
  m["wake_lateness"] = {0, [](const LogRecord& r, int) { return r.wake_lateness; }};
  m["faults"] = {0, [](const LogRecord& r, int) { return static_cast<double>(r.faults); }};
  m["deadline_misses"] = {0, [](const LogRecord& r, int) {
                            return static_cast<double>(r.deadline_misses);
                          }};
  m["theta_measured"] = {n, j(&LogRecord::theta_measured)};
  m["theta_commanded"] = {n, j(&LogRecord::theta_commanded)};
  m["dtheta_estimated"] = {n, j(&LogRecord::dtheta_estimated)};
  m["dtheta_desired"] = {n, j(&LogRecord::dtheta_desired)};
  m["tau_measured"] = {n, j(&LogRecord::tau_measured)};
  m["r_s_ine"] = {3, v3(&LogRecord::r_s_ine)};
  m["Theta_s_ine"] = {3, v3(&LogRecord::Theta_s_ine)};
  m["q_ine_sat"] = {4, [](const LogRecord& r, int c) {
                      return r.q_ine_sat[static_cast<std::size_t>(c)];
                    }};
  m["v_s_ine"] = {3, v3(&LogRecord::v_s_ine)};
  m["omega_s_ine"] = {3, v3(&LogRecord::omega_s_ine)};
  m["r_ee_ine"] = {3, v3(&LogRecord::r_ee_ine)};
  m["Theta_ee_ine"] = {3, v3(&LogRecord::Theta_ee_ine)};
  m["r_ee_base"] = {3, v3(&LogRecord::r_ee_base)};
  m["Theta_ee_base"] = {3, v3(&LogRecord::Theta_ee_base)};
  m["r_ee_desired_ine"] = {3, v3(&LogRecord::r_ee_desired_ine)};
  m["Theta_ee_desired_ine"] = {3, v3(&LogRecord::Theta_ee_desired_ine)};
  m["error"] = {6, [](const LogRecord& r, int c) { return r.error[static_cast<std::size_t>(c)]; }};
  m["manipulability"] = {0, [](const LogRecord& r, int) { return r.manipulability; }};
  m["sigma_min"] = {0, [](const LogRecord& r, int) { return r.sigma_min; }};
  m["damping"] = {0, [](const LogRecord& r, int) { return r.damping; }};
  m["velocity_scale"] = {0, [](const LogRecord& r, int) { return r.velocity_scale; }};
  m["capture_phase"] = {0, [](const LogRecord& r, int) { return static_cast<double>(r.capture_phase); }};
  m["capture_abort"] = {0, [](const LogRecord& r, int) { return static_cast<double>(r.capture_abort); }};
  m["r_target_ine"] = {3, v3(&LogRecord::r_target_ine)};
  m["q_ine_target"] = {4, [](const LogRecord& r, int c) {
                         return r.q_ine_target[static_cast<std::size_t>(c)];
                       }};
  m["v_target_ine"] = {3, v3(&LogRecord::v_target_ine)};
  m["omega_target_ine"] = {3, v3(&LogRecord::omega_target_ine)};
  m["r_fixture_ine"] = {3, v3(&LogRecord::r_fixture_ine)};
  m["Theta_fixture_ine"] = {3, v3(&LogRecord::Theta_fixture_ine)};
  m["capture_pose_error"] = {6, [](const LogRecord& r, int c) {
                               return r.capture_pose_error[static_cast<std::size_t>(c)];
                             }};
  m["capture_twist_error"] = {6, [](const LogRecord& r, int c) {
                                return r.capture_twist_error[static_cast<std::size_t>(c)];
                              }};
  m["standoff"] = {0, [](const LogRecord& r, int) { return r.standoff; }};
  m["momentum"] = {6, [](const LogRecord& r, int c) { return r.momentum[static_cast<std::size_t>(c)]; }};
  m["kinetic_energy"] = {0, [](const LogRecord& r, int) { return r.kinetic_energy; }};
  m["theta_emulated"] = {n, j(&LogRecord::theta_emulated)};
  m["tau_external"] = {n, j(&LogRecord::tau_external)};
  m["tau_external_applied"] = {n, j(&LogRecord::tau_external_applied)};
  m["tau_space"] = {n, j(&LogRecord::tau_space)};
  m["tau_passivity"] = {n, j(&LogRecord::tau_passivity)};
  m["emulation_kinetic_energy"] = {0, [](const LogRecord& r, int) { return r.emulation_kinetic_energy; }};
  m["work_environment"] = {0, [](const LogRecord& r, int) { return r.work_environment; }};
  m["work_model"] = {0, [](const LogRecord& r, int) { return r.work_model; }};
  m["work_space"] = {0, [](const LogRecord& r, int) { return r.work_space; }};
  m["dissipated_passivity"] = {0, [](const LogRecord& r, int) { return r.dissipated_passivity; }};
  m["passivity_observer"] = {0, [](const LogRecord& r, int) { return r.passivity_observer; }};
  m["passivity_alpha"] = {0, [](const LogRecord& r, int) { return r.passivity_alpha; }};
  m["emulation_momentum"] = {6, [](const LogRecord& r, int c) {
                               return r.emulation_momentum[static_cast<std::size_t>(c)];
                             }};
  if (n_ee > 1) {
    auto e = [](const LogRecord::EeVec3Array LogRecord::*member) {
      return Accessor([member](const LogRecord& r, int c) { return (r.*member)[static_cast<std::size_t>(c)]; });
    };
    m["r_ees_ine"] = {3 * n_ee, e(&LogRecord::r_ees_ine)};
    m["Theta_ees_ine"] = {3 * n_ee, e(&LogRecord::Theta_ees_ine)};
    m["r_ees_desired_ine"] = {3 * n_ee, e(&LogRecord::r_ees_desired_ine)};
    m["Theta_ees_desired_ine"] = {3 * n_ee, e(&LogRecord::Theta_ees_desired_ine)};
  }
  return m;
}

fs::path temp_dir() {
  return fs::temp_directory_path() / ("spacehil_run_log_test_" + std::to_string(::getpid()));
}

std::string temp_path(const std::string& name) {
  fs::create_directories(temp_dir());
  return (temp_dir() / name).string();
}

// Removes this process's temporary files after the last test (forked children _exit first).
class RemoveTempFiles : public testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(temp_dir(), ec);
  }
};
[[maybe_unused]] testing::Environment* const kRemoveTempFiles =
    testing::AddGlobalTestEnvironment(new RemoveTempFiles);

RunLogAttributes test_attributes() {
  RunLogAttributes a;
  a.scenario_name = "synthetic";
  a.scenario_yaml = "name: synthetic\nduration: 2.0 # s\nrobot: iiwa14\n";
  a.strings["robot"] = "iiwa14";
  a.numbers["control_period"] = 0.001;
  return a;
}

// The datasets stored as float32 (docs/performance.md says why), written out by hand: the
// writer's table must agree.
const std::set<std::string> kSinglePrecision = {
    "period", "compute_time", "wake_lateness", "dtheta_estimated", "tau_measured",
    "error", "manipulability", "sigma_min", "damping", "velocity_scale", "tau_external",
    "tau_external_applied", "tau_space", "tau_passivity", "passivity_alpha"};

// A value as the log stores it: float32 columns rounded to float.
double stored(const std::string& name, double v) {
  return kSinglePrecision.count(name) ? static_cast<double>(static_cast<float>(v)) : v;
}

// Bitwise comparison of rows [0, rows) of every dataset with synthetic_record(first + row).
// Returns the number of mismatching values (and reports the first few).
long count_mismatches(const RunLog& log, int n, std::size_t rows, std::uint64_t first = 0,
                      int n_ee = 1) {
  long bad = 0;
  if (rows > log.records) {
    ADD_FAILURE() << "the log holds " << log.records << " records, " << rows << " expected";
    return static_cast<long>(rows - log.records);
  }
  for (const auto& [name, spec] : accessors(n, n_ee)) {
    const auto& [spec_cols, get] = spec;
    const bool is_scalar = spec_cols == 0;
    const int cols = is_scalar ? 1 : spec_cols;
    if (!log.has(name)) {
      ADD_FAILURE() << "dataset " << name << " missing";
      ++bad;
      continue;
    }
    for (std::size_t i = 0; i < rows; ++i) {
      const LogRecord r = synthetic_record(first + i);
      for (int c = 0; c < cols; ++c) {
        const double got = is_scalar ? log.scalar(name)[i]
                                     : log.array(name)(static_cast<Eigen::Index>(i), c);
        const double want = stored(name, get(r, c));
        if (std::memcmp(&got, &want, sizeof(double)) != 0) {
          if (++bad <= 5) {
            ADD_FAILURE() << name << "[" << i << "," << c << "]: got " << got << " want "
                          << want;
          }
        }
      }
    }
  }
  return bad;
}

bool h5py_available() {
  return std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") == 0;
}

struct Command {
  int exit_code = -1;
  std::string out;
};
Command run_command(const std::string& cmd) {
  Command c;
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return c;
  char buf[4096];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, pipe)) > 0) c.out.append(buf, got);
  const int status = ::pclose(pipe);
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return c;
}

// Independent reader: h5py checks names, shapes, units and values computed in Python from the
// same formulas (exact float64 arithmetic). Prints "OK <rows>".
const char* kH5pyScript = R"PY(
import sys, h5py, numpy as np
path, n, min_rows, want_complete = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
f = h5py.File(path, "r", swmr=(want_complete == 0))
names = set(f.keys())
expected = {"cycle","t","t_robot","period","compute_time","wake_lateness","faults",
  "deadline_misses","theta_measured","theta_commanded","dtheta_estimated","dtheta_desired",
  "tau_measured","r_s_ine","Theta_s_ine","q_ine_sat","v_s_ine","omega_s_ine","r_ee_ine",
  "Theta_ee_ine","r_ee_base","Theta_ee_base","r_ee_desired_ine","Theta_ee_desired_ine","error",
  "manipulability","sigma_min","damping","velocity_scale","capture_phase","capture_abort",
  "r_target_ine","q_ine_target","v_target_ine","omega_target_ine","r_fixture_ine",
  "Theta_fixture_ine","capture_pose_error","capture_twist_error","standoff","momentum",
  "kinetic_energy","theta_emulated","tau_external","tau_external_applied","tau_space",
  "tau_passivity","emulation_kinetic_energy","work_environment","work_model","work_space",
  "dissipated_passivity","passivity_observer","passivity_alpha","emulation_momentum"}
assert names == expected, ("names", sorted(names ^ expected))
def s(a):
    return a.decode() if isinstance(a, bytes) else str(a)
assert s(f.attrs["format"]) == "spacehil-run-log"
assert int(f.attrs["n_joints"]) == n
assert int(f.attrs["complete"]) == want_complete, f.attrs["complete"]
units = {"t": "s", "theta_measured": "rad", "dtheta_desired": "rad/s", "tau_measured": "N m",
         "r_s_ine": "m", "cycle": "1"}
for k, u in units.items():
    assert s(f[k].attrs["unit"]) == u, (k, f[k].attrs["unit"])
for k in expected:
    assert "unit" in f[k].attrs, k
rows = f["cycle"].shape[0]
# A killed writer may leave the last batch extended but unwritten (fill): keep written rows.
cycle = f["cycle"][:]
rows = int(np.argmax(cycle == np.iinfo(np.uint64).max)) if (cycle == np.iinfo(np.uint64).max).any() else rows
assert rows >= min_rows, (rows, min_rows)
if want_complete:
    assert rows == int(f.attrs["record_count"])
i = np.arange(rows, dtype=np.float64)
assert f["cycle"].dtype == np.uint64 and f["faults"].dtype == np.uint32
assert (cycle[:rows] == np.arange(rows, dtype=np.uint64)).all()
assert np.array_equal(f["t"][:rows], i * 0.001)
th = f["theta_measured"][:rows]
assert th.shape == (rows, n), th.shape
for j in range(n):
    assert np.array_equal(th[:, j], i * 0.0009765625 + j * 0.125), j
    assert np.array_equal(f["tau_measured"][:rows, j], (10.0 * (j + 1.0) - i * 0.25).astype(np.float32)), j
q = f["q_ine_sat"][:rows]
assert q.shape == (rows, 4)
for k in range(4):
    assert np.array_equal(q[:, k], k * 0.25 + i * 0.5)
e = f["error"][:rows]
assert e.shape == (rows, 6)
for k in range(6):
    assert np.array_equal(e[:, k], (k - i * 0.0625).astype(np.float32))
single = {"period", "compute_time", "wake_lateness", "dtheta_estimated", "tau_measured", "error",
          "manipulability", "sigma_min", "damping", "velocity_scale", "tau_external",
          "tau_external_applied", "tau_space", "tau_passivity", "passivity_alpha"}
for k in expected:
    if k in single:
        assert f[k].dtype == np.float32, (k, f[k].dtype)
    elif k not in ("cycle", "faults", "deadline_misses", "capture_phase", "capture_abort"):
        assert f[k].dtype == np.float64, (k, f[k].dtype)
assert np.array_equal(f["faults"][:rows], (np.arange(rows) % 64).astype(np.uint32))
print("OK", rows)
)PY";

Command run_h5py(const std::string& path, int n, std::size_t min_rows, bool complete) {
  const std::string script = temp_path("check_run_log.py");
  std::ofstream(script) << kH5pyScript;
  return run_command("/usr/bin/python3 '" + script + "' '" + path + "' " + std::to_string(n) +
                     " " + std::to_string(min_rows) + " " + (complete ? "1" : "0"));
}

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes a complete log of `records` synthetic records.
void write_log(const std::string& path, int n, std::size_t records,
               const std::map<std::string, double>& summary = {},
               const RunLogAttributes& attributes = test_attributes()) {
  RunLogWriter w(path, n, attributes);
  ASSERT_TRUE(w.healthy()) << w.error();
  for (std::size_t i = 0; i < records; ++i) {
    while (!w.push(synthetic_record(i))) std::this_thread::yield();
  }
  ASSERT_TRUE(w.close(summary)) << w.error();
  ASSERT_EQ(w.written(), records);
}

}  // namespace

// ============================== SPSC queue ==============================

TEST(SpscQueue, CapacityIsAPowerOfTwoAndEverySlotIsUsable) {
  EXPECT_EQ(SpscQueue<int>(1).capacity(), 1u);
  EXPECT_EQ(SpscQueue<int>(3).capacity(), 4u);
  EXPECT_EQ(SpscQueue<int>(1024).capacity(), 1024u);
  EXPECT_EQ(SpscQueue<int>(1025).capacity(), 2048u);
  EXPECT_THROW(SpscQueue<int>(0), std::invalid_argument);
  SpscQueue<int> q(8);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(q.try_push(i)) << i;
  EXPECT_EQ(q.size_approx(), 8u);
}

// The byte-slot queue of packed log records: slots of a run-time size, filled in place, popped
// in order across the end of the storage; a full queue does not call the filler.
TEST(SpscSlotQueue, SlotsKeepTheirBytesInOrderAcrossTheWrap) {
  EXPECT_THROW(SpscSlotQueue(4, 0), std::invalid_argument);
  EXPECT_THROW(SpscSlotQueue(0, 8), std::invalid_argument);
  SpscSlotQueue q(4, 13);
  EXPECT_EQ(q.capacity(), 4u);
  EXPECT_EQ(q.slot_bytes(), 16u);  // 8-byte aligned slots
  auto fill = [](unsigned char tag) {
    return [tag](unsigned char* slot) {
      for (int b = 0; b < 13; ++b) slot[b] = static_cast<unsigned char>(tag + b);
    };
  };
  std::vector<unsigned char> out(8 * 16);
  unsigned char next_in = 0, next_out = 0;
  for (int round = 0; round < 5; ++round) {  // the head walks past the end several times
    while (q.try_push(fill(static_cast<unsigned char>(10 * next_in)))) ++next_in;
    EXPECT_EQ(q.size_approx(), 4u);
    bool called = false;
    EXPECT_FALSE(q.try_push([&](unsigned char*) { called = true; }));
    EXPECT_FALSE(called);
    const std::size_t n = q.pop_bulk(out.data(), static_cast<std::size_t>(1 + round % 4));
    for (std::size_t i = 0; i < n; ++i, ++next_out)
      for (int b = 0; b < 13; ++b)
        ASSERT_EQ(out[i * 16 + static_cast<std::size_t>(b)], static_cast<unsigned char>(10 * next_out + b))
            << "round " << round << " slot " << i;
  }
  EXPECT_EQ(q.pop_bulk(out.data(), 8), static_cast<std::size_t>(next_in - next_out));
}

TEST(SpscQueue, FullQueueRejectsWithoutOverwriting) {
  SpscQueue<int> q(4);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(100));
  EXPECT_FALSE(q.try_push(101));
  int v = -1;
  ASSERT_TRUE(q.try_pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(q.try_push(4));
  EXPECT_FALSE(q.try_push(102));
  int out[8] = {};
  EXPECT_EQ(q.pop_bulk(out, 8), 4u);  // wraps around the end of the storage
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(out[1], 2);
  EXPECT_EQ(out[2], 3);
  EXPECT_EQ(out[3], 4);
  EXPECT_FALSE(q.try_pop(v));
  EXPECT_EQ(q.pop_bulk(out, 8), 0u);
  EXPECT_TRUE(q.empty_approx());
}

TEST(SpscQueue, ProducerAndConsumerThreadsPassAMillionItemsInOrderWithoutLoss) {
  struct Item {
    std::uint64_t seq = 0;
    std::uint64_t check = 0;  // derived from seq: a torn or stale slot shows
    double payload[6] = {};
  };
  constexpr std::uint64_t kItems = 1'000'000;
  auto make = [](std::uint64_t s) {
    Item it;
    it.seq = s;
    it.check = s * 0x9E3779B97F4A7C15ull;
    for (int k = 0; k < 6; ++k) it.payload[k] = static_cast<double>(s) + k;
    return it;
  };
  SpscQueue<Item> q(1024);  // small: the producer hits "full" and both sides wrap often
  std::atomic<std::uint64_t> full_events{0};
  std::thread producer([&] {
    std::uint64_t full = 0;
    for (std::uint64_t s = 0; s < kItems; ++s) {
      const Item it = make(s);
      while (!q.try_push(it)) ++full;
    }
    full_events = full;
  });
  std::uint64_t expected = 0, bad = 0;
  std::vector<Item> bulk(300);
  while (expected < kItems) {
    if (expected % 3 == 0) {
      Item it;
      if (!q.try_pop(it)) continue;
      const Item want = make(expected);
      bad += it.seq != want.seq || it.check != want.check || it.payload[5] != want.payload[5];
      ++expected;
    } else {
      const std::size_t n = q.pop_bulk(bulk.data(), bulk.size());
      for (std::size_t k = 0; k < n; ++k) {
        const Item want = make(expected);
        bad += bulk[k].seq != want.seq || bulk[k].check != want.check ||
               bulk[k].payload[0] != want.payload[0];
        ++expected;
      }
    }
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(expected, kItems);
  Item extra;
  EXPECT_FALSE(q.try_pop(extra));  // nothing duplicated
  std::cout << "[ measure  ] SPSC 1e6 items through 1024 slots; producer saw 'full' "
            << full_events.load() << " times\n";
}

TEST(SpscQueue, PushAndPopAllocateNothing) {
  ASSERT_TRUE(test::allocation_counter_works());
  SpscQueue<LogRecord> q(64);
  const LogRecord r = synthetic_record(7);
  LogRecord out;
  const long allocations = test::heap_allocations_during([&] {
    for (int k = 0; k < 1000; ++k) {
      q.try_push(r);  // the later ones hit "full"
      if (k % 2 == 0) q.try_pop(out);
    }
  });
  EXPECT_EQ(allocations, 0);
}

// ============================== Writer ==============================

TEST(RunLogTable, NamesAreExactlyTheLogRecordFields) {
  std::set<std::string> table, hand;
  for (const LogField& f : log_fields()) table.insert(f.name);
  for (const auto& [name, spec] : accessors(7, 2)) hand.insert(name);
  EXPECT_EQ(table, hand);
  for (const LogField& f : log_fields()) {
    EXPECT_NE(std::string(f.unit), "") << f.name;
    const int cols = accessors(7, 2).at(f.name).first;
    EXPECT_EQ(log_field_columns(f, 7, 2), cols == 0 ? 1 : cols) << f.name;
    EXPECT_EQ(log_field_present(f, 1), accessors(7).count(f.name) == 1) << f.name;
    EXPECT_EQ(f.columns == 1, cols == 0) << f.name;
  }
}

TEST(RunLogWriter, RoundTripIsExactForEveryFieldAndAttribute) {
  const std::string path = temp_path("roundtrip.h5");
  constexpr std::size_t kRecords = 5003;  // several chunks and batches, a partial last chunk
  const std::map<std::string, double> summary = {{"rms_error", 0.125}, {"max_period", 0.0031}};
  RunLogAttributes attributes = test_attributes();
  attributes.scenario_yaml = std::string(200000, 'x') + "\nend: true\n";  // > 64 KiB attribute
  write_log(path, 7, kRecords, summary, attributes);

  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.complete);
  EXPECT_FALSE(log.truncated);
  for (const auto& w : log.warnings) ADD_FAILURE() << "warning: " << w;
  EXPECT_EQ(log.records, kRecords);
  EXPECT_EQ(log.n_joints, 7);
  EXPECT_EQ(log.scenario_name, "synthetic");
  EXPECT_EQ(log.scenario_yaml, attributes.scenario_yaml);
  EXPECT_EQ(log.strings.at("robot"), "iiwa14");
  EXPECT_EQ(log.numbers.at("control_period"), 0.001);
  EXPECT_EQ(log.numbers.at("record_count"), static_cast<double>(kRecords));
  EXPECT_EQ(log.numbers.at("dropped_count"), 0.0);
  EXPECT_EQ(log.numbers.at("complete"), 1.0);
  EXPECT_EQ(log.summary, summary);
  for (const char* key : {"spacehil_version", "mujoco_version", "eigen_version", "hdf5_version",
                          "created_utc", "closed_utc"}) {
    ASSERT_TRUE(log.strings.count(key)) << key;
    EXPECT_FALSE(log.strings.at(key).empty()) << key;
  }
  EXPECT_EQ(log.strings.at("hdf5_version").rfind("1.", 0), 0u);
  EXPECT_EQ(log.units.at("theta_measured"), "rad");
  EXPECT_EQ(log.units.at("dtheta_estimated"), "rad/s");
  EXPECT_EQ(log.units.at("tau_measured"), "N m");
  EXPECT_EQ(log.units.at("r_s_ine"), "m");
  EXPECT_EQ(log.units.at("t"), "s");
  for (const LogField& f : log_fields())
    if (log_field_present(f, 1)) EXPECT_FALSE(log.units.at(f.name).empty()) << f.name;
  EXPECT_FALSE(log.has("r_ees_ine")) << "one end effector: r_ee_ine says it all";
  EXPECT_EQ(log.n_end_effectors, 1);
  // Shapes: [N] scalars, [N x n] joints, [N x 3|4|6] vectors.
  EXPECT_EQ(log.scalar("t").size(), kRecords);
  EXPECT_EQ(log.array("theta_measured").rows(), static_cast<Eigen::Index>(kRecords));
  EXPECT_EQ(log.array("theta_measured").cols(), 7);
  EXPECT_EQ(log.array("q_ine_sat").cols(), 4);
  EXPECT_EQ(log.array("error").cols(), 6);
  EXPECT_EQ(log.array("r_ee_ine").cols(), 3);
  EXPECT_EQ(count_mismatches(log, 7, kRecords), 0);
  EXPECT_THROW((void)log.scalar("theta_measured"), RunLogError);
  EXPECT_THROW((void)log.array("no_such_dataset"), RunLogError);
}

// A system with several end effectors: their poses and targets in 3 columns each, named.
TEST(RunLogWriter, EveryEndEffectorOfASystemWithSeveral) {
  const std::string path = temp_path("two_ees.h5");
  RunLogAttributes attributes = test_attributes();
  attributes.end_effectors = {"left_tcp", "right_tcp"};
  write_log(path, 17, 1500, {}, attributes);
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.complete);
  for (const auto& w : log.warnings) ADD_FAILURE() << "warning: " << w;
  EXPECT_EQ(log.n_end_effectors, 2);
  EXPECT_EQ(log.end_effectors, attributes.end_effectors);
  EXPECT_EQ(log.array("r_ees_ine").cols(), 6);
  EXPECT_EQ(log.array("Theta_ees_desired_ine").cols(), 6);
  EXPECT_EQ(log.units.at("r_ees_ine"), "m");
  EXPECT_EQ(count_mismatches(log, 17, 1500, 0, 2), 0);
  EXPECT_EQ(log_field_column_labels(*find_log_field("Theta_ees_ine"), 17, log.end_effectors),
            (std::vector<std::string>{"left_tcp_z", "left_tcp_y", "left_tcp_x", "right_tcp_z",
                                      "right_tcp_y", "right_tcp_x"}));
  EXPECT_EQ(log_record_bytes(17, true, 2), log_record_bytes(17, true, 1) + 4 * 6 * 8);
  attributes.end_effectors.assign(kMaxEndEffectors + 1, "e");
  EXPECT_THROW(RunLogWriter(temp_path("too_many_ees.h5"), 7, attributes), std::invalid_argument);
}

TEST(RunLogWriter, JointArraysHoldOnlyTheArmsJoints) {
  const std::string path = temp_path("three_joints.h5");
  write_log(path, 3, 1500);
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.complete);
  EXPECT_EQ(log.n_joints, 3);
  for (const char* name :
       {"theta_measured", "theta_commanded", "dtheta_estimated", "dtheta_desired", "tau_measured"}) {
    EXPECT_EQ(log.array(name).cols(), 3) << name;
  }
  EXPECT_EQ(count_mismatches(log, 3, 1500), 0);
}

// Only the datasets asked for (render's span of a log): the same values as the full read, the
// attributes, and a complete log stays complete.
TEST(RunLogReader, ChosenDatasetsOnly) {
  const std::string path = temp_path("chosen.h5");
  write_log(path, 3, 1500);
  const RunLog full = read_run_log(path);
  const RunLog part = read_run_log(path, {"t", "theta_measured"});
  EXPECT_TRUE(part.complete);
  EXPECT_EQ(part.records, full.records);
  EXPECT_EQ(part.scalars.size(), 1u);
  EXPECT_EQ(part.arrays.size(), 1u);
  EXPECT_EQ(part.scalar("t"), full.scalar("t"));
  EXPECT_EQ(part.array("theta_measured"), full.array("theta_measured"));
  EXPECT_EQ(part.scenario_yaml, full.scenario_yaml);
  EXPECT_FALSE(part.has("r_ee_ine"));
}

TEST(RunLogWriter, EmptyRunGivesAValidCompleteLog) {
  const std::string path = temp_path("empty.h5");
  write_log(path, 7, 0);
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.complete);
  EXPECT_EQ(log.records, 0u);
  EXPECT_EQ(log.array("theta_measured").cols(), 7);
}

TEST(RunLogWriter, FullQueueDropsAndCountsRecords) {
  const std::string path = temp_path("drops.h5");
  RunLogOptions options;
  options.queue_capacity = 1000;  // -> 1024
  RunLogWriter w(path, 7, test_attributes(), options);
  ASSERT_TRUE(w.healthy()) << w.error();
  EXPECT_EQ(w.queue_capacity(), 1024u);
  w.hold_writer();
  std::size_t accepted = 0;
  for (std::uint64_t i = 0; i < 1100; ++i) accepted += w.push(synthetic_record(i));
  EXPECT_EQ(accepted, 1024u);
  EXPECT_EQ(w.dropped(), 76u);
  EXPECT_EQ(w.pushed(), 1024u);
  w.release_writer();
  ASSERT_TRUE(w.close({{"x", 1.0}})) << w.error();
  EXPECT_FALSE(w.push(synthetic_record(0)));  // closed
  EXPECT_EQ(w.dropped(), 77u);
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.complete);
  EXPECT_EQ(log.records, 1024u);
  EXPECT_EQ(log.numbers.at("dropped_count"), 76.0);
  EXPECT_EQ(count_mismatches(log, 7, 1024), 0);  // the first 1024, in order
}

TEST(RunLogWriter, PushPerformsNoHeapAllocation) {
  ASSERT_TRUE(test::allocation_counter_works());
  const std::string path = temp_path("alloc.h5");
  RunLogWriter w(path, 7, test_attributes());
  ASSERT_TRUE(w.healthy()) << w.error();
  const LogRecord r = synthetic_record(1);
  // The counter counts every thread: hold the writer thread (HDF5 allocates) while the
  // producer side runs, including the queue-full path.
  w.hold_writer();
  std::size_t accepted = 0;
  const std::size_t n = w.queue_capacity() + 1000;
  const auto t0 = std::chrono::steady_clock::now();
  const long allocations = test::heap_allocations_during([&] {
    for (std::size_t k = 0; k < n; ++k) accepted += w.push(r);
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  w.release_writer();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(accepted, w.queue_capacity());
  EXPECT_EQ(w.dropped(), 1000u);
  std::cout << "[ measure  ] push: " << 1e9 * seconds / static_cast<double>(n)
            << " ns per record (" << sizeof(LogRecord) << " B, writer held)\n";
  ASSERT_TRUE(w.close()) << w.error();

  // An unhealthy writer's push allocates nothing either.
  RunLogWriter bad(temp_path("no/such/dir/x.h5"), 7, test_attributes());
  ASSERT_FALSE(bad.healthy());
  EXPECT_EQ(test::heap_allocations_during([&] {
              for (int k = 0; k < 100; ++k) bad.push(r);
            }),
            0);
}

TEST(RunLogWriter, ThroughputFarAboveTheControlRate) {
  const std::string path = temp_path("throughput.h5");
  constexpr std::size_t kRecords = 300'000;  // 5 min of a 1 kHz run
  std::vector<LogRecord> records(4096);
  for (std::size_t i = 0; i < records.size(); ++i) records[i] = synthetic_record(i);
  const auto c0 = std::chrono::steady_clock::now();
  RunLogWriter w(path, 7, test_attributes());
  const double construct = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  ASSERT_TRUE(w.healthy()) << w.error();
  std::uint64_t retries = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < kRecords; ++i) {
    LogRecord r = records[i % records.size()];
    r.cycle = i;
    while (!w.push(r)) {
      ++retries;
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
  ASSERT_TRUE(w.close()) << w.error();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = static_cast<double>(kRecords) / seconds;
  const double mb = static_cast<double>(fs::file_size(path)) / 1e6;
  std::cout << "[ measure  ] writer: " << kRecords << " records in " << seconds << " s = " << rate
            << " records/s, " << mb / seconds << " MB/s of file (" << mb << " MB, "
            << 1e6 * mb / static_cast<double>(kRecords) << " B/record); " << w.flushes()
            << " flushes, longest write+flush " << 1e3 * w.max_write_seconds()
            << " ms; constructor (queue of " << w.queue_capacity() << " records, file) "
            << 1e3 * construct << " ms; producer retries " << retries << "\n";
  EXPECT_GT(rate, 20'000.0);  // 20x a 1 kHz loop, on a loaded 2-core machine
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.complete);
  ASSERT_EQ(log.records, kRecords);
  for (std::size_t i = 0; i < kRecords; i += 997) {
    EXPECT_EQ(log.scalar("cycle")[i], static_cast<double>(i));
  }
  fs::remove(path);  // 200 MB
}

TEST(RunLogWriter, FlushesAtLeastOncePerSecondWhileRunning) {
  const std::string path = temp_path("live.h5");
  RunLogWriter w(path, 7, test_attributes());
  ASSERT_TRUE(w.healthy()) << w.error();
  for (std::uint64_t i = 0; i < 200; ++i) ASSERT_TRUE(w.push(synthetic_record(i)));
  // No close: a reader of the live file sees the records within the flush interval.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  EXPECT_GE(w.flushes(), 1u);
  EXPECT_EQ(w.written(), 200u);
  const RunLog live = read_run_log(path);
  EXPECT_FALSE(live.complete);
  EXPECT_EQ(live.records, 200u);
  EXPECT_EQ(count_mismatches(live, 7, 200), 0);
  ASSERT_TRUE(w.close()) << w.error();
  EXPECT_TRUE(read_run_log(path).complete);
}

TEST(RunLogWriter, CannotCreateFileIsReportedNotThrown) {
  const std::string path = temp_path("missing_dir/sub/run.h5");
  std::unique_ptr<RunLogWriter> w;
  ASSERT_NO_THROW(w = std::make_unique<RunLogWriter>(path, 7, test_attributes()));
  EXPECT_FALSE(w->healthy());
  EXPECT_NE(w->error().find(path), std::string::npos) << w->error();
  EXPECT_NE(w->error().find("cannot create"), std::string::npos) << w->error();
  EXPECT_FALSE(w->push(synthetic_record(0)));
  EXPECT_EQ(w->dropped(), 1u);
  EXPECT_FALSE(w->close());
  EXPECT_THROW(RunLogWriter(temp_path("x.h5"), 0, test_attributes()), std::invalid_argument);
  EXPECT_THROW(RunLogWriter(temp_path("x.h5"), kMaxJoints + 1, test_attributes()),
               std::invalid_argument);
}

// A child process logs at 1 kHz and is SIGKILLed mid-run: the file must hold (at least) every
// record pushed up to 1 s before the kill, exactly, and say it is incomplete.
TEST(RunLogCrash, SigkillMidRunLeavesReadableFileUpToTheLastFlush) {
  const std::string path = temp_path("killed.h5");
  auto* shared = static_cast<std::atomic<std::uint64_t>*>(
      ::mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(shared, MAP_FAILED);
  new (shared) std::atomic<std::uint64_t>(0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    RunLogWriter w(path, 7, test_attributes());
    if (!w.healthy()) ::_exit(3);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (std::uint64_t i = 0;; ++i) {
      if (!w.push(synthetic_record(i))) ::_exit(4);
      shared->store(i + 1, std::memory_order_release);
      next.tv_nsec += 1'000'000;
      if (next.tv_nsec >= 1'000'000'000) {
        next.tv_nsec -= 1'000'000'000;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1700));
  const std::uint64_t pushed_1s_before = shared->load(std::memory_order_acquire);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::uint64_t pushed_total = shared->load(std::memory_order_acquire);
  ::munmap(shared, 4096);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "child ended otherwise: status " << status;
  ASSERT_GT(pushed_1s_before, 500u);

  const RunLog log = read_run_log(path);
  EXPECT_FALSE(log.complete);
  EXPECT_FALSE(log.warnings.empty());
  EXPECT_GE(log.records, pushed_1s_before);
  EXPECT_LE(log.records, pushed_total);
  EXPECT_EQ(count_mismatches(log, 7, log.records), 0);
  std::cout << "[ measure  ] killed after " << pushed_total << " records; file holds "
            << log.records << " (" << pushed_1s_before << " were pushed 1 s before the kill)\n";

  if (h5py_available()) {
    const Command c = run_h5py(path, 7, pushed_1s_before, false);
    EXPECT_EQ(c.exit_code, 0) << c.out;
    EXPECT_EQ(c.out.rfind("OK ", 0), 0u) << c.out;
  }
}

// Disk full (simulated with RLIMIT_FSIZE in a child): the writer turns unhealthy with a
// message naming the file, push() keeps returning promptly, and nothing throws or crashes.
TEST(RunLogCrash, DiskFullIsReportedAndTheFileStaysReadable) {
  const std::string path = temp_path("disk_full.h5");
  struct Shared {
    std::atomic<int> stage{0};
    std::atomic<std::uint64_t> written{0};
    char error[4096];
  };
  auto* shared = static_cast<Shared*>(::mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE,
                                             MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(shared, MAP_FAILED);
  new (shared) Shared();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG instead
    rlimit limit{3'000'000, 3'000'000};  // a few chunk rows (~700 kB each)
    ::setrlimit(RLIMIT_FSIZE, &limit);
    RunLogOptions options;
    options.flush_interval = 0.05;
    RunLogWriter w(path, 7, test_attributes(), options);
    if (!w.healthy()) ::_exit(3);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    std::uint64_t i = 0;
    while (w.healthy() && std::chrono::steady_clock::now() < deadline) {
      w.push(synthetic_record(i++));  // ~10 kHz: batches of ~500 records between flushes
      if (i % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (w.healthy()) ::_exit(5);
    const bool closed_ok = w.close();
    const std::string e = w.error();
    std::snprintf(shared->error, sizeof shared->error, "%s", e.c_str());
    shared->written = w.written();
    ::_exit(closed_ok ? 6 : 0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string error = shared->error;
  const std::uint64_t written = shared->written;
  ::munmap(shared, sizeof(Shared));
  ASSERT_TRUE(WIFEXITED(status)) << "child crashed: status " << status;
  ASSERT_EQ(WEXITSTATUS(status), 0) << "child exit " << WEXITSTATUS(status);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  std::cout << "[ measure  ] disk full after " << written << " records: " << error.substr(0, 300)
            << "\n";
  // The file: readable up to the last successful flush, marked incomplete (or a clear error).
  try {
    const RunLog log = read_run_log(path);
    EXPECT_FALSE(log.complete);
    EXPECT_GT(written, 0u);
    EXPECT_GE(log.records, written);
    EXPECT_EQ(count_mismatches(log, 7, log.records), 0);
    std::cout << "[ measure  ] the disk-full file holds " << log.records << " records\n";
  } catch (const RunLogError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    ADD_FAILURE() << "disk-full file not readable: " << e.what();
  }
}

// ============================== Reader ==============================

TEST(RunLogReader, MissingFileGivesAClearError) {
  const std::string path = temp_path("does_not_exist.h5");
  try {
    (void)read_run_log(path);
    FAIL() << "no exception";
  } catch (const RunLogError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
}

TEST(RunLogReader, GarbageAndEmptyFilesGiveAClearError) {
  for (const std::string content : {std::string("this is not an HDF5 file\n1,2,3\n"),
                                    std::string(), std::string(5000, '\x89')}) {
    const std::string path = temp_path("garbage.h5");
    std::ofstream(path, std::ios::binary) << content;
    try {
      (void)read_run_log(path);
      FAIL() << "no exception for content of size " << content.size();
    } catch (const RunLogError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos) << e.what();
    }
  }
  try {
    (void)read_run_log(fs::temp_directory_path().string());
    FAIL() << "no exception for a directory";
  } catch (const RunLogError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
}

TEST(RunLogReader, OtherHdf5FileIsNotARunLog) {
  const std::string path = temp_path("other.h5");
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  try {
    (void)read_run_log(path);
    FAIL() << "no exception";
  } catch (const RunLogError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a spacehil run log"), std::string::npos)
        << e.what();
  }
}

TEST(RunLogReader, MissingDatasetIsNamed) {
  const std::string path = temp_path("missing_dataset.h5");
  write_log(path, 7, 100);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  ASSERT_GE(H5Ldelete(f, "tau_measured", H5P_DEFAULT), 0);
  H5Fclose(f);
  try {
    (void)read_run_log(path);
    FAIL() << "no exception";
  } catch (const RunLogError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'tau_measured' is missing"), std::string::npos)
        << e.what();
  }
}

TEST(RunLogReader, TruncatedFileReturnsTheRowsItHolds) {
  const std::string path = temp_path("full_for_truncation.h5");
  constexpr std::size_t kRecords = 20000;
  write_log(path, 7, kRecords);
  const std::string bytes = slurp(path);
  for (const double fraction : {0.5, 0.9}) {
    const std::string cut = temp_path("truncated.h5");
    const std::string cut_bytes =
        bytes.substr(0, static_cast<std::size_t>(static_cast<double>(bytes.size()) * fraction));
    std::ofstream(cut, std::ios::binary)
        .write(cut_bytes.data(), static_cast<std::streamsize>(cut_bytes.size()));
    try {
      const RunLog log = read_run_log(cut);
      EXPECT_EQ(slurp(cut), cut_bytes) << "the reader modified the file";
      EXPECT_FALSE(log.complete);
      EXPECT_TRUE(log.truncated);
      // The data of a cut file can be read only through the chunk indexes the cut left; where
      // HDF5 placed those depends on how the writer thread batched the records (each dataset's
      // index grows as its chunks are appended), so half a file may give no common row at all
      // (seen once the emulation's columns were added: 0 at 50 %, 10240-11264 rows at 90 %). A
      // killed writer leaves the indexes of its last flush (RunLogWriter's kill test).
      if (fraction > 0.8) EXPECT_GT(log.records, 0u);
      EXPECT_LT(log.records, kRecords);
      EXPECT_EQ(count_mismatches(log, 7, log.records), 0);
      std::cout << "[ measure  ] cut to " << fraction * 100 << "%: " << log.records << " of "
                << kRecords << " records readable\n";
    } catch (const RunLogError& e) {
      ADD_FAILURE() << "cut to " << fraction << ": " << e.what();
    }
  }
}

TEST(RunLogReader, UnwrittenTrailingRowsOfAnIncompleteLogAreDropped) {
  // What a writer killed between extending and writing a batch leaves: extents past the data
  // (fill values), some datasets longer than others, complete = 0.
  const std::string path = temp_path("fill_rows.h5");
  write_log(path, 7, 3000);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* name : {"theta_measured", "cycle", "t"}) {
    const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
    const hsize_t dims[2] = {3000 + 40, 7};
    ASSERT_GE(H5Dset_extent(ds, dims), 0) << name;
    H5Dclose(ds);
  }
  const hid_t attr = H5Aopen(f, "complete", H5P_DEFAULT);
  const int zero = 0;
  H5Awrite(attr, H5T_NATIVE_INT, &zero);
  H5Aclose(attr);
  H5Fclose(f);
  const RunLog log = read_run_log(path);
  EXPECT_FALSE(log.complete);
  EXPECT_EQ(log.records, 3000u);
  EXPECT_EQ(count_mismatches(log, 7, 3000), 0);
}

// ============================== CSV ==============================

TEST(RunLogCsv, ExportHasTheColumnsUnitsAndValues) {
  const std::string path = temp_path("csv.h5");
  constexpr std::size_t kRecords = 2500;
  write_log(path, 7, kRecords, {{"rms_error", 0.25}});
  const RunLog log = read_run_log(path);
  const std::string dir = temp_path("csv_out");
  fs::remove_all(dir);
  export_csv(log, dir);

  std::map<std::string, std::vector<std::string>> headers;
  std::map<std::string, std::vector<std::vector<double>>> rows;
  for (const std::string& g : csv_group_names()) {
    std::ifstream in(dir + "/" + g + ".csv");
    ASSERT_TRUE(in) << g;
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    headers[g] = split(line);
    while (std::getline(in, line)) {
      std::vector<double> values;
      for (const std::string& cell : split(line)) {
        double v = 0.0;
        const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
        EXPECT_TRUE(ec == std::errc() && end == cell.data() + cell.size()) << g << ": " << cell;
        values.push_back(v);
      }
      EXPECT_EQ(values.size(), headers[g].size()) << g;
      rows[g].push_back(values);
    }
    EXPECT_EQ(rows[g].size(), kRecords) << g;
  }
  // joints.csv: t, then theta_measured_1..7, theta_commanded_*, dtheta_estimated_*,
  // dtheta_desired_*, tau_measured_*.
  std::vector<std::string> want = {"t [s]"};
  for (const auto& [name, unit] : std::vector<std::pair<std::string, std::string>>{
           {"theta_measured", "rad"}, {"theta_commanded", "rad"}, {"dtheta_estimated", "rad/s"},
           {"dtheta_desired", "rad/s"}, {"tau_measured", "N m"}}) {
    for (int j = 1; j <= 7; ++j) want.push_back(name + "_" + std::to_string(j) + " [" + unit + "]");
  }
  EXPECT_EQ(headers["joints"], want);
  EXPECT_EQ(headers["timing"].front(), "cycle [1]");
  EXPECT_EQ(headers["timing"][1], "t [s]");
  EXPECT_EQ(headers["satellite"].front(), "t [s]");
  auto column = [&](const std::string& g, const std::string& h) -> long {
    const auto& hs = headers[g];
    const auto it = std::find(hs.begin(), hs.end(), h);
    return it == hs.end() ? -1 : static_cast<long>(it - hs.begin());
  };
  EXPECT_GE(column("satellite", "r_s_ine_x [m]"), 0);
  EXPECT_GE(column("satellite", "Theta_s_ine_z [rad]"), 0);
  EXPECT_GE(column("satellite", "q_ine_sat_w [1]"), 0);
  EXPECT_GE(column("satellite", "omega_s_ine_z [rad/s]"), 0);
  EXPECT_GE(column("end_effector", "error_x [m]"), 0);
  EXPECT_GE(column("end_effector", "error_rot_z [rad]"), 0);
  EXPECT_GE(column("end_effector", "r_ee_desired_ine_y [m]"), 0);
  EXPECT_GE(column("control", "manipulability [1]"), 0);
  EXPECT_EQ(headers["timing"].size(), 8u);
  EXPECT_EQ(headers["joints"].size(), 1u + 5u * 7u);
  EXPECT_EQ(headers["satellite"].size(), 1u + 3 + 3 + 4 + 3 + 3);
  EXPECT_EQ(headers["end_effector"].size(), 1u + 6 * 3 + 6);
  EXPECT_EQ(headers["control"].size(), 1u + 4);

  // Values: exact (shortest round-trip formatting).
  long bad = 0;
  for (std::size_t i = 0; i < kRecords; ++i) {
    const LogRecord r = synthetic_record(i);
    const auto& j = rows["joints"][i];
    bad += j[0] != r.t;
    for (std::size_t k = 0; k < 7; ++k) {
      bad += j[1 + k] != r.theta_measured[k];
      bad += j[1 + 21 + k] != r.dtheta_desired[k];
      bad += static_cast<float>(j[1 + 28 + k]) != static_cast<float>(r.tau_measured[k]);
    }
    bad += rows["timing"][i][0] != static_cast<double>(r.cycle);
    bad += rows["timing"][i][6] != static_cast<double>(r.faults);
    bad += rows["satellite"][i][static_cast<std::size_t>(column("satellite", "q_ine_sat_y [1]"))] !=
           r.q_ine_sat[2];
    bad += rows["end_effector"][i][static_cast<std::size_t>(
               column("end_effector", "error_rot_x [rad]"))] != r.error[3];
    bad += static_cast<float>(rows["control"][i][1]) != static_cast<float>(r.manipulability);
  }
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(slurp(dir + "/scenario.yaml"), test_attributes().scenario_yaml);
  const std::string attrs = slurp(dir + "/attributes.csv");
  EXPECT_NE(attrs.find("\ncomplete,1\n"), std::string::npos) << attrs;
  EXPECT_NE(attrs.find("\nsummary_rms_error,0.25\n"), std::string::npos) << attrs;
  EXPECT_NE(attrs.find("\nrecord_count,2500\n"), std::string::npos) << attrs;
  EXPECT_EQ(attrs.find("scenario_yaml"), std::string::npos);
}

// `plain` is the format before issue 17 (no filter, every float column float64): the default
// log must read like it, bit for bit, but for the float32 columns, which must be its values
// rounded to float.
TEST(RunLogWriter, CompressedLogReadsBitForBitLikeAnUncompressedOne) {
  const std::string plain = temp_path("plain.h5"), packed = temp_path("packed.h5");
  constexpr std::size_t kRecords = 6000;
  for (const auto& [path, level] : {std::pair{plain, 0}, std::pair{packed, 1}}) {
    RunLogOptions o;
    o.deflate_level = level;
    o.single_precision = level != 0;
    RunLogWriter w(path, 7, test_attributes(), o);
    ASSERT_TRUE(w.healthy()) << w.error();
    for (std::size_t i = 0; i < kRecords; ++i)
      while (!w.push(synthetic_record(i))) std::this_thread::yield();
    ASSERT_TRUE(w.close()) << w.error();
  }
  // The filters are really on the datasets of the compressed file, and off in the other.
  auto filters = [](const std::string& path) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "theta_measured", H5P_DEFAULT);
    const hid_t p = H5Dget_create_plist(d);
    std::vector<H5Z_filter_t> ids;
    for (int i = 0; i < H5Pget_nfilters(p); ++i) {
      unsigned flags = 0;
      std::size_t nelem = 0;
      ids.push_back(H5Pget_filter2(p, static_cast<unsigned>(i), &flags, &nelem, nullptr, 0,
                                   nullptr, nullptr));
    }
    H5Pclose(p);
    H5Dclose(d);
    H5Fclose(f);
    return ids;
  };
  EXPECT_TRUE(filters(plain).empty());
  EXPECT_EQ(filters(packed), (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE}));
  const RunLog a = read_run_log(plain), b = read_run_log(packed);
  ASSERT_EQ(a.records, kRecords);
  ASSERT_EQ(b.records, kRecords);
  EXPECT_TRUE(a.single_precision.empty());
  EXPECT_EQ(b.single_precision, kSinglePrecision);
  for (const LogField& f : log_fields()) {
    if (!log_field_present(f, 1)) continue;
    std::vector<double> x, y;
    if (a.scalars.count(f.name)) {
      x = a.scalar(f.name);
      y = b.scalar(f.name);
    } else {
      const Eigen::MatrixXd& ax = a.array(f.name);
      const Eigen::MatrixXd& by = b.array(f.name);
      ASSERT_EQ(ax.cols(), by.cols()) << f.name;
      x.assign(ax.data(), ax.data() + ax.size());
      y.assign(by.data(), by.data() + by.size());
    }
    ASSERT_EQ(x.size(), y.size()) << f.name;
    for (double& v : x) v = stored(f.name, v);
    EXPECT_EQ(std::memcmp(x.data(), y.data(), sizeof(double) * x.size()), 0) << f.name;
  }
  EXPECT_EQ(count_mismatches(b, 7, kRecords), 0);
  const auto plain_size = fs::file_size(plain), packed_size = fs::file_size(packed);
  std::cout << "[ measure  ] " << kRecords << " synthetic records: " << plain_size
            << " B uncompressed and float64, " << packed_size
            << " B with shuffle + deflate 1 and the float32 columns\n";
  EXPECT_LT(packed_size, plain_size);
  if (h5py_available()) {
    const Command c = run_h5py(packed, 7, kRecords, true);
    EXPECT_EQ(c.exit_code, 0) << c.out;
    EXPECT_EQ(c.out, "OK 6000\n");
  }
}

// ============================== h5py ==============================

TEST(RunLogH5py, IndependentReaderSeesTheSameFile) {
  if (!h5py_available()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const std::string path = temp_path("h5py.h5");
  write_log(path, 7, 4321);
  const Command c = run_h5py(path, 7, 4321, true);
  EXPECT_EQ(c.exit_code, 0) << c.out;
  EXPECT_EQ(c.out, "OK 4321\n");
}

// ============================== Pace and back-pressure ==============================

// push_wait() (simulated time): a producer far faster than the writer loses nothing; it waits.
TEST(RunLogWriter, PushWaitLosesNothingWhenTheProducerOutrunsTheWriter) {
  const std::string path = temp_path("push_wait.h5");
  RunLogOptions options;
  options.queue_capacity = 256;
  RunLogWriter w(path, 7, test_attributes(), options);
  ASSERT_TRUE(w.healthy()) << w.error();
  constexpr std::size_t kRecords = 20000;
  for (std::size_t i = 0; i < kRecords; ++i) ASSERT_TRUE(w.push_wait(synthetic_record(i)));
  EXPECT_GT(w.full_waits(), 0u) << "the queue never filled: the test proves nothing";
  ASSERT_TRUE(w.close()) << w.error();
  EXPECT_EQ(w.dropped(), 0u);
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.complete);
  ASSERT_EQ(log.records, kRecords);
  EXPECT_EQ(count_mismatches(log, 7, kRecords), 0);
  EXPECT_FALSE(w.push_wait(synthetic_record(0)));  // closed: refused, not waited for
}

// Records at 1 kHz for 3 s with the chunk length run_log_chunk_records() picks: every chunk
// fills before the flush interval is up and is written once, so the file is no larger than the
// same records written in one go. With 1024-row chunks each chunk is written (and compressed)
// at every flush and its earlier copies stay in the file as dead space.
TEST(RunLogWriter, AOneKilohertzLogWritesEachChunkOnce) {
  const std::size_t chunk = run_log_chunk_records(0.001);
  EXPECT_EQ(chunk, 450u);
  constexpr std::size_t kRecords = 3000;
  auto write = [&](const std::string& path, std::size_t chunk_records, bool paced) {
    RunLogOptions o;
    o.chunk_records = chunk_records;
    RunLogWriter w(path, 7, test_attributes(), o);
    EXPECT_TRUE(w.healthy()) << w.error();
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (std::size_t i = 0; i < kRecords; ++i) {
      EXPECT_TRUE(w.push_wait(synthetic_record(i)));
      if (!paced) continue;
      next.tv_nsec += 1'000'000;
      if (next.tv_nsec >= 1'000'000'000) {
        next.tv_nsec -= 1'000'000'000;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
    EXPECT_TRUE(w.close()) << w.error();
    return static_cast<double>(fs::file_size(path));
  };
  const double at_once = write(temp_path("chunks_at_once.h5"), chunk, false);
  const double paced = write(temp_path("chunks_paced.h5"), chunk, true);
  std::cout << "[ measure  ] " << kRecords << " records, chunks of " << chunk << ": " << at_once
            << " B written at once, " << paced << " B at 1 kHz\n";
  EXPECT_LT(paced, 1.05 * at_once);
  EXPECT_EQ(count_mismatches(read_run_log(temp_path("chunks_paced.h5")), 7, kRecords), 0);
}
