#include <stdexcept>

#include "aquanav_core/planning/ompl_planners.h"
#include "aquanav_core/planning/planner.h"
#include "planner_factories.h"

namespace aquanav {

std::vector<std::string> plannerNames() {
  std::vector<std::string> names = {"aquanav", "trajopt"};
  for (const auto& n : omplPlannerNames()) names.push_back(n);
  return names;
}

std::unique_ptr<Planner> makePlanner(const std::string& name, const PlanningContext& context,
                                     const PlannerConfig& config) {
  if (!context.scene || !context.world || !context.validator) {
    throw std::invalid_argument("makePlanner: incomplete PlanningContext");
  }
  if (name == "aquanav") return makeOptimizerPlanner(context, config, true);
  if (name == "trajopt") return makeOptimizerPlanner(context, config, false);
  for (const auto& n : omplPlannerNames()) {
    if (n == name) return makeOmplPlanner(name, context, config);
  }
  throw std::invalid_argument("unknown planner '" + name + "'");
}

double pathLength(const std::vector<Eigen::Isometry3d>& waypoints_map) {
  double length_m = 0.0;
  for (size_t i = 1; i < waypoints_map.size(); ++i) {
    length_m += (waypoints_map[i].translation() - waypoints_map[i - 1].translation()).norm();
  }
  return length_m;
}

}  // namespace aquanav
