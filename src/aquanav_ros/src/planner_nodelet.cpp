/**
 * @file planner_nodelet.cpp
 * @brief PlannerNodelet: ROS glue of the path planner (paper Fig. 2 "path planner"): goals in,
 * validated plans out. The decisions live in aquanav_core: the planners (known map) and
 * aquanav::OnlineNavigator (online: replanning, the committed part in observed-free water,
 * stop and look; online_navigator.h).
 *
 * Inputs: NavigateTo action `navigate_to` and geometry_msgs/PoseStamped `goal` (RViz), the pose
 * from tf map -> base_link, `controller/status`, online `map/snapshot` (aquanav_msgs/ConvexHullMap
 * with the observed-free water).
 * Outputs (latched): nav_msgs/Path `plan` (what the controller may execute: known map the whole
 * validated plan; online the committed part or a look on the spot, empty = hold),
 * `plan_optimistic` (online: the plan to the goal with unknown water as free, for display),
 * aquanav_msgs/PlanStatus `plan_status`, std_msgs/String `navigation_mode` (online),
 * visualization_msgs/MarkerArray `plan_markers` and `obstacles`, diagnostics.
 * Planning runs in one worker thread; callbacks only queue requests.
 */
#include <actionlib/server/simple_action_server.h>
#include <aquanav_msgs/ControllerStatus.h>
#include <aquanav_msgs/ConvexHullMap.h>
#include <aquanav_msgs/NavigateToAction.h>
#include <aquanav_msgs/PlanStatus.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/navigation/online_navigator.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/scene/scene.h"
#include "aquanav_ros/PlannerReconfigureConfig.h"
#include "aquanav_ros/conversions.h"
#include "aquanav_ros/guarded_nodelet.h"
#include "aquanav_ros/markers.h"
#include "aquanav_ros/params.h"
#include "aquanav_ros/planner_reconfigure.h"
#include "aquanav_ros/tf_pose.h"

namespace aquanav_ros {

class PlannerNodelet : public GuardedNodelet {
 public:
  ~PlannerNodelet() override {
    // Callbacks first (ros::Timer::stop and Subscriber::shutdown wait for one in progress).
    diagnostics_timer_.stop();
    watchdog_timer_.stop();
    goal_sub_.shutdown();
    controller_sub_.shutdown();
    map_sub_.shutdown();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      shutdown_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
    action_.reset();
    reconfigure_.reset();
  }

 private:
  using ActionServer = actionlib::SimpleActionServer<aquanav_msgs::NavigateToAction>;
  using ReconfigureServer = dynamic_reconfigure::Server<PlannerReconfigureConfig>;

  /// One goal to plan for.
  struct Request {
    Eigen::Vector3d position_map = Eigen::Vector3d::Zero();
    std::optional<Eigen::Quaterniond> orientation_map;
    bool from_action = false;
    std::string source;  ///< "action", "topic" or "scene"
  };

  void init() override {
    nh_ = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    params_ = loadPlannerNodeParams(pnh_);
    // PlannerConfig parameters set on the parameter server, read before the reconfigure server
    // writes its .cfg defaults there; applied over the scene's overrides when the scene loads.
    ros_planner_params_ = readPlannerParams(pnh_);
    const OnlinePlannerParams online = loadOnlinePlannerParams(nh_, pnh_);
    online_ = online.online;
    max_pose_age_s_ = online.max_pose_age_s;
    if (online_) {
      nav_config_ = loadOnlineNavigatorConfig(pnh_);  // ~planner etc.; throws naming a bad one
      mover_config_ = loadMoverTrackerConfig(pnh_);
    }
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);

    path_pub_ = nh_.advertise<nav_msgs::Path>("plan", 1, true);
    status_pub_ = nh_.advertise<aquanav_msgs::PlanStatus>("plan_status", 10, true);
    markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("plan_markers", 1, true);
    obstacles_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("obstacles", 1, true);
    if (online_) {
      optimistic_pub_ = nh_.advertise<nav_msgs::Path>("plan_optimistic", 1, true);
      mode_pub_ = nh_.advertise<std_msgs::String>("navigation_mode", 1, true);
    }

