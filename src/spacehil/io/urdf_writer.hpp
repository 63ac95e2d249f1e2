#pragma once
// URDF export of an Arm: what `spacehil identify` writes, so that every loader that reads a robot
// from a URDF (scenario `robot: urdf:`, `spacehil model`, the test-bed) takes the identified
// model as it takes any other. Written in spacehil's own link frames: every joint axis is +z of
// its link frame, so io/urdf.cpp reads each link's inertia, frame and limits back unchanged
// (round trip tested). Joint friction goes into <dynamics damping friction> (viscous, Coulomb),
// which the loaders ignore. Links: `<base_link>`, then one per joint under its own name, the end
// effectors as fixed children (`ee_name` of each).
#include <string>
#include <vector>

#include "spacehil/model/model.hpp"

namespace spacehil::io {

struct UrdfWriteOptions {
  std::string robot_name;              // default: arm.name
  std::string base_link = "base_link";
  std::vector<double> viscous, coulomb;  // per joint (empty: no <dynamics>)
  std::vector<std::string> comments;     // lines of an XML comment at the top
};

// Throws ModelError for duplicate or empty link names.
std::string urdf_from_arm(const Arm& arm, const UrdfWriteOptions& options = {});

}  // namespace spacehil::io
