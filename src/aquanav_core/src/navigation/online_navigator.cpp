#include "aquanav_core/navigation/online_navigator.h"

#include "aquanav_core/control/waypoint_controller.h"

#include "aquanav_core/collision/path_validator.h"

#include <algorithm>
#include <functional>
#include <sstream>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace aquanav {

const char* toString(NavMode mode) {
  switch (mode) {
    case NavMode::Idle: return "idle";
    case NavMode::Follow: return "follow";
    case NavMode::Look: return "look";
    case NavMode::Hold: return "hold";
    case NavMode::Reached: return "reached";
    case NavMode::Stopped: return "stopped";
  }
  return "unknown";
}

namespace {

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

double yawOf(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d x = R.col(0);
  return std::atan2(x.y(), x.x());
}

void requirePositive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("online navigator: ") + field +
                                " must be > 0 (got " + std::to_string(v) + ")");
  }
}

/// The attitudes the waypoint controller swims a path in (escape.h, headingAttitudes): an
/// escape, with centimetres to spare, is checked as swum, not as planned.
std::vector<Eigen::Isometry3d> swum(const std::vector<Eigen::Isometry3d>& path_map) {
  return headingAttitudes(path_map, WaypointControllerConfig().min_bearing_distance_m);
}

}  // namespace

CommitResult committedPrefix(const std::vector<Eigen::Isometry3d>& path_map,
                             const FreeSpaceSnapshot* free, const Eigen::Vector3d& body_size_m,
                             double margin_m, double max_length_m, double step_m,
                             double step_rad) {
  CommitResult out;
  if (path_map.empty()) return out;
  out.committed_map.push_back(path_map.front());
  if (path_map.size() < 2) {
    out.whole_path = true;
    return out;
  }
  // Exempt: the water within the grown body's reach when it turns on the spot where it is (its
  // bounding radius plus the margin). A point the moving body reaches beyond that was asked when
  // it first came within reach of a committed pose; only a start at rest cannot have done so.
  const Eigen::Vector3d start_position = path_map.front().translation();
  const double exempt_radius_m = 0.5 * body_size_m.norm() + margin_m;
  auto passes = [&](const Eigen::Isometry3d& T, Eigen::Vector3d* unknown) {
    return free == nullptr ||
           free->boxFree(T, body_size_m, margin_m, start_position, exempt_radius_m, unknown);
  };
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < path_map.size(); ++i) {
    const Eigen::Isometry3d& A = path_map[i];
    const Eigen::Isometry3d& B = path_map[i + 1];
    const double seg_m = (B.translation() - A.translation()).norm();
    const double angle = angleBetween(A.rotation(), B.rotation());
    const int n = std::max({1, static_cast<int>(std::ceil(seg_m / step_m)),
                            static_cast<int>(std::ceil(angle / step_rad))});
    const bool cut_here = length + seg_m > max_length_m;
    const double s_end = cut_here && seg_m > 0.0 ? (max_length_m - length) / seg_m : 1.0;
    Eigen::Isometry3d last_good = A;
    bool moved = false;
    for (int k = 1; k <= n; ++k) {
      const double s = std::min(s_end, static_cast<double>(k) / n);
      const Eigen::Isometry3d T = interpolatePose(A, B, s);
      Eigen::Vector3d unknown = T.translation();
      if (!passes(T, &unknown)) {
        if (moved) out.committed_map.push_back(last_good);
        out.length_m = length + seg_m * (moved ? std::max(0.0, s - 1.0 / n) : 0.0);
        out.blocked = true;
        out.first_unknown_map = unknown;
        return out;
      }
      last_good = T;
      moved = true;
      if (s >= s_end) break;
    }
    if (cut_here) {
      out.committed_map.push_back(last_good);
      out.length_m = max_length_m;
      return out;
    }
    out.committed_map.push_back(B);
    length += seg_m;
  }
  out.length_m = length;
  out.whole_path = true;
  return out;
}

