/**
 * @file params.h
 * @brief The one place where ROS parameters are mapped onto the core's Config structs (and the
 * nodelets' own settings). Parameter names are the Config field names; defaults are the structs'
 * in-class defaults, so code, YAML, dynamic_reconfigure and docs cannot drift apart.
 */
#pragma once

#include <ros/node_handle.h>

#include <Eigen/Core>

#include <cmath>
#include <map>
#include <string>

#include "aquanav_core/control/waypoint_controller.h"
#include "aquanav_core/estimation/primitive_estimator.h"
#include "aquanav_core/mapping/online_map.h"
#include "aquanav_core/navigation/online_navigator.h"
#include "aquanav_core/planning/mover_tracker.h"
#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/sim/camera_model.h"
#include "aquanav_core/sim/swimmer_model.h"

namespace aquanav_ros {

/// Frames of REP-105 used by every nodelet.
struct FrameParams {
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
};

/// PlannerNodelet settings (besides aquanav::PlannerConfig).
struct PlannerNodeParams {
  FrameParams frames;
  /// Scene file of the known map (docs/scene-format.md). Required.
  std::string scene_file;
  /// Planner name for aquanav::makePlanner (aquanav, trajopt, bitrrt, rrtconnect, ...).
  std::string planner = "aquanav";
  /// Planning time limit per request [s].
  double time_limit_s = 1.0;
  /// Seed of the randomised planners.
  int seed = 0;
  /// Plan from the current pose to the scene's goal as soon as the scene is loaded.
  bool plan_on_start = false;
  /// How long to wait for the start pose (tf map -> base_link), wall time [s].
  double tf_timeout_s = 15.0;
  /// Tolerance of the independent re-check of every plan before it is published (the same 1 cm
  /// the planners and scripts/plan use) [m].
  double validator_tolerance_m = 0.01;
  /// Interpolated body boxes drawn per path segment in the swept-volume markers.
  int swept_samples_per_segment = 4;
};

/// ControllerNodelet settings (besides aquanav::WaypointControllerConfig).
struct ControllerNodeParams {
  FrameParams frames;
  /// Odometry topic: sim ground truth ("odom"), the estimator ("estimator/odom") or SVIn.
  std::string odom_topic = "odom";
  /// Command rate [Hz] (10-20 per the paper's autopilot).
  double rate_hz = 15.0;
  /// Executed-trail sample spacing [m].
  double trail_min_step_m = 0.05;
};

/// SwimmerNodelet settings (besides aquanav::SwimmerModelConfig).
struct SwimmerNodeParams {
  FrameParams frames;
  /// Scene file: start pose and ground-truth clearance. Required.
  std::string scene_file;
  /// Simulated seconds per wall second.
  double rate = 1.0;
  /// Simulated time per tick (one /clock message, one odometry message) [s].
  double step_s = 0.05;
  /// Publish /clock (the swimmer is the time source of the simulation).
  bool publish_clock = true;
  /// Publish tf odom -> base_link from ground truth (false when an estimator does it).
  bool publish_tf = true;
  /// A command older than this is replaced by hold [s].
  double command_timeout_s = 1.0;
  /// Camera frame published as a static transform from base_link.
  std::string camera_frame = "camera";
  /// Camera position in base_link [m] (front of the Aqua2 body).
  Eigen::Vector3d camera_xyz_m{0.3, 0.0, 0.0};
  /// Camera orientation in base_link, roll/pitch/yaw [rad] (R = Rz Ry Rx): optical frame with
  /// z forward, x right, y down.
  Eigen::Vector3d camera_rpy_rad{-M_PI / 2, 0.0, -M_PI / 2};
};

/// EstimatorNodelet settings (besides aquanav::PrimitiveEstimatorConfig).
struct EstimatorNodeParams {
  FrameParams frames;
  /// Scene file: the initial pose is the scene's start (odom coincides with map at start).
  std::string scene_file;
  /// Output rate [Hz].
  double rate_hz = 20.0;
  /// Publish tf odom -> base_link.
  bool publish_tf = true;
  /// Time constant of the gait's speed response, used to turn the commanded speed into the
  /// expected one [s].
  double speed_time_constant_s = 0.5;
};

/// CameraNodelet settings (besides aquanav::CameraModelConfig).
struct CameraNodeParams {
  FrameParams frames;
  /// Scene file of the ground truth (docs/scene-format.md). Required.
  std::string scene_file;
  /// tf frame of the published clouds (child of base_link).
  std::string camera_frame = "camera";
  /// Capture rate, simulated time [Hz].
  double rate_hz = 5.0;
};

/// MapNodelet settings (besides the map's Config structs).
struct MapNodeParams {
  FrameParams frames;
  /// Clouds with more points are subsampled by a uniform stride to at most this many before
  /// filtering (bounds the cost of one update) [-].
  int max_points_per_cloud = 20000;
  /// Wall time the worker waits for the transform map <- cloud frame at the cloud's stamp [s].
  double tf_wait_s = 0.1;
  /// Smallest period between two hull marker arrays [s] (markers are built only when
  /// `map/hulls` has subscribers).
  double markers_period_s = 1.0;
  /// Period of the throttled warnings about bad clouds [s].
  double warn_throttle_s = 5.0;
  /// Use `camera/no_return` free rays (same stamp as the cloud) for free-space clearing.
  bool use_no_return = true;
  /// Optional scene file: only its known floor (`floor_z`) and surface are used, see the online
  /// map's known_floor_band_m ("" = no known floor).
  std::string scene_file;
};

/// PlannerNodelet settings of online navigation (besides aquanav::OnlineNavigatorConfig).
struct OnlinePlannerParams {
  /// Online mode: plan on `map/snapshot` and replan; default: global /aquanav/mode is "online".
  bool online = false;
  /// The planner's pose (tf map -> base_link) older than this is stale: no replanning on it [s].
  double max_pose_age_s = 0.5;
};

FrameParams loadFrameParams(const ros::NodeHandle& nh);
/// @param nh the node's public handle (global /aquanav/mode); @param pnh its private handle.
OnlinePlannerParams loadOnlinePlannerParams(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);
/// OnlineNavigatorConfig fields by their aquanav::onlineNavigatorParamInfo() names (private
/// parameters of the planner nodelet). @throws std::invalid_argument naming a bad one.
aquanav::OnlineNavigatorConfig loadOnlineNavigatorConfig(const ros::NodeHandle& nh);
/// MoverTrackerConfig fields by their aquanav::moverTrackerParamInfo() names (`mover_horizon_s`,
/// ...). @throws std::invalid_argument naming a bad one.
aquanav::MoverTrackerConfig loadMoverTrackerConfig(const ros::NodeHandle& nh);
/// OnlineMapConfig (history, hull map, free space) by its aquanav::onlineMapParamInfo() names
/// (private parameters of the map nodelet). @throws std::invalid_argument naming a bad one.
aquanav::OnlineMapConfig loadOnlineMapConfig(const ros::NodeHandle& nh);
PlannerNodeParams loadPlannerNodeParams(const ros::NodeHandle& nh);
ControllerNodeParams loadControllerNodeParams(const ros::NodeHandle& nh);
SwimmerNodeParams loadSwimmerNodeParams(const ros::NodeHandle& nh);
EstimatorNodeParams loadEstimatorNodeParams(const ros::NodeHandle& nh);
CameraNodeParams loadCameraNodeParams(const ros::NodeHandle& nh);
MapNodeParams loadMapNodeParams(const ros::NodeHandle& nh);

/**
 * @brief Every PlannerConfig parameter present on `nh` (by its table name, e.g. ~d_min) as text,
 * ready for aquanav::setPlannerParam (which validates names and values).
 */
std::map<std::string, std::string> readPlannerParams(const ros::NodeHandle& nh);

aquanav::WaypointControllerConfig loadControllerConfig(const ros::NodeHandle& nh);
aquanav::SwimmerModelConfig loadSwimmerConfig(const ros::NodeHandle& nh);
aquanav::PrimitiveEstimatorConfig loadEstimatorConfig(const ros::NodeHandle& nh);
aquanav::CameraModelConfig loadCameraConfig(const ros::NodeHandle& nh);

}  // namespace aquanav_ros
