/**
 * @file escape.h
 * @brief Online navigation from a start closer than D_min to the map (a mover coming closer, a
 * hull grown onto the body): no plan keeps D_min from there, so one that moves away is accepted
 * with a relaxed clearance (escapeClearance) over a short dip and never closer than the start
 * after it (checkEscapePath). Also the rest of a path from the vehicle pose (remainingPath).
 * Used by aquanav::OnlineNavigator. ROS-free.
 */
#pragma once

#include <Eigen/Geometry>

#include <vector>

#include "aquanav_core/collision/path_validator.h"

namespace aquanav {

/// Parameters of the escape rule.
struct EscapeConfig {
  /// Demanded clearance = the start's clearance minus this when the start keeps less than
  /// D_min [m].
  double escape_margin_m = 0.05;
  /// That relaxed clearance is accepted over the first this much of the path only (arc length,
  /// turns on the spot included); after it the path must keep what the start keeps, so the
  /// vehicle, which swims only a few cm of each plan, cannot creep closer plan by plan [m].
  double escape_dip_length_m = 0.25;
  /// Never demand less than this [m], or than half the start clearance when the start keeps
  /// less than twice this.
  double min_escape_clearance_m = 0.05;
  /// Hovering this long in an escape episode with no plan accepted starts a new episode at the
  /// present clearance (OnlineNavigator::escapeReference), so that a body boxed in within
  /// escape_margin_m of its episode's start is not stopped for good; it may then approach by
  /// at most escape_margin_m more per this period [s].
  double escape_relatch_hold_s = 4.0;
  /// An escape plan runs at most this many correction rounds (PlannerConfig::max_corrections):
  /// from such a start no path keeps D_min everywhere, so the loop would always run all of them.
  int escape_max_corrections = 1;
};

/// @throws std::invalid_argument naming the first bad field.
void validate(const EscapeConfig& config);

/**
 * @brief Remaining part of a path from the vehicle pose: the vehicle pose followed by the
 * waypoints after the segment the vehicle is closest to (by position; ties go to the later
 * segment). With fewer than 2 waypoints it is {T_map_body, last} (or {T_map_body} when empty).
 */
std::vector<Eigen::Isometry3d> remainingPath(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                             const Eigen::Isometry3d& T_map_body);

/**
 * @brief The path with the yaw the waypoint controller swims it in (waypoint_controller.h: the
 * body faces the waypoint it heads for, it cannot sway): each pose after the first turned about
 * the map z axis to face along its incoming segment, and a turn on the spot inserted after the
 * first pose, towards the first waypoint at least min_bearing_distance_m away horizontally.
 * Roll and pitch stay the path's. Poses without a horizontal bearing (a climb straight up) keep
 * their yaw. A planned pose may face elsewhere than the body will: near a wall the body's ends,
 * swinging round to the bearing, came closer than the plan that was checked (`scripts/campaign
 * scenes/wreck.yaml --first-run 15 --runs 1 --verbose`).
 */
std::vector<Eigen::Isometry3d> headingAttitudes(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                                double min_bearing_distance_m);

/**
 * @brief Clearance to demand of a plan whose start keeps start_clearance_m [m]: D_min when the
 * start keeps it; else the start's clearance minus escape_margin_m, at least
 * min(min_escape_clearance_m, half the start's) and 0; a start touching or inside the map gets
 * its clearance minus escape_margin_m (only moving away passes checkEscapePath then).
 */
double escapeClearance(const EscapeConfig& config, double d_min_m, double start_clearance_m);

/**
 * @brief Acceptance of a path from the current pose under the escape rule. With first_m >=
 * d_min_m: the validator's check with d_min_m. Otherwise the first escape_dip_length_m of the
 * path must keep first_m and the rest min(D_min, max(first_m, start_clearance_m)), with
 * tolerance_m, inside bounds and below the surface. min_clearance_m is the smaller of the two
 * parts'; worst_segment indexes the input path.
 */
ValidationResult checkEscapePath(const PathValidator& validator,
                                 const std::vector<Eigen::Isometry3d>& waypoints_map,
                                 double d_min_m, double first_m, double start_clearance_m,
                                 const EscapeConfig& config, double tolerance_m);

}  // namespace aquanav