Eigen::Isometry3d lookPose(const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& target_map,
                           double tilt_rad, double max_pitch_rad) {
  const Eigen::Vector3d d = target_map - T_map_body.translation();
  const double horizontal = d.head<2>().norm();
  const double yaw = horizontal > 0.2 ? std::atan2(d.y(), d.x()) : yawOf(T_map_body.rotation());
  const double elevation = std::atan2(d.z(), std::max(horizontal, 1e-9));
  // Nose up by u puts the camera axis at u - tilt above the horizon.
  const double nose_up = std::clamp(elevation + tilt_rad, -max_pitch_rad, max_pitch_rad);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = T_map_body.translation();
  // R = Rz(yaw) Ry(pitch): a positive pitch about y turns the nose down, so pitch = -nose_up.
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-nose_up, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  return T;
}

OnlineNavigator::OnlineNavigator(const Scene& base, const PlannerConfig& planner_config,
                                 const OnlineNavigatorConfig& config,
                                 const MoverTrackerConfig& mover_config)
    : config_(config), planner_config_(planner_config), movers_(mover_config) {
  requirePositive(config.replan_period_s, "replan_period_s");
  requirePositive(config.replan_time_limit_s, "replan_time_limit_s");
  requirePositive(config.commit_max_m, "commit_max_m");
  requirePositive(config.commit_step_m, "commit_step_m");
  requirePositive(config.commit_step_rad, "commit_step_rad");
  requirePositive(config.look_max_pitch_rad, "look_max_pitch_rad");
  requirePositive(config.look_settle_rad, "look_settle_rad");
  requirePositive(config.look_timeout_s, "look_timeout_s");
  requirePositive(config.goal_tolerance_m, "goal_tolerance_m");
  requirePositive(config.max_hold_s, "max_hold_s");
  if (!(config.commit_min_m >= 0.0) || config.commit_min_m > config.commit_max_m) {
    throw std::invalid_argument("online navigator: commit_min_m must be in [0, commit_max_m] (got " +
                                std::to_string(config.commit_min_m) + ")");
  }
  if (!(config.escape_commit_max_m >= config.commit_min_m) ||
      config.escape_commit_max_m > config.commit_max_m) {
    throw std::invalid_argument(
        "online navigator: escape_commit_max_m must be in [commit_min_m, commit_max_m] (got " +
        std::to_string(config.escape_commit_max_m) + ")");
  }
  if (!(config.look_dwell_s >= 0.0)) {
    throw std::invalid_argument("online navigator: look_dwell_s must be >= 0");
  }
  if (config.max_looks < 0) throw std::invalid_argument("online navigator: max_looks must be >= 0");
  if (!std::isfinite(config.free_margin_m)) {
    throw std::invalid_argument("online navigator: free_margin_m must be finite");
  }
  validate(config.escape);  // throws naming the field
  auto scene = std::make_shared<Scene>(base);
  scene->obstacles.clear();
  scene->movers.clear();
  base_ = scene;
  free_margin_m_ =
      config.free_margin_m >= 0.0 ? config.free_margin_m : 0.5 * base.vehicle_size_m.norm();
  context_ = PlanningContext{base_, std::make_shared<CollisionWorld>(*base_),
                             std::make_shared<PathValidator>(*base_)};
  makePlanner(config.planner, context_, planner_config_);  // throws on an unknown name
}

std::string OnlineNavigator::setGoal(const Eigen::Vector3d& goal_position_map,
                                     const std::optional<Eigen::Quaterniond>& goal_orientation_map) {
  if (!goal_position_map.allFinite()) return "goal: position is not finite";
  Scene query = *base_;
  query.start.position_map = goal_position_map;  // the start is checked when planning
  query.start.orientation_map = Eigen::Quaterniond::Identity();
  query.goal.position_map = goal_position_map;
  query.goal.orientation_map = goal_orientation_map;
  const std::string error = checkQuery(query, *context_.world);
  if (!error.empty()) return error;
  goal_ = goal_position_map;
  goal_orientation_ = goal_orientation_map;
  committed_map_.clear();
  optimistic_map_.clear();
  mode_ = NavMode::Hold;
  replan_now_ = true;
  looks_in_a_row_ = 0;
  hold_since_s_ = std::numeric_limits<double>::quiet_NaN();
  if (!unseen_blocks_.empty()) {
    unseen_blocks_.clear();
    rebuildWorld(Eigen::Isometry3d::Identity());
  }
  return "";
}

