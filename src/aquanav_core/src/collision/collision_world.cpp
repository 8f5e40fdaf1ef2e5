/**
 * @file collision_world.cpp
 * @brief CollisionWorld: FCL signed distances between the vehicle body box (or its swept convex
 * hull between two poses) and the obstacles.
 *
 * - Obstacles live in an fcl::DynamicAABBTreeCollisionManager; queries are culled by AABB
 *   (inflated by the query radius / clearance) before any narrowphase call.
 * - Narrowphase: fcl::distance with signed distance and nearest points, GJK/EPA from libccd
 *   (libccd is accurate on these shapes). For shapes FCL 0.7 returns the nearest points in the world (map)
 *   frame; test_collision_world checks this numerically.
 * - Meshes (BVHModel<OBBRSS>): FCL's BVH distance is unsigned (0 when touching). When it is ~0 we
 *   run fcl::collide with contacts and report -max(penetration depth, 0.01 m), so penetration is
 *   never reported as clearance. A body entirely inside a closed mesh without touching a triangle
 *   is not detected (meshes are surfaces).
 * - Floor: an fcl::Halfspace. FCL 0.7's GJK distance against a half-space crashes (no support
 *   function; measured: segfault), so the distance of a convex query to it is evaluated exactly as
 *   the smallest Halfspace::signedDistance over the query's vertices.
 * - Swept volume (Schulman et al. 2013, "Motion planning with sequential convex optimization and
 *   convex collision checking", sec. V, continuous-time collision): the convex hull (qhull) of the
 *   body corners at both poses as an fcl::Convex, subdivided (poses by interpolatePose) when the
 *   rotation between the poses exceeds min(max_hull_rotation_rad, 2 asin(max_hull_error_m / r)):
 *   the hull of two rotated boxes fills the notch their faces leave, up to r sin(dtheta / 2)
 *   deep (r = body half-diagonal). Measured against brute-force sampling of the moving body on
 *   210 random motions (rotations up to 90 deg, shallow penetrations): max error 7 mm with the
 *   1 cm default; 34 mm with max_hull_rotation_rad = 0.25 alone. The interpolation parameter t
 *   of the witness uses Trajopt's supporting-vertex rule (see sweptWitnessT()).
 * - Cost: bodyClear and bodyDistance are cheap (meshes slowest); a swept query is dominated by
 *   its hull (qhull), which is skipped when the broadphase finds nothing within the query
 *   radius (profile: aquanav_optimizer_growth --scene FILE).
 */
#include "aquanav_core/collision/collision_world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

#include "aquanav_core/collision/path_validator.h"
#include "fcl_geometry.h"

namespace aquanav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A convex query shape: the body box at a pose or a swept hull.
struct QueryShape {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d T_map_shape = fcl::Transform3d::Identity();
  std::vector<Eigen::Vector3d> vertices_map;  ///< vertices of the shape, map frame [m]
  Eigen::AlignedBox3d aabb_map;               ///< AABB of vertices_map
};

QueryShape makeQuery(std::shared_ptr<fcl::CollisionGeometryd> geometry,
                     const fcl::Transform3d& T_map_shape, std::vector<Eigen::Vector3d> vertices) {
  QueryShape q;
  q.geometry = std::move(geometry);
  q.T_map_shape = T_map_shape;
  q.vertices_map = std::move(vertices);
  for (const auto& v : q.vertices_map) q.aabb_map.extend(v);
  return q;
}

/// Per-obstacle record. The CollisionObject carries a pointer to its record as user data.
struct ObstacleEntry {
  enum class Kind { Shape, Mesh, Floor };
  Kind kind = Kind::Shape;
  int index = -1;
  std::string name;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  /// Geometry of boolean collision tests, if not `geometry`: meshes as BVHModel<OBB>. In every
  /// (OBBRSS mesh, box) collide FCL fits an OBBRSS to the query box by an eigen-decomposition
  /// (~12 % of a wreck plan, mostly BiT-RRT's state checks); a box's OBB is the box itself.
  /// (Not AABB: FCL copies and refits an AABB tree in every mesh-shape collide.)
  std::shared_ptr<fcl::CollisionGeometryd> collide_geometry;
  const fcl::CollisionGeometryd* collideGeometry() const {
    return collide_geometry ? collide_geometry.get() : geometry.get();
  }
  fcl::Transform3d T_map_obstacle = fcl::Transform3d::Identity();
  std::unique_ptr<fcl::CollisionObjectd> object;  ///< in the broadphase (not for the floor)
  std::unique_ptr<fcl::Halfspaced> floor;         ///< Kind::Floor only (map frame)
};

}  // namespace

struct CollisionWorld::Impl {
  Eigen::Vector3d body_size_m;
  std::shared_ptr<fcl::Boxd> body_box;
  std::vector<std::unique_ptr<ObstacleEntry>> obstacles;
  int floor_index = -1;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  double max_hull_rotation_rad = 0.25;
  double max_hull_error_m = 0.01;

  explicit Impl(const Eigen::Vector3d& size) : body_size_m(size) {
    if (!size.allFinite() || (size.array() <= 0.0).any()) {
      throw std::invalid_argument("CollisionWorld: vehicle body size must be positive and finite");
    }
    body_box = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
  }

  int addEntry(std::unique_ptr<ObstacleEntry> entry, bool setup_now) {
    entry->index = static_cast<int>(obstacles.size());
    if (entry->kind != ObstacleEntry::Kind::Floor) {
      entry->object =
          std::make_unique<fcl::CollisionObjectd>(entry->geometry, entry->T_map_obstacle);
      entry->object->computeAABB();
      entry->object->setUserData(entry.get());
      manager.registerObject(entry->object.get());
      if (setup_now) manager.setup();
    }
    obstacles.push_back(std::move(entry));
    return obstacles.back()->index;
  }

  QueryShape bodyQuery(const Eigen::Isometry3d& T_map_body) const {
    return makeQuery(body_box, fcl::Transform3d(T_map_body.matrix()),
                     detail::boxCorners(T_map_body, body_size_m));
  }

