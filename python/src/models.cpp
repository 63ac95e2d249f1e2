// spacehil.Model: the model quantities of `spacehil model` (paper eqs. 1-12) as numpy arrays,
// computed by the same core calls (io/model_report.cpp is the reference of what each key is).
#include <cmath>
#include <numbers>

#include "bindings.hpp"
#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/io/model_report.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/util/clock.hpp"

namespace spacehil::python {
namespace {

constexpr double kStandardGravity = 9.80665;  // m/s^2, the CLI's G_fixed_base

// The free-floating system in orbit (gravity zero) and the same arm fixed upright on the ground in
// standard gravity, with one workspace each. Not thread-safe: every call holds the GIL.
class Model {
 public:
  Model(SystemModel system, io::ModelReportRequest defaults, bool from_scenario)
      : system_(std::move(system)), defaults_(std::move(defaults)), from_scenario_(from_scenario),
        d_(system_), dg_(ground_of(system_)), ground_(ground_of(system_)) {
    system_.gravity_ine.setZero();
    validate(system_);
    validate(ground_);
  }

  static FixedBaseModel ground_of(const SystemModel& s) {
    FixedBaseModel g;
    g.arm = s.arm;
    g.gravity_ine = Vector3d(0.0, 0.0, -kStandardGravity);
    return g;
  }

  static Model builtin(const std::string& robot) {
    SystemModel s;
    s.arm = io::robot_by_name(robot);
    s.satellite = builtin::paper_satellite();
    return Model(std::move(s), io::default_model_report_request(robot), false);
  }

  static Model from_scenario(const Scenario& sc) {
    return Model(sc.system, io::model_report_request(sc), true);
  }

  int n() const { return system_.arm.n; }
  int n_ee() const { return system_.arm.n_ee; }
  const SystemModel& system() const { return system_; }
  const io::ModelReportRequest& defaults() const { return defaults_; }

  VectorJ theta(const Arr& a) const { return VectorJ(values("theta_m", a, n())); }
  VectorJ theta(const RefVec& v) const { return sized<VectorJ>("theta_m", v, n()); }
  VectorV qv(const char* name, const Arr& a) const { return VectorV(values(name, a, 6 + n())); }
  int ee(int k) const {
    if (k < 0 || k >= n_ee())
      throw py::index_error("ee: end effector " + std::to_string(k) + " of " +
                            std::to_string(n_ee()));
    return k;
  }

  // Eqs. 5-8 at one state: FK, J_s, J_m, H2, H3, J_d of every end effector.
  const Data& plant(const Arr& theta_m, const OptArr& r_s, const OptArr& Theta_s) {
    compute_model_plant(system_, d_, pose_of(r_s, Theta_s), theta(theta_m));
    return d_;
  }

  py::tuple fk(const Arr& t, const OptArr& r, const OptArr& T, int k) {
    ee(k);
    SatellitePose pose = pose_of(r, T);
    forward_kinematics(system_, d_, pose, theta(t));
    return py::make_tuple(out_vector(d_.ee[k].r_ee_ine), out_matrix(d_.ee[k].R_ine_ee));
  }
  py::tuple fk_base(const Arr& t, const OptArr& r, const OptArr& T, int k) {
    ee(k);
    forward_kinematics(system_, d_, pose_of(r, T), theta(t));
    Matrix3d R;
    Vector3d p;
    ee_in_base(d_, R, p, k);
    return py::make_tuple(out_vector(p), out_matrix(R));
  }

  py::array_t<double> M(const Arr& t, const OptArr& r, const OptArr& T) {
    crba(system_, d_, pose_of(r, T), theta(t));
    return out_matrix(d_.M);
  }
  py::array_t<double> C_qv(const Arr& t, const Arr& q_v, const OptArr& r, const OptArr& T) {
    nonlinear_effects(system_, d_, pose_of(r, T), theta(t), qv("q_v", q_v));
    return out_vector(d_.nle);
  }
  py::array_t<double> G_fixed_base(const Arr& t) {
    gravity_torques(ground_, dg_, theta(t));
    return out_vector(dg_.tau.head(n()));
  }
  py::array_t<double> inverse_dynamics(const Arr& t, const Arr& q_v, const Arr& dq_v,
                                   const OptArr& r, const OptArr& T) {
    rnea(system_, d_, pose_of(r, T), theta(t), qv("q_v", q_v), qv("dq_v", dq_v));
    return out_vector(d_.tau);
  }
  py::array_t<double> forward_dynamics_(const Arr& t, const Arr& q_v, const Arr& Q,
                                    const OptArr& r, const OptArr& T) {
    forward_dynamics(system_, d_, pose_of(r, T), theta(t), qv("q_v", q_v), qv("Q", Q));
    return out_vector(d_.qdd);
  }
  py::array_t<double> satellite_velocity_(const Arr& t, const Arr& dtheta, const OptArr& r,
                                      const OptArr& T) {
    plant(t, r, T);
    return out_vector(satellite_velocity(d_, VectorJ(values("dtheta_m", dtheta, n()))));
  }

