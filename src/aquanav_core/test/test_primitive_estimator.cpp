// Tests of the primitive dead-reckoning estimator (paper section III-D).
#include <gtest/gtest.h>

#include <cmath>

#include "aquanav_core/estimation/primitive_estimator.h"

#include "test_builders.h"

namespace aquanav {
namespace {

using test::at;

TEST(PrimitiveEstimator, DeadReckonsAlongHeadingAndCovarianceGrows) {
  PrimitiveEstimator estimator;
  estimator.reset(at(1, 2, -2, M_PI / 2), 0.0);
  const double var0 = estimator.estimate().covariance_xyz_ypr.trace();
  for (int i = 1; i <= 100; ++i) estimator.predict(0.1 * i, 0.4, 0.0);
  const PoseEstimate e = estimator.estimate();
  // 10 s at 0.4 m/s facing +y.
  EXPECT_NEAR(e.T_odom_body.translation().x(), 1.0, 1e-6);
  EXPECT_NEAR(e.T_odom_body.translation().y(), 6.0, 1e-6);
  EXPECT_NEAR(e.T_odom_body.translation().z(), -2.0, 1e-6);
  EXPECT_NEAR(e.velocity_odom.y(), 0.4, 1e-6);
  EXPECT_GT(e.covariance_xyz_ypr.trace(), var0);
  // The yaw uncertainty turns into cross-track (x) position uncertainty: larger than along-track.
  EXPECT_GT(e.covariance_xyz_ypr(0, 0), e.covariance_xyz_ypr(1, 1));
  EXPECT_TRUE(e.covariance_xyz_ypr.isApprox(e.covariance_xyz_ypr.transpose(), 1e-9));
}

TEST(PrimitiveEstimator, DepthUpdateCorrectsZAndShrinksVariance) {
  PrimitiveEstimator estimator;
  estimator.reset(at(0, 0, -2), 0.0, 0.5, 0.01);
  const double var_before = estimator.estimate().covariance_xyz_ypr(2, 2);
  estimator.updateDepth(-3.0);
  const PoseEstimate e = estimator.estimate();
  EXPECT_NEAR(e.T_odom_body.translation().z(), -3.0, 0.01);  // depth sensor far more precise
  EXPECT_LT(e.covariance_xyz_ypr(2, 2), 0.01 * var_before);
  EXPECT_NEAR(e.T_odom_body.translation().x(), 0.0, 1e-9);
}

TEST(PrimitiveEstimator, AttitudeUpdateFollowsImu) {
  PrimitiveEstimatorConfig config;
  PrimitiveEstimator estimator(config);
  estimator.reset(at(0, 0, -2, 0.0), 0.0, 0.01, 0.3);
  const Eigen::Quaterniond q_imu(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  estimator.updateAttitude(q_imu);
  const Eigen::Quaterniond q_est(estimator.estimate().T_odom_body.rotation());
  EXPECT_LT(q_est.angularDistance(q_imu), 0.01);
  // Now swimming forward follows the IMU heading.
  estimator.predict(5.0, 0.4, 0.0);
  const Eigen::Vector3d p = estimator.estimate().T_odom_body.translation();
  EXPECT_NEAR(std::atan2(p.y(), p.x()), 0.5, 0.02);
}

TEST(PrimitiveEstimator, IgnoresOldStampsAndUninitialisedUse) {
  PrimitiveEstimator estimator;
  EXPECT_FALSE(estimator.initialized());
  estimator.predict(1.0, 0.4, 0.0);  // no-op, no crash
  estimator.updateDepth(-1.0);
  estimator.reset(at(0, 0, -2), 5.0);
  estimator.predict(4.0, 0.4, 0.0);  // older stamp: no-op
  EXPECT_NEAR(estimator.estimate().T_odom_body.translation().x(), 0.0, 1e-12);
  estimator.predict(6.0, 0.0, -0.1);  // heave only
  EXPECT_NEAR(estimator.estimate().T_odom_body.translation().z(), -2.1, 1e-6);
}

}  // namespace
}  // namespace aquanav
