/**
 * @file planner_config.h
 * @brief PlannerConfig: every planner parameter with its documented default - the single source
 * of truth. `scripts/plan --param NAME=VALUE`, scene `planner:` overrides, ROS parameters and
 * dynamic_reconfigure all go through setPlannerParam() by these names, whose table (one
 * ParamTable: name, type, unit, meaning, allowed range) is in planner_config.cpp;
 * docs/parameters.md is generated from plannerParamInfo().
 */
#pragma once

#include <string>
#include <vector>

#include "aquanav_core/common/param_table.h"

namespace aquanav {

struct PlannerConfig {
  // ---------------------------------------------------------------- common
  /// Required clearance D_min between the body and every obstacle [m] (paper: 0.6; 1.0 window).
  double d_min = 0.6;
  /// Seed offset for randomised planners (added to the per-run seed).
  int seed_offset = 0;

  // ---------------------------------------------------------------- optimiser (paper III-B)
  /// One waypoint per this much straight-line distance [m] (paper: 1.5).
  double waypoint_spacing_m = 1.5;
  /// Smallest number of waypoints, start and goal included.
  int min_waypoints = 6;
  /// Largest number of waypoints, start and goal included.
  int max_waypoints = 200;
  /// Weight of the path-length cost sum |x_{k+1}-x_k|^2 (paper: 100).
  double length_coeff = 100.0;
  /// Weight of the attitude-change cost sum |log(R_k^T R_{k+1})|^2, relative to length [1/rad^2].
  double rotation_coeff = 1.0;
  /// Weight of the swept-volume collision hinge max(0, D_min - d) (paper: 200).
  double obstacle_coeff = 200.0;
  /// Obstacles farther than d_min + this from a swept segment are not linearised [m].
  double collision_margin_m = 0.5;
  /// Weight of the depth cost of paper eq. 1 (hinge above surface_z - d_min).
  double depth_coeff = 100.0;
  /// Epsilon of paper eq. 1: c_z = z + eps where z > -D_min [m].
  double depth_eps_m = 0.05;
  /// Maximum depth below the surface [m]; 0 = no limit.
  double max_depth_m = 0.0;
  /// Keep roll and pitch at zero (constraint).
  bool keep_level = false;
  /// Keep the body's z axis pointing down... i.e. camera faces the floor (pool set-up a).
  bool face_floor = false;

  // ---------------------------------------------------------------- look where you go
  // (AquaVis, Xanthidis et al., IROS 2021: visibility objectives in the Trajopt formulation.)
  // At every waypoint k whose attitude is optimised, the direction u_k of the next segment
  // (p_{k+1} - p_k, its elevation clamped to +-visibility_max_pitch_deg) must lie inside the
  // camera's frustum shrunk by visibility_margin_deg: for each of the frustum's four side
  // planes, of outward unit normal n_j in the body frame, the hinge max(0, (R_k n_j) . u_k) is
  // charged visibility_coeff. With the Aqua2 camera (tilt 40, vfov 90) and a 5 deg margin the top
  // plane is the body's x-y plane: a climb is pitched at least as steeply as it climbs, so the
  // water it climbs into is in view before the body enters it.
  /// Weight of the visibility hinges (0 = off: the paper's formulation). Not applied with
  /// keep_level or face_floor, whose attitude constraints leave the camera no freedom [-].
  double visibility_coeff = 0.0;
  /// Camera optical axis below the body x axis, about the body y axis [deg].
  double visibility_tilt_deg = 40.0;
  /// Camera horizontal / vertical field of view [deg].
  double visibility_hfov_deg = 120.0;
  double visibility_vfov_deg = 90.0;
  /// Margin inside every edge of the field of view [deg].
  double visibility_margin_deg = 5.0;
  /// Steepest climb or dive the visibility term asks the body to look along (the vehicle's
  /// attitude limit; a steeper segment is looked at along this elevation) [deg].
  double visibility_max_pitch_deg = 45.0;