  // What `spacehil model` prints, as its JSON text (the Python layer parses it).
  std::string report(const py::object& theta_m, const py::object& dtheta_m, const py::object& r_s,
                     const py::object& Theta_s, const py::object& v_s_omega_s) const {
    io::ModelReportRequest q = defaults_;
    if (from_scenario_) q.system = system_;
    if (!theta_m.is_none()) {
      q.theta_m = theta(theta_m.cast<Eigen::VectorXd>());
      q.theta_m_deg.reset();
      q.theta_m_source = "given (Python)";
    }
    if (!dtheta_m.is_none()) q.dtheta_m = sized<VectorJ>("dtheta_m", dtheta_m.cast<Eigen::VectorXd>(), n());
    if (!r_s.is_none()) q.r_s_ine = vec3("r_s_ine", r_s.cast<Eigen::VectorXd>());
    if (!Theta_s.is_none()) {
      q.Theta_s_ine = vec3("Theta_s_ine", Theta_s.cast<Eigen::VectorXd>());
      q.Theta_s_ine_deg.reset();
    }
    if (!v_s_omega_s.is_none()) {
      q.v_s_omega_s = sized<Vector6d>("v_s_omega_s", v_s_omega_s.cast<Eigen::VectorXd>(), 6);
      q.v_s_omega_s_source = "given (Python)";
    }
    return io::model_report(q).dump();
  }

  // Many configurations in one call (rows of `thetas`), the GIL released: out[i] = J_d (or
  // M) at thetas[i], C order (N, 6, n) / (N, 6+n, 6+n).
  py::array_t<double> J_d_batch(py::array_t<double, py::array::c_style | py::array::forcecast> thetas,
                                const OptArr& r, const OptArr& T, int k) {
    ee(k);
    const auto [N, pose] = batch_args(thetas, r, T);
    py::array_t<double> out({N, py::ssize_t{6}, py::ssize_t{n()}});
    double* o = out.mutable_data();
    const double* in = thetas.data();
    {
      py::gil_scoped_release release;
      VectorJ th(n());
      for (py::ssize_t i = 0; i < N; ++i) {
        th = Eigen::Map<const Eigen::VectorXd>(in + i * n(), n());
        compute_model_plant(system_, d_, pose, th);
        Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(o + i * 6 * n(), 6, n()) =
            d_.ee[k].J_d;
      }
    }
    return out;
  }
  py::array_t<double> M_batch(py::array_t<double, py::array::c_style | py::array::forcecast> thetas,
                              const OptArr& r, const OptArr& T) {
    const auto [N, pose] = batch_args(thetas, r, T);
    const int nv = 6 + n();
    py::array_t<double> out({N, py::ssize_t{nv}, py::ssize_t{nv}});
    double* o = out.mutable_data();
    const double* in = thetas.data();
    {
      py::gil_scoped_release release;
      VectorJ th(n());
      for (py::ssize_t i = 0; i < N; ++i) {
        th = Eigen::Map<const Eigen::VectorXd>(in + i * n(), n());
        crba(system_, d_, pose, th);
        // Row-major: M is symmetric only up to rounding, and out[i] must be M exactly.
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            o + i * nv * nv, nv, nv) = d_.M;
      }
    }
    return out;
  }

