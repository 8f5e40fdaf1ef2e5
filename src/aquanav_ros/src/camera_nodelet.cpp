/**
 * @file camera_nodelet.cpp
 * @brief CameraNodelet: the simulated front camera of the Aqua2 (aquanav::CameraModel, paper
 * section IV-B): ray-casts the ground-truth scene (static obstacles, floor, meshes and the movers
 * at the current simulated time) from the camera pose and publishes the hits as
 * sensor_msgs/PointCloud2 `camera/points` in the camera frame at a fixed rate, like SVIn's
 * feature cloud (features_only) or a dense stereo cloud.
 *
 * Also publishes `camera/no_return` (PointCloud2, same header): the end points, at range_max_m,
 * of the rays that returned nothing - free-space evidence the map nodelet uses to clear voxels
 * an obstacle (a mover) has left. Empty in features_only mode (a feature tracker has none).
 *
 * Pose: tf map -> base_link (latest), stamp of the cloud = stamp of that transform. The cloud is
 * expressed in the tf frame `camera_frame` (whatever base_link -> camera_frame says): the model's
 * optical frame (tilted tilt_down_deg) is mapped into it, so the cloud is consistent with tf even
 * if the static transform carries no tilt.
 *
 * Parameters (private): scene_file (required), rate_hz (5), camera_frame ("camera"), frames, and
 * the CameraModelConfig fields by name: hfov_deg, vfov_deg, cols, rows, tilt_down_deg,
 * range_max_m, range_min_m, range_noise_sigma_m, dropout_probability, features_only,
 * feature_edge_jump_m, feature_texture_fraction, feature_texture_cell_m, seed.
 * The scene is loaded on the first tick, not in onInit.
 */
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <chrono>
#include <memory>
#include <mutex>

#include "aquanav_core/scene/scene.h"
#include "aquanav_core/sim/camera_model.h"
#include "aquanav_ros/guarded_nodelet.h"
#include "aquanav_ros/params.h"

namespace aquanav_ros {


namespace {

/// x, y, z float32 cloud of the points (transformed by T_out_in) [m].
sensor_msgs::PointCloud2Ptr toCloud(const std::vector<Eigen::Vector3d>& points_in,
                                    const Eigen::Isometry3d& T_out_in,
                                    const std_msgs::Header& header) {
  sensor_msgs::PointCloud2Ptr cloud(new sensor_msgs::PointCloud2);
  cloud->header = header;
  sensor_msgs::PointCloud2Modifier modifier(*cloud);
  modifier.setPointCloud2FieldsByString(1, "xyz");
  modifier.resize(points_in.size());
  cloud->height = 1;
  cloud->width = static_cast<uint32_t>(points_in.size());
  cloud->is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(*cloud, "x"), y(*cloud, "y"), z(*cloud, "z");
  for (const auto& p_in : points_in) {
    const Eigen::Vector3d p = T_out_in * p_in;
    *x = static_cast<float>(p.x());
    *y = static_cast<float>(p.y());
    *z = static_cast<float>(p.z());
    ++x;
    ++y;
    ++z;
  }
  return cloud;
}

}  // namespace

class CameraNodelet : public GuardedNodelet {
 public:
  /// The timers first: they are declared before diagnostics_, so by member order a tick still
  /// running could use the destroyed updater (boost::lock_error at the manager's exit).
  ~CameraNodelet() override {
    timer_.stop();
    diagnostics_timer_.stop();
  }

