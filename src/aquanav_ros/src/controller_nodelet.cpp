/**
 * @file controller_nodelet.cpp
 * @brief ControllerNodelet: the waypoint-seeking controller of paper section III-D, Fig. 2.
 * Follows nav_msgs/Path `plan` using odometry (topic parameter `odom_topic`: the simulator's
 * `odom`, the estimator's `estimator/odom` or an external SVIn), publishes aquanav_msgs/Command
 * `command` at rate_hz, aquanav_msgs/ControllerStatus `controller/status` (progress for the planner
 * and its action) and the executed trail nav_msgs/Path `trail`.
 * Stale odometry: throttled warning and hold (the core law holds depth with zero speed).
 */
#include <aquanav_msgs/Command.h>
#include <aquanav_msgs/ControllerStatus.h>
#include <aquanav_msgs/PlanStatus.h>
#include <dynamic_reconfigure/server.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <mutex>
#include <optional>

#include "aquanav_core/control/waypoint_controller.h"
#include "aquanav_ros/ControllerReconfigureConfig.h"
#include "aquanav_ros/conversions.h"
#include "aquanav_ros/guarded_nodelet.h"
#include "aquanav_ros/params.h"

namespace aquanav_ros {

class ControllerNodelet : public GuardedNodelet {
 public:
  /// Callbacks first (ros::Timer::stop and Subscriber::shutdown wait for one in progress): they
  /// are declared before mutex_ and the controller, so by member order a callback still running could use
  /// them destroyed (boost::lock_error at the manager's exit).
  ~ControllerNodelet() override {
    timer_.stop();
    plan_status_sub_.shutdown();
    path_sub_.shutdown();
    odom_sub_.shutdown();
  }

 private:
  using ReconfigureServer = dynamic_reconfigure::Server<ControllerReconfigureConfig>;

  void init() override {
    nh_ = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    params_ = loadControllerNodeParams(pnh_);
    controller_.setConfig(loadControllerConfig(pnh_));
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);

    command_pub_ = nh_.advertise<aquanav_msgs::Command>("command", 10);
    status_pub_ = nh_.advertise<aquanav_msgs::ControllerStatus>("controller/status", 10);
    trail_pub_ = nh_.advertise<nav_msgs::Path>("trail", 1, true);

    reconfigure_ = std::make_unique<ReconfigureServer>(reconfigure_mutex_, pnh_);
    {
      // Start the server from the effective parameters, not the .cfg defaults.
      const auto& c = controller_.config();
      ControllerReconfigureConfig rc;
      rc.cruise_speed_mps = c.cruise_speed_mps;
      rc.min_speed_mps = c.min_speed_mps;
      rc.slow_down_radius_m = c.slow_down_radius_m;
      rc.turn_in_place_rad = c.turn_in_place_rad;
      rc.d_reached_m = c.d_reached_m;
      rc.goal_tolerance_m = c.goal_tolerance_m;
      rc.stale_odom_s = c.stale_odom_s;
      rc.kp_depth = c.kp_depth;
      rc.kd_depth = c.kd_depth;
      rc.max_heave_mps = c.max_heave_mps;
      rc.follow_path_attitude = c.follow_path_attitude;
      reconfigure_->updateConfig(rc);
    }
    reconfigure_->setCallback(
        [this](ControllerReconfigureConfig& c, uint32_t) { onReconfigure(c); });

    timer_ = nh_.createTimer(ros::Duration(1.0 / params_.rate_hz), &ControllerNodelet::onTimer,
                             this);
    // Subscribers last.
    path_sub_ = nh_.subscribe("plan", 1, &ControllerNodelet::onPath, this);
    // Every plan status (a replan found, refused or an escape) shows the planner is alive and
    // has re-checked the path: it confirms the current path against ~max_path_age_s.
    plan_status_sub_ = nh_.subscribe("plan_status", 10, &ControllerNodelet::onPlanStatus, this);
    odom_sub_ = nh_.subscribe(params_.odom_topic, 10, &ControllerNodelet::onOdometry, this);
  }

  void onReconfigure(const ControllerReconfigureConfig& rc) {
    std::lock_guard<std::mutex> lock(mutex_);
    aquanav::WaypointControllerConfig c = controller_.config();
    c.cruise_speed_mps = rc.cruise_speed_mps;
    c.min_speed_mps = rc.min_speed_mps;
    c.slow_down_radius_m = rc.slow_down_radius_m;
    c.turn_in_place_rad = rc.turn_in_place_rad;
    c.d_reached_m = rc.d_reached_m;
    c.goal_tolerance_m = rc.goal_tolerance_m;
    c.stale_odom_s = rc.stale_odom_s;
    c.kp_depth = rc.kp_depth;
    c.kd_depth = rc.kd_depth;
    c.max_heave_mps = rc.max_heave_mps;
    c.follow_path_attitude = rc.follow_path_attitude;
    controller_.setConfig(c);
  }

  void onPath(const nav_msgs::Path::ConstPtr& msg) {
    std::vector<Eigen::Isometry3d> waypoints = toWaypoints(*msg);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.frames.map_frame &&
        !waypoints.empty()) {
      try {
        const Eigen::Isometry3d T = tf2::transformToEigen(tf_buffer_->lookupTransform(
            params_.frames.map_frame, msg->header.frame_id, ros::Time(0), ros::Duration(0.5)));
        for (auto& w : waypoints) w = T * w;
      } catch (const tf2::TransformException& e) {
        NODELET_ERROR("plan: cannot transform from '%s': %s", msg->header.frame_id.c_str(), e.what());
        return;
      }
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (waypoints.empty()) {
      controller_.clearPath();
    } else {
      controller_.setPath(waypoints, ros::Time::now().toSec());
    }
    path_stamp_ = msg->header.stamp;
    NODELET_INFO("following a plan of %zu waypoints", waypoints.size());
  }

