#pragma once
// Triangle meshes from files MuJoCo cannot read itself: COLLADA (.dae), the format most ROS
// URDFs use for their <visual> meshes. Read with Debian's assimp (its own library,
// `spacehil_mesh`, so that only rendering links it). Render only: never in the control loop.
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "spacehil/model/types.hpp"

namespace spacehil::io {

class MeshFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Vertices in metres in the mesh file's own frame; triangles as three vertex indices,
// counter-clockwise seen from outside when the file's faces are.
struct TriangleMesh {
  std::vector<Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  // The diffuse colour (and opacity) of the file's material that most triangles use, which rviz
  // draws when the URDF gives no <material>; rgba[0] < 0: the file names none.
  Eigen::Vector4d rgba{-1.0, 0.0, 0.0, 0.0};
};

// Every mesh of the file's scene merged into one, each placed by its node's transforms (all
// of them, <matrix>, <translate>, <rotate>, <scale>, instanced nodes once per instance) and
// scaled to metres by the file's <unit meter=...>; `<up_axis>` is ignored, as rviz and Gazebo
// ignore it (docs/conventions.md, "Drawn shapes"). Polygons are triangulated; points and lines
// are dropped; vertices at the same position are merged. One colour for all (MuJoCo draws a
// mesh in one): the material of most triangles. A node transform that mirrors
// (negative determinant) keeps the faces outward by reversing their order.
// Throws MeshFileError naming the file: not found, not COLLADA, a parse error (assimp's
// message), no triangles, a non-finite vertex.
TriangleMesh read_collada_mesh(const std::string& path);

}  // namespace spacehil::io
