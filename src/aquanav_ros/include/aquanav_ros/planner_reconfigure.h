/**
 * @file planner_reconfigure.h
 * @brief dynamic_reconfigure of the planner nodelet: the same parameter names as
 * aquanav::PlannerConfig (setPlannerParam / getPlannerParam), converted both ways.
 */
#pragma once

#include <dynamic_reconfigure/Config.h>

#include <string>
#include <utility>
#include <vector>

#include "aquanav_core/planning/planner_config.h"
#include "aquanav_ros/PlannerReconfigureConfig.h"

namespace aquanav_ros {

/// The parameters whose values differ between two reconfigure configs, as (name, text) ready for
/// aquanav::setPlannerParam.
std::vector<std::pair<std::string, std::string>> changedPlannerParams(
    const PlannerReconfigureConfig& now, const PlannerReconfigureConfig& before);

/// The reconfigure message of a PlannerConfig (every parameter the .cfg declares); a parameter
/// that cannot be converted is skipped and its error appended to *errors.
dynamic_reconfigure::Config reconfigureMessage(const aquanav::PlannerConfig& config,
                                               std::vector<std::string>* errors);

}  // namespace aquanav_ros
