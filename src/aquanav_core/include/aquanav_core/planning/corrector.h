/**
 * @file corrector.h
 * @brief Iterative BiT-RRT correction of the optimiser (paper section III-C, the novel step):
 * when the optimum fails the independent clearance check, a virtual obstacle (a sphere of radius
 * virtual_obstacle_ratio * d_min) is placed at the waypoint with the highest collision cost,
 * BiT-RRT plans a new initialisation that avoids the real obstacles with a reduced clearance
 * (correction_clearance_ratio * d_min) and every virtual obstacle so far, and the optimiser runs
 * again from it; up to max_corrections times.
 *
 * Each correction first tries the local variant (this project's addition, still step III-C):
 * BiT-RRT only across the failed optimum's blocked stretch around the worst waypoint, within a
 * box around it, spliced into the optimum; the start-to-goal query when that finds nothing
 * within correction_local_time_s. BiT-RRT's states come in random attitudes (uniform SO(3)
 * samples); they are replaced by the slerp between the path's end attitudes wherever the
 * motions stay valid, which the optimiser's rotation cost prefers.
 *
 * Header depends on Eigen and std only.
 */
#pragma once

#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

#include "aquanav_core/planning/planner.h"
#include "aquanav_core/planning/planner_config.h"

namespace aquanav {

/// A sphere placed by the correction step; only the BiT-RRT re-initialisation avoids it.
struct VirtualObstacle {
  Eigen::Vector3d center_map = Eigen::Vector3d::Zero();  ///< [m, map]
  double radius_m = 0.0;                                 ///< [m]
};

/// Distance between a body box at T_map_body (size: length x, width y, height z) and a point
/// [m]; 0 when the point is inside the box.
double bodyPointDistance(const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& body_size_m,
                         const Eigen::Vector3d& point_map);

/**
 * @brief Index of the interior waypoint with the highest collision cost (paper III-C). When no
 * waypoint has a positive cost (the optimiser's swept hulls were clear but the validator was
 * not), the interior waypoint nearest to fallback_position_map. -1 if there is no interior one.
 */
int worstWaypoint(const std::vector<Eigen::Isometry3d>& waypoints_map,
                  const std::vector<double>& waypoint_collision_cost,
                  const Eigen::Vector3d& fallback_position_map);

/// One BiT-RRT re-initialisation.
struct CorrectionStep {
  bool ok = false;                          ///< BiT-RRT found a path
  std::vector<Eigen::Isometry3d> path_map;  ///< its waypoints, start and goal included
  double time_ms = 0.0;
  std::string reason;                       ///< "" when ok
  /// The path is a local correction spliced into the failed optimum (Corrector::replanLocal),
  /// not a BiT-RRT query from the start to the goal.
  bool local = false;
};

/// Waypoints first .. last (indices into a failed optimum) that a local correction re-plans;
/// both ends are kept and the BiT-RRT path between them replaces the waypoints in between.
struct CorrectionWindow {
  int first = -1;  ///< the last collision-free waypoint before the worst one (-1: no window)
  int last = -1;   ///< the first collision-free waypoint after the worst one
  bool valid() const { return first >= 0 && last > first + 1; }
};

/// Holds the virtual obstacles of one planning query and runs the BiT-RRT re-initialisations.
class Corrector {
 public:
  Corrector(const PlanningContext& context, const PlannerConfig& config);

  /**
   * @brief Adds a virtual sphere of radius virtual_obstacle_ratio * d_min at center_map, shrunk
   * so that the start and goal bodies stay outside it. Returns false (nothing added) if it would
   * be smaller than 1 cm.
   */
  bool addVirtualObstacle(const Eigen::Vector3d& center_map, const PlanRequest& request);
  const std::vector<VirtualObstacle>& virtualObstacles() const { return virtual_obstacles_; }

  /// BiT-RRT validity: inside the bounds, body below the surface, body clear of the real
  /// obstacles by correction_clearance_ratio * d_min and of every virtual obstacle.
  bool isValid(const Eigen::Isometry3d& T_map_body) const;

  /// Runs BiT-RRT (solveOmpl("bitrrt")) from the start to the goal within time_limit_s.
  CorrectionStep replan(const PlanRequest& request, double time_limit_s, unsigned long seed) const;

  /**
   * @brief The stretch of a failed optimum around its worst waypoint that is in collision: from
   * the last waypoint before `worst` to the first after it whose adjacent swept segments are
   * clear of d_min (waypoint_collision_cost 0) and whose body isValid(), the start and the goal
   * at the latest. Invalid window when worst is not an interior waypoint or an end is invalid.
   * With all_stretches the window spans every blocked stretch instead, from the clear waypoint
   * before the first interior waypoint with collision cost to the one after the last: for an
   * optimum abandoned while still running through walls (OptimizerResult::abandoned_deep),
   * whose every crossing needs re-planning (wreck: both sides of the hull in one correction,
   * not one correction per side).
   */
  CorrectionWindow collisionWindow(const std::vector<Eigen::Isometry3d>& path_map,
                                   const std::vector<double>& waypoint_collision_cost, int worst,
                                   bool all_stretches = false) const;

