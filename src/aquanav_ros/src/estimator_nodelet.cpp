/**
 * @file estimator_nodelet.cpp
 * @brief EstimatorNodelet: the paper's primitive estimator (section III-D) - dead reckoning from the
 * IMU attitude (`imu`), the depth sensor (`depth`, std_msgs/Float64 map z [m]) and the forward
 * speed expected from the commanded gait (`command`). Publishes nav_msgs/Odometry
 * `estimator/odom` (frame odom, child base_link, pose covariance from MRPT's
 * CPose3DPDFGaussian via mrpt::ros1bridge) and tf odom -> base_link.
 * The initial pose is the scene's start (odom coincides with map there); it is loaded in the first
 * timer callback, not in onInit.
 */
#include <aquanav_msgs/Command.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/ros1bridge/pose.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float64.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include "aquanav_core/estimation/primitive_estimator.h"
#include "aquanav_core/scene/scene.h"
#include "aquanav_ros/conversions.h"
#include "aquanav_ros/guarded_nodelet.h"
#include "aquanav_ros/params.h"

namespace aquanav_ros {

class EstimatorNodelet : public GuardedNodelet {
 public:
  /// Callbacks first (ros::Timer::stop and Subscriber::shutdown wait for one in progress): they
  /// are declared before mutex_ and the estimator, so by member order a callback still running could use
  /// them destroyed (boost::lock_error at the manager's exit).
  ~EstimatorNodelet() override {
    timer_.stop();
    imu_sub_.shutdown();
    depth_sub_.shutdown();
    command_sub_.shutdown();
  }

 private:
  void init() override {
    nh_ = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    params_ = loadEstimatorNodeParams(pnh_);
    estimator_ = std::make_unique<aquanav::PrimitiveEstimator>(loadEstimatorConfig(pnh_));
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("estimator/odom", 10);
    tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    timer_ = nh_.createTimer(ros::Duration(1.0 / params_.rate_hz), &EstimatorNodelet::onTimer, this);
    // Subscribers last.
    imu_sub_ = nh_.subscribe("imu", 10, &EstimatorNodelet::onImu, this);
    depth_sub_ = nh_.subscribe("depth", 10, &EstimatorNodelet::onDepth, this);
    command_sub_ = nh_.subscribe("command", 10, &EstimatorNodelet::onCommand, this);
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    Eigen::Quaterniond q;
    tf2::fromMsg(msg->orientation, q);
    if (q.norm() > 1e-6) imu_orientation_ = q.normalized();
    tf2::fromMsg(msg->angular_velocity, imu_rate_body_);
  }

  void onDepth(const std_msgs::Float64::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (std::isfinite(msg->data)) depth_z_m_ = msg->data;
  }

  void onCommand(const aquanav_msgs::Command::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    commanded_speed_mps_ = msg->hold ? 0.0 : std::max(0.0, msg->forward_speed_mps);
    commanded_heave_mps_ = msg->hold ? 0.0 : msg->heave_mps;
  }

  bool initialize(double stamp_s) {
    try {
      if (params_.scene_file.empty()) throw aquanav::SceneError("scene_file: parameter not set");
      const aquanav::Scene scene = aquanav::loadScene(params_.scene_file);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = scene.start.position_map;
      if (scene.start.orientation_map) T.linear() = scene.start.orientation_map->toRotationMatrix();
      estimator_->reset(T, stamp_s);
      return true;
    } catch (const std::exception& e) {
      NODELET_ERROR("scene: %s", e.what());
      return false;
    }
  }

  void onTimer(const ros::TimerEvent& event) {
    const ros::Time now = event.current_real;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!estimator_->initialized()) {
      if (failed_) return;
      failed_ = !initialize(now.toSec());
      last_s_ = now.toSec();
      return;
    }
    // Expected speed: the commanded gait speed through the gait's first-order response.
    const double dt = now.toSec() - last_s_;
    if (dt <= 0.0) return;
    last_s_ = now.toSec();
    const double a = params_.speed_time_constant_s > 0 ? std::exp(-dt / params_.speed_time_constant_s) : 0.0;
    expected_speed_mps_ = commanded_speed_mps_ + (expected_speed_mps_ - commanded_speed_mps_) * a;
    estimator_->predict(now.toSec(), expected_speed_mps_, commanded_heave_mps_, imu_rate_body_);
    if (imu_orientation_) estimator_->updateAttitude(*imu_orientation_);
    if (depth_z_m_) estimator_->updateDepth(*depth_z_m_);
    const aquanav::PoseEstimate e = estimator_->estimate();

    // Eigen -> MRPT PDF -> ROS PoseWithCovariance (ros1bridge reorders yaw/pitch/roll).
    mrpt::poses::CPose3DPDFGaussian pdf;
    mrpt::math::CMatrixDouble44 M;
    M.asEigen() = e.T_odom_body.matrix();
    pdf.mean = mrpt::poses::CPose3D(M);
    pdf.cov.asEigen() = e.covariance_xyz_ypr;

    nav_msgs::Odometry odom;
    odom.header.stamp = now;
    odom.header.frame_id = params_.frames.odom_frame;
    odom.child_frame_id = params_.frames.base_frame;
    odom.pose = mrpt::ros1bridge::toROS_Pose(pdf);
    tf2::toMsg(Eigen::Vector3d(e.T_odom_body.rotation().transpose() * e.velocity_odom),
               odom.twist.twist.linear);
    tf2::toMsg(imu_rate_body_, odom.twist.twist.angular);
    odom_pub_.publish(odom);
    if (params_.publish_tf) {
      geometry_msgs::TransformStamped t = tf2::eigenToTransform(e.T_odom_body);
      t.header.stamp = now;
      t.header.frame_id = params_.frames.odom_frame;
      t.child_frame_id = params_.frames.base_frame;
      tf_broadcaster_->sendTransform(t);
    }
  }

  ros::NodeHandle nh_, pnh_;
  EstimatorNodeParams params_;
  ros::Publisher odom_pub_;
  ros::Subscriber imu_sub_, depth_sub_, command_sub_;
  ros::Timer timer_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;

  /// Guards the estimator and the latest measurements.
  std::mutex mutex_;
  std::unique_ptr<aquanav::PrimitiveEstimator> estimator_;
  std::optional<Eigen::Quaterniond> imu_orientation_;
  Eigen::Vector3d imu_rate_body_ = Eigen::Vector3d::Zero();
  std::optional<double> depth_z_m_;
  double commanded_speed_mps_ = 0.0;
  double commanded_heave_mps_ = 0.0;
  double expected_speed_mps_ = 0.0;
  double last_s_ = 0.0;
  bool failed_ = false;
};

}  // namespace aquanav_ros

PLUGINLIB_EXPORT_CLASS(aquanav_ros::EstimatorNodelet, nodelet::Nodelet)