    diagnostics_.setHardwareID("aquanav_planner");
    diagnostics_.add("planner", this, &PlannerNodelet::diagnose);
    // Watchdog (wall time, no lock: it must work when the worker is stuck holding one).
    watchdog_timer_ = nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) {
      const double since_s = worker_busy_since_s_.load();
      if (since_s <= 0.0) return;
      const double busy_s = wallNowS() - since_s;
      const double limit_s = std::max(2.0, 3.0 * params_.time_limit_s);
      if (busy_s > limit_s) {
        worker_stuck_.store(true);
        NODELET_ERROR_THROTTLE(5.0, "planner worker busy for %.1f s (> %.1f s): no plans "
                               "meanwhile (the controller holds after max_path_age_s)",
                               busy_s, limit_s);
      }
    });
    diagnostics_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
      diagnostics_.update();
    });

    reconfigure_ = std::make_unique<ReconfigureServer>(reconfigure_mutex_, pnh_);
    reconfigure_->setCallback(
        [this](PlannerReconfigureConfig& c, uint32_t level) { onReconfigure(c, level); });

    action_ = std::make_unique<ActionServer>(nh_, "navigate_to", false);
    action_->registerGoalCallback([this] { onActionGoal(); });
    action_->registerPreemptCallback([this] { onActionPreempt(); });
    action_->start();

    worker_ = std::thread(&PlannerNodelet::run, this);

    // Subscribers last.
    goal_sub_ = nh_.subscribe("goal", 1, &PlannerNodelet::onGoalTopic, this);
    controller_sub_ = nh_.subscribe("controller/status", 10, &PlannerNodelet::onControllerStatus, this);
    if (online_) map_sub_ = nh_.subscribe("map/snapshot", 1, &PlannerNodelet::onMapSnapshot, this);
  }

  // ------------------------------------------------------------------ callbacks (never plan here)
  void onReconfigure(PlannerReconfigureConfig& c, uint32_t /*level*/) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (reconfigure_seen_) {
      for (const auto& [name, text] : changedPlannerParams(c, last_reconfigure_)) {
        try {
          aquanav::setPlannerParam(config_, name, text);
          config_changed_ = true;
          NODELET_INFO("planner parameter %s = %s", name.c_str(), text.c_str());
        } catch (const std::exception& e) {
          NODELET_ERROR("dynamic_reconfigure: %s", e.what());
        }
      }
    }
    // The first call at start-up carries the .cfg defaults: the effective configuration comes
    // from PlannerConfig defaults, the scene's overrides and ROS parameters instead.
    reconfigure_seen_ = true;
    last_reconfigure_ = c;
  }

  void preemptActive(const std::string& reason) {
    if (!action_->isActive()) return;
    aquanav_msgs::NavigateToResult result;
    result.reason = reason;
    action_->setPreempted(result, reason);
  }

  void onActionGoal() {
    preemptActive("preempted by a new goal");
    const auto goal = action_->acceptNewGoal();
    if (!goal) return;
    Request r;
    tf2::fromMsg(goal->target.pose.position, r.position_map);
    if (!goal->free_attitude) r.orientation_map = toOrientation(goal->target.pose.orientation);
    r.from_action = true;
    r.source = "action";
    if (!goal->target.header.frame_id.empty() &&
        goal->target.header.frame_id != params_.frames.map_frame) {
      aquanav_msgs::NavigateToResult result;
      result.reason = "target frame '" + goal->target.header.frame_id + "' is not '" +
                      params_.frames.map_frame + "'";
      action_->setAborted(result, result.reason);
      return;
    }
    enqueue(r);
  }

  void onActionPreempt() {
    if (action_->isNewGoalAvailable()) return;  // handled by onActionGoal
    aquanav_msgs::NavigateToResult result;
    result.reason = "canceled";
    action_->setPreempted(result, result.reason);
    std::lock_guard<std::mutex> lock(mutex_);
    ++generation_;
    pending_.reset();
    cancel_ = true;
    publishEmptyPath();
  }

  void onGoalTopic(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.frames.map_frame) {
      NODELET_ERROR("goal: frame '%s' is not '%s', ignored", msg->header.frame_id.c_str(),
                    params_.frames.map_frame.c_str());
      return;
    }
    preemptActive("preempted by a goal on topic 'goal'");
    Request r;
    tf2::fromMsg(msg->pose.position, r.position_map);
    r.orientation_map = toOrientation(msg->pose.orientation);
    r.source = "topic";
    enqueue(r);
  }

  void onControllerStatus(const aquanav_msgs::ControllerStatus::ConstPtr& msg) {
    // Lock order: never call the action server while holding mutex_ (actionlib holds its own lock
    // while it calls onActionGoal/onActionPreempt, which take mutex_).
    bool for_action = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!active_path_stamp_ || msg->path_stamp != *active_path_stamp_) return;
      for_action = active_from_action_;
      // Online, the end of a committed part or of a look is not the goal: the navigator decides
      // when the goal is reached.
      if (msg->goal_reached && !online_) active_path_stamp_.reset();
    }
    const bool reached = msg->goal_reached && !online_;
    if (reached) NODELET_INFO("goal reached (%.2f m)", msg->distance_to_goal_m);
    if (!for_action || !action_->isActive()) return;
    aquanav_msgs::NavigateToFeedback feedback;
    feedback.distance_to_goal_m = msg->distance_to_goal_m;
    feedback.current_waypoint = msg->waypoint_index;
    feedback.state = msg->state;
    action_->publishFeedback(feedback);
    if (reached) succeed(msg->distance_to_goal_m);
  }

  void succeed(double final_distance_m) {
    if (!action_->isActive()) return;
    aquanav_msgs::NavigateToResult result;
    result.success = true;
    result.final_distance_m = final_distance_m;
    action_->setSucceeded(result);
  }

  void onMapSnapshot(const aquanav_msgs::ConvexHullMap::ConstPtr& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      snapshot_msg_ = msg;
    }
    cv_.notify_all();
  }

  void enqueue(const Request& r) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
      pending_ = r;
      active_path_stamp_.reset();
    }
    cv_.notify_all();
  }

  // ------------------------------------------------------------------ worker thread
  void run() {
    loadWorld();
    while (true) {
      std::optional<Request> request;
      unsigned long generation = 0;
      aquanav_msgs::ConvexHullMap::ConstPtr snapshot;
      bool cancel = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        auto ready = [this] { return shutdown_ || pending_.has_value() || snapshot_msg_ || cancel_; };
        if (online_) {
          cv_.wait_for(lock, std::chrono::milliseconds(5), ready);  // also the replan period
        } else {
          cv_.wait(lock, ready);
        }
        if (shutdown_) return;
        request.swap(pending_);
        generation = generation_;
        snapshot.swap(snapshot_msg_);
        std::swap(cancel, cancel_);
      }
      worker_busy_since_s_.store(wallNowS());
      if (!online_) {
        if (request) process(*request, generation);
      } else {
        if (cancel && navigator_) {
          navigator_->clearGoal();
          online_request_.reset();
        }
        if (request) onlineGoal(*request, generation);
        onlineStep(snapshot);
      }
      worker_busy_since_s_.store(0.0);
      worker_stuck_.store(false);
    }
  }

  // ------------------------------------------------------------------ online (worker thread)
  /// A new goal: refused at once when the navigator refuses it (out of bounds, above the
  /// surface, in the floor).
  void onlineGoal(const Request& request, unsigned long generation) {
    const std::string error = navigator_ ? navigator_->setGoal(goalPosition(request, *scene_),
                                                               request.orientation_map)
                                         : (scene_error_.empty() ? "scene not loaded" : scene_error_);
    if (!error.empty()) {
      finish(request, generation, false, error);
      return;
    }
    online_request_ = request;
    online_generation_ = generation;
  }

  void onlineStep(const aquanav_msgs::ConvexHullMap::ConstPtr& snapshot) {
    if (!navigator_) return;
    Eigen::Isometry3d T_map_base;
    const bool have_pose = recentPose(*tf_buffer_, params_.frames.map_frame,
                                      params_.frames.base_frame, max_pose_age_s_, T_map_base);
    if (snapshot && have_pose) {
      const double floor_z = online_scene_->floor_z.value_or(-std::numeric_limits<double>::infinity());
      std::string free_error;  // then nothing counts as observed: the vehicle looks, then stops
      const auto free = toFreeSpace(*snapshot, online_scene_->surface_z, floor_z, &free_error);
      if (!free_error.empty()) {
        NODELET_ERROR_THROTTLE(5.0, "map/snapshot v%lu: free_space: %s",
                               static_cast<unsigned long>(snapshot->version), free_error.c_str());
      }
      try {
        navigator_->setMap(toPolytopes(*snapshot), free, snapshot->header.stamp.toSec(), T_map_base);
        ++snapshots_used_;
        mover_snapshots_.store(navigator_->counters().mover_snapshots);
        map_version_ = snapshot->version;
      } catch (const std::exception& e) {
        NODELET_ERROR_THROTTLE(5.0, "map/snapshot v%lu ignored: %s",
                               static_cast<unsigned long>(snapshot->version), e.what());
      }
    }
    if (!navigator_->hasGoal()) return;
    if (!have_pose) {
      NODELET_WARN_THROTTLE(2.0, "online: no recent tf %s -> %s (older than %.1f s): not replanning",
                            params_.frames.map_frame.c_str(), params_.frames.base_frame.c_str(),
                            max_pose_age_s_);
      return;
    }
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      if (config_changed_) navigator_->setPlannerConfig(config_);
      config_changed_ = false;
    } catch (const std::exception& e) {
      NODELET_ERROR("dynamic_reconfigure: %s", e.what());
    }
    const aquanav::NavDecision d = navigator_->step(T_map_base, ros::Time::now().toSec());
    const ros::Time now = ros::Time::now();
    if (d.planned) {
      publishStatus(d.plan, navigator_->plannerConfig());
      last_status_time_ = now;
    } else if ((now - last_status_time_).toSec() >= 0.2 && !d.committed_map.empty()) {
      // Heartbeat while no plan is made (a look): the controller's path stays confirmed.
      aquanav_msgs::PlanStatus s;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        s = last_status_;
      }
      s.header.stamp = now;
      status_pub_.publish(s);
      last_status_time_ = now;
    }
    if (d.path_changed) publishCommitted(d);
    if (d.mode != last_mode_) {
      std_msgs::String m;
      m.data = aquanav::toString(d.mode);
      mode_pub_.publish(m);
      NODELET_INFO("online: %s%s%s", m.data.c_str(), d.reason.empty() ? "" : ": ", d.reason.c_str());
      last_mode_ = d.mode;
    }
    if (d.mode == aquanav::NavMode::Look && d.path_changed) ++looks_;
    if (d.mode == aquanav::NavMode::Reached && online_request_) {
      NODELET_INFO("goal reached");
      publishEmptyPath();
      if (online_request_->from_action) succeed((T_map_base.translation() - online_request_->position_map).norm());
      online_request_.reset();
    } else if (d.mode == aquanav::NavMode::Stopped && online_request_) {
      publishEmptyPath();
      finish(*online_request_, online_generation_, false, "stopped: " + d.reason);
      online_request_.reset();
    }
  }

  void publishCommitted(const aquanav::NavDecision& d) {
    if (d.committed_map.size() < 2) {
      publishEmptyPath();
      return;
    }
    aquanav::PlanResult committed;
    committed.waypoints_map = d.committed_map;
    committed.path_length_m = d.committed_length_m;
    committed.virtual_obstacles_map = d.plan.virtual_obstacles_map;
    Request request = online_request_ ? *online_request_ : Request();
    publishPlan(committed, navigator_->plannerConfig(), request, navigator_->context().world.get());
    nav_msgs::Path optimistic = toPath(d.optimistic_map);
    optimistic_pub_.publish(optimistic);
  }

  // ------------------------------------------------------------------ scene, known map
  void loadWorld() {
    try {
      if (params_.scene_file.empty()) throw aquanav::SceneError("scene_file: parameter not set");
      auto scene = std::make_shared<aquanav::Scene>(aquanav::loadScene(params_.scene_file));
      aquanav::PlannerConfig config;
      for (const auto& [name, value] : scene->planner_params) {
        aquanav::setPlannerParam(config, name, value);
      }
      for (const auto& [name, value] : ros_planner_params_) {
        aquanav::setPlannerParam(config, name, value);
      }
      auto world = std::make_shared<aquanav::CollisionWorld>(*scene);
      world->setMaxHullRotation(config.max_hull_rotation_rad);
      context_ = aquanav::PlanningContext{scene, world, std::make_shared<aquanav::PathValidator>(*scene)};
      aquanav::makePlanner(params_.planner, context_, config);  // fail early on an unknown name
      if (online_) {
        // Online: obstacles are unknown; only bounds, surface, floor and vehicle are known.
        auto base = std::make_shared<aquanav::Scene>(*scene);
        base->obstacles.clear();
        base->movers.clear();
        online_scene_ = base;
        navigator_ = std::make_unique<aquanav::OnlineNavigator>(*base, config, nav_config_, mover_config_);
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        config_ = config;
        scene_ = scene;
        scene_error_.clear();
      }
      syncReconfigure(config);
      std_msgs::Header header;
      header.frame_id = params_.frames.map_frame;
      header.stamp = ros::Time::now();
      obstacles_pub_.publish(obstacleMarkers(*scene, header));  // the ground truth, in simulation
      NODELET_INFO("scene '%s' loaded: %zu obstacles%s, planner '%s', d_min %.2f m",
                   scene->name.c_str(), scene->obstacles.size(),
                   online_ ? " (online: unknown, mapped)" : "", params_.planner.c_str(),
                   config.d_min);
      if (params_.plan_on_start) {
        Request r;
        r.position_map = scene->goal.position_map;
        r.orientation_map = scene->goal.orientation_map;
        r.source = "scene";
        std::lock_guard<std::mutex> lock(mutex_);
        if (!pending_) {
          pending_ = r;
          ++generation_;
        }
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      scene_error_ = std::string("scene: ") + e.what();
      NODELET_ERROR("%s", scene_error_.c_str());
    }
  }

  /// Shows the effective configuration (defaults + scene + ROS parameters) in the reconfigure
  /// server, so rqt_reconfigure starts from what the planner really uses.
  void syncReconfigure(const aquanav::PlannerConfig& config) {
    std::vector<std::string> errors;
    const dynamic_reconfigure::Config msg = reconfigureMessage(config, &errors);
    for (const auto& e : errors) NODELET_ERROR("dynamic_reconfigure: %s", e.c_str());
    PlannerReconfigureConfig c;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      c = last_reconfigure_;
      c.__fromMessage__(const_cast<dynamic_reconfigure::Config&>(msg));
      last_reconfigure_ = c;
    }
    reconfigure_->updateConfig(c);
  }

  /// Known map: one validated plan per goal.
  void process(const Request& request, unsigned long generation) {
    std::shared_ptr<const aquanav::Scene> scene;
    aquanav::PlannerConfig config;
    std::string scene_error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      scene = scene_;
      config = config_;
      scene_error = scene_error_;
    }
    if (!scene) {
      finish(request, generation, false, scene_error.empty() ? "scene not loaded" : scene_error);
      return;
    }
    Eigen::Isometry3d T_map_base;
    std::string tf_error;
    if (!waitForPose(*tf_buffer_, params_.frames.map_frame, params_.frames.base_frame,
                     params_.tf_timeout_s, T_map_base, tf_error)) {
      finish(request, generation, false, tf_error);
      return;
    }
    aquanav::PlanRequest plan_request;
    plan_request.start_map = T_map_base;
    plan_request.goal_position_map = goalPosition(request, *scene);
    plan_request.goal_orientation_map = request.orientation_map;
    plan_request.time_limit_s = params_.time_limit_s;
    plan_request.seed = static_cast<unsigned long>(params_.seed + (plans_++));
    // The same checks and validation as scripts/plan.
    const aquanav::PlanResult result = aquanav::planQuery(params_.planner, context_, config,
                                                          plan_request, params_.validator_tolerance_m);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (generation != generation_) return;  // a newer goal arrived while planning
    }
    publishStatus(result, config);
    if (!result.success) {
      finish(request, generation, false, "planning failed: " + result.reason);
      return;
    }
    publishPlan(result, config, request, context_.world.get());
  }

  /// The request's goal; RViz's goal tools click on z = 0, the water surface: then the scene
  /// goal's depth.
  Eigen::Vector3d goalPosition(const Request& request, const aquanav::Scene& scene) const {
    Eigen::Vector3d goal_map = request.position_map;
    if (request.source == "topic" && goal_map.z() >= scene.surface_z - 1e-6) {
      goal_map.z() = scene.goal.position_map.z();
      NODELET_INFO("goal on the surface: using the scene goal's depth z = %.2f m", goal_map.z());
    }
    return goal_map;
  }

  void finish(const Request& request, unsigned long generation, bool success,
              const std::string& reason) {
    NODELET_WARN("goal (%s) at [%.2f %.2f %.2f]: %s", request.source.c_str(),
                 request.position_map.x(), request.position_map.y(), request.position_map.z(),
                 reason.c_str());
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_reason_ = reason;
      if (generation != generation_) return;  // superseded: the newer goal owns the action
    }
    // Outside mutex_ (lock order, see onControllerStatus).
    if (request.from_action && action_->isActive()) {
      aquanav_msgs::NavigateToResult result;
      result.success = success;
      result.reason = reason;
      result.final_distance_m = -1.0;
      action_->setAborted(result, reason);
    }
  }

  void publishStatus(const aquanav::PlanResult& result, const aquanav::PlannerConfig& config) {
    const aquanav_msgs::PlanStatus s =
        toStatus(result, params_.planner, config.d_min, params_.frames.map_frame, ros::Time::now());
    status_pub_.publish(s);
    std::lock_guard<std::mutex> lock(mutex_);
    last_status_ = s;
    ++status_count_;
    if (result.success) ++success_count_;
  }

  nav_msgs::Path toPath(const std::vector<Eigen::Isometry3d>& waypoints_map) const {
    return aquanav_ros::toPath(waypoints_map, params_.frames.map_frame, ros::Time::now());
  }

  void publishPlan(const aquanav::PlanResult& result, const aquanav::PlannerConfig& config,
                   const Request& request, const aquanav::CollisionWorld* world) {
    const nav_msgs::Path path = toPath(result.waypoints_map);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_path_stamp_ = path.header.stamp;
      active_from_action_ = request.from_action;
      last_reason_.clear();
    }
    path_pub_.publish(path);
    if (world) {
      markers_pub_.publish(planMarkers(result.waypoints_map, result.virtual_obstacles_map, {},
                                       *world, context_.scene->vehicle_size_m, config.d_min,
                                       config.d_min * config.virtual_obstacle_ratio,
                                       params_.swept_samples_per_segment, path.header));
    }
    NODELET_DEBUG("plan: %zu waypoints, %.2f m, %.1f ms, min clearance %.3f m, %d corrections",
                  result.waypoints_map.size(), result.path_length_m, result.time_ms,
                  result.min_clearance_m, result.corrections);
  }

  void publishEmptyPath() { path_pub_.publish(toPath({})); }  // the controller holds

  // ------------------------------------------------------------------ diagnostics
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (worker_stuck_.load()) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "planner worker stuck");
    } else if (!scene_error_.empty()) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, scene_error_);
    } else if (!scene_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "loading scene");
    } else if (!last_reason_.empty()) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, last_reason_);
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ready");
    }
    stat.add("scene", scene_ ? scene_->name : std::string());
    stat.add("planner", params_.planner);
    stat.add("plans", status_count_);
    stat.add("successful plans", success_count_);
    stat.add("last time_ms", last_status_.time_ms);
    stat.add("last min_clearance_m", last_status_.min_clearance_m);
    stat.add("d_min", config_.d_min);
    if (online_) {
      stat.add("online mode", aquanav::toString(last_mode_));
      stat.add("online map version", map_version_.load());
      stat.add("online snapshots used", snapshots_used_.load());
      stat.add("online looks", looks_.load());
      stat.add("online snapshots with movers", mover_snapshots_.load());
    }
  }

  static double wallNowS() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  ros::NodeHandle nh_, pnh_;
  PlannerNodeParams params_;
  std::map<std::string, std::string> ros_planner_params_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher path_pub_, status_pub_, markers_pub_, obstacles_pub_, optimistic_pub_, mode_pub_;
  ros::Subscriber goal_sub_, controller_sub_, map_sub_;
  ros::Timer diagnostics_timer_;
  ros::WallTimer watchdog_timer_;
  /// Watchdog: steady-clock start of the worker's current step [s] (0: idle), and whether it has
  /// run past the limit. Atomics: read without mutex_.
  std::atomic<double> worker_busy_since_s_{0.0};
  std::atomic<bool> worker_stuck_{false};
  diagnostic_updater::Updater diagnostics_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<ReconfigureServer> reconfigure_;
  std::unique_ptr<ActionServer> action_;

  /// Guards the request queue and the state below up to the worker-only part.
  std::mutex mutex_;
  std::condition_variable cv_;
  bool shutdown_ = false;
  bool cancel_ = false;
  std::optional<Request> pending_;
  unsigned long generation_ = 0;
  aquanav_msgs::ConvexHullMap::ConstPtr snapshot_msg_;
  std::shared_ptr<const aquanav::Scene> scene_;
  std::string scene_error_;
  aquanav::PlannerConfig config_;
  bool config_changed_ = false;
  bool reconfigure_seen_ = false;
  PlannerReconfigureConfig last_reconfigure_;
  std::optional<ros::Time> active_path_stamp_;
  bool active_from_action_ = false;
  std::string last_reason_;
  aquanav_msgs::PlanStatus last_status_;
  int status_count_ = 0;
  int success_count_ = 0;
  std::thread worker_;

  // Worker thread only.
  aquanav::PlanningContext context_;  ///< known map; written once before scene_ is set
  std::atomic<int> plans_{0};
  bool online_ = false;
  double max_pose_age_s_ = 0.5;
  aquanav::OnlineNavigatorConfig nav_config_;
  aquanav::MoverTrackerConfig mover_config_;
  std::shared_ptr<const aquanav::Scene> online_scene_;  ///< scene without obstacles
  std::unique_ptr<aquanav::OnlineNavigator> navigator_;
  std::optional<Request> online_request_;
  unsigned long online_generation_ = 0;
  ros::Time last_status_time_;
  std::atomic<aquanav::NavMode> last_mode_{aquanav::NavMode::Idle};
  std::atomic<std::uint64_t> map_version_{0};
  std::atomic<unsigned long> snapshots_used_{0}, looks_{0}, mover_snapshots_{0};
};

}  // namespace aquanav_ros

PLUGINLIB_EXPORT_CLASS(aquanav_ros::PlannerNodelet, nodelet::Nodelet)
