// Run-log writer: LogRecords through a lock-free SPSC queue to a writer thread, which appends
// them to chunked, extendible HDF5 datasets.
//
// Crash safety. The file is written in SWMR (single-writer/multiple-reader) mode, HDF5 1.10
// file format: the library then orders its metadata writes so that the file on disk is
// consistent at every moment, for readers during the run as well as after a crash. Every batch
// write ends with H5Fflush (at least every flush_interval), so a crash, Ctrl-C or SIGKILL loses
// at most the records since the last flush. H5Fflush does not fsync: the data is safe against
// the process dying, not against the machine losing power. A file whose writer died keeps the
// superblock's "open for SWMR write" flag: plain HDF5 opens refuse it, SWMR-read opens
// (h5py.File(path, "r", swmr=True)) and read_run_log() accept it, `h5clear -s FILE` clears it.
//
// Datasets that were extended but whose rows were not yet written read as their fill value:
// NaN for float64 datasets, all bits set for the integer ones (cycle, faults,
// deadline_misses); read_run_log() drops such trailing rows of an incomplete file.
//
// close() closes the SWMR file, then reopens it normally to add the final attributes (SWMR
// writers cannot create attributes), complete=1 last.
#include "spacehil/io/run_log.hpp"

#include "spacehil/io/hdf5_id.hpp"
#include "spacehil/util/realtime.hpp"
#include "spacehil/util/clock.hpp"

#include <hdf5.h>
#include <mujoco/mujoco.h>
#include <pthread.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace spacehil::io {

static_assert(std::is_same_v<hid_t, std::int64_t>, "HDF5 >= 1.10 (64-bit hid_t) required");
static_assert(std::is_same_v<herr_t, int>);
static_assert(std::is_standard_layout_v<LogRecord>);

#ifndef SPACEHIL_VERSION
// src/CMakeLists.txt does not pass PROJECT_VERSION yet; keep in step with CMakeLists.txt.
#define SPACEHIL_VERSION "0.1.0"
#endif

using detail::Id;

