/**
 * @file observation_history.h
 * @brief Occupancy history of the observations of an unknown space (paper section III-B1: "an
 * OctoMap [Hornung et al. 2013] keeps the history of the observations"): each cloud is ray-cast
 * from the sensor origin, hits raise the occupancy of their voxel, the voxels the rays cross are
 * cleared - so an obstacle that moves away disappears once the space it left is seen again.
 *
 * By default only occupied voxels are cleared by the rays crossing them (FreeSpace::ClearOccupied),
 * found projectively from a per-block index of the occupied voxel keys (no per-ray traversal of
 * the octree); FreeSpace::Full stores all observed free space like octomap's insertPointCloud.
 *
 * Space is also divided into cubic blocks (block_size_m): each insertion reports the blocks whose
 * set of occupied voxels changed, which the ConvexHullMap rebuilds (and nothing else).
 *
 * Header depends on Eigen and std only (octomap::OcTree behind a pimpl). Memory is that of the
 * octree: bounded by the explored volume, not by the number of clouds inserted.
 *
 * Thread safety: none; one thread (the mapping thread) owns an ObservationHistory. Readers of
 * the map use ConvexHullMap's snapshots.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace aquanav {

/// Parameters of the observation history (octomap). Defaults: AUV camera at 5 Hz.
struct ObservationHistoryConfig {
  /// Voxel edge length [m].
  double resolution_m = 0.1;
  /// Hits farther than this from the sensor are not inserted; their rays clear free space up to
  /// this range only [m].
  double max_range_m = 6.0;
  /// Edge length of the cubic blocks of change detection; a multiple of resolution_m [m]
  /// (the ConvexHullMap's block; see ConvexHullMapConfig::block_size_m).
  double block_size_m = 1.0;
  /// Occupancy probability of a hit / a miss (octomap's sensor model) [-].
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  /// Clamping of the occupancy probability: keeps the map able to change (moved obstacles)
  /// and lets octomap prune saturated regions [-].
  double clamping_min = 0.12;
  double clamping_max = 0.97;
  /// Occupancy probability above which a voxel is occupied [-].
  double occupancy_threshold = 0.5;
  /// How rays update the voxels they cross (hit voxels are always updated as occupied):
  ///  - ClearOccupied (default): only voxels currently occupied are updated as free - what the
  ///    hull map needs (moved obstacles disappear) at a fraction of the cost, since most crossed
  ///    voxels are open water; unobserved and observed-free space both read as not occupied
  ///    (occupancy() gives -1 for both). Found projectively (voxblox / KinectFusion style,
  ///    inverted ray casting): the occupied voxels within reach of the cloud (per-block index of
  ///    the occupied keys) are projected into an angular grid of the cloud's rays, built from the
  ///    cloud itself (bins without a ray clear nothing, so unorganised feature clouds work), and
  ///    each is tested exactly against the rays of the bins its angular footprint covers (slab
  ///    test); a voxel is cleared when a ray crosses it and leaves it at least
  ///    clear_margin_voxels voxels before its return. Cost: the occupied voxels in reach, not
  ///    the ray length (no octree traversal per ray step).
  ///  - Full: octomap's insertPointCloud semantics, every crossed voxel is updated as free
  ///    (known free space is stored; ~10x slower for a dense 7,500-ray cloud at 0.1 m).
  ///  - ClearOccupiedRayCast: ClearOccupied by ray casting (octomap's computeRayKeys, each step
  ///    looked up in the occupied-key index; the crossed voxel holding the return is kept, no
  ///    margin). The former implementation, kept for comparison (aquanav_map_bench).
  enum class FreeSpace { ClearOccupied, Full, ClearOccupiedRayCast };
  FreeSpace free_space = FreeSpace::ClearOccupied;
  /// ClearOccupied: a ray clears an occupied voxel only if it leaves the voxel at least this
  /// many voxel edges (times resolution_m) before its return (0 = any voxel the ray leaves
  /// before its return: exactly ClearOccupiedRayCast). 1 keeps range noise of a few cm from
  /// eroding the surface it hit, but leaves a trail behind a moving obstacle (the diver's
  /// trailing voxels are seen through only within a voxel of its body), hence 0 (checked with
  /// `scripts/sim scenes/dynamic/pool_diver.yaml --mode online --rate 1`) [-].
  double clear_margin_voxels = 0.0;
};

/// Integer index of a cubic block: the block covers [i, i+1) * block_size_m on each axis.
struct BlockIndex {
  int x = 0, y = 0, z = 0;
  bool operator==(const BlockIndex& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator!=(const BlockIndex& o) const { return !(*this == o); }
  bool operator<(const BlockIndex& o) const {
    return x != o.x ? x < o.x : (y != o.y ? y < o.y : z < o.z);
  }
};

struct BlockIndexHash {
  std::size_t operator()(const BlockIndex& b) const {
    return (static_cast<std::size_t>(static_cast<std::uint32_t>(b.x)) * 73856093u) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(b.y)) * 19349663u) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(b.z)) * 83492791u);
  }
};

/// What one insertion did.
struct InsertStats {
  std::size_t points_in = 0;          ///< hits given [-]
  std::size_t points_inserted = 0;    ///< hits ray-cast into the map [-]
  std::size_t points_nonfinite = 0;   ///< hits dropped because a coordinate is NaN / inf [-]
  std::size_t points_beyond_range = 0;  ///< hits beyond max_range_m: free ray only [-]
  std::size_t free_rays = 0;          ///< no-return rays cast as free space [-]
  /// Blocks whose set of occupied voxels changed in this insertion, sorted.
  std::vector<BlockIndex> changed_blocks;
  double time_ms = 0.0;               ///< wall time of the insertion [ms]
};

/// Octomap of the observations, with per-block change detection.
class ObservationHistory {
 public:
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit ObservationHistory(const ObservationHistoryConfig& config = ObservationHistoryConfig());
  ~ObservationHistory();
  ObservationHistory(const ObservationHistory&) = delete;
  ObservationHistory& operator=(const ObservationHistory&) = delete;

  /**
   * @brief Inserts one cloud seen from sensor_origin_map (octomap's insertPointCloud semantics:
   * a voxel hit by any point of the cloud is updated as occupied, every other voxel crossed by
   * a ray as free, once per cloud).
   * @param points_map hits, map frame [m]; non-finite ones are dropped and counted.
   * @param sensor_origin_map ray origin [m]; if non-finite nothing is inserted (all points
   *        counted as non-finite).
   * @param no_return_map optional endpoints of rays that returned nothing (e.g. the camera's
   *        no-return rays at its maximum range) [m]: free space only.
   */
  InsertStats insert(const std::vector<Eigen::Vector3d>& points_map,
                     const Eigen::Vector3d& sensor_origin_map,
                     const std::vector<Eigen::Vector3d>& no_return_map = {});

  /// Same, with points and no-return rays in the sensor frame and the sensor pose T_map_sensor.
  InsertStats insert(const std::vector<Eigen::Vector3d>& points_sensor,
                     const Eigen::Isometry3d& T_map_sensor,
                     const std::vector<Eigen::Vector3d>& no_return_sensor = {});

  /// Centres of the occupied voxels inside a block (pruned nodes expanded to resolution) [m].
  std::vector<Eigen::Vector3d> occupiedVoxelsInBlock(const BlockIndex& block) const;
  /// Blocks holding at least one occupied voxel, sorted.
  std::vector<BlockIndex> occupiedBlocks() const;

  /// Block containing a map point.
  BlockIndex blockOf(const Eigen::Vector3d& p_map) const;
  /// Extent of a block, map frame [m].
  Eigen::AlignedBox3d blockBox(const BlockIndex& block) const;

  /// Occupancy of the voxel holding p: 1 occupied, 0 free, -1 unknown.
  int occupancy(const Eigen::Vector3d& p_map) const;
  /// Octree nodes (inner and leaves) [-].
  std::size_t numNodes() const;
  /// Occupied leaves at resolution (pruned nodes counted by the voxels they cover) [-].
  std::size_t numOccupiedVoxels() const;
  /// Octree memory as octomap reports it (octomap counts the leaves: a traversal) [byte].
  std::size_t memoryBytes() const;
  /// Keys in the occupied-voxel index (kept in step with the tree: equals numOccupiedVoxels(),
  /// in O(1) instead of a traversal of the octree) [-].
  std::size_t numIndexedVoxels() const;
  /// Clouds inserted so far [-].
  std::uint64_t numInsertions() const;

  const ObservationHistoryConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aquanav
