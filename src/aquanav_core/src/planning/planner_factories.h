// Internal: constructors of the concrete planners, dispatched by makePlanner().
#pragma once

#include <memory>
#include <string>

#include "aquanav_core/planning/planner.h"

namespace aquanav {

/// OMPL baseline planner ("bitrrt", "rrtconnect", "rrtstar", "bitstar"); ompl_planners.cpp.
std::unique_ptr<Planner> makeOmplPlanner(const std::string& name, const PlanningContext& context,
                                         const PlannerConfig& config);

/// The optimiser: with_correction = true is `aquanav` (iterative BiT-RRT correction, paper
/// III-C), false is `trajopt` (optimiser alone from a straight line); trajectory_optimizer.cpp.
std::unique_ptr<Planner> makeOptimizerPlanner(const PlanningContext& context,
                                              const PlannerConfig& config, bool with_correction);

}  // namespace aquanav
