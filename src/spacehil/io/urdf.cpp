#include "spacehil/io/urdf.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <numbers>
#include <sstream>
#include <vector>

#include "spacehil/io/import_common.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/rotations.hpp"

namespace spacehil::io {
namespace {

using detail::align_z_to;
using detail::combine;
using detail::Frame;

using detail::fmt;

struct UrdfError : detail::ImportError {
  explicit UrdfError(std::string source) : ImportError("URDF", std::move(source)) {}
};

std::string fmt(const Vector3d& v) {
  std::ostringstream os;
  os.precision(6);
  os << v[0] << ", " << v[1] << ", " << v[2];
  return os.str();
}

std::string joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

bool is_arm_joint(int type) {
  return type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS;
}

Frame frame_from_pose(const urdf::Pose& pose) {
  Frame f;
  // urdfdom stores the rpy of the XML as a unit quaternion, R = Rz(yaw) Ry(pitch) Rx(roll).
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  f.R = q.normalized().toRotationMatrix();
  f.p = Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return f;
}

bool finite_pose(const urdf::Pose& pose) {
  const double v[] = {pose.position.x, pose.position.y, pose.position.z, pose.rotation.x,
                      pose.rotation.y, pose.rotation.z, pose.rotation.w};
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// Collects urdfdom's console_bridge messages while a parse runs (urdfdom reports why it failed
// only there, and some errors it logs without failing the parse).
class CaptureUrdfdomLog : public console_bridge::OutputHandler {
 public:
  CaptureUrdfdomLog() { console_bridge::useOutputHandler(this); }
  ~CaptureUrdfdomLog() override { console_bridge::restorePreviousOutputHandler(); }
  CaptureUrdfdomLog(const CaptureUrdfdomLog&) = delete;
  CaptureUrdfdomLog& operator=(const CaptureUrdfdomLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
  }
  std::vector<std::string> errors;
};

std::mutex& parse_mutex() {
  static std::mutex m;
  return m;
}

// Mass properties of one URDF link in its own link frame, checked.
RigidBodyInertia link_inertia(const urdf::Link& link, const UrdfError& fail) {
  const urdf::Inertial& in = *link.inertial;
  const std::string who = "link '" + link.name + "'";
  if (!std::isfinite(in.mass)) fail(who + ": inertial mass is not finite");
  if (!(in.mass > 0.0)) fail(who + ": inertial mass must be positive, got " + fmt(in.mass) + " kg");
  if (!finite_pose(in.origin)) fail(who + ": inertial origin has non-finite entries");
  Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I.allFinite()) fail(who + ": inertia tensor has non-finite entries");
  const Vector3d p = principal_moments(I);
  if (!(p[0] > 0.0)) {
    fail(who + ": inertia tensor is not positive definite (principal moments " + fmt(p) +
         " kg m^2)");
  }
  const Frame T_link_com = frame_from_pose(in.origin);
  RigidBodyInertia b;
  b.mass = in.mass;
  b.com_F = T_link_com.p;
  b.I_com_F = T_link_com.R * I * T_link_com.R.transpose();
  return b;
}

double subtree_mass(const urdf::Link& link) {
  double m = (link.inertial && std::isfinite(link.inertial->mass)) ? link.inertial->mass : 0.0;
  for (const auto& c : link.child_links) m += subtree_mass(*c);
  return m;
}

// The drawn shapes of one URDF link whose frame is T_body_link in the frame of body `index`.
void add_shapes(const urdf::Link& link, const Frame& T_body_link, int index, UrdfShapes which,
                std::vector<Visual>& out, const UrdfError& fail) {
  if (which == UrdfShapes::None) return;
  std::vector<std::pair<urdf::GeometrySharedPtr, urdf::Pose>> shapes;
  Eigen::Vector4d rgba(-1.0, 0.0, 0.0, 0.0);
  if (which == UrdfShapes::Visual) {
    for (const auto& v : link.visual_array) {
      shapes.emplace_back(v->geometry, v->origin);
      if (v->material && v->material->color.r >= 0.0 && shapes.size() == 1) {
        const urdf::Color& c = v->material->color;
        rgba = Eigen::Vector4d(c.r, c.g, c.b, c.a);
      }
    }
  } else {
    for (const auto& c : link.collision_array) shapes.emplace_back(c->geometry, c->origin);
  }
  const std::string who = "link '" + link.name + "': " +
                          (which == UrdfShapes::Visual ? "<visual>" : "<collision>") + " ";
  for (const auto& [g, origin] : shapes) {
    if (!g) continue;
    if (!finite_pose(origin)) fail(who + "origin has non-finite entries");
    Visual v;
    v.source_link = link.name;
    v.link = index;
    const Frame T = T_body_link * frame_from_pose(origin);
    v.R_link_visual = T.R;
    v.p_link_visual = T.p;
    v.rgba = rgba;
    auto positive = [&](const Vector3d& size, const char* what) {
      if (!size.allFinite() || !(size.minCoeff() > 0.0))
        fail(who + what + " must be finite and positive, got " + fmt(size));
      return size;
    };
    switch (g->type) {
      case urdf::Geometry::BOX: {
        const auto& d = static_cast<const urdf::Box&>(*g).dim;
        v.type = ShapeType::Box;
        v.size = 0.5 * positive(Vector3d(d.x, d.y, d.z), "box size");
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(*g);
        v.type = ShapeType::Cylinder;
        const Vector3d rl = positive(Vector3d(c.radius, c.length, 1.0), "cylinder radius, length");
        v.size = Vector3d(rl[0], 0.5 * rl[1], 0.0);
        break;
      }
      case urdf::Geometry::SPHERE: {
        v.type = ShapeType::Sphere;
        v.size = Vector3d(positive(Vector3d::Constant(static_cast<const urdf::Sphere&>(*g).radius),
                                   "sphere radius")[0],
                          0.0, 0.0);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*g);
        v.type = ShapeType::Mesh;
        if (m.filename.empty()) fail(who + "mesh has no filename");
        v.mesh = m.filename;
        v.mesh_scale = positive(Vector3d(m.scale.x, m.scale.y, m.scale.z), "mesh scale");
        break;
      }
    }
    out.push_back(std::move(v));
  }
}

// One rigid body of the arm: the URDF links attached to `root` by fixed joints, with their
// frames in the body frame.
struct Body {
  std::vector<std::string> links;
  std::map<std::string, Frame> T_body_link;
  std::vector<RigidBodyInertia> parts;  // in the body frame
};

// Walks down from `root` through fixed joints. `next_chain_joint` (may be null) ends the body;
// any other moving joint starts a side branch that is ignored (noted).
void collect_body(const urdf::Link& link, const Frame& T_body_link,
                  const urdf::Joint* next_chain_joint, Body& body, std::vector<std::string>& notes,
                  const UrdfError& fail) {
  body.links.push_back(link.name);
  body.T_body_link[link.name] = T_body_link;
  if (link.inertial) {
    const RigidBodyInertia b = link_inertia(link, fail);
    body.parts.push_back({b.mass, T_body_link.R * b.com_F + T_body_link.p,
                          T_body_link.R * b.I_com_F * T_body_link.R.transpose()});
  }
  for (const auto& j : link.child_joints) {
    if (j.get() == next_chain_joint) continue;
    const auto child = std::find_if(link.child_links.begin(), link.child_links.end(),
                                    [&](const auto& c) { return c->name == j->child_link_name; });
    if (child == link.child_links.end()) fail("joint '" + j->name + "': child link not found");
    if (j->type == urdf::Joint::FIXED) {
      if (!finite_pose(j->parent_to_joint_origin_transform))
        fail("joint '" + j->name + "': origin has non-finite entries");
      collect_body(**child, T_body_link * frame_from_pose(j->parent_to_joint_origin_transform),
                   next_chain_joint, body, notes, fail);
    } else {
      notes.push_back("side branch at " + joint_type_name(j->type) + " joint '" + j->name +
                      "' (child link '" + (*child)->name + "', " + fmt(subtree_mass(**child)) +
                      " kg) is not on the chain and was ignored");
    }
  }
}

urdf::ModelInterfaceSharedPtr parse(const std::string& xml, const UrdfError& fail) {
  urdf::ModelInterfaceSharedPtr model;
  std::lock_guard<std::mutex> lock(parse_mutex());
  CaptureUrdfdomLog capture;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    capture.errors.push_back(e.what());
    model.reset();
  }
  if (!model || !capture.errors.empty()) {
    std::string why;
    for (const auto& e : capture.errors) why += (why.empty() ? "" : "; ") + e;
    if (why.empty()) why = "urdfdom could not parse it";
    fail("malformed URDF: " + why);
  }
  return model;
}

