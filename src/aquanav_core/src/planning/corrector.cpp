// Iterative BiT-RRT correction (paper section III-C) and the optimiser planner loop shared by
// `aquanav` (with corrections) and `trajopt` (max_corrections = 0).
#include "aquanav_core/planning/corrector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <limits>

#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/ompl_planners.h"
#include "aquanav_core/planning/trajectory_optimizer.h"
#include "aquanav_core/common/log.h"
#include "aquanav_core/common/timing.h"
#include "planner_factories.h"

namespace aquanav {
namespace {




/// Smallest body-corner clearance below the surface [m]; negative = a corner is above it.
double surfaceMargin(const Eigen::Isometry3d& T_map_body, const std::vector<Eigen::Vector3d>& corners,
                     double surface_z) {
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& c : corners) top = std::max(top, (T_map_body * c).z());
  return surface_z - top;
}

/// Turned re-initialisations tried per query at most (one per failed initialisation).
constexpr int kMaxRollSeeds = 2;

/// An optimisation from a turned re-initialisation hands over to the correction step when a
/// penalty round ends deeper than this fraction of d_min in collision (0.5 for the others). In
/// a gap that the turned body fits it is clear by then (RollSlot gtests); between random
/// pillars, where the pinch test also fires, it used to run every round instead
/// (most of the plan's SQP iterations; tuned with aquanav_optimizer_growth's obstacle tables,
/// where 0.05 halves the time and the 10-waypoint query keeps its rolled solution).
constexpr double kRollSeedAbandonRatio = 0.05;

/// The first optimisation (from the straight line or a bulge, no initial guess) hands over to
/// the correction step as soon as an accepted step leaves a swept segment deeper than this
/// fraction of d_min inside an obstacle (OptimizerProblem::abandon_penetration_m): the
/// initialisation runs through a wall there. Wreck: the straight line through both sides of
/// the hull is given up after 1 iteration instead of 5, and its correction spans both
/// sides (collisionWindow all_stretches), faster (scripts/plan scenes/wreck.yaml). The other
/// bundled scenes plan the same paths: window's first optimisation was given up after one
/// iteration before too, and the others' first steps end at most 0.05 d_min deep.
constexpr double kFirstAbandonPenetrationRatio = 0.3;

/**
 * The direction across a gap the body at waypoint `worst` is pinched in, if any: on the swept
 * segments either side of it, two obstacles closer than d_min push from opposite sides
 * (normals at more than 120 deg), and the body is not already turned thin side across (its z
 * axis within 25 deg of that direction). Returns the unit direction, or zero.
 *
 * There the upright body is a local optimum of the SQP: its extent across the gap,
 * 0.225 cos(roll) + 0.065 |sin(roll)| for a sideways pinch, first grows with roll (to a maximum
 * near 16 deg), so no local step reaches the rolled optimum.
 */
Eigen::Vector3d pinchDirection(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& traj,
                               int worst, double d_min) {
  const int n = static_cast<int>(traj.size());
  if (worst <= 0 || worst + 1 >= n) return Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> normals;
  std::vector<int> obstacles;
  std::vector<double> distances;
  for (int k = worst - 1; k <= worst; ++k) {
    for (const auto& d : world.sweptDistances(traj[k], traj[k + 1], d_min)) {
      if (d.obstacle_index < 0 || !(d.distance_m < d_min) || !d.normal_map.allFinite() ||
          d.normal_map.norm() < 1e-9) {
        continue;
      }
      normals.push_back(d.normal_map.normalized());
      obstacles.push_back(d.obstacle_index);
      distances.push_back(d.distance_m);
    }
  }
  double most_opposed = -0.5;
  Eigen::Vector3d across = Eigen::Vector3d::Zero();
  double pair_distance_m = 0.0;  // the two obstacles' distances to the body, summed
  for (size_t i = 0; i < normals.size(); ++i) {
    for (size_t j = i + 1; j < normals.size(); ++j) {
      // One obstacle pushing both ways is the body crossing it (the two segments either side
      // of a wall), not a gap.
      if (obstacles[i] == obstacles[j]) continue;
      const double c = normals[i].dot(normals[j]);
      if (c < most_opposed) {
        most_opposed = c;
        across = (normals[i] - normals[j]).normalized();
        pair_distance_m = distances[i] + distances[j];
      }
    }
  }
  if (across.isZero()) return across;
  const Eigen::Matrix3d& R = traj[worst].linear();
  if (std::abs(R.col(2).dot(across)) > std::cos(25.0 * M_PI / 180.0)) {
    return Eigen::Vector3d::Zero();
  }
  // The gap across: the two distances plus the body's extent along `across`. When it is
  // narrower than the thin side needs (its height plus d_min each side), turning cannot make
  // the body fit; such pinches between random pillars are a wrong gap for the correction to
  // leave, and a turned optimisation there costs most of the plan's SQP iterations
  // (aquanav_optimizer_growth --sweep dense).
  const Eigen::Vector3d size = world.bodySize();
  double extent_m = 0.0;
  for (int a = 0; a < 3; ++a) extent_m += std::abs(R.col(a).dot(across)) * size[a];
  if (pair_distance_m + extent_m < 2.0 * d_min + size.minCoeff()) return Eigen::Vector3d::Zero();
  return across;
}

/**
 * The initialisation with waypoints worst-1 .. worst+1 (interior ones, and the goal when its
 * attitude is free) turned thin side across the gap: body z axis along +-across (sign), x axis
 * along the path's local direction made orthogonal to it, y = z x x. For a vertical slot this is
 * the body rolled by 90 deg.
 */
std::vector<Eigen::Isometry3d> turnedInitialisation(const std::vector<Eigen::Isometry3d>& init,
                                                    int worst, const Eigen::Vector3d& across,
                                                    double sign, bool goal_attitude_free) {
  std::vector<Eigen::Isometry3d> out = init;
  const int n = static_cast<int>(init.size());
  const Eigen::Vector3d z = sign * across;
  for (int k = std::max(1, worst - 1); k <= std::min(n - 1, worst + 1); ++k) {
    if (k == n - 1 && !goal_attitude_free) continue;
    const Eigen::Vector3d tangent =
        init[std::min(n - 1, k + 1)].translation() - init[std::max(0, k - 1)].translation();
    Eigen::Vector3d x = tangent - tangent.dot(z) * z;
    if (x.norm() < 1e-6) x = init[k].linear().col(0) - init[k].linear().col(0).dot(z) * z;
    if (x.norm() < 1e-6) continue;
    x.normalize();
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(1) = z.cross(x);
    R.col(2) = z;
    out[k].linear() = R;
  }
  return out;
}

std::string formatClearance(double clearance_m) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.2f", clearance_m);
  return buf;
}

}  // namespace

