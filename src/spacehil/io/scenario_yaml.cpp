#include "spacehil/io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <iomanip>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <vector>

#include "spacehil/io/mjcf_import.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/dh.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"
#include "spacehil/runtime/external_torque.hpp"

namespace spacehil::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string format_error(const std::string& source, int line, int column, const std::string& key,
                         const std::string& reason) {
  std::string s = source.empty() ? std::string("<scenario>") : source;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  s += ": ";
  if (!key.empty()) s += key + ": ";
  return s + reason;
}

// Shortest text that reads back as the same double; plain decimals (0.0005, not 5e-04) unless
// the exponent form is much shorter.
std::string num(double x) {
  std::array<char, 400> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  std::string shortest(buf.data(), r.ptr);
  const auto f = std::to_chars(buf.data(), buf.data() + buf.size(), x, std::chars_format::fixed);
  if (f.ec != std::errc()) return shortest;
  std::string plain(buf.data(), f.ptr);
  return plain.size() <= shortest.size() + 4 ? plain : shortest;
}

// For messages: 6 significant digits.
std::string short_num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

std::string num_list(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

// ---------------------------------------------------------------------------------------------
// Schema: the known keys of every mapping, used for unknown-key checks and suggestions.

const std::vector<std::pair<std::string, std::vector<std::string>>>& schema() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> s = {
      {"",
       {"name", "description", "robot", "hardware_arm", "satellite", "initial", "desired",
        "controller", "plant", "testbed", "fri", "faults", "output", "target", "capture",
        "emulation", "duration_s", "control_period_s", "seed", "trajectory"}},
      {"trajectory", {"kind", "period_s", "q0_rad", "a_rad_s", "b_rad_s"}},
      {"target",
       {"mass_kg", "inertia_kgm2", "r_m", "Theta_deg", "Theta_rad", "R_matrix", "v_m_s",
        "omega_deg_s", "omega_rad_s", "fixture", "half_extents_m", "max_step_s"}},
      {"target.fixture", {"r_m", "Theta_deg", "Theta_rad", "R_matrix"}},
      {"capture",
       {"standoff_m", "approach_speed_m_s", "sync_time_s", "sync_position_tolerance_m",
        "sync_orientation_tolerance_deg", "sync_orientation_tolerance_rad",
        "grasp_position_tolerance_m", "grasp_orientation_tolerance_deg",
        "grasp_orientation_tolerance_rad", "grasp_velocity_tolerance_m_s",
        "grasp_rate_tolerance_deg_s", "grasp_rate_tolerance_rad_s", "timeout_s",
        "lost_position_m", "lost_orientation_deg", "lost_orientation_rad", "limit_time_s",
        "predict", "prediction_s", "joint_deceleration_deg_s2", "joint_deceleration_rad_s2",
        "detumble_torque_fraction",
        "attitude_excursion_limit_deg", "attitude_excursion_limit_rad"}},
      {"emulation",
       {"controller", "K_position_N_m", "K_orientation_Nm_rad", "D_position_Ns_m",
        "D_orientation_Nms_rad", "joint_damping_Nms_rad", "integrator", "substeps",
        "dtheta_initial_deg_s", "dtheta_initial_rad_s", "external_torque", "compensation",
        "external_cutoff_hz",
        "sensing_delay_ms", "command_delay_ms", "passivity", "torque_limit_fraction",
        "velocity_limit_fraction", "workspace_radius_m", "setpoint_correction_hz",
        "compensation_model", "satellite_reaction", "predictor", "predictor_stiffness_N_m",
        "predictor_min_force_N"}},
      {"<robot model>", {"urdf", "urdf_text", "base_link", "tip_link"}},
      {"satellite",
       {"mass_kg", "inertia_kgm2", "r_q_m", "mount_rotation_deg", "mount_rotation_rad",
        "mount_rotation_matrix", "mount_axis_angle"}},
      {"satellite.mount_axis_angle", {"axis", "angle_deg", "angle_rad"}},
      {"initial", {"theta_deg", "theta_rad", "r_s_m", "Theta_s_deg", "Theta_s_rad", "R_s_matrix"}},
      {"desired", {"r_ee_m", "Theta_ee_deg", "Theta_ee_rad", "R_ee_matrix"}},
      {"desired.<end effector>", {"r_ee_m", "Theta_ee_deg", "Theta_ee_rad", "R_ee_matrix"}},
      {"controller",
       {"K_v", "K_omega", "K_i_v", "K_i_omega", "K_d_v", "K_d_omega", "orientation_error",
        "pseudo_inverse", "dls_epsilon", "dls_lambda_max", "velocity_limit_fraction",
        "joint_limit_margin_deg", "joint_limit_margin_rad", "integral_limit", "end_effectors",
        "joints", "hold_joints"}},
      {"plant", {"derivative_cutoff_hz", "integration_substeps"}},
      {"testbed",
       {"kind", "physics_step_s", "servo_stiffness", "servo_damping_ratio", "torque_limits",
        "velocity_limits", "encoder_noise_std_deg", "encoder_noise_std_rad",
        "encoder_resolution_deg", "encoder_resolution_rad", "torque_noise_std_Nm", "friction",
        "gravity_m_s2", "base_rotation_deg", "base_rotation_rad", "base_rotation_matrix",
        "mockup", "wrist_sensor", "robot"}},
      {"testbed.mockup",
       {"center_m", "half_extents_m", "rotation_deg", "rotation_rad", "rotation_matrix",
        "tip_radius_m", "stiffness_N_m", "damping_Ns_m", "friction_mu", "friction_damping_Ns_m",
        "motion"}},
      {"testbed.mockup.motion",
       {"velocity_m_s", "omega_deg_s", "omega_rad_s", "inertia_kg_m2", "reactive", "mass_kg"}},
      {"fri",
       {"send_period_ms", "receive_multiplier", "client_port", "receive_timeout_ms",
        "receive_timeout_s", "connect_timeout_s", "max_step_deg", "max_step_rad",
        "joint_limit_margin_deg", "joint_limit_margin_rad", "command_mode", "joint_torque_Nm",
        "wrench_N_Nm", "transformations"}},
      {"fri.transformations[]",
       {"name", "translation_m", "rotation_deg", "rotation_rad", "rotation_matrix"}},
      {"faults",
       {"profile", "command_delay_cycles", "command_delay_jitter_cycles", "drop_probability",
        "long_iteration_probability", "long_iteration_min_s", "long_iteration_max_s"}},
      {"output", {"directory", "log_every"}},
      // A file arm (robot: {...}); rows of the DH table share one schema.
      {"robot",
       {"name", "urdf", "urdf_text", "mjcf", "mjcf_text", "base_link", "tip_link",
        "root_is_spacecraft", "end_effectors", "make_inertia_physical", "dh",
        "controller_joint_sign", "controller_joint_order", "render_shapes", "mesh_dir"}},
      {"robot.dh", {"convention", "inertia_frame", "rows", "flange_to_ee"}},
      {"robot.dh.rows[]",
       {"a_m", "alpha_deg", "alpha_rad", "d_m", "theta_offset_deg", "theta_offset_rad", "mass_kg",
        "com_m", "inertia_kgm2", "position_limits_deg", "position_limits_rad",
        "velocity_limit_deg_s", "velocity_limit_rad_s", "torque_limit_Nm"}},
      {"robot.dh.flange_to_ee", {"p_m", "rotation_deg", "rotation_rad", "rotation_matrix"}},
  };
  return s;
}

