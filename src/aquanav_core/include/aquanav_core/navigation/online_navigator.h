/**
 * @file online_navigator.h
 * @brief The online navigation policy (paper sections III-B1 and IV-B), ROS-free: when to
 * replan, what to warm-start from, which part of a plan the vehicle may swim, and what it does
 * when it may swim none.
 *
 * Plan optimistically, commit conservatively (after FASTER, Tordesillas et al., T-RO 2021):
 *  - every replan produces the optimistic plan to the goal, on the latest hull map with unknown
 *    water treated as free (the paper's rule), warm-started from the rest of the previous one;
 *  - the committed part is the longest prefix of it, up to commit_max_m, that keeps D_min from
 *    the hulls (the validator's check of the whole plan) AND lies in observed-free water
 *    (FreeSpaceSnapshot) with free_margin_m on every side, vertically included; the water
 *    around the body's present position is exempt (it is already there, see committedPrefix). It ends where the vehicle can
 *    stop (the controller ramps down towards the end of the path it follows and hovers there);
 *  - the controller is given the committed part only. A replan that cannot commit at least
 *    commit_min_m (what is swum before the next plan, plus stopping) keeps the previous committed
 *    part while it stays valid; otherwise the vehicle stops and looks (turns and pitches the
 *    camera, tilted 40 deg down, towards the first unobserved water on the way) and plans again;
 *  - water that a look did not reveal is planned around (a block the size of a voxel), so the
 *    next optimistic plan tries another way;
 *  - after max_looks looks without a commit the vehicle stops for good, hovering, with a reason.
 *
 * Moving obstacles (MoverTracker) are swept along their velocity before planning and checking.
 * A start closer than D_min to the map (a mover, a hull grown onto the body) is escaped with the
 * relaxed clearance of escapeClearance / checkEscapePath (escape.h).
 *
 * Thread safety: none; one thread owns an OnlineNavigator. Snapshots passed in are immutable.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/mapping/free_space_map.h"
#include "aquanav_core/planning/mover_tracker.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/planning/escape.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {

/// Parameters of the online policy (ROS parameters of the planner nodelet, same names).
struct OnlineNavigatorConfig {
  /// Planner run at every replan (makePlanner name).
  std::string planner = "aquanav";
  /// Period of the fixed-rate replanning [s] (10 Hz).
  double replan_period_s = 0.1;
  /// Planning time limit of one replan [s].
  double replan_time_limit_s = 0.3;
  /// Commit only to observed-free water (the rule above). false: the whole optimistic plan is
  /// committed, unknown water counting as free (the paper's rule; kept for comparison).
  bool commit_observed_free = true;
  /// Observed-free water required around the body along the committed part, on every side [m];
  /// < 0: the body's bounding radius (half its box diagonal).
  double free_margin_m = -1.0;
  /// Longest committed part (arc length of positions) [m].
  double commit_max_m = 3.0;
  /// Shortest committed part worth taking: what is swum before the next plan replaces it plus
  /// stopping from cruise speed (0.4 m/s x (0.1 s period + 0.2 s latency) + 0.4 m/s x 0.5 s
  /// speed lag = 0.32 m) [m].
  double commit_min_m = 0.4;
  /// Longest committed part while the body is closer than D_min to the map (an escape) [m]. The
  /// controller slows towards the end of its path (WaypointControllerConfig::slow_down_radius_m),
  /// so a short commitment is a slow one: the body, which coasts about its speed times the
  /// swimmer's 0.5 s speed lag after a hold, cannot coast far into the hulls it is already
  /// close to. At cruise speed it coasted on towards `cluttered_online`'s pipe_mid after its
  /// committed part was dropped (`scripts/campaign scenes/online/cluttered_online.yaml
  /// --first-run 15 --runs 1`). In [commit_min_m, commit_max_m].
  double escape_commit_max_m = 0.5;
  /// Arc-length step of the free-space check along the plan [m].
  double commit_step_m = 0.1;
  /// Rotation step of the free-space check (turns on the spot) [rad].
  double commit_step_rad = 0.15;
  /// Camera tilt below the body x axis (the simulated Aqua2 camera: 40 deg) [rad].
  double camera_tilt_rad = 40.0 * 3.14159265358979323846 / 180.0;
  /// Largest nose-up or nose-down pitch of a look [rad]; also the steepest elevation the
  /// visibility term looks along (PlannerConfig::visibility_max_pitch_deg of online plans).
  double look_max_pitch_rad = 45.0 * 3.14159265358979323846 / 180.0;
  /// Weight of the planner's look-where-you-go term in online plans (PlannerConfig::
  /// visibility_coeff, AquaVis): every waypoint's camera frustum, tilted camera_tilt_rad,
  /// contains the next segment, so the committed part runs into water the camera has had in
  /// view. 0 = the planner's own visibility_coeff. Off by default: on the failure-mode scenes
  /// it made no run safer and stopped more under wall_roof's roof (docs/online-navigation.md,
  /// `scripts/campaign scenes/online/wall_roof.yaml --param look_ahead_coeff=200`) [-].
  double look_ahead_coeff = 0.0;
  /// A look is done when the attitude is within this of its target... [rad]
  double look_settle_rad = 5.0 * 3.14159265358979323846 / 180.0;
  /// ...and this long has passed since it started (camera frames at 5 Hz) [s].
  double look_dwell_s = 0.6;
  /// A look not settled after this long is given up (the next is tried) [s].
  double look_timeout_s = 6.0;
  /// Looks in a row without a commit before the vehicle stops for good [-].
  int max_looks = 8;
  /// Hovering without any valid plan for this long stops for good (a goal inside an obstacle
  /// seen on the way, no way through) [s].
  double max_hold_s = 20.0;
  /// Goal reached within this distance [m] (the controller's goal_tolerance_m).
  double goal_tolerance_m = 0.25;
  /// The independent validator's tolerance on D_min [m].
  double validator_tolerance_m = 0.01;
  /// Escape rule for a start closer than D_min (escape.h).
  EscapeConfig escape;
};

/**
 * @brief The parameters of OnlineNavigatorConfig by name (ROS parameters of the planner nodelet,
 * `scripts/campaign --param`), defaults from a default config; angles are given in degrees
 * (`*_deg`), periods as rates where the name says `_hz`. The escape fields keep the names of
 * EscapeConfig (escape_margin_m, escape_dip_length_m, min_escape_clearance_m,
 * escape_max_corrections).
 */
