// COLLADA (.dae) meshes: io::read_collada_mesh against the closed forms written beside the
// hand-made files of tests/data/collada (vertex sets, bounding boxes, volumes by the divergence
// theorem), the conventions ROS tools use (<unit meter> applied, <up_axis> not), bad files;
// then a COLLADA box as MuJoCo compiles it for render against the same box given as a URDF
// <box> (MuJoCo's own primitive), an open surface, a spacecraft's COLLADA bus on the floating
// satellite against the closed-form placement, and the renderer's pixels.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "spacehil/io/mesh_file.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/model/model.hpp"
#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/mujoco/render.hpp"
#include "support/test_support.hpp"

namespace spacehil {
namespace {

namespace fs = std::filesystem;

std::string collada(const std::string& name) { return test::test_data_path("collada/" + name); }

// Signed volume enclosed by the triangles (divergence theorem): positive when they face out.
double volume(const io::TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  return v;
}

double area(const io::TriangleMesh& m) {
  double a = 0.0;
  for (const auto& t : m.triangles)
    a += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  return a;
}

Eigen::AlignedBox3d bounds(const std::vector<Vector3d>& points) {
  Eigen::AlignedBox3d b;
  for (const Vector3d& p : points) b.extend(p);
  return b;
}

// Every expected point is a vertex (to tol) and there are no others.
void expect_vertex_set(const io::TriangleMesh& m, const std::vector<Vector3d>& expected,
                       double tol) {
  EXPECT_EQ(m.vertices.size(), expected.size());
  for (const Vector3d& e : expected) {
    double best = 1e300;
    for (const Vector3d& v : m.vertices) best = std::min(best, (v - e).norm());
    EXPECT_LT(best, tol) << "no vertex at " << e.transpose();
  }
}

// The eight corners of the box [lo, hi].
std::vector<Vector3d> corners(const Vector3d& lo, const Vector3d& hi) {
  std::vector<Vector3d> c;
  for (int k = 0; k < 8; ++k)
    c.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  return c;
}

// Assimp keeps vertices and transforms as float: 1e-7 relative.
constexpr double kTol = 1e-7;

TEST(ColladaMesh, UnitMeterScalesMillimetresToMetres) {
  const io::TriangleMesh m = io::read_collada_mesh(collada("box_mm.dae"));
  const Vector3d half(0.1, 0.05, 0.025);
  expect_vertex_set(m, corners(-half, half), kTol);
  EXPECT_EQ(m.triangles.size(), 12u);  // six quadrilaterals, triangulated
  EXPECT_NEAR(volume(m), 0.2 * 0.1 * 0.05, 1e-6 * 0.001);
  EXPECT_NEAR(area(m), 2.0 * (0.2 * 0.1 + 0.1 * 0.05 + 0.2 * 0.05), 1e-6 * 0.07);
}

TEST(ColladaMesh, UpAxisIsNotApplied) {
  // rviz and Gazebo draw a file's coordinates as written whatever its <up_axis>: this Y_UP box is
  // not turned to z-up (as the COLLADA spec would have it), and the Z_UP box_mm.dae above is not
  // turned to assimp's y-up (as assimp by default would: that test fails then).
  const io::TriangleMesh m = io::read_collada_mesh(collada("box_y_up.dae"));
  const Eigen::AlignedBox3d b = bounds(m.vertices);
  EXPECT_LT((b.min() - Vector3d(0.2, -0.03, -0.035)).norm(), kTol) << b.min().transpose();
  EXPECT_LT((b.max() - Vector3d(0.4, 0.07, 0.015)).norm(), kTol) << b.max().transpose();
  EXPECT_NEAR(volume(m), 0.001, 1e-9);
}

TEST(ColladaMesh, NodeTransformsPlaceEveryMeshAndMirrorsStayOutward) {
  const io::TriangleMesh m = io::read_collada_mesh(collada("nodes_cm.dae"));
  std::vector<Vector3d> expected;
  // The box turned 90 deg about z: half extents (0.05, 0.1, 0.025) about (1, 0, 0.5) m.
  for (const Vector3d& c : corners(Vector3d(0.95, -0.1, 0.475), Vector3d(1.05, 0.1, 0.525)))
    expected.push_back(c);
  // The tetrahedron: p -> Tz(0, 2 m, 0) Rx(90 deg) (p + (0.1 m, 0, 0)), Rx(90) (x,y,z) = (x,-z,y).
  for (const Vector3d& p : {Vector3d(0, 0, 0), Vector3d(0.04, 0, 0), Vector3d(0, 0.03, 0),
                            Vector3d(0, 0, 0.02)}) {
    const Vector3d q = p + Vector3d(0.1, 0, 0);
    expected.push_back(Vector3d(q.x(), -q.z(), q.y()) + Vector3d(0, 2.0, 0));
    expected.push_back(Vector3d(-p.x(), p.y(), p.z()) + Vector3d(0, -2.0, 0));  // mirrored
  }
  expect_vertex_set(m, expected, kTol);
  EXPECT_EQ(m.triangles.size(), 12u + 4u + 4u);
  // A mirrored copy with inward faces would cancel the other tetrahedron's 4 cm^3.
  EXPECT_NEAR(volume(m), 0.001 + 2 * 4e-6, 1e-9);
}

TEST(ColladaMesh, ExporterLayoutInInchesGivesTheBox) {
  // Normals at their own offset (assimp splits the corners, the reader merges them back),
  // materials, a camera and a light: only the box's triangles come out.
  const io::TriangleMesh m = io::read_collada_mesh(collada("box_inch_exporter.dae"));
  const Vector3d half = 0.0254 * Vector3d(2.0, 1.0, 0.5);
  expect_vertex_set(m, corners(-half, half), kTol);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_NEAR(volume(m), 8.0 * std::pow(0.0254, 3), 1e-6 * 8.0 * std::pow(0.0254, 3));
  // Its material's diffuse colour (a file without a material has none).
  EXPECT_LT((m.rgba - Eigen::Vector4d(0.6, 0.6, 0.65, 1.0)).norm(), 1e-6) << m.rgba.transpose();
  EXPECT_LT(io::read_collada_mesh(collada("box_mm.dae")).rgba[0], 0.0);
}

void expect_error(const std::string& path, const std::string& reason) {
  try {
    (void)io::read_collada_mesh(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const io::MeshFileError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(reason), std::string::npos) << m;
  }
}

std::string box_text() {
  std::ifstream in(collada("box_mm.dae"));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// box_mm.dae with its <polylist> replaced by `primitive`, written to a temporary folder.
fs::path box_with(const std::string& primitive, const std::string& name) {
  std::string text = box_text();
  const std::size_t a = text.find("<polylist"), b = text.find("</polylist>");
  text.replace(a, b + std::strlen("</polylist>") - a, primitive);
  const fs::path dir = fs::temp_directory_path() / "spacehil_collada_bad";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(ColladaMesh, BadFilesAreErrorsNamingFileAndReason) {
  const fs::path dir = fs::temp_directory_path() / "spacehil_collada_bad";
  fs::create_directories(dir);
  expect_error((dir / "absent.dae").string(), "file not found");
  const std::string box = box_text();
  const fs::path cut = dir / "cut.dae";
  std::ofstream(cut) << box.substr(0, box.size() / 2);
  expect_error(cut.string(), "cannot be read as COLLADA: ");  // assimp's message follows
  const fs::path binary = dir / "stl.dae";
  std::ofstream(binary, std::ios::binary) << std::string(80, '\0') << std::string(4, '\0');
  expect_error(binary.string(), "cannot be read as COLLADA");
  // A scene of lines only draws nothing.
  const fs::path no_triangles = box_with(
      "<lines count=\"1\"><input semantic=\"VERTEX\" source=\"#box-vertices\" offset=\"0\"/>"
      "<p>0 1</p></lines>",
      "lines.dae");
  expect_error(no_triangles.string(), "no triangles");
}

// ---- Through render's MJCF: MuJoCo's compiled mesh against a URDF <box> ----

std::string one_link(const std::string& geometry, const std::string& material = "") {
  return R"(<robot name="r"><link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  <visual><origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.5 0.7"/><geometry>)" + geometry + "</geometry>" + material + R"(</visual></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/></joint>
  </robot>)";
}

FixedBaseModel one_link_model(const std::string& geometry, const std::string& material = "") {
  FixedBaseModel fb;
  fb.arm = io::arm_from_urdf_string(one_link(geometry, material), "base", "arm", "r.urdf");
  fb.arm.visual_dir = fs::path(collada("box_mm.dae")).parent_path().string();
  return fb;
}

mujoco::MjcfOptions collada_options() {
  mujoco::MjcfOptions o;
  o.visual_geoms = true;
  o.file_shapes = true;
  o.motors = false;
  o.read_collada = io::read_collada_mesh;
  return o;
}

// World points of the drawn geoms (group 1) after mj_kinematics: a mesh's compiled vertices, a
// box's corners.
std::vector<Vector3d> drawn_points(const mujoco::MujocoModel& mj) {
  const mjModel* m = mj.model();
  const mjData* d = mj.data();
  std::vector<Vector3d> out;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] != 1) continue;
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
    const Vector3d x(d->geom_xpos + 3 * g);
    if (m->geom_type[g] == mjGEOM_MESH) {
      const int k = m->geom_dataid[g];
      const float* v = m->mesh_vert + 3 * m->mesh_vertadr[k];
      for (int i = 0; i < m->mesh_vertnum[k]; ++i)
        out.push_back(x + R * Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]));
    } else if (m->geom_type[g] == mjGEOM_BOX) {
      const Vector3d h(m->geom_size + 3 * g);
      for (const Vector3d& c : corners(-h, h)) out.push_back(x + R * c);
    }
  }
  return out;
}