  // ---------------------------------------------------------------- SQP (Trajopt defaults)
  /// Initial trust-region half-size for positions [m].
  double trust_box_size_m = 0.5;
  /// Initial trust-region half-size for rotation increments [rad].
  double trust_box_size_rad = 0.3;
  /// Smallest trust region before giving up on a penalty round (relative to initial size).
  double min_trust_box_ratio = 1e-4;
  /// Accept a step if true/model improvement ratio exceeds this.
  double improve_ratio_threshold = 0.25;
  /// Trust-region shrink factor on a rejected step.
  double trust_shrink_ratio = 0.1;
  /// Trust-region expansion factor on an accepted step.
  double trust_expand_ratio = 1.5;
  /// Converged when model improvement falls below this (absolute).
  double min_approx_improve = 1e-4;
  /// Converged when model improvement falls below this fraction of the merit. Trajopt leaves
  /// it off; the last iterations after a correction buy almost no length, so stopping earlier
  /// saves time (tuned with `scripts/plan SCENE --runs 10 --param min_approx_improve_frac=V`).
  double min_approx_improve_frac = 1e-2;
  /// Constraint violation tolerance [m].
  double cnt_tolerance = 1e-3;
  /// Penalty (merit) coefficient increases allowed.
  int max_merit_coeff_increases = 5;
  /// Factor of each penalty increase.
  double merit_coeff_increase_ratio = 10.0;
  /// Initial penalty coefficient on constraint violations.
  double initial_merit_coeff = 10.0;
  /// Solve the convex subproblems with ProxSuite's ProxQP (sparse backend, one slack variable per
  /// l1 hinge) instead of DAQP (dense dual active set, the hinges as soft rows). Kept as an
  /// ablation and fallback; DAQP is the default: it is several times faster on these small,
  /// mostly box-constrained QPs and warm-starts the trust-region re-solves from its working set.
  bool qp_proxqp = false;
  /// Reciprocal quadratic weight of DAQP's soft rows: in the scaled QP a violated hinge s costs
  /// weight * s + s^2 / (2 qp_soft_rho), so large values approach Trajopt's exact l1 penalty.
  double qp_soft_rho = 1e6;
  /// DAQP active-set iterations per QP before it gives up and the QP goes to ProxQP. The
  /// optimiser's QPs take 3-70 on the bundled scenes; DAQP's own default is 10000.
  int qp_daqp_max_iterations = 1000;
  /// QPs with more variables than this go to ProxQP even when qp_proxqp is false: DAQP is dense
  /// (set-up ~ n^3) and falls behind ProxQP on large QPs (the waypoint-count table of
  /// aquanav_optimizer_growth). 300 variables is about 51 waypoints, a 75 m query.
  int qp_daqp_max_variables = 300;
  /// SQP iteration limit (all penalty rounds).
  int max_iterations = 60;
  /// Rotation between waypoints above which the swept hull is subdivided [rad].
  double max_hull_rotation_rad = 0.25;
  /// Bulged initialisations beside the straight line (bulgedTrajectories): 0 = the straight
  /// line only, 4 = also bulged left, right, up and down, 8 = also the diagonals. The SQP starts
  /// from the one of lowest merit (one evaluation each). Only for a query without an initial
  /// guess, and never for `trajopt` (the ablation starts from the straight line).
  int init_bulge_directions = 4;
  /// Amplitude of the bulged initialisations at mid-path [m].
  double init_bulge_m = 1.5;

