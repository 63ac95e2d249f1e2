#pragma once
// MJCF (MuJoCo XML) import: MuJoCo's own parser and compiler (mj_loadXML) read the file, and the
// compiled mjModel is converted, so defaults classes, includes, inertia from geometry and every
// other MJCF rule mean what they mean in MuJoCo. (MuJoCo also reads URDF this way.)
//
// Conversion rules (the same as for URDF trees, io/urdf.hpp):
// - root_is_spacecraft: the one top-level body (a child of the world; a free joint or no joint)
//   is the spacecraft, with every body welded to it (no joint); Pi_sat has its origin at that
//   body's CoM and the root body's axes; the arm base frame is the root body frame.
//   Otherwise the world is the arm base (a fixed-base arm, to be mounted on the scenario's
//   satellite): bodies welded to the world are static and not part of the arm.
// - Every body with one hinge or slide joint is a link of the tree (MuJoCo numbers bodies depth
//   first, children in document order: our link order). Its spacehil link frame is the joint
//   frame: origin at the joint's anchor, z along its axis (smallest rotation, as for URDF).
//   Bodies without a joint are merged into the body above them (parallel-axis theorem); their
//   frames, and every site, are kept as named frames.
// - Mass properties: MuJoCo's compiled body_mass, body_ipos/iquat and body_inertia.
// - Limits: joint range when the joint is limited; the effort limit from a force-limited motor
//   on the joint (|forcerange| * |gear|); no velocity limits (MJCF has none).
// - End effectors: the sites or bodies named (a site first), in that order; none named: every
//   leaf body below a joint, in body order.
// Rejected, with the body or joint named: ball joints, free joints other than the spacecraft's,
// several joints in one body, a joint with a non-zero reference angle (ref), a massless moving
// body, more than kMaxJoints joints or kMaxEndEffectors end effectors, and whatever MuJoCo's
// parser reports (its message, which gives the line of the file).
#include <string>
#include <vector>

#include "spacehil/model/model.hpp"

namespace spacehil::io {

struct MjcfOptions {
  bool root_is_spacecraft = false;  // as the scenario key: the world is the arm base
  std::vector<std::string> end_effectors;
  bool make_inertia_physical = false;
};

struct MjcfSystem {
  Satellite satellite;  // root_is_spacecraft only (else zero mass: the scenario gives one)
  Arm arm;
};

// `path`: an MJCF (or URDF) file; assets and includes relative to it.
MjcfSystem system_from_mjcf_file(const std::string& path, const MjcfOptions& options = {});
// The document itself (files it includes or meshes it names are looked for relative to the
// current directory); source_name is used in messages.
MjcfSystem system_from_mjcf_string(const std::string& xml, const std::string& source_name,
                                   const MjcfOptions& options = {});

}  // namespace spacehil::io
