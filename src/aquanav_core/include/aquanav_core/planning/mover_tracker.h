/**
 * @file mover_tracker.h
 * @brief Moving obstacles in the online map (the diver of paper section IV-B): tells a body that
 * translates from a static surface that is being revealed, estimates its velocity from the map
 * snapshots and predicts the water it is about to occupy. ROS-free; the planner nodelet calls it
 * on every snapshot.
 *
 * The convex-hull map has no notion of motion: a diver shows up as hulls that appear in front of
 * it and (once the camera has cleared the water behind it, see ObservationHistory) disappear
 * behind it. Planning on the snapshot alone goes round where the diver is, often round its
 * leading end, into the water it swims into next (seen in closed loop in pool_diver).
 *
 * What the map shows of a diver (the simulated camera in pool_diver): its front
 * advances at its speed, but its trail stays: the leading end cap sweeps every voxel of the
 * body's cross-section as it passes, and the camera, tilted 40 deg down, sees those voxels again
 * only while they stay in its rectangular field of view (|azimuth| shrinks towards the top of
 * the image), so the trail is cleared only close to the body; in closed loop the diver's object
 * grew to 6 m along its path. So the box cannot tell a translating body from a surface being
 * revealed; the tracker uses the front and the shape instead.
 *
 * Method:
 *  1. Objects: the snapshot's polytopes grouped by proximity (axis-aligned boxes grown by
 *     cluster_gap_m overlap: one connected component = one object).
 *  2. Tracks: each object continues the track of the previous snapshot whose box, grown by
 *     gate_m, overlaps it most (one track per object; unmatched objects start new tracks). A
 *     track that was a mover within hold_s goes first to the object reaching furthest along its
 *     velocity among those overlapping its last box swept on by that velocity since it was last
 *     seen moving: when the camera clears the middle of a diver's trail, its object splits and
 *     the front, not the larger trail, keeps the track, also after a gap in the snapshots; a
 *     front seen again at least min_travel_m beyond where it was last seen restarts the hold.
 *  3. Front velocity: least-squares slopes of the box's min and max faces over the last
 *     window_s; per axis the face moving outwards faster is the front (a trail or a shrinking
 *     side is ignored). A track is a mover when the front's speed lies in [min_speed_mps,
 *     max_speed_mps], it is mostly horizontal (|v_z| <= max_vertical_fraction |v|: a pillar or
 *     a wall revealed from top to bottom is not a diver), the object is no larger than
 *     max_cross_section_m across the motion (floors, walls and hulls are larger), the front has
 *     advanced at least min_travel_m since the track started (a small object being revealed
 *     stops growing at its size) and the track is at least min_history_s old; once a mover, a
 *     track whose front stalls stays one with its last velocity for hold_s after it was last
 *     seen moving, and a slower front in the same direction within peak_hold_s of a faster one
 *     keeps the faster velocity (peak hold).
 *     Water test (when update() is given the observed-free water): the front must have advanced
 *     into water the camera had seen free. Each of the object's polytopes that reaches beyond
 *     the front of its oldest box in the window is probed one voxel inside the centre of its
 *     leading end, in the free space of that time; at least min_free_front_fraction of the
 *     probes must have been free. A static surface being revealed only ever appears where
 *     nothing had been seen (rays end at a solid surface, so its inside is never observed free),
 *     while a body that swims displaces water seen before. Known limit: a diver swimming into
 *     water not seen free is not a mover until its front reaches water that was (in pool_diver
 *     campaign run 159 a vehicle that loitered nose up in the diver's lane, before
 *     WaypointControllerConfig::max_path_tilt_rad, was touched).
 *     Without it, a pipe revealed along its axis (`cluttered_online`: the pipes across the
 *     channel, seen while the vehicle turns along them) was a mover, and its sweep put a
 *     phantom obstacle next to the vehicle, whose escape rule then let it close in on the real
 *     pipe (`scripts/campaign scenes/online/cluttered_online.yaml --first-run 17 --runs 1
 *     --verbose`).
 *  4. Prediction: each polytope of a mover is swept along the front velocity over the time its
 *     front has been stalled (held movers: where it would be by now; at most hold_s of travel)
 *     plus horizon_s (at most max_sweep_m): the convex hull of the polytope and of its copy
 *     translated by the predicted displacement, which is the exact volume it covers while
 *     translating (convex). MoverVolume::kAhead drops the water a held mover has swum through
 *     since it was last seen moving: the sweep starts where it would be by now (its polytopes
 *     as seen are kept, appended).
 *
 * Thread safety: none (the planner's worker thread owns one).
 */
#pragma once

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/common/param_table.h"

#include <Eigen/Core>

#include <cstddef>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace aquanav {

class FreeSpaceSnapshot;

