#include "aquanav_core/control/waypoint_controller.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace aquanav {

std::string toString(ControllerState state) {
  switch (state) {
    case ControllerState::Idle: return "idle";
    case ControllerState::Following: return "following";
    case ControllerState::GoalReached: return "goal_reached";
    case ControllerState::StaleOdometry: return "stale_odometry";
    case ControllerState::StalePath: return "stale_path";
  }
  return "unknown";
}

double trackingError(const Eigen::Vector3d& p_map, const Eigen::Vector3d& a_map,
                     const Eigen::Vector3d& b_map) {
  // Paper eq. 4: e_t = |(p - a) x (b - a)| / |b - a|.
  const Eigen::Vector3d ab = b_map - a_map;
  const double length_m = ab.norm();
  if (length_m < 1e-9) return (p_map - a_map).norm();
  return (p_map - a_map).cross(ab).norm() / length_m;
}

double segmentProgress(const Eigen::Vector3d& p_map, const Eigen::Vector3d& a_map,
                       const Eigen::Vector3d& b_map) {
  const Eigen::Vector3d ab = b_map - a_map;
  const double length2 = ab.squaredNorm();
  if (length2 < 1e-18) return 1.0;
  return std::clamp((p_map - a_map).dot(ab) / length2, 0.0, 1.0);
}

