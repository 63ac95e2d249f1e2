#pragma once
// One robot playing one arm of a tree: the HIL loop sees every joint of the model, the robot
// (the MuJoCo test-bed, or a real iiwa over FRI) moves the joints of one end effector's chain
// (Arm arm_of_end_effector), and every other joint follows its command exactly (an ideal
// robot), since no hardware moves it.
//
// read(): the ideal part advances by the time the robot reports having passed since the last
// read (so it keeps the robot's clock, simulated or a real robot's), then the robot's joints
// overwrite their entries; the flange pose is the robot's own. write(): the robot gets its
// joints' rates, the ideal part all of them. stop(), flags() and error() are the robot's (the
// ideal part stops too). No allocation in read()/write().
#include <memory>
#include <vector>

#include "spacehil/robot/ideal_robot.hpp"
#include "spacehil/robot/robot_interface.hpp"

namespace spacehil {

class CompositeRobot final : public SimulatedRobot {
 public:
  // joints[i]: the index in `arm` of robot joint i (as arm_of_end_effector gives them).
  CompositeRobot(const Arm& arm, const VectorJ& theta_initial, std::unique_ptr<RobotInterface> robot,
                 std::vector<int> joints);
  int n() const override { return n_; }
  std::string name() const override;
  RobotStatus read(RobotState& state) override;
  RobotStatus write(const RobotCommand& command) override;
  void stop() override;
  // The hardware chain starts at the tree's arm base: the same frame.
  void show_target(const Matrix3d& R, const Vector3d& r) override { robot_->show_target(R, r); }
  void move_mockup(const Matrix3d& R, const Vector3d& r, const Vector3d& v, const Vector3d& w) override {
    robot_->move_mockup(R, r, v, w);
  }
  std::string error() const override { return robot_->error(); }
  std::uint32_t flags() const override { return robot_->flags(); }
  // Advances the robot when its time is simulated (a real robot keeps its own).
  void advance(double dt) override;

  RobotInterface& robot() { return *robot_; }

 private:
  int n_;
  IdealRobot rest_;
  std::unique_ptr<RobotInterface> robot_;
  SimulatedRobot* simulated_;  // robot_ when simulated, else nullptr
  std::vector<int> joints_;
  RobotState robot_state_;
  RobotCommand robot_command_;
  double t_last_ = 0.0;
  bool has_read_ = false;
};

}  // namespace spacehil