  void onPlanStatus(const aquanav_msgs::PlanStatus::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    controller_.refreshPath(ros::Time::now().toSec());
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    Eigen::Isometry3d T_frame_body = toIsometry(msg->pose.pose);
    Eigen::Vector3d v_body;
    tf2::fromMsg(msg->twist.twist.linear, v_body);  // nav_msgs/Odometry: twist in child frame
    Eigen::Isometry3d T_map_frame = Eigen::Isometry3d::Identity();
    if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.frames.map_frame) {
      try {
        T_map_frame = tf2::transformToEigen(tf_buffer_->lookupTransform(
            params_.frames.map_frame, msg->header.frame_id, ros::Time(0)));
      } catch (const tf2::TransformException& e) {
        NODELET_WARN_THROTTLE(2.0, "odometry: no transform %s -> %s yet: %s",
                              params_.frames.map_frame.c_str(), msg->header.frame_id.c_str(),
                              e.what());
        return;
      }
    }
    aquanav::VehicleState s;
    s.T_map_body = T_map_frame * T_frame_body;
    s.velocity_map = s.T_map_body.rotation() * v_body;
    s.stamp_s = msg->header.stamp.toSec();
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = s;
    // Executed trail (map frame), sampled by distance.
    const Eigen::Vector3d p = s.T_map_body.translation();
    if (!last_trail_point_ || (p - *last_trail_point_).norm() >= params_.trail_min_step_m) {
      geometry_msgs::PoseStamped ps;
      ps.header.stamp = msg->header.stamp;
      ps.header.frame_id = params_.frames.map_frame;
      ps.pose = toPose(s.T_map_body);
      trail_.poses.push_back(ps);
      last_trail_point_ = p;
      trail_dirty_ = true;
    }
  }

  void onTimer(const ros::TimerEvent&) {
    const ros::Time now = ros::Time::now();
    aquanav_msgs::Command cmd;
    aquanav_msgs::ControllerStatus status;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!state_) {
        NODELET_WARN_THROTTLE(5.0, "no odometry on '%s' yet", odom_sub_.getTopic().c_str());
        return;
      }
      const aquanav::ControlOutput out = controller_.update(*state_, now.toSec());
      if (out.state == aquanav::ControllerState::StalePath) {
        NODELET_WARN_THROTTLE(2.0,
                              "no plan and no plan status on '%s' for more than %.1f s "
                              "(max_path_age_s): holding",
                              path_sub_.getTopic().c_str(), controller_.config().max_path_age_s);
      }
      if (out.state == aquanav::ControllerState::StaleOdometry) {
        NODELET_WARN_THROTTLE(2.0, "odometry on '%s' is %.2f s old: holding depth %.2f m",
                              odom_sub_.getTopic().c_str(), now.toSec() - state_->stamp_s,
                              out.command.depth_z_m);
      }
      cmd.header.stamp = now;
      cmd.header.frame_id = params_.frames.map_frame;
      cmd.forward_speed_mps = out.command.forward_speed_mps;
      cmd.heave_mps = out.command.heave_mps;
      cmd.depth_m = out.command.depth_z_m;
      cmd.orientation = tf2::toMsg(out.command.orientation_map);
      cmd.hold = out.command.hold;

      status.header = cmd.header;
      status.state = aquanav::toString(out.state);
      status.waypoint_index = out.waypoint_index;
      status.waypoints = static_cast<int>(controller_.path().size());
      status.waypoint_reached = out.waypoint_reached;
      status.goal_reached = out.state == aquanav::ControllerState::GoalReached;
      status.path_stamp = path_stamp_;
      status.distance_to_goal_m = out.distance_to_goal_m;
      status.tracking_error_m = out.tracking_error_m;
      status.progress = out.progress;
      if (trail_dirty_ && (now - last_trail_publish_).toSec() > 0.5) {
        trail_.header.stamp = now;
        trail_.header.frame_id = params_.frames.map_frame;
        trail_pub_.publish(trail_);
        last_trail_publish_ = now;
        trail_dirty_ = false;
      }
    }
    command_pub_.publish(cmd);
    status_pub_.publish(status);
  }

  ros::NodeHandle nh_, pnh_;
  ControllerNodeParams params_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher command_pub_, status_pub_, trail_pub_;
  ros::Subscriber plan_status_sub_;
  ros::Subscriber path_sub_, odom_sub_;
  ros::Timer timer_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<ReconfigureServer> reconfigure_;

  /// Guards the controller, the latest state and the trail (callbacks may run concurrently in a
  /// multi-threaded nodelet manager).
  std::mutex mutex_;
  aquanav::WaypointController controller_;
  std::optional<aquanav::VehicleState> state_;
  ros::Time path_stamp_;
  nav_msgs::Path trail_;
  std::optional<Eigen::Vector3d> last_trail_point_;
  bool trail_dirty_ = false;
  ros::Time last_trail_publish_;
};

}  // namespace aquanav_ros

PLUGINLIB_EXPORT_CLASS(aquanav_ros::ControllerNodelet, nodelet::Nodelet)
