/**
 * @file observation_history.cpp
 * @brief ObservationHistory over octomap::OcTree (Hornung et al. 2013, "OctoMap: an efficient
 * probabilistic 3D mapping framework based on octrees", Auton. Robots 34(3)): ray casting
 * with octomap's computeUpdate, log-odds updates with clamping, change detection per leaf key
 * folded into blocks.
 */
#include "aquanav_core/mapping/observation_history.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace aquanav {

struct ObservationHistory::Impl {
  ObservationHistoryConfig config;
  octomap::OcTree tree;
  std::uint64_t insertions = 0;
  /// Keys (resolution level) of the occupied voxels: the index that makes ClearOccupied cheap.
  /// Kept in step with the tree through octomap's change detection.
  octomap::KeySet occupied_keys;

  explicit Impl(const ObservationHistoryConfig& c) : config(c), tree(c.resolution_m) {
    tree.setProbHit(c.prob_hit);
    tree.setProbMiss(c.prob_miss);
    tree.setClampingThresMin(c.clamping_min);
    tree.setClampingThresMax(c.clamping_max);
    tree.setOccupancyThres(c.occupancy_threshold);
    tree.enableChangeDetection(true);
  }

  BlockIndex blockOf(const Eigen::Vector3d& p) const {
    const double b = config.block_size_m;
    return BlockIndex{static_cast<int>(std::floor(p.x() / b)), static_cast<int>(std::floor(p.y() / b)),
                      static_cast<int>(std::floor(p.z() / b))};
  }

  Eigen::AlignedBox3d blockBox(const BlockIndex& k) const {
    const double b = config.block_size_m;
    const Eigen::Vector3d lo(k.x * b, k.y * b, k.z * b);
    return Eigen::AlignedBox3d(lo, lo + Eigen::Vector3d::Constant(b));
  }

  /// Calls f(centre) for every resolution-level voxel centre of a leaf (pruned leaves expanded).
  template <class F>
  void forEachVoxelOfLeaf(const octomap::point3d& centre, double size, F&& f) const {
    const double res = tree.getResolution();
    const int n = std::max(1, static_cast<int>(std::lround(size / res)));
    const Eigen::Vector3d lo(centre.x() - 0.5 * size, centre.y() - 0.5 * size, centre.z() - 0.5 * size);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          f(Eigen::Vector3d(lo.x() + (i + 0.5) * res, lo.y() + (j + 0.5) * res, lo.z() + (k + 0.5) * res));
        }
      }
    }
  }
};

namespace {
octomap::point3d toOcto(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}
}  // namespace

ObservationHistory::ObservationHistory(const ObservationHistoryConfig& c) {
  auto require = [](bool ok, const char* field, const std::string& rule) {
    if (!ok) throw std::invalid_argument(std::string("ObservationHistoryConfig.") + field + ": " + rule);
  };
  require(std::isfinite(c.resolution_m) && c.resolution_m >= 0.01 && c.resolution_m <= 5.0,
          "resolution_m", "must be in [0.01, 5]");
  require(std::isfinite(c.max_range_m) && c.max_range_m > 0.0, "max_range_m", "must be > 0");
  const double ratio = c.block_size_m / c.resolution_m;
  require(std::isfinite(c.block_size_m) && c.block_size_m >= c.resolution_m &&
              std::abs(ratio - std::round(ratio)) < 1e-6,
          "block_size_m", "must be a positive multiple of resolution_m");
  require(c.prob_hit > 0.5 && c.prob_hit < 1.0, "prob_hit", "must be in (0.5, 1)");
  require(c.prob_miss > 0.0 && c.prob_miss < 0.5, "prob_miss", "must be in (0, 0.5)");
  require(c.clamping_min > 0.0 && c.clamping_min < c.occupancy_threshold, "clamping_min",
          "must be in (0, occupancy_threshold)");
  require(c.clamping_max > c.occupancy_threshold && c.clamping_max < 1.0, "clamping_max",
          "must be in (occupancy_threshold, 1)");
  require(c.occupancy_threshold > 0.0 && c.occupancy_threshold < 1.0, "occupancy_threshold",
          "must be in (0, 1)");
  impl_ = std::make_unique<Impl>(c);
}

