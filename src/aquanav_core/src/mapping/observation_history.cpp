/**
 * @file observation_history.cpp
 * @brief ObservationHistory over octomap::OcTree (Hornung et al. 2013, "OctoMap: an efficient
 * probabilistic 3D mapping framework based on octrees", Auton. Robots 34(3)): ray casting
 * with octomap's computeRayKeys (Full, ClearOccupiedRayCast) or the projective test of the
 * occupied voxels against the cloud's rays (ClearOccupied; the projective association of
 * KinectFusion, Newcombe et al. 2011, and voxblox, Oleynikova et al. 2017, applied to the occupied
 * voxels only), log-odds updates with clamping (octomap's updateNode), change detection per leaf
 * key folded into blocks.
 */
#include "aquanav_core/mapping/observation_history.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace aquanav {

struct ObservationHistory::Impl {
  ObservationHistoryConfig config;
  octomap::OcTree tree;
  std::uint64_t insertions = 0;
  /// Keys (resolution level) of the occupied voxels: the index that makes ClearOccupied cheap.
  /// Kept in step with the tree through octomap's change detection.
  octomap::KeySet occupied_keys;
  /// The same keys grouped by block: ClearOccupied's projective test visits only the blocks
  /// within reach of a cloud. An emptied block is erased, so the index holds occupied voxels only.
  std::unordered_map<BlockIndex, octomap::KeySet, BlockIndexHash> occupied_by_block;

  explicit Impl(const ObservationHistoryConfig& c) : config(c), tree(c.resolution_m) {
    tree.setProbHit(c.prob_hit);
    tree.setProbMiss(c.prob_miss);
    tree.setClampingThresMin(c.clamping_min);
    tree.setClampingThresMax(c.clamping_max);
    tree.setOccupancyThres(c.occupancy_threshold);
    tree.enableChangeDetection(true);
  }

  void indexOccupied(const octomap::OcTreeKey& k, const BlockIndex& b, bool occupied) {
    if (occupied) {
      occupied_keys.insert(k);
      occupied_by_block[b].insert(k);
      return;
    }
    occupied_keys.erase(k);
    auto it = occupied_by_block.find(b);
    if (it == occupied_by_block.end()) return;
    it->second.erase(k);
    if (it->second.empty()) occupied_by_block.erase(it);
  }

  /// ClearOccupied, projectively: adds to free_cells the occupied voxels (not hit by this cloud)
  /// that one of the rays crosses and leaves clear_margin_voxels before its end.
  void projectiveClear(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3d>& ends,
                       const octomap::KeySet& hit_cells, octomap::KeySet& free_cells) const;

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

namespace {

/// Angular index of a cloud's rays (equirectangular azimuth / elevation about the cloud's mean
/// direction, square bins of about the rays' mean angular spacing), rays stored per bin (CSR).
class RayGrid {
 public:
  struct Ray {
    Eigen::Vector3d inv_dir;  ///< 1 / unit direction, per axis (map frame)
    double length = 0.0;      ///< distance to the return (or to the end of the free ray) [m]
  };

  RayGrid(const std::vector<Eigen::Vector3d>& rel_ends) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> dirs;
    dirs.reserve(rel_ends.size());
    rays_.reserve(rel_ends.size());
    for (const Eigen::Vector3d& e : rel_ends) {
      const double len = e.norm();
      if (!(len > 1e-9)) continue;
      dirs.push_back(e / len);
      sum += dirs.back();
      rays_.push_back(Ray{dirs.back().cwiseInverse(), len});
      max_length_ = std::max(max_length_, len);
    }
    if (rays_.empty()) return;
    // Frame F: z along the mean direction (any orthonormal completion).
    Eigen::Vector3d fwd = sum.norm() > 1e-6 ? Eigen::Vector3d(sum.normalized()) : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d helper = std::abs(fwd.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d right = helper.cross(fwd).normalized();
    R_F_map_.row(0) = right.transpose();
    R_F_map_.row(1) = fwd.cross(right).transpose();
    R_F_map_.row(2) = fwd.transpose();
    std::vector<Eigen::Vector2d> ae(dirs.size());
    az_min_ = el_min_ = std::numeric_limits<double>::infinity();
    double az_max = -az_min_, el_max = -el_min_;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      ae[i] = azEl(R_F_map_ * dirs[i]);
      az_min_ = std::min(az_min_, ae[i].x());
      az_max = std::max(az_max, ae[i].x());
      el_min_ = std::min(el_min_, ae[i].y());
      el_max = std::max(el_max, ae[i].y());
    }
    // Bin edge: the mean angular spacing of the rays over the solid angle they span, so about one
    // ray per bin for an organised cloud; between 0.1 and 10 deg.
    const double area = std::max(az_max - az_min_, 1e-3) * std::max(el_max - el_min_, 1e-3);
    bin_ = std::clamp(std::sqrt(area / static_cast<double>(dirs.size())), 0.1 * kDeg, 10.0 * kDeg);
    n_az_ = static_cast<int>((az_max - az_min_) / bin_) + 1;
    n_el_ = static_cast<int>((el_max - el_min_) / bin_) + 1;
    first_.assign(static_cast<std::size_t>(n_az_) * n_el_ + 1, 0);
    std::vector<int> bin_of(dirs.size());
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      bin_of[i] = binIndex(azBin(ae[i].x()), elBin(ae[i].y()));
      ++first_[bin_of[i] + 1];
    }
    for (std::size_t b = 1; b < first_.size(); ++b) first_[b] += first_[b - 1];
    std::vector<int> fill(first_.begin(), first_.end() - 1);
    order_.resize(dirs.size());
    for (std::size_t i = 0; i < dirs.size(); ++i) order_[fill[bin_of[i]]++] = static_cast<int>(i);
  }

