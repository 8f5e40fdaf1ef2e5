#include "aquanav_core/mapping/free_space_map.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <unordered_map>

namespace aquanav {

namespace {

/// 8 x 8 x 8 voxels, one bit each (x fastest).
using Chunk = std::array<std::uint64_t, 8>;
constexpr int kChunkBits = 3;
constexpr unsigned kChunkMask = (1u << kChunkBits) - 1u;

std::uint64_t chunkIndex(const octomap::OcTreeKey& k) {
  return (static_cast<std::uint64_t>(k[0] >> kChunkBits) << 26) |
         (static_cast<std::uint64_t>(k[1] >> kChunkBits) << 13) |
         static_cast<std::uint64_t>(k[2] >> kChunkBits);
}
/// Bit of a voxel inside its chunk: word = z (8 words), bit = y * 8 + x.
unsigned word(const octomap::OcTreeKey& k) { return k[2] & kChunkMask; }
unsigned bit(const octomap::OcTreeKey& k) { return ((k[1] & kChunkMask) << kChunkBits) | (k[0] & kChunkMask); }

/// octomap's key of a coordinate (OcTreeBaseImpl::coordToKey), with its range check.
bool keyOf(double resolution_factor, const Eigen::Vector3d& p, octomap::OcTreeKey& key) {
  for (int i = 0; i < 3; ++i) {
    const double scaled = std::floor(resolution_factor * p[i]);
    if (!(scaled >= -32768.0 && scaled < 32768.0)) return false;
    key[static_cast<unsigned>(i)] = static_cast<octomap::key_type>(static_cast<int>(scaled) + 32768);
  }
  return true;
}

/// Sample offsets along one box axis from -h to +h at spacing <= step (both ends included).
std::vector<double> axisSamples(double half_m, double step_m) {
  const int n = std::max(1, static_cast<int>(std::ceil(2.0 * half_m / step_m)));
  std::vector<double> s(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) s[static_cast<std::size_t>(i)] = -half_m + 2.0 * half_m * i / n;
  return s;
}

}  // namespace

using ChunkTable = std::unordered_map<std::uint64_t, std::shared_ptr<Chunk>>;

bool test(const std::unordered_map<std::uint64_t, std::shared_ptr<const Chunk>>& table,
          const octomap::OcTreeKey& k) {
  const auto it = table.find(chunkIndex(k));
  return it != table.end() && ((*it->second)[word(k)] >> bit(k) & 1u);
}

struct FreeSpaceSnapshot::Grid {
  std::unordered_map<std::uint64_t, std::shared_ptr<const Chunk>> free, returns, shadow;
  bool isFree(const octomap::OcTreeKey& k) const { return test(free, k); }
  /// A seen surface (a return's voxel) or the water just behind one along the ray that saw it
  /// (its shadow, surface_band_m deep): the hull map keeps D_min from seen surfaces, so this
  /// water is not asked of the free space. Water beyond a surface's seen edge is in no ray's
  /// shadow and stays unknown.
  bool behindSurface(const octomap::OcTreeKey& k) const {
    return test(returns, k) || test(shadow, k);
  }
};

struct FreeSpaceMap::Impl {
  explicit Impl(double resolution_m) : tree(resolution_m) {}
  /// Used for octomap's ray casting and keys only; it stores nothing.
  octomap::OcTree tree;
  /// Free voxels, voxels holding the latest return (seen surfaces), and voxels in a return's
  /// shadow (behind it along its ray, surface_band_m deep).
  ChunkTable free, returns, shadow;
  /// The chunk a table was last written in (consecutive ray steps mostly share one): its index
  /// and pointer, null when the table has no such chunk. Reset by snapshot(), which shares them.
  struct Cache {
    std::uint64_t index = ~std::uint64_t{0};
    Chunk* chunk = nullptr;
  };
  Cache free_cache, returns_cache, shadow_cache;
  static Chunk* writable(ChunkTable& table, Cache& cache, std::uint64_t index, bool create) {
    if (index == cache.index && (cache.chunk || !create)) return cache.chunk;
    auto it = table.find(index);
    if (it == table.end()) {
      if (!create) {
        cache = {index, nullptr};
        return nullptr;
      }
      auto chunk = std::make_shared<Chunk>();
      chunk->fill(0);
      it = table.emplace(index, std::move(chunk)).first;
    } else if (it->second.use_count() > 1) {
      it->second = std::make_shared<Chunk>(*it->second);  // shared with a snapshot: copy first
    }
    cache = {index, it->second.get()};
    return cache.chunk;
  }
  void write(ChunkTable& table, Cache& cache, const octomap::OcTreeKey& k, bool value) {
    Chunk* chunk = writable(table, cache, chunkIndex(k), value);
    if (!chunk) return;
    const std::uint64_t mask = std::uint64_t{1} << bit(k);
    if (value) {
      (*chunk)[word(k)] |= mask;
    } else {
      (*chunk)[word(k)] &= ~mask;
    }
  }
  void setFree(const octomap::OcTreeKey& k) {
    write(free, free_cache, k, true);
    write(returns, returns_cache, k, false);
  }
  void setReturn(const octomap::OcTreeKey& k) {
    write(free, free_cache, k, false);
    write(returns, returns_cache, k, true);
  }
  void setShadow(const octomap::OcTreeKey& k) { write(shadow, shadow_cache, k, true); }
  void resetCaches() { free_cache = returns_cache = shadow_cache = Cache(); }
};

FreeSpaceSnapshot::FreeSpaceSnapshot(std::shared_ptr<const Grid> grid, double resolution_m,
                                     double surface_z_m, double floor_z_m)
    : grid_(std::move(grid)),
      resolution_m_(resolution_m),
      surface_z_m_(surface_z_m),
      floor_z_m_(floor_z_m) {}

FreeSpaceSnapshot::~FreeSpaceSnapshot() = default;

bool FreeSpaceSnapshot::isFree(const Eigen::Vector3d& p_map) const {
  if (!p_map.allFinite()) return false;
  if (p_map.z() > surface_z_m_ || p_map.z() < floor_z_m_) return true;
  octomap::OcTreeKey key;
  return keyOf(1.0 / resolution_m_, p_map, key) && grid_->isFree(key);
}

bool FreeSpaceSnapshot::boxFree(const Eigen::Isometry3d& T_map_box, const Eigen::Vector3d& size_m,
                                double margin_m, const Eigen::Vector3d& exempt_center_map,
                                double exempt_radius_m, Eigen::Vector3d* first_unknown_map) const {
  const Eigen::Vector3d half = 0.5 * size_m + Eigen::Vector3d::Constant(std::max(0.0, margin_m));
  // Half a voxel apart: no voxel the box overlaps by more than half its edge is skipped.
  const double step = 0.5 * resolution_m_;
  const auto xs = axisSamples(half.x(), step), ys = axisSamples(half.y(), step),
             zs = axisSamples(half.z(), step);
  const double exempt2 = exempt_radius_m > 0.0 ? exempt_radius_m * exempt_radius_m : -1.0;
  const double factor = 1.0 / resolution_m_;
  octomap::OcTreeKey last_key;
  bool have_last = false;
  for (double z : zs) {
    for (double y : ys) {
      for (double x : xs) {
        const Eigen::Vector3d p = T_map_box * Eigen::Vector3d(x, y, z);
        if (p.z() > surface_z_m_ || p.z() < floor_z_m_) continue;
        if ((p - exempt_center_map).squaredNorm() <= exempt2) continue;
        octomap::OcTreeKey key;
        if (!keyOf(factor, p, key)) {
          if (first_unknown_map) *first_unknown_map = p;
          return false;
        }
        if (have_last && key == last_key) continue;
        last_key = key;
        have_last = true;
        if (!grid_->isFree(key) && !grid_->behindSurface(key)) {
          if (first_unknown_map) *first_unknown_map = p;
          return false;
        }
      }
    }
  }
  return true;
}

std::string FreeSpaceSnapshot::toBinary() const {
  // Free chunks, then return chunks (index bit 63 set), then shadow chunks (bit 62 set).
  std::string out;
  out.reserve((grid_->free.size() + grid_->returns.size() + grid_->shadow.size()) * 72);
  auto write = [&out](std::uint64_t index, const Chunk& chunk) {
    out.append(reinterpret_cast<const char*>(&index), sizeof(index));
    out.append(reinterpret_cast<const char*>(chunk.data()), sizeof(Chunk));
  };
  for (const auto& [index, chunk] : grid_->free) write(index, *chunk);
  for (const auto& [index, chunk] : grid_->returns) write(index | (std::uint64_t{1} << 63), *chunk);
  for (const auto& [index, chunk] : grid_->shadow) write(index | (std::uint64_t{1} << 62), *chunk);
  return out;
}

std::shared_ptr<const FreeSpaceSnapshot> FreeSpaceSnapshot::fromBinary(const std::string& data,
                                                                       double resolution_m,
                                                                       double surface_z_m,
                                                                       double floor_z_m) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("free space: resolution must be > 0 (got " +
                                std::to_string(resolution_m) + ")");
  }
  constexpr std::size_t kRecord = sizeof(std::uint64_t) + sizeof(Chunk);
  if (data.size() % kRecord != 0) {
    throw std::invalid_argument("free space: malformed stream (" + std::to_string(data.size()) +
                                " bytes is not a multiple of " + std::to_string(kRecord) + ")");
  }
  auto grid = std::make_shared<Grid>();
  for (std::size_t off = 0; off < data.size(); off += kRecord) {
    std::uint64_t index = 0;
    std::memcpy(&index, data.data() + off, sizeof(index));
    auto chunk = std::make_shared<Chunk>();
    std::memcpy(chunk->data(), data.data() + off + sizeof(index), sizeof(Chunk));
    const bool is_return = (index >> 63) != 0;
    const bool is_shadow = ((index >> 62) & 1u) != 0;
    index &= ~(std::uint64_t{3} << 62);
    if (index >> 39 || (is_return && is_shadow)) {
      throw std::invalid_argument("free space: malformed stream (chunk index)");
    }
    (is_return ? grid->returns : is_shadow ? grid->shadow : grid->free)[index] = std::move(chunk);
  }
  return std::shared_ptr<const FreeSpaceSnapshot>(
      new FreeSpaceSnapshot(std::move(grid), resolution_m, surface_z_m, floor_z_m));
}