double bodyPointDistance(const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& body_size_m,
                         const Eigen::Vector3d& point_map) {
  const Eigen::Vector3d p_body = T_map_body.inverse() * point_map;
  const Eigen::Vector3d outside = (p_body.cwiseAbs() - 0.5 * body_size_m).cwiseMax(0.0);
  return outside.norm();
}

int worstWaypoint(const std::vector<Eigen::Isometry3d>& waypoints_map,
                  const std::vector<double>& waypoint_collision_cost,
                  const Eigen::Vector3d& fallback_position_map) {
  const int n = static_cast<int>(waypoints_map.size());
  if (n < 3) return -1;
  int best = -1;
  double best_cost = 0.0;
  for (int k = 1; k + 1 < n && k < static_cast<int>(waypoint_collision_cost.size()); ++k) {
    if (waypoint_collision_cost[k] > best_cost) {
      best_cost = waypoint_collision_cost[k];
      best = k;
    }
  }
  if (best >= 0) return best;
  double best_dist = std::numeric_limits<double>::infinity();
  for (int k = 1; k + 1 < n; ++k) {
    const double d = (waypoints_map[k].translation() - fallback_position_map).norm();
    if (d < best_dist) {
      best_dist = d;
      best = k;
    }
  }
  return best;
}

Corrector::Corrector(const PlanningContext& context, const PlannerConfig& config)
    : context_(context), config_(config) {
  const Eigen::Vector3d half = 0.5 * context_.world->bodySize();
  for (int i = 0; i < 8; ++i) {
    corners_body_.emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                               (i & 4) ? half.z() : -half.z());
  }
}

bool Corrector::addVirtualObstacle(const Eigen::Vector3d& center_map, const PlanRequest& request) {
  const Eigen::Vector3d size = context_.world->bodySize();
  double radius_m = config_.virtual_obstacle_ratio * config_.d_min;
  // Keep the query itself valid for BiT-RRT: the start and goal bodies stay outside the sphere.
  radius_m = std::min(radius_m, bodyPointDistance(request.start_map, size, center_map) - 1e-3);
  Eigen::Isometry3d T_goal = Eigen::Isometry3d::Identity();
  T_goal.translation() = request.goal_position_map;
  if (request.goal_orientation_map) {
    T_goal.linear() = request.goal_orientation_map->normalized().toRotationMatrix();
    radius_m = std::min(radius_m, bodyPointDistance(T_goal, size, center_map) - 1e-3);
  } else {
    // Free goal attitude: the goal body may take any attitude, keep its bounding sphere out.
    radius_m = std::min(radius_m, (center_map - request.goal_position_map).norm() -
                                      0.5 * size.norm() - 1e-3);
  }
  if (!(radius_m >= 0.01)) return false;
  virtual_obstacles_.push_back({center_map, radius_m});
  return true;
}

bool Corrector::isValid(const Eigen::Isometry3d& T_map_body) const {
  const Scene& scene = *context_.scene;
  if (!scene.bounds.contains(T_map_body.translation())) return false;
  if (surfaceMargin(T_map_body, corners_body_, scene.surface_z) < 0.0) return false;
  const Eigen::Vector3d size = context_.world->bodySize();
  for (const auto& v : virtual_obstacles_) {
    if (bodyPointDistance(T_map_body, size, v.center_map) < v.radius_m) return false;
  }
  const double clearance_m = config_.correction_clearance_ratio * config_.d_min;
  return config_.correction_grown_box ? context_.world->grownBodyClear(T_map_body, clearance_m)
                                      : context_.world->bodyClear(T_map_body, clearance_m);
}

CorrectionStep Corrector::solveBitRrt(const Eigen::Isometry3d& start_map,
                                      const Eigen::Vector3d& goal_position_map,
                                      const std::optional<Eigen::Quaterniond>& goal_orientation_map,
                                      const Eigen::AlignedBox3d& bounds_map, double time_limit_s,
                                      unsigned long seed) const {
  CorrectionStep step;
  OmplQuery query;
  query.start_map = start_map;
  query.goal_position_map = goal_position_map;
  query.goal_orientation_map = goal_orientation_map;
  query.time_limit_s = std::max(1e-3, time_limit_s);
  query.seed = seed;
  query.simplify = true;
  // The path only initialises the optimiser, which shortens it anyway: one shortcutting pass
  // instead of OMPL's full simplify() (which took a large share of a correction on wreck).
  query.quick_simplify = true;
  query.is_valid = [this](const Eigen::Isometry3d& T) { return isValid(T); };
  // solveOmpl samples positions in the scene's bounds and sizes its motion checks with the
  // body: a scene with only those two (validity is isValid above, on the real scene).
  Scene sampling_scene;
  sampling_scene.bounds = bounds_map;
  sampling_scene.surface_z = context_.scene->surface_z;
  sampling_scene.vehicle_size_m = context_.scene->vehicle_size_m;
  try {
    // Motion checks every correction_check_step_ratio * (correction clearance) of body-point
    // displacement (never finer than the baselines' ompl_check_step_m): between two checks the
    // body keeps at least (1 - ratio / 2) of the correction clearance, so the initialisation is
    // still collision-free; only the final path has to keep d_min (validator).
    PlannerConfig ompl_config = config_;
    ompl_config.ompl_check_step_m = checkStepM();
    // The check step alone sets the motion-check resolution: the baselines' upper bound of
    // ompl_motion_resolution x (the extent of the sampled space) would check every 0.09 m on the
    // wreck's site (0.002 x 46 m) and ever finer in a local window, well below the correction's
    // step; with it the BiT-RRT also connects its trees from 10 x the step (OMPL's
    // connection range: 10 x the longest valid segment), not from ~1 m.
    ompl_config.ompl_motion_resolution = 1.0;
    ompl_config.ompl_range_m = config_.correction_range_m;
    const OmplResult r = solveOmpl("bitrrt", sampling_scene, ompl_config, query);
    step.ok = r.solved && r.path_map.size() >= 2;
    step.path_map = r.path_map;
    if (step.ok) steadyAttitudes(&step.path_map);
    step.time_ms = r.time_ms;
    step.reason = step.ok ? "" : (r.reason.empty() ? "BiT-RRT found no path" : r.reason);
  } catch (const std::exception& e) {
    step.ok = false;
    step.reason = std::string("BiT-RRT: ") + e.what();
  }
  return step;
}