std::vector<Vector3d> drawn_points(const FixedBaseModel& fb, double theta) {
  mujoco::MujocoModel mj(mujoco::mjcf_from_model(fb, collada_options()));
  VectorJ th(1);
  th << theta;
  mj.set_state(th, VectorJ::Zero(1));
  mj_kinematics(mj.model(), mj.data());
  return drawn_points(mj);
}

// Each of `expected` has a point of `got` within tol.
void expect_covered(const std::vector<Vector3d>& got, const std::vector<Vector3d>& expected,
                    double tol) {
  for (const Vector3d& a : expected) {
    double best = 1e300;
    for (const Vector3d& b : got) best = std::min(best, (a - b).norm());
    EXPECT_LT(best, tol) << "nothing drawn at " << a.transpose();
  }
}

TEST(ColladaRender, MeshBoxIsDrawnWhereTheUrdfBoxIs) {
  // box_mm.dae is 0.2 x 0.1 x 0.05 m; <mesh scale> 1 2 3 makes it the 0.2 x 0.2 x 0.15 box.
  const FixedBaseModel dae = one_link_model(R"(<mesh filename="box_mm.dae" scale="1 2 3"/>)");
  const FixedBaseModel box = one_link_model(R"(<box size="0.2 0.2 0.15"/>)");
  for (const double theta : {0.0, 0.9, -2.3}) {
    const std::vector<Vector3d> p = drawn_points(dae, theta), q = drawn_points(box, theta);
    ASSERT_EQ(p.size(), 8u);  // one mesh, its eight corners
    ASSERT_EQ(q.size(), 8u);
    expect_covered(p, q, 2e-6);  // the same point set (MuJoCo stores mesh vertices as float)
  }
}

