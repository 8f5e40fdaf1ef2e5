#include "aquanav_core/planning/planner_config.h"

#include "aquanav_core/common/param_table.h"

namespace aquanav {
namespace {

// The one table of planner parameters: names, units, meanings and allowed ranges (keep the
// meanings in sync with the field comments of planner_config.h).
const ParamTable<PlannerConfig>& table() {
  using C = PlannerConfig;
  using R = ParamRange;
  static const ParamTable<PlannerConfig> params = ParamTable<PlannerConfig>("planner")
      .real("d_min", &C::d_min, "m",
            "required clearance D_min (paper 0.6; window 1.0)", R::above(0))
      .integer("seed_offset", &C::seed_offset, "", "added to the per-run seed")
      .real("waypoint_spacing_m", &C::waypoint_spacing_m, "m",
            "one waypoint per this straight-line distance (paper 1.5)", R::above(0))
      .integer("min_waypoints", &C::min_waypoints, "",
               "smallest waypoint count (start, goal incl.)", R::atLeast(2))
      .integer("max_waypoints", &C::max_waypoints, "", "largest waypoint count")
      .real("length_coeff", &C::length_coeff, "", "path-length cost weight (paper 100)")
      .real("rotation_coeff", &C::rotation_coeff, "1/rad^2", "attitude-change cost weight")
      .real("obstacle_coeff", &C::obstacle_coeff, "",
            "swept-volume collision hinge weight (paper 200)")
      .real("collision_margin_m", &C::collision_margin_m, "m",
            "obstacles beyond d_min + this are not linearised")
      .real("depth_coeff", &C::depth_coeff, "", "depth cost weight (paper eq. 1)")
      .real("depth_eps_m", &C::depth_eps_m, "m", "epsilon of paper eq. 1")
      .real("max_depth_m", &C::max_depth_m, "m", "maximum depth below the surface, 0 = off")
      .boolean("keep_level", &C::keep_level, "constrain roll and pitch to zero")
      .boolean("face_floor", &C::face_floor, "keep the camera facing the floor")
      .real("visibility_coeff", &C::visibility_coeff, "",
            "weight of the look-where-you-go hinges (AquaVis), 0 = off; not with keep_level "
            "or face_floor", R::atLeast(0))
      .real("visibility_tilt_deg", &C::visibility_tilt_deg, "deg",
            "camera axis below the body x axis, for the visibility term", R::between(-90, 90))
      .real("visibility_hfov_deg", &C::visibility_hfov_deg, "deg",
            "camera horizontal field of view, for the visibility term", R::interval(0, true, 180, true))
      .real("visibility_vfov_deg", &C::visibility_vfov_deg, "deg",
            "camera vertical field of view, for the visibility term", R::interval(0, true, 180, true))
      .real("visibility_margin_deg", &C::visibility_margin_deg, "deg",
            "margin inside every edge of the field of view", R::atLeast(0))
      .real("visibility_max_pitch_deg", &C::visibility_max_pitch_deg, "deg",
            "steepest climb or dive the visibility term looks along", R::between(0, 90))
      .real("trust_box_size_m", &C::trust_box_size_m, "m", "initial trust region, positions")
      .real("trust_box_size_rad", &C::trust_box_size_rad, "rad", "initial trust region, rotations")
      .real("min_trust_box_ratio", &C::min_trust_box_ratio, "",
            "smallest trust region relative to the initial one")
      .real("improve_ratio_threshold", &C::improve_ratio_threshold, "",
            "accept a step above this true/model improvement ratio")
      .real("trust_shrink_ratio", &C::trust_shrink_ratio, "", "trust region shrink factor")
      .real("trust_expand_ratio", &C::trust_expand_ratio, "", "trust region expand factor")
      .real("min_approx_improve", &C::min_approx_improve, "",
            "converged below this model improvement")
      .real("min_approx_improve_frac", &C::min_approx_improve_frac, "",
            "converged below this fraction of the merit")
      .real("cnt_tolerance", &C::cnt_tolerance, "m", "constraint violation tolerance")
      .integer("max_merit_coeff_increases", &C::max_merit_coeff_increases, "",
               "penalty increases allowed")
      .real("merit_coeff_increase_ratio", &C::merit_coeff_increase_ratio, "",
            "factor of each penalty increase")
      .real("initial_merit_coeff", &C::initial_merit_coeff, "",
            "initial penalty on constraint violations")
      .boolean("qp_proxqp", &C::qp_proxqp,
               "solve the SQP's QPs with ProxQP (sparse, slack variables) instead of DAQP")
      .real("qp_soft_rho", &C::qp_soft_rho, "",
            "DAQP soft-row reciprocal quadratic weight (large = exact l1 hinge)", R::above(0))
      .integer("qp_daqp_max_iterations", &C::qp_daqp_max_iterations, "",
               "DAQP iterations per QP before that QP falls back to ProxQP", R::atLeast(1))
      .integer("qp_daqp_max_variables", &C::qp_daqp_max_variables, "",
               "QPs with more variables go to ProxQP (DAQP's dense set-up grows as n^3)",
               R::atLeast(0))
      .integer("max_iterations", &C::max_iterations, "", "SQP iteration limit")
      .real("max_hull_rotation_rad", &C::max_hull_rotation_rad, "rad",
            "subdivide swept hulls above this rotation")
      .integer("init_bulge_directions", &C::init_bulge_directions, "",
               "bulged initialisations beside the straight line: 0, 4 or 8 directions",
               R::oneOf({0, 4, 8}))
      .real("init_bulge_m", &C::init_bulge_m, "m",
            "amplitude of the bulged initialisations at mid-path", R::above(0))
      .integer("max_corrections", &C::max_corrections, "",
               "BiT-RRT corrections K (paper III-C); 0 = optimiser alone")
      .real("correction_clearance_ratio", &C::correction_clearance_ratio, "",
            "BiT-RRT clearance in corrections, fraction of d_min")
      .boolean("correction_grown_box", &C::correction_grown_box,
               "BiT-RRT state check in corrections: body box grown by their clearance collides "
               "with nothing")
      .real("virtual_obstacle_ratio", &C::virtual_obstacle_ratio, "",
            "virtual obstacle radius, fraction of d_min")
      .real("correction_range_m", &C::correction_range_m, "m",
            "BiT-RRT extension range in corrections", R::above(0))
      .real("correction_time_s", &C::correction_time_s, "s", "time budget of one correction")
      .real("correction_check_step_ratio", &C::correction_check_step_ratio, "",
            "BiT-RRT motion-check step in corrections, fraction of their clearance",
            R::between(0, 2))
      .real("correction_local_time_s", &C::correction_local_time_s, "s",
            "budget of the local correction around the blocked stretch before the full query, "
            "0 = off",
            R::atLeast(0))
      .real("correction_local_margin_m", &C::correction_local_margin_m, "m",
            "margin of the local correction's sampling box around the blocked stretch", R::above(0))
      .integer("correction_skip_penalty_rounds", &C::correction_skip_penalty_rounds, "",
               "penalty rounds the optimisation from a correction's path starts after",
               R::atLeast(0))
      .real("route_split_above_m", &C::route_split_above_m, "m",
            "plan routes longer than this in segments (coarse route: guess, else straight line)",
            R::atLeast(0))
      .real("route_dense_split_above_m", &C::route_dense_split_above_m, "m",
            "also split routes longer than this when dense (route_dense_obstacles_per_10m)",
            R::atLeast(0))
      .real("route_dense_obstacles_per_10m", &C::route_dense_obstacles_per_10m, "1/(10 m)",
            "obstacles within d_min + collision_margin_m of the coarse route per 10 m that make "
            "it dense, 0 = never",
            R::atLeast(0))
      .real("route_segment_m", &C::route_segment_m, "m", "longest segment of a split route",
            R::above(0))
      .real("route_via_search_m", &C::route_via_search_m, "m",
            "farthest a covered via point is moved to a free place", R::atLeast(0))
      .real("route_via_clearance_ratio", &C::route_via_clearance_ratio, "",
            "body clearance of a via point, multiple of d_min", R::atLeast(0))
      .integer("route_segment_corrections", &C::route_segment_corrections, "",
               "most corrections per segment (at most max_corrections)", R::atLeast(0))
      .real("route_segment_correction_time_s", &C::route_segment_correction_time_s, "s",
            "budget of a segment's start-to-goal correction (at most correction_time_s)",
            R::above(0))
      .real("route_join_detour_m", &C::route_join_detour_m, "m",
            "re-optimise a join whose stretch exceeds its chord by this, 0 = never",
            R::atLeast(0))
      .real("ompl_range_m", &C::ompl_range_m, "m", "RRT-family extension range")
      .real("ompl_motion_resolution", &C::ompl_motion_resolution, "",
            "motion check resolution, fraction of the space extent (upper bound)")
      .real("ompl_check_step_m", &C::ompl_check_step_m, "m",
            "largest body-point displacement between OMPL motion checks", R::above(0))
      .real("ompl_goal_bias", &C::ompl_goal_bias, "", "RRT-family goal bias")
      .real("bitrrt_temp_change_factor", &C::bitrrt_temp_change_factor, "",
            "BiT-RRT temperature change factor")
      .real("bitrrt_init_temperature", &C::bitrrt_init_temperature, "",
            "BiT-RRT initial temperature")
      .real("bitrrt_frontier_threshold_m", &C::bitrrt_frontier_threshold_m, "m",
            "BiT-RRT frontier threshold, 0 = OMPL default")
      .boolean("bitrrt_clearance_cost", &C::bitrrt_clearance_cost,
               "BiT-RRT on the clearance costmap 1/d instead of OMPL's default objective")
      .integer("bitstar_samples_per_batch", &C::bitstar_samples_per_batch, "",
               "BIT* samples per batch")
      .boolean("ompl_simplify", &C::ompl_simplify, "simplify OMPL baseline solutions");
  return params;
}

}  // namespace

std::vector<ParamInfo> plannerParamInfo() { return table().info(); }

void setPlannerParam(PlannerConfig& config, const std::string& name, const std::string& value) {
  table().set(config, name, value);
}

std::string getPlannerParam(const PlannerConfig& config, const std::string& name) {
  return table().get(config, name);
}

}  // namespace aquanav
