/**
 * @file conversions.h
 * @brief Eigen <-> ROS message conversions shared by the nodelets (thin wrappers over tf2_eigen).
 */
#pragma once

#include <geometry_msgs/Pose.h>
#include <nav_msgs/Path.h>
#include <tf2_eigen/tf2_eigen.h>

#include <Eigen/Geometry>
#include <vector>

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

inline std::vector<Eigen::Isometry3d> toWaypoints(const nav_msgs::Path& path) {
  std::vector<Eigen::Isometry3d> waypoints;
  waypoints.reserve(path.poses.size());
  for (const auto& p : path.poses) waypoints.push_back(toIsometry(p.pose));
  return waypoints;
}

}  // namespace aquanav_ros
