/**
 * @file replanner.cpp
 * @brief Replanning policy of online navigation (see replanner.h).
 */
#include "aquanav_core/planning/replanner.h"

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

double Replanner::requiredClearance(double d_min_m, double start_clearance_m) const {
  if (!(start_clearance_m < d_min_m)) return d_min_m;  // NaN or enough room: D_min
  // Never demand more than the start keeps (the plan could not start), nor more than needed.
  const double floor_m = std::min(config_.min_escape_clearance_m, 0.5 * start_clearance_m);
  return std::max({floor_m, start_clearance_m - config_.escape_margin_m, 0.0});
}

}  // namespace aquanav
