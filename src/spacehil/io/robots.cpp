#include "spacehil/io/robots.hpp"

#include <cstdlib>

#include "spacehil/io/import_common.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/model/error.hpp"

namespace spacehil::io {
namespace {

// Every link frame in the arm base frame at theta = 0.
std::vector<detail::Frame> zero_pose_frames(const Arm& arm) {
  std::vector<detail::Frame> T(static_cast<std::size_t>(arm.n));
  for (int i = 0; i < arm.n; ++i) {
    const Link& L = arm.links[i];
    const detail::Frame placement{L.R_parent_link, L.p_parent_link};
    T[i] = L.parent < 0 ? placement : T[L.parent] * placement;
  }
  return T;
}

}  // namespace

std::vector<std::string> robot_names() { return {"iiwa14", "iiwa14_urdf"}; }

std::string builtin_robots_dir() {
  if (const char* e = std::getenv("SPACEHIL_ROBOTS_DIR"); e != nullptr && *e != '\0') return e;
  return SPACEHIL_ROBOTS_DIR;
}

std::vector<Visual> iiwa14_shapes_in(const Arm& dh_arm) {
  const Arm urdf = iiwa14_urdf();
  if (dh_arm.n != urdf.n)
    throw ModelError("iiwa14 shapes: arm '" + dh_arm.name + "' has " + std::to_string(dh_arm.n) +
                     " joints, the iiwa 14 has " + std::to_string(urdf.n));
  // Both base frames are the robot's mounting flange (z up, x forward): only the link frames
  // differ (DH vs URDF axes, and the sign of joints 2, 4, 6, which is no difference at zero).
  const std::vector<detail::Frame> T_base_dh = zero_pose_frames(dh_arm);
  const std::vector<detail::Frame> T_base_urdf = zero_pose_frames(urdf);
  std::vector<Visual> out = urdf.visuals;
  for (Visual& v : out) {
    if (v.link < 0) continue;
    const detail::Frame T_dh_visual = T_base_dh[v.link].inverse() * T_base_urdf[v.link] *
                                      detail::Frame{v.R_link_visual, v.p_link_visual};
    v.R_link_visual = T_dh_visual.R;
    v.p_link_visual = T_dh_visual.p;
  }
  return out;
}

Arm robot_by_name(const std::string& name) {
  if (name == "iiwa14") {
    Arm arm = builtin::iiwa14_paper();
    arm.visuals = iiwa14_shapes_in(arm);
    arm.visual_dir = builtin_robots_dir();
    arm.visuals_optional = true;
    return arm;
  }
  if (name == "iiwa14_urdf") return iiwa14_urdf();
  std::string known;
  for (const auto& n : robot_names()) known += (known.empty() ? "" : ", ") + n;
  throw ModelError("unknown robot '" + name + "' (known: " + known + ")");
}

}  // namespace spacehil::io
