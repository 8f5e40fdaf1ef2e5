/**
 * @file trajectory_optimizer.h
 * @brief Trajopt-style SE(3) trajectory optimiser (paper section III-B; Schulman et al. 2013,
 * "Finding locally optimal, collision-free trajectories with sequential convex optimization").
 *
 * N waypoints T_k in SE(3); the start is fixed, the goal position is fixed, the goal attitude is
 * fixed when given and free otherwise. Each free waypoint has 6 variables: a position increment
 * and a rotation increment omega in its local tangent space (R_k <- R_k * Exp(omega) after each
 * accepted step, so no quaternion constraint is needed). The SQP is Trajopt's l1-penalty
 * trust-region method; every convex subproblem is a QP solved by DAQP (dense dual active set),
 * or by ProxSuite's ProxQP (sparse) for large ones and as fallback (PlannerConfig qp_*).
 *
 * Header depends on Eigen and std only (ProxSuite stays in the .cpp).
 */
#pragma once

#include <Eigen/Geometry>

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/planning/planner_config.h"

namespace aquanav {

/**
 * @brief Swept-volume distance oracle: signed distances between the body swept from T0 to T1
 * and every obstacle closer than query_radius_m, with witnesses (normal_map, t,
 * point_body_local) for linearisation. CollisionWorld::sweptDistances in the planner; analytic
 * oracles in tests.
 */
using SweptDistanceFn = std::function<std::vector<DistanceResult>(
    const Eigen::Isometry3d& T0_map_body, const Eigen::Isometry3d& T1_map_body,
    double query_radius_m)>;

/// One trajectory optimisation problem.
struct OptimizerProblem {
  /// Initial trajectory, N >= 2 waypoints. Element 0 is taken as the (fixed) start pose; the
  /// last element's position is replaced by goal_position_map (and its attitude by
  /// goal_orientation_map when given). Positions are clamped into bounds_map.
  std::vector<Eigen::Isometry3d> initial_map;
  /// Further initialisations (after Trajopt's multiple initialisations: Schulman et al., IJRR
  /// 2014, retry from via-point initialisations when the straight line fails): the SQP starts
  /// from whichever of initial_map and these has the lowest merit at the first penalty round's
  /// weights, so each costs one evaluation instead of one optimisation.
  /// Entries whose waypoint count differs from initial_map's are ignored; their first pose and
  /// last position are replaced like initial_map's.
  std::vector<std::vector<Eigen::Isometry3d>> alternative_initial_map;
  /// Fixed goal position [m, map].
  Eigen::Vector3d goal_position_map = Eigen::Vector3d::Zero();
  /// Goal attitude; empty = free (optimised).
  std::optional<Eigen::Quaterniond> goal_orientation_map;
  /// Waypoint positions must stay inside this box [m, map].
  Eigen::AlignedBox3d bounds_map{Eigen::Vector3d::Constant(-1e3), Eigen::Vector3d::Constant(1e3)};
  /// Water surface height [m, map]: no body corner above it; depth cost of paper eq. 1 below it.
  double surface_z = 0.0;
  /// Body box (length x, width y, height z) [m].
  Eigen::Vector3d body_size_m{0.65, 0.45, 0.13};
  /// Swept distances; empty function = obstacle-free world.
  SweptDistanceFn swept_distances;
  /// Wall-time budget of this optimisation [s]; <= 0 = only the iteration limit.
  double time_limit_s = 0.0;
  /// Give up ("stuck in collision") when a penalty round ends with a collision hinge
  /// max(0, d_min - d) above this [m] - set by a caller that has a better initialisation to try
  /// (the correction step); +inf = run every penalty round.
  double abandon_hinge_m = std::numeric_limits<double>::infinity();
  /// Give up ("stuck in collision", OptimizerResult::abandoned_deep) as soon as an accepted step
  /// leaves a swept segment more than this deep inside an obstacle (collision hinge above
  /// d_min + this) [m], without finishing the round - for an initialisation that may run
  /// through walls (the straight line, the bulges), where a step that does not pull it out
  /// leaves the SQP crawling (as on wreck) towards a failure;
  /// +inf = never.
  double abandon_penetration_m = std::numeric_limits<double>::infinity();
  /// Penalty rounds to skip: the first round starts at the weights of round skip (obstacle and
  /// constraint weights times merit_coeff_increase_ratio^skip). For an initialisation known to
  /// be collision-free whose other costs would pull it into collision at the first round's
  /// weights (the rolled re-initialisation of a slot), so that the SQP stays near it.
  int skip_penalty_rounds = 0;
};

/// How an optimisation ended (after Trajopt's OptStatus).
enum class OptStatus {
  Converged,            ///< converged with every constraint and hinge within cnt_tolerance
  ConstraintsViolated,  ///< penalty rounds exhausted (or no descent) with violations left
  StuckInCollision,     ///< abandoned deep in an obstacle (abandon_* of OptimizerProblem)
  IterationLimit,       ///< max_iterations reached
  TimeLimit,            ///< OptimizerProblem's time limit reached
  QpFailure,            ///< no QP could be solved (or fewer than two waypoints)
};

/// "converged", "constraints violated", "stuck in collision", "iteration limit", "time limit",
/// "qp failure".
const char* toString(OptStatus status);

/// Outcome of one optimisation.
struct OptimizerResult {
  /// Optimised waypoints (same count as the initial trajectory).
  std::vector<Eigen::Isometry3d> waypoints_map;
  /// True iff the SQP converged (model improvement below tolerance or trust region collapsed)
  /// with every constraint and collision hinge within cnt_tolerance.
  bool converged = false;
  /// How the SQP stopped; compare this, not the text.
  OptStatus code = OptStatus::QpFailure;
  /// toString(code), for reports and logs.
  std::string status;
  int iterations = 0;      ///< convexifications (SQP iterations), all penalty rounds
  int qp_solves = 0;       ///< QPs solved (trust-region trials included)
  int qp_fallbacks = 0;    ///< of those, QPs DAQP refused and ProxQP solved instead
  int distance_queries = 0;  ///< swept-volume oracle calls (one per segment per evaluation)
  int penalty_rounds = 0;  ///< penalty rounds run (1 + penalty increases)
  /// The initialisation the SQP started from: 0 = initial_map, i = alternative_initial_map[i-1].
  int initialisation = 0;
  /// Stopped by OptimizerProblem::abandon_penetration_m (status "stuck in collision").
  bool abandoned_deep = false;
  /// Final merit and its parts (at the final penalty weights).
  double merit = 0.0;
  double cost = 0.0;                ///< length + rotation + depth + collision terms
  double collision_hinge_m = 0.0;   ///< sum over (segment, obstacle) of max(0, d_min - d) [m]
  double constraint_violation = 0.0;  ///< sum of |violations| of surface / level constraints
  /// Smallest swept distance of any segment to any obstacle in range [m]; +inf if none in range.
  double min_swept_distance_m = 0.0;
  /// Collision cost attributed to each waypoint: half the hinge sum of each adjacent segment [m].
  std::vector<double> waypoint_collision_cost;
  /// Merit after every accepted step, the initial merit first; penalty_round_of_merit[i] is the
  /// penalty round in which merit_history[i] was measured (merit is comparable within a round).
  std::vector<double> merit_history;
  std::vector<int> penalty_round_of_merit;
  double time_ms = 0.0;  ///< wall time [ms]
  double distance_ms = 0.0;  ///< part of time_ms spent in the swept-distance oracle [ms]
  double qp_ms = 0.0;        ///< part of time_ms spent building and solving QPs [ms]
};

/**
 * @brief l1-penalty SQP with a trust region (Schulman et al. 2013, Alg. 1), costs of paper
 * III-B: length_coeff * sum |x_{k+1}-x_k|^2, length_coeff * rotation_coeff * sum
 * |Log(R_k^T R_{k+1})|^2, the swept-volume hinge obstacle_coeff * sum max(0, d_min - d), the depth
 * cost of paper eq. 1, and the constraints (bounds, body below the surface, max depth,
 * keep_level / face_floor).
 *
 * Thread safety: optimize() is const and may run concurrently on one object if the oracle allows.
 */
class TrajectoryOptimizer {
 public:
  explicit TrajectoryOptimizer(const PlannerConfig& config);
  /// Optimises; never throws for bad geometry (returns status instead).
  OptimizerResult optimize(const OptimizerProblem& problem) const;
  const PlannerConfig& config() const { return config_; }

