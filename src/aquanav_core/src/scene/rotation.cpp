/**
 * @file rotation.cpp
 * @brief Roll-pitch-yaw conversions of the scene format (docs/scene-format.md:
 * R = Rz(yaw) Ry(pitch) Rx(roll), angles about the fixed map axes x, y, z).
 */
#include <cmath>

#include "aquanav_core/scene/scene.h"

namespace aquanav {

Eigen::Matrix3d rotationFromRpy(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r):  R(2,0) = -sin p,  R(2,1) = cos p sin r,  R(2,2) = cos p cos r,
  //                         R(0,0) = cos y cos p,  R(1,0) = sin y cos p.
  // pitch in [-pi/2, pi/2], roll and yaw in (-pi, pi].
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cos_pitch);
  constexpr double kGimbalLockCos = 1e-9;
  if (cos_pitch < kGimbalLockCos) {
    // Gimbal lock (pitch = +-90 deg): only yaw -+ roll is observable; choose roll = 0. Then
    // R(0,1) = -sin(yaw) and R(1,1) = cos(yaw) for both signs of the pitch.
    return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

}  // namespace aquanav
