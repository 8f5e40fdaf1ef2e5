/**
 * @file waypoint_controller.h
 * @brief Waypoint-seeking control law of the paper (Xanthidis et al., ICRA 2020, section III-D,
 * Fig. 2): from the vehicle pose and the planned waypoints it produces the Aqua2 autopilot command
 * <v, h, d, o> (forward speed, heave rate, desired depth, desired orientation).
 *
 * - desired depth d: paper eq. 3, linear interpolation of the waypoint z between the previously
 *   reached waypoint and the current one according to the progress along that segment; on a
 *   segment steeper than 45 deg the waypoint's z itself (extension, see below);
 * - yaw: turn to face the current waypoint ("towards the goal"), or the first later waypoint
 *   beyond min_bearing_distance_m when the current one is closer (extension: look-ahead for
 *   paths replanned at 10 Hz); roll and pitch optionally from the path's orientation (slerp
 *   between the two waypoints at the same progress);
 * - forward speed v: cruise, ramped down near the goal and with the heading error; limited to
 *   max_heave_mps x horizontal / vertical on steep segments (extension: the body cannot climb
 *   faster than it heaves), fading to 0 with the target straight above or below;
 * - heave h: PD law on the depth error plus the segment's depth-rate feed-forward;
 * - a waypoint is reached when its distance is below d_reached_m and stopped shrinking (the
 *   paper's rule), or when the vehicle passed the plane through the waypoint normal to the segment;
 * - the goal (within goal_tolerance_m, whatever waypoint is current) reached -> hold; stale
 *   odometry -> hold depth, zero speed.
 *
 * Frames: map (z up, REP-105), body x forward. Depth is expressed as the desired map-frame z [m]
 * (negative underwater when surface_z = 0), never as a positive depth.
 * Header depends on Eigen and std only. Not thread-safe: one owner calls every method.
 */
#pragma once

#include <Eigen/Geometry>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace aquanav {

/// Autopilot command <v, h, d, o> of paper section III-D (also the SwimmerModel input).
struct VehicleCommand {
  /// v: forward speed along the body x axis [m/s].
  double forward_speed_mps = 0.0;
  /// h: heave, vertical speed along map +z (up) [m/s].
  double heave_mps = 0.0;
  /// d: desired depth as map-frame z of the body origin [m] (z up: deeper = more negative).
  double depth_z_m = 0.0;
  /// o: desired orientation of the body in the map frame.
  Eigen::Quaterniond orientation_map = Eigen::Quaterniond::Identity();
  /// Hold: zero speed, keep depth_z_m and orientation (goal reached, stale odometry, no path).
  bool hold = true;
};