 private:
  void init() override {
    nh_ = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    params_ = loadCameraNodeParams(pnh_);
    config_ = loadCameraConfig(pnh_);
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);
    points_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("camera/points", 2);
    no_return_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("camera/no_return", 2);
    diagnostics_.setHardwareID("aquanav_camera");
    diagnostics_.add("camera", this, &CameraNodelet::diagnose);
    diagnostics_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
      diagnostics_.update();
    });
    timer_ = nh_.createTimer(ros::Duration(1.0 / params_.rate_hz), &CameraNodelet::onTick, this);
  }

  bool initialize() {
    try {
      if (params_.scene_file.empty()) throw aquanav::SceneError("scene_file: parameter not set");
      scene_ = std::make_unique<aquanav::Scene>(aquanav::loadScene(params_.scene_file));
      model_ = std::make_unique<aquanav::CameraModel>(*scene_, config_);
      NODELET_INFO("camera: %d x %d rays, %.0f x %.0f deg, tilt %.0f deg, range %.1f m, %.1f Hz%s",
                   config_.cols, config_.rows, config_.hfov_deg, config_.vfov_deg,
                   config_.tilt_down_deg, config_.range_max_m, params_.rate_hz,
                   config_.features_only ? ", features only" : "");
      return true;
    } catch (const std::exception& e) {
      NODELET_ERROR("camera: %s", e.what());
      error_ = e.what();
      return false;
    }
  }

  void onTick(const ros::TimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!model_ && !failed_) failed_ = !initialize();
    if (failed_) return;
    geometry_msgs::TransformStamped map_base, base_camera;
    try {
      map_base = tf_buffer_->lookupTransform(params_.frames.map_frame, params_.frames.base_frame,
                                             ros::Time(0));
      base_camera = tf_buffer_->lookupTransform(params_.frames.base_frame, params_.camera_frame,
                                                ros::Time(0));
    } catch (const tf2::TransformException& e) {
      ++missing_tf_;
      NODELET_WARN_THROTTLE(5.0, "camera: no pose yet (%s)", e.what());
      return;
    }
    const Eigen::Isometry3d T_map_body = tf2::transformToEigen(map_base);
    const Eigen::Isometry3d T_body_camtf = tf2::transformToEigen(base_camera);
    const double t_s = map_base.header.stamp.toSec();
    std::vector<Eigen::Isometry3d> T_map_movers;
    for (const auto& m : scene_->movers) {
      Eigen::Isometry3d T = m.shape.T_map_obstacle;
      T.translation() = aquanav::moverPositionAt(m, t_s);
      T_map_movers.push_back(T);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const aquanav::CameraFrame frame = model_->capture(T_map_body, T_map_movers);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    // Model optical frame -> tf camera frame.
    const Eigen::Isometry3d T_camtf_cam = T_body_camtf.inverse() * frame.T_body_camera;
    std_msgs::Header header;
    header.stamp = map_base.header.stamp;
    header.frame_id = params_.camera_frame;
    points_pub_.publish(sensor_msgs::PointCloud2ConstPtr(toCloud(frame.points_camera, T_camtf_cam, header)));
    no_return_pub_.publish(
        sensor_msgs::PointCloud2ConstPtr(toCloud(frame.no_return_camera, T_camtf_cam, header)));
    ++frames_;
    last_points_ = frame.points_camera.size();
    last_capture_ms_ = ms;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failed_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, error_);
    } else if (frames_ == 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no frame yet");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "capturing");
    }
    stat.add("frames", frames_);
    stat.add("frames without a pose (tf)", missing_tf_);
    stat.add("last points", last_points_);
    stat.add("last capture_ms", last_capture_ms_);
  }

  ros::NodeHandle nh_, pnh_;
  CameraNodeParams params_;
  aquanav::CameraModelConfig config_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher points_pub_, no_return_pub_;
  ros::Timer timer_, diagnostics_timer_;
  diagnostic_updater::Updater diagnostics_;

  /// Guards the model and the counters (timer and diagnostics callbacks).
  std::mutex mutex_;
  std::unique_ptr<aquanav::Scene> scene_;
  std::unique_ptr<aquanav::CameraModel> model_;
  bool failed_ = false;
  std::string error_;
  unsigned long frames_ = 0;
  unsigned long missing_tf_ = 0;
  std::size_t last_points_ = 0;
  double last_capture_ms_ = 0.0;
};

}  // namespace aquanav_ros

PLUGINLIB_EXPORT_CLASS(aquanav_ros::CameraNodelet, nodelet::Nodelet)