double Corrector::checkStepM() const {
  return std::max(config_.ompl_check_step_m, config_.correction_check_step_ratio *
                                                 config_.correction_clearance_ratio *
                                                 config_.d_min);
}

bool Corrector::motionValid(const Eigen::Isometry3d& T0_map_body,
                            const Eigen::Isometry3d& T1_map_body) const {
  // A body point at radius r moves at most |dx| + r * angle along the motion.
  const double radius_m = 0.5 * context_.world->bodySize().norm();
  const double angle_rad = Eigen::Quaterniond(T0_map_body.linear())
                               .normalized()
                               .angularDistance(Eigen::Quaterniond(T1_map_body.linear()).normalized());
  const double move_m =
      (T1_map_body.translation() - T0_map_body.translation()).norm() + radius_m * angle_rad;
  const int steps = std::max(1, static_cast<int>(std::ceil(move_m / checkStepM())));
  for (int i = 0; i <= steps; ++i) {
    if (!isValid(interpolatePose(T0_map_body, T1_map_body, static_cast<double>(i) / steps))) {
      return false;
    }
  }
  return true;
}

void Corrector::steadyAttitudes(std::vector<Eigen::Isometry3d>* path_map) const {
  std::vector<Eigen::Isometry3d>& path = *path_map;
  const size_t n = path.size();
  if (n < 3) return;
  // BiT-RRT samples SO(3) uniformly, so its states come in arbitrary attitudes (on wreck,
  // rolled far over); the optimiser would spend its first iterations undoing them
  // against the rotation cost. The steady attitude is what that cost prefers.
  std::vector<double> s(n, 0.0);
  for (size_t i = 1; i < n; ++i) {
    s[i] = s[i - 1] + (path[i].translation() - path[i - 1].translation()).norm();
  }
  if (!(s.back() > 1e-9)) return;
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(path.front().linear()).normalized();
  const Eigen::Quaterniond q1 = Eigen::Quaterniond(path.back().linear()).normalized();
  for (size_t i = 1; i + 1 < n; ++i) {
    Eigen::Isometry3d T = path[i];
    T.linear() = q0.slerp(s[i] / s.back(), q1).toRotationMatrix();
    // The motions to both neighbours are re-checked, so the path stays as valid as BiT-RRT's.
    if (motionValid(path[i - 1], T) && motionValid(T, path[i + 1])) path[i] = T;
  }
}

CorrectionStep Corrector::replan(const PlanRequest& request, double time_limit_s,
                                 unsigned long seed) const {
  return solveBitRrt(request.start_map, request.goal_position_map, request.goal_orientation_map,
                     context_.scene->bounds, time_limit_s, seed);
}

CorrectionWindow Corrector::collisionWindow(const std::vector<Eigen::Isometry3d>& path_map,
                                            const std::vector<double>& waypoint_collision_cost,
                                            int worst, bool all_stretches) const {
  CorrectionWindow window;
  const int n = static_cast<int>(path_map.size());
  if (worst <= 0 || worst + 1 >= n || static_cast<int>(waypoint_collision_cost.size()) != n) {
    return window;
  }
  // A waypoint with cost 0 has both adjacent swept segments clear of d_min; the body there must
  // also be valid for BiT-RRT (outside the virtual obstacles). The start and the goal end it.
  auto clear = [&](int k) { return !(waypoint_collision_cost[k] > 0.0) && isValid(path_map[k]); };
  int lo = worst, hi = worst;
  if (all_stretches) {
    for (int k = 1; k + 1 < n; ++k) {
      if (!(waypoint_collision_cost[k] > 0.0)) continue;
      lo = std::min(lo, k);
      hi = std::max(hi, k);
    }
  }
  int first = lo - 1;
  while (first > 0 && !clear(first)) --first;
  int last = hi + 1;
  while (last + 1 < n && !clear(last)) ++last;
  if (!isValid(path_map[first]) || !isValid(path_map[last])) return window;
  window.first = first;
  window.last = last;
  return window;
}

CorrectionStep Corrector::replanLocal(const std::vector<Eigen::Isometry3d>& path_map,
                                      const CorrectionWindow& window, double time_limit_s,
                                      unsigned long seed) const {
  CorrectionStep step;
  step.local = true;
  if (!window.valid() || window.last >= static_cast<int>(path_map.size())) {
    step.reason = "no local window";
    return step;
  }
  Eigen::AlignedBox3d box;
  for (int k = window.first; k <= window.last; ++k) box.extend(path_map[k].translation());
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(config_.correction_local_margin_m);
  box = Eigen::AlignedBox3d(box.min() - margin, box.max() + margin)
            .intersection(context_.scene->bounds);
  if (box.isEmpty()) {
    step.reason = "local window outside the bounds";
    return step;
  }
  const CorrectionStep local = solveBitRrt(
      path_map[window.first], path_map[window.last].translation(),
      Eigen::Quaterniond(path_map[window.last].linear()).normalized(), box, time_limit_s, seed);
  step.ok = local.ok;
  step.time_ms = local.time_ms;
  step.reason = local.ok ? "" : "local: " + local.reason;
  if (!local.ok) return step;
  step.path_map.assign(path_map.begin(), path_map.begin() + window.first);
  step.path_map.insert(step.path_map.end(), local.path_map.begin(), local.path_map.end() - 1);
  step.path_map.insert(step.path_map.end(), path_map.begin() + window.last, path_map.end());
  return step;
}