namespace {
double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// Roll and pitch of R = Rz(yaw) Ry(pitch) Rx(roll) (same convention as the scene files).
Eigen::Vector2d rollPitchOf(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return {roll, pitch};
}

/// The segment being flown, from the previous waypoint a to the current one b.
struct Segment {
  Eigen::Vector3d a, b;
  double horizontal_m = 0.0;  ///< horizontal length [m]
  double vertical_m = 0.0;    ///< height difference |b.z - a.z| [m]
};

/// Where the yaw points: from the body to the bearing target.
struct Bearing {
  Eigen::Vector3d to_target_map;
  double horizontal_m = 0.0;  ///< horizontal length of to_target_map [m]
};

/**
 * The bearing target is the current waypoint, or, when that one is closer than
 * min_bearing_distance_m horizontally, the first later waypoint that is not (a look-ahead).
 * With dense or freshly replanned paths (online replanning at 10 Hz restarts the path at the
 * vehicle's pose, so waypoint 1 is a few cm away) the current waypoint alone gives no bearing:
 * the vehicle then swam at full speed along the path attitude and could circle the goal.
 */
Bearing bearingFrom(const Eigen::Vector3d& p_map, const std::vector<Eigen::Isometry3d>& waypoints,
                    int index, double min_bearing_distance_m) {
  const int last = static_cast<int>(waypoints.size()) - 1;
  Bearing bearing;
  bearing.to_target_map = waypoints[index].translation() - p_map;
  bearing.horizontal_m = bearing.to_target_map.head<2>().norm();
  for (int j = index + 1; j <= last && bearing.horizontal_m <= min_bearing_distance_m; ++j) {
    bearing.to_target_map = waypoints[j].translation() - p_map;
    bearing.horizontal_m = bearing.to_target_map.head<2>().norm();
  }
  return bearing;
}

/// Backing off (see WaypointControllerConfig::max_reverse_distance_m): a two-waypoint path
/// whose short segment lies behind the body (back_h: the body's -x axis, horizontal) and keeps
/// the attitude. Longer paths are swum forwards, the camera looking where the body goes.
bool backingOff(const WaypointControllerConfig& config,
                const std::vector<Eigen::Isometry3d>& waypoints, const Eigen::Isometry3d& T_prev,
                const Eigen::Isometry3d& T_cur, const Segment& segment,
                const Eigen::Vector2d& back_h) {
  const Eigen::Vector2d segment_h = (segment.b - segment.a).head<2>();
  return config.max_reverse_distance_m > 0.0 && waypoints.size() == 2 &&
         segment.horizontal_m > 0.05 && segment.horizontal_m <= config.max_reverse_distance_m &&
         segment_h.dot(back_h) > std::cos(M_PI / 6.0) * segment.horizontal_m &&
         std::abs(wrapAngle(yawOf(T_cur.rotation()) - yawOf(T_prev.rotation()))) < M_PI / 18.0;
}

/// Forward speed [m/s]: cruise, ramped down near the goal, reduced with the heading error (the
/// body cannot move sideways, so a large error means turning first); negative when backing off.
double forwardSpeed(const WaypointControllerConfig& config, const Segment& segment,
                    const Bearing& bearing, double heading_error, double distance_to_goal_m,
                    bool reverse, const Eigen::Vector2d& back_h) {
  double speed = config.cruise_speed_mps *
                 std::min(1.0, distance_to_goal_m / std::max(1e-6, config.slow_down_radius_m));
  if (bearing.horizontal_m > config.min_bearing_distance_m) {
    speed = heading_error > config.turn_in_place_rad
                ? config.min_speed_mps
                : speed * std::max(0.0, std::cos(heading_error));
    // Turning towards the target, the body swims along its nose, off the segment the planner
    // checked (the validator interpolates the position along it): the drift speed v sin(e) is
    // capped.
    const double sin_error = std::sin(std::min(heading_error, 0.5 * M_PI));
    if (config.max_sideslip_mps > 0.0 && sin_error * speed > config.max_sideslip_mps) {
      speed = config.max_sideslip_mps / sin_error;
    }
    speed = std::max(speed, config.min_speed_mps);
  } else {
    // No bearing: what is left is (nearly) straight above or below. Forward motion would only
    // carry the body away from it (towards whatever is ahead), so the speed fades out with the
    // horizontal distance and the heave does the rest.
    speed *= bearing.horizontal_m / config.min_bearing_distance_m;
  }
  if (reverse) {
    // Backwards along the segment, slowing down as the body leaves its line.
    // Ramped down near the goal like the forward speed, not below min_speed_mps.
    const double along = bearing.to_target_map.head<2>().dot(back_h);
    const double ramp =
        std::min(1.0, distance_to_goal_m / std::max(1e-6, config.slow_down_radius_m));
    speed = -std::max(config.min_speed_mps, config.reverse_speed_mps * ramp) *
            std::clamp(along / std::max(1e-6, bearing.horizontal_m), 0.0, 1.0);
  }
  // The body cannot climb or dive faster than max_heave_mps: on a segment steeper than 45 deg
  // a faster forward speed would carry it off the segment horizontally (in cluttered_online a
  // dive next to the X-brace flown at cruise speed swam into the brace).
  if (segment.vertical_m > 1e-6) {
    const double limit = config.max_heave_mps * segment.horizontal_m / segment.vertical_m;
    speed = std::clamp(speed, -limit, limit);
  }
  return speed;
}

/// Heave [m/s], before its clamp to max_heave_mps: PD on the depth error with the segment's
/// depth-rate feed-forward.
double heaveCommand(const WaypointControllerConfig& config, const Segment& segment,
                    const VehicleState& state, double speed, double depth_z_m) {
  const Eigen::Vector3d& a = segment.a;
  const Eigen::Vector3d& b = segment.b;
  const double segment_m = (b - a).norm();
  // Feed-forward: the segment's climb rate at this speed minus what the forward motion along the
  // (possibly pitched) body x axis already contributes.
  // The body moves along the segment at |speed|, forwards or (backing off) in reverse.
  const double climb_mps = segment_m > 1e-6 ? std::abs(speed) * (b.z() - a.z()) / segment_m : 0.0;
  const double feedforward_mps =
      climb_mps - speed * (state.T_map_body.rotation() * Eigen::Vector3d::UnitX()).z();
  return config.kp_depth * (depth_z_m - state.T_map_body.translation().z()) -
         config.kd_depth * state.velocity_map.z() + feedforward_mps;
}
}  // namespace

WaypointController::WaypointController(const WaypointControllerConfig& config) : config_(config) {}

void WaypointController::setConfig(const WaypointControllerConfig& config) { config_ = config; }

void WaypointController::setPath(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                 double stamp_s) {
  waypoints_ = waypoints_map;
  path_stamp_s_ = stamp_s;
  index_ = waypoints_.size() > 1 ? 1 : 0;
  has_previous_distance_ = false;
  hold_latched_ = false;
  state_ = waypoints_.empty() ? ControllerState::Idle : ControllerState::Following;
}

void WaypointController::refreshPath(double stamp_s) {
  if (!waypoints_.empty()) path_stamp_s_ = stamp_s;
}

void WaypointController::clearPath() {
  waypoints_.clear();
  index_ = 0;
  has_previous_distance_ = false;
  hold_latched_ = false;
  state_ = ControllerState::Idle;
}

