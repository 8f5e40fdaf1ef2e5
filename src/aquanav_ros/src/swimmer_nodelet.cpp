/**
 * @file swimmer_nodelet.cpp
 * @brief SwimmerNodelet: the simulated Aqua2 (aquanav::SwimmerModel) and the simulation's clock.
 *
 * A wall timer ticks every step_s / rate wall seconds; each tick advances the model by step_s
 * simulated seconds with the latest aquanav_msgs/Command `command` and publishes:
 *  - rosgraph_msgs/Clock `/clock` (the other nodes run with use_sim_time),
 *  - nav_msgs/Odometry `ground_truth/odom` (frame map, child base_link; always),
 *  - nav_msgs/Odometry `odom` (the same, as the vehicle's odometry source; suspended during a
 *    dropout requested on std_msgs/Float64 `sim/odom_dropout` [s] - fault injection),
 *  - sensor_msgs/Imu `imu` (orientation in map/odom, body angular velocity),
 *  - std_msgs/Float64 `depth`: map-frame z of the body origin [m] (z up: negative underwater;
 *    a calibrated depth sensor, not a pressure),
 *  - std_msgs/Float64 `ground_truth/clearance`: signed distance body - obstacles [m] (scene,
 *    including the scene's movers at the current simulated time, aquanav::moverPositionAt),
 *  - std_msgs/Float64 `ground_truth/mover_clearance`: the same against the scene's movers only
 *    [m] (only when the scene has movers), so a run can tell a close diver from a close wall,
 *  - tf odom -> base_link from ground truth when publish_tf (the estimator publishes it otherwise),
 *  - static tf map -> odom (identity: no drift correction in simulation) and base_link -> camera
 *    (camera_xyz [m], camera_rpy [rad]: the front camera's optical frame, z forward, y down).
 * The scene (start pose, obstacles) is loaded on the first tick, not in onInit.
 */
#include <aquanav_msgs/Command.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float64.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>
#include <mutex>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/scene/scene.h"
#include "aquanav_core/sim/swimmer_model.h"
#include "aquanav_ros/conversions.h"
#include "aquanav_ros/guarded_nodelet.h"
#include "aquanav_ros/params.h"

namespace aquanav_ros {

class SwimmerNodelet : public GuardedNodelet {
 public:
  /// Callbacks first (ros::Timer::stop and Subscriber::shutdown wait for one in progress): they
  /// are declared before mutex_ and the model, so by member order a callback still running could use
  /// them destroyed (boost::lock_error at the manager's exit).
  ~SwimmerNodelet() override {
    timer_.stop();
    command_sub_.shutdown();
    dropout_sub_.shutdown();
  }

 private:
  void init() override {
    nh_ = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    params_ = loadSwimmerNodeParams(pnh_);
    model_ = std::make_unique<aquanav::SwimmerModel>(loadSwimmerConfig(pnh_));
    if (params_.publish_clock) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    gt_pub_ = nh_.advertise<nav_msgs::Odometry>("ground_truth/odom", 10);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu", 10);
    depth_pub_ = nh_.advertise<std_msgs::Float64>("depth", 10);
    clearance_pub_ = nh_.advertise<std_msgs::Float64>("ground_truth/clearance", 10);
    mover_clearance_pub_ = nh_.advertise<std_msgs::Float64>("ground_truth/mover_clearance", 10);
    tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    static_broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
    publishStaticTransforms();
    timer_ = nh_.createWallTimer(ros::WallDuration(params_.step_s / params_.rate),
                                 &SwimmerNodelet::onTick, this);
    // Subscribers last.
    command_sub_ = nh_.subscribe("command", 10, &SwimmerNodelet::onCommand, this);
    dropout_sub_ = nh_.subscribe("sim/odom_dropout", 1, &SwimmerNodelet::onDropout, this);
  }