std::size_t FreeSpaceSnapshot::numFreeVoxels() const {
  std::size_t n = 0;
  for (const auto& [index, chunk] : grid_->free) {
    for (std::uint64_t w : *chunk) n += static_cast<std::size_t>(__builtin_popcountll(w));
  }
  return n;
}

std::size_t FreeSpaceSnapshot::numChunks() const {
  return grid_->free.size() + grid_->returns.size() + grid_->shadow.size();
}

FreeSpaceMap::FreeSpaceMap(const FreeSpaceMapConfig& config, double surface_z_m, double floor_z_m)
    : config_(config), surface_z_m_(surface_z_m), floor_z_m_(floor_z_m) {
  auto positive = [](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("free space: ") + field + " must be > 0 (got " +
                                  std::to_string(v) + ")");
    }
  };
  positive(config.resolution_m, "resolution_m");
  positive(config.max_range_m, "max_range_m");
  if (!(config.surface_band_m >= 0.0) || !std::isfinite(config.surface_band_m)) {
    throw std::invalid_argument("free space: surface_band_m must be >= 0 (got " +
                                std::to_string(config.surface_band_m) + ")");
  }
  if (std::isnan(surface_z_m) || std::isnan(floor_z_m)) {
    throw std::invalid_argument("free space: surface_z / floor_z must not be NaN");
  }
  impl_ = std::make_unique<Impl>(config.resolution_m);
}