std::vector<ParamInfo> onlineNavigatorParamInfo();
/// Sets one parameter from text; std::invalid_argument naming it on an unknown name or a bad
/// value (the config is unchanged then).
void setOnlineNavigatorParam(OnlineNavigatorConfig& config, const std::string& name,
                             const std::string& value);
/// True iff name is one of onlineNavigatorParamInfo().
bool isOnlineNavigatorParam(const std::string& name);

/// What the vehicle is doing.
enum class NavMode {
  Idle,     ///< no goal
  Follow,   ///< following the committed part
  Look,     ///< turning / pitching on the spot to observe the water ahead
  Hold,     ///< hovering, no committed part (no valid plan yet); replanning
  Reached,  ///< goal reached
  Stopped,  ///< gave up: hovering with a reason (no observed-free way, no plan)
};
const char* toString(NavMode mode);

/// One step's decision.
struct NavDecision {
  NavMode mode = NavMode::Idle;
  /// committed_map is new (publish it to the controller); an empty committed_map with
  /// path_changed means "hold".
  bool path_changed = false;
  /// What the controller may execute: the committed part, or a look ({pose, turned pose}).
  std::vector<Eigen::Isometry3d> committed_map;
  /// The latest optimistic plan to the goal (unknown as free), for display.
  std::vector<Eigen::Isometry3d> optimistic_map;
  bool planned = false;     ///< a plan was made in this step (plan holds its result)
  PlanResult plan;
  double committed_length_m = 0.0;  ///< arc length of committed_map [m]
  std::string reason;       ///< why Hold / Look / Stopped, or the plan's failure
};