  /// Signed distance of one query shape to one obstacle, witnesses and normal filled (t and
  /// point_body_local are left for the caller).
  /// cutoff_m: only distances below it are wanted; a mesh farther than that is reported at
  /// cutoff_m without witnesses (its BVH traversal prunes every node at least that far).
  DistanceResult pairDistance(const QueryShape& q, const ObstacleEntry& obs,
                              double cutoff_m = kInf) const;
  /// Signed distance only (used by the finite-difference normal fallback).
  double pairDistanceValue(const QueryShape& q, const ObstacleEntry& obs,
                           Eigen::Vector3d* p_body, Eigen::Vector3d* p_obs,
                           Eigen::Vector3d* contact_normal, double cutoff_m = kInf) const;

  /// Obstacles whose AABB overlaps the query's AABB inflated by radius_m (floor excluded).
  std::vector<const ObstacleEntry*> candidates(const QueryShape& q, double radius_m) const;
  /// Nearest obstacle to the query (broadphase distance traversal + floor).
  DistanceResult nearest(const QueryShape& q) const;
  /// All obstacles with distance < radius_m, sorted by distance. `found`: the broadphase
  /// candidates of q for radius_m when the caller has them already (else computed here), and
  /// with_floor false when the caller knows the floor is at least radius_m away.
  std::vector<DistanceResult> within(const QueryShape& q, double radius_m,
                                     const std::vector<const ObstacleEntry*>* found = nullptr,
                                     bool with_floor = true) const;

  /// bodyClear (box_metric false) and grownBodyClear (true): the floor's corners, then the
  /// broadphase candidates within clearance_m of the body's AABB.
  bool clearOf(const Eigen::Isometry3d& T_map_body, double clearance_m, bool box_metric) const;

  /// Swept query: per-obstacle minimum over the sub-hulls. nearest_only keeps only the minimum.
  std::vector<DistanceResult> swept(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                    double radius_m, bool nearest_only) const;
};

// ------------------------------------------------------------------------------ narrowphase

double CollisionWorld::Impl::pairDistanceValue(const QueryShape& q, const ObstacleEntry& obs,
                                               Eigen::Vector3d* p_body, Eigen::Vector3d* p_obs,
                                               Eigen::Vector3d* contact_normal,
                                               double cutoff_m) const {
  contact_normal->setZero();
  if (obs.kind == ObstacleEntry::Kind::Floor) {
    // Exact: a convex polytope's signed distance to a half-space is attained at a vertex.
    double d = kInf;
    for (const auto& v : q.vertices_map) d = std::min(d, obs.floor->signedDistance(v));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (const auto& v : q.vertices_map) {
      if (obs.floor->signedDistance(v) <= d + 1e-9) {
        sum += v;
        ++count;
      }
    }
    *p_body = sum / std::max(count, 1);
    *p_obs = *p_body - d * obs.floor->n;
    *contact_normal = obs.floor->n;  // exact normal, obstacle -> body
    return d;
  }

  const fcl::DistanceRequestd request = detail::makeSignedDistanceRequest();
  fcl::DistanceResultd result;
  const bool is_mesh = obs.kind == ObstacleEntry::Kind::Mesh;
  if (is_mesh) {
    // A cutoff starts FCL's BVH traversal with that distance as the best so far: nodes at least
    // that far are pruned (exact below the cutoff; the result is not updated when nothing is
    // nearer). At least 1 mm so that a contact (unsigned distance 0) is always found.
    const bool cut = std::isfinite(cutoff_m);
    if (cut) result.min_distance = std::max(cutoff_m, 1e-3);
    // Mesh first: FCL 0.7 returns the nearest points of a (shape, BVH) query in swapped order
    // (measured; test_collision_world checks the normal), those of (BVH, shape) correctly.
    fcl::distance(obs.geometry.get(), obs.T_map_obstacle, q.geometry.get(), q.T_map_shape,
                  request, result);
    if (cut && result.o1 == nullptr && result.o2 == nullptr) {
      p_body->setZero();
      p_obs->setZero();
      return result.min_distance;  // nothing nearer than the cutoff
    }
    *p_obs = result.nearest_points[0];
    *p_body = result.nearest_points[1];
  } else {
    try {
      fcl::distance(q.geometry.get(), q.T_map_shape, obs.geometry.get(), obs.T_map_obstacle,
                    request, result);
    } catch (const std::exception&) {
      // libccd's EPA can fail on degenerate contacts (FCL throws): fall back to the unsigned
      // GJK distance when separated, else a boolean contact reported as kMeshContactDistance_m.
      fcl::DistanceRequestd unsigned_request = request;
      unsigned_request.enable_signed_distance = false;
      result = fcl::DistanceResultd();
      fcl::distance(q.geometry.get(), q.T_map_shape, obs.geometry.get(), obs.T_map_obstacle,
                    unsigned_request, result);
      if (result.min_distance <= detail::kMeshContactThreshold_m) {
        result.min_distance = detail::kMeshContactDistance_m;
      }
    }
    *p_body = result.nearest_points[0];
    *p_obs = result.nearest_points[1];
  }
  double d = result.min_distance;

  if (is_mesh && d <= detail::kMeshContactThreshold_m) {
    fcl::CollisionRequestd creq(64, true);
    creq.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::CollisionResultd cres;
    fcl::collide(obs.geometry.get(), obs.T_map_obstacle, q.geometry.get(), q.T_map_shape, creq,
                 cres);
    if (cres.isCollision()) {
      double depth = 0.0;
      for (size_t i = 0; i < cres.numContacts(); ++i) {
        const auto& c = cres.getContact(i);
        if (c.penetration_depth >= depth) {
          depth = c.penetration_depth;
          *p_body = c.pos;
          *p_obs = c.pos;
          *contact_normal = c.normal;  // FCL: from o1 (mesh) to o2 (body), checked in tests
        }
      }
      d = std::min(-depth, detail::kMeshContactDistance_m);
    } else {
      d = std::max(d, 0.0);
    }
  }
  return d;
}