void OnlineNavigator::setPlannerConfig(const PlannerConfig& planner_config) {
  makePlanner(config_.planner, context_, planner_config);  // throws on a bad one
  planner_config_ = planner_config;
}

void OnlineNavigator::clearGoal() {
  goal_.reset();
  committed_map_.clear();
  optimistic_map_.clear();
  mode_ = NavMode::Idle;
}

void OnlineNavigator::setMap(const std::vector<ConvexPolytope>& polytopes,
                             std::shared_ptr<const FreeSpaceSnapshot> free, double stamp_s,
                             const Eigen::Isometry3d& T_map_body) {
  free_ = std::move(free);
  movers_.update(stamp_s, polytopes, free_);
  map_polytopes_ = polytopes;
  map_stamp_s_ = stamp_s;
  const double before_m = std::isnan(escape_reference_m_) || !context_.world
                              ? std::numeric_limits<double>::quiet_NaN()
                              : context_.world->bodyDistance(T_map_body).distance_m;
  rebuildWorld(T_map_body);
  if (!std::isnan(before_m)) {
    // The map grew onto the body: the episode's reference comes closer by as much (the body's
    // own motion never lowers it, see escapeReference).
    const double after_m = context_.world->bodyDistance(T_map_body).distance_m;
    if (std::isfinite(before_m) && std::isfinite(after_m) && after_m < before_m) {
      escape_reference_m_ -= before_m - after_m;
    }
  }
  if (committed_map_.size() >= 2 && mode_ == NavMode::Follow && !committedStillValid(T_map_body)) {
    // The map has taken the committed part's clearance: stop following it, replan now.
    ++counters_.clearance_losses;
    committed_map_.clear();
    mode_ = NavMode::Hold;
    replan_now_ = true;
  }
}

void OnlineNavigator::rebuildWorld(const Eigen::Isometry3d& T_map_body) {
  std::vector<ConvexPolytope> planned = map_polytopes_;
  std::shared_ptr<CollisionWorld> world;
  auto build = [&](std::vector<ConvexPolytope> p) {
    p.insert(p.end(), unseen_blocks_.begin(), unseen_blocks_.end());
    auto w = std::make_shared<CollisionWorld>(*base_);
    w->setMaxHullRotation(planner_config_.max_hull_rotation_rad);
    w->addPolytopes(p);
    return std::make_pair(w, p);
  };
  counters_.movers = movers_.moverCount();
  std::vector<ConvexPolytope> all;
  if (movers_.sweptMoverCount() > 0 && movers_.config().horizon_s > 0.0) {
    ++counters_.mover_snapshots;
    // Movers swept along their velocity; shortened where the body is already inside the
    // prediction (the mover heads for it), so that there is a start to move away from.
    for (double scale : {1.0, 0.5, 0.25}) {
      auto [w, p] = build(movers_.predict(map_polytopes_, scale, map_stamp_s_));
      if (w->bodyDistance(T_map_body).distance_m > 0.0) {
        world = w;
        all.swap(p);
        break;
      }
    }
  }
  if (!world) std::tie(world, all) = build(planned);
  context_ = PlanningContext{base_, world,
                             std::make_shared<PathValidator>(*base_, PathValidatorConfig(), all)};
}

bool OnlineNavigator::committedStillValid(const Eigen::Isometry3d& T_map_body) const {
  if (committed_map_.size() < 2) return false;
  const auto rest = remainingPath(committed_map_, T_map_body);
  if (rest.size() < 2) return false;
  const double body_m = context_.world->bodyDistance(T_map_body).distance_m;
  const double start_m = escapeReference(body_m);
  const double required_m = escapeHead(body_m);
  return checkEscapePath(*context_.validator,
                         required_m < planner_config_.d_min ? swum(rest) : rest,
                         planner_config_.d_min, required_m, start_m,
                         config_.escape, config_.validator_tolerance_m)
      .valid;
}