/// Result of committedPrefix().
struct CommitResult {
  std::vector<Eigen::Isometry3d> committed_map;  ///< prefix of the path (cut pose appended)
  double length_m = 0.0;        ///< its arc length [m]
  bool whole_path = false;      ///< the prefix is the whole path
  bool blocked = false;         ///< cut by unobserved water (not by commit_max_m)
  Eigen::Vector3d first_unknown_map = Eigen::Vector3d::Zero();  ///< an unobserved point there
};

/**
 * @brief The longest prefix of path_map, at most max_length_m long, whose body poses (sampled
 * every step_m / step_rad) lie in observed-free water with margin_m around the body box of
 * body_size_m; sample points within the body's bounding radius plus margin_m of the start
 * position are exempt (the water the grown body reaches by turning on the spot: a point the moving
 * body reaches beyond it is asked as soon as it comes within reach of a committed pose). With
 * free == nullptr every pose passes.
 */
CommitResult committedPrefix(const std::vector<Eigen::Isometry3d>& path_map,
                             const FreeSpaceSnapshot* free, const Eigen::Vector3d& body_size_m,
                             double margin_m, double max_length_m, double step_m,
                             double step_rad);

/**
 * @brief Look attitude: at the body's position, yawed towards target_map (kept when the target
 * is nearly straight above or below) and pitched so that the camera axis (tilted tilt_rad below
 * the body x axis) points at it, the pitch limited to +-max_pitch_rad, roll zero.
 */
Eigen::Isometry3d lookPose(const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& target_map,
                           double tilt_rad, double max_pitch_rad);

/// The online policy (see the file comment).
class OnlineNavigator {
 public:
  /// @param base scene: bounds, surface, floor, vehicle (its obstacles are ignored: unknown).
  /// @throws std::invalid_argument on a bad config (naming the field) or an unknown planner.
  OnlineNavigator(const Scene& base, const PlannerConfig& planner_config,
                  const OnlineNavigatorConfig& config = OnlineNavigatorConfig(),
                  const MoverTrackerConfig& mover_config = MoverTrackerConfig());

  /**
   * @brief A new goal (the current committed part is dropped; the next step plans).
   * @return "" when taken; else the one-line cause (not finite, out of bounds, above the surface,
   * in the known floor: checkQuery's words) and the goal is not taken. Unknown obstacles cannot
   * be checked yet: a goal found inside one later ends in Stopped with the reason.
   */
  std::string setGoal(const Eigen::Vector3d& goal_position_map,
                      const std::optional<Eigen::Quaterniond>& goal_orientation_map = std::nullopt);
  void clearGoal();
  bool hasGoal() const { return goal_.has_value(); }
  /// New planner parameters (dynamic reconfigure), used from the next plan on.
  /// @throws std::invalid_argument on an unknown planner.
  void setPlannerConfig(const PlannerConfig& planner_config);

  /**
   * @brief A new map: hull polytopes (map frame) and observed-free water, taken at stamp_s [s].
   * Rebuilds the planning world (movers swept, MoverTracker) and re-checks the rest of the
   * committed part against it. free may be null only when commit_observed_free is false.
   */
  void setMap(const std::vector<ConvexPolytope>& polytopes,
              std::shared_ptr<const FreeSpaceSnapshot> free, double stamp_s,
              const Eigen::Isometry3d& T_map_body);

  /// One step at now_s [s] (monotonic) with the vehicle at T_map_body.
  NavDecision step(const Eigen::Isometry3d& T_map_body, double now_s);

  NavMode mode() const { return mode_; }
  const std::vector<Eigen::Isometry3d>& committed() const { return committed_map_; }
  const PlanningContext& context() const { return context_; }
  /// The clearance the current escape episode refers to [m]; NaN outside an escape.
  double escapeReferenceM() const { return escape_reference_m_; }
  /// The effective free-space margin [m].
  double freeMargin() const { return free_margin_m_; }
  const OnlineNavigatorConfig& config() const { return config_; }
  const PlannerConfig& plannerConfig() const { return planner_config_; }
  /// Counters since construction.
  struct Counters {
    std::uint64_t plans = 0, plan_failures = 0, looks = 0, commits_refused = 0,
                  clearance_losses = 0;
    std::uint64_t mover_snapshots = 0;  ///< maps in which a mover was swept
    std::uint64_t movers = 0;           ///< movers in the latest map
  };
  const Counters& counters() const { return counters_; }

