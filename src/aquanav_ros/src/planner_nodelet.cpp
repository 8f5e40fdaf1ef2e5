/**
 * @file planner_nodelet.cpp
 * @brief PlannerNodelet: plans SE(3) paths on the known map (paper section III, Fig. 2 "path
 * planner") and hands them to the waypoint controller.
 *
 * Inputs: NavigateTo action `navigate_to` and geometry_msgs/PoseStamped `goal` (RViz); start pose
 * from tf map -> base_link; controller progress on `controller/status`.
 * Outputs (latched): nav_msgs/Path `plan`, aquanav_msgs/PlanStatus `plan_status`,
 * visualization_msgs/MarkerArray `plan_markers` (swept volumes coloured by clearance, predicted
 * movers (online), virtual
 * obstacles of the correction, goal) and `obstacles`.
 * Planning runs in one worker thread; callbacks only queue requests. A plan is published only if
 * the independent PathValidator accepts it.
 *
 * Online mode (~online, default: /aquanav/mode == "online"; paper sections III-B1, IV-B): the
 * scene gives only bounds, surface, floor and vehicle; obstacles come from the map nodelet's
 * snapshots aquanav_msgs/ConvexHullMap `map/snapshot` (unknown space is free inside the bounds).
 * Each snapshot rebuilds the PlanningContext (CollisionWorld + PathValidator over its polytopes)
 * and re-checks the remaining current path; the aquanav::Replanner policy replans at
 * ~replan_rate_hz and at once on clearance loss, warm-started from the remaining path, with
 * ~replan_time_limit_s per replan. A failed replan keeps a still-valid path, else publishes an
 * empty path (the controller holds) and keeps trying; the action is not aborted for that. When
 * every plan from a start closer than D_min to the map is refused (a late-seen obstacle's or a
 * mover's hull on the body), a heave escape (aquanav::verticalEscape, ~escape_heave_m) or, with
 * down blocked, a swim escape (aquanav::swimEscape, ~escape_swim_m) is published instead of
 * holding; its end is not the goal. Optionally (~give_way_to_movers, off: measured worse with
 * the down-tilted camera, see replanner.h) the body near a mover (closer than D_min to its
 * predicted volume, aquanav::giveWayToMovers) gives way first, before any plan: a heave down deep
 * enough to pass under it (~give_way_max_heave_m), else a swim escape, finished first.
 * Optional (off by default): waypoints pitched along the path's slope (~max_look_pitch_deg) so
 * the down-tilted camera sees more of a climb; hulls enclosing the body left out
 * (~leave_out_enclosing_hulls).
 * Unseen tops (~shadow_height_m > 0; experimental, off by default): the camera, tilted 40 deg
 * down, sees only 5 deg above the horizon, so an obstacle met from below is mapped only up to
 * about the vehicle's height and "unknown = free" then routes the vehicle over a top it has never
 * seen (measured: into the wreck's side, into the upper arms of the cluttered scene's X). With the
 * option the planner keeps the space its camera has looked at (aquanav::ObservedSpace: view
 * frustums from the headers of `camera/points` and tf, plus the volumes the body occupied) and
 * extends every map hull straight up over never-observed water above its top
 * (aquanav::extrudeIntoUnobserved) by ~shadow_height_m: passing over an obstacle needs the water
 * above it (D_min + half the body height) seen first. Measured (rate 2, 1.5 m): wreck no contact
 * (min 0.03 m; without it the side was touched, -0.16 m) but still stuck at the side; cluttered
 * 1 of 2 reached (without: 4 of 7): the X's upper arms are not seen at all, so there is no hull
 * to extend. Hence off; see README "Known limitations".
 */
#include <actionlib/server/simple_action_server.h>
#include <aquanav_msgs/ControllerStatus.h>
#include <aquanav_msgs/NavigateToAction.h>
#include <aquanav_msgs/ConvexHullMap.h>
#include <aquanav_msgs/PlanStatus.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/PointCloud2.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <boost/any.hpp>

#include <array>
#include <atomic>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/planning/replanner.h"
#include "aquanav_core/scene/scene.h"
#include "aquanav_ros/PlannerReconfigureConfig.h"
#include "aquanav_ros/conversions.h"
#include "aquanav_ros/guarded_nodelet.h"
#include "aquanav_ros/params.h"

namespace aquanav_ros {

namespace {

std_msgs::ColorRGBA rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

/// Red (touching) -> yellow (at d_min) -> green (2 d_min and beyond).
std_msgs::ColorRGBA clearanceColor(double clearance_m, double d_min_m, float alpha) {
  const double d = std::max(d_min_m, 1e-3);
  const double s = std::clamp(clearance_m / (2.0 * d), 0.0, 1.0);
  return s < 0.5 ? rgba(1.0f, static_cast<float>(2 * s), 0.0f, alpha)
                 : rgba(static_cast<float>(2 * (1 - s)), 1.0f, 0.0f, alpha);
}

}  // namespace

class PlannerNodelet : public GuardedNodelet {
 public:
  ~PlannerNodelet() override {
    // Callbacks first (ros::Timer::stop and Subscriber::shutdown wait for one in progress): the
    // timers and subscribers are declared before diagnostics_ and mutex_, so by member order a
    // callback still running could use them destroyed (boost::lock_error at the manager's exit).
    diagnostics_timer_.stop();
    watchdog_timer_.stop();
    goal_sub_.shutdown();
    controller_sub_.shutdown();
    map_sub_.shutdown();
    views_sub_.shutdown();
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
    loadOnlineParams();
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);

    path_pub_ = nh_.advertise<nav_msgs::Path>("plan", 1, true);
    status_pub_ = nh_.advertise<aquanav_msgs::PlanStatus>("plan_status", 10, true);
    markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("plan_markers", 1, true);
    obstacles_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("obstacles", 1, true);