// Limits of a moving joint from its <limit> (revolute and prismatic need one; continuous:
// unlimited position).
JointLimits joint_limits(const urdf::Joint& j, const UrdfError& fail) {
  JointLimits lim;
  if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::PRISMATIC) {
    if (!j.limits) fail(joint_type_name(j.type) + " joint '" + j.name + "' has no <limit>");
    if (!(j.limits->lower < j.limits->upper))
      fail("joint '" + j.name + "': lower limit " + fmt(j.limits->lower) +
           " must be below upper limit " + fmt(j.limits->upper));
    lim.position_min = j.limits->lower;
    lim.position_max = j.limits->upper;
  }
  if (j.limits) {
    if (!(j.limits->velocity > 0.0))
      fail("joint '" + j.name + "': velocity limit must be positive, got " +
           fmt(j.limits->velocity));
    if (!(j.limits->effort > 0.0))
      fail("joint '" + j.name + "': effort limit must be positive, got " + fmt(j.limits->effort));
    lim.velocity_max = j.limits->velocity;
    lim.torque_max = j.limits->effort;
  }
  return lim;
}

// ---- Whole trees (the spacecraft as root) ----

// One rigid body of a tree: URDF links joined by fixed joints, their frames in the body frame,
// and the moving joints that leave it (with the frame of their parent link in the body frame).
struct TreeBody {
  std::vector<std::string> links;
  std::vector<Frame> T_body_links;
  std::vector<RigidBodyInertia> parts;  // in the body frame
  std::vector<std::pair<const urdf::Joint*, Frame>> exits;
};