bool OnlineNavigator::inEscapeEpisode(double body_clearance_m) const {
  return body_clearance_m < planner_config_.d_min && !std::isnan(escape_reference_m_);
}

double OnlineNavigator::escapeReference(double body_clearance_m) const {
  return inEscapeEpisode(body_clearance_m) ? std::max(body_clearance_m, escape_reference_m_)
                                           : body_clearance_m;
}

double OnlineNavigator::escapeHead(double body_clearance_m) const {
  // Never more than the start keeps (else no plan could start); a body that has drifted below
  // the reference's dip may not dip further.
  return std::min(escapeClearance(config_.escape, planner_config_.d_min,
                                  escapeReference(body_clearance_m)),
                  body_clearance_m);
}

NavDecision OnlineNavigator::decision(NavMode mode, bool changed, const std::string& reason) const {
  NavDecision d;
  d.mode = mode;
  d.path_changed = changed;
  d.committed_map = committed_map_;
  d.optimistic_map = optimistic_map_;
  d.committed_length_m = pathLength(committed_map_);
  d.reason = reason;
  return d;
}

NavDecision OnlineNavigator::step(const Eigen::Isometry3d& T_map_body, double now_s) {
  if (!goal_) return decision(NavMode::Idle, false, "");
  if (!T_map_body.matrix().allFinite()) return decision(mode_, false, "pose not finite");
  if ((T_map_body.translation() - *goal_).norm() < config_.goal_tolerance_m) {
    mode_ = NavMode::Reached;
    goal_.reset();
    return decision(NavMode::Reached, false, "");
  }
  if (mode_ == NavMode::Stopped) return decision(NavMode::Stopped, false, "stopped");
  if (mode_ == NavMode::Look) {
    const bool settled = angleBetween(T_map_body.rotation(), look_pose_.rotation()) <
                         config_.look_settle_rad;
    const double elapsed = now_s - look_start_s_;
    if (!((settled && elapsed >= config_.look_dwell_s) || elapsed > config_.look_timeout_s)) {
      return decision(NavMode::Look, false, "");
    }
    replan_now_ = true;
  }
  if (!replan_now_ && now_s < next_due_s_) return decision(mode_, false, "");
  // Fixed schedule; a late step starts a new one.
  next_due_s_ = now_s >= next_due_s_ + config_.replan_period_s ? now_s + config_.replan_period_s
                                                                : next_due_s_ +
                                                                      config_.replan_period_s;
  replan_now_ = false;
  return replan(T_map_body, now_s);
}