DistanceResult CollisionWorld::Impl::pairDistance(const QueryShape& q, const ObstacleEntry& obs,
                                                  double cutoff_m) const {
  DistanceResult r;
  r.obstacle_index = obs.index;
  Eigen::Vector3d contact_normal;
  r.distance_m = pairDistanceValue(q, obs, &r.point_body_map, &r.point_obstacle_map,
                                   &contact_normal, cutoff_m);
  if (r.distance_m >= cutoff_m) return r;  // not wanted (no witnesses for a pruned mesh)
  const Eigen::Vector3d diff = r.point_body_map - r.point_obstacle_map;
  if (contact_normal.squaredNorm() > 0.5) {
    r.normal_map = contact_normal.normalized();
  } else if (diff.norm() > 1e-6 && std::abs(r.distance_m) > 1e-6) {
    // Separated: witness obstacle -> body. Penetrating (EPA): the body witness lies inside the
    // obstacle and vice versa, so the separating direction is body -> obstacle witness.
    r.normal_map = (r.distance_m > 0.0 ? diff : -diff).normalized();
  } else {
    // Touching or coincident witnesses: central finite difference of the distance with respect
    // to a translation of the query shape.
    constexpr double h = 1e-4;
    Eigen::Vector3d grad;
    for (int k = 0; k < 3; ++k) {
      QueryShape qp = q, qm = q;
      qp.T_map_shape.translation()[k] += h;
      qm.T_map_shape.translation()[k] -= h;
      for (auto& v : qp.vertices_map) v[k] += h;
      for (auto& v : qm.vertices_map) v[k] -= h;
      Eigen::Vector3d a, b, c;
      grad[k] = (pairDistanceValue(qp, obs, &a, &b, &c) - pairDistanceValue(qm, obs, &a, &b, &c)) /
                (2.0 * h);
    }
    if (grad.norm() > 1e-3) {
      r.normal_map = grad.normalized();
    } else {
      const Eigen::Vector3d centre_diff =
          q.aabb_map.center() - Eigen::Vector3d(obs.T_map_obstacle.translation());
      r.normal_map =
          centre_diff.norm() > 1e-9 ? centre_diff.normalized() : Eigen::Vector3d::UnitZ();
    }
  }
  return r;
}

// ------------------------------------------------------------------------------ broadphase

namespace {

struct CandidateData {
  std::vector<const ObstacleEntry*> found;
};

bool collectCandidate(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* data = static_cast<CandidateData*>(cdata);
  auto* e1 = static_cast<const ObstacleEntry*>(o1->getUserData());
  auto* e2 = static_cast<const ObstacleEntry*>(o2->getUserData());
  data->found.push_back(e1 != nullptr ? e1 : e2);
  return false;  // keep going
}

fcl::CollisionObjectd makeAabbQueryObject(const Eigen::AlignedBox3d& box) {
  const Eigen::Vector3d size = box.sizes().cwiseMax(1e-9);
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = box.center();
  fcl::CollisionObjectd object(std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), tf);
  object.computeAABB();
  object.setUserData(nullptr);
  return object;
}

}  // namespace

std::vector<const ObstacleEntry*> CollisionWorld::Impl::candidates(const QueryShape& q,
                                                                   double radius_m) const {
  CandidateData data;
  if (manager.empty()) return data.found;
  Eigen::AlignedBox3d box = q.aabb_map;
  const double pad = std::max(radius_m, 0.0) + 1e-6;
  box.min().array() -= pad;
  box.max().array() += pad;
  fcl::CollisionObjectd query = makeAabbQueryObject(box);
  manager.collide(&query, &data, collectCandidate);
  std::sort(data.found.begin(), data.found.end(),
            [](const ObstacleEntry* a, const ObstacleEntry* b) { return a->index < b->index; });
  data.found.erase(std::unique(data.found.begin(), data.found.end()), data.found.end());
  return data.found;
}

DistanceResult CollisionWorld::Impl::nearest(const QueryShape& q) const {
  struct NearestData {
    const Impl* impl = nullptr;
    const QueryShape* query = nullptr;
    DistanceResult best;
  };
  NearestData data;
  data.impl = this;
  data.query = &q;
  data.best.distance_m = kInf;
  if (!manager.empty()) {
    fcl::CollisionObjectd query_object(q.geometry, q.T_map_shape);
    query_object.computeAABB();
    query_object.setUserData(nullptr);
    auto callback = [](fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata,
                       double& min_dist) -> bool {
      auto* d = static_cast<NearestData*>(cdata);
      auto* e1 = static_cast<const ObstacleEntry*>(o1->getUserData());
      const ObstacleEntry* entry = e1 != nullptr ? e1 : static_cast<const ObstacleEntry*>(
                                                            o2->getUserData());
      DistanceResult r = d->impl->pairDistance(*d->query, *entry);
      if (r.distance_m < d->best.distance_m) d->best = r;
      // The manager prunes subtrees whose AABB distance is not below min_dist; keep it
      // positive so overlapping AABBs (possibly deeper penetrations) are still visited.
      min_dist = std::max(d->best.distance_m, 0.0) + 1e-9;
      return false;
    };
    manager.distance(&query_object, &data, callback);
  }
  if (floor_index >= 0) {
    DistanceResult r = pairDistance(q, *obstacles[floor_index]);
    if (r.distance_m < data.best.distance_m) data.best = r;
  }
  return data.best;
}

std::vector<DistanceResult> CollisionWorld::Impl::within(
    const QueryShape& q, double radius_m, const std::vector<const ObstacleEntry*>* found,
    bool with_floor) const {
  std::vector<DistanceResult> out;
  const std::vector<const ObstacleEntry*> own = found ? std::vector<const ObstacleEntry*>{}
                                                      : candidates(q, radius_m);
  for (const ObstacleEntry* e : found ? *found : own) {
    DistanceResult r = pairDistance(q, *e, radius_m);
    if (r.distance_m < radius_m) out.push_back(r);
  }
  if (floor_index >= 0 && with_floor) {
    DistanceResult r = pairDistance(q, *obstacles[floor_index]);
    if (r.distance_m < radius_m) out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const DistanceResult& a, const DistanceResult& b) {
    return a.distance_m < b.distance_m;
  });
  return out;
}