/// Parameters of the waypoint-seeking law. Defaults follow the paper's pool trials.
struct WaypointControllerConfig {
  /// Cruise forward speed v [m/s] (paper: 0.4).
  double cruise_speed_mps = 0.4;
  /// Smallest forward speed while the target has a bearing (near the goal, sharp turns); with
  /// the target straight above or below (closer than min_bearing_distance_m horizontally) the
  /// speed fades to 0 and the vehicle heaves to the waypoint's depth [m/s].
  double min_speed_mps = 0.08;
  /// Backing off: a path of two waypoints whose segment is no longer than this, points within
  /// 30 deg of the body's -x axis and keeps the attitude (yaws within 10 deg) is swum backwards
  /// with the yaw held, instead of turning round on the spot. Longer paths are always swum
  /// forwards, the camera seeing where the body goes; 0 = never backwards [m].
  double max_reverse_distance_m = 1.0;
  /// Backward speed on such a segment [m/s].
  double reverse_speed_mps = 0.15;
  /// Distance to the goal below which the speed ramps down linearly [m].
  double slow_down_radius_m = 1.0;
  /// Heading error above which the vehicle turns in place (speed min_speed_mps) [rad].
  double turn_in_place_rad = 1.2;
  /// Largest speed at which the body may leave the line to its target while it turns towards
  /// it [m/s]: it cannot sway, so with a heading error e its forward speed v carries it off that
  /// line at v sin(e), while the planner checked the straight segment. The forward speed is
  /// capped at this / sin(e) (not below min_speed_mps); 0 = off (speed v cos(e) only).
  double max_sideslip_mps = 0.05;
  /// Waypoint reached radius: distance below this AND no longer shrinking [m].
  double d_reached_m = 0.4;
  /// A decrease of the distance smaller than this counts as "stopped shrinking" [m].
  double shrink_epsilon_m = 1e-3;
  /// Final goal reached when closer than this, whatever waypoint is current [m] (or the
  /// d_reached rule once the last waypoint is the current one).
  double goal_tolerance_m = 0.25;
  /// Odometry older than this triggers hold-depth with zero speed [s].
  double stale_odom_s = 0.5;
  /// A path neither replaced nor confirmed (refreshPath()) for longer than this is not followed:
  /// hold, state StalePath [s]; 0 = off (known map: one plan per goal). Online the planner
  /// replaces or confirms the path every replanning period (0.1 s), so silence this long means
  /// it has stopped (in cluttered_online, with the planner silent, the vehicle followed a long
  /// outdated plan through the X-brace).
  double max_path_age_s = 0.0;
  /// Proportional gain of the heave PD law on the depth error [1/s].
  double kp_depth = 1.0;
  /// Derivative gain of the heave PD law on the vertical velocity [-].
  double kd_depth = 0.2;
  /// Largest heave command |h| [m/s].
  double max_heave_mps = 0.4;
  /// Take roll and pitch from the path (slerp between waypoints); false: keep level.
  bool follow_path_attitude = true;
  /// Largest roll and pitch taken from the path (45 deg, the navigator's largest look pitch)
  /// [rad]. Online every plan starts at the body's attitude and the controller slerps from
  /// there, so a pitch left by a look is kept and can creep until the forward speed turns into a
  /// climb that the heave cancels, and the vehicle barely moves (pool_diver: `scripts/campaign
  /// scenes/dynamic/pool_diver.yaml --first-run 159 --runs 1 --verbose` logs the attitudes).
  /// Levelling the plans instead stopped far more runs: a level body's camera, tilted 40 deg
  /// down, does not see the water above its path that the vehicle must commit to.
  double max_path_tilt_rad = 0.7853981633974483;
  /// Bearing look-ahead: a waypoint closer than this horizontally gives no bearing (undefined
  /// straight above/below, erratic a few cm away); the yaw then faces the first later waypoint
  /// beyond it, or comes from the path attitude when none is [m].
  double min_bearing_distance_m = 0.3;
  /// At the end of the path (goal reached) hover in the attitude of its last waypoint instead of
  /// the attitude the body has on arrival: a two-pose path at one position is a turn on the spot.
  bool hold_path_end_attitude = true;
};

/// Pose and velocity of the vehicle as the controller sees it (odometry).
struct VehicleState {
  Eigen::Isometry3d T_map_body = Eigen::Isometry3d::Identity();
  /// Linear velocity of the body origin in the map frame [m/s].
  Eigen::Vector3d velocity_map = Eigen::Vector3d::Zero();
  /// Time stamp of the measurement [s].
  double stamp_s = 0.0;
};

/// What the controller is doing.
enum class ControllerState { Idle, Following, GoalReached, StaleOdometry, StalePath };
/// Lower-case name of a state ("idle", "following", "goal_reached", "stale_odometry",
/// "stale_path").
std::string toString(ControllerState state);

