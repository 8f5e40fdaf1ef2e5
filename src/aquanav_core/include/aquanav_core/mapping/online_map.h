/**
 * @file online_map.h
 * @brief The online map pipeline of paper section III-B1, one cloud at a time: voxel filter,
 * known-floor returns turned into free rays, the OctoMap observation history, the incremental
 * convex-hull map (greedy projection triangulation + convex decomposition) and the
 * observed-free water (FreeSpaceMap). The map nodelet and the in-process campaign runner both
 * run exactly this.
 *
 * Thread safety: none; one mapping thread owns an OnlineMap. snapshot() hands out immutable
 * snapshots that any thread may read.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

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
  ObservationHistoryConfig history;
  ConvexHullMapConfig hulls;
  FreeSpaceMapConfig free;
};

/// What one cloud did.
struct OnlineMapUpdate {
  InsertStats insert;
  HullMapUpdateStats hulls;
  FreeSpaceInsertStats free;
  std::size_t points_filtered = 0;   ///< after the voxel filter [-]
  std::size_t points_on_floor = 0;   ///< returns on the known floor (free rays) [-]
  double time_ms = 0.0;              ///< whole update [ms]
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
