/**
 * @file replanner.cpp
 * @brief Replanning policy of online navigation (see replanner.h).
 */
#include "aquanav_core/planning/replanner.h"

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace aquanav {

const char* replanReasonName(ReplanReason reason) {
  switch (reason) {
    case ReplanReason::None: return "none";
    case ReplanReason::NewGoal: return "new_goal";
    case ReplanReason::Periodic: return "periodic";
    case ReplanReason::ClearanceLoss: return "clearance_loss";
    case ReplanReason::NoPath: return "no_path";
  }
  return "unknown";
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

Replanner::Replanner(const ReplannerConfig& config) : config_(config) {
  if (!(config.replan_period_s > 0.0) || !std::isfinite(config.replan_period_s)) {
    throw std::invalid_argument("ReplannerConfig.replan_period_s: must be > 0 and finite");
  }
  if (!(config.goal_hold_distance_m >= 0.0) || !std::isfinite(config.goal_hold_distance_m)) {
    throw std::invalid_argument("ReplannerConfig.goal_hold_distance_m: must be >= 0 and finite");
  }
  if (!(config.escape_margin_m >= 0.0) || !std::isfinite(config.escape_margin_m)) {
    throw std::invalid_argument("ReplannerConfig.escape_margin_m: must be >= 0 and finite");
  }
  if (!(config.min_escape_clearance_m >= 0.0) || !std::isfinite(config.min_escape_clearance_m)) {
    throw std::invalid_argument("ReplannerConfig.min_escape_clearance_m: must be >= 0 and finite");
  }
  if (!(config.escape_heave_m >= 0.0) || !std::isfinite(config.escape_heave_m)) {
    throw std::invalid_argument("ReplannerConfig.escape_heave_m: must be >= 0 and finite");
  }
  if (!(config.escape_min_gain_m > 0.0) || !std::isfinite(config.escape_min_gain_m)) {
    throw std::invalid_argument("ReplannerConfig.escape_min_gain_m: must be > 0 and finite");
  }
  if (!(config.escape_swim_m >= 0.0) || !std::isfinite(config.escape_swim_m)) {
    throw std::invalid_argument("ReplannerConfig.escape_swim_m: must be >= 0 and finite");
  }
  if (!(config.escape_dip_length_m >= 0.0) || !std::isfinite(config.escape_dip_length_m)) {
    throw std::invalid_argument("ReplannerConfig.escape_dip_length_m: must be >= 0 and finite");
  }
  if (config.escape_max_corrections < 0) {
    throw std::invalid_argument("ReplannerConfig.escape_max_corrections: must be >= 0");
  }
  if (!(config.give_way_margin_m >= 0.0) || !std::isfinite(config.give_way_margin_m)) {
    throw std::invalid_argument("ReplannerConfig.give_way_margin_m: must be >= 0 and finite");
  }
  if (!(config.give_way_max_heave_m >= 0.0) || !std::isfinite(config.give_way_max_heave_m)) {
    throw std::invalid_argument("ReplannerConfig.give_way_max_heave_m: must be >= 0 and finite");
  }
}

GiveWay giveWayToMovers(const CollisionWorld& movers_world, double movers_low_z_m,
                        const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& body_size_m,
                        double d_min_m, const ReplannerConfig& config) {
  GiveWay g;
  if (movers_world.numObstacles() == 0 || !T_map_body.matrix().allFinite()) return g;
  g.mover_clearance_m = movers_world.bodyDistance(T_map_body).distance_m;
  g.needed = g.mover_clearance_m < d_min_m;  // false for NaN
  if (!g.needed) return g;
  // The body's highest corner (any attitude, so that a pitched or rolled body clears too): the
  // box's support along map z.
  const double top_z = T_map_body.translation().z() +
                       0.5 * T_map_body.linear().row(2).cwiseAbs().dot(body_size_m.transpose());
  const double needed_m = top_z - (movers_low_z_m - d_min_m) + config.give_way_margin_m;
  g.heave_m = std::isfinite(needed_m)
                  ? std::clamp(needed_m, config.escape_heave_m,
                               std::max(config.escape_heave_m, config.give_way_max_heave_m))
                  : config.escape_heave_m;
  return g;
}

void Replanner::setGoal(const Eigen::Vector3d& goal_position_map) {
  has_goal_ = true;
  goal_map_ = goal_position_map;
  has_path_ = false;
  path_valid_ = true;
  planned_once_ = false;
  path_map_.clear();
}

void Replanner::clearGoal() {
  has_goal_ = false;
  has_path_ = false;
  path_valid_ = true;
  planned_once_ = false;
  path_map_.clear();
}

ReplanReason Replanner::decide(double now_s, const Eigen::Vector3d& position_map) const {
  if (!has_goal_) return ReplanReason::None;
  if (!planned_once_) return ReplanReason::NewGoal;
  const bool due = now_s >= next_due_s_ - 1e-9 ||
                   now_s < last_plan_s_;  // time went backwards (sim restart): plan
  if (has_path_ && !path_valid_) return ReplanReason::ClearanceLoss;
  if (!has_path_) return due ? ReplanReason::NoPath : ReplanReason::None;
  if (!due) return ReplanReason::None;
  if ((position_map - goal_map_).norm() < config_.goal_hold_distance_m) return ReplanReason::None;
  return ReplanReason::Periodic;
}

void Replanner::noteSnapshotCheck(double clearance_m, double d_min_m) {
  if (!has_path_) return;
  if (!(clearance_m >= d_min_m)) path_valid_ = false;  // NaN counts as invalid
}

void Replanner::notePlanned(double now_s, bool success,
                            const std::vector<Eigen::Isometry3d>& path_map) {
  // Fixed-rate schedule: the next periodic slot is one period after the slot just served, not
  // after the (polled, hence late) decision time - otherwise every poll delay lengthens the
  // period and 10 Hz drifts to ~9.5 Hz. An off-schedule plan (clearance loss before the slot)
  // keeps the slot; a plan more than a period late (or after time went backwards) restarts it.
  const double period_s = config_.replan_period_s;
  if (!planned_once_ || now_s < last_plan_s_ || now_s >= next_due_s_ + period_s) {
    next_due_s_ = now_s + period_s;
  } else if (now_s >= next_due_s_ - 1e-9) {
    next_due_s_ += period_s;
  }
  planned_once_ = true;
  last_plan_s_ = now_s;
  if (success && !path_map.empty()) {
    path_map_ = path_map;
    has_path_ = true;
    path_valid_ = true;
  }
}

std::vector<Eigen::Isometry3d> Replanner::warmStart(const Eigen::Isometry3d& T_map_body) const {
  if (!has_path_ || path_map_.size() < 2) return {};
  return remainingPath(path_map_, T_map_body);
}

namespace {

/// The escape rule's clearance for a start keeping start_clearance_m < D_min [m] (shared by
/// Replanner::requiredClearance and swimEscape()).
double escapeClearance(const ReplannerConfig& config, double start_clearance_m) {
  // Touching (or inside) the map: no path could keep 0 from its very start, so demand what the
  // start keeps minus the margin; checkEscapePath() then allows nothing closer than the start
  // after the dip, i.e. only moving away (measured in the CI run of 2026-12-19: in contact with
  // pillar_1, every escape refused for 175 s while this was clamped at 0).
  if (!(start_clearance_m > 0.0)) return start_clearance_m - config.escape_margin_m;
  // Never demand more than the start keeps (the plan could not start), nor more than needed;
  // turning the 0.65 m body on the spot swings a corner up to 0.07 m towards a wall it faces.
  const double floor_m = std::min(config.min_escape_clearance_m, 0.5 * start_clearance_m);
  return std::max({floor_m, start_clearance_m - config.escape_margin_m, 0.0});
}

}  // namespace

double Replanner::requiredClearance(double d_min_m, double start_clearance_m) const {
  if (!(start_clearance_m < d_min_m)) return d_min_m;  // NaN or enough room: D_min
  return escapeClearance(config_, start_clearance_m);
}

ValidationResult checkEscapePath(const PathValidator& validator,
                                 const std::vector<Eigen::Isometry3d>& waypoints_map,
                                 double d_min_m, double first_m, double start_clearance_m,
                                 const ReplannerConfig& config, double tolerance_m) {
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

std::vector<Eigen::Isometry3d> verticalEscape(const CollisionWorld& world,
                                              const PathValidator& validator,
                                              const Eigen::Isometry3d& T_map_body,
                                              const ReplannerConfig& config, double tolerance_m,
                                              double* end_clearance_m) {
  if (end_clearance_m) *end_clearance_m = std::numeric_limits<double>::quiet_NaN();
  if (!(config.escape_heave_m > 0.0) || !T_map_body.matrix().allFinite()) return {};
  const double start_m = world.bodyDistance(T_map_body).distance_m;
  if (std::isnan(start_m)) return {};
  // Down only: the camera, tilted 40 deg down, has looked at the water below and ahead, never
  // at the water above (measured: an escape upwards in cluttered_online rose into the unseen
  // upper arm of the X, -0.15 m true clearance).
  {
    for (const double fraction : {1.0, 0.5}) {
      Eigen::Isometry3d T_end = T_map_body;
      T_end.translation().z() -= fraction * config.escape_heave_m;
      const double end_m = world.bodyDistance(T_end).distance_m;
      if (!(end_m >= start_m + config.escape_min_gain_m)) continue;
      // Never closer than now along the way (the validator bounds the swept body to within 1 cm
      // and checks bounds and the surface).
      if (!validator.validate({T_map_body, T_end}, start_m, tolerance_m).valid) continue;
      if (end_clearance_m) *end_clearance_m = end_m;
      return {T_map_body, T_end};
    }
  }
  return {};
}

ObservedSpace::ObservedSpace(const ObservedSpaceConfig& config) : config_(config) {
  if (!(config.voxel_m > 0.0) || !std::isfinite(config.voxel_m)) {
    throw std::invalid_argument("ObservedSpaceConfig.voxel_m: must be > 0 and finite");
  }
  if (!(config.hfov_rad > 0.0 && config.hfov_rad < M_PI)) {
    throw std::invalid_argument("ObservedSpaceConfig.hfov_rad: must be in (0, pi)");
  }
  if (!(config.vfov_rad > 0.0 && config.vfov_rad < M_PI)) {
    throw std::invalid_argument("ObservedSpaceConfig.vfov_rad: must be in (0, pi)");
  }
  if (!(config.range_m > 0.0) || !std::isfinite(config.range_m)) {
    throw std::invalid_argument("ObservedSpaceConfig.range_m: must be > 0 and finite");
  }
}

std::uint64_t ObservedSpace::key(long ix, long iy, long iz) const {
  // 21 bits per axis (+-2^20 voxels: +-262 km at 0.25 m).
  constexpr long kOffset = 1L << 20;
  constexpr std::uint64_t kMask = (1ULL << 21) - 1;
  return ((static_cast<std::uint64_t>(ix + kOffset) & kMask) << 42) |
         ((static_cast<std::uint64_t>(iy + kOffset) & kMask) << 21) |
         (static_cast<std::uint64_t>(iz + kOffset) & kMask);
}

long ObservedSpace::index(double coordinate_m) const {
  return static_cast<long>(std::floor(coordinate_m / config_.voxel_m));
}

std::uint64_t ObservedSpace::key(const Eigen::Vector3d& p_map) const {
  return key(index(p_map.x()), index(p_map.y()), index(p_map.z()));
}

void ObservedSpace::addView(const Eigen::Isometry3d& T_map_camera) {
  const double tx = std::tan(0.5 * config_.hfov_rad), ty = std::tan(0.5 * config_.vfov_rad);
  const double r = config_.range_m, v = config_.voxel_m;
  // Bounding box of the frustum clipped at range r: the apex and a 9 x 9 grid of directions at
  // range r (the sphere between grid directions bulges < 0.02 r), padded by a voxel.
  Eigen::AlignedBox3d box;
  box.extend(T_map_camera.translation());
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 8; ++j) {
      const Eigen::Vector3d d(tx * (i / 4.0 - 1.0), ty * (j / 4.0 - 1.0), 1.0);
      box.extend(T_map_camera * Eigen::Vector3d(d.normalized() * r));
    }
  }
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(v + 0.02 * r);
  box = Eigen::AlignedBox3d(box.min() - pad, box.max() + pad);
  const Eigen::Isometry3d T_camera_map = T_map_camera.inverse();
  const Eigen::Vector3d lo = box.min(), hi = box.max();
  for (long ix = index(lo.x()); ix <= index(hi.x()); ++ix) {
    for (long iy = index(lo.y()); iy <= index(hi.y()); ++iy) {
      for (long iz = index(lo.z()); iz <= index(hi.z()); ++iz) {
        const Eigen::Vector3d c((ix + 0.5) * v, (iy + 0.5) * v, (iz + 0.5) * v);
        const Eigen::Vector3d p = T_camera_map * c;
        if (p.z() <= 0.0 || p.squaredNorm() > r * r) continue;
        if (std::abs(p.x()) > tx * p.z() || std::abs(p.y()) > ty * p.z()) continue;
        mark(ix, iy, iz);
      }
    }
  }
}

void ObservedSpace::addBox(const Eigen::Isometry3d& T_map_box, const Eigen::Vector3d& size_m) {
  const double v = config_.voxel_m;
  const Eigen::Vector3i n = (size_m / (0.5 * v)).array().ceil().cast<int>().max(1);
  for (int i = 0; i <= n.x(); ++i) {
    for (int j = 0; j <= n.y(); ++j) {
      for (int k = 0; k <= n.z(); ++k) {
        const Eigen::Vector3d local(size_m.x() * (static_cast<double>(i) / n.x() - 0.5),
                                    size_m.y() * (static_cast<double>(j) / n.y() - 0.5),
                                    size_m.z() * (static_cast<double>(k) / n.z() - 0.5));
        voxels_.insert(key(T_map_box * local));
      }
    }
  }
}

bool ObservedSpace::observed(const Eigen::Vector3d& p_map) const {
  return voxels_.count(key(p_map)) > 0;
}

bool ObservedSpace::observedAbove(const Eigen::Vector3d& p_map, double height_m) const {
  const long ix = index(p_map.x()), iy = index(p_map.y());
  const long top = index(p_map.z() + height_m);
  for (long k = index(p_map.z()) + 1; k <= top; ++k) {
    if (voxels_.count(key(ix, iy, k)) == 0) return false;
  }
  return true;
}

std::vector<Eigen::Vector3d> extrudeIntoUnobserved(const std::vector<Eigen::Vector3d>& vertices_map,
                                                   const ObservedSpace& observed,
                                                   double max_height_m, double top_band_m,
                                                   double required_m, double* lifted_m) {
  if (lifted_m) *lifted_m = 0.0;
  if (vertices_map.empty() || !(max_height_m > 0.0)) return vertices_map;
  double top_z = -std::numeric_limits<double>::infinity();
  for (const auto& p : vertices_map) top_z = std::max(top_z, p.z());
  std::vector<Eigen::Vector3d> out = vertices_map;
  double largest_m = 0.0;
  for (const auto& p : vertices_map) {
    if (p.z() < top_z - top_band_m) continue;
    // Seen up to the clearance a body passing over needs: a real top, nothing to add.
    if (observed.observedAbove(p, required_m)) continue;
    out.push_back(p + Eigen::Vector3d(0.0, 0.0, max_height_m));
    largest_m = max_height_m;
  }
  if (lifted_m) *lifted_m = largest_m;
  return out;
}

std::vector<Eigen::Isometry3d> swimEscape(const CollisionWorld& world,
                                          const PathValidator& validator,
                                          const Eigen::Isometry3d& T_map_body,
                                          const ReplannerConfig& config, double tolerance_m,
                                          const ObservedSpace* observed,
                                          double* end_clearance_m,
                                          double max_turn_unobserved_rad) {
  if (end_clearance_m) *end_clearance_m = std::numeric_limits<double>::quiet_NaN();
  if (!(config.escape_swim_m > 0.0) || !T_map_body.matrix().allFinite()) return {};
  const double start_m = world.bodyDistance(T_map_body).distance_m;
  if (std::isnan(start_m)) return {};
  const Eigen::Matrix3d R = T_map_body.rotation();
  const double yaw0 = std::atan2(R(1, 0), R(0, 0));
  // Along the way the body may come as close as a relaxed-clearance plan may (the escape rule of
  // Replanner::requiredClearance).
  const double required_m = escapeClearance(config, start_m);
  std::vector<Eigen::Isometry3d> best;
  double best_m = start_m + config.escape_min_gain_m;
  Eigen::Isometry3d T_level = Eigen::Isometry3d::Identity();
  T_level.translation() = T_map_body.translation();
  T_level.linear() = Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Backing off: the attitude levelled and the yaw kept, a straight swim backwards along the
  // body's -x (WaypointController swims such a segment in reverse without turning), only into
  // observed water (the body's own trail, mostly): nose-on to a vertical pillar neither heaving
  // nor turning gains anything (reproduced in cluttered_online: 0.04 m from pillar_1 for 80 s).
  bool backed_off = false;
  auto consider_back_off = [&]() {
    if (observed == nullptr) return;
    const Eigen::Vector3d back_map = -(T_level.linear() * Eigen::Vector3d::UnitX());
    for (const double fraction : {1.0, 0.5}) {
      Eigen::Isometry3d T_end = T_level;
      T_end.translation() += fraction * config.escape_swim_m * back_map;
      if (!observed->observed(T_end.translation())) continue;
      const double end_m = world.bodyDistance(T_end).distance_m;
      if (!(end_m > best_m)) continue;
      std::vector<Eigen::Isometry3d> path{T_map_body, T_end};
      if (!validator.validate(path, required_m, tolerance_m).valid) continue;
      best = std::move(path);
      best_m = end_m;
      backed_off = true;
      break;
    }
  };
  for (int k = 0; k < 12; ++k) {
    // Backing off competes after the turns of up to 60 deg made while swimming, before those on
    // the spot (ties keep the earlier candidate).
    if (k == 5) consider_back_off();
    // 0, +30, -30, +60, ..., 180 deg: the smallest turns first (ties keep the smaller turn).
    const double offset = (k == 11 ? 6 : (k + 1) / 2) * (k % 2 == 1 ? 1.0 : -1.0) * M_PI / 6.0;
    // Headings within the camera's view ahead lead into water just looked at; others only into
    // observed water (the body's own trail, or the camera's views).
    const bool ahead = std::abs(offset) <= max_turn_unobserved_rad + 1e-9;
    if (!ahead && observed == nullptr) continue;
    Eigen::Isometry3d T_turned = T_level;
    T_turned.linear() = Eigen::AngleAxisd(yaw0 + offset, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d heading_map = T_turned.linear() * Eigen::Vector3d::UnitX();
    for (const double fraction : {1.0, 0.5}) {
      Eigen::Isometry3d T_end = T_turned;
      T_end.translation() += fraction * config.escape_swim_m * heading_map;
      if (!ahead && !observed->observed(T_end.translation())) continue;
      const double end_m = world.bodyDistance(T_end).distance_m;
      // A turn on the spot swings the body's corners (by up to escape_margin_m towards what it
      // faces); backing off does not: it must be beaten by more than that.
      if (!(end_m > best_m + (backed_off ? config.escape_margin_m : 0.0))) continue;
      // A turn of up to 60 deg is flown while swimming on (the controller turns in place only
      // beyond WaypointController turn_in_place_rad, 69 deg): the body's tail swings towards a
      // wall beside it less than in a turn on the spot. Larger turns: in place, then the swim.
      const bool turn = !T_turned.linear().isApprox(T_map_body.linear(), 1e-6);
      std::vector<Eigen::Isometry3d> path{T_map_body, T_end};
      bool valid = false;
      if (!turn || std::abs(offset) <= M_PI / 3.0 + 1e-9) {
        valid = validator.validate(path, required_m, tolerance_m).valid;
      }
      if (!valid && turn) {
        path = {T_map_body, T_turned, T_end};
        valid = validator.validate(path, required_m, tolerance_m).valid;
      }
      if (!valid) continue;
      best = std::move(path);
      best_m = end_m;
      backed_off = false;
      break;  // the full length validated: its half would end closer
    }
  }
  if (!best.empty() && end_clearance_m) *end_clearance_m = best_m;
  return best;
}

}  // namespace aquanav
