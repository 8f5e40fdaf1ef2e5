/**
 * @file replanner.h
 * @brief Replanning policy of online navigation in unknown space (paper section III-B1 / IV-B:
 * "the map is updated with every new cloud and the path is replanned on it"): when to replan,
 * what to warm-start from and which clearance to demand. ROS-free; the planner nodelet calls it.
 *
 * Policy:
 *  - replan at a fixed rate (ReplannerConfig::replan_period_s, slots on a fixed schedule so that
 *    polling delays do not lengthen the period) while a goal is active, up to the goal by
 *    default (optionally not within goal_hold_distance_m, where the remaining piece is kept);
 *  - replan at once when a new map snapshot arrives and the remaining part of the current path
 *    (from the vehicle's pose on) keeps less than D_min against it (clearance loss);
 *  - warm start (PlanRequest::initial_guess_map) from the remaining part of the previous solution;
 *  - if no valid plan is found: keep the current path while it stays valid against the latest
 *    snapshot, otherwise hold (the nodelet publishes an empty path; the controller holds);
 *  - when the vehicle is already closer than D_min to an obstacle (a newly seen one, a mover), a
 *    plan keeping D_min from the start does not exist: the demanded clearance is relaxed to what
 *    the start keeps (minus a margin) so that a plan moving away can be accepted (escape); if
 *    no such plan is accepted either, verticalEscape() heaves the body straight away.
 *
 * Thread safety: none (one planning thread owns a Replanner).
 */
#pragma once

#include <Eigen/Geometry>

#include "aquanav_core/collision/path_validator.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_set>
#include <vector>

namespace aquanav {

/// Parameters of the replanning policy.
struct ReplannerConfig {
  /// Period of the fixed-rate replanning [s] (0.1 s = 10 Hz).
  double replan_period_s = 0.1;
  /// No fixed-rate replanning when the vehicle is closer than this to the goal; clearance loss
  /// still replans [m]. 0: replan up to the goal (the controller arrives on paths replanned
  /// every period, see WaypointController's look-ahead and goal tolerance).
  double goal_hold_distance_m = 0.0;
  /// Escape: demanded clearance = start clearance minus this when the start keeps less than
  /// D_min [m].
  double escape_margin_m = 0.05;
  /// Escape: the start's clearance minus escape_margin_m (room for the corners of a turning
  /// body) is accepted over the first this much of the path only (arc length, turns on the spot
  /// included); after it the path must keep what the start keeps (checkEscapePath()). Before,
  /// the whole first segment (up to 1.5 m) had the margin, and the vehicle, which swims only the
  /// first ~4 cm of each plan before the next, crept 0.02-0.04 m closer per replan (measured in
  /// cluttered_online: map clearance 0.45 -> 0.24 m in 0.9 s beside pillar_1) [m].
  double escape_dip_length_m = 0.25;
  /// Escape: never demand less than this [m] (the body must not get closer to touching), or
  /// than half the start clearance when the start keeps less than twice this.
  double min_escape_clearance_m = 0.05;
  /// Heave escape (verticalEscape()): distance of the straight heave down tried when no plan
  /// from a start closer than D_min is accepted; half of it is tried next; 0 = off [m].
  double escape_heave_m = 0.6;
  /// Heave escape: the end pose must keep at least this much more map clearance than the
  /// start [m].
  double escape_min_gain_m = 0.1;
  /// Swim escape (swimEscape()), tried when the heave down is blocked too: length of the short
  /// level swim, after a turn in place, towards the best of a fan of headings, or of the swim
  /// straight back (backing off); half of it is tried next; 0 = off [m].
  double escape_swim_m = 0.6;
  /// Escape plans (start closer than D_min) cut the optimiser's correction loop to this many
  /// rounds (PlannerConfig::max_corrections): from such a start no path keeps D_min everywhere, so
  /// the loop always ran all of them (measured in cluttered_online: 65-270 ms per replan, 4 Hz).
  int escape_max_corrections = 1;
  /// Give-way to movers (giveWayToMovers()) before any plan; off by default: with the
  /// down-tilted camera the heave under a diver takes it out of view, its prediction expires
  /// and the vehicle climbed back into it (measured in pool_diver on 2026-12-18: 4 contacts in
  /// 17 runs with it, against 1 in 42 without).
  bool give_way_to_movers = false;
  /// Give-way to a mover (giveWayToMovers()): the heave down puts the body's top this much
  /// further below the mover's lowest predicted point than D_min [m].
  double give_way_margin_m = 0.05;
  /// Give-way: longest heave down; shorter needs use escape_heave_m [m].
  double give_way_max_heave_m = 1.5;
};

class CollisionWorld;
class PathValidator;

/// Why the policy asks for a plan.
enum class ReplanReason { None, NewGoal, Periodic, ClearanceLoss, NoPath };

/// Name of a reason ("none", "new_goal", "periodic", "clearance_loss", "no_path").
const char* replanReasonName(ReplanReason reason);

/**
 * @brief Remaining part of a path from the vehicle pose: the vehicle pose followed by the
 * waypoints after the segment the vehicle is closest to (by position; ties go to the later
 * segment, the vehicle having progressed along the path). The result starts at T_map_body and
 * ends at the path's last waypoint; with fewer than 2 waypoints it is {T_map_body, last} (or
 * {T_map_body} for an empty path).
 */
std::vector<Eigen::Isometry3d> remainingPath(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                             const Eigen::Isometry3d& T_map_body);

/// The policy's state machine (one active goal at a time).
class Replanner {
 public:
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit Replanner(const ReplannerConfig& config = ReplannerConfig());

