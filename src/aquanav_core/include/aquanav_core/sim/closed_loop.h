/**
 * @file closed_loop.h
 * @brief The vehicle's whole online loop in one process, without ROS: ray-cast camera
 * (CameraModel), map (OnlineMap), online policy (OnlineNavigator), waypoint controller and
 * kinematic swimmer, against the ground-truth scene and its movers. Deterministic for a given
 * configuration, and faster than real time: simulated time advances in fixed steps; a snapshot
 * or plan takes effect a fixed latency after its input (map_latency_s, plan_latency_s), or, with
 * measured_latency, after the wall time it really took (as at real time on this machine; not
 * deterministic then).
 *
 * This is what `scripts/campaign` runs in batches (ROS-free, like `scripts/plan`), so the policy
 * measured there is the one the planner nodelet runs.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "aquanav_core/control/waypoint_controller.h"
#include "aquanav_core/mapping/online_map.h"
#include "aquanav_core/navigation/online_navigator.h"
#include "aquanav_core/planning/mover_tracker.h"
#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/scene/scene.h"
#include "aquanav_core/sim/camera_model.h"
#include "aquanav_core/sim/swimmer_model.h"

namespace aquanav {

/// A run should keep a true clearance of at least D_min minus this: the controller's tracking
/// error is the only allowance (the clearance target `scripts/campaign` counts against) [m].
constexpr double kClearanceAllowanceM = 0.15;

/// One closed-loop run.
struct ClosedLoopConfig {
  /// "online" (camera + map + OnlineNavigator) or "known" (one plan on the known scene).
  std::string mode = "online";
  double control_period_s = 0.05;   ///< controller and swimmer step (20 Hz) [s]
  double camera_period_s = 0.2;     ///< camera frames (5 Hz) [s]
  double timeout_s = 300.0;         ///< simulated time limit [s]
  /// Stop the run at the first contact (the clearance distribution then ends there).
  bool stop_on_contact = false;
  /// Added to the scene's start position [m] (a start offset of a batch).
  Eigen::Vector3d start_offset_m = Eigen::Vector3d::Zero();
  /// Added to every mover's start time [s] (at least 0 after it).
  double mover_start_shift_s = 0.0;
  /// Latency of a map snapshot after its camera frame [s] (about the p90 map update at real
  /// time, see docs/benchmarks.md).
  double map_latency_s = 0.05;
  /// Latency of a plan after the decision to plan [s].
  double plan_latency_s = 0.05;
  /// Use the measured wall time of each map update and plan instead (divided by compute_speed).
  bool measured_latency = false;
  /// Simulated seconds per wall second of computation with measured_latency [-].
  double compute_speed = 1.0;
  PlannerConfig planner;
  OnlineNavigatorConfig navigator;
  MoverTrackerConfig movers;
  OnlineMapConfig map;              ///< surface and known floor are taken from the scene
  CameraModelConfig camera;
  WaypointControllerConfig controller;
  SwimmerModelConfig swimmer;
  /// Log every decision that changes the committed part, the map's timing every 2 s, and why a
  /// path given to the controller came closer to the truth than D_min - kClearanceAllowanceM, at
  /// debug level (common/log.h; `scripts/campaign --verbose` shows them).
  bool verbose = false;
  /// Known mode: planner and time limit of the one plan.
  std::string known_planner = "aquanav";
  double known_time_limit_s = 1.0;
};

/// What one run did.
struct ClosedLoopResult {
  bool reached = false;
  bool contact = false;             ///< the body touched an obstacle or a mover (ground truth)
  bool stopped = false;             ///< ended before the goal without contact (see reason)
  std::string reason;               ///< why not reached ("" when reached)
  double sim_time_s = 0.0;          ///< simulated time to the goal (or to the end) [s]
  double min_clearance_m = 0.0;     ///< smallest true body clearance (scene and movers) [m]
  Eigen::Vector3d min_clearance_position_m = Eigen::Vector3d::Zero();  ///< where [m]
  double min_clearance_t_s = 0.0;   ///< when [s]
  double path_length_m = 0.0;       ///< swum [m]
  double max_tracking_error_m = 0.0;  ///< paper eq. 4 [m]
  /// Smallest true clearance from the static obstacles of any path given to the controller
  /// (sampled every 0.1 m): below d_min, the map let a plan too close; the body's clearance
  /// below this is the controller's tracking [m].
  double min_path_clearance_m = std::numeric_limits<double>::infinity();
  double min_path_clearance_t_s = 0.0;                                  ///< when it was given [s]
  Eigen::Vector3d min_path_clearance_position_m = Eigen::Vector3d::Zero();  ///< where [m]
  int replans = 0;
  int looks = 0;
  std::vector<double> replan_latency_ms;  ///< observation (cloud) to plan ready [ms]
  std::vector<double> plan_ms;            ///< wall time of each plan [ms]
  std::vector<double> map_ms;             ///< wall time of each map update [ms]
  std::map<std::string, int> mode_steps;  ///< control steps spent per NavMode
  double wall_time_s = 0.0;
};

/**
 * @brief Runs one closed loop on the ground-truth scene (its obstacles are what the camera sees
 * and what clearance is measured against; online, the vehicle knows only bounds, surface, floor
 * and body). Planner parameters come from config.planner (the caller applies the scene's).
 * @throws std::invalid_argument on a bad configuration.
 */
ClosedLoopResult runClosedLoop(const Scene& scene, const ClosedLoopConfig& config);

}  // namespace aquanav