// render's MJCF of fb fails with a ModelError whose message holds every one of `parts`.
void expect_render_error(const FixedBaseModel& fb, const std::vector<std::string>& parts) {
  std::string message;
  try {
    (void)mujoco::mjcf_from_model(fb, collada_options());
  } catch (const ModelError& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << "no error";
  for (const std::string& p : parts) EXPECT_NE(message.find(p), std::string::npos) << message;
}

TEST(ColladaRender, UnreadableColladaIsAnErrorNamingLinkFileAndReason) {
  const fs::path bad = fs::temp_directory_path() / "spacehil_render_bad.dae";
  std::ofstream(bad) << "<COLLADA version=\"1.4.1\"><asset>";
  expect_render_error(one_link_model("<mesh filename=\"" + bad.string() + "\"/>"),
                      {"link 'arm'", bad.string(), "cannot be read as COLLADA"});
  // A missing .dae file: the error every missing mesh gets.
  expect_render_error(one_link_model(R"(<mesh filename="absent.dae"/>)"),
                      {"mesh 'absent.dae' of link 'arm' not found"});
}

// RGBA of the one drawn mesh geom.
Eigen::Vector4d mesh_rgba(const FixedBaseModel& fb) {
  mujoco::MujocoModel mj(mujoco::mjcf_from_model(fb, collada_options()));
  const mjModel* m = mj.model();
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_group[g] == 1 && m->geom_type[g] == mjGEOM_MESH)
      return Eigen::Vector4f(m->geom_rgba + 4 * g).cast<double>();
  ADD_FAILURE() << "no mesh geom";
  return Eigen::Vector4d::Zero();
}

TEST(ColladaRender, FileColourUnlessTheUrdfGivesOne) {
  // As rviz: the file's material without a URDF <material>, the URDF's colour over it.
  EXPECT_LT((mesh_rgba(one_link_model(R"(<mesh filename="box_inch_exporter.dae"/>)")) -
             Eigen::Vector4d(0.6, 0.6, 0.65, 1.0)).norm(), 1e-6);
  EXPECT_LT((mesh_rgba(one_link_model(R"(<mesh filename="box_inch_exporter.dae"/>)",
                                      R"(<material name="m"><color rgba="0.1 0.2 0.3 0.4"/></material>)")) -
             Eigen::Vector4d(0.1, 0.2, 0.3, 0.4)).norm(), 1e-6);
  // A file without a material: the default link colour.
  EXPECT_GT((mesh_rgba(one_link_model(R"(<mesh filename="box_mm.dae"/>)")) -
             Eigen::Vector4d(0.6, 0.6, 0.65, 1.0)).norm(), 0.1);
}