  /// A new goal: the next decide() asks for a plan (NewGoal); the current path is dropped.
  void setGoal(const Eigen::Vector3d& goal_position_map);
  /// No goal any more (reached, cancelled, aborted): decide() returns None.
  void clearGoal();
  bool hasGoal() const { return has_goal_; }

  /**
   * @brief Decides whether to plan now.
   * @param now_s current time [s] (simulated or wall, but monotonic).
   * @param position_map vehicle position [m].
   * ClearanceLoss (the last noteSnapshotCheck found the current path below D_min) is returned at
   * once, regardless of the period; NoPath (no valid path yet) and Periodic at the fixed rate.
   */
  ReplanReason decide(double now_s, const Eigen::Vector3d& position_map) const;

  /// Result of checking the remaining current path against a new snapshot: clearance [m]
  /// against the required D_min [m]. Below -> the path is invalid, decide() says ClearanceLoss.
  void noteSnapshotCheck(double clearance_m, double d_min_m);

  /// A planning attempt finished at now_s [s]; on success the new path is the current one.
  void notePlanned(double now_s, bool success, const std::vector<Eigen::Isometry3d>& path_map);

  /// The current path is invalid (e.g. a failed check): the nodelet must hold until a new plan.
  bool mustHold() const { return has_goal_ && (!has_path_ || !path_valid_); }

  /// The current path (empty if none).
  const std::vector<Eigen::Isometry3d>& currentPath() const { return path_map_; }

  /// Warm start for the next plan: the remaining part of the current path (empty if none).
  std::vector<Eigen::Isometry3d> warmStart(const Eigen::Isometry3d& T_map_body) const;

  /// Clearance to demand of a plan whose start keeps start_clearance_m [m] (escape rule): D_min
  /// when the start keeps it; else the start's clearance minus escape_margin_m, at least
  /// min(min_escape_clearance_m, half the start's) and 0; a start touching or inside the map
  /// (clearance <= 0) gets its clearance minus escape_margin_m (negative: only moving away passes
  /// checkEscapePath()).
  double requiredClearance(double d_min_m, double start_clearance_m) const;

  const ReplannerConfig& config() const { return config_; }