  // ---------------------------------------------------------------- correction (paper III-C)
  /// Corrections K: virtual obstacle + BiT-RRT re-initialisations allowed (0 = trajopt alone).
  int max_corrections = 5;
  /// BiT-RRT clearance during correction, as a fraction of d_min (paper: below D_min).
  double correction_clearance_ratio = 0.5;
  /// BiT-RRT's state check in corrections: the body box grown by the correction clearance on
  /// every side must touch nothing (CollisionWorld::grownBodyClear, boolean collision only)
  /// instead of an exact clearance (bodyClear, a distance query near obstacles). The grown box
  /// asks for up to sqrt(3) x the clearance towards its corners (0.52 m at the defaults, still
  /// below d_min).
  bool correction_grown_box = true;
  /// Virtual obstacle radius as a fraction of d_min (paper: size D_min).
  double virtual_obstacle_ratio = 1.0;
  /// BiT-RRT's tree extension range in corrections [m] (the baselines use ompl_range_m). Its
  /// motions are checked every correction_check_step_ratio x the correction clearance, far
  /// coarser than the baselines' steps, so longer extensions stay cheap (tuned on wreck with
  /// `scripts/plan scenes/wreck.yaml --runs N --param correction_range_m=V`).
  double correction_range_m = 3.0;
  /// Time budget of one BiT-RRT correction [s].
  double correction_time_s = 0.3;
  /// BiT-RRT motion-check step in corrections as a fraction of the correction clearance
  /// (correction_clearance_ratio * d_min; never below ompl_check_step_m): between two checks the
  /// body keeps >= (1 - ratio / 2) of that clearance, so it must be in [0, 2]. The path only
  /// initialises the optimiser [-]. Coarser steps mean fewer checks and a longer tree
  /// connection range; 1.5 keeps 25 % of the clearance between checks (tuned with
  /// `scripts/plan` on window and wreck, `--param correction_check_step_ratio=V`).
  double correction_check_step_ratio = 1.5;
  /// Time budget of the local correction [s]: BiT-RRT only across the failed optimum's blocked
  /// stretch around its worst waypoint, in a box around it, spliced into the optimum
  /// (Corrector::replanLocal); if it finds no path within this time, the same correction runs
  /// the start-to-goal BiT-RRT query. 0 = always the start-to-goal query.
  double correction_local_time_s = 0.05;
  /// Margin of the local correction's sampling box around the blocked stretch's waypoints, on
  /// every side [m]; must be > 0.
  double correction_local_margin_m = 6.0;

  /// Penalty rounds skipped by the optimisation from a correction's path (it starts with
  /// obstacle_coeff and initial_merit_coeff times merit_coeff_increase_ratio^k): that path keeps
  /// correction_clearance_ratio of d_min from every obstacle, and at the first round's weights
  /// the length cost pulls it back into them, which the later rounds undo (wreck: 3 rounds, 8
  /// iterations). Tuned with `scripts/plan SCENE --param correction_skip_penalty_rounds=V` on
  /// window and wreck; at most max_merit_coeff_increases.
  int correction_skip_penalty_rounds = 1;

  // ---------------------------------------------------------------- long routes in segments
  // (planRoute, corrector.h: this project's addition; the paper optimises one trajectory per
  // query)
  /// Coarse route length (initial guess, else the straight line) above which `aquanav` plans
  /// the route in segments [m]; above every scene of scenes/*.yaml, so those plan in one piece.
  double route_split_above_m = 40.0;
  /// A route longer than this but not longer than route_split_above_m is split too when it is
  /// dense: route_dense_obstacles_per_10m or more obstacles within d_min + collision_margin_m of
  /// the coarse route per 10 m of it [m].
  double route_dense_split_above_m = 20.0;
  /// Obstacles near the coarse route per 10 m at which a route longer than
  /// route_dense_split_above_m counts as dense [1 / 10 m]; 0 = never. Tuned with
  /// `aquanav_optimizer_growth --sweep dense --param route_dense_obstacles_per_10m=V`: the
  /// 1000-pillar field of 100 x 60 m has 5.7 per 10 m along its 30 m query (planned 2.4 x faster
  /// in two segments), every bundled scene of scenes/*.yaml at most 2.1 (cluttered, whose
  /// segments plan slower than the whole), the forest and survey line 2.8.
  double route_dense_obstacles_per_10m = 4.0;
  /// Longest segment of a split route [m]: each segment's QPs stay small (about 11 waypoints).
  /// On the scenes of scenes/large/, 15 m planned faster than 12, 20 or 25 m; at 12 m a via
  /// point fell beside the wreck's side in terrain_wreck.
  double route_segment_m = 15.0;
  /// Farthest a via point covered by an obstacle or the seabed is moved to a free place [m].
  double route_via_search_m = 8.0;
  /// Body clearance a via point needs, as a multiple of d_min [-].
  double route_via_clearance_ratio = 1.5;
  /// Most corrections in one segment (at most max_corrections); a segment that fails with them
  /// is re-planned to the via point after its own, and if that fails too, the rest of the route
  /// is planned in one piece with max_corrections.
  int route_segment_corrections = 2;
  /// Time budget of a segment's start-to-goal correction (at most correction_time_s) [s].
  double route_segment_correction_time_s = 0.1;
  /// A join whose stretch (middle of the segment before it to the middle of the one after) is
  /// longer than its chord by more than this is re-optimised from that stretch [m]; 0: never.
  double route_join_detour_m = 0.3;