std::vector<Eigen::Isometry3d> Corrector::shortcut(
    const std::vector<Eigen::Isometry3d>& path_map) const {
  const size_t n = path_map.size();
  if (n < 3) return path_map;
  std::vector<Eigen::Isometry3d> out{path_map.front()};
  for (size_t i = 0; i + 1 < n;) {
    size_t j = n - 1;
    while (j > i + 1 && !motionValid(path_map[i], path_map[j])) --j;
    out.push_back(path_map[j]);
    i = j;
  }
  return out;
}

namespace {

/// Where planWithCorrections spends its time, for the debug log [ms].
struct PlanTimes {
  double optimiser_ms = 0.0;
  double validator_ms = 0.0;
  double bitrrt_ms = 0.0;
  double distances_ms = 0.0;
  double qp_ms = 0.0;
};

/// The first initialisation: the caller's guess resampled (replanning) or the straight line
/// (slerped attitude). *num_waypoints is the waypoint count of a straight query, raised to the
/// guess's length.
std::vector<Eigen::Isometry3d> initialPath(const PlannerConfig& config, const PlanRequest& request,
                                           int* num_waypoints) {
  const double straight_m = (request.goal_position_map - request.start_map.translation()).norm();
  *num_waypoints = waypointCount(straight_m, config);
  if (request.initial_guess_map.size() >= 2) {
    std::vector<Eigen::Isometry3d> guess = request.initial_guess_map;
    guess.front() = request.start_map;
    guess.back().translation() = request.goal_position_map;
    if (request.goal_orientation_map) {
      guess.back().linear() = request.goal_orientation_map->normalized().toRotationMatrix();
    }
    *num_waypoints = std::max(*num_waypoints, waypointCount(pathLength(guess), config));
    return resamplePath(guess, *num_waypoints);
  }
  return straightLineTrajectory(request.start_map, request.goal_position_map,
                                request.goal_orientation_map, *num_waypoints);
}

/// The optimiser's problem on the context's scene from `init` (with the bulged alternatives
/// when there is no initial guess).
OptimizerProblem makeProblem(const PlanningContext& context, const PlannerConfig& config,
                             const PlanRequest& request, std::vector<Eigen::Isometry3d> init) {
  const Scene& scene = *context.scene;
  const CollisionWorld& world = *context.world;
  OptimizerProblem problem;
  if (request.initial_guess_map.size() < 2 && config.init_bulge_directions > 0) {
    problem.alternative_initial_map =
        bulgedTrajectories(init, config.init_bulge_m, config.init_bulge_directions);
  }
  problem.initial_map = std::move(init);
  problem.goal_position_map = request.goal_position_map;
  problem.goal_orientation_map = request.goal_orientation_map;
  problem.bounds_map = scene.bounds;
  problem.surface_z = scene.surface_z;
  problem.body_size_m = world.bodySize();
  problem.swept_distances = [&world](const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                     double radius_m) {
    return world.sweptDistances(T0, T1, radius_m);
  };
  return problem;
}

/**
 * The loop of planWithCorrections (paper III-C): optimise, validate, and on failure either turn
 * the body across a gap it is pinched in (a turned re-initialisation) or correct (virtual
 * obstacle at the worst waypoint, BiT-RRT around it, the result re-initialises the optimiser),
 * until a path passes the validator, the corrections run out or the time is up.
 */
class CorrectionLoop {
 public:
  CorrectionLoop(const PlanningContext& context, const PlannerConfig& config,
                 const PlanRequest& request, Clock::time_point t0, PlanResult* result,
                 PlanTimes* times)
      : context_(context),
        config_(config),
        request_(request),
        t0_(t0),
        result_(*result),
        times_(*times),
        optimizer_(config),
        problem_(makeProblem(context, config, request, initialPath(config, request, &num_waypoints_))),
        corrector_(context, config),
        max_corrections_(std::max(0, config.max_corrections)) {}

  /// Runs the loop; fills the result's path, clearance, success, reason, corrections,
  /// iterations and virtual obstacles.
  void run() {
    while (true) {
      if (need_optimise_ && optimiseAndValidate()) {
        result_.success = true;
        break;
      }
      if (outOfCorrectionsOrTime()) break;
      const int worst =
          worstWaypoint(opt_.waypoints_map, opt_.waypoint_collision_cost, val_.worst_position_map);
      if (turnAcrossGap(worst)) continue;
      correct(worst);
    }
    for (const auto& v : corrector_.virtualObstacles()) {
      result_.virtual_obstacles_map.push_back(v.center_map);
    }
    if (unvalidated_) {
      result_.min_clearance_m =
          context_.validator->validate(result_.waypoints_map, config_.d_min, 0.01).min_clearance_m;
    }
    if (!result_.success) result_.reason = reason_.empty() ? "no valid path" : reason_;
  }

 private:
  double remainingS() const { return request_.time_limit_s - 1e-3 * msSince(t0_); }