void collect_tree_body(const urdf::Link& link, const Frame& T_body_link, TreeBody& body,
                       std::set<std::string>& visited, const UrdfError& fail) {
  if (!visited.insert(link.name).second)
    fail("a loop in the tree: link '" + link.name + "' is reached twice from the root link");
  body.links.push_back(link.name);
  body.T_body_links.push_back(T_body_link);
  if (link.inertial) {
    const RigidBodyInertia b = link_inertia(link, fail);
    body.parts.push_back({b.mass, T_body_link.R * b.com_F + T_body_link.p,
                          T_body_link.R * b.I_com_F * T_body_link.R.transpose()});
  }
  for (const auto& j : link.child_joints) {
    const auto child = std::find_if(link.child_links.begin(), link.child_links.end(),
                                    [&](const auto& c) { return c->name == j->child_link_name; });
    if (child == link.child_links.end()) fail("joint '" + j->name + "': child link not found");
    if (!finite_pose(j->parent_to_joint_origin_transform))
      fail("joint '" + j->name + "': origin has non-finite entries");
    switch (j->type) {
      case urdf::Joint::FIXED:
        collect_tree_body(**child,
                          T_body_link * frame_from_pose(j->parent_to_joint_origin_transform), body,
                          visited, fail);
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC:
        if (j->mimic)
          fail("joint '" + j->name + "' mimics joint '" + j->mimic->joint_name +
               "'; coupled joints are not supported");
        body.exits.emplace_back(j.get(), T_body_link);
        break;
      default:
        fail("joint '" + j->name + "' is " + joint_type_name(j->type) +
             "; only revolute, continuous, prismatic and fixed joints are supported");
    }
  }
}

// Position of every <joint> in the document: urdfdom keeps joints in a map sorted by name, so
// the file's order (which a user reads as "first arm, second arm") is taken from the XML.
std::map<std::string, int> joint_document_order(const std::string& xml) {
  std::map<std::string, int> order;
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  int k = 0;
  for (const TiXmlElement* j = robot ? robot->FirstChildElement("joint") : nullptr; j != nullptr;
       j = j->NextSiblingElement("joint"))
    if (const char* name = j->Attribute("name")) order.emplace(name, k++);
  return order;
}

