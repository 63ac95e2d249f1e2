// Rendered shapes from files (Arm::visuals through mujoco::mjcf_from_model with file_shapes):
// the iiwa 14's collision meshes where the URDF places them, for the URDF arm and for the
// built-in DH arm (other link frames, other joint signs); a tree's boxes and cylinders; the
// silhouette against capsules; errors for a missing or unreadable mesh. The reference is
// urdfdom's own model with an independent forward kinematics and an independent STL reader, not
// the importer under test.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <stdlib.h>
#include <urdf_parser/urdf_parser.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "spacehil/io/mjcf_import.hpp"
#include "spacehil/io/robots.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/mujoco/render.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

namespace fs = std::filesystem;
using Iso = Eigen::Isometry3d;

fs::path repo_dir() { return fs::path(SPACEHIL_TEST_DATA_DIR).parent_path().parent_path(); }
fs::path robots_dir() { return repo_dir() / "scenarios" / "robots"; }

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

mujoco::MjcfOptions render_options() {
  mujoco::MjcfOptions o;
  o.visual_geoms = true;
  o.file_shapes = true;
  o.motors = false;
  return o;
}

// ---- Independent references ----

// Vertices of a binary STL (80-byte header, triangle count, 50 bytes per triangle).
std::vector<Vector3d> read_stl(const fs::path& p) {
  const std::string b = read_text(p);
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 80, 4);
  EXPECT_EQ(b.size(), 84 + 50 * static_cast<std::size_t>(n)) << p;
  std::vector<Vector3d> v;
  for (std::uint32_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      float x[3];
      std::memcpy(x, b.data() + 84 + 50 * t + 12 + 12 * k, 12);
      v.emplace_back(x[0], x[1], x[2]);
    }
  return v;
}

Iso iso(const urdf::Pose& p) {
  Iso T = Iso::Identity();
  T.linear() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  T.translation() = Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

void urdf_fk(const urdf::Link& link, const Iso& T_link, const std::map<std::string, double>& q,
             std::map<std::string, Iso>& out) {
  out[link.name] = T_link;
  for (const auto& j : link.child_joints) {
    Iso T = T_link * iso(j->parent_to_joint_origin_transform);
    const Vector3d a = Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS)
      T = T * Eigen::AngleAxisd(q.at(j->name), a);
    if (j->type == urdf::Joint::PRISMATIC) T = T * Eigen::Translation3d(q.at(j->name) * a);
    for (const auto& c : link.child_links)
      if (c->name == j->child_link_name) urdf_fk(*c, T, q, out);
  }
}

struct Box3 {
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  void add(const Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  double distance(const Box3& o) const {
    return std::max((lo - o.lo).cwiseAbs().maxCoeff(), (hi - o.hi).cwiseAbs().maxCoeff());
  }
};

// World bounding box of MuJoCo's mesh geom g as compiled (its vertices in the mesh frame, the
// geom's world pose after mj_kinematics).
Box3 mujoco_mesh_box(const mjModel* m, const mjData* d, int g) {
  const int mesh = m->geom_dataid[g];
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
  const Vector3d c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
  Box3 b;
  const float* v = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
  for (int k = 0; k < m->mesh_vertnum[mesh]; ++k)
    b.add(c + R * Vector3d(v[3 * k], v[3 * k + 1], v[3 * k + 2]));
  return b;
}

// The largest disagreement, over the iiwa's 8 meshes, between MuJoCo's placed mesh of `arm` at
// theta and the STL placed through the URDF's <collision> origin at the URDF joint angles
// sign .* theta.
double iiwa_mesh_error(const Arm& arm, const VectorJ& theta, const VectorJ& sign,
                       const urdf::ModelInterface& urdf,
                       const std::vector<std::vector<Vector3d>>& stl) {
  FixedBaseModel fb;
  fb.arm = arm;
  mujoco::MujocoModel mj(mujoco::mjcf_from_model(fb, render_options()));
  mj.set_state(theta, VectorJ::Zero(theta.size()));
  mj_kinematics(mj.model(), mj.data());
  std::map<std::string, double> q;
  for (int i = 0; i < 7; ++i) q["A" + std::to_string(i + 1)] = sign[i] * theta[i];
  std::map<std::string, Iso> T;
  urdf_fk(*urdf.getLink("link_0"), Iso::Identity(), q, T);
  const mjModel* m = mj.model();
  EXPECT_EQ(m->nmesh, 8);
  double worst = 0.0;
  int meshes = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] != 1) continue;
    EXPECT_EQ(m->geom_type[g], mjGEOM_MESH) << "geom " << g << " is not a mesh";
    const int k = m->geom_dataid[g];  // assets in link order: link_0 .. link_7
    const std::string link = "link_" + std::to_string(k);
    const Iso T_world_mesh = T.at(link) * iso(urdf.getLink(link)->collision->origin);
    Box3 ref;
    for (const Vector3d& v : stl[static_cast<std::size_t>(k)]) ref.add(T_world_mesh * v);
    worst = std::max(worst, mujoco_mesh_box(m, mj.data(), g).distance(ref));
    ++meshes;
  }
  EXPECT_EQ(meshes, 8);
  return worst;
}