  /**
   * @brief Local correction (paper III-C restricted to the blocked stretch): BiT-RRT with the
   * same validity as replan() (reduced clearance, every virtual obstacle), from path_map[first]
   * to path_map[last] (its attitude fixed), sampling only the box around the window's waypoints
   * grown by correction_local_margin_m on every side (within the scene bounds). On success
   * CorrectionStep::path_map is path_map[0 .. first], the BiT-RRT path, path_map[last .. end]:
   * a start-to-goal initialisation whose parts outside the window are the optimiser's own.
   */
  CorrectionStep replanLocal(const std::vector<Eigen::Isometry3d>& path_map,
                             const CorrectionWindow& window, double time_limit_s,
                             unsigned long seed) const;

  /**
   * @brief Drops the vertices a straight motion can bypass: from each kept vertex, the next one
   * kept is the furthest whose motion from it is valid (motionValid: the correction's validity,
   * virtual obstacles included), else its successor. The result is a subsequence of path_map
   * with the same ends and no new edge that is not valid.
   *
   * For a local correction: its splice keeps the failed optimum's waypoints outside the window,
   * which lie against the obstacle it was stuck on, so the spliced path detours (window: 17-21 m
   * against an optimum of 14.4 m) and resamples to more waypoints than needed. Deterministic and
   * longest-cut-first, unlike OMPL's randomised reduceVertices() / shortcutPath(), which the
   * BiT-RRT path itself already went through.
   */
  std::vector<Eigen::Isometry3d> shortcut(const std::vector<Eigen::Isometry3d>& path_map) const;

 private:
  /// BiT-RRT from start_map to the goal pose with isValid(), sampling positions in bounds_map.
  CorrectionStep solveBitRrt(const Eigen::Isometry3d& start_map,
                             const Eigen::Vector3d& goal_position_map,
                             const std::optional<Eigen::Quaterniond>& goal_orientation_map,
                             const Eigen::AlignedBox3d& bounds_map, double time_limit_s,
                             unsigned long seed) const;

  /// Replaces the attitude of every interior pose of a BiT-RRT path by the slerp between the
  /// path's end attitudes at its arc-length fraction, where the pose and the motions to both
  /// neighbours stay motionValid().
  void steadyAttitudes(std::vector<Eigen::Isometry3d>* path_map) const;

  /// isValid() along the interpolated motion (linear position, slerp attitude, as OMPL's SE(3)
  /// interpolation) at most checkStepM() of body-point displacement apart, both ends included.
  bool motionValid(const Eigen::Isometry3d& T0_map_body, const Eigen::Isometry3d& T1_map_body) const;

  /// Largest body-point displacement between two checks of a correction motion [m].
  double checkStepM() const;

  PlanningContext context_;
  PlannerConfig config_;
  std::vector<VirtualObstacle> virtual_obstacles_;
  std::vector<Eigen::Vector3d> corners_body_;
};

/**
 * @brief The optimiser planner: optimise from the initial guess (request.initial_guess_map, or
 * the straight line with slerped attitude), validate with context.validator, and while it fails
 * and config.max_corrections allows, correct (Corrector) and optimise again. `trajopt` is this
 * with max_corrections = 0. Respects request.time_limit_s overall; never throws.
 *
 * Before a correction, when the failed optimum is pinched between two obstacles pushing from
 * opposite sides at its worst waypoint (a gap the upright body does not fit), the same
 * initialisation is optimised once more with the body turned thin side across the gap there (a
 * 90 deg roll for a vertical slot) - this project's addition to paper III-C, at most twice per
 * query, not counted in PlanResult::corrections (it places no virtual obstacle).
 */
PlanResult planWithCorrections(const PlanningContext& context, const PlannerConfig& config,
                               const PlanRequest& request);

/**
 * @brief The `aquanav` planner's query: planWithCorrections, in segments when the coarse route
 * is longer than config.route_split_above_m, or longer than route_dense_split_above_m with
 * route_dense_obstacles_per_10m or more obstacles near it per 10 m (dense clutter), so that a query's cost grows linearly with the
 * route instead of with the cube of one QP over every waypoint (a correction there re-plans the
 * whole route). This project's addition: the paper optimises one trajectory per query (section
 * III-B) and corrects it as a whole (III-C). The route_* parameters of PlannerConfig set it.
 *
 * The coarse route is the caller's initial guess (replanning: the rest of the previous plan) or
 * else the straight start-goal line, cut into equal parts (by arc length) no longer than
 * route_segment_m; each interior cut point is a via point, moved to the nearest free place
 * (route_via_clearance_ratio * d_min clear, searched up, sideways and down within
 * route_via_search_m) when an obstacle or the seabed covers it, and dropped when there is none.
 * planWithCorrections then plans each segment from the previous segment's final pose (attitude
 * included) to the next via point (free attitude; the request's goal attitude on the last one),
 * from the guess's stretch between them when there is a guess, with at most
 * route_segment_corrections corrections of route_segment_correction_time_s each. The joined path
 * is validated once more as a whole by context.validator, the same check as every other plan.
 * A segment that fails is re-planned to the via point after its own; if that fails too, the
 * rest of the route is planned in one piece with the full configuration. Joins where the path
 * bends round an obstacle just before or after a via point are re-optimised over a window
 * across them (route_join_detour_m), so a via point does not pin the route there.
 */
PlanResult planRoute(const PlanningContext& context, const PlannerConfig& config,
                     const PlanRequest& request);

}  // namespace aquanav
