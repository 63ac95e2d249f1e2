#include "spacehil/robot/ideal_robot.hpp"

#include "spacehil/kinematics/kinematics.hpp"

namespace spacehil {

namespace {
FixedBaseModel fixed_base_of(const Arm& arm) {
  FixedBaseModel m;
  m.arm = arm;
  return m;
}
}  // namespace

IdealRobot::IdealRobot(const Arm& arm, const VectorJ& theta_initial)
    : model_(fixed_base_of(arm)), data_(model_), arm_(model_.arm), theta_(theta_initial),
      dtheta_(VectorJ::Zero(arm.n)) {}

RobotStatus IdealRobot::read(RobotState& s) {
  s.t = t_;
  s.theta_measured = theta_;
  s.theta_commanded = theta_;
  s.tau_measured.setZero(arm_.n);
  forward_kinematics(model_, data_, theta_);
  ee_in_base(data_, s.R_base_flange, s.r_flange_base);
  return RobotStatus::Ok;
}

RobotStatus IdealRobot::write(const RobotCommand& command) {
  dtheta_ = command.dtheta_desired;
  return RobotStatus::Ok;
}

void IdealRobot::stop() { dtheta_.setZero(arm_.n); }

void IdealRobot::advance(double dt) {
  theta_ += dtheta_ * dt;
  t_ += dt;
}

}  // namespace spacehil