struct TreeBuilder {
  const urdf::ModelInterface& model;
  const UrdfError& fail;
  Arm& arm;
  std::vector<std::string>& notes;
  std::map<std::string, std::pair<int, Frame>> frame_of_link;  // link -> (body, T_body_link)
  std::vector<std::string> realigned;
  std::set<std::string> visited;

  UrdfShapes shapes;

  void record(const TreeBody& body, int index) {
    for (std::size_t k = 0; k < body.links.size(); ++k) {
      frame_of_link[body.links[k]] = {index, body.T_body_links[k]};
      add_shapes(*model.getLink(body.links[k]), body.T_body_links[k], index, shapes, arm.visuals,
                 fail);
      if (k > 0 || index < 0)
        arm.frames.push_back({body.links[k], index, body.T_body_links[k].R, body.T_body_links[k].p});
    }
  }

  const std::map<std::string, int>& order;

  // The moving joints leaving `body` (link index `index`, -1: the spacecraft), depth first, in
  // the order of the document.
  void add_children(TreeBody body, int index) {
    std::stable_sort(body.exits.begin(), body.exits.end(), [&](const auto& a, const auto& b) {
      return position(a.first->name) < position(b.first->name);
    });
    for (const auto& [j, T_body_parent] : body.exits) {
      if (arm.n == kMaxJoints)
        fail("more than " + std::to_string(kMaxJoints) + " moving joints (at joint '" + j->name +
             "'); at most " + std::to_string(kMaxJoints) + " are supported");
      const Vector3d axis_raw(j->axis.x, j->axis.y, j->axis.z);
      if (!axis_raw.allFinite() || !(axis_raw.norm() > 1e-9))
        fail("joint '" + j->name + "': axis must be a finite non-zero vector");
      const Matrix3d R_align = align_z_to(axis_raw.normalized());
      if (!R_align.isIdentity(1e-15)) realigned.push_back(j->name);
      const Frame T_body_Li = T_body_parent * frame_from_pose(j->parent_to_joint_origin_transform) *
                              Frame{R_align, Vector3d::Zero()};
      const int i = arm.n++;
      Link& L = arm.links[i];
      L.name = j->child_link_name;
      L.joint_name = j->name;
      L.type = j->type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
      L.parent = index;
      L.R_parent_link = T_body_Li.R;
      L.p_parent_link = T_body_Li.p;
      L.limits = joint_limits(*j, fail);
      TreeBody child;
      collect_tree_body(*model.getLink(j->child_link_name),
                        Frame{R_align.transpose(), Vector3d::Zero()}, child, visited, fail);
      L.inertia = combine(child.parts);
      if (!(L.inertia.mass > 0.0))
        fail("link '" + L.name + "' (moved by joint '" + j->name +
             "', with the links fixed to it) has no mass; every moving body needs an <inertial>");
      if (child.links.size() > 1) {
        std::string names;
        for (std::size_t k = 1; k < child.links.size(); ++k)
          names += (names.empty() ? "'" : ", '") + child.links[k] + "'";
        notes.push_back("links " + names + " (fixed joints) merged into link '" + L.name + "'");
      }
      record(child, i);
      add_children(std::move(child), i);
    }
  }
  int position(const std::string& joint) const {
    const auto it = order.find(joint);
    return it == order.end() ? std::numeric_limits<int>::max() : it->second;
  }
};

