#include "spacehil/io/mesh_file.hpp"

#include <assimp/Importer.hpp>
#include <assimp/commonMetaData.h>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <tuple>

namespace spacehil::io {
namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) e(r, c) = m[static_cast<unsigned>(r)][static_cast<unsigned>(c)];
  return e;
}

struct Merger {
  const aiScene& scene;
  const std::string& path;
  TriangleMesh out;
  std::map<std::tuple<double, double, double>, int> index;  // merges equal positions
  std::map<unsigned, std::size_t> triangles_of_material;

  int vertex(const Vector3d& p) {
    if (!p.allFinite()) throw MeshFileError("mesh '" + path + "': a vertex is not finite");
    const auto [it, added] = index.emplace(std::make_tuple(p.x(), p.y(), p.z()),
                                           static_cast<int>(out.vertices.size()));
    if (added) out.vertices.push_back(p);
    return it->second;
  }

  // T_file_node: the node's pose in the file's frame, the root's unit scale included.
  void add(const aiNode& node, const Eigen::Matrix4d& T_parent) {
    const Eigen::Matrix4d T = T_parent * to_eigen(node.mTransformation);
    const bool mirrored = T.topLeftCorner<3, 3>().determinant() < 0.0;
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      const aiMesh& m = *scene.mMeshes[node.mMeshes[k]];
      std::vector<int> at(m.mNumVertices);
      for (unsigned v = 0; v < m.mNumVertices; ++v) {
        const aiVector3D& p = m.mVertices[v];
        at[v] = vertex((T * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>());
      }
      const std::size_t before = out.triangles.size();
      for (unsigned f = 0; f < m.mNumFaces; ++f) {
        const aiFace& face = m.mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines draw nothing
        std::array<int, 3> t{at[face.mIndices[0]], at[face.mIndices[1]], at[face.mIndices[2]]};
        if (mirrored) std::swap(t[1], t[2]);
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // collapsed by the merge
        out.triangles.push_back(t);
      }
      triangles_of_material[m.mMaterialIndex] += out.triangles.size() - before;
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) add(*node.mChildren[c], T);
  }
};

// The diffuse colour of the material, rgba[0] < 0 for assimp's stand-in (a mesh without one).
Eigen::Vector4d material_rgba(const aiMaterial& material) {
  aiString name;
  aiColor4D c;
  if (material.Get(AI_MATKEY_NAME, name) != AI_SUCCESS || name == aiString(AI_DEFAULT_MATERIAL_NAME) ||
      material.Get(AI_MATKEY_COLOR_DIFFUSE, c) != AI_SUCCESS)
    return {-1.0, 0.0, 0.0, 0.0};
  float opacity = 1.0f;
  material.Get(AI_MATKEY_OPACITY, opacity);
  return Eigen::Vector4d(c.r, c.g, c.b, c.a * opacity).cwiseMax(0.0).cwiseMin(1.0);
}

}  // namespace

TriangleMesh read_collada_mesh(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw MeshFileError("mesh '" + path + "': file not found");
  Assimp::Importer importer;
  // assimp turns a Z_UP (or X_UP) file into its own Y-up frame by a rotation in the root node;
  // rviz and Gazebo draw the file's coordinates as they are, so we keep them (the root then
  // holds only the <unit meter> scale, which both apply).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // A scene without meshes must stay empty, not get assimp's stand-in skeleton mesh.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  // COLLADA only: a file that assimp reads with another of its readers is refused below (its
  // format metadata), not drawn by a guess.
  const std::size_t collada = importer.GetImporterIndex(".dae");
  if (collada == static_cast<std::size_t>(-1))
    throw MeshFileError("mesh '" + path + "': this assimp has no COLLADA reader");
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_ValidateDataStructure);
  if (scene == nullptr) {
    throw MeshFileError("mesh '" + path + "': cannot be read as COLLADA: " +
                        importer.GetErrorString());
  }
  aiString format;
  if (scene->mMetaData == nullptr || !scene->mMetaData->Get(AI_METADATA_SOURCE_FORMAT, format) ||
      std::strstr(format.C_Str(), "Collada") == nullptr) {
    throw MeshFileError("mesh '" + path + "': not a COLLADA file (assimp read it as '" +
                        std::string(format.C_Str()) + "')");
  }
  if (scene->mRootNode == nullptr)
    throw MeshFileError("mesh '" + path + "': the COLLADA scene has no nodes");
  Merger merger{*scene, path, {}, {}, {}};
  merger.add(*scene->mRootNode, Eigen::Matrix4d::Identity());
  if (merger.out.triangles.empty()) {
    throw MeshFileError("mesh '" + path + "': no triangles in its <visual_scene> (" +
                        std::to_string(scene->mNumMeshes) + " meshes)");
  }
  const auto most = std::max_element(
      merger.triangles_of_material.begin(), merger.triangles_of_material.end(),
      [](const auto& a, const auto& b) { return a.second < b.second; });
  if (most->first < scene->mNumMaterials)
    merger.out.rgba = material_rgba(*scene->mMaterials[most->first]);
  return std::move(merger.out);
}

}  // namespace spacehil::io