/// Output of one control step.
struct ControlOutput {
  VehicleCommand command;
  ControllerState state = ControllerState::Idle;
  /// Index of the current (target) waypoint; the segment is (index-1, index).
  int waypoint_index = 0;
  /// True on the step a waypoint was reached (index advanced or goal reached).
  bool waypoint_reached = false;
  /// Distance from the body origin to the final waypoint [m].
  double distance_to_goal_m = 0.0;
  /// e_t of paper eq. 4 for the current segment [m].
  double tracking_error_m = 0.0;
  /// Progress along the current segment in [0,1] (used by eq. 3).
  double progress = 0.0;
};

/**
 * @brief e_t of paper eq. 4: distance of position p to the line through the previous waypoint a
 * and the current waypoint b [m]. Degenerate segment (a == b): distance to a.
 */
double trackingError(const Eigen::Vector3d& p_map, const Eigen::Vector3d& a_map,
                     const Eigen::Vector3d& b_map);

/// Progress of p along the segment a->b, clamped to [0,1] (projection onto the segment).
double segmentProgress(const Eigen::Vector3d& p_map, const Eigen::Vector3d& a_map,
                       const Eigen::Vector3d& b_map);

class WaypointController {
 public:
  explicit WaypointController(const WaypointControllerConfig& config = {});

  /// Replaces the configuration (gains from dynamic_reconfigure); keeps the path and progress.
  void setConfig(const WaypointControllerConfig& config);
  const WaypointControllerConfig& config() const { return config_; }

  /// Starts following a new path (waypoints in the map frame, the first one is the start).
  /// The first target is waypoint 1 (waypoint 0 when the path has one pose).
  /// stamp_s: when the path was received [s] (the age of max_path_age_s counts from it; NaN: the
  /// path never goes stale).
  void setPath(const std::vector<Eigen::Isometry3d>& waypoints_map,
               double stamp_s = std::numeric_limits<double>::quiet_NaN());
  /// The planner confirmed at stamp_s [s] that the current path is still the one to follow.
  void refreshPath(double stamp_s);
  /// Drops the path: hold at the current depth.
  void clearPath();
  bool hasPath() const { return !waypoints_.empty(); }
  const std::vector<Eigen::Isometry3d>& path() const { return waypoints_; }

  /**
   * @brief One control step at time now_s [s] for the latest odometry `state`.
   * Stale (now_s - state.stamp_s > stale_odom_s) -> hold depth, zero speed, StaleOdometry.
   * Path older than max_path_age_s (not goal reached) -> hold, StalePath.
   */
  ControlOutput update(const VehicleState& state, double now_s);

  ControllerState state() const { return state_; }
  int waypointIndex() const { return index_; }

 private:
  VehicleCommand holdCommand(const Eigen::Isometry3d& T_map_body) const;
  /// The state to hold in before any waypoint logic (stale odometry, no path, stale path, goal
  /// already reached), or none; updates state_ accordingly.
  std::optional<ControllerState> holdState(const VehicleState& state, double now_s);
  /// Advances the current waypoint over those reached from position p (several in one step if
  /// the path is dense); true when the goal is reached. Sets out->waypoint_reached.
  bool advance(const Eigen::Vector3d& p, ControlOutput* out);
  /// Fills *out with the (latched) hold command in state s and returns it.
  ControlOutput hold(const Eigen::Isometry3d& T_map_body, ControllerState s, ControlOutput* out);
  /// Fills *out with the command towards the current waypoint: depth (paper eq. 3), attitude,
  /// forward speed and heave.
  void follow(const VehicleState& state, ControlOutput* out) const;

  WaypointControllerConfig config_;
  std::vector<Eigen::Isometry3d> waypoints_;
  int index_ = 0;
  double previous_distance_m_ = 0.0;
  bool has_previous_distance_ = false;
  ControllerState state_ = ControllerState::Idle;
  /// Depth/attitude held while in hold (set on entering hold) [m].
  bool hold_latched_ = false;
  double path_stamp_s_ = std::numeric_limits<double>::quiet_NaN();  ///< setPath/refreshPath [s]
  VehicleCommand hold_command_;
};

}  // namespace aquanav
