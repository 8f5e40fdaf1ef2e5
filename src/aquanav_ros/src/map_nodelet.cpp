/**
 * @file map_nodelet.cpp
 * @brief MapNodelet: the online map of unknown space (paper section III-B1). Clouds in, convex
 * polytopes out:
 *  1. sensor_msgs/PointCloud2 `camera/points` (any SVIn-style xyz cloud, any frame with a tf
 *     path to the map frame at the cloud's stamp); optional `camera/no_return` (free rays with the
 *     same stamp, from the simulated camera);
 *  2. in a worker thread (never in the callback): non-finite points dropped and counted, clouds
 *     above max_points_per_cloud subsampled by a uniform stride (so a 1-million-point cloud costs
 *     about as much as a normal one: it cannot stall the pipeline), pcl::VoxelGrid filter at
 *     voxel_leaf_m, aquanav::ObservationHistory insertion (OctoMap hits and free-space clearing)
 *     and aquanav::ConvexHullMap update of the touched blocks;
 *  3. each changed map is published as an immutable snapshot aquanav_msgs/ConvexHullMap
 *     `map/snapshot` (latched; a shared_ptr<const> inside the manager: zero copy), the time of the
 *     update as std_msgs/Float64 `map/update_ms` (wall) and `map/update_cpu_ms` (the worker
 *     thread's CPU time), the hulls as visualization_msgs/MarkerArray
 *     `map/hulls` (only when someone subscribes, at most every markers_period_s) and diagnostics.
 *
 * Only the latest cloud waits for the worker (one slot): a cloud arriving while the worker is busy
 * replaces the waiting one (counted as "clouds skipped (busy)"). Clouds with no transform, empty
 * clouds and clouds without a finite point change nothing but counters and throttled warnings.
 * Memory is that of the octree and of the hull blocks: bounded by the explored volume.
 *
 * Parameters (private, docs/parameters.md): the nodelet's own (MapNodeParams: frames,
 * max_points_per_cloud, tf_wait_s, markers_period_s, warn_throttle_s, use_no_return,
 * scene_file for the known floor) and every parameter of the online map's table
 * (aquanav::onlineMapParamInfo(): voxel filter, known floor band, history, hull map, free space).
 */
#include <aquanav_msgs/ConvexHullMap.h>
#include <tf2_eigen/tf2_eigen.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/convex_hull.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float64.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "aquanav_core/common/timing.h"
#include "aquanav_core/mapping/convex_hull_map.h"
#include "aquanav_core/mapping/observation_history.h"
#include "aquanav_core/mapping/online_map.h"
#include "aquanav_core/scene/scene.h"
#include "aquanav_ros/guarded_nodelet.h"
#include "aquanav_ros/params.h"

namespace aquanav_ros {


namespace {

/// Points of an xyz cloud, every `stride`-th point (row-major, rows of row_step bytes);
/// non-finite ones counted, not returned. Returns false (and sets error) if the cloud has no
/// FLOAT32 x, y, z fields or its data is shorter than its header says.
bool readPoints(const sensor_msgs::PointCloud2& cloud, std::size_t max_points,
                pcl::PointCloud<pcl::PointXYZ>& out, std::size_t& nonfinite, std::size_t& capped,
                std::string& error) {
  out.clear();
  nonfinite = capped = 0;
  int offset[3] = {-1, -1, -1};
  for (const auto& f : cloud.fields) {
    const int axis = f.name == "x" ? 0 : f.name == "y" ? 1 : f.name == "z" ? 2 : -1;
    if (axis >= 0 && f.datatype == sensor_msgs::PointField::FLOAT32) {
      offset[axis] = static_cast<int>(f.offset);
    }
  }
  if (offset[0] < 0 || offset[1] < 0 || offset[2] < 0) {
    error = "no FLOAT32 x, y, z fields";
    return false;
  }
  if (cloud.is_bigendian) {
    error = "big-endian data not supported";
    return false;
  }
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (n == 0) return true;
  const std::size_t max_offset =
      static_cast<std::size_t>(std::max({offset[0], offset[1], offset[2]})) + sizeof(float);
  if (cloud.point_step < max_offset || cloud.row_step < cloud.width * cloud.point_step ||
      cloud.data.size() < static_cast<std::size_t>(cloud.height - 1) * cloud.row_step +
                              static_cast<std::size_t>(cloud.width) * cloud.point_step) {
    error = "data shorter than its width, height, point_step and row_step say";
    return false;
  }
  const std::size_t stride = max_points > 0 && n > max_points ? (n + max_points - 1) / max_points : 1;
  capped = n - (n + stride - 1) / stride;
  out.reserve(n / stride + 1);
  for (std::size_t i = 0; i < n; i += stride) {
    const std::size_t row = i / cloud.width, col = i % cloud.width;
    const std::uint8_t* base = cloud.data.data() + row * cloud.row_step + col * cloud.point_step;
    float p[3];
    for (int a = 0; a < 3; ++a) std::memcpy(&p[a], base + offset[a], sizeof(float));
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      ++nonfinite;
      continue;
    }
    out.push_back(pcl::PointXYZ(p[0], p[1], p[2]));
  }
  return true;
}

}  // namespace

