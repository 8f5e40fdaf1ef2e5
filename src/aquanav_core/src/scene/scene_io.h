/**
 * @file scene_io.h
 * @brief Private helpers of the scene module: mesh (assimp) and point-cloud (PCL) file loading.
 *
 * Both functions throw std::runtime_error with a one-line cause that does NOT name the scene
 * file; the parser (scene.cpp) prefixes "FILE:LINE: FIELD: " to turn it into a SceneError.
 */
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace aquanav {
namespace scene_io {

/// A triangle mesh in its own (file) frame.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;    ///< [m] after scaling
  std::vector<Eigen::Vector3i> triangles;   ///< indices into vertices
};

/**
 * @brief Load a triangle mesh (STL, OBJ or PLY) with assimp.
 *
 * Imported with aiProcess_Triangulate | aiProcess_JoinIdenticalVertices; node transforms of the
 * file's scene graph are applied so that the result is in the file's root frame, then every vertex
 * is multiplied by `scale`. Non-triangle primitives (points, lines) are ignored.
 * @param path  absolute or cwd-relative file path
 * @param scale uniform scale factor (> 0) applied to the vertices [-]
 * @throws std::runtime_error (one line) if the file is missing, unreadable, has no triangles or
 *         contains non-finite vertices.
 */
TriangleMesh loadMesh(const std::string& path, double scale);

/**
 * @brief Load a point cloud (PCD or PLY, chosen by extension) with PCL's io module.
 * @return the finite points of the file, in the file's frame [m]; non-finite points are dropped.
 * @throws std::runtime_error (one line) if the file is missing, unreadable, of another format or
 *         holds no finite point.
 */
std::vector<Eigen::Vector3d> loadCloud(const std::string& path);

}  // namespace scene_io
}  // namespace aquanav
