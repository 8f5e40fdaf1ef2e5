/**
 * @file convex_hull_map.h
 * @brief Incremental map of convex polytopes built from the observation history (paper section
 * III-B1: "the point cloud ... is converted to a mesh by greedy projection triangulation [54]
 * and the mesh to convex hulls", the obstacles the trajectory optimiser avoids).
 *
 * Space is divided into cubic blocks (the ObservationHistory's); only blocks whose occupied
 * voxels changed are rebuilt. Per block (after the height-field fast path of
 * ConvexHullMapConfig::whole_hull_tolerance_m, which keeps a seabed block's sheets as one hull
 * each and skips steps 1-3):
 *  1. normals of the occupied voxel centres (pcl::NormalEstimation, k nearest neighbours);
 *  2. surface reconstruction by greedy projection triangulation (pcl::GreedyProjectionTriangulation,
 *     Marton, Rusu & Beetz 2009, "On fast surface reconstruction methods for large and noisy
 *     point clouds", ICRA - the paper's [54]);
 *  3. convex decomposition: each connected component of the block's triangle mesh (vertices not
 *     triangulated join their voxel neighbours' component) becomes the convex hull of its points
 *     (pcl::ConvexHull, qhull; 2D hull for planar patches). A component is split in two by the
 *     plane through its centroid normal to its principal axis while its hull is "much bigger
 *     than the surface it covers": while some point of the hull's boundary (sampled every
 *     concavity_tolerance_m on each facet) lies farther than concavity_tolerance_m from every
 *     point of the component. A hull hugging its surface (a wall, a bent sheet) is kept; a hull
 *     bridging free water (an L of two walls, a window in a wall, a bowl) is split until its
 *     pieces hug their surface. This is the hull-to-surface distance of approximate convex
 *     decomposition (Lien & Amato 2004, "Approximate convex decomposition of polyhedra"; its
 *     mesh form, Mamou & Ghorbel 2009, "A simple and efficient approach for 3D mesh approximate
 *     convex decomposition", ICIP), measured one-sidedly because only the observed side of a
 *     surface is known: the visible faces of a solid box are also split into shell pieces, which
 *     is safe (the observed surface stays covered) at the price of more polytopes.
 *  4. every hull is grown by inflation_factor * resolution_m (the Minkowski sum with a cube: half
 *     a voxel by default), so it covers the voxels' volume and hulls of neighbouring blocks touch;
 *     clusters of at most small_cluster_max_points points skip steps 1-3 and become their grown
 *     bounding box.
 *
 * Concurrency: the map owns its mutex. update() (one writer thread, e.g. the
 * mapping nodelet) computes new block polytopes without holding the lock, then publishes a new
 * immutable MapSnapshot by swapping a pointer; snapshot() may be called from any thread at any
 * time and returns the latest published snapshot, which never changes afterwards.
 *
 * Header depends on Eigen and std only (PCL in the .cpp).
 */
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/mapping/observation_history.h"