  /// One optimisation from problem_.initial_map and its validation; keeps the best path so far
  /// in the result. True when the path passed the validator.
  bool optimiseAndValidate() {
    problem_.time_limit_s = std::max(1e-3, remainingS());
    // While corrections remain, a round ending deep in collision (over half of d_min) hands
    // over to the correction step at once instead of raising the penalty further.
    // From a turned re-initialisation the bar is lower (kRollSeedAbandonRatio).
    problem_.abandon_hinge_m =
        result_.corrections < max_corrections_
            ? (last_was_roll_seed_ ? kRollSeedAbandonRatio : 0.5) * config_.d_min
            : std::numeric_limits<double>::infinity();
    problem_.abandon_penetration_m =
        max_corrections_ > 0 && result_.corrections == 0 && roll_seeds_ == 0 &&
                request_.initial_guess_map.size() < 2
            ? kFirstAbandonPenetrationRatio * config_.d_min
            : std::numeric_limits<double>::infinity();
    const auto t_opt = Clock::now();
    opt_ = optimizer_.optimize(problem_);
    if (opt_.initialisation > 0) {
      // The turned re-initialisation below starts from the chosen one.
      problem_.initial_map = problem_.alternative_initial_map.at(opt_.initialisation - 1);
      if (logEnabled(LogLevel::Debug)) {
        logPrintf(LogLevel::Debug, "plan", "started from bulged initialisation %d\n",
                     opt_.initialisation);
      }
    }
    problem_.alternative_initial_map.clear();  // the first optimisation's choice only
    times_.optimiser_ms += msSince(t_opt);
    times_.distances_ms += opt_.distance_ms;
    times_.qp_ms += opt_.qp_ms;
    if (logEnabled(LogLevel::Debug)) {
      logPrintf(LogLevel::Debug, "plan", "optimiser %s after %d iterations (%.1f ms, QPs %.1f ms)",
                   opt_.status.c_str(), opt_.iterations, opt_.time_ms, opt_.qp_ms);
    }
    result_.iterations += opt_.iterations;
    if (opt_.code == OptStatus::StuckInCollision) {
      // Swept hulls deeper than d_min / 2 in an obstacle: go straight to the next correction
      // without the validator (the costliest check on meshes; such a path cannot pass it
      // unless the hulls of large rotations were very loose). A returned path is always
      // validated (below, or at the end).
      reason_ = "optimiser stuck in collision";
      if (result_.waypoints_map.empty()) {
        result_.waypoints_map = opt_.waypoints_map;
        unvalidated_ = true;
      }
      return false;
    }
    const auto t_val = Clock::now();
    val_ = context_.validator->validate(opt_.waypoints_map, config_.d_min, 0.01);
    times_.validator_ms += msSince(t_val);
    if (unvalidated_ || val_.valid || val_.min_clearance_m > best_clearance_m_ ||
        result_.waypoints_map.empty()) {
      best_clearance_m_ = val_.min_clearance_m;
      result_.waypoints_map = opt_.waypoints_map;
      result_.min_clearance_m = val_.min_clearance_m;
      unvalidated_ = false;
    }
    if (val_.valid) return true;
    reason_ = val_.reason.empty() ? "clearance " + formatClearance(val_.min_clearance_m) +
                                        " m < d_min"
                                  : val_.reason;
    return false;
  }

  /// True when the loop ends without a valid path: no correction or no time left (the reason
  /// says which).
  bool outOfCorrectionsOrTime() {
    if (result_.corrections >= max_corrections_) {
      if (max_corrections_ > 0) {
        reason_ += " after " + std::to_string(result_.corrections) + " corrections";
      }
      return true;
    }
    if (remainingS() <= 0.0) {
      reason_ = "time limit (" + reason_ + ")";
      return true;
    }
    return false;
  }

  /**
   * Turned re-initialisation (this project's addition to paper III-C, for gaps that only fit
   * the rolled body): when the failed optimum is pinched between two obstacles at its worst
   * waypoint, optimise once more from the same initialisation with the body turned thin side
   * across the gap there (a 90 deg roll for a vertical slot), before placing a virtual obstacle
   * in the gap. Not counted as a correction (it places no virtual obstacle). Not when the
   * optimum was abandoned deep inside an obstacle (its initialisation runs through one, which no
   * turn gets it through): the correction's way round comes first. True when it set up such an
   * optimisation.
   */
  bool turnAcrossGap(int worst) {
    const Eigen::Vector3d across =
        need_optimise_ && !last_was_roll_seed_ && roll_seeds_ < kMaxRollSeeds &&
                !opt_.abandoned_deep && problem_.initial_map.size() == opt_.waypoints_map.size()
            ? pinchDirection(*context_.world, opt_.waypoints_map, worst, config_.d_min)
            : Eigen::Vector3d::Zero();
    if (!across.isZero()) {
      if (logEnabled(LogLevel::Debug)) {
        logPrintf(LogLevel::Debug, "plan", "turned re-initialisation at waypoint %d (%s)", worst,
                     reason_.c_str());
      }
      const double sign = (roll_seeds_ % 2 == 0) ? 1.0 : -1.0;
      ++roll_seeds_;
      last_was_roll_seed_ = true;
      problem_.initial_map = turnedInitialisation(problem_.initial_map, worst, across, sign,
                                                  !request_.goal_orientation_map.has_value());
      problem_.skip_penalty_rounds = 1;
      return true;
    }
    last_was_roll_seed_ = false;
    problem_.skip_penalty_rounds = 0;
    return false;
  }

  /// Correction (paper III-C): virtual obstacle at the worst waypoint, BiT-RRT around it; its
  /// path re-initialises the next optimisation.
  void correct(int worst) {
    if (worst >= 0) corrector_.addVirtualObstacle(opt_.waypoints_map[worst].translation(), request_);
    ++result_.corrections;
    const auto t_rrt = Clock::now();
    const unsigned long seed = request_.seed + static_cast<unsigned long>(config_.seed_offset) +
                               static_cast<unsigned long>(result_.corrections);
    CorrectionStep step = localCorrection(worst, seed, t_rrt);
    if (!step.ok) {
      step = remainingS() > 0.0
                 ? corrector_.replan(request_, std::min(config_.correction_time_s, remainingS()),
                                     seed)
                 : CorrectionStep{false, {}, 0.0, "time limit", false};
    }
    times_.bitrrt_ms += msSince(t_rrt);
    if (!step.ok) {
      need_optimise_ = false;  // nothing new to optimise from; try another correction
      reason_ = "correction: " + step.reason;
      return;
    }
    need_optimise_ = true;
    // A local splice detours along the failed optimum outside its window: cut it short.
    if (step.local) step.path_map = corrector_.shortcut(step.path_map);
    const int n = std::max(num_waypoints_, waypointCount(pathLength(step.path_map), config_));
    problem_.initial_map = resamplePath(step.path_map, n);
    // The correction's path keeps a share of d_min: its optimisation starts at a later penalty
    // round, so that it stays clear instead of being pulled back into the obstacles.
    problem_.skip_penalty_rounds = config_.correction_skip_penalty_rounds;
  }