ObservationHistory::~ObservationHistory() = default;

InsertStats ObservationHistory::insert(const std::vector<Eigen::Vector3d>& points_map,
                                       const Eigen::Vector3d& origin_map,
                                       const std::vector<Eigen::Vector3d>& no_return_map) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& im = *impl_;
  octomap::OcTree& tree = im.tree;
  InsertStats stats;
  stats.points_in = points_map.size();
  if (!origin_map.allFinite()) {
    stats.points_nonfinite = points_map.size();
    return stats;
  }
  const double max_range = im.config.max_range_m;
  octomap::Pointcloud cloud;
  cloud.reserve(points_map.size());
  for (const Eigen::Vector3d& p : points_map) {
    if (!p.allFinite()) {
      ++stats.points_nonfinite;
      continue;
    }
    if ((p - origin_map).norm() > max_range) ++stats.points_beyond_range;
    else ++stats.points_inserted;
    cloud.push_back(toOcto(p));
  }

  const octomap::point3d origin = toOcto(origin_map);
  octomap::KeySet free_cells, occupied_cells;
  const bool full = im.config.free_space == ObservationHistoryConfig::FreeSpace::Full;
  // Ray ends: hits (truncated at max range) and no-return rays (free space only).
  std::vector<octomap::point3d> ray_ends;
  ray_ends.reserve(cloud.size() + no_return_map.size());
  for (const octomap::point3d& p : cloud) {
    const octomap::point3d d = p - origin;
    const double len = d.norm();
    if (len <= max_range) {
      octomap::OcTreeKey k;
      if (tree.coordToKeyChecked(p, k)) occupied_cells.insert(k);
      ray_ends.push_back(p);
    } else {
      ray_ends.push_back(origin + d * static_cast<float>(max_range / len));
    }
  }
  for (const Eigen::Vector3d& q : no_return_map) {
    if (!q.allFinite()) continue;
    Eigen::Vector3d d = q - origin_map;
    const double len = d.norm();
    if (!(len > 0.0)) continue;
    if (len > max_range) d *= max_range / len;
    ray_ends.push_back(toOcto(origin_map + d));
    ++stats.free_rays;
  }
  // Crossed voxels (octomap: occupied wins over free within one cloud). ClearOccupied keeps only
  // those in the occupied index, so open water costs a hash look-up per ray step, no update.
  octomap::KeyRay ray;
  for (const octomap::point3d& end : ray_ends) {
    if (!tree.computeRayKeys(origin, end, ray)) continue;
    for (const octomap::OcTreeKey& k : ray) {
      if (!full && im.occupied_keys.find(k) == im.occupied_keys.end()) continue;
      if (occupied_cells.find(k) == occupied_cells.end()) free_cells.insert(k);
    }
  }

  tree.resetChangeDetection();
  for (const octomap::OcTreeKey& k : free_cells) tree.updateNode(k, false);
  for (const octomap::OcTreeKey& k : occupied_cells) tree.updateNode(k, true);

  // Keys whose occupancy flipped, or new keys that are occupied: the occupied set changed there.
  std::set<BlockIndex> changed;
  for (auto it = tree.changedKeysBegin(); it != tree.changedKeysEnd(); ++it) {
    const octomap::OcTreeNode* node = tree.search(it->first);
    const bool occupied_now = node != nullptr && tree.isNodeOccupied(node);
    if (it->second && !occupied_now) continue;  // new free voxel: no change of the occupied set
    if (occupied_now) im.occupied_keys.insert(it->first);
    else im.occupied_keys.erase(it->first);
    const octomap::point3d c = tree.keyToCoord(it->first);
    changed.insert(im.blockOf(Eigen::Vector3d(c.x(), c.y(), c.z())));
  }
  tree.resetChangeDetection();
  stats.changed_blocks.assign(changed.begin(), changed.end());
  ++im.insertions;
  stats.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