// ------------------------------------------------------------------------------ swept volume

namespace {

/// Rotation angle between the orientations of two poses [rad].
double rotationAngle(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1) {
  const Eigen::Quaterniond q0(T0.linear()), q1(T1.linear());
  return q0.angularDistance(q1);
}

/**
 * Trajopt's supporting-vertex rule for the witness of a hull between poses Ta (t=0) and Tb (t=1):
 * the support value of each end in direction -normal (how far its closest corner reaches toward
 * the obstacle along the normal). If one end reaches clearly further (by more than
 * kSupportTol_m), the witness lies on that end's body: t = 0 or 1. Otherwise (a hull face spanned
 * by both ends, e.g. a translation parallel to an obstacle face) t is the projection of the hull
 * witness onto the segment between the two ends' support points, clamped to [0,1].
 * Returns t_local; point_body_local = T(t)^-1 * point_body_map.
 */
constexpr double kSupportTol_m = 1e-4;

double supportValue(const std::vector<Eigen::Vector3d>& corners, const Eigen::Vector3d& n,
                    Eigen::Vector3d* support_point) {
  double s = kInf;
  for (const auto& c : corners) s = std::min(s, n.dot(c));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const auto& c : corners) {
    if (n.dot(c) <= s + kSupportTol_m) {
      sum += c;
      ++count;
    }
  }
  *support_point = sum / std::max(count, 1);
  return s;
}

double sweptWitnessT(const std::vector<Eigen::Vector3d>& corners_a,
                     const std::vector<Eigen::Vector3d>& corners_b, const DistanceResult& r) {
  Eigen::Vector3d pa, pb;
  const double sa = supportValue(corners_a, r.normal_map, &pa);
  const double sb = supportValue(corners_b, r.normal_map, &pb);
  if (sa < sb - kSupportTol_m) return 0.0;
  if (sb < sa - kSupportTol_m) return 1.0;
  const Eigen::Vector3d ab = pb - pa;
  if (ab.squaredNorm() < 1e-12) return 0.5;
  return std::clamp((r.point_body_map - pa).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
}

}  // namespace

std::vector<DistanceResult> CollisionWorld::Impl::swept(const Eigen::Isometry3d& T0,
                                                        const Eigen::Isometry3d& T1,
                                                        double radius_m,
                                                        bool nearest_only) const {
  const double angle = rotationAngle(T0, T1);
  const double translation = (T1.translation() - T0.translation()).norm();
  // Hull-error limit: a rotation of dtheta leaves notches up to r * sin(dtheta / 2) deep that the
  // hull fills (r = body half-diagonal).
  const double r_half_diag = 0.5 * body_size_m.norm();
  const double max_rot_error = 2.0 * std::asin(std::min(1.0, max_hull_error_m / r_half_diag));
  const double max_rot = std::min(max_hull_rotation_rad, max_rot_error);
  int n_sub = 1;
  if (angle > max_rot) n_sub = static_cast<int>(std::ceil(angle / max_rot));
  // Per-obstacle minimum over the sub-hulls, only for the obstacles met (a few), so that a
  // query's cost does not grow with the number of obstacles in the world.
  std::vector<DistanceResult> per_obstacle;

  Eigen::Isometry3d Ta = T0;
  for (int k = 0; k < n_sub; ++k) {
    const double s0 = static_cast<double>(k) / n_sub;
    const double s1 = static_cast<double>(k + 1) / n_sub;
    const Eigen::Isometry3d Tb = (k + 1 == n_sub) ? T1 : interpolatePose(T0, T1, s1);
    const std::vector<Eigen::Vector3d> corners_a = detail::boxCorners(Ta, body_size_m);
    const std::vector<Eigen::Vector3d> corners_b = detail::boxCorners(Tb, body_size_m);

    QueryShape q;
    bool is_hull = false;
    // The culling's candidates and floor test hold for the hull too (same AABB and vertices).
    std::vector<const ObstacleEntry*> found;
    bool floor_near = false;
    if (!nearest_only) {
      // Cull before building the hull (qhull is the costly step): the hull's vertices are a subset
      // of these corners, so their AABB and lowest z bound the hull exactly.
      QueryShape bound;
      bound.vertices_map = corners_a;
      bound.vertices_map.insert(bound.vertices_map.end(), corners_b.begin(), corners_b.end());
      for (const auto& v : bound.vertices_map) bound.aabb_map.extend(v);
      if (floor_index >= 0) {
        const fcl::Halfspaced& floor = *obstacles[floor_index]->floor;
        for (const auto& v : bound.vertices_map) floor_near |= floor.signedDistance(v) < radius_m;
      }
      found = candidates(bound, radius_m);
      if (!floor_near && found.empty()) {
        Ta = Tb;
        continue;
      }
    }
    if (translation < 1e-9 && angle < 1e-9) {
      q = bodyQuery(Ta);
    } else {
      std::vector<Eigen::Vector3d> points = corners_a;
      points.insert(points.end(), corners_b.begin(), corners_b.end());
      fcl::Transform3d T_map_hull;
      std::shared_ptr<fcl::Convexd> hull = detail::makeSupportSet(points, &T_map_hull);
      if (hull) {
        std::vector<Eigen::Vector3d> hull_vertices;
        for (const auto& v : hull->getVertices()) hull_vertices.push_back(T_map_hull * v);
        q = makeQuery(hull, T_map_hull, std::move(hull_vertices));
        is_hull = true;
      } else {
        q = bodyQuery(Ta);  // degenerate hull (cannot happen for a box of positive size)
      }
    }

    std::vector<DistanceResult> results;
    if (nearest_only) {
      DistanceResult r = nearest(q);
      if (r.obstacle_index >= 0) results.push_back(r);
    } else if (is_hull) {
      results = within(q, radius_m, &found, floor_near);
    } else {
      results = within(q, radius_m);
    }
    for (DistanceResult& r : results) {
      const double t_local = is_hull ? sweptWitnessT(corners_a, corners_b, r) : 0.0;
      r.t = s0 + t_local * (s1 - s0);
      const Eigen::Isometry3d Tt = interpolatePose(T0, T1, r.t);
      r.point_body_local = Tt.inverse() * r.point_body_map;
      auto same = std::find_if(per_obstacle.begin(), per_obstacle.end(),
                               [&r](const DistanceResult& o) {
                                 return o.obstacle_index == r.obstacle_index;
                               });
      if (same == per_obstacle.end()) {
        per_obstacle.push_back(r);
      } else if (r.distance_m < same->distance_m) {
        *same = r;
      }
    }
    Ta = Tb;
  }

  std::vector<DistanceResult> out;
  for (const auto& r : per_obstacle) {
    if (r.obstacle_index >= 0 && r.distance_m < kInf) out.push_back(r);
  }
  // Ties in obstacle order, as when the minima were kept in an array indexed by obstacle.
  std::stable_sort(out.begin(), out.end(), [](const DistanceResult& a, const DistanceResult& b) {
    return a.distance_m < b.distance_m ||
           (a.distance_m == b.distance_m && a.obstacle_index < b.obstacle_index);
  });
  if (nearest_only && out.size() > 1) out.resize(1);
  return out;
}

