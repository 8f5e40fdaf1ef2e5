/**
 * @file collision_world.h
 * @brief Signed distances between the vehicle body (a box) and the obstacles, at a pose and over
 * the body's swept volume between two poses (FCL, GJK/EPA via libccd).
 *
 * This is what the optimiser linearises (paper section III-B; Schulman et al. 2013, section V,
 * "continuous-time collision avoidance" by convex hulls of the body at consecutive waypoints).
 * Header depends on Eigen and std only; FCL lives behind a pimpl.
 *
 * Thread safety: const methods may be called concurrently from several threads; mutating
 * methods (add*, clear*) must not run concurrently with anything else.
 *
 * Non-finite poses are reported as in collision (distance_m = -inf, obstacle_index = -1;
 * bodyClear false) rather than passed to FCL, whose libccd code asserts on NaN.
 */
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "aquanav_core/scene/scene.h"

namespace aquanav {

/// One body-obstacle signed distance with the data needed to linearise it.
struct DistanceResult {
  /// Signed distance [m]; negative = penetration depth.
  double distance_m = 0.0;
  /// Index of the obstacle (CollisionWorld::obstacleName gives its name); -1 if none in range.
  int obstacle_index = -1;
  /// Witness point on the body (or swept hull) and on the obstacle, map frame [m].
  Eigen::Vector3d point_body_map = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_obstacle_map = Eigen::Vector3d::Zero();
  /// Unit normal, map frame, pointing from the obstacle towards the body: moving the body by
  /// +eps*normal_map increases distance_m by eps (to first order).
  Eigen::Vector3d normal_map = Eigen::Vector3d::UnitZ();
  /// Swept queries: interpolation parameter in [0,1] of the body pose the witness belongs to
  /// (0 = first pose, 1 = second pose). Body queries: 0.
  double t = 0.0;
  /// Witness point in the body frame of the pose at parameter t [m]:
  /// point_body_map ~= T(t) * point_body_local.
  Eigen::Vector3d point_body_local = Eigen::Vector3d::Zero();
};

/// A convex polytope obstacle given by its vertices (map frame) - map hulls, virtual obstacles.
struct ConvexPolytope {
  std::vector<Eigen::Vector3d> vertices_map;
  std::string name;
};

/**
 * Polytopes become FCL convex geometries through qhull (their facets), once per distinct vertex
 * list: CollisionWorld::addPolytopes() and PathValidator share a process-wide cache keyed by
 * the exact vertices, holding the geometries weakly (alive while some world or validator uses
 * them). Online, each map snapshot differs from the previous one only in the blocks rebuilt, so
 * the planner's per-snapshot world and validator reuse the others (without the cache the
 * planner thread spent most of its time in qhull, building both of every snapshot).
 */
struct ConvexCacheStats {
  std::size_t hits = 0;     ///< geometries reused since the process started [-]
  std::size_t misses = 0;   ///< geometries built (qhull) [-]
  std::size_t entries = 0;  ///< entries held now, expired ones included until swept [-]
};
ConvexCacheStats convexCacheStats();

/// Distances from the vehicle body to a set of obstacles.
class CollisionWorld {
 public:
  /// Empty world with the given body box (length x, width y, height z) [m].
  explicit CollisionWorld(const Eigen::Vector3d& body_size_m = Eigen::Vector3d(0.65, 0.45, 0.13));
  /// World of a scene: its obstacles (cloud obstacles excluded: add their hulls with
  /// addPolytopes) and its floor half-space.
  explicit CollisionWorld(const Scene& scene);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  /// Adds one scene obstacle (box, cylinder, sphere, mesh). Returns its index.
  int addObstacle(const Obstacle& obstacle);
  /// Adds convex polytopes (e.g. from the convex-hull map). Returns the first index.
  int addPolytopes(const std::vector<ConvexPolytope>& polytopes);
  /// Adds a sphere obstacle (virtual obstacles of the correction step). Returns its index.
  int addSphere(const Eigen::Vector3d& center_map, double radius_m, const std::string& name);
  /// Horizontal floor: everything below z = floor_z is solid.
  void setFloor(double floor_z);