  void onCommand(const aquanav_msgs::Command::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    command_.forward_speed_mps = msg->forward_speed_mps;
    command_.heave_mps = msg->heave_mps;
    command_.depth_z_m = msg->depth_m;
    tf2::fromMsg(msg->orientation, command_.orientation_map);
    if (command_.orientation_map.norm() < 1e-6) {
      command_.orientation_map = Eigen::Quaterniond(model_->state().T_map_body.rotation());
    }
    command_.hold = msg->hold;
    command_time_s_ = sim_time_s_;
    has_command_ = true;
  }

  void onDropout(const std_msgs::Float64::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    dropout_until_s_ = sim_time_s_ + msg->data;
    NODELET_WARN("fault injection: odometry suspended for %.2f s", msg->data);
  }

  void publishStaticTransforms() {
    std::vector<geometry_msgs::TransformStamped> transforms;
    geometry_msgs::TransformStamped map_odom = tf2::eigenToTransform(Eigen::Isometry3d::Identity());
    map_odom.header.frame_id = params_.frames.map_frame;
    map_odom.child_frame_id = params_.frames.odom_frame;
    transforms.push_back(map_odom);
    Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
    T_base_camera.translation() = params_.camera_xyz_m;
    T_base_camera.linear() = aquanav::rotationFromRpy(params_.camera_rpy_rad.x(),
                                                      params_.camera_rpy_rad.y(),
                                                      params_.camera_rpy_rad.z());
    geometry_msgs::TransformStamped base_camera = tf2::eigenToTransform(T_base_camera);
    base_camera.header.frame_id = params_.frames.base_frame;
    base_camera.child_frame_id = params_.camera_frame;
    transforms.push_back(base_camera);
    static_broadcaster_->sendTransform(transforms);
  }

  bool initialize() {
    try {
      if (params_.scene_file.empty()) throw aquanav::SceneError("scene_file: parameter not set");
      const aquanav::Scene scene = aquanav::loadScene(params_.scene_file);
      world_ = std::make_unique<aquanav::CollisionWorld>(scene);
      // Movers: each shape in a world of its own at the identity; the body is expressed in the
      // mover's frame at query time, so a moving obstacle needs no FCL object updates.
      for (const auto& m : scene.movers) {
        aquanav::Obstacle shape = m.shape;
        shape.T_map_obstacle = Eigen::Isometry3d::Identity();
        auto w = std::make_unique<aquanav::CollisionWorld>(scene.vehicle_size_m);
        w->addObstacle(shape);
        mover_worlds_.push_back(std::move(w));
        movers_.push_back(m);
      }
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = scene.start.position_map;
      if (scene.start.orientation_map) T.linear() = scene.start.orientation_map->toRotationMatrix();
      model_->reset(T);
      NODELET_INFO("swimmer at the start of scene '%s', %.1f x real time", scene.name.c_str(),
                   params_.rate);
      return true;
    } catch (const std::exception& e) {
      NODELET_ERROR("scene: %s", e.what());
      return false;
    }
  }

  void onTick(const ros::WallTimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!initialized_ && !failed_) {
      initialized_ = initialize();
      failed_ = !initialized_;
    }
    if (failed_) {
      // No vehicle without a scene, but keep the clock running so the other nodes (and the
      // planner's "scene: ..." abort) still work.
      sim_time_s_ += params_.step_s;
      if (params_.publish_clock) {
        rosgraph_msgs::Clock clock;
        clock.clock = ros::Time(sim_time_s_);
        clock_pub_.publish(clock);
      }
      return;
    }
    if (!initialized_) {
      return;
    } else if (first_tick_done_) {
      aquanav::VehicleCommand cmd = command_;
      if (!has_command_ || sim_time_s_ - command_time_s_ > params_.command_timeout_s) {
        // No controller: hold where we are.
        cmd = aquanav::VehicleCommand();
        cmd.hold = true;
        cmd.depth_z_m = model_->state().T_map_body.translation().z();
        cmd.orientation_map = Eigen::Quaterniond(model_->state().T_map_body.rotation());
      }
      model_->step(cmd, params_.step_s);
      sim_time_s_ += params_.step_s;
    }
    first_tick_done_ = true;
    const ros::Time stamp(sim_time_s_ > 0 ? sim_time_s_ : 1e-6);
    if (params_.publish_clock) {
      rosgraph_msgs::Clock clock;
      clock.clock = stamp;
      clock_pub_.publish(clock);
    }
    const aquanav::SwimmerState& s = model_->state();
    const Eigen::Matrix3d R = s.T_map_body.rotation();