NavDecision OnlineNavigator::replan(const Eigen::Isometry3d& T_map_body, double now_s) {
  const double d_min = planner_config_.d_min;
  const double body_m = context_.world->bodyDistance(T_map_body).distance_m;
  // An escape episode latches the clearance its rule refers to (escapeReference); setMap()
  // lowers it where the map grows onto the body.
  if (!(body_m < d_min)) {
    escape_reference_m_ = std::numeric_limits<double>::quiet_NaN();
  } else if (!inEscapeEpisode(body_m) ||
             (mode_ == NavMode::Hold && !std::isnan(hold_since_s_) &&
              now_s - hold_since_s_ >= config_.escape.escape_relatch_hold_s &&
              now_s - escape_latched_s_ >= config_.escape.escape_relatch_hold_s)) {
    escape_reference_m_ = body_m;
    escape_latched_s_ = now_s;
  } else {
    // Ratchet: the best clearance the episode has reached is its reference from now on.
    escape_reference_m_ = std::max(escape_reference_m_, body_m);
  }
  const double start_m = escapeReference(body_m);
  const double required_m = escapeHead(body_m);
  const bool escape = required_m < d_min;

  PlanResult result;
  Scene query = *base_;
  query.start.position_map = T_map_body.translation();
  query.start.orientation_map = Eigen::Quaterniond(T_map_body.rotation());
  query.goal.position_map = *goal_;
  query.goal.orientation_map = goal_orientation_;
  std::string query_error = checkQuery(query, *context_.world);
  // A start touching the map is what the escape rule handles; anything else (a goal inside a
  // hull, out of bounds) cannot be planned now.
  if (!query_error.empty() && escape && query_error.rfind("start", 0) == 0) query_error.clear();
  if (!query_error.empty()) {
    result.reason = query_error;
  } else {
    PlanRequest request;
    request.start_map = T_map_body;
    request.goal_position_map = *goal_;
    request.goal_orientation_map = goal_orientation_;
    request.time_limit_s = config_.replan_time_limit_s;
    request.seed = seed_++;
    const auto rest = remainingPath(optimistic_map_, T_map_body);
    if (rest.size() >= 2) request.initial_guess_map = rest;
    PlannerConfig pc = planner_config_;
    if (config_.look_ahead_coeff > 0.0) {
      pc.visibility_coeff = config_.look_ahead_coeff;
      pc.visibility_tilt_deg = config_.camera_tilt_rad * 180.0 / M_PI;
      pc.visibility_max_pitch_deg = config_.look_max_pitch_rad * 180.0 / M_PI;
    }
    if (escape) pc.max_corrections = std::min(pc.max_corrections, config_.escape.escape_max_corrections);
    try {
      result = makePlanner(config_.planner, context_, pc)->plan(request);
    } catch (const std::exception& e) {
      result.success = false;
      result.reason = std::string("planner error: ") + e.what();
    }
    if (escape && result.waypoints_map.size() >= 2) {
      const auto check = checkEscapePath(*context_.validator, swum(result.waypoints_map), d_min,
                                         required_m, start_m, config_.escape,
                                         config_.validator_tolerance_m);
      result.success = check.valid;
      result.min_clearance_m = check.min_clearance_m;
      result.reason = check.valid ? "" : "escape rejected: " + check.reason;
    }
  }
  ++counters_.plans;
  NavDecision out;
  if (!result.success) {
    ++counters_.plan_failures;
    if (mode_ == NavMode::Follow && committedStillValid(T_map_body)) {
      out = decision(NavMode::Follow, false, "plan failed (" + result.reason +
                                                 "): following the committed part");
    } else {
      committed_map_.clear();
      const bool changed = mode_ != NavMode::Hold;
      if (changed || std::isnan(hold_since_s_)) hold_since_s_ = now_s;
      mode_ = NavMode::Hold;
      out = decision(NavMode::Hold, changed, "no plan: " + result.reason);
      if (now_s - hold_since_s_ > config_.max_hold_s) {
        mode_ = NavMode::Stopped;
        out = decision(NavMode::Stopped, true,
                       "no plan for " + std::to_string(static_cast<int>(config_.max_hold_s)) +
                           " s: " + result.reason);
      }
    }
    out.planned = true;
    out.plan = result;
    return out;
  }
  hold_since_s_ = std::numeric_limits<double>::quiet_NaN();
  optimistic_map_ = result.waypoints_map;
  const CommitResult commit = committedPrefix(
      optimistic_map_, config_.commit_observed_free ? free_.get() : nullptr,
      base_->vehicle_size_m, free_margin_m_,
      escape ? config_.escape_commit_max_m
             : (config_.commit_observed_free ? config_.commit_max_m
                                             : std::numeric_limits<double>::infinity()),
      config_.commit_step_m, config_.commit_step_rad);
  if (commit.whole_path || commit.length_m >= config_.commit_min_m) {
    committed_map_ = commit.committed_map;
    mode_ = NavMode::Follow;
    looks_in_a_row_ = 0;
    out = decision(NavMode::Follow, true, "");
  } else {
    ++counters_.commits_refused;
    const double rest_m = pathLength(remainingPath(committed_map_, T_map_body));
    if (mode_ == NavMode::Follow && rest_m >= config_.commit_min_m &&
        committedStillValid(T_map_body)) {
      out = decision(NavMode::Follow, false, "commit refused: following the committed part");
    } else {
      out = startLook(T_map_body, commit.first_unknown_map, now_s,
                      "unobserved water ahead at (" +
                          std::to_string(commit.first_unknown_map.x()).substr(0, 6) + ", " +
                          std::to_string(commit.first_unknown_map.y()).substr(0, 6) + ", " +
                          std::to_string(commit.first_unknown_map.z()).substr(0, 6) + ")");
    }
  }
  out.planned = true;
  out.plan = result;
  return out;
}