class Iiwa14Meshes : public ::testing::Test {
 protected:
  void SetUp() override {
    urdf_ = urdf::parseURDF(read_text(test::test_data_path("lbr_iiwa14.urdf")));
    ASSERT_TRUE(urdf_);
    for (int k = 0; k < 8; ++k)
      stl_.push_back(read_stl(robots_dir() / "lbr_description/meshes/iiwa14/collision" /
                              ("link_" + std::to_string(k) + ".stl")));
  }
  urdf::ModelInterfaceSharedPtr urdf_;
  std::vector<std::vector<Vector3d>> stl_;
};

TEST_F(Iiwa14Meshes, UrdfArmMeshesSitWhereTheUrdfPlacesThem) {
  const Arm arm = io::robot_by_name("iiwa14_urdf");
  ASSERT_EQ(arm.visuals.size(), 8u);
  const VectorJ ones = VectorJ::Ones(7);
  double worst = 0.0;
  for (int trial = 0; trial < 3; ++trial)
    worst = std::max(worst, iiwa_mesh_error(arm, test::random_joints(arm), ones, *urdf_, stl_));
  std::cout << "[ iiwa14_urdf meshes ] max bounding-box disagreement " << worst << " m\n";
  EXPECT_LT(worst, 2e-6);  // MuJoCo keeps vertices as float
}

TEST_F(Iiwa14Meshes, BuiltinDhArmMeshesSitWhereTheUrdfPlacesThem) {
  // The paper's DH frames and joint signs: the meshes are moved into other link frames, and the
  // URDF sees joints 2, 4, 6 negated.
  const Arm arm = io::robot_by_name("iiwa14");
  ASSERT_EQ(arm.visuals.size(), 8u);
  VectorJ sign(7);
  sign << 1, -1, 1, -1, 1, -1, 1;
  double worst = 0.0, unsigned_best = 1e9;
  for (int trial = 0; trial < 3; ++trial) {
    const VectorJ theta = test::random_joints(arm);
    worst = std::max(worst, iiwa_mesh_error(arm, theta, sign, *urdf_, stl_));
    // Without the sign map the placement disagrees: the comparison can fail.
    unsigned_best = std::min(unsigned_best,
                             iiwa_mesh_error(arm, theta, VectorJ::Ones(7), *urdf_, stl_));
  }
  std::cout << "[ iiwa14 (DH) meshes ] max bounding-box disagreement " << worst
            << " m (without the joint sign map: at least " << unsigned_best << " m)\n";
  EXPECT_LT(worst, 2e-6);
  EXPECT_GT(unsigned_best, 1e-2);
}