VehicleCommand WaypointController::holdCommand(const Eigen::Isometry3d& T_map_body) const {
  VehicleCommand cmd;
  cmd.hold = true;
  cmd.forward_speed_mps = 0.0;
  cmd.heave_mps = 0.0;
  cmd.depth_z_m = T_map_body.translation().z();
  cmd.orientation_map = Eigen::Quaterniond(T_map_body.rotation()).normalized();
  return cmd;
}

ControlOutput WaypointController::update(const VehicleState& state, double now_s) {
  ControlOutput out;
  if (const std::optional<ControllerState> s = holdState(state, now_s)) {
    return hold(state.T_map_body, *s, &out);
  }
  hold_latched_ = false;
  if (advance(state.T_map_body.translation(), &out)) {
    return hold(state.T_map_body, ControllerState::GoalReached, &out);
  }
  state_ = ControllerState::Following;
  follow(state, &out);
  return out;
}

std::optional<ControllerState> WaypointController::holdState(const VehicleState& state,
                                                             double now_s) {
  if (now_s - state.stamp_s > config_.stale_odom_s) {
    // Hold the last good depth: the latched hold command keeps depth and attitude.
    if (state_ != ControllerState::GoalReached) state_ = ControllerState::StaleOdometry;
    return ControllerState::StaleOdometry;
  }
  if (state_ == ControllerState::StaleOdometry) {
    state_ = waypoints_.empty() ? ControllerState::Idle : ControllerState::Following;
    hold_latched_ = false;
    has_previous_distance_ = false;
  }
  if (waypoints_.empty()) {
    state_ = ControllerState::Idle;
    return ControllerState::Idle;
  }
  if (config_.max_path_age_s > 0.0 && now_s - path_stamp_s_ > config_.max_path_age_s) {
    // Nobody has replaced or confirmed the path for too long: the planner has stopped. Also at
    // the end of a path: online, that end (a committed part, a look) is not the goal.
    state_ = ControllerState::StalePath;
    return ControllerState::StalePath;
  }
  if (state_ == ControllerState::GoalReached) return ControllerState::GoalReached;
  if (state_ == ControllerState::StalePath) state_ = ControllerState::Following;
  return std::nullopt;
}

bool WaypointController::advance(const Eigen::Vector3d& p, ControlOutput* out) {
  const int last = static_cast<int>(waypoints_.size()) - 1;
  if ((waypoints_.back().translation() - p).norm() < config_.goal_tolerance_m) {
    // Within the goal tolerance the goal is reached whatever waypoint is current: a path
    // replanned from the vehicle's pose near the goal restarts at waypoint 1 and may never let
    // the index reach the last waypoint.
    out->waypoint_reached = true;
    index_ = last;
    has_previous_distance_ = false;
    state_ = ControllerState::GoalReached;
    return true;
  }
  // Advance over reached waypoints (several in one step if the path is dense).
  while (true) {
    const Eigen::Vector3d target = waypoints_[index_].translation();
    const double distance_m = (target - p).norm();
    const bool stopped_shrinking =
        has_previous_distance_ && distance_m > previous_distance_m_ - config_.shrink_epsilon_m;
    bool reached = false;
    if (index_ == last) {
      reached = distance_m < config_.goal_tolerance_m ||
                (distance_m < config_.d_reached_m && stopped_shrinking);
    } else {
      const Eigen::Vector3d a = waypoints_[std::max(0, index_ - 1)].translation();
      const bool passed_plane = index_ > 0 && (p - target).dot(target - a) > 0.0;
      reached = (distance_m < config_.d_reached_m && stopped_shrinking) || passed_plane;
    }
    if (!reached) {
      previous_distance_m_ = distance_m;
      has_previous_distance_ = true;
      return false;
    }
    out->waypoint_reached = true;
    has_previous_distance_ = false;
    if (index_ == last) {
      state_ = ControllerState::GoalReached;
      return true;
    }
    ++index_;
  }
}