 private:
  PlannerConfig config_;
};

/// Waypoint count for a path of this length: ceil(length / waypoint_spacing_m) + 1, clamped to
/// [min_waypoints, max_waypoints] (and to >= 2).
int waypointCount(double length_m, const PlannerConfig& config);

/// Straight line from the start to the goal position: positions evenly spaced, attitude slerped
/// from the start to the goal attitude (the start attitude when the goal attitude is free).
std::vector<Eigen::Isometry3d> straightLineTrajectory(
    const Eigen::Isometry3d& start_map, const Eigen::Vector3d& goal_position_map,
    const std::optional<Eigen::Quaterniond>& goal_orientation_map, int num_waypoints);

/**
 * @brief Bulged initialisations around a straight line (a path from straightLineTrajectory):
 * `directions` copies whose interior waypoints are moved by amplitude_m * sin(pi s) (s = arc
 * fraction, 0 at the start and 1 at the goal) across the line, attitudes unchanged.
 * directions 4: left, right, up, down (left = map z x line direction, horizontal; up completes
 * the frame; a vertical line takes map x as left); 8: also the four diagonals. Other counts
 * are clamped to 0, 4 or 8. They let the optimiser start in another homotopy class than the
 * straight line's nearest-side detours (pool_d: three staggered pipes, which the straight line
 * weaves through, all passed on one side is 0.1 m shorter).
 */
std::vector<std::vector<Eigen::Isometry3d>> bulgedTrajectories(
    const std::vector<Eigen::Isometry3d>& line_map, double amplitude_m, int directions);

/// Resamples a path to num_waypoints poses evenly spaced in arc length (linear position, slerp
/// attitude); by index when the path has no length. Returns the input if it has < 2 poses.
std::vector<Eigen::Isometry3d> resamplePath(const std::vector<Eigen::Isometry3d>& path_map,
                                            int num_waypoints);

}  // namespace aquanav