UrdfSystem build_system(const std::string& xml, const std::string& source,
                        const UrdfTreeOptions& options) {
  const UrdfError fail(source);
  const urdf::ModelInterfaceSharedPtr model = parse(xml, fail);
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) fail("has no root link");
  UrdfSystem sys;
  Arm& arm = sys.arm;
  arm.name = model->getName();
  std::vector<std::string> notes;
  TreeBody base;
  std::set<std::string> visited;
  collect_tree_body(*root, Frame{}, base, visited, fail);
  const RigidBodyInertia sc = combine(base.parts);
  if (!(sc.mass > 0.0))
    fail("root link '" + root->name +
         "' is the spacecraft and needs an <inertial> (on it or on links fixed to it)");
  // Pi_sat: origin at the spacecraft's CoM, axes of the root link; the arm base frame is the
  // root link frame.
  sys.satellite.mass = sc.mass;
  sys.satellite.I_com_sat = sc.I_com_F;
  sys.satellite.r_q_sat = -sc.com_F;
  sys.satellite.R_sat_base.setIdentity();
  const std::map<std::string, int> order = joint_document_order(xml);
  TreeBuilder tb{*model, fail, arm, notes, {}, {}, std::move(visited), options.shapes, order};
  arm.base_visuals_are_satellite = true;
  tb.record(base, -1);
  tb.add_children(base, -1);
  if (arm.n == 0) fail("no revolute, continuous or prismatic joint below the root link");
  notes.insert(notes.begin(),
               "loaded from URDF '" + source + "' (robot '" + model->getName() +
                   "'), spacecraft = root link '" + root->name + "' (" + fmt(sc.mass) +
                   " kg with the links fixed to it), " + std::to_string(arm.n) + " joints");

  // End effectors: the links (or merged frames) named, else every leaf of the tree.
  std::vector<std::string> ee_names = options.end_effectors;
  if (ee_names.empty()) {
    for (const auto& [name, where] : tb.frame_of_link) {
      const urdf::LinkConstSharedPtr l = model->getLink(name);
      if (where.first >= 0 && l->child_joints.empty()) ee_names.push_back(name);
    }
    std::sort(ee_names.begin(), ee_names.end(), [&](const std::string& a, const std::string& b) {
      return tb.frame_of_link[a].first < tb.frame_of_link[b].first;
    });
  }
  if (static_cast<int>(ee_names.size()) > kMaxEndEffectors)
    fail(std::to_string(ee_names.size()) + " end effectors; at most " +
         std::to_string(kMaxEndEffectors) + " are supported (name them)");
  arm.n_ee = static_cast<int>(ee_names.size());
  for (std::size_t k = 0; k < ee_names.size(); ++k) {
    const auto it = tb.frame_of_link.find(ee_names[k]);
    if (it == tb.frame_of_link.end()) fail("end effector '" + ee_names[k] + "' names no link");
    if (it->second.first < 0)
      fail("end effector '" + ee_names[k] +
           "' is fixed to the spacecraft (no joint moves it)");
    arm.end_effectors[k] = EndEffector{ee_names[k], it->second.first, it->second.second.R,
                                       it->second.second.p};
  }
  if (!tb.realigned.empty()) {
    std::string names;
    for (const auto& s : tb.realigned) names += (names.empty() ? "'" : ", '") + s + "'";
    notes.push_back("joints " + names +
                    " have an axis other than +z: their spacehil link frames are the URDF joint "
                    "frames rotated by the smallest rotation taking z onto the axis");
  }
  for (int i = 0; i < arm.n; ++i) {
    Matrix3d& I = arm.links[i].inertia.I_com_F;
    if (!options.make_inertia_physical || satisfies_triangle_inequality(I)) continue;
    make_inertia_physical(I);
    notes.push_back("link '" + arm.links[i].name +
                    "': URDF inertia breaks A + B >= C; the two smaller moments were raised");
  }
  arm.notes = std::move(notes);
  try {
    validate(sys.satellite);
    validate(arm);
  } catch (const ModelError& e) {
    fail(e.what());
  }
  return sys;
}

