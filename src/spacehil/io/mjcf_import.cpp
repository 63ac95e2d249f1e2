#include "spacehil/io/mjcf_import.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <vector>

#include "spacehil/io/import_common.hpp"
#include "spacehil/model/error.hpp"

namespace spacehil::io {
namespace {

using detail::align_z_to;
using detail::combine;
using detail::expressed_in;
using detail::Frame;

using detail::fmt;

struct MjcfError : detail::ImportError {
  explicit MjcfError(std::string source) : ImportError("MJCF", std::move(source)) {}
};

// MuJoCo's parser keeps global state while it reads (one model at a time).
std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

ModelPtr load(const std::string& path, const mjVFS* vfs, const MjcfError& fail) {
  char err[2000] = "";
  mjModel* m = nullptr;
  {
    const std::lock_guard<std::mutex> lock(load_mutex());
    m = mj_loadXML(path.c_str(), vfs, err, sizeof err);
  }
  if (m == nullptr) {
    std::string msg = err;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    fail("MuJoCo cannot load it: " + (msg.empty() ? std::string("no reason given") : msg));
  }
  return ModelPtr(m);
}

Frame frame_of(const mjtNum* pos, const mjtNum* quat) {
  mjtNum R[9];
  mju_quat2Mat(R, quat);
  Frame f;
  for (int r = 0; r < 3; ++r) {
    f.p[r] = pos[r];
    for (int c = 0; c < 3; ++c) f.R(r, c) = R[3 * r + c];
  }
  return f;
}

std::string name_of(const mjModel& m, mjtObj type, int id, const char* fallback) {
  const char* n = mj_id2name(&m, type, id);
  return n != nullptr && *n != '\0' ? std::string(n) : fallback + std::to_string(id);
}

// Body b's mass properties in its own body frame (MuJoCo keeps them in the principal frame).
RigidBodyInertia body_inertia(const mjModel& m, int b) {
  const Frame T_body_i = frame_of(m.body_ipos + 3 * b, m.body_iquat + 4 * b);
  const Vector3d d(m.body_inertia[3 * b], m.body_inertia[3 * b + 1], m.body_inertia[3 * b + 2]);
  return {m.body_mass[b], T_body_i.p, T_body_i.R * d.asDiagonal() * T_body_i.R.transpose()};
}

// Where each MuJoCo body ended up: the link it is part of (-1: the base) and its frame there.
struct Placement {
  int link = -1;
  Frame T_owner_body;
};

// The file's own geoms as the shapes render draws (Arm::visuals), in the frame of the link each
// body is merged into; meshes as MuJoCo compiled them (their triangles, in the geom's frame).
// Left out: geoms of bodies that are not part of the system (welded to the world of a
// fixed-base arm), planes and height fields, and geoms MuJoCo does not show by default (group
// 3 and above) or that are fully transparent.
void add_geoms(const mjModel& m, const std::vector<Placement>& at, int root, bool spacecraft, Arm& arm) {
  for (int g = 0; g < m.ngeom; ++g) {
    const int b = m.geom_bodyid[g];
    if (b == 0 || (!spacecraft && at[static_cast<std::size_t>(b)].link < 0)) continue;
    if (spacecraft && b != root) {
      int top = b;
      while (m.body_parentid[top] != 0) top = m.body_parentid[top];
      if (top != root) continue;
    }
    const float* rgba = m.geom_matid[g] >= 0 ? m.mat_rgba + 4 * m.geom_matid[g] : m.geom_rgba + 4 * g;
    if (m.geom_group[g] >= 3 || rgba[3] == 0.0f) continue;
    Visual v;
    switch (m.geom_type[g]) {
      case mjGEOM_BOX: v.type = ShapeType::Box; break;
      case mjGEOM_SPHERE: v.type = ShapeType::Sphere; break;
      case mjGEOM_CYLINDER: v.type = ShapeType::Cylinder; break;
      case mjGEOM_CAPSULE: v.type = ShapeType::Capsule; break;
      case mjGEOM_ELLIPSOID: v.type = ShapeType::Ellipsoid; break;
      case mjGEOM_MESH: {
        v.type = ShapeType::Mesh;
        const int k = m.geom_dataid[g];
        v.mesh = name_of(m, mjOBJ_MESH, k, "mesh");
        v.mesh_vertices.assign(m.mesh_vert + 3 * m.mesh_vertadr[k],
                               m.mesh_vert + 3 * (m.mesh_vertadr[k] + m.mesh_vertnum[k]));
        v.mesh_faces.assign(m.mesh_face + 3 * m.mesh_faceadr[k],
                            m.mesh_face + 3 * (m.mesh_faceadr[k] + m.mesh_facenum[k]));
        break;
      }
      default: continue;  // plane, height field
    }
    const Placement& pb = at[static_cast<std::size_t>(b)];
    const Frame T = pb.T_owner_body * frame_of(m.geom_pos + 3 * g, m.geom_quat + 4 * g);
    v.source_link = name_of(m, mjOBJ_BODY, b, "body");
    v.link = pb.link;
    v.size = Vector3d(m.geom_size[3 * g], m.geom_size[3 * g + 1], m.geom_size[3 * g + 2]);
    v.R_link_visual = T.R;
    v.p_link_visual = T.p;
    v.rgba = Eigen::Vector4d(rgba[0], rgba[1], rgba[2], rgba[3]);
    arm.visuals.push_back(std::move(v));
  }
  arm.base_visuals_are_satellite = spacecraft;
}

MjcfSystem convert(const mjModel& m, const std::string& source, const MjcfOptions& options) {
  const MjcfError fail(source);
  MjcfSystem sys;
  Arm& arm = sys.arm;
  // MuJoCo's names buffer starts with the model's name (<mujoco model="...">).
  arm.name = m.names[0] != '\0' ? std::string(m.names) : std::string("mjcf_robot");
  std::vector<std::string> notes;

  // The base: the world, or the one top-level body (the spacecraft).
  int root = 0;
  if (options.root_is_spacecraft) {
    std::vector<int> top;
    for (int b = 1; b < m.nbody; ++b)
      if (m.body_parentid[b] == 0) top.push_back(b);
    if (top.size() != 1) {
      std::string names;
      for (int b : top) names += (names.empty() ? "'" : ", '") + name_of(m, mjOBJ_BODY, b, "body") + "'";
      fail(std::to_string(top.size()) + " top-level bodies" + (names.empty() ? "" : " (" + names + ")") +
           "; with root_is_spacecraft the spacecraft is the one body in <worldbody>");
    }
    root = top[0];
    const std::string rn = name_of(m, mjOBJ_BODY, root, "body");
    if (m.body_jntnum[root] > 1 ||
        (m.body_jntnum[root] == 1 && m.jnt_type[m.body_jntadr[root]] != mjJNT_FREE))
      fail("the spacecraft body '" + rn + "' may have a free joint or none, not " +
           (m.body_jntnum[root] > 1 ? "several joints" : "a hinge, slide or ball joint"));
  }

  std::vector<Placement> at(static_cast<std::size_t>(m.nbody));
  std::vector<RigidBodyInertia> base_parts;
  std::vector<std::vector<RigidBodyInertia>> link_parts(kMaxJoints);
  std::vector<int> merged_into(static_cast<std::size_t>(m.nbody), -2);  // -2: not merged
  double static_mass = 0.0;
  if (options.root_is_spacecraft) base_parts.push_back(body_inertia(m, root));
  std::vector<std::string> realigned;

  for (int b = 1; b < m.nbody; ++b) {
    if (b == root) continue;
    const int p = m.body_parentid[b];
    if (options.root_is_spacecraft) {
      int top = b;
      while (m.body_parentid[top] != 0) top = m.body_parentid[top];
      if (top != root) continue;  // cannot happen: one top-level body
    }
    const Placement& pa = at[static_cast<std::size_t>(p)];
    const Frame T_owner_b0 = pa.T_owner_body * frame_of(m.body_pos + 3 * b, m.body_quat + 4 * b);
    const std::string bn = name_of(m, mjOBJ_BODY, b, "body");
    const int nj = m.body_jntnum[b];
    Placement& here = at[static_cast<std::size_t>(b)];
    if (nj == 0) {  // welded to the body above
      here = {pa.link, T_owner_b0};
      merged_into[static_cast<std::size_t>(b)] = pa.link;
      const RigidBodyInertia part = expressed_in(T_owner_b0, body_inertia(m, b));
      if (pa.link >= 0) {
        link_parts[static_cast<std::size_t>(pa.link)].push_back(part);
      } else if (options.root_is_spacecraft) {
        base_parts.push_back(part);
      } else {
        static_mass += part.mass;
      }
      arm.frames.push_back({bn, pa.link, T_owner_b0.R, T_owner_b0.p});
      continue;
    }
    const int j = m.body_jntadr[b];
    const std::string jn = name_of(m, mjOBJ_JOINT, j, "joint");
    if (nj > 1)
      fail("body '" + bn + "' has " + std::to_string(nj) +
           " joints; one hinge or slide joint per body is supported (split the body)");
    const int type = m.jnt_type[j];
    if (type == mjJNT_FREE)
      fail("body '" + bn + "': free joint '" + jn + "'; only the spacecraft may float" +
           (options.root_is_spacecraft ? "" : " (root_is_spacecraft: true)"));
    if (type == mjJNT_BALL)
      fail("body '" + bn + "': ball joint '" + jn + "' is not supported (hinge and slide only)");
    if (m.qpos0[m.jnt_qposadr[j]] != 0.0)
      fail("joint '" + jn + "' has ref = " + fmt(m.qpos0[m.jnt_qposadr[j]]) +
           (type == mjJNT_SLIDE ? " m" : " rad") +
           "; joint positions are measured from the body's pose in the file (ref 0)");
    if (arm.n == kMaxJoints)
      fail("more than " + std::to_string(kMaxJoints) + " joints (at joint '" + jn + "'); at most " +
           std::to_string(kMaxJoints) + " are supported");
    const Vector3d axis(m.jnt_axis[3 * j], m.jnt_axis[3 * j + 1], m.jnt_axis[3 * j + 2]);
    const Matrix3d R_align = align_z_to(axis.normalized());
    if (!R_align.isIdentity(1e-15)) realigned.push_back(jn);
    const Frame T_body_L{R_align, Vector3d(m.jnt_pos[3 * j], m.jnt_pos[3 * j + 1], m.jnt_pos[3 * j + 2])};
    const Frame T_parent_L = T_owner_b0 * T_body_L;
    const int i = arm.n++;
    Link& L = arm.links[i];
    L.name = bn;
    L.joint_name = jn;
    L.type = type == mjJNT_SLIDE ? JointType::Prismatic : JointType::Revolute;
    L.parent = pa.link;
    L.R_parent_link = T_parent_L.R;
    L.p_parent_link = T_parent_L.p;
    if (m.jnt_limited[j]) {
      const double lo = m.jnt_range[2 * j], hi = m.jnt_range[2 * j + 1];
      if (!(lo < hi))
        fail("joint '" + jn + "': range [" + fmt(lo) + ", " + fmt(hi) + "] is inverted or empty");
      L.limits.position_min = lo;
      L.limits.position_max = hi;
    }
    for (int a = 0; a < m.nu; ++a)
      if (m.actuator_trntype[a] == mjTRN_JOINT && m.actuator_trnid[2 * a] == j &&
          m.actuator_forcelimited[a]) {
        const double f = std::max(std::abs(m.actuator_forcerange[2 * a]),
                                  std::abs(m.actuator_forcerange[2 * a + 1]));
        L.limits.torque_max = f * std::abs(m.actuator_gear[6 * a]);
      }
    here = {i, T_body_L.inverse()};
    link_parts[static_cast<std::size_t>(i)].push_back(expressed_in(here.T_owner_body, body_inertia(m, b)));
  }
  if (arm.n == 0) fail("no hinge or slide joint below the " +
                       std::string(options.root_is_spacecraft ? "spacecraft body" : "world"));

  for (int i = 0; i < arm.n; ++i) {
    Link& L = arm.links[i];
    L.inertia = combine(link_parts[static_cast<std::size_t>(i)]);
    if (!(L.inertia.mass > 0.0))
      fail("body '" + L.name + "' (moved by joint '" + L.joint_name +
           "', with the bodies welded to it) has no mass");
    if (options.make_inertia_physical && !satisfies_triangle_inequality(L.inertia.I_com_F)) {
      make_inertia_physical(L.inertia.I_com_F);
      notes.push_back("body '" + L.name + "': inertia breaks A + B >= C; the two smaller moments "
                      "were raised");
    }
  }
  if (options.root_is_spacecraft) {
    const RigidBodyInertia sc = combine(base_parts);
    if (!(sc.mass > 0.0))
      fail("the spacecraft body '" + name_of(m, mjOBJ_BODY, root, "body") + "' has no mass");
    sys.satellite.mass = sc.mass;
    sys.satellite.I_com_sat = sc.I_com_F;
    sys.satellite.r_q_sat = -sc.com_F;
    sys.satellite.R_sat_base.setIdentity();
    notes.push_back("loaded from MJCF '" + source + "' by MuJoCo " + mj_versionString() +
                    "'s parser; spacecraft = body '" + name_of(m, mjOBJ_BODY, root, "body") + "' (" +
                    fmt(sc.mass) + " kg with the bodies welded to it), " + std::to_string(arm.n) +
                    " joints");
  } else {
    notes.push_back("loaded from MJCF '" + source + "' by MuJoCo " + mj_versionString() +
                    "'s parser; arm base = the world frame, " + std::to_string(arm.n) + " joints" +
                    (static_mass > 0.0 ? "; " + fmt(static_mass) + " kg welded to the world is static"
                                       : std::string()));
  }

  add_geoms(m, at, root, options.root_is_spacecraft, arm);

  // Sites are named frames too; end effectors are looked up among sites, then bodies.
  std::map<std::string, Placement> site_at, body_at;
  for (int s = 0; s < m.nsite; ++s) {
    const int b = m.site_bodyid[s];
    const Placement& pb = at[static_cast<std::size_t>(b)];
    const Frame T = pb.T_owner_body * frame_of(m.site_pos + 3 * s, m.site_quat + 4 * s);
    const std::string sn = name_of(m, mjOBJ_SITE, s, "site");
    site_at[sn] = {pb.link, T};
    arm.frames.push_back({sn, pb.link, T.R, T.p});
  }
  std::vector<std::string> ee_names = options.end_effectors;
  for (int b = 1; b < m.nbody; ++b) {
    const Placement& pb = at[static_cast<std::size_t>(b)];
    if (b != root && pb.link < 0 && merged_into[static_cast<std::size_t>(b)] == -2) continue;
    body_at[name_of(m, mjOBJ_BODY, b, "body")] = pb;
  }
  if (ee_names.empty()) {
    for (int b = 1; b < m.nbody; ++b) {
      const Placement& pb = at[static_cast<std::size_t>(b)];
      if (b == root || pb.link < 0) continue;
      bool leaf = true;
      for (int c = b + 1; c < m.nbody && leaf; ++c) leaf = m.body_parentid[c] != b;
      if (leaf) ee_names.push_back(name_of(m, mjOBJ_BODY, b, "body"));
    }
  }
  if (static_cast<int>(ee_names.size()) > kMaxEndEffectors)
    fail(std::to_string(ee_names.size()) + " end effectors; at most " +
         std::to_string(kMaxEndEffectors) + " are supported (name them)");
  arm.n_ee = static_cast<int>(ee_names.size());
  for (std::size_t k = 0; k < ee_names.size(); ++k) {
    auto it = site_at.find(ee_names[k]);
    if (it == site_at.end()) it = body_at.find(ee_names[k]);
    if (it == body_at.end()) fail("end effector '" + ee_names[k] + "' names no site or body");
    if (it->second.link < 0)
      fail("end effector '" + ee_names[k] + "' is fixed to the " +
           (options.root_is_spacecraft ? "spacecraft" : "world") + " (no joint moves it)");
    arm.end_effectors[k] =
        EndEffector{ee_names[k], it->second.link, it->second.T_owner_body.R, it->second.T_owner_body.p};
  }
  if (!realigned.empty()) {
    std::string names;
    for (const auto& s : realigned) names += (names.empty() ? "'" : ", '") + s + "'";
    notes.push_back("joints " + names +
                    " have an axis other than +z: their spacehil link frames are the joint "
                    "frames rotated by the smallest rotation taking z onto the axis");
  }
  arm.notes = std::move(notes);
  try {
    if (options.root_is_spacecraft) validate(sys.satellite);
    validate(arm);
  } catch (const ModelError& e) {
    fail(e.what());
  }
  return sys;
}

}  // namespace

MjcfSystem system_from_mjcf_file(const std::string& path, const MjcfOptions& options) {
  const MjcfError fail(path);
  if (!std::filesystem::is_regular_file(path)) fail("no such file");
  const ModelPtr m = load(path, nullptr, fail);
  return convert(*m, path, options);
}

MjcfSystem system_from_mjcf_string(const std::string& xml, const std::string& source_name,
                                   const MjcfOptions& options) {
  const MjcfError fail(source_name);
  // MuJoCo 2.2 reads documents from memory through its virtual file system.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "spacehil_robot.xml";
  const int size = static_cast<int>(xml.size());
  if (mj_makeEmptyFileVFS(vfs.get(), name, size) != 0) fail("cannot hand the document to MuJoCo");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
  struct Cleanup {
    mjVFS* v;
    ~Cleanup() { mj_deleteVFS(v); }
  } cleanup{vfs.get()};
  const ModelPtr m = load(name, vfs.get(), fail);
  return convert(*m, source_name, options);
}

}  // namespace spacehil::io