const std::vector<std::string>& known_keys(const std::string& section) {
  for (const auto& [name, keys] : schema())
    if (name == section) return keys;
  static const std::vector<std::string> none;
  return none;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::size_t edit_distance(const std::string& a0, const std::string& b0) {
  const std::string a = lower(a0), b = lower(b0);
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// Closest known key: in this section if it is close; else an exact (case-insensitive) or close
// key of another section, returned with its full path.
std::string suggestion(const std::string& section, const std::string& key) {
  const auto close = [&](const std::string& k, std::size_t& best) {
    // A key without its unit suffix (mass for mass_kg) counts as one edit.
    const bool unit_missing = lower(k).rfind(lower(key) + "_", 0) == 0;
    const std::size_t d = unit_missing ? 1 : edit_distance(key, k);
    const std::size_t limit = std::max<std::size_t>(2, std::min(key.size(), k.size()) / 3);
    if (d <= limit && d < best) {
      best = d;
      return true;
    }
    return false;
  };
  std::size_t best = std::numeric_limits<std::size_t>::max();
  std::string found;
  for (const auto& k : known_keys(section))
    if (close(k, best)) found = k;
  if (!found.empty()) return "'" + found + "'";
  for (const auto& [name, keys] : schema()) {
    if (name == section) continue;
    for (const auto& k : keys)
      if (close(k, best)) found = name.empty() ? k : name + "." + k;
  }
  if (!found.empty()) return "'" + found + "' (in another section)";
  return "";
}

template <class T>
std::string join(const std::vector<T>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Reading values, with the key path and the node's position for messages.

struct Reader {
  std::string source;

  [[noreturn]] void fail(const YAML::Node& node, const std::string& path,
                         const std::string& reason) const {
    int line = 0, column = 0;
    if (node.IsDefined()) {
      const YAML::Mark m = node.Mark();
      if (m.line >= 0) {
        line = m.line + 1;
        column = m.column + 1;
      }
    }
    throw ScenarioError(source, line, column, path, reason);
  }

  std::string describe(const YAML::Node& n) const {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list of " + std::to_string(n.size());
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }

  void need_scalar(const YAML::Node& n, const std::string& path, const char* what) const {
    if (n.IsNull()) fail(n, path, std::string("has no value (expected ") + what + ")");
    if (!n.IsScalar()) fail(n, path, std::string("must be ") + what + ", got " + describe(n));
  }

  double number(const YAML::Node& n, const std::string& path) const {
    need_scalar(n, path, "a number");
    if (n.Tag() == "!") fail(n, path, "must be a number, got the quoted string " + describe(n));
    std::string s = n.Scalar();
    const std::string l = lower(s);
    double x = 0.0;
    if (l == ".inf" || l == "+.inf") {
      x = std::numeric_limits<double>::infinity();
    } else if (l == "-.inf") {
      x = -std::numeric_limits<double>::infinity();
    } else if (l == ".nan") {
      x = std::numeric_limits<double>::quiet_NaN();
    } else {
      const char* b = s.data();
      const char* e = s.data() + s.size();
      if (b != e && *b == '+') ++b;
      const auto r = std::from_chars(b, e, x);
      if (b == e || r.ec == std::errc::invalid_argument || r.ptr != e)
        fail(n, path, "must be a number, got " + describe(n));
      if (r.ec == std::errc::result_out_of_range)
        fail(n, path, "number " + describe(n) + " is out of the range of a double");
    }
    if (!std::isfinite(x)) fail(n, path, "must be finite, got " + describe(n));
    return x;
  }

  double positive(const YAML::Node& n, const std::string& path) const {
    const double x = number(n, path);
    if (!(x > 0.0)) fail(n, path, "must be positive (> 0), got " + num(x));
    return x;
  }
  double nonnegative(const YAML::Node& n, const std::string& path) const {
    const double x = number(n, path);
    if (x < 0.0) fail(n, path, "must not be negative (>= 0), got " + num(x));
    return x;
  }
  double probability(const YAML::Node& n, const std::string& path) const {
    const double x = number(n, path);
    if (x < 0.0 || x > 1.0) fail(n, path, "is a probability and must lie in [0, 1], got " + num(x));
    return x;
  }

  long long integer(const YAML::Node& n, const std::string& path, long long min_value) const {
    need_scalar(n, path, "an integer");
    if (n.Tag() == "!") fail(n, path, "must be an integer, got the quoted string " + describe(n));
    const std::string& s = n.Scalar();
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    long long v = 0;
    const auto r = std::from_chars(b, e, v);
    if (b == e || r.ec == std::errc::invalid_argument || r.ptr != e)
      fail(n, path, "must be an integer, got " + describe(n));
    if (r.ec == std::errc::result_out_of_range)
      fail(n, path, "integer " + describe(n) + " is out of range");
    if (v < min_value)
      fail(n, path, "must be >= " + std::to_string(min_value) + ", got " + std::to_string(v));
    if (v > std::numeric_limits<int>::max())
      fail(n, path, "must be <= " + std::to_string(std::numeric_limits<int>::max()) + ", got " +
                        std::to_string(v));
    return v;
  }

  std::uint64_t unsigned64(const YAML::Node& n, const std::string& path) const {
    need_scalar(n, path, "a non-negative integer");
    if (n.Tag() == "!") fail(n, path, "must be an integer, got the quoted string " + describe(n));
    const std::string& s = n.Scalar();
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    if (b != e && *b == '-') fail(n, path, "must not be negative, got " + describe(n));
    std::uint64_t v = 0;
    const auto r = std::from_chars(b, e, v);
    if (b == e || r.ec == std::errc::invalid_argument || r.ptr != e)
      fail(n, path, "must be a non-negative integer, got " + describe(n));
    if (r.ec == std::errc::result_out_of_range)
      fail(n, path, "integer " + describe(n) + " does not fit in 64 bits");
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& path) const {
    need_scalar(n, path, "true or false");
    const std::string l = lower(n.Scalar());
    if (n.Tag() != "!") {
      if (l == "true") return true;
      if (l == "false") return false;
    }
    fail(n, path, "must be true or false, got " + describe(n));
  }

  std::string string(const YAML::Node& n, const std::string& path) const {
    need_scalar(n, path, "a string");
    return n.Scalar();
  }

  std::string nonempty_string(const YAML::Node& n, const std::string& path) const {
    std::string s = string(n, path);
    if (s.empty()) fail(n, path, "must not be empty");
    return s;
  }

  // One of `names` (exact spelling), returning its index.
  int choice(const YAML::Node& n, const std::string& path,
             const std::vector<std::string>& names) const {
    const std::string s = string(n, path);
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == s) return static_cast<int>(i);
    std::string msg = "unknown value '" + s + "' (expected one of: " + join(names) + ")";
    std::size_t best = std::numeric_limits<std::size_t>::max();
    std::string found;
    for (const auto& k : names) {
      const std::size_t d = edit_distance(s, k);
      if (d < best && d <= std::max<std::size_t>(2, k.size() / 3)) {
        best = d;
        found = k;
      }
    }
    if (!found.empty()) msg += "; did you mean '" + found + "'?";
    fail(n, path, msg);
  }

  void need_sequence(const YAML::Node& n, const std::string& path, std::size_t size,
                     const std::string& what) const {
    if (n.IsNull()) fail(n, path, "has no value (expected " + what + ")");
    if (!n.IsSequence())
      fail(n, path, "must be a list (" + what + "), got " + describe(n));
    if (n.size() != size)
      fail(n, path, "must have " + std::to_string(size) + " entries (" + what + "), got " +
                        std::to_string(n.size()));
  }

  Vector3d vec3(const YAML::Node& n, const std::string& path) const {
    need_sequence(n, path, 3, "3 numbers");
    Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = number(n[i], path + "[" + std::to_string(i) + "]");
    return v;
  }

  Matrix3d mat3(const YAML::Node& n, const std::string& path) const {
    need_sequence(n, path, 3, "3 rows of 3 numbers");
    Matrix3d M;
    for (int r = 0; r < 3; ++r) {
      const std::string pr = path + "[" + std::to_string(r) + "]";
      need_sequence(n[r], pr, 3, "a row of 3 numbers");
      for (int c = 0; c < 3; ++c) M(r, c) = number(n[r][c], pr + "[" + std::to_string(c) + "]");
    }
    return M;
  }

  // An inertia tensor about the CoM of `body` (whose mass and CoM are known): principal moments
  // [Ixx, Iyy, Izz], a 3x3 matrix, or the six tensor entries [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (as
  // URDF's ixy, ixz, iyz: entries, not negated products). It must be a physical body's.
  Matrix3d inertia_tensor(const YAML::Node& n, const std::string& path,
                          RigidBodyInertia body) const {
    Matrix3d& I = body.I_com_F;
    if (n.IsSequence() && n.size() == 3 && n[0].IsScalar()) {
      I = vec3(n, path).asDiagonal();
    } else if (n.IsSequence() && n.size() == 3) {
      I = mat3(n, path);
    } else if (n.IsSequence() && n.size() == 6) {
      double e[6];
      for (int i = 0; i < 6; ++i) e[i] = number(n[i], path + "[" + std::to_string(i) + "]");
      I << e[0], e[3], e[4], e[3], e[1], e[5], e[4], e[5], e[2];
    } else {
      fail(n, path,
           "must be the 3 principal moments [Ixx, Iyy, Izz] or a 3x3 matrix (or the 6 entries "
           "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]), got " +
               describe(n));
    }
    try {
      validate(body, "body");
    } catch (const ModelError& e) {
      std::string m = e.what();
      const std::string prefix = "body: ";
      if (m.rfind(prefix, 0) == 0) m = m.substr(prefix.size());
      fail(n, path, m);
    }
    return I;
  }

  // A gain: one number for all three axes or [3]; every entry >= 0.
  Vector3d gains(const YAML::Node& n, const std::string& path) const {
    Vector3d v;
    if (n.IsSequence()) {
      v = vec3(n, path);
      for (int i = 0; i < 3; ++i)
        if (v[i] < 0.0)
          fail(n[i], path + "[" + std::to_string(i) + "]",
               "gain must not be negative (>= 0), got " + num(v[i]));
    } else {
      v.setConstant(nonnegative(n, path));
    }
    return v;
  }

  // A proper rotation matrix; entries rounded to about 1e-6 are projected onto the nearest
  // rotation, exact ones (|R^T R - I| <= 1e-12) are kept bit for bit.
  Matrix3d rotation_matrix(const YAML::Node& n, const std::string& path) const {
    Matrix3d R = mat3(n, path);
    const double err = (R.transpose() * R - Matrix3d::Identity()).norm();
    if (err > 1e-6 || !(R.determinant() > 0.0)) {
      std::ostringstream os;
      os << "is not a proper rotation matrix (|R^T R - I| = " << err
         << ", det R = " << R.determinant() << ")";
      fail(n, path, os.str());
    }
    if (err > 1e-12) {
      Eigen::Quaterniond q(R);
      q.normalize();
      R = q.toRotationMatrix();
    }
    return R;
  }
};

// A Reader member that reads and checks one value, e.g. &Reader::positive.
template <class T>
using Value = T (Reader::*)(const YAML::Node&, const std::string&) const;

// A mapping of the schema: checks its keys (unknown, duplicate, non-scalar) on construction.
class Section {
 public:
  Section(const Reader& rd, const YAML::Node& node, std::string path)
      : Section(rd, node, path, path) {}
  // `schema`: the name of its keys in schema() when it is not the path (list entries).
  // `extra`: keys allowed besides the schema's (the robot's end-effector names under desired).
  Section(const Reader& rd, const YAML::Node& node, std::string path, const std::string& schema,
          const std::vector<std::string>& extra = {})
      : rd_(rd), node_(node), path_(std::move(path)) {
    if (!node.IsDefined() || node.IsNull()) return;  // absent or empty: all defaults
    if (!node.IsMap())
      rd.fail(node, path_.empty() ? "<document>" : path_,
              "must be a mapping of keys, got " + rd.describe(node));
    const auto& known = known_keys(schema);
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar())
        rd.fail(it->first, path_.empty() ? "<document>" : path_, "keys must be plain names");
      const std::string key = it->first.Scalar();
      const std::string full = key_path(key);
      if (std::find(known.begin(), known.end(), key) == known.end() &&
          std::find(extra.begin(), extra.end(), key) == extra.end()) {
        std::string msg = "unknown key";
        const std::string s = suggestion(schema, key);
        if (!s.empty())
          msg += "; did you mean " + s + "?";
        else
          msg += "; known keys here: " + join(known);
        rd.fail(it->first, full, msg);
      }
      if (values_.count(key)) rd.fail(it->first, full, "duplicate key");
      values_.emplace(key, it->second);
      keys_.emplace(key, it->first);
    }
  }

  bool has(const std::string& key) const { return values_.count(key) != 0; }
  const YAML::Node& at(const std::string& key) const { return values_.at(key); }
  std::string key_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const Reader& reader() const { return rd_; }

  // The value of `key`, or an undefined node when it is not given (messages then have no line).
  YAML::Node get(const std::string& key) const { return has(key) ? at(key) : YAML::Node(); }
  // The mapping under `key`; not given, it reads as empty: all defaults.
  Section section(const std::string& key) const { return Section(rd_, get(key), key_path(key)); }
  // At the value's line; an empty value (`key:` and nothing) has its mark on the next line, so
  // then at the key's.
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    if (has(key) && at(key).IsNull()) rd_.fail(keys_.at(key), key_path(key), reason);
    rd_.fail(get(key), key_path(key), reason);
  }

  // At most one of `keys`; returns the one given or "" for none.
  std::string one_of(const std::vector<std::string>& keys) const {
    std::string given;
    for (const auto& k : keys) {
      if (!has(k)) continue;
      if (!given.empty())
        rd_.fail(at(k), key_path(k),
                 "conflicts with " + key_path(given) + " (give only one of: " + join(keys) + ")");
      given = k;
    }
    return given;
  }

  // The value of a key that must be given; `what` says what it is.
  const YAML::Node& required(const std::string& key, const std::string& what) const {
    if (!has(key)) rd_.fail(node_, key_path(key), "is required (" + what + ")");
    return at(key);
  }

  // Convenience readers: assign only when the key is present.
  template <class F>
  void read(const std::string& key, F&& f) const {
    if (has(key)) f(at(key), key_path(key));
  }
  template <class T>
  void read(const std::string& key, Value<T> value, T& out) const {
    if (has(key)) out = (rd_.*value)(at(key), key_path(key));
  }
  void read_int(const std::string& key, long long min_value, int& out) const {
    if (has(key)) out = static_cast<int>(rd_.integer(at(key), key_path(key), min_value));
  }
  // One of the spellings in `options`, stored as its value.
  template <class E>
  void read_choice(const std::string& key, const std::vector<std::pair<std::string, E>>& options,
                   E& out) const {
    if (!has(key)) return;
    std::vector<std::string> names;
    for (const auto& o : options) names.push_back(o.first);
    out = options[static_cast<std::size_t>(rd_.choice(at(key), key_path(key), names))].second;
  }

 private:
  const Reader& rd_;
  YAML::Node node_;
  std::string path_;
  std::map<std::string, YAML::Node> values_;
  std::map<std::string, YAML::Node> keys_;  // the key nodes, for the line of an empty value
};

// A quantity that may be given in either of two units (x_deg or x_rad, x_ms or x_s; both is an
// error): read with `value` and converted to SI into `out`. Returns the key given, "" for none.
std::string read_in_units(const Section& s, const std::string& key_a, double to_si_a,
                          const std::string& key_b, double to_si_b, Value<double> value,
                          double& out) {
  const std::string k = s.one_of({key_a, key_b});
  if (!k.empty())
    out = (s.reader().*value)(s.at(k), s.key_path(k)) * (k == key_a ? to_si_a : to_si_b);
  return k;
}

// An angle as stem_deg or stem_rad, in radians.
std::string read_angle(const Section& s, const std::string& stem, Value<double> value,
                       double& out) {
  return read_in_units(s, stem + "_deg", kDeg, stem + "_rad", 1.0, value, out);
}

