/**
 * @file path_validator.cpp
 * @brief Independent path check: the body box sampled along each segment (lerp position, slerp
 * orientation, the motion docs/cli.md defines for paths), with a hull bound that settles the stretches
 * that provably keep the clearance without sampling them.
 *
 * Separate from CollisionWorld's swept-hull routine: own FCL objects, no broadphase manager, no
 * linearisation; the only shared code is the obstacle factory (fcl_geometry.h).
 *
 * Sampling bound. Along a segment the displacement of any body point between parameters s and
 * s' is at most |s - s'| * L with L = |p1 - p0| + theta * r, theta the rotation angle between the
 * waypoints [rad] and r the body's half-diagonal [m] (slerp rotates at constant rate). Distances
 * are 1-Lipschitz in that displacement, so a piece with L |s1 - s0| <= step is bounded by its two
 * end samples to within step / 2 (step = max_sample_displacement_m).
 *
 * Hull bound (Impl::pieceClear). Every body pose on a piece lies within theta^2 r / 8 of the
 * convex hull of the piece's two end bodies, so that hull's distance minus the bulge bounds the
 * piece's clearance from below. validate() samples every waypoint and then bisects each segment
 * until every piece is short (sampling bound), or proven to keep the smallest sample so far
 * minus step / 4 (and to stay below surface_z + step) by the hull bound or by its end samples'
 * Lipschitz bound (the latter settles pieces that overlap an obstacle, where the hull proves
 * nothing). A path that keeps its clearance along a wall costs one hull query per segment instead
 * of a sample per centimetre; samples concentrate where the clearance is smallest.
 */
#include "aquanav_core/collision/path_validator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "fcl_geometry.h"

namespace aquanav {

Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                  double s) {
  const Eigen::Quaterniond q0(T0.linear()), q1(T1.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q0.slerp(s, q1).normalized().toRotationMatrix();
  T.translation() = (1.0 - s) * T0.translation() + s * T1.translation();
  return T;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct ValidatorObstacle {
  std::string name;
  bool is_mesh = false;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d T_map_obstacle = fcl::Transform3d::Identity();
  Eigen::AlignedBox3d aabb_map;  ///< for a cheap lower bound on the distance
};

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), format, a, b, c);
  return buf;
}

/// Euclidean distance between two axis-aligned boxes (0 when they overlap) [m].
double aabbDistance(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  const Eigen::Vector3d gap =
      (a.min() - b.max()).cwiseMax(b.min() - a.max()).cwiseMax(Eigen::Vector3d::Zero());
  return gap.norm();
}

}  // namespace

struct PathValidator::Impl {
  PathValidatorConfig config;
  Eigen::Vector3d body_size_m;
  double body_half_diagonal_m = 0.0;
  std::shared_ptr<fcl::Boxd> body_box;
  std::vector<ValidatorObstacle> obstacles;
  bool has_floor = false;
  double floor_z = 0.0;
  double surface_z = 0.0;
  Eigen::AlignedBox3d bounds;

  /// One sample of the body at T: smallest obstacle distance and surface margin.
  struct Sample {
    double distance_m = kInf;
    int obstacle = -1;  ///< index into obstacles, -2 = floor, -1 = none
    double top_z = -kInf;
  };

