/**
 * @file online_map.h
 * @brief The online map pipeline of paper section III-B1, one cloud at a time: voxel filter,
 * known-floor returns turned into free rays, the OctoMap observation history, the incremental
 * convex-hull map (greedy projection triangulation + convex decomposition) and the
 * observed-free water (FreeSpaceMap). The map nodelet and the in-process campaign runner both
 * run exactly this.
 *
 * Thread safety: none; one mapping thread owns an OnlineMap (integrate() may use a second thread
 * of its own for the free space, see OnlineMapConfig::free_space_thread). snapshot() hands out
 * immutable snapshots that any thread may read.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aquanav_core/common/param_table.h"
#include "aquanav_core/mapping/convex_hull_map.h"
#include "aquanav_core/mapping/free_space_map.h"
#include "aquanav_core/mapping/observation_history.h"

namespace aquanav {

/// Parameters of the pipeline around the three maps.
struct OnlineMapConfig {
  /// Leaf of the PCL voxel-grid filter applied to each cloud before insertion [m].
  double voxel_leaf_m = 0.1;
  /// Known floor height (scene floor_z), if any [m]: returns less than known_floor_band_m above
  /// it are free-space evidence, not obstacles to map.
  std::optional<double> known_floor_z_m;
  /// See known_floor_z_m; 0 = map the floor [m].
  double known_floor_band_m = 0.15;
  /// Water surface [m]: no obstacle is above it (free-space queries).
  double surface_z_m = 0.0;
  /// Deployment: the vehicle starts in open water, so the water within this of the body at its
  /// first addBody() pose counts as observed free (the camera never sees behind or beside the
  /// body at rest) [m]; 0 = only the body's own volume.
  double start_free_margin_m = 1.0;
  /// integrate(): ray-cast the observed-free water on a second thread while the history and the
  /// hulls are updated. The two do not share data, so the maps do not depend on it; it takes the
  /// free space out of the update's wall time, not out of its CPU time (compare with
  /// aquanav_map_bench --scene scenes/large/terrain_fault.yaml --only explore --param
  /// free_space_thread=false).
  bool free_space_thread = true;
  ObservationHistoryConfig history;
  ConvexHullMapConfig hulls;
  FreeSpaceMapConfig free;
};

/**
 * @brief The parameters of OnlineMapConfig and the configs it contains, by name: private
 * parameters of the map nodelet and `scripts/campaign --param`; defaults from a default
 * config. One name may set several fields that must agree: resolution_m and block_size_m set
 * both the history's and the hull map's, max_range_m both the history's and the free space's.
 * The free space's own fields are free_resolution_m and free_surface_band_m. Cross-field rules
 * (block_size_m a multiple of resolution_m) are checked by the OnlineMap constructor.
 */
std::vector<ParamInfo> onlineMapParamInfo();
/// Sets one parameter from text; std::invalid_argument naming it on an unknown name or a value
/// outside its range (the config is unchanged then).
void setOnlineMapParam(OnlineMapConfig& config, const std::string& name, const std::string& value);
/// Current value of a parameter as text; std::invalid_argument on an unknown name.
std::string getOnlineMapParam(const OnlineMapConfig& config, const std::string& name);
/// True iff name is one of onlineMapParamInfo().
bool isOnlineMapParam(const std::string& name);

/// What one cloud did.
struct OnlineMapUpdate {
  InsertStats insert;
  HullMapUpdateStats hulls;
  FreeSpaceInsertStats free;
  std::size_t points_filtered = 0;   ///< after the voxel filter [-]
  std::size_t points_on_floor = 0;   ///< returns on the known floor (free rays) [-]
  double time_ms = 0.0;              ///< whole update [ms]
  /// CPU time of the update's helper threads (free_space_thread, the hull map's rebuild
  /// threads); the calling thread's own is not included [ms].
  double helper_cpu_ms = 0.0;
};

/// Immutable state of the map for the planner.
struct OnlineMapSnapshot {
  std::shared_ptr<const MapSnapshot> hulls;
  std::shared_ptr<const FreeSpaceSnapshot> free;
};

class OnlineMap {
 public:
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit OnlineMap(const OnlineMapConfig& config = OnlineMapConfig());
  ~OnlineMap();
  OnlineMap(const OnlineMap&) = delete;
  OnlineMap& operator=(const OnlineMap&) = delete;

  /**
   * @brief Integrates one cloud: hits and no-return ray ends in the sensor frame, sensor pose
   * T_map_sensor. Non-finite points are dropped (counted in the insert stats).
   */
  OnlineMapUpdate integrate(const std::vector<Eigen::Vector3d>& points_sensor,
                            const Eigen::Isometry3d& T_map_sensor,
                            const std::vector<Eigen::Vector3d>& no_return_sensor = {});

  /// The water the body occupies is observed free (it is there); the first pose's water within
  /// start_free_margin_m too.
  void addBody(const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& size_m);

  /// The hull map's latest snapshot and a fresh free-space snapshot.
  OnlineMapSnapshot snapshot() const;

  const ObservationHistory& history() const { return *history_; }
  const ConvexHullMap& hulls() const { return *hulls_; }
  const FreeSpaceMap& free() const { return *free_; }
  const OnlineMapConfig& config() const { return config_; }

 private:
  OnlineMapConfig config_;
  std::unique_ptr<ObservationHistory> history_;
  std::unique_ptr<ConvexHullMap> hulls_;
  std::unique_ptr<FreeSpaceMap> free_;
  bool have_body_ = false;
};

}  // namespace aquanav