    diagnostics_.setHardwareID("aquanav_planner");
    diagnostics_.add("planner", this, &PlannerNodelet::diagnose);
    // Watchdog (wall time, no lock: it must work when the worker is stuck holding one): a plan
    // or map step running far beyond every time limit is reported, once every 5 s.
    watchdog_timer_ = nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) {
      const double since_s = worker_busy_since_s_.load();
      if (since_s <= 0.0) return;
      const double busy_s = wallNowS() - since_s;
      const double limit_s = std::max(2.0, 3.0 * params_.time_limit_s);
      if (busy_s > limit_s) {
        worker_stuck_.store(true);
        NODELET_ERROR_THROTTLE(5.0, "planner worker busy for %.1f s (> %.1f s) in one %s: no "
                               "plans meanwhile (the controller holds after max_path_age_s)",
                               busy_s, limit_s, worker_stage_.load());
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
    if (online_ && shadow_height_m_ > 0.0) {
      views_sub_ = nh_.subscribe("camera/points", 5, &PlannerNodelet::onCameraCloud, this);
    }
  }

  // ------------------------------------------------------------------ callbacks (never plan here)
  void onReconfigure(PlannerReconfigureConfig& c, uint32_t /*level*/) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!reconfigure_seen_) {
      // First call at start-up carries the .cfg defaults: the effective configuration comes from
      // PlannerConfig defaults, the scene's overrides and ROS parameters instead.
      reconfigure_seen_ = true;
      last_reconfigure_ = c;
      return;
    }
    for (const auto& d : PlannerReconfigureConfig::__getParamDescriptions__()) {
      boost::any now_value, old_value;
      d->getValue(c, now_value);
      d->getValue(last_reconfigure_, old_value);
      std::string text;
      if (d->type == "double") {
        if (boost::any_cast<double>(now_value) == boost::any_cast<double>(old_value)) continue;
        std::ostringstream os;
        os.precision(17);
        os << boost::any_cast<double>(now_value);
        text = os.str();
      } else if (d->type == "int") {
        if (boost::any_cast<int>(now_value) == boost::any_cast<int>(old_value)) continue;
        text = std::to_string(boost::any_cast<int>(now_value));
      } else if (d->type == "bool") {
        if (boost::any_cast<bool>(now_value) == boost::any_cast<bool>(old_value)) continue;
        text = boost::any_cast<bool>(now_value) ? "true" : "false";
      } else {
        continue;
      }
      try {
        aquanav::setPlannerParam(config_, d->name, text);
        NODELET_INFO("planner parameter %s = %s", d->name.c_str(), text.c_str());
      } catch (const std::exception& e) {
        NODELET_ERROR("dynamic_reconfigure: %s", e.what());
      }
    }
    last_reconfigure_ = c;
  }

  void onActionGoal() {
    if (action_->isActive()) {
      aquanav_msgs::NavigateToResult result;
      result.success = false;
      result.reason = "preempted by a new goal";
      action_->setPreempted(result, result.reason);
    }
    const auto goal = action_->acceptNewGoal();
    if (!goal) return;
    Request r;
    tf2::fromMsg(goal->target.pose.position, r.position_map);
    if (!goal->free_attitude) {
      Eigen::Quaterniond q;
      tf2::fromMsg(goal->target.pose.orientation, q);
      if (q.norm() > 1e-6) r.orientation_map = q.normalized();
    }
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
    online_request_.reset();
    replanner_.clearGoal();
    publishEmptyPath();
  }

  void onGoalTopic(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.frames.map_frame) {
      NODELET_ERROR("goal: frame '%s' is not '%s', ignored", msg->header.frame_id.c_str(),
                    params_.frames.map_frame.c_str());
      return;
    }
    if (action_->isActive()) {
      aquanav_msgs::NavigateToResult result;
      result.reason = "preempted by a goal on topic 'goal'";
      action_->setPreempted(result, result.reason);
    }
    Request r;
    tf2::fromMsg(msg->pose.position, r.position_map);
    Eigen::Quaterniond q;
    tf2::fromMsg(msg->pose.orientation, q);
    if (q.norm() > 1e-6) r.orientation_map = q.normalized();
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
      if (escape_path_stamp_ && msg->path_stamp == *escape_path_stamp_) {
        // The end of an escape, not the goal: the controller holds there until the next
        // periodic replan (which starts from the new pose). The stamp is kept: the controller
        // repeats goal_reached while it holds, and a repeat taken for the goal ended the action
        // 14.5 m short of it (measured in the wreck under load, swim escape).
        if (msg->goal_reached) escape_finished_ = true;
        return;
      }
      for_action = active_from_action_;
      if (msg->goal_reached) {
        active_path_stamp_.reset();
        online_request_.reset();
        replanner_.clearGoal();
      }
    }
    if (msg->goal_reached) NODELET_INFO("goal reached (%.2f m)", msg->distance_to_goal_m);
    if (!for_action || !action_->isActive()) return;
    aquanav_msgs::NavigateToFeedback feedback;
    feedback.distance_to_goal_m = msg->distance_to_goal_m;
    feedback.current_waypoint = msg->waypoint_index;
    feedback.state = msg->state;
    action_->publishFeedback(feedback);
    if (msg->goal_reached) {
      aquanav_msgs::NavigateToResult result;
      result.success = true;
      result.final_distance_m = msg->distance_to_goal_m;
      action_->setSucceeded(result);
    }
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
      Request request;
      unsigned long generation = 0;
      bool replan = false, new_goal = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        if (online_) {
          // Online: wake up for goals, snapshots and the replanning period (polled).
          cv_.wait_for(lock, std::chrono::milliseconds(5), [this] {
            return shutdown_ || pending_.has_value() || new_snapshot_;
          });
        } else {
          cv_.wait(lock, [this] { return shutdown_ || pending_.has_value(); });
        }
        if (shutdown_) return;
        if (pending_) {
          request = *pending_;
          pending_.reset();
          generation = generation_;
          new_goal = true;
          if (online_) {
            online_request_ = request;
            replanner_.setGoal(request.position_map);
          }
        } else if (online_ && online_request_) {
          request = *online_request_;
          generation = generation_;
          replan = true;
        } else if (!new_snapshot_) {
          continue;
        }
      }
      worker_stage_.store("map snapshot step");
      worker_busy_since_s_.store(wallNowS());
      if (online_ && !prepareOnline(replan, new_goal)) {  // nothing to do now
        worker_busy_since_s_.store(0.0);
        continue;
      }
      worker_stage_.store(replan ? "replan" : "plan");
      process(request, generation, replan);
      worker_busy_since_s_.store(0.0);
      worker_stuck_.store(false);
    }
  }

  // ------------------------------------------------------------------ online map (worker thread)
  void loadOnlineParams() {
    const OnlinePlannerParams p = loadOnlinePlannerParams(nh_, pnh_);
    online_ = p.online;
    replan_time_limit_s_ = p.replan_time_limit_s;
    online_max_look_pitch_rad_ = p.max_look_pitch_deg * M_PI / 180.0;
    online_leave_out_enclosing_hulls_ = p.leave_out_enclosing_hulls;
    shadow_height_m_ = p.shadow_height_m;
    replanner_ = aquanav::Replanner(loadReplannerConfig(pnh_));  // throws naming the field
    observed_ = aquanav::ObservedSpace(loadObservedSpaceConfig(pnh_));  // likewise
    mover_tracker_ = aquanav::MoverTracker(loadMoverTrackerConfig(pnh_));  // likewise
  }

  void onMapSnapshot(const aquanav_msgs::ConvexHullMap::ConstPtr& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      snapshot_msg_ = msg;
      new_snapshot_ = true;
    }
    cv_.notify_all();
  }

  /// Unseen tops: only the cloud's frame and stamp are kept (the view, see prepareOnline()).
  void onCameraCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    views_.emplace_back(msg->header.frame_id, msg->header.stamp);
    while (views_.size() > 20) views_.pop_front();
  }

  /// Worker thread: adds the queued camera views and the body's volume to observed_.
  void updateObservedSpace(bool have_pose, const Eigen::Isometry3d& T_map_base) {
    std::deque<std::pair<std::string, ros::Time>> views;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      views.swap(views_);
    }
    for (const auto& [frame, stamp] : views) {
      try {
        observed_.addView(tf2::transformToEigen(
            tf_buffer_->lookupTransform(params_.frames.map_frame, frame, stamp)));
      } catch (const tf2::TransformException& e) {
        NODELET_WARN_THROTTLE(5.0, "camera/points: view not added to the observed space: %s",
                              e.what());
      }
    }
    if (have_pose && online_scene_) observed_.addBox(T_map_base, online_scene_->vehicle_size_m);
  }

  /// Latest vehicle pose (tf map -> base_link), no waiting.
  bool currentPose(Eigen::Isometry3d& T_map_base) const {
    try {
      T_map_base = tf2::transformToEigen(tf_buffer_->lookupTransform(
          params_.frames.map_frame, params_.frames.base_frame, ros::Time(0)));
      return true;
    } catch (const tf2::TransformException&) {
      return false;
    }
  }

  /**
   * Online: rebuilds context_ from a new snapshot (if any), re-checks the remaining path against
   * it, and decides whether to plan now (always for a new goal). Sets online_warm_start_ and
   * online_required_clearance_m_ for process().
   */
  bool prepareOnline(bool replan, bool new_goal) {
    aquanav_msgs::ConvexHullMap::ConstPtr snapshot;
    bool advance_only = false;  // the last snapshot again, only the mover prediction advanced
    aquanav::PlannerConfig config;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (new_snapshot_) {
        snapshot = snapshot_msg_;
      } else if (snapshot_msg_ && movers_swept_ > 0 &&
                 ros::Time::now().toSec() - last_mover_prediction_s_ >= kMoverRepredictPeriod_s) {
        // Movers keep moving when the map does not change (no snapshot): the last snapshot is
        // processed again with the prediction advanced to now (MoverTracker::predict now_s),
        // until every hold has expired (the last re-prediction leaves the movers as seen).
        snapshot = snapshot_msg_;
        advance_only = true;
      }
      new_snapshot_ = false;
      config = config_;
    }
    if (!online_scene_) return new_goal;  // scene not loaded: process() reports why
    Eigen::Isometry3d T_map_base;
    const bool have_pose = currentPose(T_map_base);
    if (shadow_height_m_ > 0.0) {
      updateObservedSpace(have_pose, T_map_base);
    } else if (have_pose && online_scene_) {
      // The body's trail only (the water it swam through): where a swim escape may turn back to.
      observed_.addBox(T_map_base, online_scene_->vehicle_size_m);
    }
    if (snapshot) {
      std::vector<aquanav::ConvexPolytope> polytopes(snapshot->polytopes.size());
      unsigned long extruded = 0;
      for (std::size_t i = 0; i < polytopes.size(); ++i) {
        polytopes[i].name = snapshot->polytopes[i].name;
        for (const auto& v : snapshot->polytopes[i].vertices) {
          polytopes[i].vertices_map.emplace_back(v.x, v.y, v.z);
        }
        if (shadow_height_m_ > 0.0) {
          // Unseen top: the hull swept up through the never-observed water above it.
          double lifted_m = 0.0;
          polytopes[i].vertices_map = aquanav::extrudeIntoUnobserved(
              polytopes[i].vertices_map, observed_, shadow_height_m_, kShadowTopBand_m,
              config.d_min + 0.5 * online_scene_->vehicle_size_m.z(), &lifted_m);
          if (lifted_m > 0.0) ++extruded;
        }
      }
      hulls_extruded_ = extruded;
      try {
        predictMovers(*snapshot, have_pose, T_map_base, polytopes, advance_only);
      } catch (const std::exception& e) {
        // A swept hull FCL / qhull refuses: plan on the map as seen (the prediction is extra).
        NODELET_ERROR_THROTTLE(5.0, "map v%lu: mover prediction skipped: %s",
                               static_cast<unsigned long>(snapshot->version), e.what());
      }
      auto world = std::make_shared<aquanav::CollisionWorld>(*online_scene_);
      world->setMaxHullRotation(config.max_hull_rotation_rad);
      const int first = world->addPolytopes(polytopes);
      if (online_leave_out_enclosing_hulls_ && have_pose && !polytopes.empty()) {
        // A hull the body is inside cannot be solid where the vehicle is (ground truth: no
        // contact): it bridges free water the camera has not cleared yet (grown or concave
        // hull). Planning from inside it is impossible, so it is left out while the body is in it.
        std::vector<bool> drop(polytopes.size(), false);
        bool any = false;
        for (const auto& d : world->bodyDistances(T_map_base, 0.0)) {
          if (d.obstacle_index >= first && d.distance_m < 0.0) {
            drop[static_cast<std::size_t>(d.obstacle_index - first)] = true;
            any = true;
          }
        }
        if (any) {
          std::vector<aquanav::ConvexPolytope> kept;
          for (std::size_t i = 0; i < polytopes.size(); ++i) {
            if (!drop[i]) kept.push_back(polytopes[i]);
          }
          NODELET_WARN_THROTTLE(2.0, "map v%lu: %zu hull(s) around the vehicle left out",
                                static_cast<unsigned long>(snapshot->version),
                                polytopes.size() - kept.size());
          polytopes.swap(kept);
          hulls_left_out_ += drop.size() - polytopes.size();
          world = std::make_shared<aquanav::CollisionWorld>(*online_scene_);
          world->setMaxHullRotation(config.max_hull_rotation_rad);
          world->addPolytopes(polytopes);
        }
      }
      auto validator = std::make_shared<aquanav::PathValidator>(
          *online_scene_, aquanav::PathValidatorConfig(), polytopes);
      context_ = aquanav::PlanningContext{online_scene_, world, validator};
      if (!advance_only) ++snapshots_used_;
      map_version_ = snapshot->version;
      // Re-check the remaining current path against the new map (clearance loss -> replan now).
      std::vector<Eigen::Isometry3d> rest;
      if (have_pose) {
        std::lock_guard<std::mutex> lock(mutex_);
        rest = replanner_.warmStart(T_map_base);
      }
      if (rest.size() >= 2) {
        const double start_clearance_m = context_.world->bodyDistance(T_map_base).distance_m;
        bool hold_now = false;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          const double required_m = replanner_.requiredClearance(config.d_min, start_clearance_m);
          const auto check = checkOnlinePath(rest, config.d_min, required_m, start_clearance_m,
                                             replanner_.config());
          const bool was_valid = !replanner_.mustHold();
          // Valid -> clearance reported as D_min (passes); invalid -> what it keeps (fails).
          replanner_.noteSnapshotCheck(check.valid ? config.d_min : check.min_clearance_m,
                                       config.d_min);
          if (was_valid && replanner_.mustHold()) {
            ++clearance_losses_;
            hold_now = !holding_;
            holding_ = true;
            NODELET_WARN_THROTTLE(
                2.0, "map v%lu: the current path keeps %.2f m < %.2f m: holding, replanning now",
                static_cast<unsigned long>(snapshot->version), check.min_clearance_m, required_m);
          }
        }
        // Never keep following a path the map has invalidated: hold until the replan (a few ms).
        if (hold_now) publishEmptyPath();
      }
    }
    if (!replan && !new_goal) return false;  // only a snapshot
    if (!have_pose) {
      // A new goal: process() waits for the start pose itself. A replan: try again later.
      if (replan) {
        NODELET_WARN_THROTTLE(2.0, "online replan skipped: no tf %s -> %s",
                              params_.frames.map_frame.c_str(), params_.frames.base_frame.c_str());
      }
      online_warm_start_.clear();
      online_required_clearance_m_ = std::numeric_limits<double>::infinity();
      return new_goal;
    }
    const double start_clearance_m = context_.world->bodyDistance(T_map_base).distance_m;
    std::lock_guard<std::mutex> lock(mutex_);
    const double now_s = ros::Time::now().toSec();
    const aquanav::ReplanReason why = replanner_.decide(now_s, T_map_base.translation());
    if (!new_goal && why == aquanav::ReplanReason::None) return false;
    online_reason_ = why;
    online_decision_s_ = now_s;  // the period counts from the decision, not the plan's end
    online_warm_start_ = replanner_.warmStart(T_map_base);
    online_required_clearance_m_ = replanner_.requiredClearance(config.d_min, start_clearance_m);
    online_start_clearance_m_ = start_clearance_m;
    return true;
  }

  /**
   * Online: moving obstacles (aquanav::MoverTracker). Tracks the snapshot's objects and replaces
   * every mover's polytopes by the volume they sweep over ~mover_horizon_s along the estimated
   * velocity, so that plans and the clearance check keep D_min from where a diver is about to
   * be, not only from where it was seen. Where the body is already inside that volume (the
   * mover heads for it) the prediction is shortened (1/2, then 1/4 of the horizon), then held
   * movers lose the water they have swum through since last seen (MoverVolume::kAhead, the
   * same three horizons), then none, until the body is outside, so that the planner still has
   * a start to move away from.
   */
  void predictMovers(const aquanav_msgs::ConvexHullMap& snapshot, bool have_pose,
                     const Eigen::Isometry3d& T_map_base,
                     std::vector<aquanav::ConvexPolytope>& polytopes, bool advance_only) {
    const double now_s = ros::Time::now().toSec();
    last_mover_prediction_s_ = now_s;
    const auto& objects = advance_only
                              ? mover_tracker_.objects()
                              : mover_tracker_.update(snapshot.header.stamp.toSec(), polytopes);
    const std::size_t movers = mover_tracker_.moverCount();
    movers_now_ = movers;
    movers_swept_ = mover_tracker_.sweptMoverCount();
    mover_boxes_map_.clear();
    movers_world_.reset();
    movers_low_z_m_ = std::numeric_limits<double>::infinity();
    static const bool debug = std::getenv("AQUANAV_MOVER_DEBUG") != nullptr;
    if (debug && !advance_only) {
      for (const auto& o : objects) {
        const Eigen::Vector3d c = 0.5 * (o.min_map + o.max_map), e = o.max_map - o.min_map;
        NODELET_INFO("mover debug t %.2f track %lu n %zu c (%.2f %.2f %.2f) e (%.2f %.2f %.2f) "
                     "v (%.2f %.2f %.2f) age %.1f mover %d",
                     snapshot.header.stamp.toSec(), o.track_id, o.polytope_indices.size(), c.x(),
                     c.y(), c.z(), e.x(), e.y(), e.z(), o.velocity_map_mps.x(),
                     o.velocity_map_mps.y(), o.velocity_map_mps.z(), o.history_s, o.mover ? 1 : 0);
      }
    }
    if (movers == 0 || mover_tracker_.config().horizon_s <= 0.0) return;
    if (!advance_only) ++mover_snapshots_;
    for (const auto& o : objects) {
      if (!o.mover) continue;
      const Eigen::Vector3d c = 0.5 * (o.min_map + o.max_map);
      NODELET_INFO_THROTTLE(2.0,
                            "map v%lu: mover (track %lu, %zu hulls) at (%.2f, %.2f, %.2f) m, "
                            "%.2f m/s (%.2f, %.2f, %.2f): swept over %.1f s",
                            static_cast<unsigned long>(snapshot.version), o.track_id,
                            o.polytope_indices.size(), c.x(), c.y(), c.z(),
                            o.velocity_map_mps.norm(), o.velocity_map_mps.x(),
                            o.velocity_map_mps.y(), o.velocity_map_mps.z(),
                            mover_tracker_.config().horizon_s);
    }
    // Held movers (front not seen moving) first as the band from where they were last seen,
    // then only ahead of where they would be by now, plus as seen (a body in the band behind
    // one).
    struct Try {
      aquanav::MoverVolume volume;
      double scale;
    };
    static const std::array<Try, 6> kTries = {{{aquanav::MoverVolume::kBand, 1.0},
                                               {aquanav::MoverVolume::kBand, 0.5},
                                               {aquanav::MoverVolume::kBand, 0.25},
                                               {aquanav::MoverVolume::kAhead, 1.0},
                                               {aquanav::MoverVolume::kAhead, 0.5},
                                               {aquanav::MoverVolume::kAhead, 0.25}}};
    for (std::size_t k = 0; k < kTries.size(); ++k) {
      const Try& attempt = kTries[k];
      // polytopes stays as seen until a prediction is taken (swap, then break).
      std::vector<aquanav::ConvexPolytope> predicted =
          mover_tracker_.predict(polytopes, attempt.scale, now_s, attempt.volume);
      bool body_inside = false;
      if (have_pose) {
        std::vector<aquanav::ConvexPolytope> swept;
        for (const auto& o : objects) {
          if (!o.mover) continue;
          for (std::size_t i : o.polytope_indices) swept.push_back(predicted[i]);
        }
        aquanav::CollisionWorld movers_world(*online_scene_);
        const int first = movers_world.addPolytopes(swept);
        for (const auto& d : movers_world.bodyDistances(T_map_base, 0.0)) {
          if (d.obstacle_index >= first && d.distance_m <= 0.0) body_inside = true;
        }
      }
      if (!body_inside) {
        if (k > 0) ++mover_shortened_;  // anything but the full band
        polytopes.swap(predicted);
        break;
      }
      // In the way even ahead of it at 1/4 of the horizon: as seen.
      if (k + 1 == kTries.size()) ++mover_shortened_;
    }
    // The predicted volumes' boxes, for plan_markers (namespace "predicted_movers"), and (with
    // ~give_way_to_movers) the movers alone as planned around, for giveWayToMover().
    std::vector<aquanav::ConvexPolytope> mover_polytopes;
    for (const auto& o : objects) {
      if (!o.mover) continue;
      Eigen::AlignedBox3d box;
      for (std::size_t i : o.polytope_indices) {
        for (const auto& v : polytopes[i].vertices_map) box.extend(v);
        mover_polytopes.push_back(polytopes[i]);
      }
      if (!box.isEmpty()) {
        mover_boxes_map_.push_back(box);
        movers_low_z_m_ = std::min(movers_low_z_m_, box.min().z());
      }
    }
    bool give_way = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      give_way = replanner_.config().give_way_to_movers;
    }
    if (give_way && !mover_polytopes.empty()) {
      aquanav::Scene movers_only = *online_scene_;  // no obstacles (online); no floor either
      movers_only.floor_z.reset();
      movers_world_ = std::make_shared<aquanav::CollisionWorld>(movers_only);
      movers_world_->addPolytopes(mover_polytopes);
    }
  }

  /**
   * Online acceptance of a path from the current pose (aquanav::checkEscapePath): D_min, or from
   * a start already closer (escape) first_m over the first escape_dip_length_m and never closer
   * than the start after it, with the validator tolerance, inside bounds and below the surface.
   */
  aquanav::ValidationResult checkOnlinePath(const std::vector<Eigen::Isometry3d>& wps,
                                            double d_min_m, double first_m,
                                            double start_clearance_m,
                                            const aquanav::ReplannerConfig& replanner_config) const {
    return aquanav::checkEscapePath(*context_.validator, wps, d_min_m, first_m, start_clearance_m,
                                    replanner_config, params_.validator_tolerance_m);
  }

  /**
   * Online, periodic replan: if the remaining current path (online_warm_start_, from the pose
   * of the decision) ends at goal_map and still passes checkOnlinePath with the clearance this
   * replan demanded, it replaces result's path (published again as the plan, corrections 0;
   * counted in "online corrected plans not taken").
   */
  void keepCurrentPath(const aquanav::PlannerConfig& config,
                       const aquanav::ReplannerConfig& replanner_config,
                       const Eigen::Vector3d& goal_map, aquanav::PlanResult& result) {
    // Only a path to this goal (not an escape's short swim: its end is not the goal).
    if (online_warm_start_.size() < 2 ||
        (online_warm_start_.back().translation() - goal_map).norm() > 1e-3) {
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (holding_ || replanner_.mustHold()) return;
    }
    const auto check = checkOnlinePath(online_warm_start_, config.d_min,
                                       online_required_clearance_m_, online_start_clearance_m_,
                                       replanner_config);
    if (!check.valid) return;
    NODELET_INFO_THROTTLE(2.0, "online: the current path is still valid: kept (the new plan "
                               "needed %d corrections)", result.corrections);
    result.waypoints_map = online_warm_start_;
    result.min_clearance_m = check.min_clearance_m;
    result.path_length_m = aquanav::pathLength(result.waypoints_map);
    result.corrections = 0;
    result.virtual_obstacles_map.clear();
    std::lock_guard<std::mutex> lock(mutex_);
    ++corrected_plans_not_taken_;
  }

  /// Waypoints with roll 0, the same yaw and the pitch of the path's slope (clamped to
  /// online_max_look_pitch_rad_); the first waypoint (the current pose) and a fixed goal attitude
  /// are kept.
  std::vector<Eigen::Isometry3d> pitchAlongPath(const std::vector<Eigen::Isometry3d>& wps,
                                                bool goal_attitude_fixed) const {
    std::vector<Eigen::Isometry3d> out = wps;
    const std::size_t n = wps.size();
    for (std::size_t i = 1; i < n; ++i) {
      if (i + 1 == n && goal_attitude_fixed) break;
      const Eigen::Vector3d d = i + 1 < n ? Eigen::Vector3d(wps[i + 1].translation() - wps[i].translation())
                                          : Eigen::Vector3d(wps[i].translation() - wps[i - 1].translation());
      const double horizontal_m = std::hypot(d.x(), d.y());
      if (horizontal_m < 0.05) continue;
      const Eigen::Matrix3d R = wps[i].rotation();
      const double yaw = std::atan2(R(1, 0), R(0, 0));
      const double pitch = std::clamp(-std::atan2(d.z(), horizontal_m), -online_max_look_pitch_rad_,
                                      online_max_look_pitch_rad_);
      out[i].linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                            .toRotationMatrix();
    }
    return out;
  }

  /**
   * Online: every plan from a start closer than D_min to the map was refused (why): try the heave
   * escape (aquanav::verticalEscape: straight down, attitude kept, never closer than now), then
   * the swim escape (aquanav::swimEscape: turn in place, short level swim). Published like a plan
   * (PlanStatus planner "heave_escape" / "swim_escape"); the controller reaching its
   * end does not end the goal, the next periodic replan continues from there.
   * @return true if an escape was published.
   */
  bool heaveEscape(const Eigen::Isometry3d& T_map_base, const aquanav::PlannerConfig& config,
                   const Request& request, unsigned long generation, const std::string& why,
                   double heave_m = 0.0) {
    if (!online_ || !(online_start_clearance_m_ < config.d_min)) return false;
    // An escape under way and still valid on the latest map is finished first: a new escape
    // every replanning period turned the body back and forth on the spot (measured in
    // cluttered_online: 55 swim escapes in 5.6 s, true clearance down to 0.03 m).
    if (escapeUnderWay()) return false;
    const auto t0 = std::chrono::steady_clock::now();
    double end_clearance_m = 0.0;
    aquanav::ReplannerConfig replanner_config;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (generation != generation_) return false;
      replanner_config = replanner_.config();
    }
    if (heave_m > 0.0) replanner_config.escape_heave_m = heave_m;
    aquanav::PlanResult result;
    result.waypoints_map =
        aquanav::verticalEscape(*context_.world, *context_.validator, T_map_base,
                                replanner_config, params_.validator_tolerance_m, &end_clearance_m);
    const bool heave = !result.waypoints_map.empty();
    const char* kind = heave ? "heave_escape" : "swim_escape";
    if (!heave) {
      // Down is blocked too (a floor hull below): a short level swim, ahead or, after a turn on
      // the spot, into observed water (observed_: the body's trail, plus the camera's views with
      // ~shadow_height_m > 0).
      result.waypoints_map = aquanav::swimEscape(*context_.world, *context_.validator, T_map_base,
                                                 replanner_config, params_.validator_tolerance_m,
                                                 &observed_, &end_clearance_m);
    }
    if (result.waypoints_map.empty()) return false;
    result.success = true;
    result.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    result.min_clearance_m = online_start_clearance_m_;
    result.path_length_m =
        (result.waypoints_map.back().translation() - T_map_base.translation()).norm();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (generation != generation_) return true;  // superseded after all: nothing published
      replanner_.notePlanned(online_decision_s_, true, result.waypoints_map);
      holding_ = false;
      ++(heave ? heave_escapes_ : swim_escapes_);
    }
    publishStatus(result, config, kind);
    NODELET_WARN_THROTTLE(2.0,
                          "online: start %.2f m from the map (%s): %s of %.2f m "
                          "to %.2f m clearance",
                          online_start_clearance_m_, why.c_str(), kind, result.path_length_m,
                          end_clearance_m);
    publishPlan(result, config, request);
    std::lock_guard<std::mutex> lock(mutex_);
    escape_path_stamp_ = active_path_stamp_;
    escape_finished_ = false;
    return true;
  }

  /// An escape (heave, swim, give-way) is being followed, not finished, and still valid.
  bool escapeUnderWay() {
    std::lock_guard<std::mutex> lock(mutex_);
    return escape_path_stamp_ && active_path_stamp_ && *escape_path_stamp_ == *active_path_stamp_ &&
           !escape_finished_ && !replanner_.mustHold();
  }

  /**
   * Online give-way to a mover (aquanav::giveWayToMovers, issue 5): the body is closer than
   * D_min to a mover's predicted volume. Instead of an escape plan with the clearance relaxed to
   * what the start keeps (the mover keeps coming, so each replan started closer), the body first
   * heaves down out of the mover's way (or, if that is not clear, swims: heaveEscape) and
   * finishes that before anything else is planned. Only when no escape is clear is the goal
   * planned from where the body is (the escape rules as before).
   * @return true if process() has nothing more to do (an escape published or under way).
   */
  bool giveWayToMover(const Eigen::Isometry3d& T_map_base, const aquanav::PlannerConfig& config,
                      const Request& request, unsigned long generation) {
    if (!movers_world_ || !online_scene_) return false;  // null unless ~give_way_to_movers
    aquanav::ReplannerConfig replanner_config;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      replanner_config = replanner_.config();
    }
    const aquanav::GiveWay give_way =
        aquanav::giveWayToMovers(*movers_world_, movers_low_z_m_, T_map_base,
                                 online_scene_->vehicle_size_m, config.d_min, replanner_config);
    if (!give_way.needed) return false;
    if (escapeUnderWay()) {
      // Keep following it; the schedule advances as after a failed attempt (the path is kept),
      // and the status tells the controller the path is still meant (max_path_age_s).
      {
        std::lock_guard<std::mutex> lock(mutex_);
        replanner_.notePlanned(online_decision_s_, false, {});
      }
      aquanav::PlanResult kept;
      kept.reason = "giving way to a mover: escape under way";
      kept.min_clearance_m = give_way.mover_clearance_m;
      publishStatus(kept, config, "give_way");
      return true;
    }
    char why[128];
    std::snprintf(why, sizeof(why),
                  "giving way: %.2f m from a mover's predicted volume, heave down %.2f m tried",
                  give_way.mover_clearance_m, give_way.heave_m);
    if (!heaveEscape(T_map_base, config, request, generation, why, give_way.heave_m)) return false;
    ++mover_give_ways_;
    return true;
  }

  /// Online: a plan attempt failed. Keeps a still-valid path, else holds; never aborts the goal.
  void onlineFailure(const std::string& reason) {
    bool hold = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      replanner_.notePlanned(online_decision_s_, false, {});
      hold = replanner_.mustHold() && !holding_;
      if (replanner_.mustHold()) holding_ = true;
      last_reason_ = reason;
      ++online_failures_;
      ++online_consecutive_failures_;
    }
    NODELET_WARN_THROTTLE(2.0, "online replan (%s) failed: %s%s",
                          aquanav::replanReasonName(online_reason_), reason.c_str(),
                          hold ? ": holding" : "");
    if (hold) publishEmptyPath();
  }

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
      auto validator = std::make_shared<aquanav::PathValidator>(*scene);
      context_ = aquanav::PlanningContext{scene, world, validator};
      if (online_) {
        // Online: obstacles are unknown; only bounds, surface, floor and vehicle are known.
        auto base = std::make_shared<aquanav::Scene>(*scene);
        base->obstacles.clear();
        base->movers.clear();
        online_scene_ = base;
        context_ = aquanav::PlanningContext{
            base, std::make_shared<aquanav::CollisionWorld>(*base),
            std::make_shared<aquanav::PathValidator>(*base)};
      }
      // Fail early on an unknown planner name.
      aquanav::makePlanner(params_.planner, context_, config);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        config_ = config;
        scene_ = scene;
        scene_error_.clear();
      }
      syncReconfigure(config);
      publishObstacles(*scene);
      NODELET_INFO("scene '%s' loaded: %zu obstacles, planner '%s', d_min %.2f m",
                   scene->name.c_str(), scene->obstacles.size(), params_.planner.c_str(),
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
    dynamic_reconfigure::Config msg;
    for (const auto& d : PlannerReconfigureConfig::__getParamDescriptions__()) {
      try {
        const std::string text = aquanav::getPlannerParam(config, d->name);
        if (d->type == "double") {
          dynamic_reconfigure::DoubleParameter v;
          v.name = d->name;
          v.value = std::stod(text);
          msg.doubles.push_back(v);
        } else if (d->type == "int") {
          dynamic_reconfigure::IntParameter v;
          v.name = d->name;
          v.value = std::stoi(text);
          msg.ints.push_back(v);
        } else if (d->type == "bool") {
          dynamic_reconfigure::BoolParameter v;
          v.name = d->name;
          v.value = text == "true" || text == "1";
          msg.bools.push_back(v);
        }
      } catch (const std::exception& e) {
        NODELET_ERROR("dynamic_reconfigure: %s", e.what());
      }
    }
    PlannerReconfigureConfig c;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      c = last_reconfigure_;
    }
    c.__fromMessage__(msg);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_reconfigure_ = c;
    }
    reconfigure_->updateConfig(c);
  }

  void process(const Request& request, unsigned long generation, bool replan = false) {
    std::shared_ptr<const aquanav::Scene> scene;
    aquanav::PlannerConfig config;
    std::string scene_error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      scene = scene_;
      config = config_;
      scene_error = scene_error_;
    }
    // Online: a start closer than D_min (new obstacle, mover) relaxes D_min over the first
    // escape_dip_length_m only (escape, see checkOnlinePath); the planner still aims at D_min
    // everywhere.
    const bool escape = online_ && online_required_clearance_m_ < config.d_min;
    aquanav::ReplannerConfig replanner_config;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      replanner_config = replanner_.config();
    }
    if (escape) {
      config.max_corrections =
          std::min(config.max_corrections, replanner_config.escape_max_corrections);
    }
    if (!scene) {
      finish(request, generation, false, scene_error.empty() ? "scene not loaded" : scene_error);
      return;
    }
    // Start pose from tf (map -> base_link). Waited for in wall time: with simulated time at a
    // high rate a sim-time timeout would expire before the other nodes have started.
    Eigen::Isometry3d T_map_base;
    const ros::WallTime tf_deadline = ros::WallTime::now() + ros::WallDuration(params_.tf_timeout_s);
    std::string tf_error;
    while (!tf_buffer_->canTransform(params_.frames.map_frame, params_.frames.base_frame,
                                     ros::Time(0), &tf_error)) {
      if (ros::WallTime::now() > tf_deadline || !ros::ok()) {
        finish(request, generation, false, "tf: no start pose " + params_.frames.map_frame +
                                               " -> " + params_.frames.base_frame + ": " + tf_error);
        return;
      }
      ros::WallDuration(0.05).sleep();
      tf_error.clear();  // canTransform appends
    }
    try {
      T_map_base = tf2::transformToEigen(tf_buffer_->lookupTransform(
          params_.frames.map_frame, params_.frames.base_frame, ros::Time(0)));
    } catch (const tf2::TransformException& e) {
      finish(request, generation, false, std::string("tf: ") + e.what());
      return;
    }
    // Same checks as scripts/plan (checkQuery): start/goal in collision, out of bounds, above the
    // surface.
    Eigen::Vector3d goal_map = request.position_map;
    if (request.source == "topic" && goal_map.z() >= scene->surface_z - 1e-6) {
      // RViz's goal tools click on z = 0, the water surface: swim to the scene goal's depth.
      goal_map.z() = scene->goal.position_map.z();
      NODELET_INFO("goal on the surface: using the scene goal's depth z = %.2f m", goal_map.z());
    }
    aquanav::Scene query = *scene;
    query.start.position_map = T_map_base.translation();
    query.start.orientation_map = Eigen::Quaterniond(T_map_base.rotation());
    query.goal.position_map = goal_map;
    query.goal.orientation_map = request.orientation_map;
    if (online_ && replan && giveWayToMover(T_map_base, config, request, generation)) return;
    const std::string query_error = aquanav::checkQuery(query, *context_.world);
    if (!query_error.empty()) {
      if (replan && heaveEscape(T_map_base, config, request, generation, query_error)) return;
      if (replan) {
        onlineFailure(query_error);
      } else {
        finish(request, generation, false, query_error);
      }
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (generation != generation_) return;  // superseded
    }

    aquanav::PlanRequest plan_request;
    plan_request.start_map = T_map_base;
    plan_request.goal_position_map = goal_map;
    plan_request.goal_orientation_map = request.orientation_map;
    plan_request.time_limit_s = params_.time_limit_s;
    if (online_) {
      plan_request.initial_guess_map = online_warm_start_;
      if (replan) plan_request.time_limit_s = std::min(params_.time_limit_s, replan_time_limit_s_);
    }
    plan_request.seed = static_cast<unsigned long>(params_.seed + (plans_++));
    aquanav::PlanResult result;
    try {
      // Online: after repeated failures of the configured planner (e.g. the optimiser's
      // correction stuck next to a new obstacle) one attempt in two goes to RRT-Connect.
      const bool fallback = online_ && replan && online_consecutive_failures_ >= 2 &&
                            online_consecutive_failures_ % 2 == 0;
      auto planner = aquanav::makePlanner(fallback ? std::string("rrtconnect") : params_.planner,
                                          context_, config);
      result = planner->plan(plan_request);
      if (fallback) result.reason = "rrtconnect fallback: " + result.reason;
      if (online_ && result.success && online_max_look_pitch_rad_ > 0.0) {
        // Look where you go: the camera is tilted down and sees nothing above +5 deg, so a
        // climbing path flown level swims into space never observed (the gunwale of the wreck).
        // Pitching the body along the path's slope keeps the climb inside the field of view.
        // Kept only if the independent validator accepts the pitched path too.
        auto pitched = pitchAlongPath(result.waypoints_map, request.orientation_map.has_value());
        if (context_.validator->validate(pitched, config.d_min, params_.validator_tolerance_m).valid) {
          result.waypoints_map.swap(pitched);
        }
      }
    } catch (const std::exception& e) {
      result.success = false;
      result.reason = std::string("planner error: ") + e.what();
    }
    // Never publish a plan the independent validator rejects.
    if (escape && result.waypoints_map.size() >= 2) {
      // The planner's own check (D_min everywhere) cannot pass from a start closer than D_min;
      // its best path is accepted if, after a short dip (escape_dip_length_m), it never gets
      // closer than the start.
      const auto check =
          checkOnlinePath(result.waypoints_map, config.d_min, online_required_clearance_m_,
                          online_start_clearance_m_, replanner_config);
      result.success = check.valid;
      result.min_clearance_m = check.min_clearance_m;
      result.reason = check.valid ? "" : "escape rejected: " + check.reason;
    } else if (result.success) {
      const auto check = context_.validator->validate(result.waypoints_map, config.d_min,
                                                       params_.validator_tolerance_m);
      result.min_clearance_m = check.min_clearance_m;
      if (!check.valid) {
        result.success = false;
        result.reason = "validator rejected the plan: " + check.reason;
      }
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (generation != generation_) return;  // a newer goal arrived while planning
    }
    if (!result.success && replan &&
        heaveEscape(T_map_base, config, request, generation, result.reason)) {
      return;
    }
    if (online_ && replan && result.success && result.corrections > 0 &&
        online_reason_ == aquanav::ReplanReason::Periodic) {
      // A periodic replan that needed a correction (BiT-RRT from a new seed: any way round)
      // does not replace a current path that is still valid from here: the plans flipped
      // between left, right and over pillar_1 every 0.1 s while the vehicle, turning back and
      // forth, crept 0.53 -> 0.23 m towards it (cluttered_online, bag of 2026-12-18).
      keepCurrentPath(config, replanner_config, goal_map, result);
    }
    publishStatus(result, config);
    if (!result.success) {
      if (online_) {
        onlineFailure("planning failed: " + result.reason);
      } else {
        finish(request, generation, false, "planning failed: " + result.reason);
      }
      return;
    }
    if (online_) {
      std::lock_guard<std::mutex> lock(mutex_);
      replanner_.notePlanned(online_decision_s_, true, result.waypoints_map);
      holding_ = false;
      online_consecutive_failures_ = 0;
    }
    publishPlan(result, config, request);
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
      online_request_.reset();
      replanner_.clearGoal();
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

  void publishStatus(const aquanav::PlanResult& result, const aquanav::PlannerConfig& config,
                     const std::string& planner = "") {
    aquanav_msgs::PlanStatus s;
    s.header.stamp = ros::Time::now();
    s.header.frame_id = params_.frames.map_frame;
    s.success = result.success;
    s.reason = result.reason;
    s.planner = planner.empty() ? params_.planner : planner;
    s.time_ms = result.time_ms;
    s.min_clearance_m = result.min_clearance_m;
    s.d_min_m = config.d_min;
    s.waypoints = static_cast<int>(result.waypoints_map.size());
    s.corrections = result.corrections;
    s.path_length_m = result.path_length_m;
    status_pub_.publish(s);
    std::lock_guard<std::mutex> lock(mutex_);
    last_status_ = s;
    ++status_count_;
    if (result.success) ++success_count_;
  }

  void publishPlan(const aquanav::PlanResult& result, const aquanav::PlannerConfig& config,
                   const Request& request) {
    nav_msgs::Path path;
    path.header.stamp = ros::Time::now();
    if (path.header.stamp.isZero()) path.header.stamp = ros::Time(0, 1);
    path.header.frame_id = params_.frames.map_frame;
    for (const auto& T : result.waypoints_map) {
      geometry_msgs::PoseStamped p;
      p.header = path.header;
      p.pose = toPose(T);
      path.poses.push_back(p);
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_path_stamp_ = path.header.stamp;
      active_from_action_ = request.from_action;
      last_reason_.clear();
    }
    path_pub_.publish(path);
    markers_pub_.publish(planMarkers(result, config, path.header));
    NODELET_INFO("plan: %zu waypoints, %.2f m, %.1f ms, min clearance %.3f m, %d corrections",
                 result.waypoints_map.size(), result.path_length_m, result.time_ms,
                 result.min_clearance_m, result.corrections);
  }

  void publishEmptyPath() {
    nav_msgs::Path path;
    path.header.stamp = ros::Time::now();
    path.header.frame_id = params_.frames.map_frame;
    path_pub_.publish(path);
  }

  // ------------------------------------------------------------------ markers
  visualization_msgs::MarkerArray planMarkers(const aquanav::PlanResult& result,
                                              const aquanav::PlannerConfig& config,
                                              const std_msgs::Header& header) const {
    visualization_msgs::MarkerArray array;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    array.markers.push_back(clear);
    const Eigen::Vector3d size = context_.scene->vehicle_size_m;
    int id = 0;
    const auto& wps = result.waypoints_map;
    const int samples = std::max(1, params_.swept_samples_per_segment);
    for (size_t i = 0; i + 1 < wps.size(); ++i) {
      const double clearance_m = context_.world->sweptDistance(wps[i], wps[i + 1]).distance_m;
      for (int k = 0; k < samples; ++k) {
        const Eigen::Isometry3d T =
            aquanav::interpolatePose(wps[i], wps[i + 1], static_cast<double>(k) / samples);
        visualization_msgs::Marker m;
        m.header = header;
        m.ns = "swept_volume";
        m.id = id++;
        m.type = visualization_msgs::Marker::CUBE;
        m.pose = toPose(T);
        m.scale.x = size.x();
        m.scale.y = size.y();
        m.scale.z = size.z();
        m.color = clearanceColor(clearance_m, config.d_min, 0.35f);
        array.markers.push_back(m);
      }
    }
    for (const auto& box : mover_boxes_map_) {
      // A mover's hulls swept over the prediction horizon (MoverTracker), as planned around.
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "predicted_movers";
      m.id = id++;
      m.type = visualization_msgs::Marker::CUBE;
      m.pose.position = tf2::toMsg(Eigen::Vector3d(box.center()));
      m.pose.orientation.w = 1.0;
      m.scale.x = box.sizes().x();
      m.scale.y = box.sizes().y();
      m.scale.z = box.sizes().z();
      m.color = rgba(1.0f, 0.5f, 0.0f, 0.3f);
      array.markers.push_back(m);
    }
    for (const auto& c : result.virtual_obstacles_map) {
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "virtual_obstacles";
      m.id = id++;
      m.type = visualization_msgs::Marker::SPHERE;
      m.pose.position = tf2::toMsg(c);
      m.pose.orientation.w = 1.0;
      const double r = config.d_min * config.virtual_obstacle_ratio;
      m.scale.x = m.scale.y = m.scale.z = 2.0 * r;
      m.color = rgba(0.6f, 0.2f, 0.9f, 0.4f);
      array.markers.push_back(m);
    }
    if (!wps.empty()) {
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "goal";
      m.id = id++;
      m.type = visualization_msgs::Marker::ARROW;
      m.pose = toPose(wps.back());
      m.scale.x = 0.6;
      m.scale.y = 0.08;
      m.scale.z = 0.08;
      m.color = rgba(0.1f, 0.4f, 1.0f, 1.0f);
      array.markers.push_back(m);
    }
    return array;
  }

  void publishObstacles(const aquanav::Scene& scene) {
    visualization_msgs::MarkerArray array;
    std_msgs::Header header;
    header.frame_id = params_.frames.map_frame;
    header.stamp = ros::Time::now();
    int id = 0;
    for (const auto& o : scene.obstacles) {
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "obstacles";
      m.id = id++;
      m.pose = toPose(o.T_map_obstacle);
      m.color = rgba(0.55f, 0.55f, 0.6f, 0.9f);
      switch (o.type) {
        case aquanav::Obstacle::Type::Box:
          m.type = visualization_msgs::Marker::CUBE;
          m.scale.x = o.box_size_m.x();
          m.scale.y = o.box_size_m.y();
          m.scale.z = o.box_size_m.z();
          break;
        case aquanav::Obstacle::Type::Cylinder:
          m.type = visualization_msgs::Marker::CYLINDER;
          m.scale.x = m.scale.y = 2.0 * o.radius_m;
          m.scale.z = o.length_m;
          break;
        case aquanav::Obstacle::Type::Sphere:
          m.type = visualization_msgs::Marker::SPHERE;
          m.scale.x = m.scale.y = m.scale.z = 2.0 * o.radius_m;
          break;
        case aquanav::Obstacle::Type::Mesh:
          m.type = visualization_msgs::Marker::TRIANGLE_LIST;
          m.scale.x = m.scale.y = m.scale.z = 1.0;
          for (const auto& t : o.mesh_triangles) {
            for (int k = 0; k < 3; ++k) m.points.push_back(tf2::toMsg(Eigen::Vector3d(o.mesh_vertices_obstacle[t[k]])));
          }
          break;
        case aquanav::Obstacle::Type::Cloud:
          m.type = visualization_msgs::Marker::POINTS;
          m.pose = geometry_msgs::Pose();
          m.pose.orientation.w = 1.0;
          m.scale.x = m.scale.y = 0.03;
          for (const auto& p : o.cloud_points_map) m.points.push_back(tf2::toMsg(Eigen::Vector3d(p)));
          break;
      }
      array.markers.push_back(m);
    }
    if (scene.floor_z) {
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "floor";
      m.id = id++;
      m.type = visualization_msgs::Marker::CUBE;
      const Eigen::Vector3d c = scene.bounds.center();
      const Eigen::Vector3d s = scene.bounds.sizes();
      m.pose.position.x = c.x();
      m.pose.position.y = c.y();
      m.pose.position.z = *scene.floor_z - 0.05;
      m.pose.orientation.w = 1.0;
      m.scale.x = s.x();
      m.scale.y = s.y();
      m.scale.z = 0.1;
      m.color = rgba(0.76f, 0.7f, 0.5f, 0.6f);
      array.markers.push_back(m);
    }
    {
      // Planning bounds as a wire box.
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "bounds";
      m.id = id++;
      m.type = visualization_msgs::Marker::LINE_LIST;
      m.pose.orientation.w = 1.0;
      m.scale.x = 0.02;
      m.color = rgba(0.3f, 0.6f, 1.0f, 0.5f);
      const auto& b = scene.bounds;
      for (int e = 0; e < 12; ++e) {
        const int axis = e / 4, k = e % 4;
        Eigen::Vector3d p0, p1;
        for (int a = 0, bit = 0; a < 3; ++a) {
          if (a == axis) {
            p0[a] = b.min()[a];
            p1[a] = b.max()[a];
          } else {
            const double v = ((k >> bit) & 1) ? b.max()[a] : b.min()[a];
            p0[a] = p1[a] = v;
            ++bit;
          }
        }
        m.points.push_back(tf2::toMsg(p0));
        m.points.push_back(tf2::toMsg(p1));
      }
      array.markers.push_back(m);
    }
    obstacles_pub_.publish(array);
  }

  // ------------------------------------------------------------------ diagnostics
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (worker_stuck_.load()) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                   std::string("planner worker stuck in one ") + worker_stage_.load());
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
      stat.add("online map version", map_version_);
      stat.add("online snapshots used", snapshots_used_);
      stat.add("online clearance losses", clearance_losses_);
      stat.add("online corrected plans not taken", corrected_plans_not_taken_);
      stat.add("online failed replans", online_failures_);
      stat.add("online hulls left out (vehicle inside)", hulls_left_out_);
      stat.add("online heave escapes", heave_escapes_);
      stat.add("online swim escapes", swim_escapes_);
      stat.add("online hulls extended over unseen tops", hulls_extruded_);
      stat.add("online observed voxels", observed_.size());
      stat.add("online movers", movers_now_.load());
      stat.add("online snapshots with movers", mover_snapshots_.load());
      stat.add("online mover predictions shortened", mover_shortened_.load());
      stat.add("online give-ways to movers", mover_give_ways_.load());
      const aquanav::ConvexCacheStats cache = aquanav::convexCacheStats();
      stat.add("hull geometries reused / built", std::to_string(cache.hits) + " / " +
                                                     std::to_string(cache.misses));
    }
  }

  ros::NodeHandle nh_, pnh_;
  PlannerNodeParams params_;
  std::map<std::string, std::string> ros_planner_params_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher path_pub_, status_pub_, markers_pub_, obstacles_pub_;
  ros::Subscriber goal_sub_, controller_sub_;
  ros::Timer diagnostics_timer_;
  ros::WallTimer watchdog_timer_;
  /// Watchdog: steady-clock start of the worker's current step [s] (0: idle), what it is, and
  /// whether it has run past the limit. Atomics: read without mutex_.
  std::atomic<double> worker_busy_since_s_{0.0};
  std::atomic<const char*> worker_stage_{"plan"};
  std::atomic<bool> worker_stuck_{false};
  static double wallNowS() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  diagnostic_updater::Updater diagnostics_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<ReconfigureServer> reconfigure_;
  std::unique_ptr<ActionServer> action_;

  /// Guards everything below (and the request queue); the worker holds it only to copy state.
  std::mutex mutex_;
  std::condition_variable cv_;
  bool shutdown_ = false;
  std::optional<Request> pending_;
  unsigned long generation_ = 0;
  std::thread worker_;
  aquanav::PlanningContext context_;  ///< written once by the worker before scene_ is set
  std::shared_ptr<const aquanav::Scene> scene_;
  std::string scene_error_;
  aquanav::PlannerConfig config_;
  bool reconfigure_seen_ = false;
  PlannerReconfigureConfig last_reconfigure_;
  std::optional<ros::Time> active_path_stamp_;
  bool active_from_action_ = false;
  std::string last_reason_;
  aquanav_msgs::PlanStatus last_status_;
  int status_count_ = 0;
  int success_count_ = 0;
  std::atomic<int> plans_{0};

  // Online mode. Parameters (set in onInit from OnlinePlannerParams, whose in-class defaults
  // are the documented ones; params.h), then worker-thread state (context_ is rebuilt by
  // the worker only), then state guarded by mutex_.
  bool online_ = false;
  double replan_time_limit_s_ = 0.0;  ///< planning time limit of a replan [s]
  /// Online: largest pitch given to waypoints along a climbing/diving path (0: keep the
  /// planner's attitude) [rad]; parameter ~max_look_pitch_deg [deg].
  /// Default 0 (off): on the wreck it did not make the gunwale visible (the optimiser's climbs
  /// stay below ~15 deg) and on cluttered it raised the tracking error.
  double online_max_look_pitch_rad_ = 0.0;
  /// Online: leave hulls the body is inside out of the planning context (~leave_out_enclosing_
  /// hulls). Off by default: when the vehicle lags (loaded machine, high sim rate) the hull it
  /// entered can be a real obstacle, and leaving it out let the vehicle touch it (cluttered).
  bool online_leave_out_enclosing_hulls_ = false;
  ros::Subscriber map_sub_;
  /// Unseen tops: extension of a hull up over never-observed water [m] (~shadow_height_m;
  /// 0 = off, the default: it did not make cluttered or wreck reach, see the file comment). 1.5 m
  /// is the value measured: the image top (+5 deg) sees at most ~0.5 m above the camera at its
  /// 6 m range, so a wall seen from below is treated as at least 1.5 m taller than seen.
  double shadow_height_m_ = 0.0;
  /// Hull vertices this close below a hull's highest vertex count as its top [m].
  static constexpr double kShadowTopBand_m = 0.15;
  ros::Subscriber views_sub_;
  aquanav::ObservedSpace observed_;  ///< worker thread only
  aquanav::MoverTracker mover_tracker_;  ///< worker thread only
  double last_mover_prediction_s_ = -1e300;  ///< ROS time of the last prediction; worker only
  /// With movers tracked, the last snapshot is re-predicted at least this often [s].
  static constexpr double kMoverRepredictPeriod_s = 0.2;
  std::vector<Eigen::AlignedBox3d> mover_boxes_map_;  ///< predicted movers' boxes; worker only
  /// The movers' polytopes as last planned around (swept), alone; null without movers or
  /// without ~give_way_to_movers. Worker only.
  std::shared_ptr<aquanav::CollisionWorld> movers_world_;
  /// Lowest point of those polytopes [m] (map z); +inf without movers. Worker only.
  double movers_low_z_m_ = std::numeric_limits<double>::infinity();
  std::atomic<std::size_t> movers_now_{0};         ///< movers in the last snapshot
  /// Movers the last prediction swept (held no longer than hold_s): re-predict while > 0.
  std::atomic<std::size_t> movers_swept_{0};
  std::atomic<unsigned long> mover_snapshots_{0};  ///< snapshots with a mover swept
  std::atomic<unsigned long> mover_shortened_{0};  ///< predictions shortened or dropped
  std::atomic<unsigned long> mover_give_ways_{0};  ///< escapes published to give way to a mover
  std::deque<std::pair<std::string, ros::Time>> views_;  ///< camera views to add; mutex_
  unsigned long hulls_extruded_ = 0;  ///< in the latest snapshot
  std::shared_ptr<const aquanav::Scene> online_scene_;  ///< scene without obstacles
  std::vector<Eigen::Isometry3d> online_warm_start_;
  double online_required_clearance_m_ = std::numeric_limits<double>::infinity();
  double online_start_clearance_m_ = std::numeric_limits<double>::infinity();
  aquanav::ReplanReason online_reason_ = aquanav::ReplanReason::None;
  double online_decision_s_ = 0.0;  ///< time of the last decision to plan [s]
  std::uint64_t map_version_ = 0;
  unsigned long snapshots_used_ = 0;
  unsigned long clearance_losses_ = 0;
  unsigned long corrected_plans_not_taken_ = 0;  ///< keepCurrentPath() kept the current path
  unsigned long online_failures_ = 0;
  unsigned long hulls_left_out_ = 0;
  unsigned long heave_escapes_ = 0;                     ///< heave escapes published; mutex_
  unsigned long swim_escapes_ = 0;                      ///< swim escapes published; mutex_
  /// Stamp of the published path if it is an escape (its end is not the goal); mutex_
  std::optional<ros::Time> escape_path_stamp_;
  bool escape_finished_ = false;  ///< the controller reached that escape's end; mutex_
  unsigned long online_consecutive_failures_ = 0;  ///< mutex_
  aquanav_msgs::ConvexHullMap::ConstPtr snapshot_msg_;  ///< guarded by mutex_
  bool new_snapshot_ = false;                           ///< guarded by mutex_
  std::optional<Request> online_request_;               ///< goal being replanned; mutex_
  aquanav::Replanner replanner_;                        ///< mutex_
  bool holding_ = false;                                ///< empty path published; mutex_
};

}  // namespace aquanav_ros

PLUGINLIB_EXPORT_CLASS(aquanav_ros::PlannerNodelet, nodelet::Nodelet)
