#include "aquanav_core/planning/planner.h"

#include "aquanav_core/collision/collision_world.h"

#include <exception>

namespace aquanav {

PlanResult planQuery(const std::string& planner, const PlanningContext& context,
                     const PlannerConfig& config, const PlanRequest& request,
                     double validator_tolerance_m) {
  PlanResult result;
  Scene query = *context.scene;
  query.start.position_map = request.start_map.translation();
  query.start.orientation_map = Eigen::Quaterniond(request.start_map.rotation());
  query.goal.position_map = request.goal_position_map;
  query.goal.orientation_map = request.goal_orientation_map;
  result.reason = checkQuery(query, *context.world);
  if (!result.reason.empty()) return result;
  try {
    result = makePlanner(planner, context, config)->plan(request);
  } catch (const std::exception& e) {
    result.success = false;
    result.reason = std::string("planner error: ") + e.what();
  }
  if (result.success) {
    const auto check = context.validator->validate(result.waypoints_map, config.d_min,
                                                    validator_tolerance_m);
    result.min_clearance_m = check.min_clearance_m;
    if (!check.valid) {
      result.success = false;
      result.reason = "validator rejected the plan: " + check.reason;
    }
  }
  return result;
}

}  // namespace aquanav