/// Parameters of MoverTracker (defaults: a diver-sized body, 0.1-1.5 m/s, in the online map).
struct MoverTrackerConfig {
  /// Polytopes whose axis-aligned boxes, grown by this, overlap belong to one object [m].
  double cluster_gap_m = 0.25;
  /// An object continues a previous track whose box grown by this overlaps it [m].
  double gate_m = 0.6;
  /// Front velocity estimated over this much of a track's history [s].
  double window_s = 1.2;
  /// A track needs at least this much history to be a mover [s].
  double min_history_s = 0.6;
  /// Slowest mover: slower centres count as static (map jitter) [m/s].
  double min_speed_mps = 0.1;
  /// Fastest mover: faster centre motion is a mismatch or a merge, not a body [m/s].
  double max_speed_mps = 1.5;
  /// Objects larger than this across the motion are never movers (surfaces, floors, hulls) [m].
  double max_cross_section_m = 1.2;
  /// A mover's front has advanced at least this far since its track started [m].
  double min_travel_m = 0.5;
  /// A mover's front moves mostly horizontally: |v_z| <= this times its speed [-].
  double max_vertical_fraction = 0.5;
  /// A mover whose front is not seen to advance any more (the map defers small changes for up
  /// to 1 s; the camera, looking ahead and down, loses a diver that comes alongside) stays a
  /// mover with its last velocity for this long, as long as its shape still qualifies; its
  /// prediction then starts where it would be by now. A diver beside the vehicle, or at its
  /// depth in the top of the down-tilted camera's image, can stay unseen (and the map publish no
  /// snapshot) for many seconds; shorter holds expired just before it was seen again and the
  /// diver swam into the vehicle (pool_diver online, `scripts/sim --mode online`). Held movers
  /// are extrapolated at their velocity, see predict() [s].
  double hold_s = 20.0;
  /// A slower front in the same direction (within ~45 deg) within this time of a faster one
  /// keeps the faster velocity (a stall being averaged into the window_s slope, plus the map's
  /// deferral); a front in another direction replaces it at once [s].
  double peak_hold_s = 2.5;
  /// Prediction horizon of the sweep [s]; 0 = track but do not sweep.
  double horizon_s = 3.0;
  /// Longest predicted displacement over the horizon [m] (a held mover's travel since it was
  /// last seen comes on top, at most hold_s of it).
  double max_sweep_m = 2.5;
  /// A held mover's predicted volume grows on every side by this fraction of the distance it
  /// has travelled unseen (it may drift off its line out of view) [-].
  double unseen_spread = 0.1;
  /// ... by at most this much [m].
  double max_unseen_margin_m = 0.5;
  /// Water test of step 3: fraction of the polytopes reaching beyond the front of the window's
  /// oldest box whose leading ends lay in observed-free water at that time; 0 = no test [-].
  double min_free_front_fraction = 0.5;
};

/**
 * @brief The parameters of MoverTrackerConfig by name: the field names with a `mover_` prefix
 * (`mover_horizon_s`, ...), as private parameters of the planner nodelet and
 * `scripts/campaign --param`; defaults from a default config. Cross-field rules
 * (max_speed_mps > min_speed_mps) are checked by the MoverTracker constructor.
 */
std::vector<ParamInfo> moverTrackerParamInfo();
/// Sets one parameter from text; std::invalid_argument naming it on an unknown name or a value
/// outside its range (the config is unchanged then).
void setMoverTrackerParam(MoverTrackerConfig& config, const std::string& name,
                          const std::string& value);
/// Current value of a parameter as text; std::invalid_argument on an unknown name.
std::string getMoverTrackerParam(const MoverTrackerConfig& config, const std::string& name);
/// True iff name is one of moverTrackerParamInfo().
bool isMoverTrackerParam(const std::string& name);

/// Which volume MoverTracker::predict() gives a held mover (one whose front is not seen moving).
enum class MoverVolume {
  /// From where it was last seen to where it would be by the end of the horizon: it may have
  /// stopped unseen.
  kBand,
  /// From where it would be by now to the end of the horizon, plus its polytopes as seen
  /// (appended): for a body inside the band behind a held mover (the band alone would leave it
  /// no start to move away from).
  kAhead,
};

/// One object of the latest snapshot.
struct TrackedObject {
  Eigen::Vector3d min_map = Eigen::Vector3d::Zero();  ///< box of its polytopes, min corner [m]
  Eigen::Vector3d max_map = Eigen::Vector3d::Zero();  ///< box of its polytopes, max corner [m]
  std::vector<std::size_t> polytope_indices;          ///< into the snapshot's polytope list
  Eigen::Vector3d velocity_map_mps = Eigen::Vector3d::Zero();  ///< front velocity [m/s]
  double history_s = 0.0;                             ///< track age [s]
  /// Time since the front was last seen advancing at velocity_map_mps (held movers): the sweep
  /// starts where it would be by now [s].
  double stalled_s = 0.0;
  /// Time since the front was last seen moving at all at a mover's speed: held no longer than
  /// hold_s [s].
  double unseen_s = 0.0;
  bool mover = false;                                 ///< the classification of step 3
  unsigned long track_id = 0;
};