 private:
  ReplannerConfig config_;
  bool has_goal_ = false;
  Eigen::Vector3d goal_map_ = Eigen::Vector3d::Zero();
  bool has_path_ = false;
  bool path_valid_ = true;
  bool planned_once_ = false;
  double last_plan_s_ = 0.0;  ///< time of the last planning attempt [s]
  double next_due_s_ = 0.0;   ///< next slot of the fixed-rate schedule [s]
  std::vector<Eigen::Isometry3d> path_map_;
};

/**
 * @brief Heave escape of a body closer than D_min to the map when every plan from its pose is
 * refused (a hull of a newly seen obstacle or of a mover grown onto the body): a straight heave
 * of config.escape_heave_m (then half of it) down, with the attitude kept. The Aqua2 cannot sway
 * and turning sweeps the 0.65 m body through the water next to it, but it can heave in place,
 * so this motion moves away without sweeping towards anything. Never up: the camera, tilted
 * 40 deg down, has looked at the water below, never above (unknown space counts as free, so an
 * upward escape would be judged on a map that cannot know what is there).
 * Accepted when, by the independent validator, the body never gets closer to the map than at
 * the start (minus the validator's tolerance_m) and ends at least escape_min_gain_m further
 * away, inside bounds and below the surface.
 * @return {T_map_body, end pose}, or empty when no heave down is clear; *end_clearance_m
 * (if given) is the end pose's map clearance [m].
 */
std::vector<Eigen::Isometry3d> verticalEscape(const CollisionWorld& world,
                                              const PathValidator& validator,
                                              const Eigen::Isometry3d& T_map_body,
                                              const ReplannerConfig& config, double tolerance_m,
                                              double* end_clearance_m = nullptr);

/**
 * @brief Online acceptance of a path from the current pose (escape rule of
 * Replanner::requiredClearance). With first_m >= d_min_m: the validator's check with d_min_m.
 * Otherwise (the start keeps start_clearance_m < D_min): the first config.escape_dip_length_m of
 * the path (arc length of the positions; turns on the spot count as zero) must keep first_m and
 * the rest min(D_min, max(first_m, start_clearance_m)), i.e. never closer than the start after
 * the dip (no creeping), all with tolerance_m, inside bounds and below the surface.
 * min_clearance_m is the smaller of the two parts'; worst_segment indexes the input path.
 */
ValidationResult checkEscapePath(const PathValidator& validator,
                                 const std::vector<Eigen::Isometry3d>& waypoints_map,
                                 double d_min_m, double first_m, double start_clearance_m,
                                 const ReplannerConfig& config, double tolerance_m);

/// What giveWayToMovers() decided.
struct GiveWay {
  bool needed = false;        ///< the body is closer than D_min to a mover's predicted volume
  double mover_clearance_m = std::numeric_limits<double>::infinity();  ///< that distance [m]
  double heave_m = 0.0;       ///< heave down to try first (verticalEscape's escape_heave_m) [m]
};

/**
 * @brief Give-way to movers (issue 5; the diver of paper section IV-B). A body closer than D_min
 * to the map normally escapes by planning with the clearance relaxed to what its start keeps
 * (Replanner::requiredClearance): right for a wall seen late, which stays where it is. A mover
 * keeps coming: every replan then starts a little closer (measured in pool_diver: 0.47 -> 0.11 m
 * in 2 s of accepted escape plans passing in front of the diver; one contact in 42 runs). So
 * near a mover the body first gets out of its way, with the heave escape (verticalEscape, down
 * only) deep enough to put its top D_min + give_way_margin_m below the mover's lowest predicted
 * point, at least escape_heave_m and at most give_way_max_heave_m (the caller falls back to the
 * swim escape when the heave is not clear).
 * @param movers_world the movers' predicted (swept) volumes alone: no floor, no static hulls.
 * @param movers_low_z_m lowest point of those volumes [m] (map z, up positive).
 * @param body_size_m the body's box [m]; its top is at z + body_size_m.z() / 2 for a level body.
 */
GiveWay giveWayToMovers(const CollisionWorld& movers_world, double movers_low_z_m,
                        const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& body_size_m,
                        double d_min_m, const ReplannerConfig& config);

/// Parameters of ObservedSpace (defaults: the simulated front camera of the issue, 120 x 90 deg).
struct ObservedSpaceConfig {
  /// Voxel edge of the observed-space grid [m].
  double voxel_m = 0.25;
  /// Horizontal field of view of the camera [rad].
  double hfov_rad = 120.0 * 3.14159265358979323846 / 180.0;
  /// Vertical field of view of the camera [rad].
  double vfov_rad = 90.0 * 3.14159265358979323846 / 180.0;
  /// A voxel centre counts as observed up to this distance from the camera [m].
  double range_m = 6.0;
};

/**
 * @brief The part of the water the camera has looked at: the union of the camera's view frustums
 * (rectangular, clipped at range_m; occlusion ignored, so space behind a seen obstacle counts as
 * observed) and of the volumes the body occupied, on a voxel grid. Memory grows with the explored
 * volume, not with time.
 *
 * Online navigation treats unknown space as free (paper section III-B1); with the Aqua2 front
 * camera tilted 40 deg down the top of the image is only 5 deg above the horizon, so an obstacle
 * seen from below is seen only up to about the vehicle's height and the water above its seen top
 * is never observed. ObservedSpace lets the planner tell "free, observed" from "never looked at"
 * there (see extrudeIntoUnobserved()).
 *
 * Thread safety: none (the planner's worker thread owns it).
 */
class ObservedSpace {
 public:
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit ObservedSpace(const ObservedSpaceConfig& config = ObservedSpaceConfig());

