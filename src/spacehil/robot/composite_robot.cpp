#include "spacehil/robot/composite_robot.hpp"

#include <stdexcept>

namespace spacehil {

CompositeRobot::CompositeRobot(const Arm& arm, const VectorJ& theta_initial,
                               std::unique_ptr<RobotInterface> robot, std::vector<int> joints)
    : n_(arm.n), rest_(arm, theta_initial), robot_(std::move(robot)),
      simulated_(dynamic_cast<SimulatedRobot*>(robot_.get())), joints_(std::move(joints)) {
  if (robot_ == nullptr || robot_->n() != static_cast<int>(joints_.size()))
    throw std::invalid_argument("CompositeRobot: the robot must have one joint per chain joint");
  for (int j : joints_)
    if (j < 0 || j >= n_) throw std::invalid_argument("CompositeRobot: joint index out of range");
  const int m = robot_->n();
  robot_state_.theta_measured = VectorJ::Zero(m);
  robot_state_.theta_commanded = VectorJ::Zero(m);
  robot_state_.tau_measured = VectorJ::Zero(m);
  robot_command_.dtheta_desired = VectorJ::Zero(m);
}

std::string CompositeRobot::name() const { return robot_->name() + "+ideal"; }

RobotStatus CompositeRobot::read(RobotState& state) {
  const RobotStatus status = robot_->read(robot_state_);
  if (status != RobotStatus::Ok) return status;
  // The joints without hardware keep the robot's clock.
  if (has_read_ && robot_state_.t > t_last_) rest_.advance(robot_state_.t - t_last_);
  t_last_ = robot_state_.t;
  has_read_ = true;
  rest_.read(state);
  state.t = robot_state_.t;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const int j = joints_[i];
    const auto k = static_cast<Eigen::Index>(i);
    state.theta_measured[j] = robot_state_.theta_measured[k];
    state.theta_commanded[j] = robot_state_.theta_commanded[k];
    state.tau_measured[j] = robot_state_.tau_measured[k];
  }
  state.R_base_flange = robot_state_.R_base_flange;
  state.r_flange_base = robot_state_.r_flange_base;
  // The mock-up's mount is the hardware's scene, not a joint: passed as it is.
  state.has_mockup_wrench = robot_state_.has_mockup_wrench;
  state.wrench_mockup = robot_state_.wrench_mockup;
  return RobotStatus::Ok;
}

RobotStatus CompositeRobot::write(const RobotCommand& command) {
  if (command.dtheta_desired.size() != n_) return RobotStatus::Fault;
  for (std::size_t i = 0; i < joints_.size(); ++i)
    robot_command_.dtheta_desired[static_cast<Eigen::Index>(i)] = command.dtheta_desired[joints_[i]];
  rest_.write(command);
  return robot_->write(robot_command_);
}

void CompositeRobot::stop() {
  robot_->stop();
  rest_.stop();
}

void CompositeRobot::advance(double dt) {
  if (simulated_ != nullptr) simulated_->advance(dt);
}

}  // namespace spacehil