class MoverTracker {
 public:
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit MoverTracker(const MoverTrackerConfig& config = MoverTrackerConfig());

  /**
   * @brief Adds the snapshot taken at t_s [s] (monotonic; earlier than the last one resets the
   * tracks) and returns its objects, classified. Polytopes with fewer than one finite vertex are
   * ignored.
   * @param free_map observed-free water at t_s (null: no water test, and the earlier ones are
   *        dropped). The tracker keeps those of the last window_s for the water test of step 3.
   */
  const std::vector<TrackedObject>& update(
      double t_s, const std::vector<ConvexPolytope>& polytopes,
      std::shared_ptr<const FreeSpaceSnapshot> free_map = nullptr);

  /// The objects of the last update().
  const std::vector<TrackedObject>& objects() const { return objects_; }

  /**
   * @brief The snapshot's polytopes with every mover's polytopes swept over horizon_s along its
   * velocity (step 4); the others unchanged. Same order and names as @p polytopes, which must be
   * the list last passed to update(); with MoverVolume::kAhead, the held movers' polytopes as
   * seen follow (names suffixed " (as seen)").
   * @param horizon_scale multiplies horizon_s (e.g. 0.5 to shorten the prediction) [-].
   * @param now_s current time [s]: the time since the last update() counts as stalled (a map
   *        that does not change publishes no snapshot, but the mover keeps moving: its sweep
   *        goes on, at most hold_s of travel). A mover is not swept once an update() more than
   *        hold_s after it was last seen moving has found it still unseen; between updates,
   *        never expired. NaN: at the last update's time.
   * @param volume for held movers: the whole band since last seen, or only ahead of now.
   */
  std::vector<ConvexPolytope> predict(const std::vector<ConvexPolytope>& polytopes,
                                      double horizon_scale = 1.0,
                                      double now_s = std::numeric_limits<double>::quiet_NaN(),
                                      MoverVolume volume = MoverVolume::kBand) const;

  /// Drops every track (a new goal, a map reset).
  void reset();

  std::size_t moverCount() const;
  /**
   * @brief Movers that predict() still sweeps (held no longer than hold_s at the last update:
   * holds expire at updates only, whatever the time since); 0 once every hold has expired, so
   * a caller re-predicting between snapshots can stop.
   */
  std::size_t sweptMoverCount() const;
  const MoverTrackerConfig& config() const { return config_; }

 private:
  struct Sample {
    double t_s;
    Eigen::Vector3d min_map;
    Eigen::Vector3d max_map;
  };
  struct Track {
    unsigned long id = 0;
    double start_t_s = 0.0;       ///< time of the track's first sample [s]
    Sample first{0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  ///< that sample
    double last_mover_t_s = -1e300;  ///< last time its own front moved like a mover's [s]
    double peak_t_s = -1e300;        ///< time of the held (peak) mover velocity [s]
    double reacquired_t_s = -1e300;  ///< last time its front was seen again on beyond a gap [s]
    Eigen::Vector3d last_velocity_mps = Eigen::Vector3d::Zero();  ///< that velocity [m/s]
    std::deque<Sample> history;   ///< the samples within window_s [s]
  };
  /// front_in_seen_water(velocity, oldest box of the window) -> the water test of step 3.
  using WaterTest = std::function<bool(const Eigen::Vector3d&, const Sample&)>;
  void classify(Track& track, TrackedObject& object, const WaterTest& front_in_seen_water) const;

  MoverTrackerConfig config_;
  std::vector<Track> tracks_;
  std::vector<TrackedObject> objects_;
  unsigned long next_id_ = 1;
  double last_t_s_ = -1e300;
  /// Observed-free water of the updates within window_s (oldest first) [s].
  std::deque<std::pair<double, std::shared_ptr<const FreeSpaceSnapshot>>> free_history_;
};

/// The vertices of a polytope grown by margin_m [m] on every side (Minkowski sum with a cube of
/// half-size margin_m: 8 copies of each vertex; the convex hull is taken by the caller).
std::vector<Eigen::Vector3d> grownVertices(const std::vector<Eigen::Vector3d>& vertices_map,
                                           double margin_m);

/// The convex volume a polytope covers while translating by displacement_m [m]: its vertices
/// and the same vertices translated (the convex hull is taken by CollisionWorld::addPolytopes).
std::vector<Eigen::Vector3d> sweptVertices(const std::vector<Eigen::Vector3d>& vertices_map,
                                           const Eigen::Vector3d& displacement_m);

}  // namespace aquanav