  bool empty() const { return rays_.empty(); }
  double maxLength() const { return max_length_; }

  /// Bins [a0, a1] x [e0, e1] covering the directions of the ball of radius r at c (relative to
  /// the ray origin); false if no ray can reach the ball (outside the grid or beyond the rays).
  bool footprint(const Eigen::Vector3d& c, double r, double margin, int& a0, int& a1, int& e0,
                 int& e1) const {
    const double d = c.norm();
    if (d - r + margin > max_length_) return false;
    a0 = 0, a1 = n_az_ - 1, e0 = 0, e1 = n_el_ - 1;
    if (d <= r) return true;  // the origin is inside the ball: every direction
    const Eigen::Vector2d ae = azEl(R_F_map_ * (c / d));
    const double ang = std::asin(r / d);  // angular radius of the ball
    const double el_lo = ae.y() - ang, el_hi = ae.y() + ang;
    if (el_hi < el_min_ || el_lo > el_min_ + n_el_ * bin_) return false;
    e0 = std::max(0, elBin(el_lo));
    e1 = std::min(n_el_ - 1, elBin(el_hi));
    const double cos_el = std::cos(std::min(0.5 * kPi, std::max(std::abs(el_lo), std::abs(el_hi))));
    const double half_az = cos_el > 1e-3 ? ang / cos_el : kPi;
    if (half_az < 0.5 * kPi && ae.x() - half_az > -kPi && ae.x() + half_az < kPi) {  // no wrap
      const double az_lo = ae.x() - half_az, az_hi = ae.x() + half_az;
      if (az_hi < az_min_ || az_lo > az_min_ + n_az_ * bin_) return false;
      a0 = std::max(0, azBin(az_lo));
      a1 = std::min(n_az_ - 1, azBin(az_hi));
    }
    return true;
  }

  /// Whether some ray crosses the axis-aligned cube of half edge h centred at c (relative to the
  /// ray origin) and leaves it at least margin before its end.
  bool clears(const Eigen::Vector3d& c, double h, double margin) const {
    int a0, a1, e0, e1;
    if (!footprint(c, std::sqrt(3.0) * h, margin, a0, a1, e0, e1)) return false;
    const Eigen::Vector3d lo = c.array() - h, hi = c.array() + h;
    for (int e = e0; e <= e1; ++e) {
      for (int a = a0; a <= a1; ++a) {
        const int b = binIndex(a, e);
        for (int k = first_[b]; k < first_[b + 1]; ++k) {
          const Ray& ray = rays_[order_[k]];
          // Slab test (Kay & Kajiya 1986) of the ray from the origin against the voxel.
          const Eigen::Array3d t_lo = lo.array() * ray.inv_dir.array();
          const Eigen::Array3d t_hi = hi.array() * ray.inv_dir.array();
          const double t_in = t_lo.min(t_hi).maxCoeff();
          const double t_out = t_lo.max(t_hi).minCoeff();
          if (t_in < t_out && t_out > 0.0 && t_out + margin <= ray.length) return true;
        }
      }
    }
    return false;
  }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  static constexpr double kDeg = kPi / 180.0;

  /// Azimuth about F's y axis from its z axis, elevation towards its y axis [rad].
  static Eigen::Vector2d azEl(const Eigen::Vector3d& u_F) {
    return Eigen::Vector2d(std::atan2(u_F.x(), u_F.z()),
                           std::atan2(u_F.y(), std::hypot(u_F.x(), u_F.z())));
  }
  int azBin(double az) const {
    return std::clamp(static_cast<int>(std::floor((az - az_min_) / bin_)), -1, n_az_);
  }
  int elBin(double el) const {
    return std::clamp(static_cast<int>(std::floor((el - el_min_) / bin_)), -1, n_el_);
  }
  int binIndex(int a, int e) const { return e * n_az_ + a; }

