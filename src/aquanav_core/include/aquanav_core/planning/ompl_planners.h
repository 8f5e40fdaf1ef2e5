/**
 * @file ompl_planners.h
 * @brief OMPL planning in SE(3) inside the scene bounds, used by the baselines (`bitrrt`,
 * `rrtconnect`, `rrtstar`, `bitstar`) and by the correction step of the optimiser (BiT-RRT
 * around virtual obstacles, paper section III-C). Header is OMPL-free.
 */
#pragma once

#include <Eigen/Geometry>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {

/// One OMPL query.
struct OmplQuery {
  Eigen::Isometry3d start_map = Eigen::Isometry3d::Identity();
  Eigen::Vector3d goal_position_map = Eigen::Vector3d::Zero();
  /// Empty: free goal attitude (the planner picks one, e.g. level and facing along the path).
  std::optional<Eigen::Quaterniond> goal_orientation_map;
  double time_limit_s = 1.0;
  unsigned long seed = 0;
  /// State validity: true iff the body at this pose is acceptable (clearance, bounds, surface).
  std::function<bool(const Eigen::Isometry3d&)> is_valid;
  /// Run OMPL's path simplification on the solution.
  bool simplify = true;
};

struct OmplResult {
  bool solved = false;            ///< exact solution found within the time limit
  std::vector<Eigen::Isometry3d> path_map;  ///< waypoints, start and goal included
  double time_ms = 0.0;           ///< planning + simplification wall time
  std::string reason;             ///< "" when solved
};

/// Names accepted by solveOmpl: "bitrrt", "rrtconnect", "rrtstar", "bitstar".
std::vector<std::string> omplPlannerNames();

/**
 * @brief Solves one query with the named OMPL planner in SE(3) within scene.bounds, with
 * parameters from config (range, goal bias, BiT-RRT temperature, BIT* batch size, motion
 * resolution). Throws std::invalid_argument for an unknown planner name.
 */
OmplResult solveOmpl(const std::string& planner_name, const Scene& scene,
                     const PlannerConfig& config, const OmplQuery& query);

}  // namespace aquanav