InsertStats ObservationHistory::insert(const std::vector<Eigen::Vector3d>& points_sensor,
                                       const Eigen::Isometry3d& T_map_sensor,
                                       const std::vector<Eigen::Vector3d>& no_return_sensor) {
  if (!T_map_sensor.matrix().allFinite()) {
    InsertStats stats;
    stats.points_in = points_sensor.size();
    stats.points_nonfinite = points_sensor.size();
    return stats;
  }
  std::vector<Eigen::Vector3d> points_map, no_return_map;
  points_map.reserve(points_sensor.size());
  no_return_map.reserve(no_return_sensor.size());
  for (const auto& p : points_sensor) points_map.push_back(T_map_sensor * p);
  for (const auto& p : no_return_sensor) no_return_map.push_back(T_map_sensor * p);
  return insert(points_map, Eigen::Vector3d(T_map_sensor.translation()), no_return_map);
}

std::vector<Eigen::Vector3d> ObservationHistory::occupiedVoxelsInBlock(const BlockIndex& block) const {
  const Impl& im = *impl_;
  const octomap::OcTree& tree = im.tree;
  const Eigen::AlignedBox3d box = im.blockBox(block);
  const double h = 0.5 * tree.getResolution();
  std::vector<Eigen::Vector3d> out;
  if (tree.getRoot() == nullptr) return out;
  const octomap::point3d lo = toOcto(box.min() + Eigen::Vector3d::Constant(h));
  const octomap::point3d hi = toOcto(box.max() - Eigen::Vector3d::Constant(h));
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    im.forEachVoxelOfLeaf(it.getCoordinate(), it.getSize(), [&](const Eigen::Vector3d& c) {
      if ((c.array() > box.min().array()).all() && (c.array() < box.max().array()).all()) {
        out.push_back(c);
      }
    });
  }
  return out;
}

std::vector<BlockIndex> ObservationHistory::occupiedBlocks() const {
  const Impl& im = *impl_;
  std::set<BlockIndex> blocks;
  if (im.tree.getRoot() == nullptr) return {};
  for (auto it = im.tree.begin_leafs(), end = im.tree.end_leafs(); it != end; ++it) {
    if (!im.tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    if (size <= im.tree.getResolution() * 1.5) {
      const octomap::point3d c = it.getCoordinate();
      blocks.insert(im.blockOf(Eigen::Vector3d(c.x(), c.y(), c.z())));
    } else {
      im.forEachVoxelOfLeaf(it.getCoordinate(), size,
                            [&](const Eigen::Vector3d& c) { blocks.insert(im.blockOf(c)); });
    }
  }
  return std::vector<BlockIndex>(blocks.begin(), blocks.end());
}

BlockIndex ObservationHistory::blockOf(const Eigen::Vector3d& p_map) const { return impl_->blockOf(p_map); }
Eigen::AlignedBox3d ObservationHistory::blockBox(const BlockIndex& block) const {
  return impl_->blockBox(block);
}

int ObservationHistory::occupancy(const Eigen::Vector3d& p_map) const {
  if (!p_map.allFinite()) return -1;
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(toOcto(p_map), key)) return -1;
  const octomap::OcTreeNode* node = impl_->tree.search(key);
  if (node == nullptr) return -1;
  return impl_->tree.isNodeOccupied(node) ? 1 : 0;
}

std::size_t ObservationHistory::numNodes() const { return impl_->tree.size(); }

std::size_t ObservationHistory::numOccupiedVoxels() const {
  const octomap::OcTree& tree = impl_->tree;
  if (tree.getRoot() == nullptr) return 0;
  std::size_t n = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const std::size_t k = static_cast<std::size_t>(std::lround(it.getSize() / tree.getResolution()));
    n += k * k * k;
  }
  return n;
}

std::size_t ObservationHistory::memoryBytes() const { return impl_->tree.memoryUsage(); }
std::uint64_t ObservationHistory::numInsertions() const { return impl_->insertions; }
const ObservationHistoryConfig& ObservationHistory::config() const { return impl_->config; }

}  // namespace aquanav