  std::vector<Ray> rays_;
  double max_length_ = 0.0;
  Eigen::Matrix3d R_F_map_ = Eigen::Matrix3d::Identity();
  double az_min_ = 0.0, el_min_ = 0.0, bin_ = 1.0;
  int n_az_ = 1, n_el_ = 1;
  std::vector<int> first_;  ///< per bin: first index into order_ (CSR), size bins + 1
  std::vector<int> order_;  ///< ray indices sorted by bin
};

}  // namespace

void ObservationHistory::Impl::projectiveClear(const Eigen::Vector3d& origin,
                                               const std::vector<Eigen::Vector3d>& ends,
                                               const octomap::KeySet& hit_cells,
                                               octomap::KeySet& free_cells) const {
  std::vector<Eigen::Vector3d> rel;
  rel.reserve(ends.size());
  for (const Eigen::Vector3d& e : ends) rel.push_back(e - origin);
  const RayGrid grid(rel);
  if (grid.empty()) return;
  const double res = tree.getResolution();
  const double h = 0.5 * res;
  const double margin = config.clear_margin_voxels * res;
  const double block_radius = 0.5 * std::sqrt(3.0) * config.block_size_m;
  int a0, a1, e0, e1;
  for (const auto& kv : occupied_by_block) {
    // Blocks out of reach or out of the cloud's field of view: no voxel of theirs can clear.
    if (!grid.footprint(blockBox(kv.first).center() - origin, block_radius, margin, a0, a1, e0, e1)) continue;
    for (const octomap::OcTreeKey& k : kv.second) {
      if (hit_cells.count(k) != 0) continue;  // octomap: occupied wins within one cloud
      const Eigen::Vector3d c(tree.keyToCoord(k[0]), tree.keyToCoord(k[1]), tree.keyToCoord(k[2]));
      if (grid.clears(c - origin, h, margin)) free_cells.insert(k);
    }
  }
}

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
  require(std::isfinite(c.clear_margin_voxels) && c.clear_margin_voxels >= 0.0 &&
              c.clear_margin_voxels <= 100.0,
          "clear_margin_voxels", "must be in [0, 100]");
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
  using FreeSpace = ObservationHistoryConfig::FreeSpace;
  const FreeSpace mode = im.config.free_space;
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
  if (mode == FreeSpace::ClearOccupied) {
    // Occupied voxels in reach, tested against the rays (see the config); nothing per ray step.
    std::vector<Eigen::Vector3d> ends;
    ends.reserve(ray_ends.size());
    for (const octomap::point3d& e : ray_ends) ends.emplace_back(e.x(), e.y(), e.z());
    im.projectiveClear(Eigen::Vector3d(origin.x(), origin.y(), origin.z()), ends, occupied_cells,
                       free_cells);
  } else {
    // Crossed voxels (octomap: occupied wins over free within one cloud). ClearOccupiedRayCast
    // keeps only those in the occupied index: open water costs a hash look-up per ray step.
    const bool full = mode == FreeSpace::Full;
    octomap::KeyRay ray;
    for (const octomap::point3d& end : ray_ends) {
      if (!tree.computeRayKeys(origin, end, ray)) continue;
      for (const octomap::OcTreeKey& k : ray) {
        if (!full && im.occupied_keys.find(k) == im.occupied_keys.end()) continue;
        if (occupied_cells.find(k) == occupied_cells.end()) free_cells.insert(k);
      }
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
    const BlockIndex block = im.blockOf(Eigen::Vector3d(tree.keyToCoord(it->first[0]),
                                                        tree.keyToCoord(it->first[1]),
                                                        tree.keyToCoord(it->first[2])));
    im.indexOccupied(it->first, block, occupied_now);
    changed.insert(block);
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
  // From the per-block index (exact at resolution: every occupied voxel was set by updateNode at
  // its own key and indexed through the change detection; pruning keeps the keys occupied).
  const Impl& im = *impl_;
  std::vector<Eigen::Vector3d> out;
  const auto it = im.occupied_by_block.find(block);
  if (it == im.occupied_by_block.end()) return out;
  out.reserve(it->second.size());
  for (const octomap::OcTreeKey& k : it->second) {
    out.emplace_back(im.tree.keyToCoord(k[0]), im.tree.keyToCoord(k[1]), im.tree.keyToCoord(k[2]));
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
std::size_t ObservationHistory::numIndexedVoxels() const { return impl_->occupied_keys.size(); }
std::uint64_t ObservationHistory::numInsertions() const { return impl_->insertions; }
const ObservationHistoryConfig& ObservationHistory::config() const { return impl_->config; }

}  // namespace aquanav
