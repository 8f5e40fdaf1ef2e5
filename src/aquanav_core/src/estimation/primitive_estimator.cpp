#include "aquanav_core/estimation/primitive_estimator.h"

#include <mrpt/math/CMatrixFixed.h>
#include <mrpt/math/wrap2pi.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace aquanav {

namespace {
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Eigen isometry -> MRPT pose (x, y, z, yaw, pitch, roll).
mrpt::poses::CPose3D toMrpt(const Eigen::Isometry3d& T) {
  mrpt::math::CMatrixDouble44 M;
  M.asEigen() = T.matrix();
  return mrpt::poses::CPose3D(M);
}

Eigen::Isometry3d toEigen(const mrpt::poses::CPose3D& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = pose.getHomogeneousMatrixVal<mrpt::math::CMatrixDouble44>().asEigen();
  return T;
}

Vector6d meanVector(const mrpt::poses::CPose3D& p) {
  Vector6d m;
  m << p.x(), p.y(), p.z(), p.yaw(), p.pitch(), p.roll();
  return m;
}
}  // namespace

struct PrimitiveEstimator::Impl {
  PrimitiveEstimatorConfig config;
  mrpt::poses::CPose3DPDFGaussian pdf;
  bool initialized = false;
  double stamp_s = 0.0;
  Eigen::Vector3d velocity_odom = Eigen::Vector3d::Zero();

  /// Kalman update of selected components of (x, y, z, yaw, pitch, roll); angles wrapped.
  void update(const std::vector<int>& indices, const Eigen::VectorXd& measured,
              const Eigen::VectorXd& variances) {
    const int n = static_cast<int>(indices.size());
    Vector6d mean = meanVector(pdf.mean);
    const Matrix6d P = pdf.cov.asEigen();
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, 6);
    Eigen::VectorXd innovation(n);
    for (int i = 0; i < n; ++i) {
      H(i, indices[i]) = 1.0;
      innovation[i] = measured[i] - mean[indices[i]];
      if (indices[i] >= 3) innovation[i] = mrpt::math::wrapToPi(innovation[i]);
    }
    const Eigen::MatrixXd S = H * P * H.transpose() + Eigen::MatrixXd(variances.asDiagonal());
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    mean += K * innovation;
    const Matrix6d P_new = (Matrix6d::Identity() - K * H) * P;
    pdf.mean = mrpt::poses::CPose3D(mean[0], mean[1], mean[2], mean[3], mean[4], mean[5]);
    pdf.cov.asEigen() = 0.5 * (P_new + P_new.transpose());
  }
};

PrimitiveEstimator::PrimitiveEstimator(const PrimitiveEstimatorConfig& config)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
}

PrimitiveEstimator::~PrimitiveEstimator() = default;

void PrimitiveEstimator::reset(const Eigen::Isometry3d& T_odom_body, double stamp_s,
                               double position_std_m, double attitude_std_rad) {
  impl_->pdf.mean = toMrpt(T_odom_body);
  Matrix6d P = Matrix6d::Zero();
  P.diagonal() << Eigen::Vector3d::Constant(position_std_m * position_std_m),
      Eigen::Vector3d::Constant(attitude_std_rad * attitude_std_rad);
  impl_->pdf.cov.asEigen() = P;
  impl_->stamp_s = stamp_s;
  impl_->velocity_odom.setZero();
  impl_->initialized = true;
}

bool PrimitiveEstimator::initialized() const { return impl_->initialized; }

void PrimitiveEstimator::predict(double stamp_s, double forward_speed_mps, double heave_mps,
                                 const Eigen::Vector3d& angular_velocity_body) {
  if (!impl_->initialized || !(stamp_s > impl_->stamp_s)) return;
  const auto& c = impl_->config;
  double remaining_s = stamp_s - impl_->stamp_s;
  while (remaining_s > 1e-12) {
    const double dt = std::min(remaining_s, c.max_step_s);
    remaining_s -= dt;
    // Motion increment in the body frame: forward speed along x; the heave (map z) is expressed
    // in the body frame through the current attitude.
    const Eigen::Matrix3d R = toEigen(impl_->pdf.mean).rotation();
    const Eigen::Vector3d d_body =
        Eigen::Vector3d(forward_speed_mps * dt, 0.0, 0.0) +
        R.transpose() * Eigen::Vector3d(0.0, 0.0, heave_mps * dt);
    const Eigen::Vector3d dtheta = angular_velocity_body * dt;
    Eigen::Isometry3d T_inc = Eigen::Isometry3d::Identity();
    T_inc.translation() = d_body;
    if (dtheta.norm() > 1e-12) {
      T_inc.linear() = Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix();
    }
    mrpt::poses::CPose3DPDFGaussian increment(toMrpt(T_inc));
    Matrix6d Q = Matrix6d::Zero();
    const double speed_var = c.speed_noise_std_mps * c.speed_noise_std_mps * dt * dt;
    const double drift_var = c.drift_noise_std_mps * c.drift_noise_std_mps * dt * dt;
    const double att_var = c.attitude_noise_std_radps * c.attitude_noise_std_radps * dt;
    Q.diagonal() << speed_var, drift_var, drift_var, att_var, att_var, att_var;
    increment.cov.asEigen() = Q;
    // Pose composition with first-order covariance propagation (MRPT: pdf = pdf (+) increment).
    impl_->pdf += increment;
    impl_->velocity_odom = R * d_body / dt;
  }
  impl_->stamp_s = stamp_s;
}

void PrimitiveEstimator::updateAttitude(const Eigen::Quaterniond& q_odom_body) {
  if (!impl_->initialized) return;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q_odom_body.normalized().toRotationMatrix();
  const mrpt::poses::CPose3D att = toMrpt(T);
  const auto& c = impl_->config;
  Eigen::VectorXd z(3), r(3);
  z << att.yaw(), att.pitch(), att.roll();
  r << c.imu_yaw_std_rad * c.imu_yaw_std_rad, c.imu_roll_pitch_std_rad * c.imu_roll_pitch_std_rad,
      c.imu_roll_pitch_std_rad * c.imu_roll_pitch_std_rad;
  impl_->update({3, 4, 5}, z, r);
}

void PrimitiveEstimator::updateDepth(double z_m) {
  if (!impl_->initialized || !std::isfinite(z_m)) return;
  Eigen::VectorXd z(1), r(1);
  z << z_m;
  r << impl_->config.depth_std_m * impl_->config.depth_std_m;
  impl_->update({2}, z, r);
}

PoseEstimate PrimitiveEstimator::estimate() const {
  PoseEstimate e;
  e.T_odom_body = toEigen(impl_->pdf.mean);
  e.covariance_xyz_ypr = impl_->pdf.cov.asEigen();
  e.velocity_odom = impl_->velocity_odom;
  e.stamp_s = impl_->stamp_s;
  return e;
}

}  // namespace aquanav