// Rotation given as ZYX Euler angles in deg or rad, a matrix, or (optionally) an axis-angle.
bool read_rotation(const Section& s, const std::string& deg_key, const std::string& rad_key,
                   const std::string& matrix_key, const std::string& axis_angle_key, Matrix3d& R) {
  const Reader& rd = s.reader();
  std::vector<std::string> keys = {deg_key, rad_key, matrix_key};
  if (!axis_angle_key.empty()) keys.push_back(axis_angle_key);
  const std::string k = s.one_of(keys);
  if (k.empty()) return false;
  const YAML::Node& n = s.at(k);
  const std::string path = s.key_path(k);
  if (k == deg_key) {
    R = matrix_from_euler_zyx(rd.vec3(n, path) * kDeg);
  } else if (k == rad_key) {
    R = matrix_from_euler_zyx(rd.vec3(n, path));
  } else if (k == matrix_key) {
    R = rd.rotation_matrix(n, path);
  } else {
    if (n.IsNull()) s.fail(k, "has no value (expected {axis: [3 numbers], angle_deg | angle_rad})");
    const Section aa(rd, n, path);
    if (!aa.has("axis")) s.fail(k, "needs 'axis' (3 numbers)");
    const Vector3d axis = rd.vec3(aa.at("axis"), aa.key_path("axis"));
    if (!(axis.norm() > 1e-12)) aa.fail("axis", "must not be zero");
    double angle = 0.0;
    if (read_angle(aa, "angle", &Reader::number, angle).empty())
      s.fail(k, "needs 'angle_deg' or 'angle_rad'");
    R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Geometry for the workspace check: the arm's shoulder (a point fixed in the base frame whatever
// the joint angles) and an upper bound of the distance from it to the end effector.

struct Reach {
  Vector3d shoulder_base = Vector3d::Zero();
  double reach = 0.0;
  int first_moving_link = 0;  // links from here on contribute their offsets
};

// Along the chain from the base to end effector `ee` (the other branches do not move it).
Reach arm_reach(const Arm& arm, int ee = 0) {
  std::vector<int> path;  // base outwards
  for (int i = arm.end_effectors[ee].link; i >= 0; i = arm.links[i].parent)
    path.insert(path.begin(), i);
  Reach r;
  // The first link's origin lies on joint 1's axis: fixed in the base frame.
  const Link& first = arm.links[path[0]];
  r.shoulder_base = first.p_parent_link;
  r.first_moving_link = 1;
  // If link 2's origin lies on joint 1's axis too (the iiwa's joint 2 at 0.36 m), it is fixed
  // as well: the shoulder.
  if (path.size() > 1 && first.type == JointType::Revolute) {
    const Vector3d& p = arm.links[path[1]].p_parent_link;
    if (std::hypot(p.x(), p.y()) <= 1e-9 * (1.0 + p.norm())) {
      r.shoulder_base += first.R_parent_link * p;
      r.first_moving_link = 2;
    }
  }
  for (std::size_t k = static_cast<std::size_t>(r.first_moving_link); k < path.size(); ++k)
    r.reach += arm.links[path[k]].p_parent_link.norm();
  r.reach += arm.end_effectors[ee].p_link_ee.norm();
  for (const int i : path) {
    if (arm.links[i].type != JointType::Prismatic) continue;
    const JointLimits& lim = arm.links[i].limits;
    r.reach += std::max(std::fabs(lim.position_min), std::fabs(lim.position_max));  // inf if free
  }
  return r;
}

std::string vec_text(const Vector3d& v, int precision) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

std::string fixed(double x, int precision) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << x;
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// The sections of a scenario file. parse reads and checks them one after another in the order of
// the schema (scenario_yaml.hpp), each section's keys (unknown, duplicate) before its values;
// that order decides which of several problems is reported.

// The paper's experiment, with this file's labels.
Scenario labelled_default(const std::string& source) {
  Scenario sc = paper_scenario_default();
  sc.name = std::filesystem::path(source).stem().string();
  if (sc.name.empty()) sc.name = "scenario";
  sc.description.clear();
  sc.source = source;
  return sc;
}

void read_labels(const Section& top, Scenario& sc) {
  top.read("name", &Reader::nonempty_string, sc.name);
  top.read("description", &Reader::string, sc.description);
}

// ---- robot: a built-in name, or an arm from a URDF or a DH table --------------------------

// Numbers given for a table entry (x_deg or x_rad, ...), required: in SI.
double required_in_units(const Section& s, const std::string& key_a, double to_si_a,
                         const std::string& key_b, double to_si_b, Value<double> value,
                         const std::string& what) {
  double x = 0.0;
  if (read_in_units(s, key_a, to_si_a, key_b, to_si_b, value, x).empty())
    s.reader().fail(s.node(), s.key_path(key_a), "is required (" + what + "; or " + key_b + ")");
  return x;
}

JointLimits read_dh_limits(const Section& r) {
  const Reader& rd = r.reader();
  JointLimits lim;
  const std::string k = r.one_of({"position_limits_deg", "position_limits_rad"});
  if (!k.empty()) {
    const YAML::Node& n = r.at(k);
    const std::string p = r.key_path(k);
    rd.need_sequence(n, p, 2, "[lower, upper]");
    const double lower = rd.number(n[0], p + "[0]"), upper = rd.number(n[1], p + "[1]");
    if (!(lower < upper))
      rd.fail(n, p,
              "the lower limit " + short_num(lower) + " must be below the upper limit " +
                  short_num(upper) + " ([lower, upper])");
    const double u = k == "position_limits_deg" ? kDeg : 1.0;
    lim.position_min = lower * u;
    lim.position_max = upper * u;
  }
  read_in_units(r, "velocity_limit_deg_s", kDeg, "velocity_limit_rad_s", 1.0, &Reader::positive,
                lim.velocity_max);
  r.read("torque_limit_Nm", &Reader::positive, lim.torque_max);
  return lim;
}

// One row of robot.dh.rows: geometry, mass properties (in the table's inertia frame), limits.
void read_dh_row(const Section& r, DhArmSpec& spec) {
  const Reader& rd = r.reader();
  DhRow row;
  row.a = rd.number(r.required("a_m", "the DH link length a in m"), r.key_path("a_m"));
  row.alpha = required_in_units(r, "alpha_deg", kDeg, "alpha_rad", 1.0, &Reader::number,
                                "the DH link twist alpha in deg");
  row.d = rd.number(r.required("d_m", "the DH link offset d in m"), r.key_path("d_m"));
  read_angle(r, "theta_offset", &Reader::number, row.theta_offset);
  RigidBodyInertia body;
  body.mass = rd.positive(r.required("mass_kg", "the link's mass"), r.key_path("mass_kg"));
  body.com_F = rd.vec3(r.required("com_m", "the link's centre of mass in the inertia frame"),
                       r.key_path("com_m"));
  body.I_com_F = rd.inertia_tensor(
      r.required("inertia_kgm2", "the link's inertia tensor about its centre of mass"),
      r.key_path("inertia_kgm2"), body);
  spec.rows.push_back(row);
  spec.inertias.push_back(body);
  spec.limits.push_back(read_dh_limits(r));
}

DhArmSpec read_dh(const Section& s) {
  const Reader& rd = s.reader();
  DhArmSpec spec;
  s.required("convention", "standard or modified");
  s.read_choice("convention",
                {{"standard", DhConvention::Standard}, {"modified", DhConvention::Modified}},
                spec.convention);
  s.required("inertia_frame", "dh_link or joint: the frame com_m and inertia_kgm2 are in");
  s.read_choice("inertia_frame",
                {{"dh_link", InertiaFrame::DhLinkFrame}, {"joint", InertiaFrame::JointFrame}},
                spec.inertia_frame);
  const YAML::Node& rows = s.required("rows", "one mapping per joint");
  const std::string rows_path = s.key_path("rows");
  if (!rows.IsSequence() || rows.size() == 0 || rows.size() > kMaxJoints)
    rd.fail(rows, rows_path,
            "must be a list of 1.." + std::to_string(kMaxJoints) +
                " rows (one mapping per joint), got " + rd.describe(rows));
  for (std::size_t i = 0; i < rows.size(); ++i)
    read_dh_row(Section(rd, rows[i], rows_path + "[" + std::to_string(i) + "]", "robot.dh.rows[]"),
                spec);
  const Section ee = s.section("flange_to_ee");
  ee.read("p_m", &Reader::vec3, spec.p_flange_ee);
  read_rotation(ee, "rotation_deg", "rotation_rad", "rotation_matrix", "", spec.R_flange_ee);
  return spec;
}

// The key of robot: a URDF problem is about (urdf.cpp's messages name the link they miss).
std::string urdf_error_key(const std::string& message, const ArmSource& src) {
  if (message.find("base link '" + src.base_link + "' not found") != std::string::npos)
    return "base_link";
  if (message.find("tip link '" + src.tip_link + "'") != std::string::npos) return "tip_link";
  return "";
}

// robot.end_effectors: a non-empty list of names.
void read_end_effector_names(const Section& s, const std::string& what, ArmSource& src) {
  const Reader& rd = s.reader();
  s.read("end_effectors", [&](const YAML::Node& n, const std::string& p) {
    if (!n.IsSequence() || n.size() == 0)
      rd.fail(n, p, "must be a list of " + what + ", got " + rd.describe(n));
    for (std::size_t k = 0; k < n.size(); ++k)
      src.end_effectors.push_back(rd.nonempty_string(n[k], p + "[" + std::to_string(k) + "]"));
  });
}

Arm read_urdf_robot(const Section& s, const std::string& key, ArmSource& src,
                    Satellite& satellite) {
  const Reader& rd = s.reader();
  bool tree = false;
  s.read("root_is_spacecraft", &Reader::boolean, tree);
  if (tree) {
    src.kind = ArmSourceKind::UrdfTree;
    for (const char* k : {"base_link", "tip_link"})
      if (s.has(k))
        s.fail(k, "belongs to an arm URDF on the scenario's satellite; with root_is_spacecraft "
                  "the whole tree below the root link is the robot (name its end effectors in "
                  "end_effectors)");
    read_end_effector_names(s, "link names", src);
  } else {
    src.kind = ArmSourceKind::Urdf;
    if (s.has("end_effectors"))
      s.fail("end_effectors", "needs root_is_spacecraft: true (an arm URDF has one end effector, "
                              "its tip_link)");
    src.base_link = rd.nonempty_string(
        s.required("base_link", "the URDF link the arm is fixed to (or root_is_spacecraft: true)"),
        s.key_path("base_link"));
    src.tip_link = rd.nonempty_string(
        s.required("tip_link", "the URDF link that is the end effector"), s.key_path("tip_link"));
  }
  s.read_choice("render_shapes",
                {{"visual", RenderShapes::Visual},
                 {"collision", RenderShapes::Collision},
                 {"capsules", RenderShapes::Capsules}},
                src.render_shapes);
  const std::filesystem::path scenario_dir = std::filesystem::path(rd.source).parent_path();
  if (s.has("mesh_dir")) {
    if (key == "urdf")
      s.fail("mesh_dir", "belongs to urdf_text (a URDF file's meshes resolve against its folder)");
    const std::filesystem::path given = rd.nonempty_string(s.at("mesh_dir"), s.key_path("mesh_dir"));
    src.mesh_dir = (given.is_absolute() ? given : scenario_dir / given).lexically_normal().string();
  }
  std::string where = rd.source + ": robot.urdf_text";
  if (key == "urdf") {
    // Relative to the scenario file's folder, so a scenario and its robot move together.
    const std::filesystem::path given = rd.nonempty_string(s.at(key), s.key_path(key));
    const std::filesystem::path path = given.is_absolute() ? given : scenario_dir / given;
    where = path.lexically_normal().string();
    src.mesh_dir = std::filesystem::absolute(path).lexically_normal().parent_path().string();
    std::ifstream in(path, std::ios::binary);
    if (!in) s.fail(key, "cannot open the URDF file '" + where + "'");
    std::ostringstream os;
    os << in.rdbuf();
    if (in.bad()) s.fail(key, "cannot read the URDF file '" + where + "'");
    src.urdf_text = os.str();
  } else {
    src.urdf_text = rd.string(s.at(key), s.key_path(key));
  }
  const UrdfShapes shapes = src.render_shapes == RenderShapes::Visual      ? UrdfShapes::Visual
                            : src.render_shapes == RenderShapes::Collision ? UrdfShapes::Collision
                                                                           : UrdfShapes::None;
  try {
    Arm arm;
    if (!tree) {
      UrdfOptions so;
      so.make_inertia_physical = src.make_inertia_physical;
      so.shapes = shapes;
      arm = arm_from_urdf_string(src.urdf_text, src.base_link, src.tip_link, where, so);
    } else {
      UrdfTreeOptions o;
      o.end_effectors = src.end_effectors;
      o.make_inertia_physical = src.make_inertia_physical;
      o.shapes = shapes;
      UrdfSystem sys = system_from_urdf_string(src.urdf_text, where, o);
      satellite = sys.satellite;
      arm = std::move(sys.arm);
    }
    arm.visual_dir = src.mesh_dir;
    return arm;
  } catch (const ModelError& e) {
    const std::string m = e.what();
    std::string k = urdf_error_key(m, src);
    if (tree && m.find("end effector '") != std::string::npos) k = "end_effectors";
    s.fail(k.empty() ? key : k, m);
  }
}

// robot: {mjcf | mjcf_text, root_is_spacecraft, end_effectors}: MuJoCo's parser reads it.
Arm read_mjcf_robot(const Section& s, const std::string& key, ArmSource& src,
                    Satellite& satellite) {
  const Reader& rd = s.reader();
  src.kind = ArmSourceKind::Mjcf;
  for (const char* k : {"base_link", "tip_link"})
    if (s.has(k))
      s.fail(k, "belongs to an arm URDF; an MJCF robot is the whole tree below the world (or "
                "below the spacecraft body with root_is_spacecraft: true): name its end "
                "effectors in end_effectors");
  s.read("root_is_spacecraft", &Reader::boolean, src.root_is_spacecraft);
  read_end_effector_names(s, "site or body names", src);
  // The file's own geoms, or capsules along the links.
  s.read_choice("render_shapes", {{"visual", RenderShapes::Visual}, {"capsules", RenderShapes::Capsules}},
                src.render_shapes);
  MjcfOptions o;
  o.root_is_spacecraft = src.root_is_spacecraft;
  o.end_effectors = src.end_effectors;
  o.make_inertia_physical = src.make_inertia_physical;
  MjcfSystem sys;
  try {
    if (key == "mjcf") {
      // Relative to the scenario file's folder; MuJoCo reads the file itself, so its includes
      // and meshes resolve relative to it.
      const std::filesystem::path given = rd.nonempty_string(s.at(key), s.key_path(key));
      const std::filesystem::path path =
          given.is_absolute() ? given : std::filesystem::path(rd.source).parent_path() / given;
      const std::string where = path.lexically_normal().string();
      std::ifstream in(path, std::ios::binary);
      if (!in) s.fail(key, "cannot open the MJCF file '" + where + "'");
      std::ostringstream os;
      os << in.rdbuf();
      src.mjcf_text = os.str();
      sys = system_from_mjcf_file(where, o);
    } else {
      src.mjcf_text = rd.string(s.at(key), s.key_path(key));
      sys = system_from_mjcf_string(src.mjcf_text, rd.source + ": robot.mjcf_text", o);
    }
  } catch (const ModelError& e) {
    const std::string m = e.what();
    s.fail(m.find("end effector '") != std::string::npos ? "end_effectors" : key, m);
  }
  if (src.root_is_spacecraft) satellite = sys.satellite;
  if (src.render_shapes == RenderShapes::Capsules) {
    sys.arm.visuals.clear();
    sys.arm.base_visuals_are_satellite = false;
  }
  return std::move(sys.arm);
}

// controller_joint_sign: one +1 or -1 per joint; all +1 when not given.
void read_joint_signs(const Section& s, Arm& arm, ArmSource& src) {
  const Reader& rd = s.reader();
  src.controller_joint_sign.assign(static_cast<std::size_t>(arm.n), 1.0);
  s.read("controller_joint_sign", [&](const YAML::Node& n, const std::string& p) {
    rd.need_sequence(n, p, static_cast<std::size_t>(arm.n),
                     "one +1 or -1 per joint of the " + std::to_string(arm.n) + "-joint arm");
    for (int i = 0; i < arm.n; ++i) {
      const std::string pi = p + "[" + std::to_string(i) + "]";
      const double x = rd.number(n[i], pi);
      if (x != 1.0 && x != -1.0) rd.fail(n[i], pi, "must be +1 or -1, got " + num(x));
      src.controller_joint_sign[static_cast<std::size_t>(i)] = x;
    }
  });
  for (int i = 0; i < arm.n; ++i)
    arm.controller_joint_sign[static_cast<std::size_t>(i)] =
        src.controller_joint_sign[static_cast<std::size_t>(i)];
}

// controller_joint_order: the model joint each controller axis A1..An reads, by the file's
// joint name or its 1-based number (a plain integer); identity when not given.
void read_joint_order(const Section& s, Arm& arm, ArmSource& src) {
  const Reader& rd = s.reader();
  src.controller_joint_order.clear();
  s.read("controller_joint_order", [&](const YAML::Node& n, const std::string& p) {
    const std::string n_text = std::to_string(arm.n);
    rd.need_sequence(n, p, static_cast<std::size_t>(arm.n),
                     "one model joint (name or number 1.." + n_text + ") per controller axis A1..A" + n_text);
    std::vector<int> axis_of(static_cast<std::size_t>(arm.n), -1);
    for (int k = 0; k < arm.n; ++k) {
      const YAML::Node& e = n[k];
      const std::string pk = p + "[" + std::to_string(k) + "]";
      rd.need_scalar(e, pk, "a joint name or number");
      const std::string& text = e.Scalar();
      const bool plain_integer = e.Tag() != "!" && !text.empty() &&
                                 text.find_first_not_of("+-0123456789") == std::string::npos;
      int j = -1;
      if (plain_integer) {
        const long long v = rd.integer(e, pk, 1);
        if (v > arm.n) rd.fail(e, pk, "joint number " + text + " is beyond the arm's " + n_text + " joints");
        j = static_cast<int>(v - 1);
      } else {
        for (int i = 0; i < arm.n && j < 0; ++i)
          if (arm.links[i].joint_name == text) j = i;
        if (j < 0) {
          std::string names;
          for (int i = 0; i < arm.n; ++i) names += (i ? ", " : "") + arm.links[i].joint_name;
          rd.fail(e, pk, "unknown joint '" + text + "' (the arm's joints, model order: " + names + ")");
        }
      }
      int& seen = axis_of[static_cast<std::size_t>(j)];
      if (seen >= 0)
        rd.fail(e, pk, "joint " + std::to_string(j + 1) + " ('" + arm.links[j].joint_name +
                           "') is named twice: axis A" + std::to_string(seen + 1) + " reads it already");
      seen = k;
      src.controller_joint_order.push_back(j);
    }
  });
  for (std::size_t k = 0; k < src.controller_joint_order.size(); ++k)
    arm.controller_joint_order[k] = src.controller_joint_order[k];
}

// robot: {urdf | urdf_text: ..., base_link, tip_link} or {dh: {...}}, with name and
// controller_joint_sign and _order.
void read_file_robot(const Section& s, Scenario& sc) {
  const Reader& rd = s.reader();
  ArmSource& src = sc.arm_source;
  const std::string key = s.one_of({"urdf", "urdf_text", "mjcf", "mjcf_text", "dh"});
  if (key.empty())
    rd.fail(s.node(), s.path(),
            "needs one of: urdf (a URDF file), urdf_text (a URDF document), mjcf (an MJCF file), "
            "mjcf_text (an MJCF document), dh (a DH table)");
  std::string name;
  s.read("name", &Reader::nonempty_string, name);
  s.read("make_inertia_physical", &Reader::boolean, src.make_inertia_physical);
  Arm arm;
  if (key != "urdf" && key != "urdf_text")
    for (const char* k : {"render_shapes", "mesh_dir"})
      if (s.has(k) && !(key.rfind("mjcf", 0) == 0 && std::string(k) == "render_shapes"))
        s.fail(k, std::string("belongs to a URDF") + (k[0] == 'r' ? " or MJCF" : "") +
                      " robot (urdf or urdf_text" + (k[0] == 'r' ? ", mjcf or mjcf_text)" : ")"));
  if (key == "dh") {
    if (s.has("make_inertia_physical"))
      s.fail("make_inertia_physical", "belongs to a URDF or MJCF robot (a DH table's inertias "
                                      "must be physical as given)");
    for (const char* k : {"base_link", "tip_link"})
      if (s.has(k)) s.fail(k, "belongs to a URDF robot (urdf or urdf_text), not to robot.dh");
    src.kind = ArmSourceKind::Dh;
    src.dh = read_dh(s.section("dh"));
    src.dh.name = name.empty() ? "dh_arm" : name;
    try {
      arm = arm_from_dh(src.dh);
    } catch (const ModelError& e) {
      s.fail("dh", e.what());
    }
  } else if (key == "mjcf" || key == "mjcf_text") {
    arm = read_mjcf_robot(s, key, src, sc.system.satellite);
  } else {
    arm = read_urdf_robot(s, key, src, sc.system.satellite);
  }
  read_joint_signs(s, arm, src);
  read_joint_order(s, arm, src);
  sc.robot = name.empty() ? arm.name : name;
  if (sc.robot.empty()) s.fail("name", "is required (the URDF's robot has no name)");
  sc.system.arm = std::move(arm);
}

void read_robot(const Section& top, Scenario& sc) {
  const Reader& rd = top.reader();
  sc.robot = builtin::kIiwa14Paper;
  sc.arm_source = ArmSource{};
  if (top.get("robot").IsMap()) return read_file_robot(top.section("robot"), sc);
  top.read("robot", [&](const YAML::Node& n, const std::string& p) {
    if (n.IsSequence())
      rd.fail(n, p,
              "must be a built-in robot name or a mapping (robot: {urdf: ...} or {dh: ...}), got " +
                  rd.describe(n));
    sc.robot = rd.string(n, p);
    const auto names = robot_names();
    if (std::find(names.begin(), names.end(), sc.robot) == names.end()) {
      (void)rd.choice(n, p, names);  // throws "unknown value ... did you mean ..."
    }
  });
  try {
    sc.system.arm = robot_by_name(sc.robot);
  } catch (const ModelError& e) {
    rd.fail(top.has("robot") ? top.at("robot") : top.node(), "robot", e.what());
  }
}

void read_satellite(const Section& s, Satellite& sat) {
  const Reader& rd = s.reader();
  s.read("mass_kg", &Reader::positive, sat.mass);
  s.read("inertia_kgm2", [&](const YAML::Node& n, const std::string& p) {
    sat.I_com_sat = rd.inertia_tensor(n, p, {sat.mass, Vector3d::Zero(), Matrix3d::Zero()});
  });
  s.read("r_q_m", &Reader::vec3, sat.r_q_sat);
  read_rotation(s, "mount_rotation_deg", "mount_rotation_rad", "mount_rotation_matrix",
                "mount_axis_angle", sat.R_sat_base);
}

// initial.theta_*: one angle per joint of the robot; returns the key given ("" for none).
std::string read_joint_angles(const Section& s, const YAML::Node& root, Scenario& sc) {
  const Reader& rd = s.reader();
  const Arm& arm = sc.system.arm;
  const std::string theta_key = s.one_of({"theta_deg", "theta_rad"});
  if (theta_key.empty()) {
    if (sc.arm_source.kind != ArmSourceKind::Builtin || sc.robot != builtin::kIiwa14Paper)
      rd.fail(s.node().IsDefined() ? s.node() : root, "initial.theta_deg",
              "is required for robot '" + sc.robot +
                  "' (the paper's joint angles are given for robot 'iiwa14'); give theta_deg or "
                  "theta_rad");
    return theta_key;
  }
  const YAML::Node& n = s.at(theta_key);
  const std::string p = s.key_path(theta_key);
  if (theta_key == "theta_deg")
    for (int i = 0; i < arm.n; ++i)
      if (arm.links[i].type == JointType::Prismatic)
        rd.fail(n, p,
                "robot '" + sc.robot + "' has a prismatic joint ('" + arm.links[i].joint_name +
                    "', a length): give theta_rad, one SI value per joint (rad for revolute, m "
                    "for prismatic joints)");
  rd.need_sequence(n, p, static_cast<std::size_t>(arm.n),
                   "one angle per joint of robot '" + sc.robot + "'");
  const double scale = theta_key == "theta_deg" ? kDeg : 1.0;
  sc.theta_initial.resize(arm.n);
  for (int i = 0; i < arm.n; ++i)
    sc.theta_initial[i] = rd.number(n[i], p + "[" + std::to_string(i) + "]") * scale;
  return theta_key;
}

// Joint limits (the default too, in case the robot's limits are narrower), in the unit the file
// used.
void check_joint_limits(const Section& s, const std::string& theta_key, const Scenario& sc) {
  const Arm& arm = sc.system.arm;
  for (int i = 0; i < arm.n; ++i) {
    const JointLimits& lim = arm.links[i].limits;
    const double th = sc.theta_initial[i];
    if (th < lim.position_min || th > lim.position_max) {
      const bool deg = theta_key != "theta_rad";
      const double u = deg ? 1.0 / kDeg : 1.0;
      const std::string unit = deg ? " deg" : " rad";
      const std::string key =
          (theta_key.empty() ? std::string("initial.theta_deg") : s.key_path(theta_key)) + "[" +
          std::to_string(i) + "]";
      const YAML::Node n = theta_key.empty() ? YAML::Node() : s.at(theta_key)[i];
      s.reader().fail(n, key,
                      short_num(th * u) + unit + " is outside the limits of joint " +
                          std::to_string(i + 1) + " ('" + arm.links[i].joint_name + "'): [" +
                          short_num(lim.position_min * u) + ", " + short_num(lim.position_max * u) +
                          "]" + unit);
    }
  }
}

void read_initial(const Section& s, const YAML::Node& root, Scenario& sc) {
  const std::string theta_key = read_joint_angles(s, root, sc);
  check_joint_limits(s, theta_key, sc);
  s.read("r_s_m", &Reader::vec3, sc.satellite_initial.r_s_ine);
  read_rotation(s, "Theta_s_deg", "Theta_s_rad", "R_s_matrix", "", sc.satellite_initial.R_ine_sat);
}

// End effector index by name ("" or not found: -1).
int ee_index(const Arm& arm, const std::string& name) {
  for (int k = 0; k < arm.n_ee; ++k)
    if (arm.end_effectors[k].name == name) return k;
  return -1;
}

std::string ee_names_text(const Arm& arm) {
  std::string t;
  for (int k = 0; k < arm.n_ee; ++k) t += (k ? ", " : "") + arm.end_effectors[k].name;
  return t;
}

// desired: {r_ee_m, Theta_ee_*|R_ee_matrix} for end effector 0, and for the others a mapping
// under their names. End effectors without a target keep their initial pose; those the
// controller drives need one (end effector 0 has the embedded default for built-in robots).
void read_desired(const Section& s, Scenario& sc) {
  const Reader& rd = s.reader();
  const Arm& arm = sc.system.arm;
  if (arm.n_ee > 1) {
    Data d(sc.system);
    forward_kinematics(sc.system, d, sc.satellite_initial, sc.theta_initial);
    for (int k = 0; k < arm.n_ee; ++k) {
      const EndEffectorTarget hold{d.ee[k].r_ee_ine, d.ee[k].R_ine_ee};
      if (k == 0) {
        sc.r_ee_desired_ine = hold.r_ee_des_ine;
        sc.R_ine_ee_desired = hold.R_ine_ee_des;
      } else {
        sc.more_targets[static_cast<std::size_t>(k - 1)] = hold;
      }
    }
  }
  std::vector<bool> given(static_cast<std::size_t>(arm.n_ee), false);
  auto read_pose = [&](const Section& t, Vector3d& r, Matrix3d& R) {
    t.read("r_ee_m", &Reader::vec3, r);
    read_rotation(t, "Theta_ee_deg", "Theta_ee_rad", "R_ee_matrix", "", R);
  };
  if (s.has("r_ee_m") || s.has("Theta_ee_deg") || s.has("Theta_ee_rad") || s.has("R_ee_matrix"))
    given[0] = true;
  read_pose(s, sc.r_ee_desired_ine, sc.R_ine_ee_desired);
  if (s.node().IsMap()) {
    for (const auto& kv : s.node()) {
      const std::string key = kv.first.as<std::string>();
      const int k = ee_index(arm, key);
      if (k < 0) continue;  // the schema check names unknown keys
      if (k == 0 && given[0])
        s.fail(key, "end effector 0 ('" + key + "') is already given by r_ee_m / Theta_ee_*");
      given[static_cast<std::size_t>(k)] = true;
      const Section t(rd, s.at(key), s.key_path(key), "desired.<end effector>");
      if (k == 0) {
        read_pose(t, sc.r_ee_desired_ine, sc.R_ine_ee_desired);
      } else {
        EndEffectorTarget& e = sc.more_targets[static_cast<std::size_t>(k - 1)];
        read_pose(t, e.r_ee_des_ine, e.R_ine_ee_des);
      }
    }
  }
  const bool builtin_default = sc.arm_source.kind == ArmSourceKind::Builtin;
  for (int t = 0; t < sc.controller.task_n_ee; ++t) {
    const int k = sc.controller.task_ee[static_cast<std::size_t>(t)];
    if (!given[static_cast<std::size_t>(k)] && !(k == 0 && builtin_default) && arm.n_ee > 1)
      rd.fail(s.node().IsDefined() ? s.node() : YAML::Node(), s.path().empty() ? "desired" : s.path(),
              "needs a target for end effector '" + arm.end_effectors[k].name +
                  "' (the controller drives it): desired." + arm.end_effectors[k].name +
                  ": {r_ee_m: [...], Theta_ee_deg: [...]}");
  }
}

// Workspace: at t = 0 the desired position must be within the arm's reach of its shoulder.
void check_workspace(const Section& desired, const Scenario& sc) {
  const SatellitePose& ps = sc.satellite_initial;
  const Satellite& sat = sc.system.satellite;
  for (int t = 0; t < sc.controller.task_n_ee; ++t) {
    const int k = sc.controller.task_ee[static_cast<std::size_t>(t)];
    const Reach r = arm_reach(sc.system.arm, k);
    const Vector3d shoulder_ine =
        ps.r_s_ine + ps.R_ine_sat * (sat.r_q_sat + sat.R_sat_base * r.shoulder_base);
    const Vector3d target = sc.target(k).r_ee_des_ine;
    const double dist = (target - shoulder_ine).norm();
    if (dist <= r.reach) continue;
    const std::string who = sc.system.arm.n_ee > 1
                                ? "end effector '" + sc.system.arm.end_effectors[k].name + "'"
                                : "robot '" + sc.robot + "'";
    const std::string key =
        k == 0 && desired.has("r_ee_m") ? "r_ee_m"
                                        : sc.system.arm.end_effectors[k].name + ".r_ee_m";
    desired.fail(key, vec_text(target, 4) + " m is out of the workspace: " + fixed(dist, 4) +
                          " m from the shoulder of " + who + " (at " + vec_text(shoulder_ine, 4) +
                          " m in the inertial frame at t = 0), but the arm reaches at most " +
                          fixed(r.reach, 4) +
                          " m (sum of the link offsets from the shoulder to the end effector)");
  }
}

// controller.end_effectors (the task, by name), controller.joints (task: the joints that move
// a task end effector; all) and controller.hold_joints (by name).
void read_task(const Section& s, const Arm& arm, ControllerOptions& c) {
  const Reader& rd = s.reader();
  c.task_n_ee = 1;
  c.task_ee = {0, 1, 2, 3};
  s.read("end_effectors", [&](const YAML::Node& n, const std::string& p) {
    if (!n.IsSequence() || n.size() == 0 || n.size() > static_cast<std::size_t>(arm.n_ee))
      rd.fail(n, p, "must be a list of 1.." + std::to_string(arm.n_ee) +
                        " end-effector names of the robot (" + ee_names_text(arm) + "), got " +
                        rd.describe(n));
    c.task_n_ee = static_cast<int>(n.size());
    for (std::size_t t = 0; t < n.size(); ++t) {
      const std::string pt = p + "[" + std::to_string(t) + "]";
      const std::string name = rd.nonempty_string(n[t], pt);
      const int k = ee_index(arm, name);
      if (k < 0)
        rd.fail(n[t], pt, "'" + name + "' is not an end effector of the robot (" +
                              ee_names_text(arm) + ")");
      for (std::size_t u = 0; u < t; ++u)
        if (c.task_ee[u] == k) rd.fail(n[t], pt, "'" + name + "' is named twice");
      c.task_ee[t] = k;
    }
  });
  std::string joints = "task";
  s.read("joints", [&](const YAML::Node& n, const std::string& p) {
    joints = rd.choice(n, p, {"task", "all"}) == 1 ? "all" : "task";
  });
  std::uint32_t mask = 0;
  const std::uint32_t all = arm.n >= 32 ? ~0u : (1u << arm.n) - 1u;
  if (joints == "all") {
    mask = all;
  } else {
    for (int t = 0; t < c.task_n_ee; ++t)
      for (int i = arm.end_effectors[c.task_ee[static_cast<std::size_t>(t)]].link; i >= 0;
           i = arm.links[i].parent)
        mask |= 1u << i;
  }
  s.read("hold_joints", [&](const YAML::Node& n, const std::string& p) {
    if (!n.IsSequence()) rd.fail(n, p, "must be a list of joint names, got " + rd.describe(n));
    for (std::size_t t = 0; t < n.size(); ++t) {
      const std::string pt = p + "[" + std::to_string(t) + "]";
      const std::string name = rd.nonempty_string(n[t], pt);
      int j = -1;
      for (int i = 0; i < arm.n; ++i)
        if (arm.links[i].joint_name == name) j = i;
      if (j < 0) rd.fail(n[t], pt, "'" + name + "' is not a joint of the robot");
      mask &= ~(1u << j);
    }
  });
  c.active_joints = mask == all ? ~0u : mask;
  if (mask == 0) s.fail("hold_joints", "holds every joint that could move the task");
}

void read_controller(const Section& s, const Arm& arm, ControllerOptions& c) {
  const Reader& rd = s.reader();
  read_task(s, arm, c);
  s.read("K_v", &Reader::gains, c.K_v);
  s.read("K_omega", &Reader::gains, c.K_omega);
  s.read("K_i_v", &Reader::gains, c.K_i_v);
  s.read("K_i_omega", &Reader::gains, c.K_i_omega);
  s.read("K_d_v", &Reader::gains, c.K_d_v);
  s.read("K_d_omega", &Reader::gains, c.K_d_omega);
  s.read_choice("orientation_error",
                {{"euler_zyx", OrientationError::EulerZyx},
                 {"rotation_matrix", OrientationError::RotationMatrix}},
                c.orientation_error);
  s.read_choice("pseudo_inverse",
                {{"exact", PseudoInverse::Exact}, {"damped", PseudoInverse::Damped}},
                c.pseudo_inverse);
  s.read("dls_epsilon", &Reader::positive, c.dls_epsilon);
  s.read("dls_lambda_max", &Reader::nonnegative, c.dls_lambda_max);
  s.read("velocity_limit_fraction", [&](const YAML::Node& n, const std::string& p) {
    c.velocity_limit_fraction = rd.positive(n, p);
    if (c.velocity_limit_fraction > 1.0)
      rd.fail(n, p,
              "must lie in (0, 1] (a fraction of the data-sheet joint speed), got " +
                  num(c.velocity_limit_fraction));
  });
  read_angle(s, "joint_limit_margin", &Reader::nonnegative, c.joint_limit_margin);
  s.read("integral_limit", &Reader::positive, c.integral_limit);
}

void read_plant(const Section& s, PlantOptions& p) {
  s.read("derivative_cutoff_hz", &Reader::nonnegative, p.derivative_cutoff_hz);
  s.read_int("integration_substeps", 1, p.integration_substeps);
}

void read_testbed(const Section& s, TestbedOptions& t) {
  s.read_choice("kind", {{"ideal", TestbedKind::Ideal}, {"mujoco", TestbedKind::Mujoco}}, t.kind);
  s.read("physics_step_s", &Reader::positive, t.physics_step);
  s.read("servo_stiffness", &Reader::positive, t.servo_stiffness);
  s.read("servo_damping_ratio", &Reader::positive, t.servo_damping_ratio);
  s.read("torque_limits", &Reader::boolean, t.torque_limits);
  s.read("velocity_limits", &Reader::boolean, t.velocity_limits);
  s.read("friction", &Reader::boolean, t.friction);
  s.read("wrist_sensor", &Reader::boolean, t.wrist_sensor);
  read_angle(s, "encoder_noise_std", &Reader::nonnegative, t.encoder_noise_std);
  read_angle(s, "encoder_resolution", &Reader::nonnegative, t.encoder_resolution);
  s.read("torque_noise_std_Nm", &Reader::nonnegative, t.torque_noise_std);
  s.read("gravity_m_s2", &Reader::vec3, t.gravity_world);
  read_rotation(s, "base_rotation_deg", "base_rotation_rad", "base_rotation_matrix", "",
                t.R_world_base);
  if (s.has("mockup")) {
    const Reader& rd = s.reader();
    const Section m = s.section("mockup");
    ContactMockup& c = t.mockup;
    c.enabled = true;
    m.read("center_m", &Reader::vec3, c.center_base);
    m.read("half_extents_m", [&](const YAML::Node& n, const std::string& p) {
      c.half_extents = rd.vec3(n, p);
      if (!(c.half_extents.minCoeff() > 0.0)) rd.fail(n, p, "must be three positive lengths");
    });
    read_rotation(m, "rotation_deg", "rotation_rad", "rotation_matrix", "", c.R_base_box);
    m.read("tip_radius_m", &Reader::positive, c.tip_radius);
    m.read("stiffness_N_m", &Reader::positive, c.stiffness);
    m.read("damping_Ns_m", &Reader::nonnegative, c.damping);
    m.read("friction_mu", &Reader::nonnegative, c.friction);
    m.read("friction_damping_Ns_m", &Reader::positive, c.friction_damping);
    if (m.has("motion")) {
      const Section mo = m.section("motion");
      c.moving = true;
      mo.read("velocity_m_s", &Reader::vec3, c.velocity_base);
      const std::string w = mo.one_of({"omega_deg_s", "omega_rad_s"});
      if (!w.empty()) c.omega_base = rd.vec3(mo.at(w), mo.key_path(w)) * (w == "omega_deg_s" ? kDeg : 1.0);
      mo.read("inertia_kg_m2", [&](const YAML::Node& n, const std::string& p) {
        c.inertia_principal = rd.vec3(n, p);
        if (!(c.inertia_principal.minCoeff() > 0.0)) rd.fail(n, p, "must be three positive principal moments");
      });
      mo.read("reactive", &Reader::boolean, c.reactive);
      mo.read("mass_kg", &Reader::positive, c.mass);
      if (c.reactive && !mo.has("mass_kg"))
        mo.fail("reactive", "needs mass_kg: the contact pushes the target by its mass");
      if (!c.reactive && mo.has("mass_kg"))
        mo.fail("mass_kg", "needs reactive: true (a kinematic mock-up moves regardless of its mass)");
    }
  }
}

// The KUKA FRI client (scenario/fri_options.hpp).
void read_fri(const Section& s, FriOptions& f) {
  const Reader& rd = s.reader();
  s.read("send_period_ms", [&](const YAML::Node& n, const std::string& p) {
    f.send_period_ms = static_cast<int>(rd.integer(n, p, 1));
    // Sunrise's FRIConfiguration takes 1-100 ms in practice (facts sheet §9); allow up to 1 s.
    if (f.send_period_ms > 1000)
      rd.fail(n, p, "must be <= 1000 ms, got " + std::to_string(f.send_period_ms));
  });
  s.read_int("receive_multiplier", 1, f.receive_multiplier);
  s.read("client_port", [&](const YAML::Node& n, const std::string& p) {
    f.client_port = static_cast<int>(rd.integer(n, p, 1));
    if (f.client_port > 65535)
      rd.fail(n, p, "is a UDP port and must be <= 65535, got " + std::to_string(f.client_port));
  });
  // Default: five send periods ("a few", facts sheet §10).
  f.receive_timeout = 5e-3 * f.send_period_ms;
  const std::string timeout_key = read_in_units(s, "receive_timeout_ms", 1e-3, "receive_timeout_s",
                                                1.0, &Reader::positive, f.receive_timeout);
  if (!timeout_key.empty() && f.receive_timeout <= 1e-3 * f.send_period_ms)
    s.fail(timeout_key, "must be longer than the send period (" + std::to_string(f.send_period_ms) +
                            " ms), or every gap between two messages is a timeout; got " +
                            num(1e3 * f.receive_timeout) + " ms");
  s.read("connect_timeout_s", &Reader::positive, f.connect_timeout);
  read_angle(s, "max_step", &Reader::positive, f.max_step);
  read_angle(s, "joint_limit_margin", &Reader::nonnegative, f.joint_limit_margin);
  // Client command mode (facts sheet section 7) and its values.
  s.read_choice("command_mode",
                {{"position", FriCommandMode::Position}, {"torque", FriCommandMode::Torque},
                 {"wrench", FriCommandMode::Wrench}},
                f.command_mode);
  const auto numbers = [&](const std::string& key, double* out, std::size_t size, const std::string& what) {
    s.read(key, [&](const YAML::Node& n, const std::string& p) {
      rd.need_sequence(n, p, size, what);
      for (std::size_t i = 0; i < size; ++i) out[i] = rd.number(n[i], p + "[" + std::to_string(i) + "]");
    });
  };
  numbers("joint_torque_Nm", f.joint_torque.data(), 7, "7 additional joint torques [N m], model convention");
  numbers("wrench_N_Nm", f.wrench.data(), 6, "Fx, Fy, Fz [N], tau_A, tau_B, tau_C [N m] at the flange");
  if (s.has("joint_torque_Nm") && f.command_mode != FriCommandMode::Torque)
    s.fail("joint_torque_Nm", "is sent in command_mode torque only (command_mode is not torque)");
  if (s.has("wrench_N_Nm") && f.command_mode != FriCommandMode::Wrench)
    s.fail("wrench_N_Nm", "is sent in command_mode wrench only (command_mode is not wrench)");
  // Frames the client provides on request (transformation provider, sections 4.1, 5.2).
  s.read("transformations", [&](const YAML::Node& n, const std::string& p) {
    if (!n.IsSequence() || n.size() > 5)
      rd.fail(n, p, "must be a list of at most 5 frames ({name, translation_m, rotation_deg|_rad|_matrix}), got " +
                        rd.describe(n));
    for (std::size_t i = 0; i < n.size(); ++i) {
      const Section t(rd, n[i], p + "[" + std::to_string(i) + "]", "fri.transformations[]");
      FriFrame fr;
      fr.name = rd.nonempty_string(t.required("name", "the frame's name as the robot application requests it"),
                                   t.key_path("name"));
      if (fr.name.size() > 63) t.fail("name", "must have at most 63 characters (the SDK's buffer)");
      for (const FriFrame& other : f.transformations)
        if (other.name == fr.name) t.fail("name", "'" + fr.name + "' is given twice");
      t.read("translation_m", &Reader::vec3, fr.translation);
      read_rotation(t, "rotation_deg", "rotation_rad", "rotation_matrix", "", fr.rotation);
      f.transformations.push_back(fr);
    }
  });
}

void read_faults(const Section& s, FaultOptions& f) {
  s.read_choice("profile", {{"none", FaultProfile::None}, {"paper", FaultProfile::Paper}},
                f.profile);
  s.read_int("command_delay_cycles", 0, f.command_delay_cycles);
  s.read_int("command_delay_jitter_cycles", 0, f.command_delay_jitter_cycles);
  s.read("drop_probability", &Reader::probability, f.drop_probability);
  s.read("long_iteration_probability", &Reader::probability, f.long_iteration_probability);
  s.read("long_iteration_min_s", &Reader::positive, f.long_iteration_min);
  s.read("long_iteration_max_s", &Reader::positive, f.long_iteration_max);
  if (f.long_iteration_max < f.long_iteration_min) {
    s.fail(s.has("long_iteration_max_s") ? "long_iteration_max_s" : "long_iteration_min_s",
           "long_iteration_max_s (" + num(f.long_iteration_max) +
               " s) must not be shorter than long_iteration_min_s (" + num(f.long_iteration_min) +
               " s)");
  }
}

// trajectory: the joint-trajectory mode (scenario/joint_trajectory.hpp), as `spacehil excite`
// writes it. It must start where the robot starts (initial.theta_*).
void read_trajectory(const Section& s, Scenario& sc) {
  if (!s.node().IsDefined() || s.node().IsNull()) return;
  const Reader& rd = s.reader();
  const int n = sc.system.arm.n;
  JointTrajectory& tr = sc.trajectory;
  const std::string kind = s.has("kind") ? rd.nonempty_string(s.at("kind"), s.key_path("kind")) : "fourier";
  if (kind != "fourier") rd.fail(s.at("kind"), s.key_path("kind"), "unknown value '" + kind + "' (expected: fourier)");
  tr.period = rd.positive(s.required("period_s", "the base period of the Fourier series [s]"), s.key_path("period_s"));
  const YAML::Node& q0 = s.required("q0_rad", "one offset per joint [rad]");
  rd.need_sequence(q0, s.key_path("q0_rad"), static_cast<std::size_t>(n), "one offset per joint");
  tr.q0.resize(n);
  for (int j = 0; j < n; ++j) tr.q0[j] = rd.number(q0[j], s.key_path("q0_rad") + "[" + std::to_string(j) + "]");
  int harmonics = -1;
  for (const char* key : {"a_rad_s", "b_rad_s"}) {
    const YAML::Node& m = s.required(key, "one list of harmonic coefficients per joint [rad/s]");
    const std::string p = s.key_path(key);
    rd.need_sequence(m, p, static_cast<std::size_t>(n), "one list of coefficients per joint");
    for (int j = 0; j < n; ++j) {
      const YAML::Node& row = m[j];
      const std::string pj = p + "[" + std::to_string(j) + "]";
      if (!row.IsSequence() || row.size() == 0 || row.size() > static_cast<std::size_t>(kMaxHarmonics))
        rd.fail(row, pj, "must be a list of 1.." + std::to_string(kMaxHarmonics) + " coefficients");
      if (harmonics < 0) {
        harmonics = static_cast<int>(row.size());
        tr.a.resize(n, harmonics);
        tr.b.resize(n, harmonics);
      } else if (static_cast<int>(row.size()) != harmonics) {
        rd.fail(row, pj, "has " + std::to_string(row.size()) + " coefficients, the others " + std::to_string(harmonics));
      }
      for (int l = 0; l < harmonics; ++l)
        (key[0] == 'a' ? tr.a : tr.b)(j, l) = rd.number(row[l], pj + "[" + std::to_string(l) + "]");
    }
  }
  tr.enabled = true;
  VectorJ q;
  tr.position(0.0, q);
  for (int j = 0; j < n; ++j) {
    if (std::abs(q[j] - sc.theta_initial[j]) > 1e-6)
      rd.fail(s.node(), s.path(),
              "starts at " + num(q[j]) + " rad on joint " + std::to_string(j + 1) + ", the robot at initial.theta " +
                  num(sc.theta_initial[j]) + " rad: set initial.theta_rad to the trajectory's start");
    const JointLimits& lim = sc.system.arm.links[j].limits;
    // The series' extreme values are checked on a fine grid (the limits are the robot's).
    for (int k = 0; k <= 2000; ++k) {
      tr.position(tr.period * k / 2000.0, q);
      if (q[j] < lim.position_min || q[j] > lim.position_max)
        rd.fail(s.node(), s.path(),
                "leaves joint " + std::to_string(j + 1) + "'s position range at t = " + num(tr.period * k / 2000.0) +
                    " s (" + num(q[j]) + " rad)");
    }
  }
}

void read_output(const Section& s, OutputOptions& o) {
  s.read("directory", &Reader::nonempty_string, o.directory);
  s.read_int("log_every", 1, o.log_every);
}

// The capture target (scenario/capture_options.hpp): present means a capture run.
void read_target(const Section& s, TargetOptions& t) {
  const Reader& rd = s.reader();
  t.enabled = true;
  s.read("mass_kg", &Reader::positive, t.mass);
  s.read("inertia_kgm2", [&](const YAML::Node& n, const std::string& p) {
    t.I_com_body = rd.inertia_tensor(n, p, {t.mass, Vector3d::Zero(), Matrix3d::Zero()});
  });
  s.read("r_m", &Reader::vec3, t.r_ine);
  read_rotation(s, "Theta_deg", "Theta_rad", "R_matrix", "", t.R_ine_body);
  s.read("v_m_s", &Reader::vec3, t.v_ine);
  const std::string w = s.one_of({"omega_deg_s", "omega_rad_s"});
  if (!w.empty()) t.omega_body = rd.vec3(s.at(w), s.key_path(w)) * (w == "omega_deg_s" ? kDeg : 1.0);
  const Section f = s.section("fixture");
  f.read("r_m", &Reader::vec3, t.r_body_fixture);
  read_rotation(f, "Theta_deg", "Theta_rad", "R_matrix", "", t.R_body_fixture);
  s.read("half_extents_m", [&](const YAML::Node& n, const std::string& p) {
    t.half_extents = rd.vec3(n, p);
    if (!(t.half_extents.minCoeff() > 0.0)) rd.fail(n, p, "must be three positive lengths");
  });
  s.read("max_step_s", &Reader::positive, t.max_step);
}

// A model of the scenario's robot from a URDF (emulation.compensation_model, testbed.robot): a
// file (relative to the scenario's folder) or {urdf | urdf_text, base_link, tip_link}; base_link
// defaults to `base_link`, tip_link to the robot's end effector (what `spacehil identify`
// writes). Its joints and kinematics must be the robot's: a model of another arm would turn the
// robot's own dynamics into external torques, and the same angles must mean the same pose.
void read_robot_model(const Section& s, const std::string& key, const Arm& arm, RobotModelFile& out) {
  const Reader& rd = s.reader();
  const YAML::Node& node = s.at(key);
  const std::filesystem::path scenario_dir = std::filesystem::path(rd.source).parent_path();
  out.base_link = "base_link";
  out.tip_link = arm.end_effectors[0].name;
  std::string file;
  std::string where = rd.source + ": " + s.key_path(key) + ".urdf_text";
  if (node.IsScalar()) {
    file = rd.nonempty_string(node, s.key_path(key));
  } else {
    const Section m(rd, node, s.key_path(key), "<robot model>");
    const std::string src = m.one_of({"urdf", "urdf_text"});
    if (src.empty()) s.fail(key, "needs urdf (a URDF file) or urdf_text (a URDF document)");
    if (m.has("base_link")) out.base_link = rd.nonempty_string(m.at("base_link"), m.key_path("base_link"));
    if (m.has("tip_link")) out.tip_link = rd.nonempty_string(m.at("tip_link"), m.key_path("tip_link"));
    if (src == "urdf") file = rd.nonempty_string(m.at(src), m.key_path(src));
    else out.urdf_text = rd.string(m.at(src), m.key_path(src));
  }
  if (!file.empty()) {
    const std::filesystem::path given = file;
    const std::filesystem::path path = given.is_absolute() ? given : scenario_dir / given;
    where = path.lexically_normal().string();
    std::ifstream in(path, std::ios::binary);
    if (!in) s.fail(key, "cannot open the URDF file '" + where + "'");
    std::ostringstream os;
    os << in.rdbuf();
    out.urdf_text = os.str();
  }
  try {
    UrdfOptions o;
    o.shapes = UrdfShapes::None;
    out.arm = arm_from_urdf_string(out.urdf_text, out.base_link, out.tip_link, where, o);
  } catch (const ModelError& err) {
    s.fail(key, err.what());
  }
  const std::string mismatch = compensation_model_mismatch(arm, out.arm);
  if (!mismatch.empty()) s.fail(key, "'" + where + "' " + mismatch);
  // The same robot behind the same controller: its readings map to these joints as the
  // scenario's robot's do (the FRI test-bed playing it speaks the scenario's wire).
  out.arm.controller_joint_sign = arm.controller_joint_sign;
  out.arm.controller_joint_order = arm.controller_joint_order;
}

// Microgravity emulation (scenario/emulation_options.hpp): present means an emulation run.
// Delays are given in ms and must be whole loop periods (checked with the period known).
void read_emulation(const Section& s, const Arm& arm, EmulationOptions& e, double& sensing_ms,
                    double& command_ms) {
  const Reader& rd = s.reader();
  e.enabled = true;
  s.read_choice("controller",
                {{"passive", EmulationController::Passive},
                 {"jt", EmulationController::JacobianTranspose},
                 {"jacobian_transpose", EmulationController::JacobianTranspose}},
                e.controller);
  s.read("K_position_N_m", &Reader::nonnegative, e.K_position);
  s.read("K_orientation_Nm_rad", &Reader::nonnegative, e.K_orientation);
  s.read("D_position_Ns_m", &Reader::nonnegative, e.D_position);
  s.read("D_orientation_Nms_rad", &Reader::nonnegative, e.D_orientation);
  s.read("joint_damping_Nms_rad", &Reader::nonnegative, e.joint_damping);
  s.read_choice("integrator", {{"rk4", FixedStepMethod::Rk4}, {"ode4", FixedStepMethod::Rk4},
                               {"ode3", FixedStepMethod::Bs3}, {"bs3", FixedStepMethod::Bs3}},
                e.integrator);
  s.read_int("substeps", 1, e.substeps);
  const std::string w = s.one_of({"dtheta_initial_deg_s", "dtheta_initial_rad_s"});
  if (!w.empty()) {
    const YAML::Node& n = s.at(w);
    const std::string p = s.key_path(w);
    rd.need_sequence(n, p, static_cast<std::size_t>(arm.n), "one rate per joint");
    e.dtheta_initial.resize(arm.n);
    for (int i = 0; i < arm.n; ++i)
      e.dtheta_initial[i] = rd.number(n[i], p + "[" + std::to_string(i) + "]") *
                            (w == "dtheta_initial_deg_s" ? kDeg : 1.0);
  }
  s.read_choice("external_torque",
                {{"none", ExternalTorqueSource::None},
                 {"sensors", ExternalTorqueSource::Sensors},
                 {"joint_torque", ExternalTorqueSource::Sensors},
                 {"wrist_wrench", ExternalTorqueSource::WristWrench},
                 {"fri", ExternalTorqueSource::Robot}},
                e.external);
  s.read_choice("compensation",
                {{"gravity", GravityCompensation::Gravity},
                 {"dynamics", GravityCompensation::Dynamics}},
                e.compensation);
  s.read("external_cutoff_hz", &Reader::nonnegative, e.external_cutoff_hz);
  s.read("sensing_delay_ms", &Reader::nonnegative, sensing_ms);
  s.read("command_delay_ms", &Reader::nonnegative, command_ms);
  s.read_choice("passivity",
                {{"off", PassivityMode::Off}, {"observer", PassivityMode::Observer},
                 {"controller", PassivityMode::ObserverController}},
                e.passivity);
  s.read("torque_limit_fraction", &Reader::positive, e.torque_limit_fraction);
  s.read("velocity_limit_fraction", &Reader::positive, e.velocity_limit_fraction);
  s.read("workspace_radius_m", &Reader::positive, e.workspace_radius);
  s.read("setpoint_correction_hz", &Reader::nonnegative, e.setpoint_correction_hz);
  if (s.has("compensation_model")) read_robot_model(s, "compensation_model", arm, e.compensation_model);
  s.read_choice("satellite_reaction",
                {{"auto", SatelliteReaction::Auto}, {"on", SatelliteReaction::On}, {"off", SatelliteReaction::Off}},
                e.satellite_reaction);
  s.read_choice("predictor", {{"off", false}, {"on", true}}, e.predictor);
  s.read("predictor_stiffness_N_m", &Reader::nonnegative, e.predictor_stiffness);
  s.read("predictor_min_force_N", &Reader::positive, e.predictor_min_force);
}

// A delay in ms as whole loop periods.
int delay_cycles(const Section& s, const std::string& key, double ms, double period) {
  const double c = ms * 1e-3 / period;
  const long r = std::lround(c);
  if (std::fabs(c - static_cast<double>(r)) > 1e-6)
    s.fail(key, short_num(ms) + " ms is not a whole number of loop periods (" +
                    short_num(period * 1e3) + " ms)");
  if (r > kMaxEmulationDelayCycles)
    s.fail(key, short_num(ms) + " ms is " + std::to_string(r) + " loop periods, more than the " +
                    std::to_string(kMaxEmulationDelayCycles) + " the emulation keeps");
  return static_cast<int>(r);
}

void read_capture(const Section& s, CaptureOptions& c) {
  s.read("standoff_m", &Reader::nonnegative, c.standoff);
  s.read("approach_speed_m_s", &Reader::positive, c.approach_speed);
  s.read("sync_time_s", &Reader::nonnegative, c.sync_time);
  s.read("sync_position_tolerance_m", &Reader::positive, c.sync_position_tolerance);
  read_angle(s, "sync_orientation_tolerance", &Reader::positive, c.sync_orientation_tolerance);
  s.read("grasp_position_tolerance_m", &Reader::positive, c.grasp_position_tolerance);
  read_angle(s, "grasp_orientation_tolerance", &Reader::positive, c.grasp_orientation_tolerance);
  s.read("grasp_velocity_tolerance_m_s", &Reader::positive, c.grasp_velocity_tolerance);
  read_in_units(s, "grasp_rate_tolerance_deg_s", kDeg, "grasp_rate_tolerance_rad_s", 1.0,
                &Reader::positive, c.grasp_rate_tolerance);
  s.read("timeout_s", &Reader::positive, c.timeout);
  s.read("lost_position_m", &Reader::positive, c.lost_position);
  read_angle(s, "lost_orientation", &Reader::positive, c.lost_orientation);
  s.read("limit_time_s", &Reader::positive, c.limit_time);
  s.read("predict", &Reader::boolean, c.predict);
  s.read("prediction_s", &Reader::nonnegative, c.prediction);
  read_in_units(s, "joint_deceleration_deg_s2", kDeg, "joint_deceleration_rad_s2", 1.0,
                &Reader::positive, c.joint_deceleration);
  s.read("detumble_torque_fraction", &Reader::nonnegative, c.detumble_torque_fraction);
  read_angle(s, "attitude_excursion_limit", &Reader::positive, c.attitude_excursion_limit);
  if (c.sync_position_tolerance < c.grasp_position_tolerance)
    s.fail(s.has("sync_position_tolerance_m") ? "sync_position_tolerance_m"
                                              : "grasp_position_tolerance_m",
           "the sync tolerance (" + num(c.sync_position_tolerance) +
               " m) must not be tighter than the grasp tolerance (" +
               num(c.grasp_position_tolerance) + " m)");
  if (c.lost_position <= c.sync_position_tolerance)
    s.fail(s.has("lost_position_m") ? "lost_position_m" : "sync_position_tolerance_m",
           "lost_position_m (" + num(c.lost_position) +
               " m) must be larger than the sync tolerance (" + num(c.sync_position_tolerance) +
               " m)");
}

void read_timing(const Section& top, Scenario& sc) {
  top.read("duration_s", &Reader::positive, sc.duration);
  top.read("control_period_s", &Reader::positive, sc.control_period);
  top.read("seed", &Reader::unsigned64, sc.seed);
}

// hardware_arm: the end effector whose joints the robot moves (the others are ideal).
void read_hardware_arm(const Section& top, Scenario& sc) {
  const Reader& rd = top.reader();
  sc.hardware_ee = -1;
  top.read("hardware_arm", [&](const YAML::Node& n, const std::string& p) {
    const std::string name = rd.nonempty_string(n, p);
    const Arm& arm = sc.system.arm;
    std::string names;
    for (int k = 0; k < arm.n_ee; ++k) {
      if (arm.end_effectors[k].name == name) sc.hardware_ee = k;
      names += (k ? ", " : "") + arm.end_effectors[k].name;
    }
    if (sc.hardware_ee < 0)
      rd.fail(n, p, "names no end effector of robot '" + sc.robot + "' (it has " + names + ")");
  });
}

// Values that are each valid alone but not together; reported at the key the file gave.
void check_cross_section(const Section& top, const Section& plant, const Section& testbed,
                         const Scenario& sc) {
  if (sc.control_period > sc.duration) {
    top.fail(top.has("control_period_s") ? "control_period_s" : "duration_s",
             "the control period (" + num(sc.control_period) + " s) is longer than the duration (" +
                 num(sc.duration) + " s)");
  }
  if (sc.testbed.kind == TestbedKind::Mujoco && sc.testbed.physics_step > sc.control_period) {
    testbed.fail("physics_step_s", "the MuJoCo step (" + num(sc.testbed.physics_step) +
                                       " s) must not be longer than the control period (" +
                                       num(sc.control_period) + " s)");
  }
  // The test-bed's friction is the iiwa 14's identification (mujoco/testbed.cpp).
  // A file arm with 7 joints is not therefore an iiwa: only the built-in robots get it.
  if (sc.testbed.kind == TestbedKind::Mujoco && sc.testbed.friction &&
      (sc.arm_source.kind != ArmSourceKind::Builtin || sc.system.arm.n != 7)) {
    testbed.fail("friction", "friction data exist for the built-in iiwa 14 robots only (its "
                             "identification), robot '" + sc.robot + "' is " +
                                 (sc.arm_source.kind != ArmSourceKind::Builtin
                                      ? std::string("from a file")
                                      : std::to_string(sc.system.arm.n) + " joints") +
                                 "; set testbed.friction: false");
  }
  const double nyquist = 0.5 / sc.control_period;
  if (sc.plant.derivative_cutoff_hz >= nyquist) {
    plant.fail("derivative_cutoff_hz",
               num(sc.plant.derivative_cutoff_hz) +
                   " Hz must be below the Nyquist frequency of the control loop, " + num(nyquist) +
                   " Hz (0 turns the filter off)");
  }
}

// A backstop for whatever the checks above let through; no file position is known here.
void check_system(const Reader& rd, const SystemModel& system) {
  try {
    validate(system);
  } catch (const ModelError& e) {
    const std::string m = e.what();
    rd.fail(YAML::Node(), m.rfind("satellite", 0) == 0 ? "satellite" : "robot", m);
  }
}

Scenario parse(const YAML::Node& root, const std::string& source) {
  Reader rd{source};
  const Section top(rd, root, "");
  Scenario sc = labelled_default(source);
  read_labels(top, sc);
  read_robot(top, sc);
  if (sc.arm_source.satellite_from_file()) {
    const Section sat = top.section("satellite");
    const bool urdf = sc.arm_source.kind == ArmSourceKind::UrdfTree;
    for (const std::string& k : known_keys("satellite"))
      if (sat.has(k))
        sat.fail(k, urdf ? "comes from the URDF: its root link is the spacecraft (root_is_spacecraft)"
                         : "comes from the MJCF: its top-level body is the spacecraft "
                           "(root_is_spacecraft)");
  } else {
    read_satellite(top.section("satellite"), sc.system.satellite);
  }
  read_initial(top.section("initial"), root, sc);
  read_controller(top.section("controller"), sc.system.arm, sc.controller);
  std::vector<std::string> ee_keys;
  for (int k = 0; k < sc.system.arm.n_ee; ++k) ee_keys.push_back(sc.system.arm.end_effectors[k].name);
  const Section desired(rd, top.get("desired"), "desired", "desired", ee_keys);
  read_desired(desired, sc);
  check_workspace(desired, sc);
  read_hardware_arm(top, sc);
  const Section plant = top.section("plant");
  read_plant(plant, sc.plant);
  const Section testbed = top.section("testbed");
  read_testbed(testbed, sc.testbed);
  if (testbed.has("robot")) {
    read_robot_model(testbed, "robot", sc.system.arm, sc.testbed.robot);
    if (sc.hardware_ee >= 0) testbed.fail("robot", "cannot be combined with hardware_arm (the test-bed plays that chain)");
  }
  read_fri(top.section("fri"), sc.fri);
  read_faults(top.section("faults"), sc.faults);
  read_output(top.section("output"), sc.output);
  if (top.has("target")) {
    if (top.at("target").IsNull()) top.fail("target", "must be a mapping (the target body's keys)");
    read_target(top.section("target"), sc.target_body);
  }
  if (top.has("capture")) {
    if (!sc.target_body.enabled) top.fail("capture", "needs a target: section (the body to capture)");
    read_capture(top.section("capture"), sc.capture);
  }
  read_timing(top, sc);
  if (top.has("emulation")) {
    if (top.at("emulation").IsNull())
      top.fail("emulation", "must be a mapping (the emulation's keys, e.g. controller: passive)");
    const Section em = top.section("emulation");
    double sensing_ms = 0.0, command_ms = 0.0;
    read_emulation(em, sc.system.arm, sc.emulation, sensing_ms, command_ms);
    sc.emulation.sensing_delay_cycles = delay_cycles(em, "sensing_delay_ms", sensing_ms, sc.control_period);
    sc.emulation.command_delay_cycles = delay_cycles(em, "command_delay_ms", command_ms, sc.control_period);
    if (sc.target_body.enabled) top.fail("emulation", "cannot be combined with a capture (target:)");
    if (sc.emulation.external == ExternalTorqueSource::WristWrench &&
        !(sc.testbed.kind == TestbedKind::Mujoco && sc.testbed.wrist_sensor))
      em.fail("external_torque", "wrist_wrench needs a robot with a wrist force/torque sensor: on the "
                                 "virtual test-bed testbed.kind: mujoco with testbed.wrist_sensor: true");
    // Torque mode (runtime/emulation_torque.hpp): the emulation's torques replace fri.joint_torque_Nm.
    if (sc.fri.command_mode == FriCommandMode::Wrench)
      em.fail("controller", "an emulation commands joints: fri.command_mode must be position or torque, not wrench");
    if (sc.fri.command_mode == FriCommandMode::Torque) {
      if (sc.emulation.external != ExternalTorqueSource::Robot && sc.emulation.external != ExternalTorqueSource::None)
        em.fail("external_torque",
                "must be fri (or none) with fri.command_mode: torque: the torque mode cancels the "
                "external torque on the robot, and spacehil's own estimate is one period behind, "
                "which makes the soft joint impedance unstable (docs/emulation.md)");
      if (sc.emulation.command_delay_cycles > 0)
        em.fail("command_delay_ms", "must be 0 with fri.command_mode: torque (the torques are not delayed)");
      if (std::any_of(sc.fri.joint_torque.begin(), sc.fri.joint_torque.end(), [](double t) { return t != 0.0; }))
        top.fail("fri", "joint_torque_Nm cannot be combined with an emulation: in torque mode the "
                        "emulation sends its own torques");
    }
  }
  read_trajectory(top.section("trajectory"), sc);
  if (sc.emulation.enabled && sc.trajectory.enabled)
    top.fail("trajectory", "cannot be combined with an emulation (emulation: moves the robot)");
  if (sc.testbed.mockup.moving && !sc.emulation.enabled)
    top.fail("testbed", "mockup.motion needs an emulation: section (the emulation moves the mock-up)");
  check_cross_section(top, plant, testbed, sc);
  check_system(rd, sc.system);
  return sc;
}

// ---- Writing -----------------------------------------------------------------------------

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          static const char* hex = "0123456789abcdef";
          out += "\\x";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string v3(const Vector3d& v) { return num_list(v.data(), 3); }
std::string m3(const Matrix3d& M) {
  std::string s = "[";
  for (int r = 0; r < 3; ++r) {
    const Vector3d row = M.row(r).transpose();
    s += (r ? ", " : "") + v3(row);
  }
  return s + "]";
}
const char* b(bool x) { return x ? "true" : "false"; }

// A text (a URDF document) as a YAML literal block indented by `indent` when it reads back
// exactly so, the log stays readable; otherwise quoted on one line.
std::string text_value(const std::string& t, const std::string& indent) {
  // Clip chomping keeps exactly one final newline; lines of blanks, trailing blanks, leading
  // blanks on the first line and control characters do not survive a literal block.
  bool literal =
      t.size() >= 2 && t.back() == '\n' && t[t.size() - 2] != '\n' && t[0] != ' ' && t[0] != '\t';
  for (std::size_t i = 0; literal && i < t.size(); ++i) {
    const auto c = static_cast<unsigned char>(t[i]);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) literal = false;
    if (c == '\n' && i > 0 && (t[i - 1] == ' ' || t[i - 1] == '\t')) literal = false;
  }
  if (!literal) return quoted(t);
  std::string out = "|\n";
  std::size_t start = 0;
  while (start < t.size()) {
    const std::size_t end = t.find('\n', start);
    if (end > start) out += indent;
    out += t.substr(start, end - start + 1);
    start = end + 1;
  }
  out.pop_back();  // the caller ends the line
  return out;
}

// Written back with its URDF document, so that a logged scenario reloads without the file.
void write_robot_model(std::ostream& o, const std::string& indent, const std::string& key, const RobotModelFile& m) {
  if (m.arm.n == 0) return;
  o << indent << key << ":\n" << indent << "  urdf_text: " << text_value(m.urdf_text, indent + "    ") << "\n"
    << indent << "  base_link: " << quoted(m.base_link) << "\n" << indent << "  tip_link: " << quoted(m.tip_link) << "\n";
}

// robot: a built-in name, or the whole description of a file arm (the URDF text itself, the DH
// table in SI units), which loads again without the files it came from.
void write_robot(std::ostringstream& o, const Scenario& s) {
  const ArmSource& a = s.arm_source;
  if (a.kind == ArmSourceKind::Builtin) {
    o << "robot: " << quoted(s.robot) << "\n";
    return;
  }
  o << "robot:\n";
  o << "  name: " << quoted(s.robot) << "\n";
  if (a.make_inertia_physical) o << "  make_inertia_physical: true\n";
  if (a.kind == ArmSourceKind::Urdf || a.kind == ArmSourceKind::UrdfTree ||
      a.kind == ArmSourceKind::Mjcf) {
    if (a.render_shapes != RenderShapes::Visual)
      o << "  render_shapes: "
        << (a.render_shapes == RenderShapes::Collision ? "collision" : "capsules") << "\n";
    if (!a.mesh_dir.empty()) o << "  mesh_dir: " << quoted(a.mesh_dir) << "\n";
  }
  if (a.kind == ArmSourceKind::Urdf) {
    o << "  base_link: " << quoted(a.base_link) << "\n";
    o << "  tip_link: " << quoted(a.tip_link) << "\n";
    o << "  urdf_text: " << text_value(a.urdf_text, "    ") << "\n";
  } else if (a.kind == ArmSourceKind::UrdfTree) {
    o << "  root_is_spacecraft: true\n";
    const Arm& arm = s.system.arm;
    o << "  end_effectors: [";
    for (int k = 0; k < arm.n_ee; ++k) o << (k ? ", " : "") << quoted(arm.end_effectors[k].name);
    o << "]\n";
    o << "  urdf_text: " << text_value(a.urdf_text, "    ") << "\n";
  } else if (a.kind == ArmSourceKind::Mjcf) {
    o << "  root_is_spacecraft: " << (a.root_is_spacecraft ? "true" : "false") << "\n";
    const Arm& arm = s.system.arm;
    o << "  end_effectors: [";
    for (int k = 0; k < arm.n_ee; ++k) o << (k ? ", " : "") << quoted(arm.end_effectors[k].name);
    o << "]\n";
    o << "  mjcf_text: " << text_value(a.mjcf_text, "    ") << "\n";
  } else {
    const DhArmSpec& d = a.dh;
    o << "  dh:\n";
    o << "    convention: " << (d.convention == DhConvention::Standard ? "standard" : "modified")
      << "\n";
    o << "    inertia_frame: "
      << (d.inertia_frame == InertiaFrame::DhLinkFrame ? "dh_link" : "joint") << "\n";
    o << "    rows:\n";
    for (std::size_t i = 0; i < d.rows.size(); ++i) {
      const DhRow& r = d.rows[i];
      const RigidBodyInertia& in = d.inertias[i];
      o << "      - a_m: " << num(r.a) << "\n";
      o << "        alpha_rad: " << num(r.alpha) << "\n";
      o << "        d_m: " << num(r.d) << "\n";
      o << "        theta_offset_rad: " << num(r.theta_offset) << "\n";
      o << "        mass_kg: " << num(in.mass) << "\n";
      o << "        com_m: " << v3(in.com_F) << "\n";
      o << "        inertia_kgm2: " << m3(in.I_com_F) << "\n";
      const JointLimits lim = i < d.limits.size() ? d.limits[i] : JointLimits{};
      if (std::isfinite(lim.position_min) && std::isfinite(lim.position_max))
        o << "        position_limits_rad: [" << num(lim.position_min) << ", "
          << num(lim.position_max) << "]\n";
      if (std::isfinite(lim.velocity_max))
        o << "        velocity_limit_rad_s: " << num(lim.velocity_max) << "\n";
      if (std::isfinite(lim.torque_max))
        o << "        torque_limit_Nm: " << num(lim.torque_max) << "\n";
    }
    o << "    flange_to_ee:\n";
    o << "      p_m: " << v3(d.p_flange_ee) << "\n";
    o << "      rotation_matrix: " << m3(d.R_flange_ee) << "\n";
  }
  o << "  controller_joint_sign: "
    << num_list(a.controller_joint_sign.data(), static_cast<int>(a.controller_joint_sign.size()))
    << "\n";
  if (!a.controller_joint_order.empty()) {
    const Arm& arm = s.system.arm;
    // By name when the names identify the joints (what a user writes), else by number.
    bool by_name = true;
    for (int i = 0; i < arm.n; ++i) {
      const std::string& name = arm.links[i].joint_name;
      by_name = by_name && !name.empty() && name.find_first_not_of("+-0123456789") != std::string::npos;
      for (int j = 0; j < i; ++j) by_name = by_name && arm.links[j].joint_name != name;
    }
    o << "  controller_joint_order: [";
    for (std::size_t k = 0; k < a.controller_joint_order.size(); ++k) {
      const int j = a.controller_joint_order[k];
      o << (k ? ", " : "");
      if (by_name) o << quoted(arm.links[j].joint_name);
      else o << j + 1;
    }
    o << "]\n";
  }
}

}  // namespace