  int numObstacles() const;
  const std::string& obstacleName(int index) const;
  const Eigen::Vector3d& bodySize() const;

  /// Smallest signed distance of the body at T_map_body to any obstacle. Returns +inf with
  /// obstacle_index -1 when the world is empty.
  DistanceResult bodyDistance(const Eigen::Isometry3d& T_map_body) const;
  /// True iff the body at T_map_body is at least clearance_m from every obstacle (fast path:
  /// broadphase culling + early exit; for sampling-based planners' state validity).
  bool bodyClear(const Eigen::Isometry3d& T_map_body, double clearance_m) const;
  /// True iff the body box grown by clearance_m on every side (size + 2 clearance_m) at
  /// T_map_body touches no obstacle (boolean FCL collision only, no distance query). Implies
  /// bodyClear(T_map_body, clearance_m); it asks for more than clearance_m only towards the box's
  /// edges and corners (up to sqrt(3) clearance_m). For BiT-RRT in the correction step, whose
  /// clearance only has to be below d_min (paper III-C).
  bool grownBodyClear(const Eigen::Isometry3d& T_map_body, double clearance_m) const;
  /// Signed distances of the body to every obstacle closer than query_radius_m.
  std::vector<DistanceResult> bodyDistances(const Eigen::Isometry3d& T_map_body,
                                            double query_radius_m) const;

  /// Smallest signed distance of the swept volume between T0 and T1 (convex hull of the body at
  /// both poses, subdivided where the rotation between them exceeds max_hull_rotation_rad or
  /// the hull-error limit, see setMaxHullError). Motion: lerp position, slerp orientation.
  /// Result: t is the witness's interpolation parameter by Trajopt's supporting-vertex rule
  /// (the end whose corners reach furthest toward the obstacle along -normal_map gets t = 0 or 1
  /// of its sub-segment; when both ends reach equally far, within 0.1 mm, t is the projection of
  /// the witness on the segment between the two ends' support points), so
  /// d(distance)/d(position of T0) ~= (1-t) * normal_map and d/d(position of T1) ~= t * normal_map;
  /// point_body_local = T(t)^-1 * point_body_map.
  DistanceResult sweptDistance(const Eigen::Isometry3d& T0_map_body,
                               const Eigen::Isometry3d& T1_map_body) const;
  /// Swept-volume signed distance to every obstacle closer than query_radius_m (one result per
  /// obstacle: the smallest over the subdivisions).
  std::vector<DistanceResult> sweptDistances(const Eigen::Isometry3d& T0_map_body,
                                             const Eigen::Isometry3d& T1_map_body,
                                             double query_radius_m) const;

  /// Rotation between two poses above which the swept hull is subdivided [rad]. Default 0.25.
  void setMaxHullRotation(double rad);
  /// Largest allowed excess of a sub-hull over the true swept volume [m]. Default 0.01.
  /// The hull of the body at two orientations Delta-theta apart fills the notch the rotating
  /// faces leave, up to r * sin(Delta-theta / 2) deep (r = body half-diagonal), so each sub-hull
  /// also spans at most 2 * asin(max_hull_error_m / r) of rotation (0.051 rad for Aqua2 at
  /// 0.01 m). The effective limit is the smaller of the two.
  void setMaxHullError(double max_hull_error_m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Problems with a planning query: start/goal in collision, above the surface, out of bounds.
/// Returns "" when fine, else a one-line cause naming the field and the obstacle, e.g.
/// "goal: body in collision with obstacle 'wall' (distance -0.12 m)".
/// Start/goal collision uses clearance 0 (the body must not penetrate); a goal without
/// orientation (free attitude) is in collision only if every level attitude (yaw every 30 deg)
/// collides. Also reports non-finite values, positions outside scene.bounds and a body corner
/// above scene.surface_z.
std::string checkQuery(const Scene& scene, const CollisionWorld& world);

/// Warning (not an error): start/goal clearance below d_min [m]. "" when both keep d_min, else
/// e.g. "start: clearance 0.20 m to 'pillar' is below d_min 0.60 m" (start and goal joined by
/// "; ").
std::string checkQueryClearance(const Scene& scene, const CollisionWorld& world, double d_min);

}  // namespace aquanav
