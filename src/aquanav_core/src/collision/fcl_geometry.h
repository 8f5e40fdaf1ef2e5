/**
 * @file fcl_geometry.h
 * @brief Private helpers of the collision module: scene obstacle -> FCL geometry, convex hulls
 * (qhull) -> fcl::Convex, the shared FCL distance request. Not installed; FCL stays out of the
 * public headers.
 *
 * Both CollisionWorld and PathValidator build their own FCL objects with these factories; the
 * distance queries themselves (linearised swept hulls vs. sampling with a hull bound) are
 * separate code.
 */
#pragma once

#include <fcl/fcl.h>

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "aquanav_core/scene/scene.h"

namespace aquanav {
namespace detail {

/// Penetration reported for a mesh obstacle when FCL's (unsigned) BVH distance is ~0 and the
/// contact query gives no deeper estimate [m]. Keeps a penetration from reading as clearance.
constexpr double kMeshContactDistance_m = -0.01;
/// BVH distances at or below this are treated as contact [m].
constexpr double kMeshContactThreshold_m = 1e-6;

/// FCL distance request used everywhere in the module: signed distance, nearest points in the
/// world (map) frame, GJK/EPA from libccd (checked numerically by test_collision_world).
inline fcl::DistanceRequestd makeSignedDistanceRequest() {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.enable_signed_distance = true;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  return request;
}

/**
 * @brief Triangulated convex hull of a 3D point set, computed by qhull (libqhull_r, reentrant).
 * @param points input points (any frame) [m]
 * @param[out] hull_vertices the hull's vertices (subset of points, same frame)
 * @param[out] faces FCL face encoding {3, i0, i1, i2, 3, ...}, counter-clockwise seen from outside
 * @return number of triangles, 0 when qhull fails (fewer than 4 points, coincident points).
 * A flat set is joggled (qhull QJ) into a plate of negligible thickness.
 * Thread-safe (each call owns its qhull state).
 */
int convexHull(const std::vector<Eigen::Vector3d>& points,
               std::vector<fcl::Vector3d>* hull_vertices, std::vector<int>* faces);

/// A convex FCL geometry of a point set: vertices are expressed relative to their centroid and
/// the returned transform T_map_convex places that centroid. nullptr when the hull is degenerate.
/// Support-point set of <= 32 points as an fcl::Convex without facets (distance queries only).
std::shared_ptr<fcl::Convexd> makeSupportSet(const std::vector<Eigen::Vector3d>& points_map,
                                             fcl::Transform3d* T_map_convex);
std::shared_ptr<fcl::Convexd> makeConvex(const std::vector<Eigen::Vector3d>& points_map,
                                         fcl::Transform3d* T_map_convex);
/// makeConvex() through the process-wide cache (see ConvexCacheStats): the same geometry for the
/// same vertex list while it is alive anywhere. Thread-safe.
std::shared_ptr<fcl::Convexd> makeConvexCached(const std::vector<Eigen::Vector3d>& points_map,
                                               fcl::Transform3d* T_map_convex);

/// Bounding volumes of a mesh's BVH: OBBRSS (distance and collision) or OBB (collision only,
/// cheaper against a box query).
enum class MeshBv { Obbrss, Obb };

/// FCL geometry of a scene obstacle (box, cylinder, sphere, mesh as BVHModel<OBBRSS>, or
/// BVHModel<OBB> with MeshBv::Obb), in the obstacle frame. Throws std::invalid_argument naming
/// the obstacle on bad data (non-positive size, empty mesh, triangle index out of range, cloud).
std::shared_ptr<fcl::CollisionGeometryd> makeObstacleGeometry(const Obstacle& obstacle,
                                                              MeshBv bv = MeshBv::Obbrss);

/// Corners of a box of edge lengths size_m centred at the pose's origin, map frame [m].
inline std::vector<Eigen::Vector3d> boxCorners(const Eigen::Isometry3d& T_map_body,
                                               const Eigen::Vector3d& size_m) {
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(8);
  const Eigen::Vector3d h = 0.5 * size_m;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
    corners.push_back(T_map_body * c);
  }
  return corners;
}

}  // namespace detail
}  // namespace aquanav