NavDecision OnlineNavigator::startLook(const Eigen::Isometry3d& T_map_body,
                                       const Eigen::Vector3d& target_map, double now_s,
                                       const std::string& why) {
  ++looks_in_a_row_;
  if (looks_in_a_row_ > config_.max_looks) {
    mode_ = NavMode::Stopped;
    committed_map_.clear();
    return decision(NavMode::Stopped, true,
                    "no observed-free way after " + std::to_string(config_.max_looks) +
                        " looks: " + why);
  }
  ++counters_.looks;
  if (looks_in_a_row_ >= 2 && unseen_blocks_.size() < kMaxUnseenBlocks) {
    // The last look did not reveal it: water that stays unobserved from here is planned around
    // (a small block there), so that the next optimistic plan tries another way.
    const double h = 0.5 * (free_ ? free_->resolution() : 0.2);
    ConvexPolytope block;
    block.name = "unseen water";
    for (int i = 0; i < 8; ++i) {
      block.vertices_map.push_back(target_map + Eigen::Vector3d(i & 1 ? h : -h, i & 2 ? h : -h,
                                                                i & 4 ? h : -h));
    }
    unseen_blocks_.push_back(std::move(block));
    rebuildWorld(T_map_body);
  }
  // Looks in turn: at the unobserved water, then higher, then to either side of it.
  const Eigen::Vector3d d = target_map - T_map_body.translation();
  const double range = std::max(1.0, d.norm());
  const double yaw = std::atan2(d.y(), d.x());
  const double side = 60.0 * M_PI / 180.0;
  std::vector<Eigen::Vector3d> targets{
      target_map, target_map + Eigen::Vector3d(0, 0, 0.5 * range),
      T_map_body.translation() + range * Eigen::Vector3d(std::cos(yaw - side), std::sin(yaw - side), d.z() / range),
      T_map_body.translation() + range * Eigen::Vector3d(std::cos(yaw + side), std::sin(yaw + side), d.z() / range)};
  const double body_m = context_.world->bodyDistance(T_map_body).distance_m;
  const double start_m = escapeReference(body_m);
  const double required_m = escapeHead(body_m);
  const std::size_t first = static_cast<std::size_t>(looks_in_a_row_ - 1) % targets.size();
  for (std::size_t j = 0; j < targets.size(); ++j) {
    const Eigen::Isometry3d T_look =
        lookPose(T_map_body, targets[(first + j) % targets.size()], config_.camera_tilt_rad,
                 config_.look_max_pitch_rad);
    const std::vector<Eigen::Isometry3d> turn{T_map_body, T_look};
    if (checkEscapePath(*context_.validator, turn, planner_config_.d_min, required_m, start_m,
                        config_.escape, config_.validator_tolerance_m)
            .valid) {
      look_pose_ = T_look;
      look_start_s_ = now_s;
      mode_ = NavMode::Look;
      committed_map_ = turn;
      return decision(NavMode::Look, true, why);
    }
  }
  committed_map_.clear();
  mode_ = NavMode::Hold;
  return decision(NavMode::Hold, true, "no clear look: " + why);
}

}  // namespace aquanav

