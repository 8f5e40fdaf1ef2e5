/**
 * @file scene_io.h
 * @brief Private helpers of the scene module: mesh (assimp) and point-cloud (PCL) file loading.
 *
 * Both functions throw std::runtime_error with a one-line cause that does NOT name the scene
 * file; the parser (scene.cpp) prefixes "FILE:LINE: FIELD: " to turn it into a SceneError.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace aquanav {
namespace scene_io {

/// Largest mesh file accepted [bytes] (checked before parsing).
constexpr std::uintmax_t kMaxMeshFileBytes = std::uintmax_t{1} << 30;
/// Most triangles accepted in one mesh (a binary STL's declared count is checked before parsing).
constexpr std::size_t kMaxMeshTriangles = 2000000;
/// Largest vertex coordinate accepted [m] after scaling (a site is at most kilometres wide).
constexpr double kMaxMeshCoordinate_m = 1.0e6;
/// Triangles of at most this area are degenerate and dropped [m^2].
constexpr double kMinTriangleArea_m2 = 1.0e-12;

/// A triangle mesh in its own (file) frame.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;    ///< [m] after scaling
  std::vector<Eigen::Vector3i> triangles;   ///< indices into vertices (degenerate ones dropped)
  std::size_t degenerate_dropped = 0;       ///< zero-area triangles removed at load
};

/**
 * @brief Load a triangle mesh (STL, OBJ or PLY) with assimp.
 *
 * Imported with aiProcess_Triangulate | aiProcess_JoinIdenticalVertices; node transforms of the
 * file's scene graph are applied so that the result is in the file's root frame, then every vertex
 * is multiplied by `scale`. Non-triangle primitives (points, lines) are ignored.
 * @param path  absolute or cwd-relative file path
 * @param scale uniform scale factor (> 0) applied to the vertices [-]
 * Bad input (see scenes/README.md, "Mesh input"):
 *  - open (not closed) meshes and any winding (flipped normals) are accepted: a mesh is a set of
 *    triangle surfaces, distances are unsigned and normals are ignored;
 *  - degenerate (zero-area) triangles are dropped;
 *  - everything else below is a one-line error naming the file.
 * @throws std::runtime_error (one line) if the file is missing, unreadable, larger than
 *         kMaxMeshFileBytes, has (or, binary STL, declares) more than kMaxMeshTriangles
 *         triangles, has no triangles or only degenerate ones, or has a non-finite vertex or
 *         one beyond kMaxMeshCoordinate_m.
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