TEST_F(Iiwa14Meshes, SilhouetteDiffersFromTheCapsules) {
  FixedBaseModel fb;
  fb.arm = io::robot_by_name("iiwa14");
  mujoco::RenderOptions o;
  o.width = 160;
  o.height = 120;
  o.shadows = o.reflections = false;
  // Robot pixels: frames with and without the robot differ there.
  auto mask = [&](const FixedBaseModel& model) {
    mujoco::SceneRenderer r(model, o);
    VectorJ th(7);
    th << 0.3, 0.6, 0.0, -1.2, 0.2, 0.8, 0.0;
    r.set_configuration(th);
    mujoco::CameraView v = mujoco::default_view(mujoco::SceneKind::Testbed);
    v.lookat = Vector3d(0.2, 0.0, 0.6);
    v.distance = 2.2;
    r.set_camera(v);
    const mujoco::Image a = r.render(), b = r.render("", "", false);
    std::vector<bool> m(a.rgb.size() / 3);
    for (std::size_t p = 0; p < m.size(); ++p)
      m[p] = std::memcmp(&a.rgb[3 * p], &b.rgb[3 * p], 3) != 0;
    return m;
  };
  const std::vector<bool> meshes = mask(fb);
  FixedBaseModel capsules = fb;
  capsules.arm.visuals.clear();
  const std::vector<bool> caps = mask(capsules);
  std::size_t on_mesh = 0, on_caps = 0, differ = 0;
  for (std::size_t p = 0; p < meshes.size(); ++p) {
    on_mesh += meshes[p];
    on_caps += caps[p];
    differ += meshes[p] != caps[p];
  }
  std::cout << "[ silhouette ] mesh " << on_mesh << " px, capsules " << on_caps << " px, "
            << differ << " px differ\n";
  EXPECT_GT(on_mesh, 500u);
  EXPECT_GT(on_caps, 300u);
  EXPECT_GT(differ, on_mesh / 5);
}

TEST(RenderShapes, BuiltinMeshesMissingFallBackToCapsules) {
  const fs::path empty = fs::temp_directory_path() / "spacehil_no_meshes";
  fs::create_directories(empty);
  setenv("SPACEHIL_ROBOTS_DIR", empty.c_str(), 1);
  FixedBaseModel fb;
  fb.arm = io::robot_by_name("iiwa14");
  unsetenv("SPACEHIL_ROBOTS_DIR");
  mujoco::MujocoModel mj(mujoco::mjcf_from_model(fb, render_options()));
  EXPECT_EQ(mj.model()->nmesh, 0);
  int capsules = 0;  // one per link (spheres where two joint origins coincide)
  for (int g = 0; g < mj.model()->ngeom; ++g)
    capsules += mj.model()->geom_group[g] == 1 && (mj.model()->geom_type[g] == mjGEOM_CAPSULE ||
                                                   mj.model()->geom_type[g] == mjGEOM_SPHERE);
  EXPECT_GE(capsules, 7);
}

TEST(RenderShapes, PackageUrisResolveThroughRosPackagePath) {
  // tests/data holds the URDF without its meshes; ROS_PACKAGE_PATH names the folder that has
  // lbr_description.
  const std::string name = "package://lbr_description/meshes/iiwa14/collision/link_3.stl";
  unsetenv("ROS_PACKAGE_PATH");
  EXPECT_EQ(mujoco::resolve_mesh_file(name, SPACEHIL_TEST_DATA_DIR), "");
  setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + robots_dir().string()).c_str(), 1);
  EXPECT_EQ(fs::path(mujoco::resolve_mesh_file(name, SPACEHIL_TEST_DATA_DIR)),
            (robots_dir() / "lbr_description/meshes/iiwa14/collision/link_3.stl").lexically_normal());
  unsetenv("ROS_PACKAGE_PATH");
  // From the URDF's folder and its ancestors.
  EXPECT_NE(mujoco::resolve_mesh_file(name, (robots_dir() / "lbr_description" / "meshes").string()),
            "");
  EXPECT_EQ(mujoco::resolve_mesh_file("link_3.stl",
                                      (robots_dir() / "lbr_description/meshes/iiwa14/collision")
                                          .string()),
            (robots_dir() / "lbr_description/meshes/iiwa14/collision/link_3.stl").string());
}