  Sample evaluate(const Eigen::Isometry3d& T_map_body) const {
    Sample out;
    const Eigen::Matrix3d& R = T_map_body.linear();
    const Eigen::Vector3d h = 0.5 * body_size_m;
    // Highest / lowest corner z: |R row z| . h about the centre.
    const double z_extent = std::abs(R(2, 0)) * h.x() + std::abs(R(2, 1)) * h.y() +
                            std::abs(R(2, 2)) * h.z();
    const double z = T_map_body.translation().z();
    out.top_z = z + z_extent;
    if (has_floor) {
      out.distance_m = (z - z_extent) - floor_z;
      out.obstacle = -2;
    }
    // Body AABB: centre +- |R| h.
    const Eigen::Vector3d extent = R.cwiseAbs() * h;
    const Eigen::AlignedBox3d body_aabb(T_map_body.translation() - extent,
                                        T_map_body.translation() + extent);
    const fcl::Transform3d tf_body(T_map_body.matrix());
    const fcl::DistanceRequestd request = detail::makeSignedDistanceRequest();
    for (size_t i = 0; i < obstacles.size(); ++i) {
      const ValidatorObstacle& o = obstacles[i];
      if (aabbDistance(body_aabb, o.aabb_map) >= out.distance_m) continue;  // cannot be closer
      fcl::DistanceResultd result;
      double d = 0.0;
      try {
        fcl::distance(body_box.get(), tf_body, o.geometry.get(), o.T_map_obstacle, request, result);
        d = result.min_distance;
      } catch (const std::exception&) {
        // EPA failure on a degenerate contact: unsigned GJK distance, contact = -1 cm.
        fcl::DistanceRequestd unsigned_request = request;
        unsigned_request.enable_signed_distance = false;
        result = fcl::DistanceResultd();
        fcl::distance(body_box.get(), tf_body, o.geometry.get(), o.T_map_obstacle,
                      unsigned_request, result);
        d = result.min_distance > detail::kMeshContactThreshold_m ? result.min_distance
                                                                   : detail::kMeshContactDistance_m;
      }
      if (o.is_mesh && d <= detail::kMeshContactThreshold_m) {
        // BVH distance is unsigned: estimate the penetration from contacts.
        fcl::CollisionRequestd creq(64, true);
        fcl::CollisionResultd cres;
        fcl::collide(body_box.get(), tf_body, o.geometry.get(), o.T_map_obstacle, creq, cres);
        if (cres.isCollision()) {
          double depth = 0.0;
          for (size_t k = 0; k < cres.numContacts(); ++k) {
            depth = std::max(depth, cres.getContact(k).penetration_depth);
          }
          d = std::min(-depth, detail::kMeshContactDistance_m);
        } else {
          d = std::max(d, 0.0);
        }
      }
      if (d < out.distance_m) {
        out.distance_m = d;
        out.obstacle = static_cast<int>(i);
      }
    }
    return out;
  }

  /**
   * Proof that every body pose between T0 and T1 (lerp / slerp, rotation angle theta_rad) keeps
   * at least clearance_m from every obstacle and the floor, with no body corner above
   * top_limit_z. A body point p moves on x(s) = c(s) + R(s) p; x(s) minus the chord between its
   * end positions vanishes at s = 0, 1 and has second derivative of norm <= theta^2 |p|, so it
   * is at most theta^2 r / 8 (r the half-diagonal): every intermediate body lies within that
   * bulge of the convex hull of the two end bodies. The hull's distance (GJK on its 16 corners,
   * FCL's BVH distance for meshes) minus the bulge therefore bounds the clearance from below.
   * Only a separated hull proves anything (an overlapping one is left to the samples).
   */
  bool pieceClear(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1, double theta_rad,
                  double clearance_m, double top_limit_z) const {
    const double bulge_m = theta_rad * theta_rad * body_half_diagonal_m / 8.0;
    const double need_m = clearance_m + bulge_m;
    std::vector<Eigen::Vector3d> corners = detail::boxCorners(T0, body_size_m);
    const std::vector<Eigen::Vector3d> corners1 = detail::boxCorners(T1, body_size_m);
    corners.insert(corners.end(), corners1.begin(), corners1.end());
    Eigen::AlignedBox3d aabb;
    for (const auto& c : corners) aabb.extend(c);
    if (aabb.max().z() + bulge_m > top_limit_z) return false;
    if (has_floor && aabb.min().z() - bulge_m - floor_z < clearance_m) return false;
    fcl::Transform3d T_map_hull;
    std::shared_ptr<fcl::Convexd> hull;
    fcl::DistanceRequestd request;
    request.enable_nearest_points = false;
    request.enable_signed_distance = false;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    for (const ValidatorObstacle& o : obstacles) {
      // Cannot be closer (an overlap of the boxes proves nothing, even when need_m < 0).
      if (aabbDistance(aabb, o.aabb_map) >= std::max(need_m, 1e-9)) continue;
      if (!hull) {
        hull = detail::makeSupportSet(corners, &T_map_hull);
        if (!hull) return false;
      }
      fcl::DistanceResultd result;
      double d = 0.0;
      try {
        if (o.is_mesh) {
          // Prune BVH nodes at least need_m away (the result is left as it is when nothing is
          // nearer): a boolean "all triangles >= need_m" test.
          result.min_distance = std::max(need_m, 1e-3);
          fcl::distance(o.geometry.get(), o.T_map_obstacle, hull.get(), T_map_hull, request,
                        result);
        } else {
          fcl::distance(hull.get(), T_map_hull, o.geometry.get(), o.T_map_obstacle, request,
                        result);
        }
        d = result.min_distance;
      } catch (const std::exception&) {
        return false;
      }
      if (!(d > detail::kMeshContactThreshold_m) || d < need_m) return false;
    }
    return true;
  }