Arm build_arm(const std::string& xml, const std::string& base_link, const std::string& tip_link,
              const std::string& source, const UrdfOptions& options) {
  const UrdfError fail(source);

  const urdf::ModelInterfaceSharedPtr model = parse(xml, fail);

  const urdf::LinkConstSharedPtr base = model->getLink(base_link);
  if (!base) fail("base link '" + base_link + "' not found");
  const urdf::LinkConstSharedPtr tip = model->getLink(tip_link);
  if (!tip) fail("tip link '" + tip_link + "' not found");

  // The chain: joints from base down to tip.
  std::vector<urdf::JointConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = tip; l->name != base_link;) {
    const urdf::JointConstSharedPtr j = l->parent_joint;
    if (!j)
      fail("no chain from base link '" + base_link + "' to tip link '" + tip_link + "' ('" +
           tip_link + "' is not below '" + base_link + "')");
    chain.insert(chain.begin(), j);
    l = model->getLink(j->parent_link_name);
    if (!l) fail("joint '" + j->name + "': parent link '" + j->parent_link_name + "' not found");
  }

  std::vector<const urdf::Joint*> arm_joints;
  for (const auto& j : chain) {
    if (j->type == urdf::Joint::FIXED) continue;
    if (!is_arm_joint(j->type))
      fail("joint '" + j->name + "' is " + joint_type_name(j->type) +
           "; only revolute, continuous and fixed joints are supported");
    if (j->mimic)
      fail("joint '" + j->name + "' mimics joint '" + j->mimic->joint_name +
           "'; coupled joints are not supported");
    arm_joints.push_back(j.get());
  }
  const int n = static_cast<int>(arm_joints.size());
  if (n == 0)
    fail("no revolute or continuous joint between base link '" + base_link + "' and tip link '" +
         tip_link + "'");
  if (n > kMaxJoints)
    fail("chain from '" + base_link + "' to '" + tip_link + "' has " + std::to_string(n) +
         " joints; at most " + std::to_string(kMaxJoints) + " are supported");

  Arm arm;
  arm.name = model->getName();
  arm.n = n;
  std::vector<std::string> notes;
  notes.push_back("loaded from URDF '" + source + "' (robot '" + model->getName() +
                  "'), chain '" + base_link + "' -> '" + tip_link + "', " + std::to_string(n) +
                  " joints");

  auto shapes_of = [&](const Body& b, int index) {
    for (const std::string& l : b.links)
      add_shapes(*model->getLink(l), b.T_body_link.at(l), index, options.shapes, arm.visuals, fail);
  };
  // Body 0: the static base.
  Body body;
  collect_body(*base, Frame{}, arm_joints[0], body, notes, fail);
  shapes_of(body, -1);
  {
    const RigidBodyInertia b = combine(body.parts);
    if (b.mass > 0.0) {
      std::string names;
      for (const auto& l : body.links) names += (names.empty() ? "'" : ", '") + l + "'";
      notes.push_back("links fixed to the arm base (" + names + ", " + fmt(b.mass) +
                      " kg) are static and not part of the arm model");
    }
  }
  std::vector<std::string> realigned;
  for (int i = 0; i < n; ++i) {
    const urdf::Joint& j = *arm_joints[i];
    if (!finite_pose(j.parent_to_joint_origin_transform))
      fail("joint '" + j.name + "': origin has non-finite entries");
    const Vector3d axis_raw(j.axis.x, j.axis.y, j.axis.z);
    if (!axis_raw.allFinite() || !(axis_raw.norm() > 1e-9))
      fail("joint '" + j.name + "': axis must be a finite non-zero vector");
    const Vector3d axis = axis_raw.normalized();
    const Matrix3d R_align = align_z_to(axis);
    if (!R_align.isIdentity(1e-15)) realigned.push_back(j.name);

    // Placement of L_i in the previous body frame (the arm base for i = 0).
    const auto parent = body.T_body_link.find(j.parent_link_name);
    if (parent == body.T_body_link.end())
      fail("joint '" + j.name + "': parent link '" + j.parent_link_name + "' not in the chain");
    // Vector3d::Zero() explicitly: `{}` would value-initialise Eigen's p, which leaves it
    // uninitialised (Eigen's default constructor does not zero), not use Frame's default.
    const Frame T_prev_Li = parent->second *
                            frame_from_pose(j.parent_to_joint_origin_transform) *
                            Frame{R_align, Vector3d::Zero()};

    Link& L = arm.links[i];
    L.name = j.child_link_name;
    L.joint_name = j.name;
    L.R_parent_link = T_prev_Li.R;
    L.p_parent_link = T_prev_Li.p;

    L.limits = joint_limits(j, fail);

    // The moving body: the child link and everything fixed to it; the URDF child frame is
    // L_i * R_align^T.
    const urdf::LinkConstSharedPtr child = model->getLink(j.child_link_name);
    if (!child) fail("joint '" + j.name + "': child link '" + j.child_link_name + "' not found");
    body = Body{};
    collect_body(*child, Frame{R_align.transpose(), Vector3d::Zero()},
                 i + 1 < n ? arm_joints[i + 1] : nullptr, body, notes, fail);
    shapes_of(body, i);
    L.inertia = combine(body.parts);
    if (!(L.inertia.mass > 0.0))
      fail("link '" + child->name + "' (moved by joint '" + j.name +
           "', with the links fixed to it) has no mass; every moving body needs an <inertial>");
    if (body.links.size() > 1) {
      std::string names;
      for (std::size_t k = 1; k < body.links.size(); ++k)
        names += (names.empty() ? "'" : ", '") + body.links[k] + "'";
      notes.push_back("links " + names + " (fixed joints) merged into link '" + child->name + "'");
    }
  }
  // End-effector frame: the tip link, in the last body's frame.
  const auto ee = body.T_body_link.find(tip_link);
  if (ee == body.T_body_link.end())
    fail("tip link '" + tip_link + "' is not rigidly attached to the last joint's link");
  make_serial(arm, ee->second.R, ee->second.p, tip_link);

  if (!realigned.empty()) {
    std::string names;
    for (const auto& s : realigned) names += (names.empty() ? "'" : ", '") + s + "'";
    notes.push_back("joints " + names +
                    " have an axis other than +z: their spacehil link frames are the URDF joint "
                    "frames rotated by the smallest rotation taking z onto the axis");
  }

  for (int i = 0; i < n; ++i) {
    Matrix3d& I = arm.links[i].inertia.I_com_F;
    if (!options.make_inertia_physical || satisfies_triangle_inequality(I)) continue;
    const Vector3d before = principal_moments(I);
    const Matrix3d change = make_inertia_physical(I);
    const Vector3d after = principal_moments(I);
    std::ostringstream os;
    os.precision(6);
    os << "link '" << arm.links[i].name << "': URDF inertia breaks A + B >= C (principal moments "
       << fmt(before) << " kg m^2); the two smaller moments were raised by "
       << (after[0] - before[0]) << " kg m^2 each (|dI|_F = " << change.norm() << ")";
    notes.push_back(os.str());
  }

  arm.notes = std::move(notes);
  try {
    validate(arm);
  } catch (const ModelError& e) {
    fail(e.what());
  }
  return arm;
}

}  // namespace