class MapNodelet : public GuardedNodelet {
 public:
  ~MapNodelet() override {
    // Callbacks first (ros::Timer::stop and Subscriber::shutdown wait for one in progress): the
    // timer and subscribers are declared before diagnostics_ and mutex_, so by member order a
    // callback still running could use them destroyed (boost::lock_error at the manager's exit).
    diagnostics_timer_.stop();
    cloud_sub_.shutdown();
    no_return_sub_.shutdown();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      shutdown_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  void init() override {
    nh_ = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    params_ = loadMapNodeParams(pnh_);
    aquanav::OnlineMapConfig map_config = loadOnlineMapConfig(pnh_);
    if (!params_.scene_file.empty()) {
      try {
        const aquanav::Scene scene = aquanav::loadScene(params_.scene_file);
        if (map_config.known_floor_band_m > 0.0) map_config.known_floor_z_m = scene.floor_z;
        map_config.surface_z_m = scene.surface_z;
        body_size_m_ = scene.vehicle_size_m;
      } catch (const std::exception& e) {
        NODELET_ERROR("map: ~scene_file: %s: the floor is mapped like any other surface",
                      e.what());
      }
    }
    map_ = std::make_unique<aquanav::OnlineMap>(map_config);  // validates

    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);
    snapshot_pub_ = nh_.advertise<aquanav_msgs::ConvexHullMap>("map/snapshot", 1, true);
    update_ms_pub_ = nh_.advertise<std_msgs::Float64>("map/update_ms", 10);
    update_cpu_ms_pub_ = nh_.advertise<std_msgs::Float64>("map/update_cpu_ms", 10);
    markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("map/hulls", 1, true);
    diagnostics_.setHardwareID("aquanav_map");
    diagnostics_.add("map", this, &MapNodelet::diagnose);
    diagnostics_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
      diagnostics_.update();
    });
    worker_ = std::thread(&MapNodelet::run, this);
    // Subscribers last.
    cloud_sub_ = nh_.subscribe("camera/points", 2, &MapNodelet::onCloud, this);
    if (params_.use_no_return) {
      no_return_sub_ = nh_.subscribe("camera/no_return", 2, &MapNodelet::onNoReturn, this);
    }
  }

  // ------------------------------------------------------------------ callbacks (queue only)
  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++clouds_received_;
      if (pending_) ++clouds_skipped_busy_;
      pending_ = msg;
    }
    cv_.notify_all();
  }

  void onNoReturn(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    no_return_ = msg;
  }

  // ------------------------------------------------------------------ worker thread
  void run() {
    while (true) {
      sensor_msgs::PointCloud2::ConstPtr cloud, no_return;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return shutdown_ || pending_; });
        if (shutdown_) return;
        cloud = pending_;
        pending_.reset();
        if (no_return_ && no_return_->header.stamp == cloud->header.stamp &&
            no_return_->header.frame_id == cloud->header.frame_id) {
          no_return = no_return_;
        }
      }
      try {
        integrate(*cloud, no_return);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++clouds_failed_;
        NODELET_WARN_THROTTLE(params_.warn_throttle_s, "map: cloud not integrated: %s", e.what());
      }
    }
  }

  /// Waits up to tf_wait_s (wall time) for the cloud's transform to the map frame: the tf may be
  /// a few milliseconds behind the cloud. False (counted, warned) when it does not come.
  bool waitForCloudTransform(const sensor_msgs::PointCloud2& cloud) {
    std::string tf_error;
    if (!tf_buffer_->canTransform(params_.frames.map_frame, cloud.header.frame_id,
                                  cloud.header.stamp, ros::Duration(0.0), &tf_error)) {
      // Wait a little in wall time (the tf may be a few milliseconds behind the cloud).
      const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(params_.tf_wait_s);
      bool ok = false;
      while (ros::WallTime::now() < deadline && ros::ok()) {
        ros::WallDuration(0.005).sleep();
        tf_error.clear();
        if (tf_buffer_->canTransform(params_.frames.map_frame, cloud.header.frame_id,
                                     cloud.header.stamp, ros::Duration(0.0), &tf_error)) {
          ok = true;
          break;
        }
      }
      if (!ok) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++clouds_missing_tf_;
        NODELET_WARN_THROTTLE(params_.warn_throttle_s,
                              "map: cloud in frame '%s' at t = %.3f ignored: no transform to '%s' "
                              "(%lu so far): %s",
                              cloud.header.frame_id.c_str(), cloud.header.stamp.toSec(),
                              params_.frames.map_frame.c_str(), clouds_missing_tf_,
                              tf_error.c_str());
        return false;
      }
    }
    return true;
  }

  void integrate(const sensor_msgs::PointCloud2& cloud,
                 const sensor_msgs::PointCloud2::ConstPtr& no_return) {
    // update_ms counts from the moment the cloud's transform is available: waiting for the
    // odometry/tf of another node is latency (reported as tf_wait_ms), not map work.
    const auto t_received = std::chrono::steady_clock::now();
    if (!waitForCloudTransform(cloud)) return;
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0_ms = aquanav::threadCpuMs();
    const double tf_wait_ms = std::chrono::duration<double, std::milli>(t0 - t_received).count();
    const Eigen::Isometry3d T_map_sensor = tf2::transformToEigen(tf_buffer_->lookupTransform(
        params_.frames.map_frame, cloud.header.frame_id, cloud.header.stamp));

    pcl::PointCloud<pcl::PointXYZ>::Ptr raw(new pcl::PointCloud<pcl::PointXYZ>);
    std::size_t nonfinite = 0, capped = 0;
    std::string error;
    if (!readPoints(cloud, static_cast<std::size_t>(params_.max_points_per_cloud), *raw, nonfinite,
                    capped, error)) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++clouds_malformed_;
      NODELET_WARN_THROTTLE(params_.warn_throttle_s, "map: malformed cloud ignored: %s",
                            error.c_str());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      points_nonfinite_ += nonfinite;
      points_capped_ += capped;
      if (capped > 0) {
        NODELET_WARN_THROTTLE(params_.warn_throttle_s,
                              "map: cloud of %u points subsampled to %zu (max_points_per_cloud)",
                              cloud.width * cloud.height, raw->size() + nonfinite);
      }
      if (raw->empty()) {
        if (nonfinite > 0) {
          ++clouds_all_nonfinite_;
          NODELET_WARN_THROTTLE(params_.warn_throttle_s,
                                "map: cloud without a finite point ignored (%lu so far)",
                                clouds_all_nonfinite_);
        } else {
          ++clouds_empty_;
          NODELET_WARN_THROTTLE(params_.warn_throttle_s, "map: empty cloud ignored (%lu so far)",
                                clouds_empty_);
        }
        if (!no_return || no_return->width * no_return->height == 0) return;
      }
    }
    std::vector<Eigen::Vector3d> points_sensor;
    points_sensor.reserve(raw->size());
    for (const auto& p : *raw) points_sensor.emplace_back(p.x, p.y, p.z);
    std::vector<Eigen::Vector3d> free_sensor;
    if (no_return) {
      pcl::PointCloud<pcl::PointXYZ> free_points;
      std::size_t nf = 0, cp = 0;
      std::string e;
      if (readPoints(*no_return, static_cast<std::size_t>(params_.max_points_per_cloud),
                     free_points, nf, cp, e)) {
        free_sensor.reserve(free_points.size());
        for (const auto& p : free_points) free_sensor.emplace_back(p.x, p.y, p.z);
      }
    }
    // The water the body is in is observed free (the first pose's neighbourhood too).
    try {
      map_->addBody(tf2::transformToEigen(tf_buffer_->lookupTransform(
                        params_.frames.map_frame, params_.frames.base_frame, cloud.header.stamp)),
                    body_size_m_);
    } catch (const tf2::TransformException&) {
      // No body pose at this stamp (an external cloud source): the rays alone.
    }
    // Voxel filter, known floor, octomap history, hull map and free space (aquanav::OnlineMap,
    // the same pipeline as the campaign runner's).
    const aquanav::OnlineMapUpdate result = map_->integrate(points_sensor, T_map_sensor, free_sensor);
    const aquanav::OnlineMapSnapshot both = map_->snapshot();
    const std::shared_ptr<const aquanav::MapSnapshot> snapshot = both.hulls;
    const double update_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    // CPU time of this thread over the same span, plus the map's helper threads (~free_space_thread,
    // ~rebuild_threads): the update's cost, whatever the machine's other load.
    const double update_cpu_ms = aquanav::threadCpuMs() - cpu0_ms + result.helper_cpu_ms;
    recordUpdate(result, *snapshot, update_ms, update_cpu_ms, tf_wait_ms);
    std_msgs::Float64 ms;
    ms.data = update_ms;
    update_ms_pub_.publish(ms);
    ms.data = update_cpu_ms;
    update_cpu_ms_pub_.publish(ms);
    // Every cloud adds observed-free water, so every cloud publishes a snapshot.
    publishSnapshot(*snapshot, *both.free, cloud.header.stamp, update_ms);
    if (markers_pub_.getNumSubscribers() > 0 &&
        (ros::WallTime::now() - last_markers_).toSec() >= params_.markers_period_s &&
        snapshot->version != markers_version_) {
      markers_version_ = snapshot->version;
      last_markers_ = ros::WallTime::now();
      publishMarkers(*snapshot, cloud.header.stamp);
    }
  }

  /// The diagnostics' figures of one integrated cloud.
  void recordUpdate(const aquanav::OnlineMapUpdate& result, const aquanav::MapSnapshot& snapshot,
                    double update_ms, double update_cpu_ms, double tf_wait_ms) {
    const aquanav::InsertStats& insert = result.insert;
    const aquanav::HullMapUpdateStats& update = result.hulls;
    // Map size for the diagnostics, outside the lock: the occupied count is O(1); octomap's
    // memoryUsage() traverses the tree, so it is refreshed at most once per second.
    const std::size_t occupied_voxels = map_->history().numIndexedVoxels();
    if (last_memory_.isZero() || (ros::WallTime::now() - last_memory_).toSec() >= 1.0) {
      last_memory_ = ros::WallTime::now();
      octree_bytes_now_ = map_->history().memoryBytes();
      free_bytes_now_ = map_->free().memoryBytes();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++clouds_integrated_;
      last_update_ms_ = update_ms;
      last_tf_wait_ms_ = tf_wait_ms;
      last_update_cpu_ms_ = update_cpu_ms;
      last_insert_ms_ = insert.time_ms;
      last_hull_ms_ = update.time_ms;
      last_blocks_rebuilt_ = update.blocks_rebuilt;
      last_blocks_deferred_ = update.blocks_deferred;
      last_blocks_deferred_covered_ = update.blocks_deferred_covered;
      last_points_ = result.points_filtered;
      last_free_ms_ = result.free.time_ms;
      free_bytes_ = free_bytes_now_;
      points_on_known_floor_ += result.points_on_floor;
      polytopes_ = snapshot.polytopes.size();
      occupied_voxels_ = occupied_voxels;
      octree_bytes_ = octree_bytes_now_;
    }
  }

  void publishSnapshot(const aquanav::MapSnapshot& snapshot,
                       const aquanav::FreeSpaceSnapshot& free, const ros::Time& stamp,
                       double update_ms) {
    aquanav_msgs::ConvexHullMapPtr msg(new aquanav_msgs::ConvexHullMap);
    msg->header.stamp = stamp;
    msg->header.frame_id = params_.frames.map_frame;
    msg->version = snapshot.version;
    msg->update_ms = update_ms;
    msg->clouds_integrated = static_cast<uint32_t>(clouds_integrated_);
    const std::string free_bytes = free.toBinary();
    msg->free_space.assign(free_bytes.begin(), free_bytes.end());
    msg->free_space_resolution_m = free.resolution();
    msg->free_space_band_m = map_->free().config().surface_band_m;
    msg->polytopes.resize(snapshot.polytopes.size());
    for (std::size_t i = 0; i < snapshot.polytopes.size(); ++i) {
      const auto& src = snapshot.polytopes[i];
      auto& dst = msg->polytopes[i];
      dst.name = src.name;
      dst.vertices.resize(src.vertices_map.size());
      for (std::size_t k = 0; k < src.vertices_map.size(); ++k) {
        dst.vertices[k].x = src.vertices_map[k].x();
        dst.vertices[k].y = src.vertices_map[k].y();
        dst.vertices[k].z = src.vertices_map[k].z();
      }
    }
    snapshot_pub_.publish(aquanav_msgs::ConvexHullMapConstPtr(msg));
  }

  /// One TRIANGLE_LIST of every hull's faces (pcl::ConvexHull of its vertices).
  void publishMarkers(const aquanav::MapSnapshot& snapshot, const ros::Time& stamp) {
    visualization_msgs::MarkerArray array;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    array.markers.push_back(clear);
    visualization_msgs::Marker m;
    m.header.stamp = stamp;
    m.header.frame_id = params_.frames.map_frame;
    m.ns = "hulls";
    m.id = 0;
    m.type = visualization_msgs::Marker::TRIANGLE_LIST;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = 1.0;
    m.color.r = 0.95f;
    m.color.g = 0.55f;
    m.color.b = 0.1f;
    m.color.a = 0.6f;
    for (const auto& polytope : snapshot.polytopes) {
      pcl::PointCloud<pcl::PointXYZ>::Ptr vertices(new pcl::PointCloud<pcl::PointXYZ>);
      for (const auto& v : polytope.vertices_map) {
        vertices->push_back(pcl::PointXYZ(static_cast<float>(v.x()), static_cast<float>(v.y()),
                                          static_cast<float>(v.z())));
      }
      if (vertices->size() < 4) continue;
      pcl::ConvexHull<pcl::PointXYZ> hull;
      hull.setInputCloud(vertices);
      hull.setDimension(3);
      pcl::PointCloud<pcl::PointXYZ> hull_points;
      std::vector<pcl::Vertices> faces;
      hull.reconstruct(hull_points, faces);
      for (const auto& f : faces) {
        for (std::size_t k = 1; k + 1 < f.vertices.size(); ++k) {
          for (const auto idx : {f.vertices[0], f.vertices[k], f.vertices[k + 1]}) {
            geometry_msgs::Point p;
            p.x = hull_points[idx].x;
            p.y = hull_points[idx].y;
            p.z = hull_points[idx].z;
            m.points.push_back(p);
          }
        }
      }
    }
    if (!m.points.empty()) array.markers.push_back(m);
    markers_pub_.publish(array);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    const unsigned long bad = clouds_missing_tf_ + clouds_empty_ + clouds_all_nonfinite_ +
                              clouds_malformed_ + clouds_failed_;
    if (clouds_integrated_ == 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no cloud integrated yet");
    } else if (bad > 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "some clouds ignored (see counters)");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "mapping");
    }
    stat.add("clouds received", clouds_received_);
    stat.add("clouds integrated", clouds_integrated_);
    stat.add("clouds skipped (busy)", clouds_skipped_busy_);
    stat.add("clouds without transform", clouds_missing_tf_);
    stat.add("clouds empty", clouds_empty_);
    stat.add("clouds without a finite point", clouds_all_nonfinite_);
    stat.add("clouds malformed", clouds_malformed_);
    stat.add("clouds failed", clouds_failed_);
    stat.add("points non-finite", points_nonfinite_);
    stat.add("points subsampled away", points_capped_);
    stat.add("points on the known floor (free rays only)", points_on_known_floor_);
    stat.add("last update_ms", last_update_ms_);
    stat.add("last tf_wait_ms", last_tf_wait_ms_);
    stat.add("last update_cpu_ms", last_update_cpu_ms_);
    stat.add("last insert_ms", last_insert_ms_);
    stat.add("last hull_ms", last_hull_ms_);
    stat.add("last blocks rebuilt", last_blocks_rebuilt_);
    stat.add("last blocks deferred", last_blocks_deferred_);
    stat.add("last blocks deferred (covered)", last_blocks_deferred_covered_);
    stat.add("last points inserted", last_points_);
    stat.add("polytopes", polytopes_);
    stat.add("occupied voxels", occupied_voxels_);
    stat.add("octree bytes", octree_bytes_);
    stat.add("free space bytes", free_bytes_);
    stat.add("last free_ms", last_free_ms_);
  }

  ros::NodeHandle nh_, pnh_;
  MapNodeParams params_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher snapshot_pub_, update_ms_pub_, update_cpu_ms_pub_, markers_pub_;
  ros::Subscriber cloud_sub_, no_return_sub_;
  ros::Timer diagnostics_timer_;
  diagnostic_updater::Updater diagnostics_;

  /// Owned by the worker thread only.
  std::unique_ptr<aquanav::OnlineMap> map_;
  Eigen::Vector3d body_size_m_{0.65, 0.45, 0.13};  ///< the scene's vehicle (Aqua2 default)
  std::size_t free_bytes_now_ = 0;
  std::uint64_t markers_version_ = ~std::uint64_t(0);
  ros::WallTime last_markers_;
  ros::WallTime last_memory_;          ///< last refresh of octree_bytes_now_
  std::size_t octree_bytes_now_ = 0;   ///< history_->memoryBytes() at last_memory_ [byte]

  /// Guards the cloud slot and the counters below (callbacks, worker, diagnostics).
  std::mutex mutex_;
  std::condition_variable cv_;
  bool shutdown_ = false;
  sensor_msgs::PointCloud2::ConstPtr pending_, no_return_;
  std::thread worker_;
  unsigned long clouds_received_ = 0, clouds_integrated_ = 0, clouds_skipped_busy_ = 0;
  unsigned long clouds_missing_tf_ = 0, clouds_empty_ = 0, clouds_all_nonfinite_ = 0;
  unsigned long clouds_malformed_ = 0, clouds_failed_ = 0;
  unsigned long points_nonfinite_ = 0, points_capped_ = 0;
  double last_tf_wait_ms_ = 0.0;  ///< wait for the cloud's transform before the update [ms]
  double last_update_cpu_ms_ = 0.0;  ///< thread CPU time of the last update [ms]
  double last_update_ms_ = 0.0, last_insert_ms_ = 0.0, last_hull_ms_ = 0.0;
  std::size_t last_points_ = 0, polytopes_ = 0, octree_bytes_ = 0, occupied_voxels_ = 0;
  std::size_t free_bytes_ = 0;     ///< free-space grid memory [byte]
  double last_free_ms_ = 0.0;      ///< free-space insertion of the last cloud [ms]
  unsigned long points_on_known_floor_ = 0;  ///< hits used as free rays (known floor); mutex_
  std::size_t last_blocks_rebuilt_ = 0, last_blocks_deferred_ = 0, last_blocks_deferred_covered_ = 0;
};

}  // namespace aquanav_ros

PLUGINLIB_EXPORT_CLASS(aquanav_ros::MapNodelet, nodelet::Nodelet)