  // The C++ side of the per-call benchmark: `calls` evaluations of the model plant (eqs. 5-8,
  // what the quantities J_d, H2, H3 cost) at theta_m, timed in C++; seconds per call.
  double cpp_seconds_per_plant_call(const Arr& t, long calls) {
    const VectorJ th = theta(t);
    const SatellitePose pose;
    py::gil_scoped_release release;
    const double t0 = monotonic_seconds();
    for (long i = 0; i < calls; ++i) {
      compute_model_plant(system_, d_, pose, th);
      asm volatile("" : : "r"(d_.ee[0].J_d.data()) : "memory");  // keep the result alive
    }
    return (monotonic_seconds() - t0) / static_cast<double>(calls);
  }

 private:
  std::pair<py::ssize_t, SatellitePose> batch_args(const py::array_t<double>& thetas,
                                                   const OptArr& r, const OptArr& T) const {
    if (thetas.ndim() != 2 || thetas.shape(1) != n())
      throw py::value_error("thetas: expected an array of shape (N, " + std::to_string(n()) +
                            "), one configuration per row");
    return {thetas.shape(0), pose_of(r, T)};
  }

  SystemModel system_;
  io::ModelReportRequest defaults_;
  bool from_scenario_;
  Data d_;
  Data dg_;
  FixedBaseModel ground_;
};

constexpr const char* kPoseArgs =
    "theta_m: (n,) joint angles [rad] (prismatic joints [m]), model convention (the paper's DH "
    "signs); r_s_ine: (3,) satellite CoM in Pi_ine [m]; Theta_s_ine: (3,) satellite attitude, "
    "ZYX Euler [psi_z, theta_y, phi_x] [rad], R_ine_sat = Rz Ry Rx.";

std::string doc(const std::string& what) { return what + "\n\n" + kPoseArgs; }

}  // namespace