// ---- Primitive shapes of a tree (the two-arm servicer's boxes and cylinders) ----

TEST(RenderShapes, TreeBoxesAndCylindersSitWhereTheUrdfPlacesThem) {
  const std::string xml = read_text(robots_dir() / "two_arm_servicer.urdf");
  const io::UrdfSystem sys = io::system_from_urdf_string(xml, "two_arm_servicer.urdf");
  SystemModel model;
  model.satellite = sys.satellite;
  model.arm = sys.arm;
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  std::size_t urdf_visuals = 0;
  for (const auto& [name, link] : urdf->links_) urdf_visuals += link->visual_array.size();
  ASSERT_EQ(model.arm.visuals.size(), urdf_visuals);

  mujoco::MujocoModel mj(mujoco::mjcf_from_model(model, render_options()));
  const SatellitePose pose = test::random_pose(0.5);
  const VectorJ theta = test::random_joints(model.arm);
  mj.set_state(pose, theta, VectorV::Zero(model.nv()));
  mj_kinematics(mj.model(), mj.data());
  std::map<std::string, double> q;
  for (int i = 0; i < model.arm.n; ++i) q[model.arm.links[i].joint_name] = theta[i];
  std::map<std::string, Iso> T;
  Iso T_ine_root = Iso::Identity();
  T_ine_root.linear() = pose.R_ine_sat;
  T_ine_root.translation() = pose.r_s_ine + pose.R_ine_sat * model.satellite.r_q_sat;
  urdf_fk(*urdf->getRoot(), T_ine_root, q, T);

  // Every URDF visual has a geom of its type, size and world pose (matched by pose).
  const mjModel* m = mj.model();
  const mjData* d = mj.data();
  int geoms = 0;
  for (int g = 0; g < m->ngeom; ++g) geoms += m->geom_group[g] == 1;
  EXPECT_EQ(static_cast<std::size_t>(geoms), urdf_visuals);  // no stand-in box for the bus
  for (const auto& [name, link] : urdf->links_) {
    for (const auto& vis : link->visual_array) {
      const Iso Tv = T.at(name) * iso(vis->origin);
      double best = 1e9;
      for (int g = 0; g < m->ngeom; ++g) {
        if (m->geom_group[g] != 1) continue;
        const Vector3d x(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
        double size_err = 1e9;
        if (vis->geometry->type == urdf::Geometry::BOX && m->geom_type[g] == mjGEOM_BOX) {
          const auto& dim = static_cast<const urdf::Box&>(*vis->geometry).dim;
          size_err = (Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]) -
                      0.5 * Vector3d(dim.x, dim.y, dim.z)).norm();
        } else if (vis->geometry->type == urdf::Geometry::CYLINDER &&
                   m->geom_type[g] == mjGEOM_CYLINDER) {
          const auto& c = static_cast<const urdf::Cylinder&>(*vis->geometry);
          size_err = std::hypot(m->geom_size[3 * g] - c.radius, m->geom_size[3 * g + 1] - 0.5 * c.length);
        }
        best = std::min(best, (x - Tv.translation()).norm() + (Matrix3d(R) - Tv.linear()).norm() +
                                  size_err);
      }
      EXPECT_LT(best, 1e-9) << "visual of link '" << name << "'";
    }
  }
}

// ---- Errors ----

std::string one_link_urdf(const std::string& geometry) {
  return R"(<robot name="r"><link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  <visual><geometry>)" + geometry + R"(</geometry></visual></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  </robot>)";
}