TEST(ColladaRender, OpenSurfacesCompile) {
  // ROS visual meshes are often not closed: the box's top face alone (a plane, no volume) is
  // drawn where it is, not refused by MuJoCo's mesh compiler.
  const fs::path top = box_with(
      "<polylist count=\"1\"><input semantic=\"VERTEX\" source=\"#box-vertices\" offset=\"0\"/>"
      "<vcount>4</vcount><p>4 5 6 7</p></polylist>",
      "top.dae");
  const FixedBaseModel plane = one_link_model("<mesh filename=\"" + top.string() + "\"/>");
  const FixedBaseModel box = one_link_model(R"(<box size="0.2 0.1 0.05"/>)");
  const std::vector<Vector3d> p = drawn_points(plane, 0.7), q = drawn_points(box, 0.7);
  ASSERT_EQ(p.size(), 4u);
  expect_covered(q, p, 2e-6);  // each a corner of the box's top face
}

TEST(ColladaRender, SpacecraftShapeIsDrawnOnTheSatellite) {
  // A URDF whose root link is the spacecraft: its COLLADA bus (box_mm.dae x 5: 1 x 0.5 x 0.25 m)
  // rides on the free-floating satellite body. Closed form: Pi_sat sits at the bus's CoM
  // (0.05, 0, 0) in the root frame, same axes; the visual at (0, 0, 0.1), turned 0.4 rad about z.
  const std::string xml = R"(<robot name="sc"><link name="bus">
    <inertial><origin xyz="0.05 0 0"/><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="12" iyz="0" izz="14"/></inertial>
    <visual><origin xyz="0 0 0.1" rpy="0 0 0.4"/><geometry><mesh filename="box_mm.dae" scale="5 5 5"/></geometry></visual></link>
    <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
    <joint name="j" type="revolute"><parent link="bus"/><child link="arm"/><origin xyz="0.6 0 0"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)";
  const io::UrdfSystem sys = io::system_from_urdf_string(xml, "sc.urdf");
  SystemModel model;
  model.satellite = sys.satellite;
  model.arm = sys.arm;
  model.arm.visual_dir = fs::path(collada("box_mm.dae")).parent_path().string();
  mujoco::MujocoModel mj(mujoco::mjcf_from_model(model, collada_options()));
  const SatellitePose pose = test::random_pose(0.5);
  mj.set_state(pose, VectorJ::Zero(1), VectorV::Zero(model.nv()));
  mj_kinematics(mj.model(), mj.data());
  const Matrix3d Rz = Eigen::AngleAxisd(0.4, Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Vector3d> expected;
  for (const Vector3d& c : corners(-Vector3d(0.5, 0.25, 0.125), Vector3d(0.5, 0.25, 0.125)))
    expected.push_back(pose.r_s_ine + pose.R_ine_sat * (Vector3d(-0.05, 0, 0.1) + Rz * c));
  const std::vector<Vector3d> drawn = drawn_points(mj);
  EXPECT_EQ(drawn.size(), 8u);  // the bus's mesh (the arm's capsule is not counted), no stand-in box
  expect_covered(drawn, expected, 1e-5);
}

TEST(ColladaRender, RendererDrawsTheCollada) {
  // The renderer's own options read COLLADA: the box covers pixels that the empty scene does not.
  mujoco::RenderOptions o;
  o.width = 120;
  o.height = 90;
  o.shadows = o.reflections = false;
  mujoco::SceneRenderer r(one_link_model(R"(<mesh filename="box_mm.dae" scale="3 6 9"/>)"), o);
  mujoco::CameraView v = mujoco::default_view(mujoco::SceneKind::Testbed);
  v.lookat = Vector3d(0.1, -0.2, 0.5);
  v.distance = 2.5;
  r.set_camera(v);
  const mujoco::Image with = r.render(), without = r.render("", "", false);
  std::size_t differ = 0;
  for (std::size_t p = 0; p < with.rgb.size() / 3; ++p)
    differ += std::memcmp(&with.rgb[3 * p], &without.rgb[3 * p], 3) != 0;
  EXPECT_GT(differ, 300u);
}

}  // namespace
}  // namespace spacehil