  /// Local correction first: BiT-RRT only across the blocked stretch around the worst
  /// waypoint, spliced into the failed optimum (its clear parts stay as the optimiser left
  /// them); not ok when it is off or finds nothing within its small budget (the caller then
  /// runs the start-to-goal query).
  CorrectionStep localCorrection(int worst, unsigned long seed, Clock::time_point t_rrt) const {
    CorrectionStep step;
    if (config_.correction_local_time_s > 0.0) {
      const CorrectionWindow window = corrector_.collisionWindow(
          opt_.waypoints_map, opt_.waypoint_collision_cost, worst, opt_.abandoned_deep);
      if (window.valid()) {
        step = corrector_.replanLocal(
            opt_.waypoints_map, window,
            std::min({config_.correction_local_time_s, config_.correction_time_s, remainingS()}),
            seed);
      }
      if (logEnabled(LogLevel::Debug)) {
        logPrintf(LogLevel::Debug, "plan", "local correction window %d..%d of %zu: %s (%.1f ms)",
                     window.first, window.last, opt_.waypoints_map.size(),
                     !window.valid() ? "no window" : step.ok ? "ok" : step.reason.c_str(),
                     msSince(t_rrt));
      }
    }
    return step;
  }

  const PlanningContext& context_;
  const PlannerConfig& config_;
  const PlanRequest& request_;
  const Clock::time_point t0_;
  PlanResult& result_;
  PlanTimes& times_;
  const TrajectoryOptimizer optimizer_;
  int num_waypoints_ = 0;  ///< waypoints of the first initialisation (set by initialPath)
  OptimizerProblem problem_;
  Corrector corrector_;
  const int max_corrections_;

  double best_clearance_m_ = -std::numeric_limits<double>::infinity();
  std::string reason_;
  bool need_optimise_ = true;
  bool unvalidated_ = false;  ///< result_.waypoints_map not yet checked by the validator
  OptimizerResult opt_;
  ValidationResult val_;
  int roll_seeds_ = 0;               ///< turned re-initialisations tried
  bool last_was_roll_seed_ = false;  ///< the last optimisation started from a turned one
};

}  // namespace

PlanResult planWithCorrections(const PlanningContext& context, const PlannerConfig& config,
                               const PlanRequest& request) {
  const auto t0 = Clock::now();
  const double cpu0_ms = threadCpuMs();
  PlanResult result;
  PlanTimes times;
  try {
    CorrectionLoop(context, config, request, t0, &result, &times).run();
  } catch (const std::exception& e) {
    result.success = false;
    result.reason = std::string("optimiser error: ") + e.what();
  }
  result.path_length_m = pathLength(result.waypoints_map);
  result.time_ms = msSince(t0);
  if (logEnabled(LogLevel::Debug)) {
    logPrintf(LogLevel::Debug, "plan", "cpu: %.2f ms", threadCpuMs() - cpu0_ms);
    logPrintf(LogLevel::Debug, "plan",
                 "%.1f ms, optimiser %.1f ms (distances %.1f, QPs %.1f, %d iterations), "
                 "validator %.1f ms, BiT-RRT %.1f ms\n",
                 result.time_ms, times.optimiser_ms, times.distances_ms, times.qp_ms,
                 result.iterations, times.validator_ms, times.bitrrt_ms);
  }
  return result;
}

// ------------------------------------------------------------------ long routes in segments
namespace {

/// Level attitude heading along dir_map (its horizontal part; identity when vertical).
Eigen::Matrix3d headingAlong(const Eigen::Vector3d& dir_map) {
  const double yaw = std::atan2(dir_map.y(), dir_map.x());
  return Eigen::AngleAxisd(std::hypot(dir_map.x(), dir_map.y()) > 1e-9 ? yaw : 0.0,
                           Eigen::Vector3d::UnitZ())
      .toRotationMatrix();
}

/// A via point near p_map where the level body heading along dir_map is in bounds, d_min below
/// the surface and clearance_m clear of every obstacle (the floor included): p_map itself, else
/// the first free one of rings of offsets up, sideways, up-and-sideways and down, 0.5 m apart
/// up to search_m. Empty when there is none.
std::optional<Eigen::Vector3d> freeViaPoint(const PlanningContext& context, double d_min,
                                            const Eigen::Vector3d& p_map,
                                            const Eigen::Vector3d& dir_map, double clearance_m,
                                            double search_m) {
  const Scene& scene = *context.scene;
  const Eigen::Matrix3d R = headingAlong(dir_map);
  const double half_height = 0.5 * context.world->bodySize().z();
  auto free = [&](const Eigen::Vector3d& q) {
    if (!scene.bounds.contains(q) || q.z() + half_height + d_min > scene.surface_z) return false;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = q;
    return context.world->bodyClear(T, clearance_m);
  };
  if (free(p_map)) return p_map;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d side = R.col(1);
  const Eigen::Vector3d offsets[] = {up,          side,         -side,        (up + side).normalized(),
                                     (up - side).normalized(), -up};
  for (double r = 0.5; r <= search_m + 1e-9; r += 0.5) {
    for (const Eigen::Vector3d& o : offsets) {
      const Eigen::Vector3d q = p_map + r * o;
      if (free(q)) return q;
    }
  }
  return std::nullopt;
}

/**
 * Re-optimises the stretch around each join of a segmented path, from the middle of the
 * segment before it to the middle of the segment after it, when that stretch is longer than
 * its chord by more than detour_m (a via point just behind an obstacle makes both segments
 * bend sharply there). The stretch is the initial guess; the result replaces it when it passes
 * the validator and is shorter. Joins are taken in order; ends of the stretches stay fixed.
 */
template <typename Remaining>
void smoothJoins(const PlanningContext& context, const PlannerConfig& config, double detour_m,
                 std::vector<size_t> joins, unsigned long seed, const Remaining& remainingS,
                 std::vector<Eigen::Isometry3d>* path_map) {
  std::vector<Eigen::Isometry3d>& path = *path_map;
  const bool debug = logEnabled(LogLevel::Debug);
  for (size_t j = 1; j + 1 < joins.size(); ++j) {
    if (remainingS() <= 0.0) return;
    const size_t i0 = (joins[j - 1] + joins[j]) / 2, i1 = (joins[j] + joins[j + 1]) / 2;
    if (i1 <= i0 + 1) continue;
    const std::vector<Eigen::Isometry3d> stretch(path.begin() + i0, path.begin() + i1 + 1);
    const double length_m = pathLength(stretch);
    const double chord_m = (stretch.back().translation() - stretch.front().translation()).norm();
    if (length_m - chord_m <= detour_m) continue;
    PlanRequest window;
    window.start_map = stretch.front();
    window.goal_position_map = stretch.back().translation();
    window.goal_orientation_map = Eigen::Quaterniond(stretch.back().linear());
    window.initial_guess_map = stretch;
    window.time_limit_s = std::max(1e-3, remainingS());
    window.seed = seed + 104729ul * j;
    const PlanResult r = planWithCorrections(context, config, window);
    const bool better = r.success && r.path_length_m < length_m - 1e-3;
    if (debug) {
      logPrintf(LogLevel::Debug, "route", "join %zu: stretch %zu..%zu, %.2f m over a %.2f m chord -> %s\n",
                   j, i0, i1, length_m, chord_m,
                   better ? (std::to_string(r.path_length_m) + " m").c_str()
                          : (r.success ? "not shorter" : r.reason.c_str()));
    }
    if (!better) continue;
    const long shift = static_cast<long>(r.waypoints_map.size()) - static_cast<long>(stretch.size());
    path.erase(path.begin() + i0, path.begin() + i1 + 1);
    path.insert(path.begin() + i0, r.waypoints_map.begin(), r.waypoints_map.end());
    for (size_t m = j; m < joins.size(); ++m) {
      if (joins[m] > i0) joins[m] = static_cast<size_t>(static_cast<long>(joins[m]) + shift);
    }
  }
}

/// Obstacles (the floor included) within radius_m of the body swept along the coarse route's
/// edges (CollisionWorld::sweptDistances), each counted once: those the optimiser would
/// linearise there with radius d_min + collision_margin_m.
size_t obstaclesNearRoute(const PlanningContext& context, double radius_m,
                          const std::vector<Eigen::Isometry3d>& route) {
  std::vector<int> seen;
  for (size_t i = 1; i < route.size(); ++i) {
    for (const DistanceResult& d : context.world->sweptDistances(route[i - 1], route[i], radius_m)) {
      if (std::find(seen.begin(), seen.end(), d.obstacle_index) == seen.end()) {
        seen.push_back(d.obstacle_index);
      }
    }
  }
  return seen.size();
}

}  // namespace