TEST(RenderShapes, MissingMeshIsAnErrorNamingFileAndLink) {
  FixedBaseModel fb;
  fb.arm = io::arm_from_urdf_string(one_link_urdf(R"(<mesh filename="meshes/arm.stl"/>)"), "base",
                                    "arm", "r.urdf");
  fb.arm.visual_dir = SPACEHIL_TEST_DATA_DIR;
  try {
    (void)mujoco::mjcf_from_model(fb, render_options());
    FAIL() << "no error";
  } catch (const ModelError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mesh 'meshes/arm.stl' of link 'arm' not found"), std::string::npos) << m;
    EXPECT_NE(m.find((fs::path(SPACEHIL_TEST_DATA_DIR) / "meshes/arm.stl").string()),
              std::string::npos)
        << m;
  }
  // The loop's models need no meshes.
  EXPECT_NO_THROW((void)mujoco::mjcf_from_model(fb));
  // COLLADA without a reader (render's options give one: test_collada_mesh.cpp), which MuJoCo
  // cannot read: the message says what to do.
  const fs::path dae = fs::temp_directory_path() / "spacehil_arm.dae";
  std::ofstream(dae) << "<COLLADA/>";
  fb.arm.visuals[0].mesh = dae.string();
  try {
    (void)mujoco::mjcf_from_model(fb, render_options());
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("render_shapes: collision"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::arm_from_urdf_string(one_link_urdf(R"(<box size="0.1 -1 0.1"/>)"), "base",
                                        "arm", "r.urdf"),
               ModelError);
}

TEST(RenderShapes, ScenarioKeysChooseTheShapesAndKeepTheMeshFolder) {
  const std::string urdf = test::test_data_path("lbr_iiwa14.urdf");
  const std::string base = "initial: {theta_deg: [0, 10, 0, -20, 0, 10, 0]}\nrobot: {urdf: " +
                           urdf + ", base_link: link_0, tip_link: link_ee";
  const Scenario visual = io::load_scenario_string(base + "}\n", "s.yaml");
  ASSERT_EQ(visual.system.arm.visuals.size(), 8u);
  EXPECT_NE(visual.system.arm.visuals[1].mesh.find("visual/link_1.dae"), std::string::npos);
  EXPECT_EQ(visual.system.arm.visual_dir, SPACEHIL_TEST_DATA_DIR);
  const Scenario coll =
      io::load_scenario_string(base + ", render_shapes: collision}\n", "s.yaml");
  EXPECT_NE(coll.system.arm.visuals[1].mesh.find("collision/link_1.stl"), std::string::npos);
  EXPECT_TRUE(io::load_scenario_string(base + ", render_shapes: capsules}\n", "s.yaml")
                  .system.arm.visuals.empty());
  // The log's scenario (urdf_text) keeps the folder and the choice.
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(coll), "log");
  EXPECT_EQ(again.system.arm.visual_dir, SPACEHIL_TEST_DATA_DIR);
  EXPECT_EQ(again.system.arm.visuals.size(), 8u);
  EXPECT_EQ(again.arm_source.render_shapes, RenderShapes::Collision);
  EXPECT_THROW(io::load_scenario_string(base + ", render_shapes: wireframe}\n", "s.yaml"),
               io::ScenarioError);
  EXPECT_THROW(io::load_scenario_string(base + ", mesh_dir: x}\n", "s.yaml"), io::ScenarioError);
}

}  // namespace
}  // namespace spacehil

// ---- MJCF files: their own geoms ----

