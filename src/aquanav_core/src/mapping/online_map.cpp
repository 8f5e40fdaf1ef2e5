#include "aquanav_core/mapping/online_map.h"

#include "aquanav_core/common/timing.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <future>
#include <limits>
#include <stdexcept>
#include <utility>

namespace aquanav {

OnlineMap::OnlineMap(const OnlineMapConfig& config) : config_(config) {
  if (!(config.voxel_leaf_m > 0.0) || !std::isfinite(config.voxel_leaf_m)) {
    throw std::invalid_argument("online map: voxel_leaf_m must be > 0 (got " +
                                std::to_string(config.voxel_leaf_m) + ")");
  }
  if (!(config.start_free_margin_m >= 0.0) || !std::isfinite(config.start_free_margin_m)) {
    throw std::invalid_argument("online map: start_free_margin_m must be >= 0 and finite");
  }
  if (!(config.known_floor_band_m >= 0.0) || !std::isfinite(config.known_floor_band_m)) {
    throw std::invalid_argument("online map: known_floor_band_m must be >= 0 and finite");
  }
  history_ = std::make_unique<ObservationHistory>(config.history);  // validates
  hulls_ = std::make_unique<ConvexHullMap>(config.hulls);
  free_ = std::make_unique<FreeSpaceMap>(
      config.free, config.surface_z_m,
      config.known_floor_z_m ? *config.known_floor_z_m : -std::numeric_limits<double>::infinity());
}

OnlineMap::~OnlineMap() = default;

OnlineMapUpdate OnlineMap::integrate(const std::vector<Eigen::Vector3d>& points_sensor,
                                     const Eigen::Isometry3d& T_map_sensor,
                                     const std::vector<Eigen::Vector3d>& no_return_sensor) {
  const auto t0 = Clock::now();
  OnlineMapUpdate out;
  // Voxel filter (PCL) in the sensor frame; non-finite points are counted by the history.
  pcl::PointCloud<pcl::PointXYZ>::Ptr raw(new pcl::PointCloud<pcl::PointXYZ>);
  std::size_t nonfinite = 0;
  raw->reserve(points_sensor.size());
  for (const auto& p : points_sensor) {
    if (!p.allFinite()) {
      ++nonfinite;
      continue;
    }
    raw->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                 static_cast<float>(p.z())));
  }
  std::vector<Eigen::Vector3d> hits_sensor;
  if (!raw->empty()) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(raw);
    const float leaf = static_cast<float>(config_.voxel_leaf_m);
    grid.setLeafSize(leaf, leaf, leaf);
    pcl::PointCloud<pcl::PointXYZ> filtered;
    grid.filter(filtered);
    hits_sensor.reserve(filtered.size());
    for (const auto& p : filtered) hits_sensor.emplace_back(p.x, p.y, p.z);
  }
  out.points_filtered = hits_sensor.size();
  std::vector<Eigen::Vector3d> free_sensor;
  free_sensor.reserve(no_return_sensor.size());
  for (const auto& p : no_return_sensor) {
    if (p.allFinite()) free_sensor.push_back(p);
  }
  if (config_.known_floor_z_m && config_.known_floor_band_m > 0.0) {
    // Returns on the known floor: free-space evidence up to them, not obstacles to map.
    const double z_max = *config_.known_floor_z_m + config_.known_floor_band_m;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < hits_sensor.size(); ++i) {
      if ((T_map_sensor * hits_sensor[i]).z() < z_max) {
        free_sensor.push_back(hits_sensor[i]);
      } else {
        hits_sensor[kept++] = hits_sensor[i];
      }
    }
    out.points_on_floor = hits_sensor.size() - kept;
    hits_sensor.resize(kept);
  }
  std::vector<Eigen::Vector3d> hits_map, free_map;
  hits_map.reserve(hits_sensor.size());
  free_map.reserve(free_sensor.size());
  for (const auto& p : hits_sensor) hits_map.push_back(T_map_sensor * p);
  for (const auto& p : free_sensor) free_map.push_back(T_map_sensor * p);
  // The observed-free water does not depend on the history or the hulls: with
  // free_space_thread it is ray-cast on a second thread meanwhile (same result either way).
  auto insertFree = [&] { return free_->insert(hits_map, T_map_sensor.translation(), free_map); };
  std::future<std::pair<FreeSpaceInsertStats, double>> free_done;
  if (config_.free_space_thread) {
    free_done = std::async(std::launch::async, [&] {
      const double cpu0 = threadCpuMs();
      FreeSpaceInsertStats stats = insertFree();
      return std::make_pair(stats, threadCpuMs() - cpu0);
    });
  }
  out.insert = history_->insert(hits_sensor, T_map_sensor, free_sensor);
  out.insert.points_nonfinite += nonfinite;
  out.hulls = hulls_->update(*history_, out.insert.changed_blocks);
  out.helper_cpu_ms = out.hulls.helper_cpu_ms;
  if (config_.free_space_thread) {
    const auto [stats, cpu_ms] = free_done.get();
    out.free = stats;
    out.helper_cpu_ms += cpu_ms;
  } else {
    out.free = insertFree();
  }
  out.time_ms = msSince(t0);
  return out;
}

void OnlineMap::addBody(const Eigen::Isometry3d& T_map_body, const Eigen::Vector3d& size_m) {
  if (!have_body_ && T_map_body.matrix().allFinite()) {
    free_->addBox(T_map_body, size_m + Eigen::Vector3d::Constant(2.0 * config_.start_free_margin_m));
    have_body_ = true;
  }
  free_->addBox(T_map_body, size_m);
}