ScenarioError::ScenarioError(std::string source, int line, int column, std::string key,
                             std::string reason)
    : std::runtime_error(format_error(source, line, column, key, reason)),
      source_(std::move(source)),
      key_(std::move(key)),
      reason_(std::move(reason)),
      line_(line),
      column_(column) {}

Scenario load_scenario_string(const std::string& yaml, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    const int column = e.mark.column >= 0 ? e.mark.column + 1 : 0;
    throw ScenarioError(source_name, line, column, "", "YAML syntax error: " + e.msg);
  }
  return parse(root, source_name);
}

Scenario load_scenario_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, 0, 0, "", "cannot open the scenario file");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, 0, "", "cannot read the scenario file");
  return load_scenario_string(os.str(), path);
}

std::string scenario_to_yaml(const Scenario& s) {
  std::ostringstream o;
  const Satellite& sat = s.system.satellite;
  const ControllerOptions& c = s.controller;
  const TestbedOptions& t = s.testbed;
  const FaultOptions& f = s.faults;
  o << "# spacehil scenario (complete; SI units, radians, rotation matrices R_A_B)\n";
  o << "# source: " << (s.source.empty() ? "<unknown>" : s.source) << "\n";
  o << "name: " << quoted(s.name) << "\n";
  o << "description: " << quoted(s.description) << "\n";
  write_robot(o, s);
  if (s.hardware_ee >= 0)
    o << "hardware_arm: " << quoted(s.system.arm.end_effectors[s.hardware_ee].name) << "\n";
  if (!s.arm_source.satellite_from_file()) {  // else the file's root body
    o << "satellite:\n";
    o << "  mass_kg: " << num(sat.mass) << "\n";
    o << "  inertia_kgm2: " << m3(sat.I_com_sat) << "\n";
    o << "  r_q_m: " << v3(sat.r_q_sat) << "\n";
    o << "  mount_rotation_matrix: " << m3(sat.R_sat_base) << "\n";
  }
  o << "initial:\n";
  o << "  theta_rad: " << num_list(s.theta_initial.data(), static_cast<int>(s.theta_initial.size()))
    << "\n";
  o << "  r_s_m: " << v3(s.satellite_initial.r_s_ine) << "\n";
  o << "  R_s_matrix: " << m3(s.satellite_initial.R_ine_sat) << "\n";
  o << "desired:\n";
  o << "  r_ee_m: " << v3(s.r_ee_desired_ine) << "\n";
  o << "  R_ee_matrix: " << m3(s.R_ine_ee_desired) << "\n";
  const Arm& arm = s.system.arm;
  for (int k = 1; k < arm.n_ee; ++k) {
    const EndEffectorTarget target = s.target(k);
    o << "  " << quoted(arm.end_effectors[k].name) << ":\n";
    o << "    r_ee_m: " << v3(target.r_ee_des_ine) << "\n";
    o << "    R_ee_matrix: " << m3(target.R_ine_ee_des) << "\n";
  }
  o << "controller:\n";
  o << "  end_effectors: [";
  for (int slot = 0; slot < c.task_n_ee; ++slot)
    o << (slot ? ", " : "")
      << quoted(arm.end_effectors[c.task_ee[static_cast<std::size_t>(slot)]].name);
  o << "]\n";
  o << "  joints: all\n";
  o << "  hold_joints: [";
  for (int i = 0, first = 1; i < arm.n; ++i)
    if (!(c.active_joints >> i & 1u)) {
      o << (first ? "" : ", ") << quoted(arm.links[i].joint_name);
      first = 0;
    }
  o << "]\n";
  o << "  K_v: " << v3(c.K_v) << "\n";
  o << "  K_omega: " << v3(c.K_omega) << "\n";
  o << "  K_i_v: " << v3(c.K_i_v) << "\n";
  o << "  K_i_omega: " << v3(c.K_i_omega) << "\n";
  o << "  K_d_v: " << v3(c.K_d_v) << "\n";
  o << "  K_d_omega: " << v3(c.K_d_omega) << "\n";
  o << "  orientation_error: "
    << (c.orientation_error == OrientationError::EulerZyx ? "euler_zyx" : "rotation_matrix")
    << "\n";
  o << "  pseudo_inverse: " << (c.pseudo_inverse == PseudoInverse::Exact ? "exact" : "damped")
    << "\n";
  o << "  dls_epsilon: " << num(c.dls_epsilon) << "\n";
  o << "  dls_lambda_max: " << num(c.dls_lambda_max) << "\n";
  o << "  velocity_limit_fraction: " << num(c.velocity_limit_fraction) << "\n";
  o << "  joint_limit_margin_rad: " << num(c.joint_limit_margin) << "\n";
  o << "  integral_limit: " << num(c.integral_limit) << "\n";
  o << "plant:\n";
  o << "  derivative_cutoff_hz: " << num(s.plant.derivative_cutoff_hz) << "\n";
  o << "  integration_substeps: " << s.plant.integration_substeps << "\n";
  o << "testbed:\n";
  o << "  kind: " << (t.kind == TestbedKind::Ideal ? "ideal" : "mujoco") << "\n";
  o << "  physics_step_s: " << num(t.physics_step) << "\n";
  o << "  servo_stiffness: " << num(t.servo_stiffness) << "\n";
  o << "  servo_damping_ratio: " << num(t.servo_damping_ratio) << "\n";
  o << "  torque_limits: " << b(t.torque_limits) << "\n";
  o << "  velocity_limits: " << b(t.velocity_limits) << "\n";
  o << "  encoder_noise_std_rad: " << num(t.encoder_noise_std) << "\n";
  o << "  encoder_resolution_rad: " << num(t.encoder_resolution) << "\n";
  o << "  torque_noise_std_Nm: " << num(t.torque_noise_std) << "\n";
  o << "  friction: " << b(t.friction) << "\n";
  if (t.wrist_sensor) o << "  wrist_sensor: true\n";
  write_robot_model(o, "  ", "robot", t.robot);
  o << "  gravity_m_s2: " << v3(t.gravity_world) << "\n";
  o << "  base_rotation_matrix: " << m3(t.R_world_base) << "\n";
  if (t.mockup.enabled) {
    o << "  mockup:\n";
    o << "    center_m: " << v3(t.mockup.center_base) << "\n";
    o << "    half_extents_m: " << v3(t.mockup.half_extents) << "\n";
    o << "    rotation_matrix: " << m3(t.mockup.R_base_box) << "\n";
    o << "    tip_radius_m: " << num(t.mockup.tip_radius) << "\n";
    o << "    stiffness_N_m: " << num(t.mockup.stiffness) << "\n";
    o << "    damping_Ns_m: " << num(t.mockup.damping) << "\n";
    o << "    friction_mu: " << num(t.mockup.friction) << "\n";
    o << "    friction_damping_Ns_m: " << num(t.mockup.friction_damping) << "\n";
    if (t.mockup.moving) {
      o << "    motion:\n";
      o << "      velocity_m_s: " << v3(t.mockup.velocity_base) << "\n";
      o << "      omega_rad_s: " << v3(t.mockup.omega_base) << "\n";
      o << "      inertia_kg_m2: " << v3(t.mockup.inertia_principal) << "\n";
      if (t.mockup.reactive) o << "      reactive: true\n      mass_kg: " << num(t.mockup.mass) << "\n";
    }
  }
  const FriOptions& fr = s.fri;
  o << "fri:\n";
  o << "  send_period_ms: " << fr.send_period_ms << "\n";
  o << "  receive_multiplier: " << fr.receive_multiplier << "\n";
  o << "  client_port: " << fr.client_port << "\n";
  o << "  receive_timeout_s: " << num(fr.receive_timeout) << "\n";
  o << "  connect_timeout_s: " << num(fr.connect_timeout) << "\n";
  o << "  max_step_rad: " << num(fr.max_step) << "\n";
  o << "  joint_limit_margin_rad: " << num(fr.joint_limit_margin) << "\n";
  o << "  command_mode: "
    << (fr.command_mode == FriCommandMode::Torque ? "torque" : fr.command_mode == FriCommandMode::Wrench ? "wrench" : "position")
    << "\n";
  if (fr.command_mode == FriCommandMode::Torque)
    o << "  joint_torque_Nm: " << num_list(fr.joint_torque.data(), 7) << "\n";
  if (fr.command_mode == FriCommandMode::Wrench) o << "  wrench_N_Nm: " << num_list(fr.wrench.data(), 6) << "\n";
  if (!fr.transformations.empty()) {
    o << "  transformations:\n";
    for (const FriFrame& frame : fr.transformations)
      o << "    - {name: " << std::quoted(frame.name) << ", translation_m: " << v3(frame.translation)
        << ", rotation_matrix: " << m3(frame.rotation) << "}\n";
  }
  o << "faults:\n";
  o << "  profile: " << (f.profile == FaultProfile::None ? "none" : "paper") << "\n";
  o << "  command_delay_cycles: " << f.command_delay_cycles << "\n";
  o << "  command_delay_jitter_cycles: " << f.command_delay_jitter_cycles << "\n";
  o << "  drop_probability: " << num(f.drop_probability) << "\n";
  o << "  long_iteration_probability: " << num(f.long_iteration_probability) << "\n";
  o << "  long_iteration_min_s: " << num(f.long_iteration_min) << "\n";
  o << "  long_iteration_max_s: " << num(f.long_iteration_max) << "\n";
  o << "output:\n";
  o << "  directory: " << quoted(s.output.directory) << "\n";
  o << "  log_every: " << s.output.log_every << "\n";
  if (s.target_body.enabled) {
    const TargetOptions& tg = s.target_body;
    const CaptureOptions& cp = s.capture;
    o << "target:\n";
    o << "  mass_kg: " << num(tg.mass) << "\n";
    o << "  inertia_kgm2: " << m3(tg.I_com_body) << "\n";
    o << "  r_m: " << v3(tg.r_ine) << "\n";
    o << "  R_matrix: " << m3(tg.R_ine_body) << "\n";
    o << "  v_m_s: " << v3(tg.v_ine) << "\n";
    o << "  omega_rad_s: " << v3(tg.omega_body) << "\n";
    o << "  fixture:\n";
    o << "    r_m: " << v3(tg.r_body_fixture) << "\n";
    o << "    R_matrix: " << m3(tg.R_body_fixture) << "\n";
    o << "  half_extents_m: " << v3(tg.half_extents) << "\n";
    o << "  max_step_s: " << num(tg.max_step) << "\n";
    o << "capture:\n";
    o << "  standoff_m: " << num(cp.standoff) << "\n";
    o << "  approach_speed_m_s: " << num(cp.approach_speed) << "\n";
    o << "  sync_time_s: " << num(cp.sync_time) << "\n";
    o << "  sync_position_tolerance_m: " << num(cp.sync_position_tolerance) << "\n";
    o << "  sync_orientation_tolerance_rad: " << num(cp.sync_orientation_tolerance) << "\n";
    o << "  grasp_position_tolerance_m: " << num(cp.grasp_position_tolerance) << "\n";
    o << "  grasp_orientation_tolerance_rad: " << num(cp.grasp_orientation_tolerance) << "\n";
    o << "  grasp_velocity_tolerance_m_s: " << num(cp.grasp_velocity_tolerance) << "\n";
    o << "  grasp_rate_tolerance_rad_s: " << num(cp.grasp_rate_tolerance) << "\n";
    o << "  timeout_s: " << num(cp.timeout) << "\n";
    o << "  lost_position_m: " << num(cp.lost_position) << "\n";
    o << "  lost_orientation_rad: " << num(cp.lost_orientation) << "\n";
    o << "  limit_time_s: " << num(cp.limit_time) << "\n";
    o << "  predict: " << b(cp.predict) << "\n";
    if (cp.prediction >= 0.0) o << "  prediction_s: " << num(cp.prediction) << "\n";
    o << "  joint_deceleration_rad_s2: " << num(cp.joint_deceleration) << "\n";
    o << "  detumble_torque_fraction: " << num(cp.detumble_torque_fraction) << "\n";
    o << "  attitude_excursion_limit_rad: " << num(cp.attitude_excursion_limit) << "\n";
  }
  if (s.emulation.enabled) {
    const EmulationOptions& e = s.emulation;
    auto name_of = [](auto v, std::initializer_list<std::pair<decltype(v), const char*>> names) {
      for (const auto& [k, n] : names)
        if (k == v) return n;
      return "?";
    };
    o << "emulation:\n";
    o << "  controller: "
      << name_of(e.controller, {{EmulationController::Passive, "passive"},
                                {EmulationController::JacobianTranspose, "jt"}})
      << "\n";
    o << "  K_position_N_m: " << num(e.K_position) << "\n";
    o << "  K_orientation_Nm_rad: " << num(e.K_orientation) << "\n";
    o << "  D_position_Ns_m: " << num(e.D_position) << "\n";
    o << "  D_orientation_Nms_rad: " << num(e.D_orientation) << "\n";
    o << "  joint_damping_Nms_rad: " << num(e.joint_damping) << "\n";
    o << "  integrator: " << (e.integrator == FixedStepMethod::Rk4 ? "rk4" : "ode3") << "\n";
    o << "  substeps: " << e.substeps << "\n";
    if (e.dtheta_initial.size() > 0)
      o << "  dtheta_initial_rad_s: "
        << num_list(e.dtheta_initial.data(), static_cast<int>(e.dtheta_initial.size())) << "\n";
    o << "  external_torque: "
      << name_of(e.external, {{ExternalTorqueSource::None, "none"},
                              {ExternalTorqueSource::Sensors, "sensors"},
                              {ExternalTorqueSource::WristWrench, "wrist_wrench"},
                              {ExternalTorqueSource::Robot, "fri"}})
      << "\n";
    o << "  compensation: "
      << (e.compensation == GravityCompensation::Gravity ? "gravity" : "dynamics") << "\n";
    o << "  external_cutoff_hz: " << num(e.external_cutoff_hz) << "\n";
    o << "  sensing_delay_ms: " << num(e.sensing_delay_cycles * s.control_period * 1e3) << "\n";
    o << "  command_delay_ms: " << num(e.command_delay_cycles * s.control_period * 1e3) << "\n";
    o << "  passivity: "
      << name_of(e.passivity, {{PassivityMode::Off, "off"},
                               {PassivityMode::Observer, "observer"},
                               {PassivityMode::ObserverController, "controller"}})
      << "\n";
    o << "  torque_limit_fraction: " << num(e.torque_limit_fraction) << "\n";
    o << "  velocity_limit_fraction: " << num(e.velocity_limit_fraction) << "\n";
    if (std::isfinite(e.workspace_radius))
      o << "  workspace_radius_m: " << num(e.workspace_radius) << "\n";
    o << "  setpoint_correction_hz: " << num(e.setpoint_correction_hz) << "\n";
    write_robot_model(o, "  ", "compensation_model", e.compensation_model);
    o << "  satellite_reaction: "
      << name_of(e.satellite_reaction, {{SatelliteReaction::Auto, "auto"}, {SatelliteReaction::On, "on"},
                                        {SatelliteReaction::Off, "off"}})
      << "\n";
    o << "  predictor: " << (e.predictor ? "on" : "off") << "\n";
    o << "  predictor_stiffness_N_m: " << num(e.predictor_stiffness) << "\n";
    o << "  predictor_min_force_N: " << num(e.predictor_min_force) << "\n";
  }
  o << "duration_s: " << num(s.duration) << "\n";
  o << "control_period_s: " << num(s.control_period) << "\n";
  o << "seed: " << s.seed << "\n";
  if (s.trajectory.enabled) {
    const JointTrajectory& tr = s.trajectory;
    const int n = static_cast<int>(tr.q0.size());
    o << "trajectory:\n  kind: fourier\n  period_s: " << num(tr.period) << "\n";
    o << "  q0_rad: " << num_list(tr.q0.data(), n) << "\n";
    for (const char* key : {"a_rad_s", "b_rad_s"}) {
      o << "  " << key << ":\n";
      for (int j = 0; j < n; ++j) {
        std::vector<double> row;
        for (int l = 0; l < tr.harmonics(); ++l) row.push_back((key[0] == 'a' ? tr.a : tr.b)(j, l));
        o << "    - " << num_list(row.data(), tr.harmonics()) << "\n";
      }
    }
  }
  return o.str();
}

}  // namespace spacehil::io