namespace {

#define SPACEHIL_LOG_FIELD(member, type, columns, unit, column_units, labels, group, description) \
  LogField {                                                                                      \
    #member, offsetof(LogRecord, member), LogFieldType::type, columns, unit, column_units, labels, \
        group, description                                                                        \
  }

constexpr std::array kFields{
    SPACEHIL_LOG_FIELD(cycle, UInt64, 1, "1", "", "", "timing", "loop iteration index"),
    SPACEHIL_LOG_FIELD(t, Float64, 1, "s", "", "", "timing",
                       "time of the measurement since the run's start, on the robot's clock"),
    SPACEHIL_LOG_FIELD(t_robot, Float64, 1, "s", "", "", "timing", "robot time stamp"),
    SPACEHIL_LOG_FIELD(period, Float32, 1, "s", "", "", "timing",
                       "time since the previous iteration"),
    SPACEHIL_LOG_FIELD(compute_time, Float32, 1, "s", "", "", "timing",
                       "model plant iteration (steps 2-5)"),
    SPACEHIL_LOG_FIELD(wake_lateness, Float32, 1, "s", "", "", "timing",
                       "real-time mode: how late the loop woke"),
    SPACEHIL_LOG_FIELD(faults, UInt32, 1, "1", "", "", "timing",
                       "FaultFlags bits: 1 command dropped, 2 command delayed, 4 long iteration, "
                       "8 deadline miss, 16 velocity limited, 32 joint-limit margin"),
    SPACEHIL_LOG_FIELD(deadline_misses, UInt32, 1, "1", "", "", "timing",
                       "deadline misses so far (cumulative)"),
    SPACEHIL_LOG_FIELD(theta_measured, Float64, 0, "rad", "", "", "joints",
                       "measured joint angles"),
    SPACEHIL_LOG_FIELD(theta_commanded, Float64, 0, "rad", "", "", "joints",
                       "joint angles commanded to the robot (its servo setpoint)"),
    SPACEHIL_LOG_FIELD(dtheta_estimated, Float32, 0, "rad/s", "", "", "joints",
                       "joint velocities estimated from the measurements (step 2)"),
    SPACEHIL_LOG_FIELD(dtheta_desired, Float64, 0, "rad/s", "", "", "joints",
                       "desired joint velocities (step 5, sent in step 6)"),
    SPACEHIL_LOG_FIELD(tau_measured, Float32, 0, "N m", "", "", "joints",
                       "measured joint torques"),
    SPACEHIL_LOG_FIELD(r_s_ine, Float64, 3, "m", "", "x,y,z", "satellite",
                       "satellite CoM position in Pi_ine"),
    SPACEHIL_LOG_FIELD(Theta_s_ine, Float64, 3, "rad", "", "z,y,x", "satellite",
                       "satellite attitude, ZYX Euler angles [psi_z, theta_y, phi_x]"),
    SPACEHIL_LOG_FIELD(q_ine_sat, Float64, 4, "1", "", "w,x,y,z", "satellite",
                       "satellite attitude as a unit quaternion (Pi_sat in Pi_ine)"),
    SPACEHIL_LOG_FIELD(v_s_ine, Float64, 3, "m/s", "", "x,y,z", "satellite",
                       "satellite CoM velocity, inertial"),
    SPACEHIL_LOG_FIELD(omega_s_ine, Float64, 3, "rad/s", "", "x,y,z", "satellite",
                       "satellite angular velocity, inertial axes"),
    SPACEHIL_LOG_FIELD(r_ee_ine, Float64, 3, "m", "", "x,y,z", "end_effector",
                       "end-effector position in Pi_ine (eq. 12)"),
    SPACEHIL_LOG_FIELD(Theta_ee_ine, Float64, 3, "rad", "", "z,y,x", "end_effector",
                       "end-effector orientation in Pi_ine, ZYX Euler angles"),
    SPACEHIL_LOG_FIELD(r_ee_base, Float64, 3, "m", "", "x,y,z", "end_effector",
                       "end-effector position measured by the robot, base frame"),
    SPACEHIL_LOG_FIELD(Theta_ee_base, Float64, 3, "rad", "", "z,y,x", "end_effector",
                       "end-effector orientation measured by the robot, base frame, ZYX"),
    SPACEHIL_LOG_FIELD(r_ee_desired_ine, Float64, 3, "m", "", "x,y,z", "end_effector",
                       "desired end-effector position in Pi_ine"),
    SPACEHIL_LOG_FIELD(Theta_ee_desired_ine, Float64, 3, "rad", "", "z,y,x", "end_effector",
                       "desired end-effector orientation in Pi_ine, ZYX Euler angles"),
    SPACEHIL_LOG_FIELD(error, Float32, 6, "m (columns 1-3), rad (columns 4-6)",
                       "m,m,m,rad,rad,rad", "x,y,z,rot_x,rot_y,rot_z", "end_effector",
                       "end-effector pose error [r_des - r_act; orientation error, inertial axes]"),
    SPACEHIL_LOG_FIELD(manipulability, Float32, 1, "1", "", "", "control",
                       "sqrt(det(J_d J_d^T)), J_d in SI units"),
    SPACEHIL_LOG_FIELD(sigma_min, Float32, 1, "1", "", "", "control",
                       "smallest singular value of J_d, SI units"),
    SPACEHIL_LOG_FIELD(damping, Float32, 1, "1", "", "", "control",
                       "damped-least-squares lambda used this cycle"),
    SPACEHIL_LOG_FIELD(velocity_scale, Float32, 1, "1", "", "", "control",
                       "factor (<= 1) applied to the joint velocities to respect their limits"),
    SPACEHIL_LOG_FIELD(r_ees_ine, Float64, -3, "m", "", "x,y,z", "end_effector",
                       "position of every end effector in Pi_ine (eq. 12), 3 columns each, in the "
                       "order of the end_effectors attribute"),
    SPACEHIL_LOG_FIELD(Theta_ees_ine, Float64, -3, "rad", "", "z,y,x", "end_effector",
                       "orientation of every end effector in Pi_ine, ZYX Euler angles"),
    SPACEHIL_LOG_FIELD(r_ees_desired_ine, Float64, -3, "m", "", "x,y,z", "end_effector",
                       "desired position of every end effector in Pi_ine"),
    SPACEHIL_LOG_FIELD(Theta_ees_desired_ine, Float64, -3, "rad", "", "z,y,x", "end_effector",
                       "desired orientation of every end effector in Pi_ine, ZYX Euler angles"),
    SPACEHIL_LOG_FIELD(capture_phase, UInt32, 1, "1", "", "", "capture",
                       "capture phase: 0 off, 1 approach, 2 synchronise, 3 final approach, "
                       "4 grasp, 5 detumble, 6 done, 7 retreat, 8 aborted"),
    SPACEHIL_LOG_FIELD(capture_abort, UInt32, 1, "1", "", "", "capture",
                       "abort reason: 0 none, 1 timeout, 2 lost tracking, 3 limits, "
                       "4 grasp rejected"),
    SPACEHIL_LOG_FIELD(r_target_ine, Float64, 3, "m", "", "x,y,z", "target",
                       "target CoM position in Pi_ine (an emulation's moving mock-up: the box centre)"),
    SPACEHIL_LOG_FIELD(q_ine_target, Float64, 4, "1", "", "w,x,y,z", "target",
                       "target attitude as a unit quaternion (an emulation's moving mock-up: the box axes)"),
    SPACEHIL_LOG_FIELD(v_target_ine, Float64, 3, "m/s", "", "x,y,z", "target",
                       "target CoM velocity, inertial"),
    SPACEHIL_LOG_FIELD(omega_target_ine, Float64, 3, "rad/s", "", "x,y,z", "target",
                       "target angular velocity, inertial axes"),
    SPACEHIL_LOG_FIELD(r_fixture_ine, Float64, 3, "m", "", "x,y,z", "target",
                       "grasp fixture position in Pi_ine"),
    SPACEHIL_LOG_FIELD(Theta_fixture_ine, Float64, 3, "rad", "", "z,y,x", "target",
                       "grasp fixture orientation in Pi_ine, ZYX Euler angles"),
    SPACEHIL_LOG_FIELD(capture_pose_error, Float64, 6, "m (columns 1-3), rad (columns 4-6)",
                       "m,m,m,rad,rad,rad", "x,y,z,rot_x,rot_y,rot_z", "capture",
                       "fixture pose relative to the end effector [r_f - r_ee; rotation vector "
                       "of R_f R_ee^T], inertial axes"),
    SPACEHIL_LOG_FIELD(capture_twist_error, Float64, 6, "m/s (columns 1-3), rad/s (4-6)",
                       "m/s,m/s,m/s,rad/s,rad/s,rad/s", "x,y,z,rot_x,rot_y,rot_z", "capture",
                       "fixture twist at the end-effector point minus the end effector's"),
    SPACEHIL_LOG_FIELD(standoff, Float64, 1, "m", "", "", "capture",
                       "current stand-off distance before the fixture"),
    SPACEHIL_LOG_FIELD(momentum, Float64, 6, "N s (columns 1-3), N m s (4-6)",
                       "N s,N s,N s,N m s,N m s,N m s", "x,y,z,x,y,z", "capture",
                       "servicer + target momentum [P; L about the inertial origin]"),
    SPACEHIL_LOG_FIELD(kinetic_energy, Float64, 1, "J", "", "", "capture",
                       "servicer + target kinetic energy"),
    SPACEHIL_LOG_FIELD(theta_emulated, Float64, 0, "rad", "", "", "emulation",
                       "joint angles of the emulated free-floating arm (eq. 4)"),
    SPACEHIL_LOG_FIELD(tau_external, Float32, 0, "N m", "", "", "emulation",
                       "external joint torques: the ground arm's model minus the measured torques (external_torque: "
                       "fri: the robot controller's own estimate)"),
    SPACEHIL_LOG_FIELD(tau_external_applied, Float32, 0, "N m", "", "", "emulation",
                       "external joint torques the emulated arm gets (after the sensing delay)"),
    SPACEHIL_LOG_FIELD(tau_space, Float32, 0, "N m", "", "", "emulation",
                       "the space manipulator's own joint torques (space controller)"),
    SPACEHIL_LOG_FIELD(tau_passivity, Float32, 0, "N m", "", "", "emulation",
                       "the passivity controller's damping torques (joint part of -beta M q_v)"),
    SPACEHIL_LOG_FIELD(emulation_kinetic_energy, Float64, 1, "J", "", "", "emulation",
                       "kinetic energy of the emulated free-floating system"),
    SPACEHIL_LOG_FIELD(work_environment, Float64, 1, "J", "", "", "emulation",
                       "work done on the robot by its environment (tau_external . dtheta_robot)"),
    SPACEHIL_LOG_FIELD(work_model, Float64, 1, "J", "", "", "emulation",
                       "work done on the emulated arm through the port (external + passivity)"),
    SPACEHIL_LOG_FIELD(work_space, Float64, 1, "J", "", "", "emulation",
                       "work done by the space controller on the emulated arm"),
    SPACEHIL_LOG_FIELD(dissipated_passivity, Float64, 1, "J", "", "", "emulation",
                       "energy taken out by the passivity controller"),
    SPACEHIL_LOG_FIELD(passivity_observer, Float64, 1, "J", "", "", "emulation",
                       "work_environment - work_model + dissipated_passivity: negative when the "
                       "port generated energy"),
    SPACEHIL_LOG_FIELD(passivity_alpha, Float32, 1, "1/s", "", "", "emulation",
                       "damping rate beta of the passivity controller this step "
                       "(tau_pc = -beta M q_v)"),
    SPACEHIL_LOG_FIELD(emulation_momentum, Float64, 6, "N s (columns 1-3), N m s (4-6)",
                       "N s,N s,N s,N m s,N m s,N m s", "x,y,z,x,y,z", "emulation",
                       "momentum of the emulated system [P; L about the inertial origin]"),
};
#undef SPACEHIL_LOG_FIELD

// Bytes of one value in LogRecord (a Float32 field is a double there).
constexpr std::size_t record_element_size(LogFieldType type) {
  return type == LogFieldType::UInt32 ? 4 : 8;
}
// Bytes of one value in the file.
constexpr std::size_t stored_element_size(LogFieldType type, bool single_precision) {
  return type == LogFieldType::UInt32 || (type == LogFieldType::Float32 && single_precision) ? 4
                                                                                             : 8;
}
constexpr std::size_t field_bytes(const LogField& f) {
  return record_element_size(f.type) *
         static_cast<std::size_t>(f.columns == 0  ? kMaxJoints
                                  : f.columns < 0 ? -f.columns * kMaxEndEffectors
                                                  : f.columns);
}
// Every byte of LogRecord belongs to exactly one field of the table, in order.
constexpr bool table_covers_log_record() {
  std::size_t offset = 0;
  for (const LogField& f : kFields) {
    if (f.offset != offset) return false;
    offset += field_bytes(f);
  }
  return offset == sizeof(LogRecord);
}
static_assert(table_covers_log_record(),
              "LogRecord changed: add/adjust its fields in kFields (src/spacehil/io/run_log.cpp), "
              "in declaration order, so that the run log keeps every field");

constexpr std::size_t kMaxFieldColumns =
    std::max<std::size_t>({kMaxJoints, 6, 3 * kMaxEndEffectors});

// The writer converts Float32 fields itself (write_batch), so the memory type is the file's.
hid_t file_type(LogFieldType t, bool single_precision) {
  switch (t) {
    case LogFieldType::UInt64: return H5T_STD_U64LE;
    case LogFieldType::UInt32: return H5T_STD_U32LE;
    case LogFieldType::Float32: return single_precision ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
    case LogFieldType::Float64: break;
  }
  return H5T_IEEE_F64LE;
}
hid_t memory_type(LogFieldType t, bool single_precision) {
  switch (t) {
    case LogFieldType::UInt64: return H5T_NATIVE_UINT64;
    case LogFieldType::UInt32: return H5T_NATIVE_UINT32;
    case LogFieldType::Float32: return single_precision ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE;
    case LogFieldType::Float64: break;
  }
  return H5T_NATIVE_DOUBLE;
}


// Replaces an existing attribute of the same name.
bool write_attribute(hid_t object, const std::string& name, hid_t file_t, hid_t mem_t,
                     const void* value) {
  if (H5Aexists(object, name.c_str()) > 0 && H5Adelete(object, name.c_str()) < 0) return false;
  Id space(H5Screate(H5S_SCALAR));
  if (!space.ok()) return false;
  Id attr(H5Acreate2(object, name.c_str(), file_t, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  return attr.ok() && H5Awrite(attr.get(), mem_t, value) >= 0;
}

bool write_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  Id type(H5Tcopy(H5T_C_S1));
  if (!type.ok() || H5Tset_size(type.get(), value.size() + 1) < 0 ||
      H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    return false;
  }
  return write_attribute(object, name, type.get(), type.get(), value.c_str());
}
bool write_double_attribute(hid_t object, const std::string& name, double value) {
  return write_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}
bool write_uint64_attribute(hid_t object, const std::string& name, std::uint64_t value) {
  return write_attribute(object, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}
bool write_int_attribute(hid_t object, const std::string& name, std::int32_t value) {
  return write_attribute(object, name, H5T_STD_I32LE, H5T_NATIVE_INT32, &value);
}

hid_t file_access_properties() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  // The 1.10 format (needed for SWMR), and no newer one, so that HDF5 1.10 readers (MATLAB
  // R2021b+, h5py) keep reading files written by later libraries.
  if (fapl >= 0) H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  // A dataset's chunk index (its extensible array) stays in memory while the dataset is open,
  // whatever the metadata cache's size: about 30 B per chunk, 7 MB an hour at 1 kHz. With
  // evict-on-close, write_batch() closing and reopening the datasets every
  // RunLogOptions::reopen_every writes drops it (docs/performance.md). The reader opens with
  // the same setting (HDF5 requires it of two opens in one process).
  if (fapl >= 0) H5Pset_evict_on_close(fapl, true);
  return fapl;
}

herr_t collect_error(unsigned /*n*/, const H5E_error2_t* e, void* client) {
  auto* lines = static_cast<std::vector<std::string>*>(client);
  std::string line = e->desc != nullptr ? e->desc : "";
  if (line.empty() && e->func_name != nullptr) line = std::string("error in ") + e->func_name;
  if (!line.empty() && std::find(lines->begin(), lines->end(), line) == lines->end()) {
    lines->push_back(line);
  }
  return 0;
}

}  // namespace

// ---- Table ----

std::span<const LogField> log_fields() { return kFields; }

const LogField* find_log_field(const std::string& name) {
  for (const LogField& f : kFields) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

int log_field_columns(const LogField& field, int n_joints, int n_ee) {
  return field.columns == 0 ? n_joints : field.columns < 0 ? -field.columns * n_ee : field.columns;
}

std::size_t log_record_bytes(int n_joints, bool single_precision, int n_ee) {
  std::size_t bytes = 0;
  for (const LogField& f : log_fields()) {
    if (!log_field_present(f, n_ee)) continue;
    bytes += stored_element_size(f.type, single_precision) *
             static_cast<std::size_t>(log_field_columns(f, n_joints, n_ee));
  }
  return bytes;
}

namespace {
std::vector<std::string> split_commas(const char* text) {
  std::vector<std::string> out;
  std::string s = text;
  if (s.empty()) return out;
  std::size_t start = 0;
  while (true) {
    const auto comma = s.find(',', start);
    out.push_back(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}
}  // namespace

std::vector<std::string> log_field_column_labels(const LogField& field, int n_joints,
                                                 const std::vector<std::string>& end_effectors) {
  if (field.columns == 1) return {};
  if (field.columns == 0) {
    std::vector<std::string> out;
    for (int i = 1; i <= n_joints; ++i) out.push_back(std::to_string(i));
    return out;
  }
  if (log_field_per_end_effector(field)) {
    std::vector<std::string> out;
    const std::size_t n_ee = std::max<std::size_t>(1, end_effectors.size());
    for (std::size_t k = 0; k < n_ee; ++k) {
      const std::string ee = k < end_effectors.size() ? end_effectors[k] : std::to_string(k + 1);
      for (const std::string& c : split_commas(field.column_labels)) out.push_back(ee + "_" + c);
    }
    return out;
  }
  return split_commas(field.column_labels);
}

std::string log_field_column_unit(const LogField& field, int column) {
  const auto units = split_commas(field.column_units);
  if (column >= 0 && static_cast<std::size_t>(column) < units.size()) {
    return units[static_cast<std::size_t>(column)];
  }
  return field.unit;
}

std::map<std::string, std::string> run_log_versions() {
  std::map<std::string, std::string> v;
  v["spacehil_version"] = SPACEHIL_VERSION;
  v["mujoco_version"] = mj_versionString();
  v["eigen_version"] = std::to_string(EIGEN_WORLD_VERSION) + "." +
                       std::to_string(EIGEN_MAJOR_VERSION) + "." +
                       std::to_string(EIGEN_MINOR_VERSION);
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  v["hdf5_version"] = std::to_string(major) + "." + std::to_string(minor) + "." +
                      std::to_string(release);
#ifdef SPACEHIL_GIT_DESCRIBE
  v["git_describe"] = SPACEHIL_GIT_DESCRIBE;
#endif
  return v;
}

// ---- HDF5 error helpers ----

namespace detail {

std::string take_hdf5_error() {
  std::vector<std::string> lines;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &lines);
  H5Eclear2(H5E_DEFAULT);
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "; ") + l;
  return out;
}

Hdf5QuietScope::Hdf5QuietScope() noexcept {
  H5E_auto2_t func = nullptr;
  if (H5Eget_auto2(H5E_DEFAULT, &func, &data_) >= 0) func_ = func;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

Hdf5QuietScope::~Hdf5QuietScope() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

}  // namespace detail

// ---- Writer ----

std::size_t run_log_chunk_records(double record_period, double flush_interval) {
  if (!(record_period > 0.0) || !(flush_interval > 0.0)) return 1024;
  const double rows = std::floor(0.9 * flush_interval / record_period);
  return static_cast<std::size_t>(std::clamp(rows, 32.0, 1024.0));
}

RunLogWriter::PackedLayout RunLogWriter::packed_layout(int n_joints, int n_ee) {
  // The constructor refuses an n_joints out of range after this; lay out a valid one meanwhile.
  n_joints = std::clamp(n_joints, 1, kMaxJoints);
  n_ee = std::clamp(n_ee, 1, kMaxEndEffectors);
  PackedLayout l;
  l.field_offset.assign(kFields.size(), 0);
  for (std::size_t i = 0; i < kFields.size(); ++i) {
    const LogField& f = kFields[i];
    if (!log_field_present(f, n_ee)) continue;
    const std::size_t bytes = record_element_size(f.type) * static_cast<std::size_t>(log_field_columns(f, n_joints, n_ee));
    l.field_offset[i] = l.bytes;
    if (!l.segments.empty() && l.segments.back().record_offset + l.segments.back().bytes == f.offset &&
        l.segments.back().packed_offset + l.segments.back().bytes == l.bytes)
      l.segments.back().bytes += bytes;
    else
      l.segments.push_back({f.offset, l.bytes, bytes});
    l.bytes += bytes;
  }
  return l;
}

RunLogWriter::RunLogWriter(std::string path, int n_joints, const RunLogAttributes& attributes,
                           const RunLogOptions& options)
    : path_(std::move(path)),
      n_(n_joints),
      n_ee_(std::max(1, static_cast<int>(attributes.end_effectors.size()))),
      options_(options),
      layout_(packed_layout(n_joints, n_ee_)),
      queue_(options.queue_capacity, layout_.bytes) {
  if (n_joints < 1 || n_joints > kMaxJoints) {
    throw std::invalid_argument("RunLogWriter: n_joints must be in [1, " +
                                std::to_string(kMaxJoints) + "], got " +
                                std::to_string(n_joints));
  }
  if (!(options.flush_interval > 0.0) || !(options.poll_interval > 0.0) ||
      options.chunk_records == 0 || options.batch_records == 0) {
    throw std::invalid_argument(
        "RunLogWriter: flush_interval, poll_interval, chunk_records and batch_records must be "
        "positive");
  }
  if (attributes.end_effectors.size() > static_cast<std::size_t>(kMaxEndEffectors))
    throw std::invalid_argument("RunLogWriter: at most " + std::to_string(kMaxEndEffectors) +
                                " end effectors, got " +
                                std::to_string(attributes.end_effectors.size()));
  if (options.deflate_level < 0 || options.deflate_level > 9)
    throw std::invalid_argument("RunLogWriter: deflate_level must be 0 (none) to 9, not " +
                                std::to_string(options.deflate_level));
  keep_freed_memory();  // HDF5's buffers recycled by the writer, not faulted in again
  datasets_.assign(kFields.size(), -1);
  batch_.assign(options.batch_records * queue_.slot_bytes(), 0);
  column_buffer_.assign(options.batch_records * kMaxFieldColumns * sizeof(double), 0);

  detail::Hdf5QuietScope quiet;
  create_file(attributes);
  if (!healthy()) {
    close_handles();
    return;
  }
  accepting_.store(true, std::memory_order_release);
  try {
    thread_ = std::thread([this] { writer_main(); });
  } catch (const std::exception& e) {
    accepting_.store(false);
    fail("run log '" + path_ + "': cannot start the writer thread: " + e.what());
    close_handles();
  }
}

RunLogWriter::~RunLogWriter() { close({}); }

std::string RunLogWriter::error() const {
  std::lock_guard lock(error_mutex_);
  return error_;
}

void RunLogWriter::fail(const std::string& message) noexcept {
  accepting_.store(false, std::memory_order_release);
  try {
    std::lock_guard lock(error_mutex_);
    if (error_.empty()) error_ = message;
  } catch (...) {
  }
  healthy_.store(false, std::memory_order_release);
}

void RunLogWriter::create_file(const RunLogAttributes& attributes) {
  const std::string where = "run log '" + path_ + "'";
  Id fapl(file_access_properties());
  // Each dataset's chunk cache holds two of its largest chunks: the writer appends, so only the
  // chunk being filled is ever touched again. HDF5's default (1 MB per dataset, 29 datasets)
  // filled up over the first minutes and made a long run's memory 20 MB larger than a short
  // one's; the writer's CPU per record is the same either way (docs/performance.md).
  std::size_t largest_chunk = 0;
  for (const LogField& f : kFields)
    largest_chunk = std::max(largest_chunk, options_.chunk_records *
                                                static_cast<std::size_t>(log_field_columns(f, n_, n_ee_)) *
                                                stored_element_size(f.type, options_.single_precision));
  H5Pset_cache(fapl.get(), 0, 101, 2 * largest_chunk, 1.0);
  file_ = H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
  if (file_ < 0) {
    fail("cannot create " + where + ": " + detail::take_hdf5_error());
    return;
  }

  // Root attributes.
  bool ok = write_string_attribute(file_, "format", "spacehil-run-log") &&
            write_int_attribute(file_, "format_version", 1) &&
            write_int_attribute(file_, "n_joints", n_) &&
            write_string_attribute(file_, "scenario_name", attributes.scenario_name) &&
            write_string_attribute(file_, "scenario_yaml", attributes.scenario_yaml) &&
            write_string_attribute(file_, "created_utc", utc_timestamp()) &&
            write_int_attribute(file_, "complete", 0);
  for (const auto& [key, value] : run_log_versions()) {
    ok = ok && write_string_attribute(file_, key, value);
  }
  for (const auto& [key, value] : attributes.strings) {
    ok = ok && write_string_attribute(file_, key, value);
  }
  for (const auto& [key, value] : attributes.numbers) {
    ok = ok && write_double_attribute(file_, key, value);
  }
  if (n_ee_ > 1) {
    std::string names;
    for (const std::string& e : attributes.end_effectors) names += (names.empty() ? "" : ",") + e;
    ok = ok && write_string_attribute(file_, "end_effectors", names) &&
         write_int_attribute(file_, "n_end_effectors", n_ee_);
  }
  if (!ok) {
    fail("cannot write the attributes of " + where + ": " + detail::take_hdf5_error());
    return;
  }

  // One chunked, extendible dataset per field.
  for (std::size_t i = 0; i < kFields.size(); ++i) {
    const LogField& f = kFields[i];
    if (!log_field_present(f, n_ee_)) continue;
    const int rank = f.columns == 1 ? 1 : 2;
    const hsize_t cols = static_cast<hsize_t>(log_field_columns(f, n_, n_ee_));
    const hsize_t dims[2] = {0, cols};
    const hsize_t max_dims[2] = {H5S_UNLIMITED, cols};
    const hsize_t chunk[2] = {options_.chunk_records, cols};
    Id space(H5Screate_simple(rank, dims, max_dims));
    Id dcpl(H5Pcreate(H5P_DATASET_CREATE));
    bool created = space.ok() && dcpl.ok() && H5Pset_chunk(dcpl.get(), rank, chunk) >= 0;
    if (created && options_.deflate_level > 0) {
      // Shuffle first: it groups the bytes of equal significance, which is what lets deflate
      // pack slowly varying float64 columns.
      created = H5Pset_shuffle(dcpl.get()) >= 0 &&
                H5Pset_deflate(dcpl.get(), static_cast<unsigned>(options_.deflate_level)) >= 0;
    }
    if (created) {
      // Rows extended but never written read as "no data".
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const float nan32 = std::numeric_limits<float>::quiet_NaN();
      const std::uint64_t all64 = std::numeric_limits<std::uint64_t>::max();
      const std::uint32_t all32 = std::numeric_limits<std::uint32_t>::max();
      const hid_t mem = memory_type(f.type, options_.single_precision);
      const void* fill = mem == H5T_NATIVE_DOUBLE  ? static_cast<const void*>(&nan)
                         : mem == H5T_NATIVE_FLOAT ? static_cast<const void*>(&nan32)
                         : mem == H5T_NATIVE_UINT64 ? static_cast<const void*>(&all64)
                                                    : static_cast<const void*>(&all32);
      created = H5Pset_fill_value(dcpl.get(), mem, fill) >= 0;
    }
    if (created) {
      datasets_[i] = H5Dcreate2(file_, f.name, file_type(f.type, options_.single_precision),
                                space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT);
      created = datasets_[i] >= 0;
    }
    const hid_t ds = datasets_[i];
    created = created && write_string_attribute(ds, "unit", f.unit) &&
              write_string_attribute(ds, "description", f.description);
    if (created && f.columns != 1) {
      std::string labels;
      for (const auto& l : log_field_column_labels(f, n_, attributes.end_effectors))
        labels += (labels.empty() ? "" : ",") + l;
      created = write_string_attribute(ds, "columns", labels);
    }
    if (created && f.column_units[0] != '\0') {
      created = write_string_attribute(ds, "column_units", f.column_units);
    }
    if (!created) {
      fail("cannot create dataset '" + std::string(f.name) + "' in " + where + ": " +
           detail::take_hdf5_error());
      return;
    }
  }

  if (H5Fstart_swmr_write(file_) < 0) {
    fail("cannot start SWMR writing of " + where + ": " + detail::take_hdf5_error());
  }
}

void RunLogWriter::close_handles() noexcept {
  for (hid_t& ds : datasets_) {
    if (ds >= 0 && H5Dclose(ds) < 0) {
      fail("run log '" + path_ + "': closing a dataset failed: " + detail::take_hdf5_error());
    }
    ds = -1;
  }
  if (file_ >= 0 && H5Fclose(file_) < 0) {
    fail("run log '" + path_ + "': closing the file failed: " + detail::take_hdf5_error());
  }
  file_ = -1;
}

void RunLogWriter::writer_main() noexcept {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // this thread's setting (thread-safe HDF5)
  pthread_setname_np(pthread_self(), "spacehil-log");
  const auto flush_interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.flush_interval));
  const auto poll = std::chrono::duration<double>(options_.poll_interval);
  last_flush_ = std::chrono::steady_clock::now();
  while (true) {
    {
      std::unique_lock lock(hold_mutex_);
      if (hold_requested_) {
        holding_ = true;
        hold_cv_.notify_all();
        hold_cv_.wait(lock, [this] { return !hold_requested_; });
        holding_ = false;
      }
    }
    const bool stopping = stop_.load(std::memory_order_acquire);
    const std::size_t got =
        queue_.pop_bulk(batch_.data() + batch_size_ * queue_.slot_bytes(), options_.batch_records - batch_size_);
    if (!healthy()) {
      batch_size_ = 0;  // after an error: discard
    } else {
      batch_size_ += got;
      const auto now = std::chrono::steady_clock::now();
      const bool drained = stopping && queue_.empty_approx();
      // Whole chunks as soon as they are complete; the rest of the batch only when the flush
      // interval since the last write is up (or at the end). Every record is then on disk
      // within flush_interval of its arrival, and a run whose chunks fill faster than that
      // (1 kHz, 256 rows) never writes a chunk twice: a partial chunk rewritten later is
      // compressed again and its first copy left as dead space in the file.
      const std::size_t chunk = options_.chunk_records;
      const std::size_t to_boundary = chunk - written_.load(std::memory_order_relaxed) % chunk;
      const std::size_t whole =
          batch_size_ >= to_boundary ? batch_size_ - (batch_size_ - to_boundary) % chunk : 0;
      if (batch_size_ > 0 && (drained || now - last_flush_ >= flush_interval ||
                              (whole == 0 && batch_size_ == options_.batch_records))) {
        write_batch(batch_size_);
      } else if (whole > 0) {
        write_batch(whole);
      }
    }
    if (stopping && queue_.empty_approx() && batch_size_ == 0) break;
    if (got == 0) std::this_thread::sleep_for(poll);
  }
  store_writer_cpu_time();
}

void RunLogWriter::store_writer_cpu_time() noexcept {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0)
    writer_cpu_seconds_.store(static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec),
                              std::memory_order_relaxed);
}