PlanResult planRoute(const PlanningContext& context, const PlannerConfig& config,
                     const PlanRequest& request) {
  // The coarse route: the caller's guess (replanning; its ends replaced by the query's, as
  // planWithCorrections does) or the straight line.
  const bool guided = request.initial_guess_map.size() >= 2;
  std::vector<Eigen::Isometry3d> route;
  if (guided) {
    route = request.initial_guess_map;
    route.front() = request.start_map;
    route.back().translation() = request.goal_position_map;
    if (request.goal_orientation_map) {
      route.back().linear() = request.goal_orientation_map->normalized().toRotationMatrix();
    }
  } else {
    Eigen::Isometry3d goal = request.start_map;
    goal.translation() = request.goal_position_map;
    route = {request.start_map, goal};
  }
  std::vector<double> arc_m = {0.0};  // arc length at each route pose
  for (size_t i = 1; i < route.size(); ++i) {
    arc_m.push_back(arc_m.back() + (route[i].translation() - route[i - 1].translation()).norm());
  }
  const double route_m = arc_m.back();
  // A long route is split; so is a shorter one through dense clutter, where one QP over every
  // waypoint carries a hinge row per obstacle and segment and a correction re-plans the whole.
  bool split = route_m > config.route_split_above_m;
  if (!split && config.route_dense_obstacles_per_10m > 0.0 &&
      route_m > config.route_dense_split_above_m) {
    const size_t near = obstaclesNearRoute(context, config.d_min + config.collision_margin_m, route);
    split = 10.0 * static_cast<double>(near) / route_m >= config.route_dense_obstacles_per_10m;
    if (logEnabled(LogLevel::Debug)) {
      logPrintf(LogLevel::Debug, "route", "%.1f m, %zu obstacles near the coarse route: %s", route_m,
                near, split ? "dense, in segments" : "in one piece");
    }
  }
  if (!split || !(config.route_segment_m > 0.0)) {
    return planWithCorrections(context, config, request);
  }
  const auto t0 = Clock::now();
  auto remainingS = [&]() { return request.time_limit_s - 1e-3 * msSince(t0); };
  PlanResult result;
  const bool debug = logEnabled(LogLevel::Debug);
  // Pose on the route at arc length a_m (linear position, slerped attitude).
  auto routeAt = [&](double a_m, Eigen::Vector3d* tangent_map) {
    size_t i = 1;
    while (i + 1 < route.size() && arc_m[i] < a_m) ++i;
    const double span_m = arc_m[i] - arc_m[i - 1];
    const double u = span_m > 1e-12 ? std::clamp((a_m - arc_m[i - 1]) / span_m, 0.0, 1.0) : 1.0;
    if (tangent_map) {
      const Eigen::Vector3d d = route[i].translation() - route[i - 1].translation();
      *tangent_map = d.norm() > 1e-12 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitX();
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(route[i - 1].linear())
                     .slerp(u, Eigen::Quaterniond(route[i].linear()))
                     .toRotationMatrix();
    T.translation() = (1.0 - u) * route[i - 1].translation() + u * route[i].translation();
    return T;
  };
  // The route's poses from arc a_m to b_m, both ends interpolated: a segment's initial guess.
  auto routeStretch = [&](double a_m, double b_m) {
    std::vector<Eigen::Isometry3d> out = {routeAt(a_m, nullptr)};
    for (size_t i = 0; i < route.size(); ++i) {
      if (arc_m[i] > a_m + 1e-9 && arc_m[i] < b_m - 1e-9) out.push_back(route[i]);
    }
    out.push_back(routeAt(b_m, nullptr));
    return out;
  };
  try {
    // Via points on the coarse route, moved off obstacles.
    const int parts = static_cast<int>(std::ceil(route_m / config.route_segment_m));
    const double part_m = route_m / parts;
    std::vector<Eigen::Vector3d> vias;
    std::vector<double> via_arc_m;
    for (int k = 1; k < parts; ++k) {
      Eigen::Vector3d dir_map;
      const Eigen::Vector3d cut = routeAt(k * part_m, &dir_map).translation();
      const std::optional<Eigen::Vector3d> via =
          freeViaPoint(context, config.d_min, cut, dir_map,
                       config.route_via_clearance_ratio * config.d_min, config.route_via_search_m);
      if (via) {
        vias.push_back(*via);
        via_arc_m.push_back(k * part_m);
      }
      if (debug) {
        logPrintf(LogLevel::Debug, "route", "via %d at (%.1f, %.1f, %.1f): %s\n", k, cut.x(), cut.y(),
                     cut.z(),
                     !via ? "no free place, dropped"
                          : ((*via - cut).norm() < 1e-9
                                 ? "free"
                                 : ("moved " + std::to_string((*via - cut).norm()) + " m").c_str()));
      }
    }
    vias.push_back(request.goal_position_map);
    via_arc_m.push_back(route_m);

    // A segment gets at most segment_corrections corrections, with a short BiT-RRT: one that
    // needs more usually ends at a via point pinned against a large obstacle (beside a wreck's
    // side), which the next try skips.
    PlannerConfig segment_config = config;
    segment_config.max_corrections =
        std::min(config.max_corrections, std::max(0, config.route_segment_corrections));
    segment_config.correction_time_s =
        std::min(config.correction_time_s, config.route_segment_correction_time_s);
    result.waypoints_map.push_back(request.start_map);
    std::vector<size_t> joins = {0};  // indices of the segments' ends in the joined path
    size_t k = 0;
    while (k < vias.size()) {
      PlanRequest part;
      part.start_map = result.waypoints_map.back();
      PlanResult r;
      // First the next via point; if that fails, the one after it (skipping the failed one);
      // if that fails too, the rest of the route in one piece with the full configuration.
      for (int attempt = 0; attempt < 3; ++attempt) {
        const size_t target = attempt == 2 ? vias.size() - 1 : std::min(k + attempt, vias.size() - 1);
        if (attempt > 0 && target == k && attempt < 2) continue;  // nothing to skip
        const bool last = target + 1 == vias.size();
        part.goal_position_map = vias[target];
        part.goal_orientation_map =
            last ? request.goal_orientation_map : std::optional<Eigen::Quaterniond>();
        part.time_limit_s = std::max(1e-3, remainingS());
        part.seed = request.seed + 7919ul * (k + 1) + static_cast<unsigned long>(attempt);
        part.initial_guess_map.clear();
        if (guided) part.initial_guess_map = routeStretch(k > 0 ? via_arc_m[k - 1] : 0.0, via_arc_m[target]);
        r = planWithCorrections(context, attempt == 2 ? config : segment_config, part);
        result.corrections += r.corrections;
        result.iterations += r.iterations;
        for (const auto& v : r.virtual_obstacles_map) result.virtual_obstacles_map.push_back(v);
        if (debug) {
          logPrintf(LogLevel::Debug, "route", "segment to via %zu of %zu (try %d): %s, %zu waypoints, %.1f ms\n",
                       target + 1, vias.size(), attempt + 1, r.success ? "ok" : r.reason.c_str(),
                       r.waypoints_map.size(), r.time_ms);
        }
        if (r.success || remainingS() <= 0.0) {
          k = target + 1;
          break;
        }
      }
      if (r.waypoints_map.size() >= 2) {
        result.waypoints_map.insert(result.waypoints_map.end(), r.waypoints_map.begin() + 1,
                                    r.waypoints_map.end());
      }
      if (r.success) joins.push_back(result.waypoints_map.size() - 1);
      if (!r.success) {
        result.reason = "segment from (" + std::to_string(part.start_map.translation().x()) +
                        ", " + std::to_string(part.start_map.translation().y()) + "): " + r.reason;
        result.min_clearance_m = r.min_clearance_m;
        break;
      }
    }
    if (result.reason.empty() && config.route_join_detour_m > 0.0) {
      smoothJoins(context, segment_config, config.route_join_detour_m, joins, request.seed,
                  remainingS, &result.waypoints_map);
    }
    if (result.reason.empty()) {
      // The certificate: the joined path as a whole, as for every other plan.
      const ValidationResult val = context.validator->validate(result.waypoints_map, config.d_min, 0.01);
      result.success = val.valid;
      result.min_clearance_m = val.min_clearance_m;
      if (!val.valid) result.reason = val.reason.empty() ? "joined path not valid" : val.reason;
    }
  } catch (const std::exception& e) {
    result.success = false;
    result.reason = std::string("optimiser error: ") + e.what();
  }
  result.path_length_m = pathLength(result.waypoints_map);
  result.time_ms = msSince(t0);
  return result;
}

// ------------------------------------------------------------------ the aquanav / trajopt planner
namespace {

class OptimizerPlanner : public Planner {
 public:
  OptimizerPlanner(const PlanningContext& context, const PlannerConfig& config,
                   bool with_correction)
      : context_(context), config_(config), with_correction_(with_correction) {
    if (!with_correction_) {
      config_.max_corrections = 0;
      config_.init_bulge_directions = 0;  // the ablation: the optimiser from the straight line
    }
  }
  std::string name() const override { return with_correction_ ? "aquanav" : "trajopt"; }
  PlanResult plan(const PlanRequest& request) override {
    return with_correction_ ? planRoute(context_, config_, request)
                            : planWithCorrections(context_, config_, request);
  }

 private:
  PlanningContext context_;
  PlannerConfig config_;
  bool with_correction_;
};

}  // namespace

std::unique_ptr<Planner> makeOptimizerPlanner(const PlanningContext& context,
                                              const PlannerConfig& config, bool with_correction) {
  return std::make_unique<OptimizerPlanner>(context, config, with_correction);
}

}  // namespace aquanav
