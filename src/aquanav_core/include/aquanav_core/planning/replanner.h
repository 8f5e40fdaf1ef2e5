/**
 * @file replanner.h
 * @brief Replanning policy of online navigation in unknown space (paper section III-B1 / IV-B:
 * "the map is updated with every new cloud and the path is replanned on it"): when to replan,
 * what to warm-start from and which clearance to demand. ROS-free; the planner nodelet calls it.
 *
 * Policy:
 *  - replan at a fixed rate (ReplannerConfig::replan_period_s, slots on a fixed schedule so that
 *    polling delays do not lengthen the period) while a goal is active, except
 *    close to the goal (goal_hold_distance_m) where the remaining straight piece is kept;
 *  - replan at once when a new map snapshot arrives and the remaining part of the current path
 *    (from the vehicle's pose on) keeps less than D_min against it (clearance loss);
 *  - warm start (PlanRequest::initial_guess_map) from the remaining part of the previous solution;
 *  - if no valid plan is found: keep the current path while it stays valid against the latest
 *    snapshot, otherwise hold (the nodelet publishes an empty path; the controller holds);
 *  - when the vehicle is already closer than D_min to an obstacle (a newly seen one, a mover), a
 *    plan keeping D_min from the start does not exist: the demanded clearance is relaxed to what
 *    the start keeps (minus a margin) so that a plan moving away can be accepted (escape).
 *
 * Thread safety: none (one planning thread owns a Replanner).
 */
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace aquanav {

/// Parameters of the replanning policy.
struct ReplannerConfig {
  /// Period of the fixed-rate replanning [s] (0.1 s = 10 Hz).
  double replan_period_s = 0.1;
  /// No fixed-rate replanning when the vehicle is closer than this to the goal; clearance loss
  /// still replans [m].
  double goal_hold_distance_m = 0.75;
  /// Escape: demanded clearance = start clearance minus this when the start keeps less than
  /// D_min [m].
  double escape_margin_m = 0.05;
  /// Escape: never demand less than this [m] (the body must not get closer to touching), or
  /// than half the start clearance when the start keeps less than twice this.
  double min_escape_clearance_m = 0.05;
};

/// Why the policy asks for a plan.
enum class ReplanReason { None, NewGoal, Periodic, ClearanceLoss, NoPath };

/// Name of a reason ("none", "new_goal", "periodic", "clearance_loss", "no_path").
const char* replanReasonName(ReplanReason reason);

/**
 * @brief Remaining part of a path from the vehicle pose: the vehicle pose followed by the
 * waypoints after the segment the vehicle is closest to (by position; ties go to the later
 * segment, the vehicle having progressed along the path). The result starts at T_map_body and
 * ends at the path's last waypoint; with fewer than 2 waypoints it is {T_map_body, last} (or
 * {T_map_body} for an empty path).
 */
std::vector<Eigen::Isometry3d> remainingPath(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                             const Eigen::Isometry3d& T_map_body);

/// The policy's state machine (one active goal at a time).
class Replanner {
 public:
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit Replanner(const ReplannerConfig& config = ReplannerConfig());

  /// A new goal: the next decide() asks for a plan (NewGoal); the current path is dropped.
  void setGoal(const Eigen::Vector3d& goal_position_map);
  /// No goal any more (reached, cancelled, aborted): decide() returns None.
  void clearGoal();
  bool hasGoal() const { return has_goal_; }

  /**
   * @brief Decides whether to plan now.
   * @param now_s current time [s] (simulated or wall, but monotonic).
   * @param position_map vehicle position [m].
   * ClearanceLoss (the last noteSnapshotCheck found the current path below D_min) is returned at
   * once, regardless of the period; NoPath (no valid path yet) and Periodic at the fixed rate.
   */
  ReplanReason decide(double now_s, const Eigen::Vector3d& position_map) const;

  /// Result of checking the remaining current path against a new snapshot: clearance [m]
  /// against the required D_min [m]. Below -> the path is invalid, decide() says ClearanceLoss.
  void noteSnapshotCheck(double clearance_m, double d_min_m);

  /// A planning attempt finished at now_s [s]; on success the new path is the current one.
  void notePlanned(double now_s, bool success, const std::vector<Eigen::Isometry3d>& path_map);

  /// The current path is invalid (e.g. a failed check): the nodelet must hold until a new plan.
  bool mustHold() const { return has_goal_ && (!has_path_ || !path_valid_); }

  /// The current path (empty if none).
  const std::vector<Eigen::Isometry3d>& currentPath() const { return path_map_; }

  /// Warm start for the next plan: the remaining part of the current path (empty if none).
  std::vector<Eigen::Isometry3d> warmStart(const Eigen::Isometry3d& T_map_body) const;

  /// Clearance to demand of a plan whose start keeps start_clearance_m [m] (escape rule).
  double requiredClearance(double d_min_m, double start_clearance_m) const;

  const ReplannerConfig& config() const { return config_; }

 private:
  ReplannerConfig config_;
  bool has_goal_ = false;
  Eigen::Vector3d goal_map_ = Eigen::Vector3d::Zero();
  bool has_path_ = false;
  bool path_valid_ = true;
  bool planned_once_ = false;
  double last_plan_s_ = 0.0;  ///< time of the last planning attempt [s]
  double next_due_s_ = 0.0;   ///< next slot of the fixed-rate schedule [s]
  std::vector<Eigen::Isometry3d> path_map_;
};

}  // namespace aquanav