bool RunLogWriter::write_batch(std::size_t rows) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  const hsize_t start = written_.load(std::memory_order_relaxed);
  const hsize_t k = rows;
  unsigned char* buffer = column_buffer_.data();
  const std::size_t slot = queue_.slot_bytes();
  for (std::size_t i = 0; i < kFields.size(); ++i) {
    const LogField& f = kFields[i];
    const hid_t ds = datasets_[i];
    if (!log_field_present(f, n_ee_)) continue;
    const int rank = f.columns == 1 ? 1 : 2;
    const hsize_t cols = static_cast<hsize_t>(log_field_columns(f, n_, n_ee_));
    if (f.type == LogFieldType::Float32 && options_.single_precision) {
      // Rounded to nearest; beyond float's range (never for these quantities) to +-inf.
      float* out = reinterpret_cast<float*>(buffer);
      for (std::size_t r = 0; r < k; ++r) {
        const unsigned char* row = batch_.data() + r * slot + layout_.field_offset[i];
        for (std::size_t c = 0; c < cols; ++c) {
          double v = 0.0;
          std::memcpy(&v, row + c * sizeof(double), sizeof(double));
          out[r * cols + c] = std::isfinite(v) && std::fabs(v) > std::numeric_limits<float>::max()
                                  ? std::copysign(std::numeric_limits<float>::infinity(),
                                                  static_cast<float>(v))
                                  : static_cast<float>(v);
        }
      }
    } else {
      const std::size_t row_bytes = record_element_size(f.type) * cols;
      for (std::size_t r = 0; r < k; ++r) {
        std::memcpy(buffer + r * row_bytes, batch_.data() + r * slot + layout_.field_offset[i], row_bytes);
      }
    }
    const hsize_t dims[2] = {start + k, cols};
    const hsize_t offset[2] = {start, 0};
    const hsize_t count[2] = {k, cols};
    bool ok = H5Dset_extent(ds, dims) >= 0;
    Id file_space(ok ? H5Dget_space(ds) : -1);
    Id memory_space(ok ? H5Screate_simple(rank, count, nullptr) : -1);
    ok = ok && file_space.ok() && memory_space.ok() &&
         H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset, nullptr, count,
                             nullptr) >= 0 &&
         H5Dwrite(ds, memory_type(f.type, options_.single_precision), memory_space.get(),
                  file_space.get(), H5P_DEFAULT, buffer) >= 0;
    if (!ok) {
      fail("run log '" + path_ + "': writing dataset '" + f.name + "' failed: " +
           detail::take_hdf5_error());
      return false;
    }
  }
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) {
    fail("run log '" + path_ + "': flushing failed: " + detail::take_hdf5_error());
    return false;
  }
  if (options_.reopen_every > 0 &&
      (flushes_.load(std::memory_order_relaxed) + 1) % options_.reopen_every == 0) {
    for (std::size_t i = 0; i < kFields.size(); ++i) {
      if (!log_field_present(kFields[i], n_ee_)) continue;
      const bool closed = H5Dclose(datasets_[i]) >= 0;
      datasets_[i] = closed ? H5Dopen2(file_, kFields[i].name, H5P_DEFAULT) : -1;
      if (datasets_[i] < 0) {
        fail("run log '" + path_ + "': reopening dataset '" + kFields[i].name + "' failed: " +
             detail::take_hdf5_error());
        return false;
      }
    }
  }
  // The rest (part of a chunk) to the front, for the next write.
  std::memmove(batch_.data(), batch_.data() + rows * slot, (batch_size_ - rows) * slot);
  batch_size_ -= rows;
  written_.store(start + k, std::memory_order_release);
  flushes_.fetch_add(1, std::memory_order_relaxed);
  last_flush_ = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(last_flush_ - t0).count();
  if (seconds > max_write_seconds_.load(std::memory_order_relaxed)) {
    max_write_seconds_.store(seconds, std::memory_order_relaxed);
  }
  store_writer_cpu_time();
  return true;
}