OnlineMapSnapshot OnlineMap::snapshot() const { return {hulls_->snapshot(), free_->snapshot()}; }

// ------------------------------------------------------------------ parameters by name
namespace {

// The one table of online map parameters: names, units, meanings and allowed ranges (the
// field comments of the config headers say why).
const ParamTable<OnlineMapConfig>& mapParams() {
  using C = OnlineMapConfig;
  using R = ParamRange;
  static const ParamTable<C> params =
      ParamTable<C>("online map")
          .real("voxel_leaf_m", &C::voxel_leaf_m, "m",
                "leaf of the voxel filter applied to each cloud before insertion", R::above(0))
          .real("known_floor_band_m", &C::known_floor_band_m, "m",
                "hits less than this above a known floor are free-space ray ends only, not "
                "mapped; 0 = map the floor",
                R::atLeast(0))
          .boolean("free_space_thread", &C::free_space_thread,
                   "ray-cast the observed-free water on a second thread while the history and "
                   "the hulls are updated (the result does not depend on it)")
          .real("start_free_margin_m", &C::start_free_margin_m, "m",
                "water within this of the body at its first pose counts as observed free; 0 = "
                "the body's own volume only",
                R::atLeast(0))
          .custom("resolution_m", "m", "voxel edge of the observation history and the hull map",
                  R::between(0.01, 5), [](const C& c) { return c.history.resolution_m; },
                  [](C& c, double v) { c.history.resolution_m = c.hulls.resolution_m = v; })
          .custom("block_size_m", "m",
                  "edge of the cubic blocks of change detection and hull rebuilds; a multiple of "
                  "resolution_m",
                  R::above(0), [](const C& c) { return c.history.block_size_m; },
                  [](C& c, double v) { c.history.block_size_m = c.hulls.block_size_m = v; })
          .custom("max_range_m", "m",
                  "hits farther than this from the sensor are not inserted; their rays clear "
                  "free space up to this range only",
                  R::above(0), [](const C& c) { return c.history.max_range_m; },
                  [](C& c, double v) { c.history.max_range_m = c.free.max_range_m = v; })
          .real("clear_margin_voxels",
                [](auto& c) -> auto& { return c.history.clear_margin_voxels; }, "voxels",
                "a ray clears an occupied voxel only if it leaves it at least this far before its "
                "return; 0 = any voxel it leaves",
                R::between(0, 100))
          .real("concavity_tolerance_m",
                [](auto& c) -> auto& { return c.hulls.concavity_tolerance_m; }, "m",
                "a component is split while its hull's boundary lies farther than this from its "
                "points",
                R::above(0))
          .real("inflation_factor", [](auto& c) -> auto& { return c.hulls.inflation_factor; }, "",
                "each hull is grown by this times resolution_m in every axis direction",
                R::interval(0, true, 5, false))
          .real("whole_hull_tolerance_m",
                [](auto& c) -> auto& { return c.hulls.whole_hull_tolerance_m; }, "m",
                "height-field fast path: a block whose voxel-connected components are all "
                "near-horizontal sheets (the seabed) within this of a plane and of their hulls "
                "keeps those hulls, without the triangulation; 0 = off",
                R::atLeast(0))
          .integer("rebuild_min_changed_voxels",
                   [](auto& c) -> auto& { return c.hulls.rebuild_min_changed_voxels; }, "voxels",
                   "a block changed by fewer voxels is not rebuilt yet (grazing-angle flicker)",
                   R::atLeast(1))
          .integer("rebuild_max_deferred_updates",
                   [](auto& c) -> auto& { return c.hulls.rebuild_max_deferred_updates; }, "",
                   "a deferred block is rebuilt anyway after this many further updates",
                   R::atLeast(0))
          .integer("rebuild_covered_max_deferred_updates",
                   [](auto& c) -> auto& { return c.hulls.rebuild_covered_max_deferred_updates; },
                   "",
                   "a block whose new voxels lie inside its polytopes is rebuilt only after this "
                   "many further updates; 0 = off",
                   R::atLeast(0))
          .real("rebuild_covered_tolerance_factor",
                [](auto& c) -> auto& { return c.hulls.rebuild_covered_tolerance_factor; }, "",
                "the coverage test's tolerance, times resolution_m", R::between(0, 2))
          .integer("rebuild_threads", [](auto& c) -> auto& { return c.hulls.rebuild_threads; }, "",
                   "threads that rebuild blocks in one update (the result does not depend on it)",
                   R::between(1, 64))
          .real("free_resolution_m", [](auto& c) -> auto& { return c.free.resolution_m; }, "m",
                "voxel edge of the observed-free water", R::above(0))
          .real("free_surface_band_m", [](auto& c) -> auto& { return c.free.surface_band_m; },
                "m",
                "depth of a return's shadow: water this far behind a seen surface, along the ray "
                "that saw it, is not asked of the free space (the hull map keeps d_min from seen "
                "surfaces)",
                R::atLeast(0));
  return params;
}

}  // namespace

std::vector<ParamInfo> onlineMapParamInfo() { return mapParams().info(); }

void setOnlineMapParam(OnlineMapConfig& config, const std::string& name, const std::string& value) {
  mapParams().set(config, name, value);
}

std::string getOnlineMapParam(const OnlineMapConfig& config, const std::string& name) {
  return mapParams().get(config, name);
}

bool isOnlineMapParam(const std::string& name) { return mapParams().has(name); }

}  // namespace aquanav