  std::string obstacleName(int index) const {
    if (index == -2) return "floor";
    if (index < 0 || index >= static_cast<int>(obstacles.size())) return "";
    return obstacles[index].name;
  }
};

PathValidator::PathValidator(const Scene& scene, const PathValidatorConfig& config,
                             const std::vector<ConvexPolytope>& extra_polytopes)
    : impl_(std::make_unique<Impl>()) {
  if (!(config.max_sample_displacement_m > 0.0) ||
      !std::isfinite(config.max_sample_displacement_m)) {
    throw std::invalid_argument("max_sample_displacement_m: must be positive and finite");
  }
  const Eigen::Vector3d& size = scene.vehicle_size_m;
  if (!size.allFinite() || (size.array() <= 0.0).any()) {
    throw std::invalid_argument("vehicle.size: must be positive and finite");
  }
  impl_->config = config;
  impl_->body_size_m = size;
  impl_->body_half_diagonal_m = 0.5 * size.norm();
  impl_->body_box = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
  impl_->surface_z = scene.surface_z;
  impl_->bounds = scene.bounds;
  if (scene.floor_z) {
    impl_->has_floor = true;
    impl_->floor_z = *scene.floor_z;
  }
  auto add = [this](ValidatorObstacle o) {
    fcl::CollisionObjectd object(o.geometry, o.T_map_obstacle);
    object.computeAABB();
    o.aabb_map = Eigen::AlignedBox3d(object.getAABB().min_, object.getAABB().max_);
    impl_->obstacles.push_back(std::move(o));
  };
  for (const Obstacle& obstacle : scene.obstacles) {
    if (obstacle.type == Obstacle::Type::Cloud) continue;  // passed in as extra polytopes
    ValidatorObstacle o;
    o.name = obstacle.name;
    o.is_mesh = obstacle.type == Obstacle::Type::Mesh;
    o.geometry = detail::makeObstacleGeometry(obstacle);
    o.T_map_obstacle = fcl::Transform3d(obstacle.T_map_obstacle.matrix());
    add(std::move(o));
  }
  for (size_t i = 0; i < extra_polytopes.size(); ++i) {
    const ConvexPolytope& p = extra_polytopes[i];
    ValidatorObstacle o;
    o.name = p.name.empty() ? "polytope " + std::to_string(i) : p.name;
    fcl::Transform3d T;
    auto convex = detail::makeConvexCached(p.vertices_map, &T);
    if (!convex) throw std::invalid_argument(o.name + ": degenerate polytope");
    o.geometry = convex;
    o.T_map_obstacle = T;
    add(std::move(o));
  }
}

PathValidator::~PathValidator() = default;

