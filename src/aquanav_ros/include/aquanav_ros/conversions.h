/**
 * @file conversions.h
 * @brief Eigen <-> ROS message conversions shared by the nodelets (thin wrappers over tf2_eigen).
 */
#pragma once

#include <aquanav_msgs/ConvexHullMap.h>
#include <aquanav_msgs/PlanStatus.h>
#include <geometry_msgs/Pose.h>
#include <ros/time.h>
#include <nav_msgs/Path.h>
#include <tf2_eigen/tf2_eigen.h>

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/mapping/free_space_map.h"
#include "aquanav_core/planning/planner.h"

namespace aquanav_ros {

inline Eigen::Isometry3d toIsometry(const geometry_msgs::Pose& pose) {
  Eigen::Isometry3d T;
  tf2::fromMsg(pose, T);
  // Normalise: a quaternion typed by hand in RViz/rostopic may not be unit length.
  Eigen::Quaterniond q(T.linear());
  T.linear() = q.normalized().toRotationMatrix();
  return T;
}

inline geometry_msgs::Pose toPose(const Eigen::Isometry3d& T) { return tf2::toMsg(T); }

/// A path message of the waypoints in frame_id, stamped `stamp` (never the zero time: a zero
/// stamp means "no path" to the controller).
inline nav_msgs::Path toPath(const std::vector<Eigen::Isometry3d>& waypoints_map,
                             const std::string& frame_id, ros::Time stamp) {
  nav_msgs::Path path;
  path.header.stamp = stamp.isZero() ? ros::Time(0, 1) : stamp;
  path.header.frame_id = frame_id;
  for (const auto& T : waypoints_map) {
    geometry_msgs::PoseStamped p;
    p.header = path.header;
    p.pose = toPose(T);
    path.poses.push_back(p);
  }
  return path;
}

/// The polytopes of a map snapshot message, map frame.
inline std::vector<aquanav::ConvexPolytope> toPolytopes(const aquanav_msgs::ConvexHullMap& msg) {
  std::vector<aquanav::ConvexPolytope> polytopes(msg.polytopes.size());
  for (std::size_t i = 0; i < polytopes.size(); ++i) {
    polytopes[i].name = msg.polytopes[i].name;
    for (const auto& v : msg.polytopes[i].vertices) polytopes[i].vertices_map.emplace_back(v.x, v.y, v.z);
  }
  return polytopes;
}

/// The observed-free water of a map snapshot message. A field that does not decode gives an
/// empty table (nothing counts as observed: the vehicle commits to nothing new) and the cause in
/// *error.
inline std::shared_ptr<const aquanav::FreeSpaceSnapshot> toFreeSpace(
    const aquanav_msgs::ConvexHullMap& msg, double surface_z, double floor_z, std::string* error) {
  const std::string bytes(msg.free_space.begin(), msg.free_space.end());
  try {
    return aquanav::FreeSpaceSnapshot::fromBinary(bytes, msg.free_space_resolution_m, surface_z,
                                                  floor_z);
  } catch (const std::exception& e) {
    *error = e.what();
    return aquanav::FreeSpaceSnapshot::fromBinary("", 0.2, surface_z, floor_z);
  }
}

/// A goal attitude message: empty when it is not a rotation (all zeros: none given).
inline std::optional<Eigen::Quaterniond> toOrientation(const geometry_msgs::Quaternion& msg) {
  Eigen::Quaterniond q;
  tf2::fromMsg(msg, q);
  if (!(q.norm() > 1e-6)) return std::nullopt;
  return q.normalized();
}

/// The PlanStatus message of a plan (the fields of scripts/plan's JSON line).
inline aquanav_msgs::PlanStatus toStatus(const aquanav::PlanResult& result, const std::string& planner,
                                         double d_min_m, const std::string& frame_id,
                                         ros::Time stamp) {
  aquanav_msgs::PlanStatus s;
  s.header.stamp = stamp;
  s.header.frame_id = frame_id;
  s.success = result.success;
  s.reason = result.reason;
  s.planner = planner;
  s.time_ms = result.time_ms;
  s.min_clearance_m = result.min_clearance_m;
  s.d_min_m = d_min_m;
  s.waypoints = static_cast<int>(result.waypoints_map.size());
  s.corrections = result.corrections;
  s.path_length_m = result.path_length_m;
  return s;
}

inline std::vector<Eigen::Isometry3d> toWaypoints(const nav_msgs::Path& path) {
  std::vector<Eigen::Isometry3d> waypoints;
  waypoints.reserve(path.poses.size());
  for (const auto& p : path.poses) waypoints.push_back(toIsometry(p.pose));
  return waypoints;
}

}  // namespace aquanav_ros
