/**
 * @file corrector.h
 * @brief Iterative BiT-RRT correction of the optimiser (paper section III-C, the novel step):
 * when the optimum fails the independent clearance check, a virtual obstacle (a sphere of radius
 * virtual_obstacle_ratio * d_min) is placed at the waypoint with the highest collision cost,
 * BiT-RRT plans a new initialisation that avoids the real obstacles with a reduced clearance
 * (correction_clearance_ratio * d_min) and every virtual obstacle so far, and the optimiser runs
 * again from it; up to max_corrections times.
 *
 * Header depends on Eigen and std only.
 */
#pragma once

#include <Eigen/Geometry>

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

 private:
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

}  // namespace aquanav