  /// Marks every voxel whose centre lies in the camera's frustum: optical frame of T_map_camera
  /// z forward, x right, y down, |x/z| <= tan(hfov/2), |y/z| <= tan(vfov/2), distance <= range.
  void addView(const Eigen::Isometry3d& T_map_camera);
  /// Marks the voxels a box of size_m [m] centred at T_map_box touches (the water the body
  /// occupies is free).
  void addBox(const Eigen::Isometry3d& T_map_box, const Eigen::Vector3d& size_m);
  /// True iff the voxel containing p_map [m] was observed.
  bool observed(const Eigen::Vector3d& p_map) const;
  /// True iff every voxel above p_map's voxel up to the one containing p_map + height_m [m] (up)
  /// was observed.
  bool observedAbove(const Eigen::Vector3d& p_map, double height_m) const;
  /// Number of observed voxels.
  std::size_t size() const { return voxels_.size(); }
  const ObservedSpaceConfig& config() const { return config_; }

 private:
  /// Voxel index of a map coordinate [m] along one axis.
  long index(double coordinate_m) const;
  std::uint64_t key(const Eigen::Vector3d& p_map) const;
  std::uint64_t key(long ix, long iy, long iz) const;
  void mark(long ix, long iy, long iz) { voxels_.insert(key(ix, iy, iz)); }
  ObservedSpaceConfig config_;
  std::unordered_set<std::uint64_t> voxels_;
};

/**
 * @brief Swim escape, for when the heave down of verticalEscape() is blocked as well (measured in
 * the CI run of 2026-12-12 and reproduced under load: in the wreck, nose-on to a side hull or
 * beside it with the floor hull below, every plan was refused for 100 s). Candidates: level
 * headings at offsets of 0, +-30, ..., 180 deg from the current yaw and a straight swim of
 * config.escape_swim_m (then half of it) along the new heading; up to 60 deg the turn is made
 * while swimming ({T_map_body, end pose}, validated with the attitude interpolated along the
 * swim), otherwise (or if that is refused) on the spot first ({T_map_body, turned pose, end
 * pose}). One more candidate, tried after the turns of up to 60 deg and preferred to the larger
 * turns on the spot unless they end more than escape_margin_m further out: backing off, the
 * attitude levelled with the yaw kept, escape_swim_m (then half) straight back along the body's
 * -x into observed water only ({T_map_body, end pose}; WaypointController swims it in reverse,
 * max_reverse_distance_m), for when the body is nose-on to something that every turn sweeps
 * into. Accepted when, by the independent validator, the body keeps the relaxed escape
 * clearance on the way (the start's clearance minus config.escape_margin_m, as
 * Replanner::requiredClearance: a turn on the spot swings a corner of the body towards what it
 * faces), inside bounds and below the surface, and ends at least escape_min_gain_m further from
 * the map than it starts. Unknown space counts as free in the map, so a heading more than
 * max_turn_unobserved_rad (default 60 deg: half the camera's 120 deg field of view, the water
 * just looked at) from the current one is taken only if its end lies in observed (the body's
 * trail, the camera's views; none if null). The candidate ending furthest from the map wins.
 * @return {T_map_body, [turned pose,] end pose}, or empty; *end_clearance_m (if given) is the
 * end pose's map clearance [m], NaN when empty.
 */
std::vector<Eigen::Isometry3d> swimEscape(const CollisionWorld& world,
                                          const PathValidator& validator,
                                          const Eigen::Isometry3d& T_map_body,
                                          const ReplannerConfig& config, double tolerance_m,
                                          const ObservedSpace* observed = nullptr,
                                          double* end_clearance_m = nullptr,
                                          double max_turn_unobserved_rad = M_PI / 3.0);

/**
 * @brief "The unseen top of a seen obstacle": a convex polytope (vertices_map [m]) extended
 * straight up over never-observed water above its top. A vertex within top_band_m [m] of the
 * polytope's highest vertex is lifted by max_height_m [m] unless every voxel above it up to
 * required_m [m] (the clearance a body passing over needs: D_min plus half the body height) was
 * observed; the result is the convex hull of the original and lifted vertices, i.e. the polytope
 * swept upwards (still convex). Unchanged when the water above its top was observed.
 * @param lifted_m if not null, receives the largest lift applied [m].
 */
std::vector<Eigen::Vector3d> extrudeIntoUnobserved(const std::vector<Eigen::Vector3d>& vertices_map,
                                                   const ObservedSpace& observed,
                                                   double max_height_m, double top_band_m,
                                                   double required_m,
                                                   double* lifted_m = nullptr);

}  // namespace aquanav
