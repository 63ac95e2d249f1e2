#pragma once
// A model of the scenario's robot read from a URDF apart from the robot itself (the test-bed's
// physical arm, the emulation's compensation model), kept with its document so that a logged
// scenario reloads without the file.
#include <string>

#include "spacehil/model/model.hpp"

namespace spacehil {

struct RobotModelFile {
  Arm arm;  // n == 0: none given
  std::string urdf_text, base_link, tip_link;
};

}  // namespace spacehil
