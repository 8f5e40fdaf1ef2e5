/**
 * @file tf_pose.h
 * @brief The vehicle pose from tf (map -> base_link) as the nodelets need it: the latest one if
 * recent enough, or waited for in wall time.
 */
#pragma once

#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>

#include <Eigen/Geometry>

#include <string>

namespace aquanav_ros {

/// Latest transform target <- source, no waiting; false when absent, not finite or older than
/// max_age_s [s] (stale odometry).
inline bool recentPose(const tf2_ros::Buffer& buffer, const std::string& target,
                       const std::string& source, double max_age_s, Eigen::Isometry3d& T) {
  try {
    const auto tf = buffer.lookupTransform(target, source, ros::Time(0));
    if ((ros::Time::now() - tf.header.stamp).toSec() > max_age_s) return false;
    T = tf2::transformToEigen(tf);
    return T.matrix().allFinite();
  } catch (const tf2::TransformException&) {
    return false;
  }
}

/// Latest transform target <- source, waited for up to timeout_s of wall time (with simulated
/// time at a high rate a sim-time timeout would expire before the other nodes have started);
/// false with a one-line *error when none came.
inline bool waitForPose(const tf2_ros::Buffer& buffer, const std::string& target,
                        const std::string& source, double timeout_s, Eigen::Isometry3d& T,
                        std::string& error) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok()) {
    try {
      T = tf2::transformToEigen(buffer.lookupTransform(target, source, ros::Time(0)));
      return true;
    } catch (const tf2::TransformException& e) {
      error = "tf: no pose " + target + " -> " + source + ": " + e.what();
    }
    if (ros::WallTime::now() > deadline) return false;
    ros::WallDuration(0.05).sleep();
  }
  return false;
}

}  // namespace aquanav_ros