// ------------------------------------------------------------------------------ public API

namespace {
/// Result for a non-finite pose: reported as a collision (FCL's libccd asserts on NaN input).
DistanceResult nonFiniteResult() {
  DistanceResult r;
  r.distance_m = -kInf;
  r.obstacle_index = -1;
  return r;
}
}  // namespace

CollisionWorld::CollisionWorld(const Eigen::Vector3d& body_size_m)
    : impl_(std::make_unique<Impl>(body_size_m)) {}

CollisionWorld::CollisionWorld(const Scene& scene)
    : impl_(std::make_unique<Impl>(scene.vehicle_size_m)) {
  for (const Obstacle& o : scene.obstacles) {
    if (o.type == Obstacle::Type::Cloud) continue;  // added as hulls by the caller
    auto entry = std::make_unique<ObstacleEntry>();
    entry->kind =
        o.type == Obstacle::Type::Mesh ? ObstacleEntry::Kind::Mesh : ObstacleEntry::Kind::Shape;
    entry->name = o.name;
    entry->geometry = detail::makeObstacleGeometry(o);
    if (o.type == Obstacle::Type::Mesh)
      entry->collide_geometry = detail::makeObstacleGeometry(o, detail::MeshBv::Obb);
    entry->T_map_obstacle = fcl::Transform3d(o.T_map_obstacle.matrix());
    impl_->addEntry(std::move(entry), false);
  }
  impl_->manager.setup();
  if (scene.floor_z) setFloor(*scene.floor_z);
}

CollisionWorld::~CollisionWorld() = default;

int CollisionWorld::addObstacle(const Obstacle& obstacle) {
  if (obstacle.type == Obstacle::Type::Cloud) {
    throw std::invalid_argument("obstacle '" + obstacle.name +
                                "': cloud obstacles are added as convex hulls (addPolytopes)");
  }
  auto entry = std::make_unique<ObstacleEntry>();
  entry->kind = obstacle.type == Obstacle::Type::Mesh ? ObstacleEntry::Kind::Mesh
                                                      : ObstacleEntry::Kind::Shape;
  entry->name = obstacle.name;
  entry->geometry = detail::makeObstacleGeometry(obstacle);
  if (obstacle.type == Obstacle::Type::Mesh)
    entry->collide_geometry = detail::makeObstacleGeometry(obstacle, detail::MeshBv::Obb);
  entry->T_map_obstacle = fcl::Transform3d(obstacle.T_map_obstacle.matrix());
  return impl_->addEntry(std::move(entry), true);
}

int CollisionWorld::addPolytopes(const std::vector<ConvexPolytope>& polytopes) {
  const int first = numObstacles();
  for (size_t i = 0; i < polytopes.size(); ++i) {
    const ConvexPolytope& p = polytopes[i];
    const std::string name = p.name.empty() ? "polytope " + std::to_string(i) : p.name;
    for (const auto& v : p.vertices_map) {
      if (!v.allFinite()) throw std::invalid_argument(name + ": non-finite vertex");
    }
    auto entry = std::make_unique<ObstacleEntry>();
    entry->kind = ObstacleEntry::Kind::Shape;
    entry->name = name;
    fcl::Transform3d T_map_convex;
    auto convex = detail::makeConvexCached(p.vertices_map, &T_map_convex);
    if (!convex) {
      throw std::invalid_argument(name + ": degenerate polytope (needs >= 4 distinct vertices)");
    }
    entry->geometry = convex;
    entry->T_map_obstacle = T_map_convex;
    impl_->addEntry(std::move(entry), false);
  }
  impl_->manager.setup();
  return first;
}

int CollisionWorld::addSphere(const Eigen::Vector3d& center_map, double radius_m,
                              const std::string& name) {
  if (!(radius_m > 0.0) || !std::isfinite(radius_m) || !center_map.allFinite()) {
    throw std::invalid_argument("sphere '" + name + "': radius must be positive and finite");
  }
  auto entry = std::make_unique<ObstacleEntry>();
  entry->kind = ObstacleEntry::Kind::Shape;
  entry->name = name;
  entry->geometry = std::make_shared<fcl::Sphered>(radius_m);
  entry->T_map_obstacle = fcl::Transform3d::Identity();
  entry->T_map_obstacle.translation() = center_map;
  return impl_->addEntry(std::move(entry), true);
}

