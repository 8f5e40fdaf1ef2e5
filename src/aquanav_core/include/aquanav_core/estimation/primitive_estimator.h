/**
 * @file primitive_estimator.h
 * @brief The paper's primitive state estimator (Xanthidis et al., ICRA 2020, section III-D):
 * dead reckoning from the depth sensor, the IMU attitude and the forward speed expected from the
 * commanded gait. The pose and its 6x6 covariance are propagated by composition with a noisy
 * motion increment (MRPT mrpt::poses::CPose3DPDFGaussian, behind a pimpl); IMU attitude and depth
 * enter as measurement updates.
 *
 * Covariance order is MRPT's: (x, y, z, yaw, pitch, roll) [m^2, rad^2] (mrpt::ros1bridge reorders
 * to ROS's (x, y, z, roll, pitch, yaw)). Frame: the odom frame of REP-105 (its z is the map z: the
 * depth sensor measures absolute depth).
 * Header depends on Eigen and std only. Not thread-safe.
 */
#pragma once

#include <Eigen/Geometry>

#include <memory>

namespace aquanav {

struct PrimitiveEstimatorConfig {
  /// Standard deviation of the forward speed actually achieved vs. expected [m/s].
  double speed_noise_std_mps = 0.05;
  /// Standard deviation of the sideways/vertical drift (currents, unmodelled) [m/s].
  double drift_noise_std_mps = 0.03;
  /// Standard deviation of the attitude increment per second [rad/sqrt(s)].
  double attitude_noise_std_radps = 0.02;
  /// Standard deviation of the IMU attitude (roll, pitch) [rad].
  double imu_roll_pitch_std_rad = 0.01;
  /// Standard deviation of the IMU yaw (magnetometer-aided) [rad].
  double imu_yaw_std_rad = 0.03;
  /// Standard deviation of the depth measurement [m].
  double depth_std_m = 0.02;
  /// Largest prediction step; longer gaps are split [s].
  double max_step_s = 0.1;
};

/// Estimate: mean pose and covariance.
struct PoseEstimate {
  Eigen::Isometry3d T_odom_body = Eigen::Isometry3d::Identity();
  /// 6x6 covariance, MRPT order (x, y, z, yaw, pitch, roll).
  Eigen::Matrix<double, 6, 6> covariance_xyz_ypr = Eigen::Matrix<double, 6, 6>::Zero();
  /// Estimated linear velocity, odom frame [m/s].
  Eigen::Vector3d velocity_odom = Eigen::Vector3d::Zero();
  /// Time of the estimate [s].
  double stamp_s = 0.0;
};

class PrimitiveEstimator {
 public:
  explicit PrimitiveEstimator(const PrimitiveEstimatorConfig& config = {});
  ~PrimitiveEstimator();
  PrimitiveEstimator(const PrimitiveEstimator&) = delete;
  PrimitiveEstimator& operator=(const PrimitiveEstimator&) = delete;

  /// Starts from a known pose with the given position/attitude standard deviations.
  void reset(const Eigen::Isometry3d& T_odom_body, double stamp_s, double position_std_m = 0.01,
             double attitude_std_rad = 0.01);
  bool initialized() const;

  /**
   * @brief Dead-reckoning prediction to stamp_s [s] with the expected forward speed (body x) and
   * vertical speed (map z) [m/s], rotating by the body angular velocity [rad/s]. Covariance grows by
   * composition with the increment's process noise. A stamp not after the last one is a no-op.
   */
  void predict(double stamp_s, double forward_speed_mps, double heave_mps,
               const Eigen::Vector3d& angular_velocity_body = Eigen::Vector3d::Zero());
  /// IMU attitude update (Kalman update on yaw, pitch, roll).
  void updateAttitude(const Eigen::Quaterniond& q_odom_body);
  /// Depth update (Kalman update on z): z_m is the measured map/odom z of the body origin [m].
  void updateDepth(double z_m);

  PoseEstimate estimate() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aquanav
