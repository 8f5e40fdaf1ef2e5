#include "aquanav_core/planning/escape.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace aquanav {

void validate(const EscapeConfig& config) {
  auto non_negative = [](double v, const char* field) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("EscapeConfig.") + field + ": must be >= 0 and finite");
    }
  };
  non_negative(config.escape_margin_m, "escape_margin_m");
  non_negative(config.escape_dip_length_m, "escape_dip_length_m");
  non_negative(config.min_escape_clearance_m, "min_escape_clearance_m");
  non_negative(config.escape_relatch_hold_s, "escape_relatch_hold_s");
  if (config.escape_max_corrections < 0) {
    throw std::invalid_argument("EscapeConfig.escape_max_corrections: must be >= 0");
  }
}

std::vector<Eigen::Isometry3d> remainingPath(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                             const Eigen::Isometry3d& T_map_body) {
  std::vector<Eigen::Isometry3d> rest{T_map_body};
  if (waypoints_map.empty()) return rest;
  if (waypoints_map.size() < 2) {
    rest.push_back(waypoints_map.back());
    return rest;
  }
  const Eigen::Vector3d p = T_map_body.translation();
  std::size_t best_segment = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < waypoints_map.size(); ++i) {
    const Eigen::Vector3d a = waypoints_map[i].translation();
    const Eigen::Vector3d ab = waypoints_map[i + 1].translation() - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 1e-12 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + s * ab - p).norm();
    if (d <= best_distance + 1e-9) {  // ties: the later segment
      best_distance = d;
      best_segment = i;
    }
  }
  for (std::size_t i = best_segment + 1; i < waypoints_map.size(); ++i) {
    // Skip a waypoint the vehicle is already on (a zero-length first segment).
    if (i == best_segment + 1 && i + 1 < waypoints_map.size() &&
        (waypoints_map[i].translation() - p).norm() < 1e-6) {
      continue;
    }
    rest.push_back(waypoints_map[i]);
  }
  return rest;
}

namespace {
/// T turned about the map z axis so that its x axis faces the horizontal direction d.
Eigen::Isometry3d facing(const Eigen::Isometry3d& T, const Eigen::Vector2d& d) {
  const Eigen::Vector3d x = T.rotation() * Eigen::Vector3d::UnitX();
  const double yaw_now = std::atan2(x.y(), x.x());
  const double yaw_to = std::atan2(d.y(), d.x());
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::AngleAxisd(yaw_to - yaw_now, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 T.rotation();
  return out;
}
}  // namespace

std::vector<Eigen::Isometry3d> headingAttitudes(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                                double min_bearing_distance_m) {
  const auto& wps = waypoints_map;
  if (wps.size() < 2) return wps;
  // The controller's bearing from `from`: towards the first waypoint from index k on at least
  // min_bearing_distance_m away horizontally (its look-ahead); none: no bearing.
  auto bearing = [&](const Eigen::Vector3d& from, std::size_t k) -> std::optional<Eigen::Vector2d> {
    for (; k < wps.size(); ++k) {
      const Eigen::Vector2d d = (wps[k].translation() - from).head<2>();
      if (d.norm() >= min_bearing_distance_m) return d;
    }
    return std::nullopt;
  };
  std::vector<Eigen::Isometry3d> out{wps[0]};
  if (const auto d = bearing(wps[0].translation(), 1)) {
    out.push_back(facing(wps[0], *d));  // the turn on the spot towards the first bearing
  }
  for (std::size_t i = 1; i < wps.size(); ++i) {
    // Arriving at pose i the body faces its bearing from the previous waypoint, else keeps the
    // path's yaw.
    const auto d = bearing(wps[i - 1].translation(), i);
    out.push_back(d ? facing(wps[i], *d) : wps[i]);
  }
  return out;
}

double escapeClearance(const EscapeConfig& config, double d_min_m, double start_clearance_m) {
  if (!(start_clearance_m < d_min_m)) return d_min_m;  // NaN or enough room: D_min
  // Touching (or inside) the map: no path could keep 0 from its very start, so demand what the
  // start keeps minus the margin; checkEscapePath() then allows nothing closer than the start
  // after the dip, i.e. only moving away.
  if (!(start_clearance_m > 0.0)) return start_clearance_m - config.escape_margin_m;
  // Never demand more than the start keeps (the plan could not start), nor more than needed;
  // turning the 0.65 m body on the spot swings a corner up to 0.07 m towards a wall it faces.
  const double floor_m = std::min(config.min_escape_clearance_m, 0.5 * start_clearance_m);
  return std::max({floor_m, start_clearance_m - config.escape_margin_m, 0.0});
}

ValidationResult checkEscapePath(const PathValidator& validator,
                                 const std::vector<Eigen::Isometry3d>& waypoints_map,
                                 double d_min_m, double first_m, double start_clearance_m,
                                 const EscapeConfig& config, double tolerance_m) {
  const auto& wps = waypoints_map;
  if (wps.size() < 2 || !(first_m < d_min_m)) return validator.validate(wps, d_min_m, tolerance_m);
  // After the dip: never closer than the start is now.
  const double after_m = std::min(d_min_m, std::max(first_m, start_clearance_m));
  // Split at escape_dip_length_m of arc length: head = wps[0 .. i-1] + split pose, tail = split
  // pose + wps[i ..].
  std::vector<Eigen::Isometry3d> head{wps[0]};
  std::vector<Eigen::Isometry3d> tail;
  std::size_t tail_first = wps.size();  // index in wps of the tail's second pose
  double s_m = 0.0;
  for (std::size_t i = 1; i < wps.size(); ++i) {
    const double len_m = (wps[i].translation() - wps[i - 1].translation()).norm();
    if (len_m > 0.0 && s_m + len_m > config.escape_dip_length_m) {
      const double f = std::clamp((config.escape_dip_length_m - s_m) / len_m, 0.0, 1.0);
      const Eigen::Isometry3d T_split = interpolatePose(wps[i - 1], wps[i], f);
      head.push_back(T_split);
      tail.push_back(T_split);
      tail_first = i;
      break;
    }
    head.push_back(wps[i]);
    s_m += len_m;
  }
  if (head.size() < 2) head.push_back(wps[0]);  // a zero dip: the start pose only
  ValidationResult first = validator.validate(head, first_m, tolerance_m);
  if (tail_first >= wps.size()) return first;  // the whole path is within the dip
  // Head segment k is wps segment k, except its last one (up to the split pose), which is part
  // of wps segment tail_first - 1.
  if (first.worst_segment >= 0) {
    first.worst_segment = std::min(first.worst_segment, static_cast<int>(tail_first) - 1);
  }
  if (!first.valid) return first;
  tail.insert(tail.end(), wps.begin() + static_cast<std::ptrdiff_t>(tail_first), wps.end());
  ValidationResult rest = validator.validate(tail, after_m, tolerance_m);
  if (rest.worst_segment >= 0) rest.worst_segment += static_cast<int>(tail_first) - 1;
  // The worst point's fields (clearance, segment, position, obstacle) from the part that has
  // it; validity and reason from the tail (the head passed), the highest body point of both.
  ValidationResult out = first.min_clearance_m < rest.min_clearance_m ? first : rest;
  out.valid = rest.valid;
  out.reason = rest.reason;
  out.max_body_z = std::max(rest.max_body_z, first.max_body_z);
  return out;
}

}  // namespace aquanav
