#include "aquanav_core/planning/planner_config.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <variant>

namespace aquanav {
namespace {

using Member = std::variant<double PlannerConfig::*, int PlannerConfig::*, bool PlannerConfig::*>;

/// Allowed values of a parameter, as OMPL's declareParam range: checked by setPlannerParam and
/// printed in the parameter table. Default: any finite value of the type.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;       ///< lo itself excluded
  std::vector<double> only;   ///< a discrete set instead of an interval, if not empty

  bool contains(double v) const {
    if (!only.empty()) return std::find(only.begin(), only.end(), v) != only.end();
    return (lo_open ? v > lo : v >= lo) && v <= hi;
  }
};

Range above(double lo) { return Range{lo, std::numeric_limits<double>::infinity(), true, {}}; }
Range atLeast(double lo) { return Range{lo, std::numeric_limits<double>::infinity(), false, {}}; }
Range between(double lo, double hi) { return Range{lo, hi, false, {}}; }
Range oneOf(std::vector<double> values) {
  Range r;
  r.only = std::move(values);
  return r;
}

struct Entry {
  const char* name;
  Member member;
  const char* doc;
  Range range = Range();
};

// The one table of parameter names. Keep docs in sync with planner_config.h field comments.
const std::vector<Entry>& table() {
  static const std::vector<Entry> entries = {
      {"d_min", &PlannerConfig::d_min, "required clearance D_min [m] (paper 0.6; window 1.0)", above(0)},
      {"seed_offset", &PlannerConfig::seed_offset, "added to the per-run seed"},
      {"waypoint_spacing_m", &PlannerConfig::waypoint_spacing_m,
       "one waypoint per this straight-line distance [m] (paper 1.5)", above(0)},
      {"min_waypoints", &PlannerConfig::min_waypoints, "smallest waypoint count (start, goal incl.)", atLeast(2)},
      {"max_waypoints", &PlannerConfig::max_waypoints, "largest waypoint count"},
      {"length_coeff", &PlannerConfig::length_coeff, "path-length cost weight (paper 100)"},
      {"rotation_coeff", &PlannerConfig::rotation_coeff, "attitude-change cost weight [1/rad^2]"},
      {"obstacle_coeff", &PlannerConfig::obstacle_coeff,
       "swept-volume collision hinge weight (paper 200)"},
      {"collision_margin_m", &PlannerConfig::collision_margin_m,
       "obstacles beyond d_min + this are not linearised [m]"},
      {"depth_coeff", &PlannerConfig::depth_coeff, "depth cost weight (paper eq. 1)"},
      {"depth_eps_m", &PlannerConfig::depth_eps_m, "epsilon of paper eq. 1 [m]"},
      {"max_depth_m", &PlannerConfig::max_depth_m, "maximum depth below the surface [m], 0 = off"},
      {"keep_level", &PlannerConfig::keep_level, "constrain roll and pitch to zero"},
      {"face_floor", &PlannerConfig::face_floor, "keep the camera facing the floor"},
      {"trust_box_size_m", &PlannerConfig::trust_box_size_m, "initial trust region, positions [m]"},
      {"trust_box_size_rad", &PlannerConfig::trust_box_size_rad,
       "initial trust region, rotations [rad]"},
      {"min_trust_box_ratio", &PlannerConfig::min_trust_box_ratio,
       "smallest trust region relative to the initial one"},
      {"improve_ratio_threshold", &PlannerConfig::improve_ratio_threshold,
       "accept a step above this true/model improvement ratio"},
      {"trust_shrink_ratio", &PlannerConfig::trust_shrink_ratio, "trust region shrink factor"},
      {"trust_expand_ratio", &PlannerConfig::trust_expand_ratio, "trust region expand factor"},
      {"min_approx_improve", &PlannerConfig::min_approx_improve,
       "converged below this model improvement"},
      {"min_approx_improve_frac", &PlannerConfig::min_approx_improve_frac,
       "converged below this fraction of the merit"},
      {"cnt_tolerance", &PlannerConfig::cnt_tolerance, "constraint violation tolerance [m]"},
      {"max_merit_coeff_increases", &PlannerConfig::max_merit_coeff_increases,
       "penalty increases allowed"},
      {"merit_coeff_increase_ratio", &PlannerConfig::merit_coeff_increase_ratio,
       "factor of each penalty increase"},
      {"initial_merit_coeff", &PlannerConfig::initial_merit_coeff,
       "initial penalty on constraint violations"},
      {"qp_proxqp", &PlannerConfig::qp_proxqp,
       "solve the SQP's QPs with ProxQP (sparse, slack variables) instead of DAQP"},
      {"qp_soft_rho", &PlannerConfig::qp_soft_rho,
       "DAQP soft-row reciprocal quadratic weight (large = exact l1 hinge)", above(0)},
      {"qp_daqp_max_iterations", &PlannerConfig::qp_daqp_max_iterations,
       "DAQP iterations per QP before that QP falls back to ProxQP", atLeast(1)},
      {"qp_daqp_max_variables", &PlannerConfig::qp_daqp_max_variables,
       "QPs with more variables go to ProxQP (DAQP's dense set-up grows as n^3)", atLeast(0)},
      {"max_iterations", &PlannerConfig::max_iterations, "SQP iteration limit"},
      {"max_hull_rotation_rad", &PlannerConfig::max_hull_rotation_rad,
       "subdivide swept hulls above this rotation [rad]"},
      {"init_bulge_directions", &PlannerConfig::init_bulge_directions,
       "bulged initialisations beside the straight line: 0, 4 or 8 directions", oneOf({0, 4, 8})},
      {"init_bulge_m", &PlannerConfig::init_bulge_m,
       "amplitude of the bulged initialisations at mid-path [m]", above(0)},
      {"max_corrections", &PlannerConfig::max_corrections,
       "BiT-RRT corrections K (paper III-C); 0 = optimiser alone"},
      {"correction_clearance_ratio", &PlannerConfig::correction_clearance_ratio,
       "BiT-RRT clearance in corrections, fraction of d_min"},
      {"correction_grown_box", &PlannerConfig::correction_grown_box,
       "BiT-RRT state check in corrections: body box grown by their clearance collides with nothing"},
      {"virtual_obstacle_ratio", &PlannerConfig::virtual_obstacle_ratio,
       "virtual obstacle radius, fraction of d_min"},
      {"correction_range_m", &PlannerConfig::correction_range_m,
       "BiT-RRT extension range in corrections [m]", above(0)},
      {"correction_time_s", &PlannerConfig::correction_time_s, "time budget of one correction [s]"},
      {"correction_check_step_ratio", &PlannerConfig::correction_check_step_ratio,
       "BiT-RRT motion-check step in corrections, fraction of their clearance", between(0, 2)},
      {"correction_local_time_s", &PlannerConfig::correction_local_time_s,
       "budget of the local correction around the blocked stretch before the full query [s], 0 = off", atLeast(0)},
      {"correction_local_margin_m", &PlannerConfig::correction_local_margin_m,
       "margin of the local correction's sampling box around the blocked stretch [m]", above(0)},
      {"correction_skip_penalty_rounds", &PlannerConfig::correction_skip_penalty_rounds,
       "penalty rounds the optimisation from a correction's path starts after", atLeast(0)},
      {"route_split_above_m", &PlannerConfig::route_split_above_m,
       "plan routes longer than this in segments [m] (coarse route: guess, else straight line)", atLeast(0)},
      {"route_dense_split_above_m", &PlannerConfig::route_dense_split_above_m,
       "also split routes longer than this when dense (route_dense_obstacles_per_10m) [m]", atLeast(0)},
      {"route_dense_obstacles_per_10m", &PlannerConfig::route_dense_obstacles_per_10m,
       "obstacles within d_min + collision_margin_m of the coarse route per 10 m that make it dense, 0 = never", atLeast(0)},
      {"route_segment_m", &PlannerConfig::route_segment_m, "longest segment of a split route [m]",
       above(0)},
      {"route_via_search_m", &PlannerConfig::route_via_search_m,
       "farthest a covered via point is moved to a free place [m]", atLeast(0)},
      {"route_via_clearance_ratio", &PlannerConfig::route_via_clearance_ratio,
       "body clearance of a via point, multiple of d_min", atLeast(0)},
      {"route_segment_corrections", &PlannerConfig::route_segment_corrections,
       "most corrections per segment (at most max_corrections)", atLeast(0)},
      {"route_segment_correction_time_s", &PlannerConfig::route_segment_correction_time_s,
       "budget of a segment's start-to-goal correction (at most correction_time_s) [s]", above(0)},
      {"route_join_detour_m", &PlannerConfig::route_join_detour_m,
       "re-optimise a join whose stretch exceeds its chord by this [m], 0 = never", atLeast(0)},
      {"ompl_range_m", &PlannerConfig::ompl_range_m, "RRT-family extension range [m]"},
      {"ompl_motion_resolution", &PlannerConfig::ompl_motion_resolution,
       "motion check resolution, fraction of the space extent (upper bound)"},
      {"ompl_check_step_m", &PlannerConfig::ompl_check_step_m,
       "largest body-point displacement between OMPL motion checks [m]", above(0)},
      {"ompl_goal_bias", &PlannerConfig::ompl_goal_bias, "RRT-family goal bias"},
      {"bitrrt_temp_change_factor", &PlannerConfig::bitrrt_temp_change_factor,
       "BiT-RRT temperature change factor"},
      {"bitrrt_init_temperature", &PlannerConfig::bitrrt_init_temperature,
       "BiT-RRT initial temperature"},
      {"bitrrt_frontier_threshold_m", &PlannerConfig::bitrrt_frontier_threshold_m,
       "BiT-RRT frontier threshold [m], 0 = OMPL default"},
      {"bitrrt_clearance_cost", &PlannerConfig::bitrrt_clearance_cost,
       "BiT-RRT on the clearance costmap 1/d instead of OMPL's default objective"},
      {"bitstar_samples_per_batch", &PlannerConfig::bitstar_samples_per_batch,
       "BIT* samples per batch"},
      {"ompl_simplify", &PlannerConfig::ompl_simplify, "simplify OMPL baseline solutions"},
  };
  return entries;
}

const Entry& find(const std::string& name) {
  for (const auto& e : table()) {
    if (name == e.name) return e;
  }
  throw std::invalid_argument("unknown planner parameter '" + name + "'");
}

std::string format(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// "> 0", ">= 2", "in [0, 2]", "0, 4 or 8"; "" for any value.
std::string rangeText(const Range& r) {
  if (!r.only.empty()) {
    std::string text;
    for (size_t k = 0; k < r.only.size(); ++k) {
      text += (k == 0 ? "" : k + 1 == r.only.size() ? " or " : ", ") + format(r.only[k]);
    }
    return text;
  }
  const bool has_lo = std::isfinite(r.lo), has_hi = std::isfinite(r.hi);
  if (has_lo && has_hi) {
    return std::string("in ") + (r.lo_open ? "(" : "[") + format(r.lo) + ", " + format(r.hi) + "]";
  }
  if (has_lo) return (r.lo_open ? "> " : ">= ") + format(r.lo);
  if (has_hi) return "<= " + format(r.hi);
  return "";
}

}  // namespace

std::vector<ParamInfo> plannerParamInfo() {
  const PlannerConfig defaults;
  std::vector<ParamInfo> out;
  for (const auto& e : table()) {
    ParamInfo info;
    info.name = e.name;
    info.doc = e.doc;
    info.range = rangeText(e.range);
    info.default_value = getPlannerParam(defaults, e.name);
    info.type = std::holds_alternative<double PlannerConfig::*>(e.member)  ? "double"
                : std::holds_alternative<int PlannerConfig::*>(e.member) ? "int"
                                                                          : "bool";
    out.push_back(info);
  }
  return out;
}

namespace {

/// Parses and range-checks value into `config` (a scratch copy: setPlannerParam only commits a
/// value that passed every check).
void parseAndCheckParam(PlannerConfig& config, const std::string& name, const std::string& value) {
  const Entry& e = find(name);
  const std::string where = "parameter '" + name + "': ";
  if (auto d = std::get_if<double PlannerConfig::*>(&e.member)) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      throw std::invalid_argument(where + "'" + value + "' is not a number");
    }
    if (used != value.size() || !std::isfinite(v)) {
      throw std::invalid_argument(where + "'" + value + "' is not a finite number");
    }
    config.*(*d) = v;
  } else if (auto i = std::get_if<int PlannerConfig::*>(&e.member)) {
    size_t used = 0;
    long v = 0;
    try {
      v = std::stol(value, &used);
    } catch (const std::exception&) {
      throw std::invalid_argument(where + "'" + value + "' is not an integer");
    }
    if (used != value.size()) throw std::invalid_argument(where + "'" + value + "' is not an integer");
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      throw std::invalid_argument(where + "'" + value + "' is out of the integer range");
    }
    config.*(*i) = static_cast<int>(v);
  } else {
    auto b = std::get<bool PlannerConfig::*>(e.member);
    if (value == "true" || value == "1") {
      config.*b = true;
    } else if (value == "false" || value == "0") {
      config.*b = false;
    } else {
      throw std::invalid_argument(where + "'" + value + "' is not true/false");
    }
  }
  double v = 0.0;
  if (auto d = std::get_if<double PlannerConfig::*>(&e.member)) {
    v = config.*(*d);
  } else if (auto i = std::get_if<int PlannerConfig::*>(&e.member)) {
    v = config.*(*i);
  } else {
    return;  // bool: any
  }
  if (!e.range.contains(v)) throw std::invalid_argument(where + "must be " + rangeText(e.range));
}

}  // namespace

void setPlannerParam(PlannerConfig& config, const std::string& name, const std::string& value) {
  PlannerConfig candidate = config;
  parseAndCheckParam(candidate, name, value);
  config = candidate;
}

std::string getPlannerParam(const PlannerConfig& config, const std::string& name) {
  const Entry& e = find(name);
  if (auto d = std::get_if<double PlannerConfig::*>(&e.member)) return format(config.*(*d));
  if (auto i = std::get_if<int PlannerConfig::*>(&e.member)) return std::to_string(config.*(*i));
  return (config.*std::get<bool PlannerConfig::*>(e.member)) ? "true" : "false";
}

}  // namespace aquanav
