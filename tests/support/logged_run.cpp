#include "support/logged_run.hpp"

#include <numbers>

#include "spacehil/dynamics/momentum.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/mujoco/testbed.hpp"
#include "support/allocation_counter.hpp"

namespace spacehil::test {

void drive_flange(MujocoTestbed& robot, Data& d, const VectorJ& theta, const Vector3d& v_base, double T) {
  const FixedBaseModel& model = robot.model();
  forward_kinematics(model, d, theta);
  compute_jacobians(d);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> Jv = model.R_ine_base.transpose() * d.ee[0].J_m.topRows<3>();
  RobotCommand cmd;
  cmd.dtheta_desired = Jv.completeOrthogonalDecomposition().solve(v_base);
  robot.write(cmd);
  robot.advance(T);
}

LoggedRun run_logged(const Scenario& sc, SimulatedRobot& robot, long* allocations) {
  LoggedRun r;
  r.log.reserve(static_cast<std::size_t>(sc.duration / sc.control_period) + 10);
  SimulatedTimePacer pacer(robot);
  LoopOptions opt;
  opt.log = [&r](const LogRecord& rec) {
    r.log.push_back(rec);
    return true;
  };
  const long n = heap_allocations_during([&] { r.summary = run_hil_loop(sc, robot, pacer, opt); });
  if (allocations != nullptr) *allocations = n;
  return r;
}

Scenario emulation_test_scenario(const std::string& testbed_yaml, const std::string& emulation_yaml,
                                 double duration) {
  const std::string yaml = "name: emulation_test\n"
                           "testbed: {" + testbed_yaml + "}\n"
                           "duration_s: " + std::to_string(duration) + "\n"
                           "control_period_s: 0.001\n"
                           "emulation:\n" + emulation_yaml;
  Scenario sc = io::load_scenario_string(yaml, "<test>");
  Data d(sc.system);
  compute_model_plant(sc.system, d, sc.satellite_initial, sc.theta_initial);
  sc.r_ee_desired_ine = d.ee[0].r_ee_ine + Vector3d(0.03, -0.04, 0.03);
  sc.R_ine_ee_desired = Eigen::AngleAxisd(6.0 * std::numbers::pi / 180.0, Vector3d(1, 1, 0).normalized())
                            .toRotationMatrix() * d.ee[0].R_ine_ee;
  return sc;
}

}  // namespace spacehil::test
