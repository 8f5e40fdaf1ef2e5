/**
 * @file check_query.cpp
 * @brief Checks of a planning query against the collision world: start/goal in collision, out
 * of bounds, above the water surface (checkQuery), and clearance below d_min
 * (checkQueryClearance, a warning only).
 */
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "fcl_geometry.h"

namespace aquanav {

namespace {

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), format, a, b, c);
  return buf;
}

/// Candidate attitudes for a goal without orientation (free attitude): level, yaw every 30 deg.
std::vector<Eigen::Quaterniond> freeAttitudeCandidates() {
  std::vector<Eigen::Quaterniond> out;
  for (int k = 0; k < 12; ++k) {
    out.emplace_back(Eigen::AngleAxisd(k * M_PI / 6.0, Eigen::Vector3d::UnitZ()));
  }
  return out;
}

/// Poses to check for a query pose: its orientation, or the free-attitude candidates.
std::vector<Eigen::Isometry3d> queryPoses(const QueryPose& pose) {
  std::vector<Eigen::Isometry3d> out;
  const std::vector<Eigen::Quaterniond> attitudes =
      pose.orientation_map ? std::vector<Eigen::Quaterniond>{*pose.orientation_map}
                           : freeAttitudeCandidates();
  for (const auto& q : attitudes) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = pose.position_map;
    out.push_back(T);
  }
  return out;
}

/// Best (largest-distance) pose among the candidates: with a free attitude the planner may pick
/// any of them.
DistanceResult bestDistance(const std::vector<Eigen::Isometry3d>& poses,
                            const CollisionWorld& world, Eigen::Isometry3d* best_pose) {
  DistanceResult best;
  best.distance_m = -std::numeric_limits<double>::infinity();
  for (const auto& T : poses) {
    DistanceResult r = world.bodyDistance(T);
    if (r.distance_m > best.distance_m) {
      best = r;
      *best_pose = T;
    }
  }
  return best;
}

std::string checkPose(const char* field, const QueryPose& pose, const Scene& scene,
                      const CollisionWorld& world) {
  const std::string f = field;
  const Eigen::Vector3d& p = pose.position_map;
  if (!p.allFinite()) return f + ": position is not finite";
  if (pose.orientation_map && !pose.orientation_map->coeffs().allFinite()) {
    return f + ": orientation is not finite";
  }
  if (!scene.bounds.isEmpty() && !scene.bounds.contains(p)) {
    return f + ": position " + fmt("(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z()) +
           " is outside bounds";
  }
  const std::vector<Eigen::Isometry3d> poses = queryPoses(pose);
  // Surface: the highest body corner must stay at or below surface_z (best candidate attitude).
  double best_top_z = std::numeric_limits<double>::infinity();
  for (const auto& T : poses) {
    double top = -std::numeric_limits<double>::infinity();
    for (const auto& c : detail::boxCorners(T, world.bodySize())) top = std::max(top, c.z());
    best_top_z = std::min(best_top_z, top);
  }
  if (best_top_z > scene.surface_z + 1e-9) {
    return f + ": body above the water surface " +
           fmt("(top corner z %.2f m > surface_z %.2f m)", best_top_z, scene.surface_z);
  }
  Eigen::Isometry3d best_pose;
  const DistanceResult r = bestDistance(poses, world, &best_pose);
  if (r.obstacle_index >= 0 && r.distance_m < 0.0) {
    return f + ": body in collision with obstacle '" + world.obstacleName(r.obstacle_index) +
           "' " + fmt("(distance %.2f m)", r.distance_m) +
           (pose.orientation_map ? "" : " at every level attitude tried");
  }
  return "";
}

}  // namespace

std::string checkQuery(const Scene& scene, const CollisionWorld& world) {
  std::string msg = checkPose("start", scene.start, scene, world);
  if (!msg.empty()) return msg;
  return checkPose("goal", scene.goal, scene, world);
}

std::string checkQueryClearance(const Scene& scene, const CollisionWorld& world, double d_min) {
  std::string out;
  const std::pair<const char*, const QueryPose*> fields[] = {{"start", &scene.start},
                                                            {"goal", &scene.goal}};
  for (const auto& [field, pose] : fields) {
    if (!pose->position_map.allFinite()) continue;
    Eigen::Isometry3d best_pose;
    const DistanceResult r = bestDistance(queryPoses(*pose), world, &best_pose);
    if (r.obstacle_index < 0 || r.distance_m >= d_min) continue;
    if (!out.empty()) out += "; ";
    out += std::string(field) + ": clearance " + fmt("%.2f m", r.distance_m) + " to '" +
           world.obstacleName(r.obstacle_index) + "' is below d_min " + fmt("%.2f m", d_min);
  }
  return out;
}

}  // namespace aquanav