FreeSpaceMap::~FreeSpaceMap() = default;

FreeSpaceInsertStats FreeSpaceMap::insert(const std::vector<Eigen::Vector3d>& hits_map,
                                          const Eigen::Vector3d& sensor_origin_map,
                                          const std::vector<Eigen::Vector3d>& free_ray_ends_map) {
  const auto t0 = std::chrono::steady_clock::now();
  FreeSpaceInsertStats stats;
  octomap::OcTree& tree = impl_->tree;
  if (!sensor_origin_map.allFinite()) {
    stats.nonfinite = hits_map.size() + free_ray_ends_map.size();
    return stats;
  }
  const octomap::point3d origin(static_cast<float>(sensor_origin_map.x()),
                                static_cast<float>(sensor_origin_map.y()),
                                static_cast<float>(sensor_origin_map.z()));
  // octomap's own ray casting (computeRayKeys, the 3D-DDA of insertPointCloud), written straight
  // into the chunk bits: free up to each return, the return's voxel not free; returns beyond
  // max_range_m and free rays are free up to their (range-limited) end. Returns are applied
  // after every ray of the cloud, so a voxel both crossed and hit ends as a return.
  octomap::KeyRay ray;
  std::vector<octomap::OcTreeKey> returns;
  returns.reserve(hits_map.size());
  std::size_t updated = 0;
  auto cast = [&](const Eigen::Vector3d& end_in, bool is_return) {
    if (!end_in.allFinite()) {
      ++stats.nonfinite;
      return;
    }
    Eigen::Vector3d end = end_in;
    const Eigen::Vector3d d = end - sensor_origin_map;
    const double length = d.norm();
    if (length > config_.max_range_m) {
      end = sensor_origin_map + d * (config_.max_range_m / length);
      is_return = false;
    }
    const octomap::point3d e(static_cast<float>(end.x()), static_cast<float>(end.y()),
                             static_cast<float>(end.z()));
    if (!tree.computeRayKeys(origin, e, ray)) return;
    for (const auto& k : ray) impl_->setFree(k);
    updated += ray.size();
    octomap::OcTreeKey end_key;
    if (is_return && tree.coordToKeyChecked(e, end_key)) {
      returns.push_back(end_key);
      // The shadow: the voxels the ray would cross next, surface_band_m deep behind the return
      // (only the shadow table is written, so the order against the free rays does not matter).
      if (config_.surface_band_m > 0.0 && length > 0.0) {
        const Eigen::Vector3d behind = end + d * (config_.surface_band_m / length);
        const octomap::point3d b(static_cast<float>(behind.x()), static_cast<float>(behind.y()),
                                 static_cast<float>(behind.z()));
        if (tree.computeRayKeys(e, b, ray)) {
          for (const auto& k : ray) impl_->setShadow(k);
        }
        octomap::OcTreeKey behind_key;
        if (tree.coordToKeyChecked(b, behind_key)) impl_->setShadow(behind_key);
      }
    }
  };
  for (const auto& p : hits_map) cast(p, true);
  for (const auto& p : free_ray_ends_map) cast(p, false);
  for (const auto& k : returns) impl_->setReturn(k);
  stats.rays = hits_map.size() + free_ray_ends_map.size() - stats.nonfinite;
  stats.free_voxels_updated = updated;
  stats.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

void FreeSpaceMap::addBox(const Eigen::Isometry3d& T_map_box, const Eigen::Vector3d& size_m) {
  if (!T_map_box.matrix().allFinite() || !size_m.allFinite()) return;
  const double step = 0.5 * config_.resolution_m;
  const double factor = 1.0 / config_.resolution_m;
  const Eigen::Vector3d half = 0.5 * size_m;
  for (double z : axisSamples(half.z(), step)) {
    for (double y : axisSamples(half.y(), step)) {
      for (double x : axisSamples(half.x(), step)) {
        octomap::OcTreeKey key;
        if (keyOf(factor, T_map_box * Eigen::Vector3d(x, y, z), key)) impl_->setFree(key);
      }
    }
  }
}

std::shared_ptr<const FreeSpaceSnapshot> FreeSpaceMap::snapshot() const {
  auto grid = std::make_shared<FreeSpaceSnapshot::Grid>();
  auto share = [](const ChunkTable& from, auto& to) {
    to.reserve(from.size());
    for (const auto& [index, chunk] : from) to.emplace(index, chunk);
  };
  share(impl_->free, grid->free);
  share(impl_->returns, grid->returns);
  share(impl_->shadow, grid->shadow);
  impl_->resetCaches();  // the cached chunks are shared now: the next write copies them
  return std::shared_ptr<const FreeSpaceSnapshot>(
      new FreeSpaceSnapshot(std::move(grid), config_.resolution_m, surface_z_m_, floor_z_m_));
}

std::size_t FreeSpaceMap::memoryBytes() const {
  return (impl_->free.size() + impl_->returns.size() + impl_->shadow.size()) *
         (sizeof(Chunk) + sizeof(std::uint64_t) + 3 * sizeof(void*) + 16);
}

}  // namespace aquanav