  // ---------------------------------------------------------------- OMPL baselines
  /// Tree extension range of RRT-family planners [m]. For BiT-RRT it must exceed its frontier
  /// threshold (bitrrt_frontier_threshold_m; by default 1 % of the SE(3) space extent, 0.46 m on
  /// the wreck's site, at most half this range): shorter extensions all count as refinement,
  /// which T-RRT's expansion control caps at 10 % of the frontier nodes, so the trees stop
  /// growing (seen on wreck with `scripts/plan --planner bitrrt --param ompl_range_m=0.3`).
  double ompl_range_m = 1.0;
  /// State validity / motion check resolution as a fraction of the space extent (upper bound:
  /// the effective resolution is also limited by ompl_check_step_m).
  double ompl_motion_resolution = 0.002;
  /// Largest displacement of any body point between two state checks along an OMPL motion [m]
  /// (converted to an SE(3) step using the body's circumradius), so the clearance between two
  /// checks is at most half of it below d_min (the validator's tolerance is 0.01 m).
  double ompl_check_step_m = 0.015;
  /// Goal bias of RRT-family planners.
  double ompl_goal_bias = 0.05;
  /// BiT-RRT temperature change factor.
  double bitrrt_temp_change_factor = 0.1;
  /// BiT-RRT initial temperature.
  double bitrrt_init_temperature = 100.0;
  /// BiT-RRT frontier threshold [m] (0 = OMPL's default, 1 % of the SE(3) space extent, capped
  /// at half the range so that a full extension is always a frontier node).
  double bitrrt_frontier_threshold_m = 0.0;
  /// BiT-RRT plans on the clearance costmap 1/max(clearance, 0.01 m) (T-RRT transition test)
  /// instead of OMPL's default objective (constant state cost: every transition passes). Off by
  /// default: it solves far fewer queries within 1 s (`scripts/plan scenes/cluttered.yaml
  /// --planner bitrrt --runs 6 --param bitrrt_clearance_cost=true`).
  bool bitrrt_clearance_cost = false;
  /// BiT* samples per batch.
  int bitstar_samples_per_batch = 100;
  /// Run OMPL's path simplification on baseline solutions.
  bool ompl_simplify = true;
};

/// All parameters in declaration order, with defaults taken from a default PlannerConfig.
std::vector<ParamInfo> plannerParamInfo();

/// Sets one parameter from text. Throws std::invalid_argument with a one-line message for an
/// unknown name ("unknown planner parameter 'x'") or a bad value ("parameter 'd_min': ...").
void setPlannerParam(PlannerConfig& config, const std::string& name, const std::string& value);

/// Current value of a parameter as text. Throws std::invalid_argument for an unknown name.
std::string getPlannerParam(const PlannerConfig& config, const std::string& name);

}  // namespace aquanav