void bind_models(py::module_& m) {
  const py::none zero3;  // the satellite at the origin, aligned with Pi_ine
  py::class_<Model>(m, "Model", R"(The satellite-manipulator system of the paper (section 2).

Free floating in orbit (gravity zero) for FK, J_s, J_m, H2, H3, J_d, M, C_qv, ID and FD; the same
arm fixed upright on the ground in standard gravity (9.80665 m/s^2) for G_fixed_base. Frames:
_ine the inertial frame Pi_ine, _base the arm base frame, _ee the end effector; R_a_b maps b
coordinates to a. q_v = [v_s (satellite CoM, inertial); omega_s (inertial axes); dtheta_m] and
Q = [F_s; tau_s about the satellite CoM; tau_m] (eqs. 2-4). Twists are [v_ee; omega_ee] in
inertial axes at the end-effector origin. SI units, radians.)")
      .def_static("builtin", &Model::builtin, py::arg("robot") = "iiwa14",
                  "A built-in robot (spacehil.robot_names()) on the paper's satellite, the "
                  "defaults of `spacehil model --robot NAME`.")
      .def_static(
          "from_scenario", [](const ScenarioHandle& s) { return Model::from_scenario(*s.sc); },
          py::arg("scenario"),
          "The system of a loaded scenario (spacehil.Scenario): its arm (built-in, URDF chain, "
          "URDF tree, DH table), satellite and mounting; defaults = its initial state, as "
          "`spacehil model --scenario FILE`.")
      .def_property_readonly("n", &Model::n, "number of joints")
      .def_property_readonly("nv", [](const Model& x) { return 6 + x.n(); },
                             "generalised velocities 6 + n")
      .def_property_readonly("n_ee", &Model::n_ee, "number of end effectors")
      .def_property_readonly("name", [](const Model& x) { return x.system().arm.name; })
      .def_property_readonly("robot", [](const Model& x) { return x.defaults().robot; })
      .def_property_readonly("joint_names",
                             [](const Model& x) {
                               std::vector<std::string> v;
                               for (int i = 0; i < x.n(); ++i) v.push_back(x.system().arm.links[i].joint_name);
                               return v;
                             })
      .def_property_readonly("end_effector_names",
                             [](const Model& x) {
                               std::vector<std::string> v;
                               for (int i = 0; i < x.n_ee(); ++i) v.push_back(x.system().arm.end_effectors[i].name);
                               return v;
                             })
      .def_property_readonly("controller_joint_order",
                             [](const Model& x) {
                               Eigen::VectorXi o(x.n());
                               for (int k = 0; k < x.n(); ++k) o[k] = x.system().arm.controller_joint_order[static_cast<std::size_t>(k)];
                               return o;
                             },
                             "(n,) the model joint (0-based) each robot controller axis reads "
                             "(docs/conventions.md): wire = sign[order] * theta[order]")
      .def_property_readonly("controller_joint_sign",
                             [](const Model& x) {
                               Eigen::VectorXd s(x.n());
                               for (int j = 0; j < x.n(); ++j) s[j] = x.system().arm.controller_joint_sign[static_cast<std::size_t>(j)];
                               return s;
                             },
                             "(n,) +1 or -1 per model joint toward the robot controller")
      .def_property_readonly("joint_limits",
                             [](const Model& x) {
                               Eigen::MatrixXd L(x.n(), 2);
                               for (int i = 0; i < x.n(); ++i)
                                 L.row(i) << x.system().arm.links[i].limits.position_min,
                                     x.system().arm.links[i].limits.position_max;
                               return L;
                             },
                             "(n, 2) [min, max] per joint [rad]")
      .def_property_readonly("satellite_mass", [](const Model& x) { return x.system().satellite.mass; },
                             "[kg]")
      .def_property_readonly("theta_default",
                             [](const Model& x) { return Eigen::VectorXd(x.defaults().theta_m); },
                             "(n,) the default joint angles [rad] (the paper's initial configuration "
                             "or the scenario's initial.theta)")
      .def_property_readonly("r_s_default", [](const Model& x) { return Vector3d(x.defaults().r_s_ine); })
      .def_property_readonly("Theta_s_default",
                             [](const Model& x) { return Vector3d(x.defaults().Theta_s_ine); })
      .def("fk", &Model::fk, py::arg("theta_m"), py::arg("r_s_ine") = zero3,
           py::arg("Theta_s_ine") = zero3, py::arg("ee") = 0,
           doc("Forward kinematics: (r_ee_ine (3,) [m], R_ine_ee (3, 3)) of end effector `ee` "
               "in Pi_ine (eq. 12).").c_str())
      .def("fk_base", &Model::fk_base, py::arg("theta_m"), py::arg("r_s_ine") = zero3,
           py::arg("Theta_s_ine") = zero3, py::arg("ee") = 0,
           "(r_ee_base (3,) [m], R_base_ee (3, 3)): the end effector in the arm base frame, what "
           "the robot itself measures; computed through the inertial frame at the given satellite "
           "pose as `spacehil model` does (the pose changes it by rounding only).")
      .def(
          "J_s",
          [](Model& x, const Arr& t, const OptArr& r, const OptArr& T, int k) {
            return out_matrix(x.plant(t, r, T).ee[x.ee(k)].J_s);
          },
          py::arg("theta_m"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
          py::arg("ee") = 0,
          doc("(6, 6) satellite Jacobian J_s of eq. 5: [v_ee; omega_ee] per [v_s; omega_s], "
              "inertial axes.").c_str())
      .def(
          "J_m",
          [](Model& x, const Arr& t, const OptArr& r, const OptArr& T, int k) {
            return out_matrix(x.plant(t, r, T).ee[x.ee(k)].J_m);
          },
          py::arg("theta_m"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
          py::arg("ee") = 0,
          doc("(6, n) manipulator Jacobian J_m of eq. 5: [v_ee; omega_ee] per dtheta_m, "
              "inertial axes.").c_str())
      .def(
          "H2",
          [](Model& x, const Arr& t, const OptArr& r, const OptArr& T) {
            return out_matrix(x.plant(t, r, T).H2);
          },
          py::arg("theta_m"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
          doc("(6, 6) momentum matrix H2 of eq. 6 (= M_s), momentum [P; L about the satellite "
              "CoM] per [v_s; omega_s], inertial axes [kg, kg m, kg m^2].").c_str())
      .def(
          "H3",
          [](Model& x, const Arr& t, const OptArr& r, const OptArr& T) {
            return out_matrix(x.plant(t, r, T).H3);
          },
          py::arg("theta_m"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
          doc("(6, n) momentum matrix H3 of eq. 6 (= M_sm), momentum per dtheta_m.").c_str())
      .def(
          "J_d",
          [](Model& x, const Arr& t, const OptArr& r, const OptArr& T, int k) {
            return out_matrix(x.plant(t, r, T).ee[x.ee(k)].J_d);
          },
          py::arg("theta_m"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
          py::arg("ee") = 0,
          doc("(6, n) Dynamic Jacobian J_d = J_m - J_s H2^-1 H3 (eq. 8): [v_ee; omega_ee] per "
              "dtheta_m at zero momentum, inertial axes.").c_str())
      .def(
          "model_plant",
          [](Model& x, const Arr& t, const OptArr& r, const OptArr& T) {
            const Data& d = x.plant(t, r, T);
            py::dict out;
            out["H2"] = Matrix6d(d.H2);
            out["H3"] = Eigen::MatrixXd(d.H3);
            py::list ees;
            for (int k = 0; k < x.n_ee(); ++k) {
              py::dict e;
              e["r_ee_ine"] = Vector3d(d.ee[k].r_ee_ine);
              e["R_ine_ee"] = Matrix3d(d.ee[k].R_ine_ee);
              e["J_s"] = Matrix6d(d.ee[k].J_s);
              e["J_m"] = Eigen::MatrixXd(d.ee[k].J_m);
              e["J_d"] = Eigen::MatrixXd(d.ee[k].J_d);
              ees.append(e);
            }
            out["end_effectors"] = ees;
            return out;
          },
          py::arg("theta_m"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
          doc("Eqs. 5-8 in one evaluation: {'H2', 'H3', 'end_effectors': [{'r_ee_ine', "
              "'R_ine_ee', 'J_s', 'J_m', 'J_d'}, ...]}.").c_str())
      .def("satellite_velocity", &Model::satellite_velocity_, py::arg("theta_m"), py::arg("dtheta_m"),
           py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
           doc("(6,) [v_s; omega_s] (inertial, m/s and rad/s) at zero momentum (eq. 7) for joint "
               "rates dtheta_m [rad/s].").c_str())
      .def("M", &Model::M, py::arg("theta_m"), py::arg("r_s_ine") = zero3,
           py::arg("Theta_s_ine") = zero3,
           doc("(6+n, 6+n) mass matrix M = [M_s M_sm; M_sm^T M_m] of eq. 4 (composite rigid "
               "body algorithm).").c_str())
      .def("C_qv", &Model::C_qv, py::arg("theta_m"), py::arg("q_v"), py::arg("r_s_ine") = zero3,
           py::arg("Theta_s_ine") = zero3,
           doc("(6+n,) C(q) q_v of eq. 4 (gravity zero in orbit) [N, N m]; q_v: (6+n,).").c_str())
      .def("G_fixed_base", &Model::G_fixed_base, py::arg("theta_m"),
           "(n,) gravity torques [N m] of the fixed-base arm, base upright, g = 9.80665 m/s^2: the "
           "torques that hold it still.")
      .def("inverse_dynamics", &Model::inverse_dynamics, py::arg("theta_m"), py::arg("q_v"),
           py::arg("dq_v"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
           doc("(6+n,) Q = M dq_v + C q_v of eq. 4 (recursive Newton-Euler): [F_s [N]; tau_s "
               "[N m] about the satellite CoM, inertial axes; tau_m [N m]].").c_str())
      .def("forward_dynamics", &Model::forward_dynamics_, py::arg("theta_m"), py::arg("q_v"),
           py::arg("Q"), py::arg("r_s_ine") = zero3, py::arg("Theta_s_ine") = zero3,
           doc("(6+n,) dq_v = M^-1 (Q - C q_v) of eq. 4 [m/s^2, rad/s^2].").c_str())
      .def("_report_json", &Model::report, py::arg("theta_m") = py::none(),
           py::arg("dtheta_m") = py::none(), py::arg("r_s_ine") = py::none(),
           py::arg("Theta_s_ine") = py::none(), py::arg("v_s_omega_s") = py::none())
      .def("J_d_batch", &Model::J_d_batch, py::arg("thetas"), py::arg("r_s_ine") = zero3,
           py::arg("Theta_s_ine") = zero3, py::arg("ee") = 0,
           "(N, 6, n) J_d at each row of thetas (N, n), one call (the GIL released).")
      .def("M_batch", &Model::M_batch, py::arg("thetas"), py::arg("r_s_ine") = zero3,
           py::arg("Theta_s_ine") = zero3, "(N, 6+n, 6+n) M at each row of thetas (N, n).")
      .def("_cpp_seconds_per_plant_call", &Model::cpp_seconds_per_plant_call, py::arg("theta_m"),
           py::arg("calls"));

  m.def("robot_names", &io::robot_names, "The built-in robots.");
}

}  // namespace spacehil::python