ControlOutput WaypointController::hold(const Eigen::Isometry3d& T_map_body, ControllerState s,
                                       ControlOutput* out) {
  if (!hold_latched_) {
    hold_command_ = holdCommand(T_map_body);
    if (s == ControllerState::GoalReached && config_.hold_path_end_attitude &&
        !waypoints_.empty()) {
      // Hover in the attitude the path ends in: a look on the spot (online navigation turns
      // the camera towards unobserved water this way), the goal's attitude.
      hold_command_.orientation_map = Eigen::Quaterniond(waypoints_.back().rotation()).normalized();
    }
    hold_latched_ = true;
  }
  const Eigen::Vector3d p = T_map_body.translation();
  out->command = hold_command_;
  out->state = s;
  out->waypoint_index = index_;
  if (!waypoints_.empty()) {
    out->distance_to_goal_m = (waypoints_.back().translation() - p).norm();
    const int prev = std::max(0, index_ - 1);
    out->tracking_error_m = trackingError(p, waypoints_[prev].translation(),
                                          waypoints_[index_].translation());
  }
  return *out;
}

void WaypointController::follow(const VehicleState& state, ControlOutput* out) const {
  const Eigen::Vector3d p = state.T_map_body.translation();
  const Eigen::Isometry3d& T_prev = waypoints_[std::max(0, index_ - 1)];
  const Eigen::Isometry3d& T_cur = waypoints_[index_];
  Segment segment;
  segment.a = T_prev.translation();
  segment.b = T_cur.translation();
  const Eigen::Vector3d& a = segment.a;
  const Eigen::Vector3d& b = segment.b;
  const double progress = segmentProgress(p, a, b);

  // Paper eq. 3: desired depth interpolated between the previous and the current waypoint. A
  // steep segment (more vertical than horizontal: a dive, a climb, a heave escape) is flown
  // with the forward speed limited to what the heave can follow (forwardSpeed), so there is
  // little forward progress to interpolate with: its target depth is the waypoint's.
  segment.horizontal_m = (b - a).head<2>().norm();
  segment.vertical_m = std::abs(b.z() - a.z());
  const bool steep_segment = segment.vertical_m > segment.horizontal_m;
  const double depth_z_m = steep_segment ? b.z() : a.z() + progress * (b.z() - a.z());

  // Orientation: yaw towards the bearing target; roll/pitch from the path (slerp) if enabled.
  const Eigen::Quaterniond q_path =
      Eigen::Quaterniond(T_prev.rotation()).slerp(progress, Eigen::Quaterniond(T_cur.rotation()));
  const Bearing bearing = bearingFrom(p, waypoints_, index_, config_.min_bearing_distance_m);
  const double body_yaw = yawOf(state.T_map_body.rotation());
  const Eigen::Vector2d back_h(-std::cos(body_yaw), -std::sin(body_yaw));
  const bool reverse = backingOff(config_, waypoints_, T_prev, T_cur, segment, back_h);
  const double yaw = reverse ? yawOf(T_cur.rotation())
                     : bearing.horizontal_m > config_.min_bearing_distance_m
                         ? std::atan2(bearing.to_target_map.y(), bearing.to_target_map.x())
                         : yawOf(q_path.toRotationMatrix());
  Eigen::Vector2d roll_pitch = Eigen::Vector2d::Zero();
  if (config_.follow_path_attitude) {
    const double limit = std::max(0.0, config_.max_path_tilt_rad);
    roll_pitch = rollPitchOf(q_path.toRotationMatrix()).cwiseMax(-limit).cwiseMin(limit);
  }
  const Eigen::Quaterniond q_des =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(roll_pitch.y(), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(roll_pitch.x(), Eigen::Vector3d::UnitX());

  const double distance_to_goal_m = (waypoints_.back().translation() - p).norm();
  const double heading_error = std::abs(wrapAngle(yaw - body_yaw));
  const double speed = forwardSpeed(config_, segment, bearing, heading_error, distance_to_goal_m,
                                    reverse, back_h);
  const double heave = heaveCommand(config_, segment, state, speed, depth_z_m);

  out->command.forward_speed_mps = speed;
  out->command.heave_mps = std::clamp(heave, -config_.max_heave_mps, config_.max_heave_mps);
  out->command.depth_z_m = depth_z_m;
  out->command.orientation_map = q_des.normalized();
  out->command.hold = false;
  out->state = state_;
  out->waypoint_index = index_;
  out->distance_to_goal_m = distance_to_goal_m;
  out->tracking_error_m = trackingError(p, a, b);
  out->progress = progress;
}

}  // namespace aquanav
