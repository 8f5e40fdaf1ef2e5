/**
 * @file free_space_map.h
 * @brief Observed-free water: the voxels that camera rays have crossed, ray-cast with OctoMap's
 * own computeUpdate / computeRayKeys (Hornung et al. 2013) on OctoMap's voxel keys, and immutable
 * snapshots that the online planner queries: is a body pose, or a motion, inside observed-free
 * water with a margin? A voxel is free once a ray crossed it and no later return fell in it
 * (a return makes it not free until a ray crosses it again: a mover that leaves frees its
 * water). Storage is a sparse grid of 8 x 8 x 8-voxel bit chunks shared copy-on-write with the
 * snapshots, so a snapshot costs a copy of the chunk table, not of the voxels.
 *
 * Online navigation plans optimistically (unknown water counts as free, paper section III-B1),
 * but commits only to water it has seen to be free, after FASTER (Tordesillas et al., "FASTER:
 * Fast and Safe Trajectory Planner for Navigation in Unknown Environments", T-RO 2021): the part
 * of a plan the vehicle swims before the next plan can replace it must lie in FreeSpaceSnapshot
 * free voxels, in every direction, vertically included.
 *
 * Header depends on Eigen and std only (octomap behind a pimpl).
 * Thread safety: a FreeSpaceMap is owned by one thread (the mapping thread); its snapshots are
 * immutable and may be read from any thread.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace aquanav {

/// Parameters of the free-space map.
struct FreeSpaceMapConfig {
  /// Voxel edge of the free-space octree [m]. Coarser than the obstacle history: only the
  /// question "has this water been seen" is asked of it, with a margin of ~0.4 m.
  double resolution_m = 0.2;
  /// Rays clear free space up to this range; hits beyond it count as free rays to it [m].
  double max_range_m = 6.0;
  /// Depth of a return's shadow: the water up to this far behind a seen surface, along the ray
  /// that saw it, is not asked of the free space (the hull map keeps D_min from seen surfaces;
  /// the water just behind a thin pipe is never seen free, and with no allowance the vehicle
  /// stops at cluttered_online's X-brace). Water beyond a surface's seen edge is in no ray's
  /// shadow, so it stays unknown: the top of a wall seen from below is not assumed [m].
  double surface_band_m = 0.4;
};

/// What one insertion did.
struct FreeSpaceInsertStats {
  std::size_t rays = 0;            ///< rays cast (hits and free rays) [-]
  std::size_t nonfinite = 0;       ///< rays dropped for a non-finite coordinate [-]
  std::size_t free_voxels_updated = 0;  ///< voxels updated as free [-]
  double time_ms = 0.0;            ///< wall time [ms]
};

/**
 * @brief Immutable view of the observed-free water at one time. Queries treat as known (not
 * unknown) the space above the water surface (nothing to hit there) and below the known floor
 * (the floor is part of the known geometry); everything else must be a free voxel.
 */
class FreeSpaceSnapshot {
 public:
  ~FreeSpaceSnapshot();
  FreeSpaceSnapshot(const FreeSpaceSnapshot&) = delete;
  FreeSpaceSnapshot& operator=(const FreeSpaceSnapshot&) = delete;

  /// Reads toBinary()'s format. @throws std::invalid_argument on a malformed stream.
  static std::shared_ptr<const FreeSpaceSnapshot> fromBinary(const std::string& data,
                                                             double resolution_m,
                                                             double surface_z_m,
                                                             double floor_z_m);

  /// True iff p_map [m] lies in an observed-free voxel (or above the surface / below the floor).
  bool isFree(const Eigen::Vector3d& p_map) const;

  /**
   * @brief True iff the box of size_m [m] centred at T_map_box, grown by margin_m [m] on every
   * side, lies in observed-free water, sampled at spacing <= resolution / 2. A sample on a seen
   * surface or in its shadow (FreeSpaceMapConfig::surface_band_m) passes too: seen obstacles are
   * the hull map's to keep D_min from, the margin is against water never seen. Sample points within
   * exempt_radius_m [m] of exempt_center_map (e.g. the water the grown body reaches by turning
   * on the spot where it is) are not asked.
   * @param first_unknown_map if not null and the test fails, receives an unknown sample point.
   */
  bool boxFree(const Eigen::Isometry3d& T_map_box, const Eigen::Vector3d& size_m, double margin_m,
               const Eigen::Vector3d& exempt_center_map = Eigen::Vector3d::Zero(),
               double exempt_radius_m = -1.0, Eigen::Vector3d* first_unknown_map = nullptr) const;

  /// Serialises the free voxels (per chunk: its index and 512 bits; little-endian).
  std::string toBinary() const;

  double resolution() const { return resolution_m_; }
  double surfaceZ() const { return surface_z_m_; }
  double floorZ() const { return floor_z_m_; }
  /// Observed-free voxels [-].
  std::size_t numFreeVoxels() const;
  /// Chunks holding them [-].
  std::size_t numChunks() const;

  struct Grid;  ///< the chunk table (implementation)

 private:
  friend class FreeSpaceMap;
  FreeSpaceSnapshot(std::shared_ptr<const Grid> grid, double resolution_m, double surface_z_m,
                    double floor_z_m);
  std::shared_ptr<const Grid> grid_;
  double resolution_m_;
  double surface_z_m_;
  double floor_z_m_;
};

/**
 * @brief Observed-free voxels: every voxel a ray crosses before its return is free, the return's
 * voxel is not (octomap's insertPointCloud semantics, binary) and the voxels behind it along the
 * ray, surface_band_m deep, are its shadow; plus free rays (no return up to
 * max_range_m, or returns from the known floor) and the volumes the body itself occupied.
 */
class FreeSpaceMap {
 public:
  /// @param surface_z_m, floor_z_m: see FreeSpaceSnapshot (floor -inf: no known floor) [m].
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit FreeSpaceMap(const FreeSpaceMapConfig& config = FreeSpaceMapConfig(),
                        double surface_z_m = 0.0,
                        double floor_z_m = -std::numeric_limits<double>::infinity());
  ~FreeSpaceMap();
  FreeSpaceMap(const FreeSpaceMap&) = delete;
  FreeSpaceMap& operator=(const FreeSpaceMap&) = delete;

  /**
   * @brief One cloud seen from sensor_origin_map: each hit's ray is free up to the hit, the hit's
   * voxel occupied; each free ray (end point, map frame) is free up to its end. Non-finite
   * points are dropped and counted; a non-finite origin inserts nothing.
   */
  FreeSpaceInsertStats insert(const std::vector<Eigen::Vector3d>& hits_map,
                              const Eigen::Vector3d& sensor_origin_map,
                              const std::vector<Eigen::Vector3d>& free_ray_ends_map = {});

  /// The voxels a box of size_m [m] at T_map_box covers are free (the water the body is in).
  void addBox(const Eigen::Isometry3d& T_map_box, const Eigen::Vector3d& size_m);

  /// An immutable copy of the present state.
  std::shared_ptr<const FreeSpaceSnapshot> snapshot() const;

  /// Memory of the chunk grid (chunks and table entries) [byte].
  std::size_t memoryBytes() const;
  const FreeSpaceMapConfig& config() const { return config_; }

 private:
  FreeSpaceMapConfig config_;
  double surface_z_m_;
  double floor_z_m_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aquanav