ValidationResult PathValidator::validate(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                         double required_clearance_m, double tolerance_m) const {
  ValidationResult res;
  res.valid = false;
  res.min_clearance_m = kInf;
  res.max_body_z = -kInf;
  const int n = static_cast<int>(waypoints_map.size());
  if (n < 2) {
    res.reason = "path has " + std::to_string(n) + " waypoint(s), needs at least 2";
    return res;
  }
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d& T = waypoints_map[i];
    if (!T.matrix().allFinite()) {
      res.reason = "waypoint " + std::to_string(i) + ": non-finite pose";
      return res;
    }
    const Eigen::Matrix3d R = T.linear();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
      res.reason = "waypoint " + std::to_string(i) + ": orientation is not a rotation";
      return res;
    }
  }
  if (!std::isfinite(required_clearance_m) || !std::isfinite(tolerance_m)) {
    res.reason = "required clearance / tolerance not finite";
    return res;
  }

  const Impl& im = *impl_;
  const double step = im.config.max_sample_displacement_m;
  double min_d = kInf;     // smallest sampled obstacle distance
  int worst_obstacle = -1;

  auto record = [&](const Impl::Sample& s, int segment, const Eigen::Isometry3d& T) {
    res.max_body_z = std::max(res.max_body_z, s.top_z);
    if (s.distance_m < min_d) {
      min_d = s.distance_m;
      worst_obstacle = s.obstacle;
      res.worst_segment = segment;
      res.worst_position_map = T.translation();
    }
  };

  // Samples at every waypoint, then per segment a branch and bound over pieces [s0, s1]: a
  // piece is settled when the hull bound (Impl::pieceClear) proves it keeps min_d - step / 4
  // (min_d: the smallest sample so far; it only decreases, so a settled piece stays settled)
  // and stays below surface_z + step, or when its end samples do (their clearance minus half
  // the piece's displacement bound, with the whole body deeper than that below the surface), or
  // when no body point moves more than `step` across it (its end samples then bound it to
  // within step / 2); otherwise it is sampled at its middle and split. So the true clearance is
  // at most step / 2 below the reported one, and the body rises at most step above the highest
  // sample unseen.
  struct Piece {
    double s0, s1;
    Eigen::Isometry3d T0, T1;
    double d0, d1;  ///< sampled clearances at the ends [m]
  };
  std::vector<Piece> stack;
  std::vector<double> waypoint_d(n);
  for (int i = 0; i < n; ++i) {
    const Impl::Sample sample = im.evaluate(waypoints_map[i]);
    record(sample, std::min(i, n - 2), waypoints_map[i]);
    waypoint_d[i] = sample.distance_m;
  }
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Isometry3d& T0 = waypoints_map[i];
    const Eigen::Isometry3d& T1 = waypoints_map[i + 1];
    const double angle =
        Eigen::Quaterniond(T0.linear()).angularDistance(Eigen::Quaterniond(T1.linear()));
    const double move_m = (T1.translation() - T0.translation()).norm();
    stack.clear();
    stack.push_back({0.0, 1.0, T0, T1, waypoint_d[i], waypoint_d[i + 1]});
    while (!stack.empty()) {
      const Piece piece = stack.back();
      stack.pop_back();
      const double length_m = (move_m + angle * im.body_half_diagonal_m) * (piece.s1 - piece.s0);
      if (length_m <= step) continue;
      // Lipschitz bound from the end samples (what settles pieces that overlap an obstacle, where
      // the hull bound proves nothing): no body point is more than length_m / 2 from its place
      // at the nearer end, so it also cannot reach the surface from ends that deep.
      const double deep_z = im.surface_z - 0.5 * length_m - im.body_half_diagonal_m;
      const bool ends_deep =
          piece.T0.translation().z() < deep_z && piece.T1.translation().z() < deep_z;
      if (ends_deep && std::min(piece.d0, piece.d1) - 0.5 * length_m >= min_d - 0.25 * step) {
        continue;
      }
      if (im.pieceClear(piece.T0, piece.T1, angle * (piece.s1 - piece.s0), min_d - 0.25 * step,
                        im.surface_z + step)) {
        continue;
      }
      const double sm = 0.5 * (piece.s0 + piece.s1);
      const Eigen::Isometry3d Tm = interpolatePose(T0, T1, sm);
      const Impl::Sample sample = im.evaluate(Tm);
      record(sample, i, Tm);
      stack.push_back({sm, piece.s1, Tm, piece.T1, sample.distance_m, piece.d1});
      stack.push_back({piece.s0, sm, piece.T0, Tm, piece.d0, sample.distance_m});
    }
  }

  res.min_clearance_m = min_d;
  res.worst_obstacle = im.obstacleName(worst_obstacle);

  // Reasons, in order: bounds, surface, clearance.
  if (!im.bounds.isEmpty()) {
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p = waypoints_map[i].translation();
      Eigen::AlignedBox3d grown = im.bounds;
      grown.min().array() -= 1e-9;
      grown.max().array() += 1e-9;
      if (!grown.contains(p)) {
        res.reason = "waypoint " + std::to_string(i) + " at " +
                     fmt("(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z()) + " is outside bounds";
        return res;
      }
    }
  }
  if (res.max_body_z > im.surface_z + 1e-9) {
    res.reason = "body rises above the surface: max body z " +
                 fmt("%.2f m > surface_z %.2f m", res.max_body_z, im.surface_z);
    return res;
  }
  if (min_d < required_clearance_m - tolerance_m) {
    res.reason = "clearance " + fmt("%.2f m < d_min %.2f m", min_d, required_clearance_m) +
                 " near obstacle '" + res.worst_obstacle + "' (segment " +
                 std::to_string(res.worst_segment) + ")";
    return res;
  }
  res.valid = true;
  return res;
}

}  // namespace aquanav
