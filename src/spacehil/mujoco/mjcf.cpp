#include "spacehil/mujoco/mjcf.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "spacehil/model/error.hpp"

namespace spacehil::mujoco {
namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec3(const Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// Unit quaternion (w x y z) of a rotation matrix, w >= 0.
std::string quat(const Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

// Attributes of <inertial> after pos and mass. MuJoCo 2.2.2 diagonalises a `fullinertia` with an
// eigen solver that stops at about 1e-8 relative (a link tensor of the iiwa came back changed by
// up to 9e-8 of its size), so by default we diagonalise it ourselves to machine precision
// (Eigen's iterative solver) and write the principal frame (quat) and moments (diaginertia);
// MuJoCo then only normalises the quaternion.
std::string inertia_attributes(const Matrix3d& I, bool full) {
  const Matrix3d S = 0.5 * (I + I.transpose());
  if (full) {
    // MJCF fullinertia order: Ixx Iyy Izz Ixy Ixz Iyz.
    return "fullinertia=\"" + num(S(0, 0)) + " " + num(S(1, 1)) + " " + num(S(2, 2)) + " " +
           num(S(0, 1)) + " " + num(S(0, 2)) + " " + num(S(1, 2)) + "\"";
  }
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(S);
  Matrix3d V = es.eigenvectors();
  if (V.determinant() < 0.0) V.col(2) *= -1.0;
  const Vector3d l = es.eigenvalues();
  return "quat=\"" + quat(V) + "\" diaginertia=\"" + vec3(l) + "\"";
}

// Keeps names unique within one MJCF namespace (bodies, joints, sites, actuators).
class NameSet {
 public:
  std::string unique(const std::string& raw, const std::string& fallback) {
    const std::string base = sanitize_mjcf_name(raw, fallback);
    std::string name = base;
    for (int k = 2; used_.count(name) != 0; ++k) name = base + "_" + std::to_string(k);
    used_.insert(name);
    return name;
  }

 private:
  std::set<std::string> used_;
};

MjcfNames make_names(const Arm& arm, bool floating) {
  MjcfNames names;
  NameSet bodies, joints, sites, actuators;
  if (floating) {
    names.satellite_body = bodies.unique("satellite", "satellite");
    names.free_joint = joints.unique("satellite_free", "satellite_free");
  }
  names.base_body = bodies.unique("arm_base", "arm_base");
  for (int i = 0; i < arm.n; ++i) {
    const Link& L = arm.links[i];
    names.link_bodies.push_back(bodies.unique(L.name, "link_" + std::to_string(i + 1)));
    names.joints.push_back(joints.unique(L.joint_name, "joint_" + std::to_string(i + 1)));
  }
  names.ee_site = sites.unique("ee", "ee");
  names.ee_sites.push_back(names.ee_site);
  for (int k = 1; k < arm.n_ee; ++k)
    names.ee_sites.push_back(sites.unique(arm.end_effectors[k].name, "ee_" + std::to_string(k)));
  for (int i = 0; i < arm.n; ++i)
    names.motors.push_back(actuators.unique("motor_" + names.joints[i], "motor"));
  return names;
}

std::string indent(int depth) { return std::string(2 * static_cast<std::size_t>(depth), ' '); }

const char* kVisualGeom = R"( contype="0" conaffinity="0" group="1")";
// Detected within the margin, never active in MuJoCo's solver (its active band ends at
// margin - gap, a metre inside the box).
const std::string kMockupContact = " margin=\"" + std::to_string(kMockupMargin) + "\" gap=\"" +
                                   std::to_string(kMockupMargin + 1.0) + "\"";

// Capsule from the link origin to the next frame on the chain (next joint or end effector).
void link_geom(std::ostringstream& os, int depth, const Vector3d& to) {
  const double radius = 0.045;
  if (to.norm() < 1e-6) {
    os << indent(depth) << "<geom type=\"sphere\" size=\"" << num(radius) << "\"" << kVisualGeom
       << " rgba=\"0.9 0.5 0.1 1\"/>\n";
    return;
  }
  os << indent(depth) << "<geom type=\"capsule\" fromto=\"0 0 0 " << vec3(to) << "\" size=\""
     << num(radius) << "\"" << kVisualGeom << " rgba=\"0.9 0.5 0.1 1\"/>\n";
}

// Box whose inertia about its centre matches the principal moments of I for `mass`
// (clamped where the moments are not those of a box).
void satellite_geom(std::ostringstream& os, int depth, double mass, const Matrix3d& I) {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(0.5 * (I + I.transpose()));
  const Vector3d l = es.eigenvalues();
  Matrix3d V = es.eigenvectors();
  if (V.determinant() < 0.0) V.col(2) *= -1.0;
  Vector3d half;
  for (int k = 0; k < 3; ++k) {
    const double a2 = 1.5 * (l.sum() - 2.0 * l[k]) / std::max(mass, 1e-9);
    half[k] = std::sqrt(std::max(a2, 1e-4));
  }
  os << indent(depth) << "<geom type=\"box\" size=\"" << vec3(half) << "\" quat=\"" << quat(V)
     << "\"" << kVisualGeom << " rgba=\"0.75 0.75 0.8 1\"/>\n";
}

// The arm's shapes as MJCF: mesh assets (one per file and scale) and the geoms of each frame.
struct Shapes {
  std::vector<std::string> assets;       // <mesh .../> lines
  // frame (link; -1: arm base; kSatelliteFrame: the satellite body) -> <geom .../>
  std::map<int, std::vector<std::string>> geoms;
  bool any(int link) const { return geoms.count(link) != 0; }
};

const char* kLinkRgba = "0.9 0.5 0.1 1";
const char* kSatelliteRgba = "0.75 0.75 0.8 1";
constexpr int kSatelliteFrame = -2;

std::string lowercase_extension(const std::string& file) {
  std::string e = std::filesystem::path(file).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// <mesh> with its triangles inline: x y z per vertex, three vertex indices per face.
template <class Vertices, class Faces>
std::string inline_mesh_asset(const std::string& name, const Vertices& vertices, const Faces& faces) {
  std::ostringstream a;
  a << "<mesh name=\"" << name << "\" vertex=\"";
  for (std::size_t i = 0; i < vertices.size(); ++i) a << (i ? " " : "") << num(vertices[i]);
  a << "\" face=\"";
  for (std::size_t i = 0; i < faces.size(); ++i) a << (i ? " " : "") << faces[i];
  a << "\"/>";
  return a.str();
}

// A COLLADA mesh's triangles, the URDF's <mesh scale> applied (positive: the URDF reader
// refuses others).
std::string collada_mesh_asset(const std::string& name, const io::TriangleMesh& mesh,
                               const Vector3d& scale) {
  std::vector<double> vertices;
  vertices.reserve(3 * mesh.vertices.size());
  for (const Vector3d& p : mesh.vertices)
    for (int k = 0; k < 3; ++k) vertices.push_back(scale[k] * p[k]);
  std::vector<int> faces;
  faces.reserve(3 * mesh.triangles.size());
  for (const std::array<int, 3>& t : mesh.triangles) faces.insert(faces.end(), t.begin(), t.end());
  return inline_mesh_asset(name, vertices, faces);
}

// Throws ModelError for a mesh that cannot be found or read (an optional set: returns no shapes).
// satellite: the floating model's (its shapes go on the satellite body, so that its ghost shows
// them); null for the fixed base.
Shapes make_shapes(const Arm& arm, const Satellite* satellite, const MjcfOptions& opt) {
  const bool floating = satellite != nullptr;
  Shapes out;
  if (!opt.visual_geoms || !opt.file_shapes) return out;
  std::map<std::string, std::string> mesh_names;  // file + scale -> asset name
  std::map<std::string, Eigen::Vector4d> mesh_rgba;  // asset name -> a COLLADA file's colour
  for (const Visual& v : arm.visuals) {
    if (v.link < 0 && arm.base_visuals_are_satellite && !floating) continue;  // not in the lab
    std::ostringstream g;
    Eigen::Vector4d file_rgba(-1.0, 0.0, 0.0, 0.0);  // the mesh file's own, as rviz uses it
    g << "<geom type=\"";
    switch (v.type) {
      case ShapeType::Box: g << "box\" size=\"" << vec3(v.size) << "\""; break;
      case ShapeType::Cylinder:
        g << "cylinder\" size=\"" << num(v.size[0]) << " " << num(v.size[1]) << "\"";
        break;
      case ShapeType::Sphere: g << "sphere\" size=\"" << num(v.size[0]) << "\""; break;
      case ShapeType::Capsule:
        g << "capsule\" size=\"" << num(v.size[0]) << " " << num(v.size[1]) << "\"";
        break;
      case ShapeType::Ellipsoid: g << "ellipsoid\" size=\"" << vec3(v.size) << "\""; break;
      case ShapeType::Mesh: {
        if (!v.mesh_vertices.empty()) {  // the triangles themselves
          const std::string name = "mesh_inline_" + std::to_string(out.assets.size());
          out.assets.push_back(inline_mesh_asset(name, v.mesh_vertices, v.mesh_faces));
          g << "mesh\" mesh=\"" << name << "\"";
          break;
        }
        std::vector<std::string> tried;
        const std::string file = resolve_mesh_file(v.mesh, arm.visual_dir, &tried);
        if (file.empty()) {
          if (arm.visuals_optional) return Shapes{};
          std::string where;
          for (const std::string& t : tried) where += (where.empty() ? "" : ", ") + t;
          throw ModelError("arm '" + arm.name + "': mesh '" + v.mesh + "' of link '" +
                           v.source_link + "' not found (looked for " + where + ")");
        }
        const std::string ext = lowercase_extension(file);
        const bool collada = ext == ".dae" && opt.read_collada != nullptr;
        if (ext != ".stl" && ext != ".obj" && ext != ".msh" && !collada) {
          if (arm.visuals_optional) return Shapes{};
          throw ModelError("arm '" + arm.name + "': mesh '" + file + "' of link '" +
                           v.source_link + "' is a " + ext +
                           " file; MuJoCo reads STL, OBJ and MSH meshes" +
                           (ext == ".dae" ? " (spacehil render also reads COLLADA)" : "") +
                           " (draw the URDF's <collision> shapes instead: robot.render_shapes: "
                           "collision)");
        }
        const std::string key = file + "|" + vec3(v.mesh_scale);
        auto it = mesh_names.find(key);
        if (it == mesh_names.end()) {
          const std::string name = "mesh_" + std::to_string(mesh_names.size());
          if (collada) {
            std::string asset;
            try {
              const io::TriangleMesh mesh = opt.read_collada(file);
              asset = collada_mesh_asset(name, mesh, v.mesh_scale);
              mesh_rgba[name] = mesh.rgba;
            } catch (const io::MeshFileError& e) {
              if (arm.visuals_optional) return Shapes{};
              throw ModelError("arm '" + arm.name + "': link '" + v.source_link + "': " + e.what());
            }
            out.assets.push_back(asset);
          } else {
            out.assets.push_back("<mesh name=\"" + name + "\" file=\"" + file + "\" scale=\"" +
                                 vec3(v.mesh_scale) + "\"/>");
          }
          it = mesh_names.emplace(key, name).first;
        }
        g << "mesh\" mesh=\"" << it->second << "\"";
        if (auto c = mesh_rgba.find(it->second); c != mesh_rgba.end()) file_rgba = c->second;
        break;
      }
    }
    const bool on_satellite = v.link < 0 && arm.base_visuals_are_satellite;
    Matrix3d R = v.R_link_visual;
    Vector3d p = v.p_link_visual;
    if (on_satellite) {  // arm base frame -> satellite body frame
      R = satellite->R_sat_base * v.R_link_visual;
      p = satellite->R_sat_base * v.p_link_visual + satellite->r_q_sat;
    }
    const Eigen::Vector4d& c = v.rgba[0] >= 0.0 ? v.rgba : file_rgba;  // the URDF's first
    g << " pos=\"" << vec3(p) << "\" quat=\"" << quat(R) << "\"" << kVisualGeom << " rgba=\""
      << (c[0] >= 0.0 ? num(c[0]) + " " + num(c[1]) + " " + num(c[2]) + " " + num(c[3])
                      : std::string(on_satellite ? kSatelliteRgba : kLinkRgba))
      << "\"/>";
    out.geoms[on_satellite ? kSatelliteFrame : v.link].push_back(g.str());
    if (on_satellite) out.geoms[-1];  // the arm base is the spacecraft: no capsules on it
  }
  return out;
}

void write_header(std::ostringstream& os, const std::string& name, const Vector3d& gravity,
                  const MjcfOptions& opt, const Shapes& shapes) {
  os << "<mujoco model=\"" << name << "\">\n";
  os << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"false\" "
        "boundmass=\"0\" boundinertia=\"0\" settotalmass=\"-1\" fusestatic=\"false\"/>\n";
  os << "  <option timestep=\"" << num(opt.timestep) << "\" gravity=\"" << vec3(gravity)
     << "\" integrator=\"" << opt.integrator << "\">\n";
  if (!opt.mockup.enabled) os << "    <flag contact=\"disable\"/>\n";
  os << "  </option>\n";
  if (!shapes.assets.empty()) {
    os << "  <asset>\n";
    for (const std::string& a : shapes.assets) os << "    " << a << "\n";
    os << "  </asset>\n";
  }
  os << "  <worldbody>\n";
  if (opt.visual_geoms) {
    os << "    <light name=\"sun\" pos=\"0 0 5\" dir=\"0 0 -1\" directional=\"true\"/>\n";
  }
}

void write_joint_and_inertial(std::ostringstream& os, int d, const Link& L,
                              const std::string& joint_name, const MjcfOptions& opt) {
  os << indent(d) << "<joint name=\"" << joint_name << "\" type=\""
     << (L.type == JointType::Prismatic ? "slide" : "hinge")
     << "\" pos=\"0 0 0\" axis=\"0 0 1\" damping=\"0\" armature=\"0\" "
        "frictionloss=\"0\" stiffness=\"0\"";
  const JointLimits& lim = L.limits;
  if (opt.joint_limits && std::isfinite(lim.position_min) && std::isfinite(lim.position_max)) {
    os << " limited=\"true\" range=\"" << num(lim.position_min) << " " << num(lim.position_max)
       << "\"";
  } else {
    os << " limited=\"false\"";
  }
  os << "/>\n";
  os << indent(d) << "<inertial pos=\"" << vec3(L.inertia.com_F) << "\" mass=\""
     << num(L.inertia.mass) << "\" " << inertia_attributes(L.inertia.I_com_F, opt.full_inertia)
     << "/>\n";
}

// The mock-up's box: in the arm-base body at its pose there (fixed), or at the origin of its
// mocap body (moving).
std::string mockup_geom(const ContactMockup& m, bool in_base) {
  std::ostringstream g;
  g << "<geom name=\"mockup\" type=\"box\" size=\"" << vec3(m.half_extents) << "\"";
  if (in_base) g << " pos=\"" << vec3(m.center_base) << "\" quat=\"" << quat(m.R_base_box) << "\"";
  g << kMockupContact << " contype=\"0\" conaffinity=\"1\" rgba=\"0.6 0.6 0.3 1\"/>";
  return g.str();
}

// Capsules from a frame (link < 0: the arm base) to everything fixed on it: its child links'
// joint origins and its end effectors.
void frame_geoms(std::ostringstream& os, int d, const Arm& arm, int link, const Shapes& shapes) {
  if (shapes.any(link)) {
    for (const std::string& g : shapes.geoms.at(link)) os << indent(d) << g << "\n";
    return;
  }
  bool any = false;
  for (int c = link + 1; c < arm.n; ++c)
    if (arm.links[c].parent == link) {
      link_geom(os, d, arm.links[c].p_parent_link);
      any = true;
    }
  for (int k = 0; k < arm.n_ee; ++k)
    if (arm.end_effectors[k].link == link) {
      link_geom(os, d, arm.end_effectors[k].p_link_ee);
      any = true;
    }
  if (!any && link >= 0) link_geom(os, d, Vector3d::Zero());
}

// The wrist sensor's massless tool at end effector e's frame (MjcfOptions::wrist_sensor).
void write_wrist_tool(std::ostringstream& os, int d, const EndEffector& e, const MjcfOptions& opt) {
  os << indent(d) << "<body name=\"" << kWristToolBody << "\" pos=\"" << vec3(e.p_link_ee) << "\" quat=\""
     << quat(e.R_link_ee) << "\">\n";
  os << indent(d + 1) << "<site name=\"" << kWristSite << "\" size=\"0.005\"/>\n";
  if (opt.mockup.enabled)
    os << indent(d + 1) << "<geom name=\"tip\" type=\"sphere\" size=\"" << num(opt.mockup.tip_radius)
       << "\"" << kMockupContact << " contype=\"1\" conaffinity=\"0\" rgba=\"0.2 0.6 0.9 1\"/>\n";
  os << indent(d) << "</body>\n";
}

// Link i and its subtree (depth first, children in link order).
void write_link(std::ostringstream& os, int d, const Arm& arm, int i, const MjcfNames& names,
                const MjcfOptions& opt, const Shapes& shapes) {
  const Link& L = arm.links[i];
  os << indent(d) << "<body name=\"" << names.link_bodies[i] << "\" pos=\""
     << vec3(L.p_parent_link) << "\" quat=\"" << quat(L.R_parent_link) << "\">\n";
  write_joint_and_inertial(os, d + 1, L, names.joints[i], opt);
  if (opt.visual_geoms) frame_geoms(os, d + 1, arm, i, shapes);
  if (opt.wrist_sensor && arm.end_effectors[0].link == i)
    write_wrist_tool(os, d + 1, arm.end_effectors[0], opt);
  else if (opt.mockup.enabled && arm.end_effectors[0].link == i)
    os << indent(d + 1) << "<geom name=\"tip\" type=\"sphere\" size=\"" << num(opt.mockup.tip_radius)
       << "\" pos=\"" << vec3(arm.end_effectors[0].p_link_ee) << "\"" << kMockupContact
       << " contype=\"1\" conaffinity=\"0\" rgba=\"0.2 0.6 0.9 1\"/>\n";
  for (int k = 0; k < arm.n_ee; ++k) {
    const EndEffector& e = arm.end_effectors[k];
    if (e.link != i) continue;
    os << indent(d + 1) << "<site name=\"" << names.ee_sites[k] << "\" pos=\""
       << vec3(e.p_link_ee) << "\" quat=\"" << quat(e.R_link_ee) << "\" size=\"0.01\"/>\n";
    if (k == opt.payload_ee && opt.payload.mass > 0.0) {
      os << indent(d + 1) << "<body name=\"payload\" pos=\"" << vec3(e.p_link_ee) << "\" quat=\""
         << quat(e.R_link_ee) << "\">\n";
      os << indent(d + 2) << "<inertial pos=\"" << vec3(opt.payload.com_F) << "\" mass=\""
         << num(opt.payload.mass) << "\" " << inertia_attributes(opt.payload.I_com_F, opt.full_inertia)
         << "/>\n";
      os << indent(d + 1) << "</body>\n";
    }
  }
  for (int c = i + 1; c < arm.n; ++c)
    if (arm.links[c].parent == i) write_link(os, d + 1, arm, c, names, opt, shapes);
  os << indent(d) << "</body>\n";
}

// Arm-base body and the tree below it, starting at `depth`.
void write_arm(std::ostringstream& os, int depth, const Arm& arm, const MjcfNames& names,
               const Vector3d& base_pos, const Matrix3d& base_R, const MjcfOptions& opt,
               const Shapes& shapes) {
  os << indent(depth) << "<body name=\"" << names.base_body << "\" pos=\"" << vec3(base_pos)
     << "\" quat=\"" << quat(base_R) << "\">\n";
  if (opt.visual_geoms) frame_geoms(os, depth + 1, arm, -1, shapes);
  if (opt.mockup.enabled && !opt.mockup.moving) os << indent(depth + 1) << mockup_geom(opt.mockup, true) << "\n";
  for (int i = 0; i < arm.n; ++i)
    if (arm.links[i].parent < 0) write_link(os, depth + 1, arm, i, names, opt, shapes);
  os << indent(depth) << "</body>\n";
}

void write_footer(std::ostringstream& os, const Arm& arm, const MjcfNames& names,
                  const MjcfOptions& opt) {
  if (opt.mockup.enabled && opt.mockup.moving && opt.mockup_free_body) {
    // Its user sets its free joint's state (at the origin until then).
    os << "    <body name=\"" << kMockupBody << "\">\n      <freejoint/>\n";
    os << "      <inertial pos=\"0 0 0\" mass=\"" << num(opt.mockup.mass) << "\" diaginertia=\""
       << vec3(opt.mockup.inertia_principal) << "\"/>\n";
    os << "      " << mockup_geom(opt.mockup, false) << "\n";
    os << "    </body>\n";
  } else if (opt.mockup.enabled && opt.mockup.moving) {
    // Placed by its user through mocap_pos / mocap_quat (at the origin until then).
    os << "    <body name=\"" << kMockupBody << "\" mocap=\"true\">\n";
    os << "      " << mockup_geom(opt.mockup, false) << "\n";
    os << "    </body>\n";
  }
  if ((opt.target_half_extents.array() > 0.0).all()) {
    os << "    <body name=\"" << kTargetBody << "\" mocap=\"true\">\n";
    os << "      <geom type=\"box\" size=\"" << vec3(opt.target_half_extents) << "\"" << kVisualGeom
       << " rgba=\"0.85 0.3 0.25 1\"/>\n";
    os << "    </body>\n";
  }
  os << "  </worldbody>\n";
  if (opt.wrist_sensor)
    os << "  <sensor>\n    <force name=\"" << kWristForceSensor << "\" site=\"" << kWristSite
       << "\"/>\n    <torque name=\"" << kWristTorqueSensor << "\" site=\"" << kWristSite << "\"/>\n  </sensor>\n";
  if (opt.motors && arm.n > 0) {
    os << "  <actuator>\n";
    for (int i = 0; i < arm.n; ++i) {
      const double t = arm.links[i].limits.torque_max;
      os << "    <motor name=\"" << names.motors[i] << "\" joint=\"" << names.joints[i]
         << "\" gear=\"1\"";
      if (opt.motor_torque_limits && std::isfinite(t)) {
        os << " ctrllimited=\"true\" ctrlrange=\"" << num(-t) << " " << num(t) << "\"";
      } else {
        os << " ctrllimited=\"false\"";
      }
      os << "/>\n";
    }
    os << "  </actuator>\n";
  }
  os << "</mujoco>\n";
}

std::string model_name(const Arm& arm, const MjcfOptions& opt, const char* fallback) {
  return sanitize_mjcf_name(opt.model_name.empty() ? arm.name : opt.model_name, fallback);
}

}  // namespace

std::string resolve_mesh_file(const std::string& name, const std::string& dir,
                              std::vector<std::string>* tried) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  const std::string package = "package://", file = "file://";
  if (name.rfind(package, 0) == 0) {
    const std::string rest = name.substr(package.size());
    if (!dir.empty()) {
      for (fs::path d = fs::absolute(dir);; d = d.parent_path()) {
        candidates.push_back(d / rest);
        if (d == d.parent_path()) break;
      }
    }
    if (const char* rpp = std::getenv("ROS_PACKAGE_PATH"); rpp != nullptr) {
      std::stringstream ss(rpp);
      for (std::string entry; std::getline(ss, entry, ':');)
        if (!entry.empty()) candidates.push_back(fs::path(entry) / rest);
    }
  } else {
    const fs::path p = name.rfind(file, 0) == 0 ? fs::path(name.substr(file.size())) : fs::path(name);
    candidates.push_back(p.is_absolute() || dir.empty() ? p : fs::path(dir) / p);
  }
  for (const fs::path& c : candidates) {
    if (tried != nullptr) tried->push_back(c.string());
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c.lexically_normal().string();
  }
  return {};
}

std::string sanitize_mjcf_name(const std::string& name, const std::string& fallback) {
  std::string out;
  out.reserve(name.size());
  for (const char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    out.push_back(ok ? c : '_');
  }
  // Collapse runs of '_' left by replaced characters and trim them at the ends.
  std::string collapsed;
  for (const char c : out) {
    if (c == '_' && !collapsed.empty() && collapsed.back() == '_') continue;
    collapsed.push_back(c);
  }
  while (!collapsed.empty() && collapsed.back() == '_') collapsed.pop_back();
  while (!collapsed.empty() && collapsed.front() == '_') collapsed.erase(collapsed.begin());
  return collapsed.empty() ? fallback : collapsed;
}

MjcfNames mjcf_names(const SystemModel& model) { return make_names(model.arm, true); }
MjcfNames mjcf_names(const FixedBaseModel& model) { return make_names(model.arm, false); }

std::string mjcf_from_model(const SystemModel& model, const MjcfOptions& opt) {
  validate(model);
  const MjcfNames names = mjcf_names(model);
  const Satellite& s = model.satellite;
  const Shapes shapes = make_shapes(model.arm, &model.satellite, opt);
  std::ostringstream os;
  write_header(os, model_name(model.arm, opt, "spacehil_system"), model.gravity_ine, opt, shapes);
  os << "    <body name=\"" << names.satellite_body << "\" pos=\"0 0 0\">\n";
  os << "      <freejoint name=\"" << names.free_joint << "\"/>\n";
  os << "      <inertial pos=\"0 0 0\" mass=\"" << num(s.mass) << "\" "
     << inertia_attributes(s.I_com_sat, opt.full_inertia) << "/>\n";
  // A spacecraft drawn by its file's shapes needs no stand-in box.
  if (shapes.any(kSatelliteFrame)) {
    for (const std::string& g : shapes.geoms.at(kSatelliteFrame)) os << indent(3) << g << "\n";
  } else if (opt.visual_geoms) {
    satellite_geom(os, 3, s.mass, s.I_com_sat);
  }
  write_arm(os, 3, model.arm, names, s.r_q_sat, s.R_sat_base, opt, shapes);
  os << "    </body>\n";
  write_footer(os, model.arm, names, opt);
  return os.str();
}

std::string mjcf_from_model(const FixedBaseModel& model, const MjcfOptions& opt) {
  validate(model);
  const MjcfNames names = mjcf_names(model);
  const Shapes shapes = make_shapes(model.arm, nullptr, opt);
  std::ostringstream os;
  write_header(os, model_name(model.arm, opt, "spacehil_arm"), model.gravity_ine, opt, shapes);
  write_arm(os, 2, model.arm, names, model.r_base_ine, model.R_ine_base, opt, shapes);
  write_footer(os, model.arm, names, opt);
  return os.str();
}

}  // namespace spacehil::mujoco