void RunLogWriter::hold_writer() {
  if (!thread_.joinable()) return;
  std::unique_lock lock(hold_mutex_);
  hold_requested_ = true;
  hold_cv_.wait(lock, [this] { return holding_; });
}

void RunLogWriter::release_writer() {
  {
    std::lock_guard lock(hold_mutex_);
    hold_requested_ = false;
  }
  hold_cv_.notify_all();
}

void RunLogWriter::write_final_attributes(const std::map<std::string, double>& summary) noexcept {
  try {
    Id fapl(file_access_properties());
    Id file(H5Fopen(path_.c_str(), H5F_ACC_RDWR, fapl.get()));
    if (!file.ok()) {
      fail("run log '" + path_ + "': cannot reopen it to write the final attributes: " +
           detail::take_hdf5_error());
      return;
    }
    bool ok = write_uint64_attribute(file.get(), "record_count", written()) &&
              write_uint64_attribute(file.get(), "dropped_count", dropped()) &&
              write_string_attribute(file.get(), "closed_utc", utc_timestamp());
    for (const auto& [key, value] : summary) {
      ok = ok && write_double_attribute(file.get(), "summary_" + key, value);
    }
    ok = ok && H5Fflush(file.get(), H5F_SCOPE_GLOBAL) >= 0;  // everything before the flag
    ok = ok && write_int_attribute(file.get(), "complete", 1);
    if (!ok) {
      fail("run log '" + path_ + "': writing the final attributes failed: " +
           detail::take_hdf5_error());
      return;
    }
    if (H5Fclose(file.release()) < 0) {
      fail("run log '" + path_ + "': closing after the final attributes failed: " +
           detail::take_hdf5_error());
    }
  } catch (...) {
    fail("run log '" + path_ + "': out of memory while writing the final attributes");
  }
}

bool RunLogWriter::close(const std::map<std::string, double>& summary) noexcept {
  if (closed_) return healthy();
  closed_ = true;
  accepting_.store(false, std::memory_order_release);
  if (thread_.joinable()) {
    {
      std::lock_guard lock(hold_mutex_);
      hold_requested_ = false;
      stop_.store(true, std::memory_order_release);
    }
    hold_cv_.notify_all();
    thread_.join();
  }
  detail::Hdf5QuietScope quiet;
  if (file_ < 0) return healthy();
  close_handles();
  if (healthy()) write_final_attributes(summary);
  return healthy();
}

}  // namespace spacehil::io