namespace aquanav {

namespace {

// The one table of online navigator parameters: names, units, meanings and allowed ranges.
// Angles are given in degrees, the replanning period as a rate; the escape fields keep the
// names of EscapeConfig.
const ParamTable<OnlineNavigatorConfig>& navParams() {
  constexpr double kDeg = M_PI / 180.0;
  using C = OnlineNavigatorConfig;
  using R = ParamRange;
  auto escape = [](double EscapeConfig::*m) {
    return [m](auto& c) -> auto& { return c.escape.*m; };
  };
  static const ParamTable<C> params =
      ParamTable<C>("online navigator")
          .text("planner", &C::planner, "planner run at every replan")
          .custom("replan_rate_hz", "Hz", "fixed-rate replanning while a goal is active",
                  R::above(0), [](const C& c) { return 1.0 / c.replan_period_s; },
                  [](C& c, double hz) { c.replan_period_s = 1.0 / hz; })
          .real("replan_time_limit_s", &C::replan_time_limit_s, "s",
                "planning time limit of one replan", R::above(0))
          .boolean("commit_observed_free", &C::commit_observed_free,
                   "commit only to observed-free water; false = unknown counts as free everywhere")
          .real("free_margin_m", &C::free_margin_m, "m",
                "observed-free water required around the body along the committed part; < 0 = "
                "the body's bounding radius")
          .real("commit_max_m", &C::commit_max_m, "m", "longest committed part", R::above(0))
          .real("commit_min_m", &C::commit_min_m, "m",
                "shortest committed part worth taking (else keep or look); at most commit_max_m",
                R::atLeast(0))
          .real("escape_commit_max_m", &C::escape_commit_max_m, "m",
                "longest committed part while closer than d_min to the map (slow: the controller "
                "slows towards a path's end); in [commit_min_m, commit_max_m]",
                R::above(0))
          .real("commit_step_m", &C::commit_step_m, "m", "arc-length step of the free-space check",
                R::above(0))
          .real("commit_step_deg", &C::commit_step_rad, "deg",
                "rotation step of the free-space check", R::above(0), kDeg)
          .real("camera_tilt_deg", &C::camera_tilt_rad, "deg",
                "camera tilt below the body x axis", R::between(-90, 90), kDeg)
          .real("look_max_pitch_deg", &C::look_max_pitch_rad, "deg", "largest pitch of a look",
                R::interval(0, true, 90, false), kDeg)
          .real("look_ahead_coeff", &C::look_ahead_coeff, "",
                "weight of the planner's visibility term in online plans (the next segment in "
                "the camera's view); 0 = the planner's visibility_coeff", R::atLeast(0))
          .real("look_settle_deg", &C::look_settle_rad, "deg",
                "a look is settled within this of its attitude", R::above(0), kDeg)
          .real("look_dwell_s", &C::look_dwell_s, "s", "a settled look lasts at least this long",
                R::atLeast(0))
          .real("look_timeout_s", &C::look_timeout_s, "s",
                "a look not settled after this long is given up", R::above(0))
          .integer("max_looks", &C::max_looks, "",
                   "looks in a row without a commit before stopping for good", R::atLeast(0))
          .real("max_hold_s", &C::max_hold_s, "s",
                "hovering without a valid plan this long stops for good", R::above(0))
          .real("goal_tolerance_m", &C::goal_tolerance_m, "m", "goal reached within this distance",
                R::above(0))
          .real("validator_tolerance_m", &C::validator_tolerance_m, "m",
                "the validator's tolerance on d_min", R::atLeast(0))
          .real("escape_margin_m", escape(&EscapeConfig::escape_margin_m), "m",
                "start closer than d_min: demand its clearance minus this", R::atLeast(0))
          .real("escape_dip_length_m", escape(&EscapeConfig::escape_dip_length_m), "m",
                "that relaxed clearance holds over this first arc length", R::atLeast(0))
          .real("min_escape_clearance_m", escape(&EscapeConfig::min_escape_clearance_m), "m",
                "never demand less than this", R::atLeast(0))
          .real("escape_relatch_hold_s", escape(&EscapeConfig::escape_relatch_hold_s), "s",
                "hovering this long in an escape with no plan accepted starts a new escape "
                "episode at the present clearance", R::atLeast(0))
          .integer("escape_max_corrections",
                   [](auto& c) -> auto& { return c.escape.escape_max_corrections; }, "",
                   "correction rounds of an escape plan", R::between(0, 100));
  return params;
}

}  // namespace

std::vector<ParamInfo> onlineNavigatorParamInfo() { return navParams().info(); }

bool isOnlineNavigatorParam(const std::string& name) { return navParams().has(name); }

void setOnlineNavigatorParam(OnlineNavigatorConfig& config, const std::string& name,
                             const std::string& value) {
  navParams().set(config, name, value);
}

}  // namespace aquanav
