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

#include "aquanav_core/planning/planner.h"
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
  /// With simplify: false = PathSimplifier::simplify() until it stops improving or the time
  /// limit (the baselines); true = one reduceVertices and one shortcutPath pass (the correction
  /// step, whose path only initialises the optimiser, paper III-C).
  bool quick_simplify = false;
  /// Optional signed clearance of the body at a pose [m]. When set, BiT-RRT plans on the
  /// clearance costmap c(x) = 1 / max(clearance, 0.01 m) [1/m] (T-RRT transition test on
  /// mechanical work, Jaillet et al. 2010); when empty BiT-RRT uses OMPL's default objective
  /// (MechanicalWorkOptimizationObjective with constant state cost). The baseline planner sets
  /// it only with PlannerConfig::bitrrt_clearance_cost.
  std::function<double(const Eigen::Isometry3d&)> clearance_m;
};

struct OmplResult {
  bool solved = false;            ///< exact solution found within the time limit
  std::vector<Eigen::Isometry3d> path_map;  ///< waypoints, start and goal included
  double time_ms = 0.0;           ///< planning + simplification wall time
  std::string reason;             ///< "" when solved
};

/**
 * @brief Goal attitude used when the query leaves it free: level (roll = pitch = 0) with yaw
 * along start->goal (horizontal projection; start yaw when start and goal are vertically
 * aligned); if that pose is invalid, yaw offsets of +-15, +-30, ... +-180 deg are tried in turn.
 * Returns the query's own orientation when it has one (valid or not), and nullopt when no level
 * attitude is valid.
 */
std::optional<Eigen::Quaterniond> chooseGoalOrientation(const OmplQuery& query);

/// Routes OMPL's console output to stderr (never stdout) and sets OMPL's log level to warnings.
/// Idempotent; solveOmpl() calls it.
void configureOmplLogging();

/**
 * @brief Seeds OMPL's process-global seed sequence (ompl::RNG::setSeed). Only the first call
 * before any OMPL random generator exists has an effect. solveOmpl() seeds the samplers,
 * planners and simplifier it creates from OmplQuery::seed itself; the global seed only matters
 * for generators OMPL keeps private (BIT*'s implicit graph and informed sampler).
 */
void setOmplGlobalSeed(unsigned long seed);

/**
 * @brief The state validity rule of the OMPL baselines: position inside scene.bounds, every body
 * corner at least ompl_check_step_m / 2 below surface_z (covers a corner's rise between two
 * motion checks), and body clearance >= d_min (CollisionWorld::bodyClear). Keeps the context's
 * shared pointers alive.
 */
std::function<bool(const Eigen::Isometry3d&)> makeBaselineValidity(const PlanningContext& context,
                                                                   const PlannerConfig& config);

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