namespace aquanav {

/// Parameters of the convex-hull map. Defaults for 0.1 m voxels and 1 m blocks.
struct ConvexHullMapConfig {
  /// Spacing of the input points: the observation history's voxel size [m].
  double resolution_m = 0.1;
  /// Edge of the cubic blocks; must equal the observation history's block_size_m [m]. Rebuild
  /// cost grows with the points per block: 1 m halves the steady-state update time of 2 m
  /// blocks at 0.1 m voxels (aquanav_map_bench), at the price of ~50 % more polytopes.
  double block_size_m = 1.0;
  /// Each hull is grown by this times resolution_m in every axis direction (0.5: the voxels'
  /// own extent) [-].
  double inflation_factor = 0.5;
  /// Clusters with at most this many points become their grown bounding box (fast path) [-].
  int small_cluster_max_points = 8;
  /// Neighbours of the normal estimation (pcl::NormalEstimation::setKSearch) [-].
  int normal_k_neighbours = 10;
  /// Greedy projection: radius of the neighbourhood searched for triangles, times resolution_m
  /// (setSearchRadius) [-]. 2.5 connects a voxel to its 26-neighbours and skips one-voxel gaps.
  double gp3_search_radius_factor = 2.5;
  /// Greedy projection: maximum edge length relative to the nearest-neighbour distance
  /// (setMu) [-].
  double gp3_mu = 2.5;
  /// Greedy projection: neighbours considered per point (setMaximumNearestNeighbors) [-].
  int gp3_max_nearest_neighbours = 40;
  /// Greedy projection: maximum angle between the normals of connected points
  /// (setMaximumSurfaceAngle) [deg].
  double gp3_max_surface_angle_deg = 60.0;
  /// Greedy projection: smallest / largest triangle angle (setMinimumAngle/setMaximumAngle) [deg].
  double gp3_min_angle_deg = 10.0;
  double gp3_max_angle_deg = 120.0;
  /// A component is split while a point of its hull's boundary lies farther than this from
  /// the component's points (also the boundary sampling step) [m]. Gaps narrower than about
  /// twice this (less than the 0.45 m body width at the default) may stay bridged.
  double concavity_tolerance_m = 0.2;
  /// Maximum recursion depth of the splitting (at most 2^depth pieces per component) [-].
  int max_split_depth = 4;
  /// Height-field fast path (the seabed, paper section III-B1's pipeline unchanged elsewhere):
  /// before steps 1-3, each voxel-connected component of the block (26-neighbourhood) is tried
  /// as one hull. If every component is a near-horizontal sheet (normal within 30 deg of
  /// vertical, its points within this of a plane) whose hull lies within this of its points,
  /// those hulls are kept and the normals and the triangulation are skipped: they could only cut
  /// a sheet into pieces whose hulls lie inside its hull. Otherwise the full pipeline runs.
  /// The sheet and horizontal tests are there because without them walls and edges took the
  /// fast path too, and wall_roof's closed loop lost clearance at the wall's top edge
  /// (`scripts/campaign`); compare the map update with and without the fast path with
  /// `aquanav_map_bench --scene scenes/large/terrain_fault.yaml --only explore --param
  /// whole_hull_tolerance_m=0`. 0 = off [m].
  double whole_hull_tolerance_m = 0.2;
  /// update(): a block whose occupied voxels differ from those its polytopes were built from by
  /// fewer than this many voxels (symmetric difference) is not rebuilt yet - the flicker of
  /// single voxels seen at grazing angles would otherwise rebuild most blocks in view every
  /// frame. 1 = rebuild on every change [-]. New blocks and emptied blocks are always immediate.
  int rebuild_min_changed_voxels = 10;
  /// update(): a deferred block is rebuilt anyway after this many further update() calls
  /// (bounds the latency of small changes: 1 = 0.4 s at 5 Hz). A moving obstacle changes few
  /// voxels per cloud, so its hull lags by up to this latency times its speed; 1 keeps a
  /// diver's hull current (checked with `scripts/sim scenes/dynamic/pool_diver.yaml --mode
  /// online --rate 1`) [-].
  int rebuild_max_deferred_updates = 1;
  /// update(): a block changed by any number of voxels, all of whose new voxels lie inside the
  /// block's current polytopes grown by rebuild_covered_tolerance_factor (removals do not matter:
  /// the old polytopes still contain every voxel they were built from), is rebuilt only after
  /// this many further update() calls. Surface jitter, re-observed voxels and the one-voxel creep
  /// of a surface then no longer rebuild the block every frame; new voxels beyond the tolerance
  /// (newly seen surface, a mover's edge once it moved more than the tolerance) still do at once,
  /// so the map lags the occupied voxels by at most the tolerance in distance, and freed space
  /// stays blocked for at most this many updates (5 = 1 s at 5 Hz). 0 = off. Tuned with
  /// `aquanav_map_bench --only swim --covered-deferral N` (update time, blocks rebuilt) [-].
  int rebuild_covered_max_deferred_updates = 5;
  /// The coverage test's tolerance, times resolution_m. 0.6 takes as covered the voxels next to
  /// a hull's face (their centres lie half a voxel beyond the hull, which is grown by half a
  /// voxel), not the voxels one further: the map then lags the occupied voxels by at most about
  /// one voxel. Most rebuilds are that creep, so 0 rebuilds noticeably more blocks per cloud
  /// (`aquanav_map_bench --only swim`) [-].
  double rebuild_covered_tolerance_factor = 0.6;
  /// update(): blocks are reconstructed and decomposed on up to this many threads (the calling
  /// one and rebuild_threads - 1 helpers started per update); the result does not depend on it.
  /// 2 cuts the map update's wall time (aquanav_map_bench --threads), but in closed loop on 2
  /// cores it competes with the planner and made the diver avoidance worse (pool_diver online at
  /// rate 1), hence 1 until that is understood [-].
  int rebuild_threads = 1;
};

/// An immutable view of the map: every polytope, by block, with the map version.
struct MapSnapshot {
  /// Incremented by every update() that changed at least one block (0: empty initial map).
  std::uint64_t version = 0;
  /// All polytopes of all blocks, map frame [m] (names "hull(bx,by,bz)#k").
  std::vector<ConvexPolytope> polytopes;
  /// Per block: the index range [first, first + count) of its polytopes in `polytopes`.
  std::map<BlockIndex, std::pair<std::size_t, std::size_t>> block_ranges;
};

/// What one update did.
struct HullMapUpdateStats {
  std::size_t blocks_rebuilt = 0;   ///< blocks whose polytopes were recomputed [-]
  std::size_t blocks_deferred = 0;  ///< changed blocks left for a later update (small change) [-]
  /// of blocks_deferred: those deferred because every new voxel lay within
  /// rebuild_covered_tolerance_factor of their polytopes [-]
  std::size_t blocks_deferred_covered = 0;
  std::size_t blocks_removed = 0;   ///< rebuilt blocks that became empty [-]
  std::size_t points = 0;           ///< occupied voxel centres processed [-]
  std::size_t triangles = 0;        ///< triangles of the reconstructed surfaces [-]
  std::size_t polytopes_built = 0;  ///< polytopes of the rebuilt blocks [-]
  std::size_t polytopes_total = 0;  ///< polytopes in the published snapshot [-]
  std::size_t splits = 0;           ///< concavity splits performed [-]
  double reconstruction_ms = 0.0;   ///< normals + greedy projection [ms]
  double decomposition_ms = 0.0;    ///< components, hulls, splits [ms]
  double time_ms = 0.0;             ///< whole update incl. voxel extraction and publication [ms]
  /// CPU time of the helper threads (ConvexHullMapConfig::rebuild_threads > 1); the calling
  /// thread's own is not included [ms].
  double helper_cpu_ms = 0.0;
};

/// The writer-side state a ConvexHullMap holds (all of it is per block, so it is bounded by the
/// explored volume; snapshots handed out are the readers').
struct HullMapMemory {
  std::size_t blocks = 0;             ///< blocks with polytopes [-]
  std::size_t block_states = 0;       ///< blocks with rebuild state (built-from voxels, deferral) [-]
  std::size_t built_from_points = 0;  ///< voxel centres kept for the deferral test [-]
  std::size_t polytopes = 0;          ///< polytopes of all blocks [-]
  std::size_t polytope_vertices = 0;  ///< their vertices [-]
  std::size_t hull_planes = 0;        ///< facet planes kept for the coverage deferral test [-]
  std::size_t bytes = 0;              ///< heap estimate of the above (element sizes) [byte]
};

/// Incremental block-wise convex-hull map with snapshot publication.
class ConvexHullMap {
 public:
  /// @throws std::invalid_argument on a bad config, naming the field.
  explicit ConvexHullMap(const ConvexHullMapConfig& config = ConvexHullMapConfig());
  ~ConvexHullMap();
  ConvexHullMap(const ConvexHullMap&) = delete;
  ConvexHullMap& operator=(const ConvexHullMap&) = delete;

