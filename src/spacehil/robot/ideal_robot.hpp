#pragma once
// A robot that follows the commanded joint velocities exactly: no dynamics, no delay, no noise.
// It isolates the control law and the model plant from the test-bed (issue 3), e.g. for the
// analytic check that the pose error decays like exp(-K t).
#include "spacehil/model/data.hpp"
#include "spacehil/robot/robot_interface.hpp"

namespace spacehil {

class IdealRobot final : public SimulatedRobot {
 public:
  // The robot reports its flange pose with its own kinematics (a fixed base at the origin).
  IdealRobot(const Arm& arm, const VectorJ& theta_initial);
  int n() const override { return arm_.n; }
  std::string name() const override { return "ideal"; }
  RobotStatus read(RobotState& state) override;
  RobotStatus write(const RobotCommand& command) override;
  void stop() override;
  // Integrates the last command exactly (constant velocity over dt).
  void advance(double dt) override;

 private:
  FixedBaseModel model_;
  Data data_;
  const Arm& arm_;
  VectorJ theta_;
  VectorJ dtheta_;
  double t_ = 0.0;
};

}  // namespace spacehil
