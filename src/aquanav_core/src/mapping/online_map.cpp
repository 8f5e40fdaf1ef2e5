#include "aquanav_core/mapping/online_map.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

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
  const auto t0 = std::chrono::steady_clock::now();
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
  out.insert = history_->insert(hits_sensor, T_map_sensor, free_sensor);
  out.insert.points_nonfinite += nonfinite;
  out.hulls = hulls_->update(*history_, out.insert.changed_blocks);
  std::vector<Eigen::Vector3d> hits_map, free_map;
  hits_map.reserve(hits_sensor.size());
  free_map.reserve(free_sensor.size());
  for (const auto& p : hits_sensor) hits_map.push_back(T_map_sensor * p);
  for (const auto& p : free_sensor) free_map.push_back(T_map_sensor * p);
  out.free = free_->insert(hits_map, T_map_sensor.translation(), free_map);
  out.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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

}  // namespace aquanav