 private:
  NavDecision replan(const Eigen::Isometry3d& T_map_body, double now_s);
  NavDecision startLook(const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& target_map,
                        double now_s, const std::string& why);
  /**
   * @brief The clearance the escape rule refers to: a plan may dip below it over
   * escape_dip_length_m (escapeHead) and must then keep it. Referred to the present clearance,
   * the body crept towards a wall plan by plan, each replan starting a few cm further on
   * (`scripts/campaign scenes/wreck.yaml`, runs below the clearance target). So an escape
   * episode latches the clearance it began with, and only two things move it: it rises to the
   * best clearance the body reaches (a ratchet), and it falls by as much as the map grows onto
   * the body (setMap: the same pose, closer to the new hulls). The body's own motion (tracking
   * error in a dip) never lowers it; lowered that way, reference by reference, the vehicle slid
   * along `cluttered_online`'s pipe_mid, below the clearance target (`scripts/campaign
   * scenes/online/cluttered_online.yaml --first-run 15 --runs 1 --verbose`). Hovering without
   * an accepted plan for EscapeConfig::escape_relatch_hold_s starts a new episode at the
   * present clearance. The episode ends at D_min.
   */
  double escapeReference(double body_clearance_m) const;
  /// The clearance demanded over the escape's dip: escapeClearance() of the reference, and
  /// never more than the body keeps now (a body below the reference may not dip further).
  double escapeHead(double body_clearance_m) const;
  /// The body, this far from the hulls, is inside d_min during an escape episode.
  bool inEscapeEpisode(double body_clearance_m) const;
  /// The rest of the committed part from the body still keeps the demanded clearance.
  bool committedStillValid(const Eigen::Isometry3d& T_map_body) const;
  NavDecision decision(NavMode mode, bool changed, const std::string& reason) const;
  /// The planning world of the latest map: hulls, movers swept, unseen blocks.
  void rebuildWorld(const Eigen::Isometry3d& T_map_body);
  static constexpr std::size_t kMaxUnseenBlocks = 64;

  OnlineNavigatorConfig config_;
  PlannerConfig planner_config_;
  std::shared_ptr<const Scene> base_;
  double free_margin_m_ = 0.4;
  MoverTracker movers_;
  PlanningContext context_;
  std::shared_ptr<const FreeSpaceSnapshot> free_;
  std::vector<ConvexPolytope> map_polytopes_;  ///< the latest map's hulls
  double map_stamp_s_ = 0.0;
  /// Water a look did not reveal, planned around until the next goal.
  std::vector<ConvexPolytope> unseen_blocks_;
  std::optional<Eigen::Vector3d> goal_;
  std::optional<Eigen::Quaterniond> goal_orientation_;
  NavMode mode_ = NavMode::Idle;
  bool replan_now_ = true;
  double next_due_s_ = -std::numeric_limits<double>::infinity();
  std::vector<Eigen::Isometry3d> committed_map_;
  std::vector<Eigen::Isometry3d> optimistic_map_;
  // Look state.
  Eigen::Isometry3d look_pose_ = Eigen::Isometry3d::Identity();
  double look_start_s_ = 0.0;
  int looks_in_a_row_ = 0;
  double hold_since_s_ = std::numeric_limits<double>::quiet_NaN();  ///< start of the present hold
  /// Clearance from the hulls at the start of the present escape episode (NaN: none) [m].
  double escape_reference_m_ = std::numeric_limits<double>::quiet_NaN();
  double escape_latched_s_ = 0.0;  ///< when it was latched [s]
  unsigned long seed_ = 0;
  Counters counters_;
};

}  // namespace aquanav
