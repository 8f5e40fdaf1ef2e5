/**
 * @file mesh_io.cpp
 * @brief Triangle-mesh loading for `type: mesh` obstacles with assimp (STL, OBJ, PLY).
 */
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "scene_io.h"

namespace aquanav {
namespace scene_io {
namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// Collapses a possibly multi-line library message to one line.
std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

/// Appends the triangles of `node` and its children, transformed into the file's root frame.
void collectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& T_root_parent,
                 double scale, TriangleMesh& out) {
  const aiMatrix4x4 T_root_node = T_root_parent * node.mTransformation;
  for (unsigned int m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned int v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = T_root_node * mesh.mVertices[v];
      out.vertices.emplace_back(scale * p.x, scale * p.y, scale * p.z);
    }
    for (unsigned int f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points / lines left after triangulation
      out.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                 base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned int c = 0; c < node.mNumChildren; ++c) {
    collectNode(scene, *node.mChildren[c], T_root_node, scale, out);
  }
}

/// Binary STL's declared triangle count, or -1 if `path` is not a binary STL. An STL is taken as
/// binary when its header does not start with "solid" or its size matches the declared count
/// (some exporters start binary headers with "solid" too).
long long binaryStlTriangleCount(const std::string& path, std::uintmax_t file_size) {
  if (file_size < 84) return -1;
  std::ifstream in(path, std::ios::binary);
  char header[84];
  if (!in.read(header, sizeof header)) return -1;
  std::uint32_t count = 0;
  std::memcpy(&count, header + 80, sizeof count);
  const bool ascii_header = std::string(header, 5) == "solid";
  const bool size_matches = 84 + 50 * static_cast<std::uintmax_t>(count) == file_size;
  return (!ascii_header || size_matches) ? static_cast<long long>(count) : -1;
}

/// Twice the area of triangle t [m^2].
double doubleArea(const TriangleMesh& mesh, const Eigen::Vector3i& t) {
  const Eigen::Vector3d& a = mesh.vertices[t[0]];
  return (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
}

}  // namespace

TriangleMesh loadMesh(const std::string& path, double scale) {
  const std::string ext = lowerExtension(path);
  if (ext != ".stl" && ext != ".obj" && ext != ".ply") {
    throw std::runtime_error("unsupported mesh format '" + ext + "' of '" + path +
                             "' (expected .stl, .obj or .ply)");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error("mesh file '" + path + "' does not exist");
  }
  if (!std::ifstream(path).good()) {
    throw std::runtime_error("mesh file '" + path + "' is not readable");
  }
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  if (file_size == 0) {
    throw std::runtime_error("mesh file '" + path + "' is empty");
  }
  // Size limits before parsing, so that an absurdly large file fails at once instead of
  // exhausting memory or time in assimp.
  if (file_size > kMaxMeshFileBytes) {
    throw std::runtime_error("mesh file '" + path + "' is " + std::to_string(file_size) +
                             " bytes, more than the limit of " +
                             std::to_string(kMaxMeshFileBytes));
  }
  if (ext == ".stl") {
    const long long declared = binaryStlTriangleCount(path, file_size);
    if (declared > static_cast<long long>(kMaxMeshTriangles)) {
      throw std::runtime_error("mesh file '" + path + "' declares " + std::to_string(declared) +
                               " triangles, more than the limit of " +
                               std::to_string(kMaxMeshTriangles));
    }
  }

  Assimp::Importer importer;
  // Only positions matter for collision: drop normals, colours and texture coordinates first so
  // that JoinIdenticalVertices welds corners shared by faces with different normals (STL).
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr ||
      (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    throw std::runtime_error("cannot read mesh file '" + path +
                             "': " + oneLine(importer.GetErrorString()));
  }
  TriangleMesh mesh;
  collectNode(*scene, *scene->mRootNode, aiMatrix4x4(), scale, mesh);
  if (mesh.triangles.empty()) {
    throw std::runtime_error("mesh file '" + path + "' contains no triangles");
  }
  if (mesh.triangles.size() > kMaxMeshTriangles) {
    throw std::runtime_error("mesh file '" + path + "' has " +
                             std::to_string(mesh.triangles.size()) +
                             " triangles, more than the limit of " +
                             std::to_string(kMaxMeshTriangles));
  }
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!v.allFinite()) {
      throw std::runtime_error("mesh file '" + path + "' contains a non-finite vertex");
    }
    if (v.cwiseAbs().maxCoeff() > kMaxMeshCoordinate_m) {
      throw std::runtime_error("mesh file '" + path + "' has a vertex farther than " +
                               std::to_string(static_cast<int>(kMaxMeshCoordinate_m)) +
                               " m from its origin (after scaling)");
    }
  }
  // Degenerate triangles (repeated corners, zero area) have no surface to collide with and
  // make FCL's contact normals undefined: dropped, an error only if nothing is left.
  std::vector<Eigen::Vector3i> kept;
  kept.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (doubleArea(mesh, t) > 2.0 * kMinTriangleArea_m2) kept.push_back(t);
  }
  mesh.degenerate_dropped = mesh.triangles.size() - kept.size();
  if (kept.empty()) {
    throw std::runtime_error("mesh file '" + path + "' contains only degenerate (zero-area) " +
                             "triangles");
  }
  mesh.triangles = std::move(kept);
  return mesh;
}

}  // namespace scene_io
}  // namespace aquanav