void CollisionWorld::setFloor(double floor_z) {
  if (!std::isfinite(floor_z)) throw std::invalid_argument("floor_z: must be finite");
  if (impl_->floor_index >= 0) {
    impl_->obstacles[impl_->floor_index]->floor =
        std::make_unique<fcl::Halfspaced>(fcl::Vector3d::UnitZ(), floor_z);
    return;
  }
  auto entry = std::make_unique<ObstacleEntry>();
  entry->kind = ObstacleEntry::Kind::Floor;
  entry->name = "floor";
  // Solid below z = floor_z: FCL's half-space {x : n.x <= d} with n = -z, d = -floor_z would
  // be the solid; signedDistance(p) = n.p - d with n = +z, d = floor_z is the distance above it.
  entry->floor = std::make_unique<fcl::Halfspaced>(fcl::Vector3d::UnitZ(), floor_z);
  impl_->floor_index = impl_->addEntry(std::move(entry), false);
}

int CollisionWorld::numObstacles() const { return static_cast<int>(impl_->obstacles.size()); }

const std::string& CollisionWorld::obstacleName(int index) const {
  static const std::string kNone = "<none>";
  if (index < 0 || index >= numObstacles()) return kNone;
  return impl_->obstacles[index]->name;
}

const Eigen::Vector3d& CollisionWorld::bodySize() const { return impl_->body_size_m; }

DistanceResult CollisionWorld::bodyDistance(const Eigen::Isometry3d& T_map_body) const {
  if (!T_map_body.matrix().allFinite()) return nonFiniteResult();
  const QueryShape q = impl_->bodyQuery(T_map_body);
  DistanceResult r = impl_->nearest(q);
  if (r.obstacle_index >= 0) r.point_body_local = T_map_body.inverse() * r.point_body_map;
  r.t = 0.0;
  return r;
}

bool CollisionWorld::bodyClear(const Eigen::Isometry3d& T_map_body, double clearance_m) const {
  if (std::isnan(clearance_m)) return false;
  return impl_->clearOf(T_map_body, clearance_m, false);
}

bool CollisionWorld::grownBodyClear(const Eigen::Isometry3d& T_map_body,
                                    double clearance_m) const {
  if (!(clearance_m >= 0.0)) return false;
  return impl_->clearOf(T_map_body, clearance_m, true);
}

bool CollisionWorld::Impl::clearOf(const Eigen::Isometry3d& T_map_body, double clearance_m,
                                   bool box_metric) const {
  if (!T_map_body.matrix().allFinite()) return false;
  const QueryShape q = bodyQuery(T_map_body);
  if (floor_index >= 0) {
    const fcl::Halfspaced& floor = *obstacles[floor_index]->floor;
    for (const auto& v : q.vertices_map) {
      if (floor.signedDistance(v) < clearance_m) return false;
    }
  }
  if (manager.empty()) return true;
  Eigen::AlignedBox3d box = q.aabb_map;
  const double pad = std::max(clearance_m, 0.0) + 1e-6;
  box.min().array() -= pad;
  box.max().array() += pad;
  fcl::CollisionObjectd query = makeAabbQueryObject(box);
  // Exact prefilters for clearance > 0 (boolean FCL collision is much cheaper than signed
  // distance): the body box grown by the clearance on every side contains every point within
  // clearance_m of the body, so no contact with it means "clear of this obstacle"; a contact
  // of the body itself means distance <= 0 < clearance_m. In the box metric a contact of the
  // grown box is the verdict.
  struct ClearData {
    const Impl* impl;
    const QueryShape* q;
    double clearance_m;
    bool box_metric;
    std::shared_ptr<fcl::Boxd> grown_box;
    fcl::Transform3d T_map_body;
    bool clear = true;
  } data{this, &q, clearance_m, box_metric, nullptr, fcl::Transform3d(T_map_body.matrix())};
  if (clearance_m > 0.0 || box_metric) {
    const Eigen::Vector3d grown = body_size_m + Eigen::Vector3d::Constant(2.0 * clearance_m);
    data.grown_box = std::make_shared<fcl::Boxd>(grown.x(), grown.y(), grown.z());
  }
  auto callback = [](fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) -> bool {
    auto* d = static_cast<ClearData*>(cdata);
    auto* e1 = static_cast<const ObstacleEntry*>(o1->getUserData());
    const ObstacleEntry* entry =
        e1 != nullptr ? e1 : static_cast<const ObstacleEntry*>(o2->getUserData());
    if (d->grown_box) {
      fcl::CollisionRequestd request;
      request.gjk_solver_type = fcl::GST_LIBCCD;
      fcl::CollisionResultd grown_result;
      fcl::collide(d->grown_box.get(), d->T_map_body, entry->collideGeometry(),
                   entry->T_map_obstacle, request, grown_result);
      if (!grown_result.isCollision()) return false;  // farther than clearance_m: next
      if (d->box_metric) {
        d->clear = false;
        return true;
      }
      fcl::CollisionResultd body_result;
      fcl::collide(d->impl->body_box.get(), d->T_map_body, entry->collideGeometry(),
                   entry->T_map_obstacle, request, body_result);
      if (body_result.isCollision()) {
        d->clear = false;
        return true;
      }
    }
    Eigen::Vector3d a, b, c;
    if (d->impl->pairDistanceValue(*d->q, *entry, &a, &b, &c) < d->clearance_m) {
      d->clear = false;
      return true;  // early exit
    }
    return false;
  };
  manager.collide(&query, &data, callback);
  return data.clear;
}

std::vector<DistanceResult> CollisionWorld::bodyDistances(const Eigen::Isometry3d& T_map_body,
                                                          double query_radius_m) const {
  if (!T_map_body.matrix().allFinite()) return {nonFiniteResult()};
  const QueryShape q = impl_->bodyQuery(T_map_body);
  std::vector<DistanceResult> out = impl_->within(q, query_radius_m);
  const Eigen::Isometry3d T_body_map = T_map_body.inverse();
  for (auto& r : out) {
    r.t = 0.0;
    r.point_body_local = T_body_map * r.point_body_map;
  }
  return out;
}