namespace spacehil {
namespace {

// The geoms MuJoCo shows by default (groups 0-2, not transparent) of a model MuJoCo loaded from
// the file itself, at the current mj_kinematics: type, size and world pose, and for meshes the
// world bounding box of their vertices.
struct WorldGeom {
  int type = 0;
  Vector3d size, x;
  Matrix3d R;
  Eigen::AlignedBox3d box;
};

std::vector<WorldGeom> world_geoms(const mjModel* m, const mjData* d, bool render_group_only) {
  std::vector<WorldGeom> out;
  for (int g = 0; g < m->ngeom; ++g) {
    if (render_group_only ? m->geom_group[g] != 1 : (m->geom_group[g] >= 3 || m->geom_rgba[4 * g + 3] == 0.0f))
      continue;
    if (m->geom_type[g] == mjGEOM_PLANE) continue;
    WorldGeom w;
    w.type = m->geom_type[g];
    w.size = Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
    w.x = Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    w.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * g);
    if (w.type == mjGEOM_MESH) {
      const int k = m->geom_dataid[g];
      for (int v = 0; v < m->mesh_vertnum[k]; ++v) {
        const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[k] + v);
        w.box.extend(w.x + w.R * Vector3d(p[0], p[1], p[2]));
      }
    }
    out.push_back(w);
  }
  return out;
}

// The MJCF file loaded by MuJoCo itself and posed (free joint at the body origin the satellite
// pose implies, hinges at theta), against the render model spacehil makes from its import: the
// same geoms, each where MuJoCo puts it. It fails while MJCF robots are drawn as capsules.
void expect_file_geoms_drawn(const std::string& xml_path, const std::string& xml_text) {
  io::MjcfOptions io_opt;
  io_opt.root_is_spacecraft = true;
  const io::MjcfSystem sys = xml_path.empty() ? io::system_from_mjcf_string(xml_text, "inline.xml", io_opt)
                                              : io::system_from_mjcf_file(xml_path, io_opt);
  SystemModel model;
  model.satellite = sys.satellite;
  model.arm = sys.arm;
  ASSERT_FALSE(model.arm.visuals.empty());

  char err[1000] = "";
  mjModel* ref = nullptr;
  if (xml_path.empty()) {
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    ASSERT_EQ(mj_makeEmptyFileVFS(&vfs, "inline.xml", static_cast<int>(xml_text.size())), 0);
    std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "inline.xml")], xml_text.data(), xml_text.size());
    ref = mj_loadXML("inline.xml", &vfs, err, sizeof err);
    mj_deleteVFS(&vfs);
  } else {
    ref = mj_loadXML(xml_path.c_str(), nullptr, err, sizeof err);
  }
  ASSERT_NE(ref, nullptr) << err;
  mjData* rd = mj_makeData(ref);
  const SatellitePose pose = test::random_pose(0.5);
  const VectorJ theta = test::random_joints(model.arm);
  const Vector3d r_root = pose.r_s_ine + pose.R_ine_sat * model.satellite.r_q_sat;
  const Eigen::Quaterniond q(pose.R_ine_sat);
  const double qpos0[7] = {r_root.x(), r_root.y(), r_root.z(), q.w(), q.x(), q.y(), q.z()};
  std::memcpy(rd->qpos, qpos0, sizeof qpos0);
  ASSERT_EQ(ref->nq, 7 + model.arm.n);
  for (int i = 0; i < model.arm.n; ++i) rd->qpos[7 + i] = theta[i];
  mj_kinematics(ref, rd);
  const std::vector<WorldGeom> want = world_geoms(ref, rd, false);

  mujoco::MujocoModel mj(mujoco::mjcf_from_model(model, render_options()));
  mj.set_state(pose, theta, VectorV::Zero(model.nv()));
  mj_kinematics(mj.model(), mj.data());
  const std::vector<WorldGeom> got = world_geoms(mj.model(), mj.data(), true);
  EXPECT_EQ(got.size(), want.size()) << "the file's geoms, no capsules or stand-in box";
  for (std::size_t k = 0; k < want.size(); ++k) {
    const WorldGeom& w = want[k];
    double best = 1e9;
    for (const WorldGeom& g : got) {
      if (g.type != w.type) continue;
      // Meshes: MuJoCo may realign the triangles it is given again; their world extent counts.
      const double err = w.type == mjGEOM_MESH
                             ? (g.box.min() - w.box.min()).norm() + (g.box.max() - w.box.max()).norm()
                             : (g.x - w.x).norm() + (g.R - w.R).norm() + (g.size - w.size).norm();
      best = std::min(best, err);
    }
    EXPECT_LT(best, 1e-6) << "geom " << k << " (type " << w.type << ") of the file";
  }
  mj_deleteData(rd);
  mj_deleteModel(ref);
}

}  // namespace

