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
  if (std::filesystem::file_size(path, ec) == 0) {
    throw std::runtime_error("mesh file '" + path + "' is empty");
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
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!v.allFinite()) {
      throw std::runtime_error("mesh file '" + path + "' contains a non-finite vertex");
    }
  }
  return mesh;
}

}  // namespace scene_io
}  // namespace aquanav