DistanceResult CollisionWorld::sweptDistance(const Eigen::Isometry3d& T0_map_body,
                                             const Eigen::Isometry3d& T1_map_body) const {
  if (!T0_map_body.matrix().allFinite() || !T1_map_body.matrix().allFinite()) {
    return nonFiniteResult();
  }
  std::vector<DistanceResult> r = impl_->swept(T0_map_body, T1_map_body, 0.0, true);
  if (r.empty()) {
    DistanceResult none;
    none.distance_m = kInf;
    return none;
  }
  return r.front();
}

std::vector<DistanceResult> CollisionWorld::sweptDistances(const Eigen::Isometry3d& T0_map_body,
                                                           const Eigen::Isometry3d& T1_map_body,
                                                           double query_radius_m) const {
  if (!T0_map_body.matrix().allFinite() || !T1_map_body.matrix().allFinite()) {
    return {nonFiniteResult()};
  }
  return impl_->swept(T0_map_body, T1_map_body, query_radius_m, false);
}

void CollisionWorld::setMaxHullRotation(double rad) {
  if (!(rad > 0.0) || !std::isfinite(rad)) {
    throw std::invalid_argument("max_hull_rotation_rad: must be positive and finite");
  }
  impl_->max_hull_rotation_rad = rad;
}

void CollisionWorld::setMaxHullError(double max_hull_error_m) {
  if (!(max_hull_error_m > 0.0) || !std::isfinite(max_hull_error_m)) {
    throw std::invalid_argument("max_hull_error_m: must be positive and finite");
  }
  impl_->max_hull_error_m = max_hull_error_m;
}

// ------------------------------------------------------------------------------ geometry factories

namespace detail {

namespace {
template <typename Bv>
std::shared_ptr<fcl::CollisionGeometryd> makeBvhModel(const std::vector<fcl::Vector3d>& vertices,
                                                      const std::vector<fcl::Triangle>& triangles) {
  auto model = std::make_shared<fcl::BVHModel<Bv>>();
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}
}  // namespace

std::shared_ptr<fcl::CollisionGeometryd> makeObstacleGeometry(const Obstacle& o, MeshBv bv) {
  const std::string what = "obstacle '" + o.name + "'";
  switch (o.type) {
    case Obstacle::Type::Box:
      if (!o.box_size_m.allFinite() || (o.box_size_m.array() <= 0.0).any()) {
        throw std::invalid_argument(what + ": box size must be positive and finite");
      }
      return std::make_shared<fcl::Boxd>(o.box_size_m.x(), o.box_size_m.y(), o.box_size_m.z());
    case Obstacle::Type::Cylinder:
      if (!(o.radius_m > 0.0) || !(o.length_m > 0.0) || !std::isfinite(o.radius_m) ||
          !std::isfinite(o.length_m)) {
        throw std::invalid_argument(what + ": cylinder radius and length must be positive");
      }
      return std::make_shared<fcl::Cylinderd>(o.radius_m, o.length_m);
    case Obstacle::Type::Sphere:
      if (!(o.radius_m > 0.0) || !std::isfinite(o.radius_m)) {
        throw std::invalid_argument(what + ": sphere radius must be positive");
      }
      return std::make_shared<fcl::Sphered>(o.radius_m);
    case Obstacle::Type::Mesh: {
      if (o.mesh_vertices_obstacle.empty() || o.mesh_triangles.empty()) {
        throw std::invalid_argument(what + ": mesh '" + o.file + "' has no triangles");
      }
      std::vector<fcl::Vector3d> vertices;
      vertices.reserve(o.mesh_vertices_obstacle.size());
      for (const auto& v : o.mesh_vertices_obstacle) {
        if (!v.allFinite()) throw std::invalid_argument(what + ": non-finite mesh vertex");
        vertices.push_back(v);
      }
      std::vector<fcl::Triangle> triangles;
      triangles.reserve(o.mesh_triangles.size());
      const int n = static_cast<int>(vertices.size());
      for (const auto& t : o.mesh_triangles) {
        if ((t.array() < 0).any() || (t.array() >= n).any()) {
          throw std::invalid_argument(what + ": mesh triangle index out of range");
        }
        triangles.emplace_back(t[0], t[1], t[2]);
      }
      if (bv == MeshBv::Obb) return makeBvhModel<fcl::OBBd>(vertices, triangles);
      return makeBvhModel<fcl::OBBRSSd>(vertices, triangles);
    }
    case Obstacle::Type::Cloud:
      break;
  }
  throw std::invalid_argument(what + ": cloud obstacles have no direct FCL geometry");
}

std::shared_ptr<fcl::Convexd> makeSupportSet(const std::vector<Eigen::Vector3d>& points_map,
                                             fcl::Transform3d* T_map_convex) {
  // GJK/EPA (libccd) only evaluate the support function, which FCL 0.7's Convex computes by a
  // linear scan over the vertices when there are at most 32 (kMinVertCountForEdgeWalking): the
  // support of a point set equals the support of its convex hull, so the 16 corners of the body
  // at two poses need no hull facets. Skipping qhull makes a swept query ~10x cheaper. The
  // result is only valid for distance queries (no volume/inertia, no edge walking).
  if (points_map.size() < 4 || points_map.size() > 32) return makeConvex(points_map, T_map_convex);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points_map) centroid += p;
  centroid /= static_cast<double>(points_map.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  vertices->reserve(points_map.size());
  for (const auto& p : points_map) vertices->push_back(p - centroid);
  *T_map_convex = fcl::Transform3d::Identity();
  T_map_convex->translation() = centroid;
  return std::make_shared<fcl::Convexd>(vertices, 0, std::make_shared<std::vector<int>>());
}

std::shared_ptr<fcl::Convexd> makeConvex(const std::vector<Eigen::Vector3d>& points_map,
                                         fcl::Transform3d* T_map_convex) {
  if (points_map.size() < 4) return nullptr;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points_map) centroid += p;
  centroid /= static_cast<double>(points_map.size());
  std::vector<Eigen::Vector3d> local;
  local.reserve(points_map.size());
  for (const auto& p : points_map) local.push_back(p - centroid);
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  auto faces = std::make_shared<std::vector<int>>();
  const int num_faces = convexHull(local, vertices.get(), faces.get());
  if (num_faces == 0) return nullptr;
  *T_map_convex = fcl::Transform3d::Identity();
  T_map_convex->translation() = centroid;
  return std::make_shared<fcl::Convexd>(vertices, num_faces, faces);
}