UrdfSystem system_from_urdf_string(const std::string& xml, const std::string& source_name,
                                   const UrdfTreeOptions& options) {
  return build_system(xml, source_name, options);
}

UrdfSystem system_from_urdf_file(const std::string& path, const UrdfTreeOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError("URDF '" + path + "': cannot open the file");
  std::ostringstream os;
  os << in.rdbuf();
  return build_system(os.str(), path, options);
}

Arm arm_from_urdf_string(const std::string& xml, const std::string& base_link,
                         const std::string& tip_link, const std::string& source_name,
                         const UrdfOptions& options) {
  return build_arm(xml, base_link, tip_link, source_name, options);
}

Arm arm_from_urdf_file(const std::string& path, const std::string& base_link,
                       const std::string& tip_link, const UrdfOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError("URDF '" + path + "': cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ModelError("URDF '" + path + "': read error");
  return build_arm(ss.str(), base_link, tip_link, path, options);
}

Arm iiwa14_urdf() {
  UrdfOptions options;
  options.make_inertia_physical = true;
  // Its visual meshes (COLLADA) are not shipped, its collision STLs are (lbr_description/).
  options.shapes = UrdfShapes::Collision;
  Arm arm = build_arm(std::string(iiwa14_urdf_text()), kIiwa14UrdfBaseLink, kIiwa14UrdfTipLink,
                      "built-in iiwa14_urdf (lbr-stack/lbr_fri_ros2_stack iiwa14.urdf)", options);
  arm.name = "kuka_lbr_iiwa14_r820 (lbr_fri_ros2_stack URDF, CAD inertias)";
  for (int i = 0; i < arm.n; ++i) arm.controller_joint_sign[i] = 1.0;  // KUKA's own readings
  arm.visual_dir = builtin_robots_dir();
  arm.visuals_optional = true;
  arm.notes.push_back(
      "joint angles are KUKA's controller readings (controller_joint_sign +1); they are the "
      "paper's Table 1 angles with joints 2, 4, 6 negated, and the flange frame 'link_ee' is the "
      "DH flange frame rotated 180 deg about z");
  validate(arm);
  return arm;
}

}  // namespace spacehil::io
