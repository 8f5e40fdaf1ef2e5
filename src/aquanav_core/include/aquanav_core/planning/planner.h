/**
 * @file planner.h
 * @brief One interface for every planner: the optimiser with correction (`aquanav`), the
 * optimiser alone (`trajopt`) and the OMPL baselines (`bitrrt`, `rrtconnect`, `rrtstar`,
 * `bitstar`). "One test body, every planner" runs against this interface.
 */
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {

struct PlanRequest {
  Eigen::Isometry3d start_map = Eigen::Isometry3d::Identity();
  Eigen::Vector3d goal_position_map = Eigen::Vector3d::Zero();
  std::optional<Eigen::Quaterniond> goal_orientation_map;  ///< empty: free goal attitude
  double time_limit_s = 1.0;
  unsigned long seed = 0;
  /// Optional initial guess (warm start), e.g. the rest of the previous plan. Empty: planner's own.
  std::vector<Eigen::Isometry3d> initial_guess_map;
};

struct PlanResult {
  bool success = false;  ///< a path was found AND passed the PathValidator
  std::vector<Eigen::Isometry3d> waypoints_map;
  double time_ms = 0.0;        ///< planning wall time
  double min_clearance_m = 0;  ///< from the independent validator
  double path_length_m = 0.0;  ///< polyline length through waypoint positions
  int corrections = 0;         ///< warm-start corrections used (aquanav only)
  int iterations = 0;          ///< optimiser SQP iterations (all rounds), 0 for OMPL planners
  std::string reason;          ///< "" on success, else a short cause
  /// Virtual obstacles placed by the correction step (centres; radius = d_min) - for markers.
  std::vector<Eigen::Vector3d> virtual_obstacles_map;
};

/// The world a planner plans in. The planner does not own or mutate it.
struct PlanningContext {
  std::shared_ptr<const Scene> scene;            ///< bounds, surface, vehicle size
  std::shared_ptr<const CollisionWorld> world;   ///< obstacles (incl. map hulls)
  std::shared_ptr<const PathValidator> validator;  ///< independent check
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  /// Plans; never throws for infeasible queries (success=false with a reason instead).
  virtual PlanResult plan(const PlanRequest& request) = 0;
};

/// Planner names accepted by makePlanner, in report order.
std::vector<std::string> plannerNames();

/**
 * @brief Creates a planner by name. Throws std::invalid_argument for an unknown name.
 */
std::unique_ptr<Planner> makePlanner(const std::string& name, const PlanningContext& context,
                                     const PlannerConfig& config);

/**
 * @brief One plan on a known map as the planner nodelet makes it: the query checked first
 * (checkQuery: start or goal in collision, out of bounds, above the surface; its one-line cause
 * as the reason), then the planner, then the independent validator with validator_tolerance_m
 * (a success it rejects becomes a failure). Never throws for a bad query or a planner error.
 */
PlanResult planQuery(const std::string& planner, const PlanningContext& context,
                     const PlannerConfig& config, const PlanRequest& request,
                     double validator_tolerance_m);

/// Polyline length through waypoint positions [m].
double pathLength(const std::vector<Eigen::Isometry3d>& waypoints_map);

}  // namespace aquanav
