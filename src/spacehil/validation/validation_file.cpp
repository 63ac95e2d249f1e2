// HDF5 output of the validation (layout: docs/validation_h5.md).
#include <chrono>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "spacehil/io/hdf5_id.hpp"
#include "spacehil/validation/validate_run.hpp"
#include "spacehil/util/clock.hpp"

#ifndef SPACEHIL_VERSION
#define SPACEHIL_VERSION "0.1.0"
#endif

namespace spacehil::validation {
namespace {

using io::detail::Id;

class Writer {
 public:
  explicit Writer(const std::string& path)
      : path_(path), file_(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) {
    if (!file_.ok()) throw std::runtime_error("cannot create '" + path + "'");
  }
  void close() {
    if (H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) < 0) fail("flush");
    file_.reset();
  }

  void group(const std::string& name) {
    Id g(H5Gcreate2(file_.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    if (!g.ok()) fail("group " + name);
  }
  // Row-major [rows x cols] (cols = 0: 1-D).
  void dataset(const std::string& name, const double* data, hsize_t rows, hsize_t cols,
               const std::string& unit, const std::string& description,
               const std::string& columns = "") {
    const hsize_t dims[2] = {rows, cols};
    Id space(H5Screate_simple(cols ? 2 : 1, dims, nullptr));
    Id dcpl(H5Pcreate(H5P_DATASET_CREATE));
    if (rows > 0) {  // compressed chunks: the file stays small next to the log
      const hsize_t chunk[2] = {std::min<hsize_t>(rows, 4096), cols ? cols : 1};
      H5Pset_chunk(dcpl.get(), cols ? 2 : 1, chunk);
      H5Pset_deflate(dcpl.get(), 4);
    }
    Id ds(H5Dcreate2(file_.get(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(),
                     H5P_DEFAULT));
    if (!ds.ok()) fail("dataset " + name);
    if (rows > 0 && H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      fail("dataset " + name);
    attribute(ds.get(), "unit", unit);
    attribute(ds.get(), "description", description);
    if (!columns.empty()) attribute(ds.get(), "columns", columns);
  }
  void matrix(const std::string& name, const Eigen::MatrixXd& m, const std::string& unit,
              const std::string& description, const std::string& columns = "") {
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
    dataset(name, rm.data(), static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols()), unit,
            description, columns);
  }
  void vector(const std::string& name, const std::vector<double>& v, const std::string& unit,
              const std::string& description) {
    dataset(name, v.data(), v.size(), 0, unit, description);
  }
  void root_attribute(const std::string& name, const std::string& value) {
    attribute(file_.get(), name, value);
  }

 private:
  void attribute(hid_t obj, const std::string& name, const std::string& value) {
    Id type(H5Tcopy(H5T_C_S1));
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    Id space(H5Screate(H5S_SCALAR));
    Id a(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
    const char* s = value.c_str();
    if (!a.ok() || H5Awrite(a.get(), type.get(), &s) < 0) fail("attribute " + name);
  }
  [[noreturn]] void fail(const std::string& what) {
    throw std::runtime_error("writing '" + path_ + "': cannot write " + what);
  }
  std::string path_;
  Id file_;
};

std::string joint_columns(int n) {
  std::string c;
  for (int j = 1; j <= n; ++j) c += (j > 1 ? "," : "") + std::string("joint_") + std::to_string(j);
  return c;
}

void write_series(Writer& w, const std::string& g, const FreeFloatingSeries& s, int n, const char* what) {
  w.group(g);
  const std::string jc = joint_columns(n);
  w.matrix(g + "/theta", s.theta, "rad", std::string("joint angles, ") + what, jc);
  w.matrix(g + "/r_ee_ine", s.r_ee_ine, "m", std::string("end-effector position in Pi_ine, ") + what, "x,y,z");
  w.matrix(g + "/Theta_ee_ine", s.Theta_ee_ine, "rad",
           std::string("end-effector ZYX Euler angles [psi_z, theta_y, phi_x] in Pi_ine, ") + what, "z,y,x");
  w.matrix(g + "/r_s_ine", s.r_s_ine, "m", std::string("satellite CoM position in Pi_ine, ") + what, "x,y,z");
  w.matrix(g + "/Theta_s_ine", s.Theta_s_ine, "rad", std::string("satellite ZYX Euler angles, ") + what, "z,y,x");
}

// g/end_effectors/<name>/{r_ee_ine, Theta_ee_ine} of every end effector of the series.
void write_end_effectors(Writer& w, const std::string& g, const FreeFloatingSeries& s,
                         const std::vector<std::string>& names, const char* what) {
  if (s.ees.empty()) return;
  w.group(g + "/end_effectors");
  for (std::size_t e = 0; e < s.ees.size(); ++e) {
    const std::string ge = g + "/end_effectors/" + names[e];
    w.group(ge);
    w.matrix(ge + "/r_ee_ine", s.ees[e].r_ee_ine, "m",
             "position of end effector " + names[e] + " in Pi_ine, " + what, "x,y,z");
    w.matrix(ge + "/Theta_ee_ine", s.ees[e].Theta_ee_ine, "rad",
             "ZYX Euler angles of end effector " + names[e] + " in Pi_ine, " + what, "z,y,x");
  }
}

void write_comparison(Writer& w, const std::string& g, const ComparisonSet& c, int n,
                      const std::vector<std::string>& ee_names) {
  w.group(g);
  w.vector(g + "/t", c.sim.sim.t, "s", "simulation grid (fixed step, Bogacki-Shampine 3)");
  w.matrix(g + "/tau_drive", c.sim.tau_drive, "N m", "eq. 4 driving joint torques of the free-floating system",
           joint_columns(n));
  w.matrix(g + "/momentum", c.sim.momentum, "kg m/s (1-3), kg m^2/s (4-6)",
           "total momentum of the simulated state about the satellite CoM (conservation check: zero)",
           "P_x,P_y,P_z,L_x,L_y,L_z");
  write_series(w, g + "/sim", c.sim.sim, n, "open-loop MuJoCo simulation");
  write_series(w, g + "/hil", c.hil, n, "HIL log resampled on the simulation grid");
  write_series(w, g + "/diff", c.diff, n, "simulation - HIL (Euler differences wrapped to (-pi, pi])");
  w.vector(g + "/diff/ee_rotation_angle", c.ee_rotation_angle, "rad",
           "angle of R_sim^T R_hil of the end effector");
  w.vector(g + "/diff/s_rotation_angle", c.s_rotation_angle, "rad", "angle of R_sim^T R_hil of the satellite");
  if (c.diff.ees.empty()) return;
  write_end_effectors(w, g + "/sim", c.sim.sim, ee_names, "open-loop MuJoCo simulation");
  write_end_effectors(w, g + "/hil", c.hil, ee_names, "HIL log resampled on the simulation grid");
  write_end_effectors(w, g + "/diff", c.diff, ee_names, "simulation - HIL (Euler differences wrapped)");
  for (std::size_t e = 0; e < c.diff.ees.size(); ++e)
    w.vector(g + "/diff/end_effectors/" + ee_names[e] + "/ee_rotation_angle", c.ees_rotation_angle[e], "rad",
             "angle of R_sim^T R_hil of end effector " + ee_names[e]);
}

}  // namespace

void write_validation_file(const ValidationResult& r, const std::string& path) {
  const std::string tmp = path + ".tmp";
  const int n = static_cast<int>(r.theta_measured.cols());
  const std::string jc = joint_columns(n);
  {
    Writer w(tmp);
    w.root_attribute("spacehil_version", SPACEHIL_VERSION);
    w.root_attribute("source_log", r.source_log);
    w.root_attribute("created_utc", utc_timestamp());
    w.root_attribute("scenario_name", r.scenario_name);
    w.root_attribute("summary_json", r.summary_json);
    w.root_attribute("approximation_default", "smoothing_spline");

    w.group("/approximation");
    w.vector("/approximation/t", r.t_log, "s", "log sample times");
    w.matrix("/approximation/theta_measured", r.theta_measured, "rad", "measured joint angles (the log)", jc);
    w.vector("/approximation/noise_sigma", r.noise_sigma, "rad", "measurement noise per joint (estimated or given)");
    const struct {
      const char* name;
      const Eigen::MatrixXd *th, *dth, *ddth, *err;
      const char* what;
    } approx[] = {{"polynomial", &r.poly_theta, &r.poly_dtheta, &r.poly_ddtheta, &r.poly_error,
                   "5th-order least-squares polynomial (the paper's)"},
                  {"spline", &r.spline_theta, &r.spline_dtheta, &r.spline_ddtheta, &r.spline_error,
                   "cubic smoothing spline, lambda from the noise (default)"}};
    for (const auto& a : approx) {
      const std::string g = std::string("/approximation/") + a.name;
      w.group(g);
      w.matrix(g + "/theta", *a.th, "rad", a.what, jc);
      w.matrix(g + "/dtheta", *a.dth, "rad/s", std::string("first derivative, ") + a.what, jc);
      w.matrix(g + "/ddtheta", *a.ddth, "rad/s^2", std::string("second derivative, ") + a.what, jc);
      w.matrix(g + "/error", *a.err, "rad", "approximation - measurement", jc);
    }
    w.vector("/approximation/spline/lambda", r.spline_lambda, "s^3", "smoothing parameter per joint");
    w.group("/approximation/spline_simulation");
    w.matrix("/approximation/spline_simulation/theta", r.sim_spline_theta, "rad",
             "smoothing spline with the simulation step's smoothing floor (the simulation's input)", jc);
    w.matrix("/approximation/spline_simulation/error", r.sim_spline_error, "rad", "approximation - measurement", jc);
    w.vector("/approximation/spline_simulation/lambda", r.sim_spline_lambda, "s^3", "smoothing parameter per joint");
    w.root_attribute("simulation_cutoff_hz", std::to_string(r.sim_cutoff_hz));
    w.root_attribute("spline_pad_mode", r.pad_mode);

    std::vector<std::string> ee_names;  // HDF5 names: the model's end effectors
    for (int e = 0; e < r.scenario.system.arm.n_ee; ++e)
      ee_names.push_back(r.scenario.system.arm.end_effectors[static_cast<std::size_t>(e)].name);
    if (!r.free_floating.diff.ees.empty()) {
      std::string list;
      for (const std::string& e : ee_names) list += (list.empty() ? "" : ",") + e;
      w.root_attribute("end_effectors", list);
      w.root_attribute("logged_end_effector",
                       ee_names[static_cast<std::size_t>(r.scenario.controller.task_ee[0])]);
    }
    write_comparison(w, "/free_floating", r.free_floating, n, ee_names);
    if (r.free_floating_polynomial)
      write_comparison(w, "/free_floating_polynomial", *r.free_floating_polynomial, n, ee_names);

    if (r.emulation) {
      const EmulationComparison& e = *r.emulation;
      const std::string g = "/emulation_reference";
      w.group(g);
      w.vector(g + "/t", e.t, "s", "emulated time of the compared log records: cycle x period (every record)");
      w.matrix(g + "/theta_emulated", e.theta_emulated, "rad", "the log's emulated joint angles", jc);
      w.matrix(g + "/theta_pure", e.theta_pure, "rad",
               "joint angles of the pure MuJoCo simulation of the system in microgravity", jc);
      w.matrix(g + "/r_ee_emulated_ine", e.r_ee_emulated_ine, "m", "the log's r_ee_ine", "x,y,z");
      w.matrix(g + "/r_ee_pure_ine", e.r_ee_pure_ine, "m", "end effector of the pure simulation, Pi_ine", "x,y,z");
      w.vector(g + "/ee_distance", e.ee_distance, "m", "|r_ee_emulated_ine - r_ee_pure_ine|");
      w.vector(g + "/joint_error", e.joint_error, "rad", "max over the joints of |theta_emulated - theta_pure|");
      w.vector(g + "/satellite_distance", e.satellite_distance, "m", "|r_s_ine emulated - pure|");
      w.vector(g + "/normal_force_pure", e.normal_force_pure, "N", "contact normal force of the pure simulation");
      w.vector(g + "/penetration_pure", e.penetration_pure, "m", "contact penetration of the pure simulation");
      w.vector(g + "/kinetic_energy_emulated", e.kinetic_energy_emulated, "J", "the log's emulation_kinetic_energy");
      w.vector(g + "/kinetic_energy_pure", e.kinetic_energy_pure, "J", "kinetic energy of the pure simulation");
    }
    w.group("/torque");
    const TorqueAnalysis& t = r.torque;
    w.vector("/torque/t", t.t, "s", "log sample times");
    w.matrix("/torque/tau_id", t.tau_id, "N m", "fixed-base arm in gravity, our RNEA on the spline trajectory", jc);
    w.matrix("/torque/tau_mujoco", t.tau_mujoco, "N m", "the same by MuJoCo mj_inverse (cross-check)", jc);
    w.matrix("/torque/tau_measured", t.tau_measured, "N m", "measured net joint torques (the log)", jc);
    w.matrix("/torque/diff", t.diff, "N m", "tau_measured - tau_id", jc);
    if (t.tau_id_friction) {
      w.matrix("/torque/tau_id_friction", *t.tau_id_friction, "N m", "tau_id + viscous and static friction", jc);
      w.matrix("/torque/diff_friction", *t.diff_friction, "N m", "tau_measured - tau_id_friction", jc);
    }
    w.vector("/torque/period", r.period, "s", "loop period (the log)");
    w.vector("/torque/compute_time", r.compute_time, "s", "model plant compute time (the log)");
    w.vector("/torque/long_iteration_t", t.long_iteration_t, "s", "end times of long loop iterations");
    w.group("/torque/peaks");
    std::vector<double> pt, pj, pv, pn;
    for (const auto& p : t.peaks) {
      pt.push_back(p.t);
      pj.push_back(p.joint);
      pv.push_back(p.value);
      pn.push_back(p.near_long_iteration ? 1.0 : 0.0);
    }
    w.vector("/torque/peaks/t", pt, "s", "time of each torque-difference peak");
    w.vector("/torque/peaks/joint", pj, "1", "joint index 1..n");
    w.vector("/torque/peaks/value", pv, "N m", "difference at the peak");
    w.vector("/torque/peaks/near_long_iteration", pn, "1", "1 if a long loop iteration explains it");
    w.close();
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

}  // namespace spacehil::validation
