#include "aquanav_ros/planner_reconfigure.h"

#include <boost/any.hpp>

#include <sstream>

namespace aquanav_ros {

std::vector<std::pair<std::string, std::string>> changedPlannerParams(
    const PlannerReconfigureConfig& now, const PlannerReconfigureConfig& before) {
  std::vector<std::pair<std::string, std::string>> changed;
  for (const auto& d : PlannerReconfigureConfig::__getParamDescriptions__()) {
    boost::any now_value, old_value;
    d->getValue(now, now_value);
    d->getValue(before, old_value);
    if (d->type == "double") {
      if (boost::any_cast<double>(now_value) == boost::any_cast<double>(old_value)) continue;
      std::ostringstream os;
      os.precision(17);
      os << boost::any_cast<double>(now_value);
      changed.emplace_back(d->name, os.str());
    } else if (d->type == "int") {
      if (boost::any_cast<int>(now_value) == boost::any_cast<int>(old_value)) continue;
      changed.emplace_back(d->name, std::to_string(boost::any_cast<int>(now_value)));
    } else if (d->type == "bool") {
      if (boost::any_cast<bool>(now_value) == boost::any_cast<bool>(old_value)) continue;
      changed.emplace_back(d->name, boost::any_cast<bool>(now_value) ? "true" : "false");
    }
  }
  return changed;
}

dynamic_reconfigure::Config reconfigureMessage(const aquanav::PlannerConfig& config,
                                               std::vector<std::string>* errors) {
  dynamic_reconfigure::Config msg;
  for (const auto& d : PlannerReconfigureConfig::__getParamDescriptions__()) {
    try {
      const std::string text = aquanav::getPlannerParam(config, d->name);
      if (d->type == "double") {
        dynamic_reconfigure::DoubleParameter v;
        v.name = d->name;
        v.value = std::stod(text);
        msg.doubles.push_back(v);
      } else if (d->type == "int") {
        dynamic_reconfigure::IntParameter v;
        v.name = d->name;
        v.value = std::stoi(text);
        msg.ints.push_back(v);
      } else if (d->type == "bool") {
        dynamic_reconfigure::BoolParameter v;
        v.name = d->name;
        v.value = text == "true" || text == "1";
        msg.bools.push_back(v);
      }
    } catch (const std::exception& e) {
      if (errors) errors->push_back(e.what());
    }
  }
  return msg;
}

}  // namespace aquanav_ros