namespace {

struct ConvexCacheEntry {
  std::vector<Eigen::Vector3d> points_map;
  std::weak_ptr<fcl::Convexd> convex;
  fcl::Transform3d T_map_convex;
};

struct ConvexCache {
  std::mutex mutex;
  std::unordered_multimap<std::size_t, ConvexCacheEntry> entries;
  std::size_t sweep_at = 4096;  ///< sweep the expired entries when this many are held
  std::size_t hits = 0, misses = 0;
};

ConvexCache& convexCache() {
  static ConvexCache cache;
  return cache;
}

std::size_t hashPoints(const std::vector<Eigen::Vector3d>& points) {
  // FNV-1a over the coordinates' bytes: exact vertex lists, as the map publishes them.
  std::size_t h = 1469598103934665603ull;
  for (const auto& p : points) {
    for (int k = 0; k < 3; ++k) {
      std::uint64_t bits = 0;
      const double v = p[k] == 0.0 ? 0.0 : p[k];  // -0.0 and 0.0 alike
      std::memcpy(&bits, &v, sizeof(bits));
      h = (h ^ static_cast<std::size_t>(bits)) * 1099511628211ull;
    }
  }
  return h;
}

bool samePoints(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) return false;
  }
  return true;
}

}  // namespace

std::shared_ptr<fcl::Convexd> makeConvexCached(const std::vector<Eigen::Vector3d>& points_map,
                                               fcl::Transform3d* T_map_convex) {
  ConvexCache& cache = convexCache();
  const std::size_t key = hashPoints(points_map);
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    auto range = cache.entries.equal_range(key);
    for (auto it = range.first; it != range.second; ++it) {
      if (!samePoints(it->second.points_map, points_map)) continue;
      if (auto convex = it->second.convex.lock()) {
        ++cache.hits;
        *T_map_convex = it->second.T_map_convex;
        return convex;
      }
      cache.entries.erase(it);  // expired: rebuilt below
      break;
    }
  }
  auto convex = makeConvex(points_map, T_map_convex);  // qhull, outside the lock
  if (!convex) return nullptr;
  std::lock_guard<std::mutex> lock(cache.mutex);
  ++cache.misses;
  if (cache.entries.size() >= cache.sweep_at) {
    for (auto it = cache.entries.begin(); it != cache.entries.end();) {
      it = it->second.convex.expired() ? cache.entries.erase(it) : std::next(it);
    }
    cache.sweep_at = std::max<std::size_t>(4096, 2 * cache.entries.size());
  }
  cache.entries.emplace(key, ConvexCacheEntry{points_map, convex, *T_map_convex});
  return convex;
}

}  // namespace detail

ConvexCacheStats convexCacheStats() {
  detail::ConvexCache& cache = detail::convexCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  ConvexCacheStats stats;
  stats.hits = cache.hits;
  stats.misses = cache.misses;
  stats.entries = cache.entries.size();
  return stats;
}

}  // namespace aquanav

// ------------------------------------------------------------------------------ qhull wrapper
// Kept at the end of the file: libqhull_r's headers define many macros.
extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace aquanav {
namespace detail {

int convexHull(const std::vector<Eigen::Vector3d>& points,
               std::vector<fcl::Vector3d>* hull_vertices, std::vector<int>* faces) {
  hull_vertices->clear();
  faces->clear();
  if (points.size() < 4) return 0;
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const auto& p : points) {
    coords.push_back(p.x());
    coords.push_back(p.y());
    coords.push_back(p.z());
  }
  // qhull reports precision problems of the first attempt on its error stream: keep them off
  // stderr (the retry handles them).
  static FILE* const quiet = std::fopen("/dev/null", "w");
  FILE* const err = quiet != nullptr ? quiet : stderr;
  int num_triangles = 0;
  // "Qt": triangulated output; "QJ" (joggle) as a retry for degenerate input: a flat point set
  // (a planar patch of the map) becomes a plate of ~1e-11 m thickness.
  for (const char* options : {"qhull Qt", "qhull QJ"}) {
    qhT qh_storage;
    qhT* qh = &qh_storage;
    qh_zero(qh, err);
    char flags[32];
    std::snprintf(flags, sizeof(flags), "%s", options);
    const int exit_code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(),
                                       False, flags, nullptr, err);
    if (exit_code == 0) {
      std::vector<int> remap(points.size(), -1);
      facetT* facet;
      vertexT* vertex;
      vertexT** vertexp;
      FORALLfacets {
        int ids[3];
        int k = 0;
        FOREACHvertex_(facet->vertices) {
          if (k < 3) ids[k] = qh_pointid(qh, vertex->point);
          ++k;
        }
        if (k != 3) continue;
        // Orient counter-clockwise seen from outside (facet->normal points outward).
        const Eigen::Vector3d a = points[ids[0]], b = points[ids[1]], c = points[ids[2]];
        const Eigen::Vector3d outward(facet->normal[0], facet->normal[1], facet->normal[2]);
        if ((b - a).cross(c - a).dot(outward) < 0.0) std::swap(ids[1], ids[2]);
        faces->push_back(3);
        for (int id : ids) {
          if (remap[id] < 0) {
            remap[id] = static_cast<int>(hull_vertices->size());
            hull_vertices->push_back(points[id]);
          }
          faces->push_back(remap[id]);
        }
        ++num_triangles;
      }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (exit_code == 0 && num_triangles >= 4) return num_triangles;
    hull_vertices->clear();
    faces->clear();
    num_triangles = 0;
  }
  return 0;
}

}  // namespace detail
}  // namespace aquanav
