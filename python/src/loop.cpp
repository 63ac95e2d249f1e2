// The loop's parts for a loop written in Python (the model plant, the controller, the simulated
// robots) and spacehil.run for the whole experiment, as `spacehil run` does it.
#include <pybind11/functional.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <future>
#include <thread>

#include "bindings.hpp"
#include "spacehil/control/controller.hpp"
#include "spacehil/experiment/make_robot.hpp"
#include "spacehil/experiment/run_experiment.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/plant/model_plant.hpp"

namespace spacehil::python {
namespace {

const char* status_text(RobotStatus s) {
  switch (s) {
    case RobotStatus::Ok: return "ok";
    case RobotStatus::ConnectionLost: return "connection lost";
    case RobotStatus::Fault: return "fault";
  }
  return "?";
}

struct Plant {
  Plant(std::shared_ptr<Scenario> s, const PlantOptions& o) : sc(std::move(s)), plant(sc->system, o) {}
  std::shared_ptr<Scenario> sc;  // owns the model the plant refers to
  ModelPlant plant;
  const EndEffectorState& ee(int k) const {
    if (k < 0 || k >= sc->system.arm.n_ee)
      throw py::index_error("ee: end effector " + std::to_string(k) + " of " +
                            std::to_string(sc->system.arm.n_ee));
    return plant.output().ee[static_cast<std::size_t>(k)];
  }
};

struct Controller {
  Controller(std::shared_ptr<Scenario> s) : sc(std::move(s)), law(sc->system.arm, sc->controller) {
    for (int k = 0; k < sc->system.arm.n_ee; ++k) targets[static_cast<std::size_t>(k)] = sc->target(k);
    out.dtheta_desired.setZero(sc->system.arm.n);
  }
  std::shared_ptr<Scenario> sc;
  DynamicJacobianController law;
  std::array<EndEffectorTarget, kMaxEndEffectors> targets{};
  ControllerOutput out;
};

struct Robot {
  std::shared_ptr<Scenario> sc;  // owns the arm the robot refers to
  RobotUnderTest rut;            // what `spacehil run` builds (a hardware_arm: the composite)
  SimulatedRobot* robot = nullptr;
  RobotState state;
  RobotCommand command;
  void check(RobotStatus s, const char* what) const {
    if (s != RobotStatus::Ok)
      throw std::runtime_error(std::string(what) + ": " + status_text(s) + ": " + robot->error());
  }
};

py::dict controller_output(const ControllerOutput& o) {
  py::dict d;
  d["dtheta_desired"] = Eigen::VectorXd(o.dtheta_desired);
  d["error"] = Vector6d(o.error);
  d["twist_desired"] = Vector6d(o.twist_desired);
  d["manipulability"] = o.manipulability;
  d["sigma_min"] = o.sigma_min;
  d["damping"] = o.damping;
  d["velocity_scale"] = o.velocity_scale;
  d["velocity_limited"] = o.velocity_limited;
  d["joint_limit_active"] = o.joint_limit_active;
  d["valid"] = o.valid;
  return d;
}

py::dict summary_dict(const ExperimentResult& r) {
  const RunSummary& s = r.summary;
  py::dict d;
  d["status"] = to_string(s.status);
  d["message"] = s.message;
  d["cycles"] = s.cycles;
  d["simulated_time"] = s.simulated_time;
  d["wall_time"] = s.wall_time;
  d["final_position_error"] = s.final_position_error;
  d["final_orientation_error"] = s.final_orientation_error;
  d["satellite_drift"] = s.satellite_drift;
  d["satellite_rotation"] = s.satellite_rotation;
  d["compute_p50"] = s.compute_p50;
  d["compute_p99"] = s.compute_p99;
  d["compute_max"] = s.compute_max;
  d["lateness_p50"] = s.lateness_p50;
  d["lateness_p99"] = s.lateness_p99;
  d["lateness_max"] = s.lateness_max;
  d["deadline_misses"] = s.deadline_misses;
  d["long_iterations"] = s.long_iterations;
  d["dropped_commands"] = s.dropped_commands;
  d["delayed_commands"] = s.delayed_commands;
  d["velocity_limited_cycles"] = s.velocity_limited_cycles;
  d["joint_limit_cycles"] = s.joint_limit_cycles;
  d["realtime_scheduling"] = s.realtime_scheduling;
  d["robot"] = r.robot_name;
  d["log_path"] = r.log_path;
  d["log_records_written"] = r.log_records_written;
  d["log_records_dropped"] = r.log_records_dropped;
  d["log_ok"] = r.log_ok;
  d["log_error"] = r.log_error;
  d["log_space_warning"] = r.log_space.warning;
  d["attributes"] = summary_attributes(s, r.fri ? &*r.fri : nullptr);
  return d;
}

// run_experiment on a thread of its own while this one, with the GIL released between polls,
// watches for Ctrl-C: a KeyboardInterrupt stops the loop safely (the log is closed) and is then
// raised.
py::dict run(const ScenarioHandle& h, const std::string& out, std::optional<std::uint64_t> seed,
             std::optional<double> duration, bool realtime, bool write_log,
             std::function<void(const std::string&)> warn) {
  Scenario sc = *h.sc;
  if (seed) sc.seed = *seed;
  if (duration) {
    if (!(*duration > 0.0)) throw py::value_error("duration: must be > 0 s");
    sc.duration = *duration;
  }
  if (!out.empty()) sc.output.directory = out;
  ExperimentOptions eo;
  eo.realtime = realtime;
  eo.write_log = write_log;
  volatile bool interrupt = false;
  eo.interrupt = &interrupt;
  std::vector<std::string> warnings;
  eo.warn = [&warnings](const std::string& w) { warnings.push_back(w); };
  ExperimentResult r;
  std::exception_ptr error;
  std::promise<void> finished;
  std::future<void> done = finished.get_future();
  std::thread worker([&] {
    try {
      r = run_experiment(sc, eo);
    } catch (...) {
      error = std::current_exception();
    }
    finished.set_value();
  });
  bool interrupted = false;
  while (true) {
    std::future_status st;
    {
      py::gil_scoped_release release;
      st = done.wait_for(std::chrono::milliseconds(50));
    }
    if (st == std::future_status::ready) break;
    if (!interrupted && PyErr_CheckSignals() != 0) {
      interrupted = true;
      interrupt = true;
    }
  }
  worker.join();
  if (warn)
    for (const std::string& w : warnings) warn(w);
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return summary_dict(r);
}

}  // namespace

void bind_loop(py::module_& m) {
  py::class_<ScenarioHandle>(m, "Scenario", R"(A validated scenario (schema: io/scenario_yaml.hpp).

Load with Scenario.load(path), Scenario.from_yaml(text) or Scenario.paper(); every key is checked
on loading (spacehil.ScenarioError: "file:line: key: reason"). The fields below are SI units and
radians; duration, control_period, seed, output_directory, log_every and testbed_kind may be
changed before the scenario is used.)")
      .def_static("load", [](const std::string& path) { return ScenarioHandle{std::make_shared<Scenario>(io::load_scenario_file(path))}; },
                  py::arg("path"))
      .def_static(
          "from_yaml",
          [](const std::string& text, const std::string& source) {
            return ScenarioHandle{std::make_shared<Scenario>(io::load_scenario_string(text, source))};
          },
          py::arg("text"), py::arg("source_name") = "<python>")
      .def_static("paper", [] { return ScenarioHandle{std::make_shared<Scenario>(paper_scenario_default())}; },
                  "The paper's experiment (section 4.2), what `spacehil run` runs without a file.")
      .def("copy", [](const ScenarioHandle& h) { return ScenarioHandle{std::make_shared<Scenario>(*h.sc)}; })
      .def("to_yaml", [](const ScenarioHandle& h) { return io::scenario_to_yaml(*h.sc); })
      .def_property_readonly("name", [](const ScenarioHandle& h) { return h.sc->name; })
      .def_property_readonly("source", [](const ScenarioHandle& h) { return h.sc->source; })
      .def_property_readonly("robot", [](const ScenarioHandle& h) { return h.sc->robot; })
      .def_property_readonly("n", [](const ScenarioHandle& h) { return h.sc->system.arm.n; })
      .def_property("duration", [](const ScenarioHandle& h) { return h.sc->duration; },
                    [](ScenarioHandle& h, double v) {
                      if (!(v > 0.0)) throw py::value_error("duration: must be > 0 s");
                      h.sc->duration = v;
                    }, "[s]")
      .def_property("control_period", [](const ScenarioHandle& h) { return h.sc->control_period; },
                    [](ScenarioHandle& h, double v) {
                      if (!(v > 0.0)) throw py::value_error("control_period: must be > 0 s");
                      h.sc->control_period = v;
                    }, "[s]")
      .def_property("seed", [](const ScenarioHandle& h) { return h.sc->seed; },
                    [](ScenarioHandle& h, std::uint64_t v) { h.sc->seed = v; })
      .def_property("output_directory", [](const ScenarioHandle& h) { return h.sc->output.directory; },
                    [](ScenarioHandle& h, const std::string& v) { h.sc->output.directory = v; })
      .def_property("log_every", [](const ScenarioHandle& h) { return h.sc->output.log_every; },
                    [](ScenarioHandle& h, int v) {
                      if (v < 1) throw py::value_error("log_every: must be >= 1");
                      h.sc->output.log_every = v;
                    })
      .def_property("testbed_kind",
                    [](const ScenarioHandle& h) { return h.sc->testbed.kind == TestbedKind::Ideal ? "ideal" : "mujoco"; },
                    [](ScenarioHandle& h, const std::string& v) {
                      if (v != "ideal" && v != "mujoco")
                        throw py::value_error("testbed_kind: expected ideal or mujoco, got '" + v + "'");
                      h.sc->testbed.kind = v == "ideal" ? TestbedKind::Ideal : TestbedKind::Mujoco;
                    })
      .def_property_readonly("theta_initial", [](const ScenarioHandle& h) { return Eigen::VectorXd(h.sc->theta_initial); },
                             "(n,) [rad]")
      .def_property_readonly("r_s_initial_ine", [](const ScenarioHandle& h) { return Vector3d(h.sc->satellite_initial.r_s_ine); },
                             "(3,) satellite CoM at t = 0, Pi_ine [m]")
      .def_property_readonly("R_ine_sat_initial", [](const ScenarioHandle& h) { return Matrix3d(h.sc->satellite_initial.R_ine_sat); })
      .def_property_readonly("r_ee_desired_ine", [](const ScenarioHandle& h) { return Vector3d(h.sc->r_ee_desired_ine); },
                             "(3,) desired position of end effector 0, Pi_ine [m]")
      .def_property_readonly("R_ine_ee_desired", [](const ScenarioHandle& h) { return Matrix3d(h.sc->R_ine_ee_desired); },
                             "(3, 3) desired attitude of end effector 0")
      .def_property_readonly("K_v", [](const ScenarioHandle& h) { return Vector3d(h.sc->controller.K_v); }, "(3,) [1/s]")
      .def_property_readonly("K_omega", [](const ScenarioHandle& h) { return Vector3d(h.sc->controller.K_omega); }, "(3,) [1/s]");

  py::class_<Plant>(m, "ModelPlant", R"(The model plant (section 4.1, steps 2-4) of a scenario's system.

reset(theta) starts at rest (zero momentum); update(theta_measured, dt) takes the next
measurement [rad] dt [s] later and integrates the satellite (eq. 7, RK4); then r_ee_ine(ee),
R_ine_ee(ee), J_d(ee) are the end effector's pose in Pi_ine (eq. 12) and its Dynamic Jacobian
there, r_s_ine / R_ine_sat / v_s_ine / omega_s_ine the satellite's state (inertial).)")
      .def(py::init([](const ScenarioHandle& h, std::optional<double> cutoff, std::optional<int> substeps) {
             PlantOptions o = h.sc->plant;
             if (cutoff) o.derivative_cutoff_hz = *cutoff;
             if (substeps) {
               if (*substeps < 1) throw py::value_error("integration_substeps: must be >= 1");
               o.integration_substeps = *substeps;
             }
             return std::make_unique<Plant>(h.sc, o);
           }),
           py::arg("scenario"), py::arg("derivative_cutoff_hz") = py::none(),
           py::arg("integration_substeps") = py::none(),
           "The plant of the scenario's system with its plant options (or these).")
      .def(
          "reset",
          [](Plant& p, const RefVec& theta, const py::object& r_s_ine, const py::object& R_ine_sat) {
            SatellitePose pose = p.sc->satellite_initial;
            if (!r_s_ine.is_none()) pose.r_s_ine = vec3("r_s_ine", r_s_ine.cast<Eigen::VectorXd>());
            if (!R_ine_sat.is_none()) pose.R_ine_sat = mat3("R_ine_sat", R_ine_sat.cast<Eigen::MatrixXd>());
            p.plant.reset(pose, sized<VectorJ>("theta", theta, p.sc->system.arm.n));
          },
          py::arg("theta"), py::arg("r_s_ine") = py::none(), py::arg("R_ine_sat") = py::none(),
          "At rest at joint angles theta (n,) [rad]; the satellite at the scenario's initial pose "
          "unless given.")
      .def(
          "update",
          [](Plant& p, const Arr& theta, double dt) {
            return p.plant.update(VectorJ(values("theta_measured", theta, p.sc->system.arm.n)), dt);
          },
          py::arg("theta_measured"), py::arg("dt"),
          "One iteration; False (state unchanged) for non-finite input or dt <= 0.")
      .def("r_ee_ine", [](const Plant& p, int k) { return out_vector(p.ee(k).r_ee_ine); }, py::arg("ee") = 0)
      .def("R_ine_ee", [](const Plant& p, int k) { return out_matrix(p.ee(k).R_ine_ee); }, py::arg("ee") = 0)
      .def("J_d", [](const Plant& p, int k) { return out_matrix(p.ee(k).J_d); }, py::arg("ee") = 0,
           "(6, n) Dynamic Jacobian at the last measurement, inertial axes")
      .def_property_readonly("dtheta_estimated", [](const Plant& p) { return Eigen::VectorXd(p.plant.output().dtheta_estimated); },
                             "(n,) [rad/s] numerical derivative of the measurements")
      .def_property_readonly("r_s_ine", [](const Plant& p) { return Vector3d(p.plant.output().satellite.r_s_ine); })
      .def_property_readonly("R_ine_sat", [](const Plant& p) { return Matrix3d(p.plant.output().satellite.R_ine_sat); })
      .def_property_readonly("v_s_ine", [](const Plant& p) { return Vector3d(p.plant.output().v_s_ine); })
      .def_property_readonly("omega_s_ine", [](const Plant& p) { return Vector3d(p.plant.output().omega_s_ine); });

  py::class_<Controller>(m, "Controller", R"(The scenario's control law (eqs. 9-11).

step(plant, theta_m, dt) drives the scenario's task from the plant's end-effector poses and J_d
towards the scenario's targets and returns dtheta_desired (n,) [rad/s]; update(...) does the same
for one end effector from arrays. `last` holds the cycle's diagnostics.)")
      .def(py::init([](const ScenarioHandle& h) { return std::make_unique<Controller>(h.sc); }), py::arg("scenario"))
      .def("reset", [](Controller& c) { c.law.reset(); })
      .def(
          "step",
          [](Controller& c, const Plant& p, const Arr& theta, double dt) {
            if (p.sc->system.arm.n != c.sc->system.arm.n) throw py::value_error("plant: another arm");
            c.law.update(p.plant.output().ee, VectorJ(values("theta_m", theta, c.sc->system.arm.n)),
                         c.targets, dt, c.out);
            return out_vector(c.out.dtheta_desired);
          },
          py::arg("plant"), py::arg("theta_m"), py::arg("dt"))
      .def(
          "update",
          [](Controller& c, const RefMat& J_d, const RefVec& r_ee, const RefMat& R_ee, const RefVec& theta,
             double dt, const py::object& r_des, const py::object& R_des) {
            const int n = c.sc->system.arm.n;
            if (J_d.rows() != 6 || J_d.cols() != n)
              throw py::value_error("J_d: expected shape (6, " + std::to_string(n) + ")");
            const Vector3d rd = r_des.is_none() ? c.sc->r_ee_desired_ine : vec3("r_ee_des_ine", r_des.cast<Eigen::VectorXd>());
            const Matrix3d Rd = R_des.is_none() ? c.sc->R_ine_ee_desired : mat3("R_ine_ee_des", R_des.cast<Eigen::MatrixXd>());
            c.law.update(Matrix6J(J_d), vec3("r_ee_ine", r_ee), mat3("R_ine_ee", R_ee),
                         sized<VectorJ>("theta_m", theta, n), rd, Rd, dt, c.out);
            return Eigen::VectorXd(c.out.dtheta_desired);
          },
          py::arg("J_d"), py::arg("r_ee_ine"), py::arg("R_ine_ee"), py::arg("theta_m"), py::arg("dt"),
          py::arg("r_ee_des_ine") = py::none(), py::arg("R_ine_ee_des") = py::none())
      .def_property_readonly("last", [](const Controller& c) { return controller_output(c.out); });

  py::class_<Robot>(m, "Robot", R"(A simulated robot of the test-bed: 'ideal' (follows the commanded
joint velocities exactly) or 'mujoco' (the fixed-base arm in gravity behind its joint servo).

read() -> {'t' [s], 'theta_measured', 'theta_commanded' (n,) [rad], 'tau_measured' (n,) [N m],
'R_base_flange', 'r_flange_base' [m]}; write(dtheta_desired) commands joint velocities [rad/s];
advance(dt) moves simulated time on by dt [s]. Model joint convention (the paper's DH signs).)")
      .def_property_readonly("name", [](const Robot& r) { return r.robot->name(); })
      .def_property_readonly("n", [](const Robot& r) { return r.robot->n(); })
      .def("read",
           [](Robot& r) {
             r.check(r.robot->read(r.state), "read");
             py::dict d;
             d["t"] = r.state.t;
             d["theta_measured"] = out_vector(r.state.theta_measured);
             d["theta_commanded"] = out_vector(r.state.theta_commanded);
             d["tau_measured"] = out_vector(r.state.tau_measured);
             d["R_base_flange"] = out_matrix(r.state.R_base_flange);
             d["r_flange_base"] = out_vector(r.state.r_flange_base);
             return d;
           })
      .def("write",
           [](Robot& r, const Arr& dtheta) {
             r.command.dtheta_desired = values("dtheta_desired", dtheta, r.robot->n());
             r.check(r.robot->write(r.command), "write");
           },
           py::arg("dtheta_desired"))
      .def("advance",
           [](Robot& r, double dt) {
             if (!(dt > 0.0)) throw py::value_error("dt: must be > 0 s");
             py::gil_scoped_release release;
             r.robot->advance(dt);
           },
           py::arg("dt"))
      .def("stop", [](Robot& r) { r.robot->stop(); });

  m.def(
      "testbed",
      [](const ScenarioHandle& h, std::optional<std::string> kind, std::optional<std::uint64_t> seed) {
        auto sc = std::make_shared<Scenario>(*h.sc);
        if (kind) {
          if (*kind != "ideal" && *kind != "mujoco")
            throw py::value_error("kind: expected ideal or mujoco, got '" + *kind + "'");
          sc->testbed.kind = *kind == "ideal" ? TestbedKind::Ideal : TestbedKind::Mujoco;
        }
        if (seed) sc->seed = *seed;
        Robot r;
        r.sc = sc;
        r.rut = make_robot(*sc, RobotSpec{}, false, nullptr);
        r.robot = r.rut.simulated;
        r.command.dtheta_desired.setZero(sc->system.arm.n);
        return r;
      },
      py::arg("scenario"), py::arg("kind") = py::none(), py::arg("seed") = py::none(),
      "The scenario's simulated robot at its initial joints, as `spacehil run` makes it (kind: "
      "'ideal' or 'mujoco'; default the scenario's testbed.kind; with a hardware_arm the "
      "test-bed plays that chain and the other joints follow ideally).");

  m.def("_run", &run, py::arg("scenario"), py::arg("out") = "", py::arg("seed") = py::none(),
        py::arg("duration") = py::none(), py::arg("realtime") = false, py::arg("write_log") = true,
        py::arg("warn") = nullptr);
}

}  // namespace spacehil::python