  /**
   * @brief Rebuilds the given blocks (and earlier deferred ones) from the history's occupied
   * voxels and publishes a new snapshot when anything changed; small changes of existing blocks
   * are deferred (rebuild_min_changed_voxels, rebuild_max_deferred_updates).
   * Typical use: update(history, history.insert(...).changed_blocks).
   * @throws std::invalid_argument if the history's resolution / block size differ from the config.
   */
  HullMapUpdateStats update(const ObservationHistory& history, const std::vector<BlockIndex>& blocks);

  /// Rebuilds every deferred block now (e.g. before a final plan, or in tests that need the map
  /// to match the history exactly) and publishes.
  HullMapUpdateStats flush(const ObservationHistory& history);

  /// Rebuilds blocks from explicit points (map frame [m]; each block gets the given points,
  /// which should lie inside it), never deferred. An empty point list removes the block.
  HullMapUpdateStats updateBlocks(const std::map<BlockIndex, std::vector<Eigen::Vector3d>>& block_points);

  /// The latest published snapshot (never null). Thread-safe; the snapshot never changes.
  std::shared_ptr<const MapSnapshot> snapshot() const;

  /// Blocks rebuilt over the map's lifetime [-].
  std::size_t totalBlocksRebuilt() const;
  /// Size of the writer-side per-block state. Thread-safe (takes the writer's lock).
  HullMapMemory memory() const;
  const ConvexHullMapConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/**
 * @brief Convex polytopes of a point set by the same per-block pipeline (voxelised at
 * config.resolution_m first). Used by the known map's `cloud` obstacle type.
 * Non-finite points are ignored. @throws std::invalid_argument on a bad config.
 */
std::vector<ConvexPolytope> polytopesFromPoints(const std::vector<Eigen::Vector3d>& points_map,
                                                const ConvexHullMapConfig& config);

}  // namespace aquanav