    nav_msgs::Odometry odom;
    odom.header.stamp = stamp;
    odom.header.frame_id = params_.frames.map_frame;
    odom.child_frame_id = params_.frames.base_frame;
    odom.pose.pose = toPose(s.T_map_body);
    tf2::toMsg(Eigen::Vector3d(R.transpose() * s.velocity_map), odom.twist.twist.linear);
    tf2::toMsg(s.angular_velocity_body, odom.twist.twist.angular);
    gt_pub_.publish(odom);
    if (sim_time_s_ >= dropout_until_s_) odom_pub_.publish(odom);

    sensor_msgs::Imu imu;
    imu.header.stamp = stamp;
    imu.header.frame_id = params_.frames.base_frame;
    imu.orientation = tf2::toMsg(Eigen::Quaterniond(R));
    tf2::toMsg(s.angular_velocity_body, imu.angular_velocity);
    imu.orientation_covariance[0] = imu.orientation_covariance[4] = 1e-4;
    imu.orientation_covariance[8] = 1e-3;
    imu.linear_acceleration_covariance[0] = -1;  // not provided
    imu_pub_.publish(imu);

    std_msgs::Float64 depth;
    depth.data = s.T_map_body.translation().z();
    depth_pub_.publish(depth);

    std_msgs::Float64 clearance, mover_clearance;
    clearance.data = world_->numObstacles() > 0 ? world_->bodyDistance(s.T_map_body).distance_m
                                                : 1e9;
    mover_clearance.data = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < movers_.size(); ++i) {
      Eigen::Isometry3d T_map_mover = movers_[i].shape.T_map_obstacle;
      T_map_mover.translation() = aquanav::moverPositionAt(movers_[i], sim_time_s_);
      mover_clearance.data = std::min(
          mover_clearance.data,
          mover_worlds_[i]->bodyDistance(T_map_mover.inverse() * s.T_map_body).distance_m);
    }
    clearance.data = std::min(clearance.data, mover_clearance.data);
    clearance_pub_.publish(clearance);
    if (!movers_.empty()) mover_clearance_pub_.publish(mover_clearance);

    if (params_.publish_tf) {
      // map -> odom is the identity in simulation (static transform in the launch file).
      geometry_msgs::TransformStamped t = tf2::eigenToTransform(s.T_map_body);
      t.header.stamp = stamp;
      t.header.frame_id = params_.frames.odom_frame;
      t.child_frame_id = params_.frames.base_frame;
      tf_broadcaster_->sendTransform(t);
    }
  }

  ros::NodeHandle nh_, pnh_;
  SwimmerNodeParams params_;
  ros::Publisher clock_pub_, gt_pub_, odom_pub_, imu_pub_, depth_pub_, clearance_pub_,
      mover_clearance_pub_;
  ros::Subscriber command_sub_, dropout_sub_;
  ros::WallTimer timer_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_broadcaster_;

  /// Guards the model, the command and the simulated time (tick and command callbacks).
  std::mutex mutex_;
  std::unique_ptr<aquanav::SwimmerModel> model_;
  std::unique_ptr<aquanav::CollisionWorld> world_;
  std::vector<aquanav::Mover> movers_;  ///< the scene's moving obstacles (ground truth)
  std::vector<std::unique_ptr<aquanav::CollisionWorld>> mover_worlds_;  ///< one per mover, at identity
  aquanav::VehicleCommand command_;
  bool has_command_ = false;
  double command_time_s_ = 0.0;
  double sim_time_s_ = 0.0;
  double dropout_until_s_ = -1.0;
  bool initialized_ = false;
  bool failed_ = false;
  bool first_tick_done_ = false;  ///< the first tick after loading publishes the start state
};

}  // namespace aquanav_ros

PLUGINLIB_EXPORT_CLASS(aquanav_ros::SwimmerNodelet, nodelet::Nodelet)