TEST(RenderShapes, MjcfServicerIsDrawnWithTheFilesOwnGeoms) {
  expect_file_geoms_drawn((robots_dir() / "mjcf_servicer.xml").string(), "");
}

TEST(RenderShapes, MjcfMeshesEllipsoidsAndSpheresAreDrawnAsCompiled) {
  // A mesh given by its vertices (MuJoCo computes its hull and recentres it), an ellipsoid, a
  // sphere, a geom in a hidden group (left out) and one on a body welded to a link.
  const std::string xml = R"(<mujoco model="shapes">
  <asset><mesh name="wedge" vertex="0 0 0  0.3 0 0  0 0.2 0  0 0 0.4  0.3 0.2 0.1"/></asset>
  <worldbody><body name="bus"><freejoint/><geom type="box" size="0.5 0.4 0.3" mass="100"/>
    <body name="arm" pos="0.6 0 0" euler="0.3 0 0.2"><joint name="j1" type="hinge" axis="0 1 0"/>
      <geom type="mesh" mesh="wedge" pos="0.1 0 0" euler="0 0.5 0" mass="2"/>
      <geom type="ellipsoid" size="0.1 0.05 0.2" pos="0 0.2 0" mass="1"/>
      <geom type="sphere" size="0.3" group="3" mass="0.1"/>
      <body name="tool" pos="0.4 0 0"><geom type="sphere" size="0.04" pos="0.05 0 0" mass="0.2" rgba="1 0 0 1"/>
        <body name="finger" pos="0.1 0 0"><joint name="j2" type="slide" axis="1 0 0"/>
          <geom type="capsule" fromto="0 0 0 0.1 0 0.05" size="0.02" mass="0.1"/></body></body>
    </body></body></worldbody></mujoco>)";
  expect_file_geoms_drawn("", xml);
}

}  // namespace spacehil

namespace spacehil {

// robot.render_shapes for an MJCF robot: the file's geoms by default, capsules on request (kept
// by the scenario's round trip); collision is a URDF notion.
TEST(RenderShapes, MjcfScenarioKeyChoosesGeomsOrCapsules) {
  const fs::path scenario = repo_dir() / "scenarios" / "mjcf_servicer.yaml";
  const Scenario visual = io::load_scenario_file(scenario.string());
  EXPECT_FALSE(visual.system.arm.visuals.empty());
  EXPECT_TRUE(visual.system.arm.base_visuals_are_satellite);
  std::string yaml = read_text(scenario);
  const std::string key = "  root_is_spacecraft: true\n";
  ASSERT_NE(yaml.find(key), std::string::npos);
  yaml.replace(yaml.find(key), key.size(), key + "  render_shapes: capsules\n");
  const Scenario caps = io::load_scenario_string(yaml, scenario.string());
  EXPECT_TRUE(caps.system.arm.visuals.empty());
  const Scenario again = io::load_scenario_string(io::scenario_to_yaml(caps), scenario.string());
  EXPECT_TRUE(again.system.arm.visuals.empty());
  yaml.replace(yaml.find("render_shapes: capsules"), 23, "render_shapes: collision");
  try {
    (void)io::load_scenario_string(yaml, scenario.string());
    ADD_FAILURE() << "collision accepted for an MJCF robot";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("render_shapes"), std::string::npos) << e.what();
  }
}

}  // namespace spacehil
