/**
 * @file camera_model.h
 * @brief Simulated front camera of the Aqua2: a pinhole ray grid cast against the ground-truth
 * scene, giving the point cloud the online map consumes (paper section III-B1 / IV-B: the
 * map is built from the sparse feature cloud of SVIn, or from a dense stereo cloud).
 *
 * Frames:
 *  - body: x forward, y left, z up (vehicle frame, map-frame conventions of docs/scene-format.md).
 *  - camera: ROS optical convention, z forward along the optical axis, x right, y down.
 *    The camera sits at CameraModelConfig::p_body_camera_m and its optical axis is the body x
 *    axis tilted down by CameraModelConfig::tilt_down_deg about the body y axis (Aqua2's front
 *    camera looks forward and down).
 *
 * Ray grid: `cols` x `rows` rays through a pinhole image plane at z = 1 spanning
 * [-tan(hfov/2), tan(hfov/2)] x [-tan(vfov/2), tan(vfov/2)] (pixel centres), so every ray lies
 * in the rectangular frustum |x/z| <= tan(hfov/2), |y/z| <= tan(vfov/2).
 *
 * Intersections are analytic (box slabs, cylinder quadric + caps, sphere, floor plane;
 * Moller-Trumbore triangles) behind bounding-volume hierarchies: one over the obstacles and one
 * per mesh (and per cloud obstacle, whose points are rendered as small spheres).
 *
 * Header depends on Eigen and std only.
 *
 * Thread safety: capture() mutates the noise generator; use one CameraModel per thread.
 */
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <vector>

#include "aquanav_core/scene/scene.h"

namespace aquanav {

/// Parameters of the simulated camera. Defaults: the Aqua2 front camera as used in the paper.
struct CameraModelConfig {
  /// Horizontal field of view [deg].
  double hfov_deg = 120.0;
  /// Vertical field of view [deg].
  double vfov_deg = 90.0;
  /// Rays per image row (horizontal resolution) [-].
  int cols = 100;
  /// Rays per image column (vertical resolution) [-].
  int rows = 75;
  /// Optical axis pitched down from the body x axis [deg].
  double tilt_down_deg = 40.0;
  /// Camera position in the body frame [m] (front of the 0.65 m body).
  Eigen::Vector3d p_body_camera_m{0.3, 0.0, 0.0};
  /// Largest range returned; farther surfaces are a "no return" [m].
  double range_max_m = 6.0;
  /// Smallest range returned; closer surfaces are a "no return" [m].
  double range_min_m = 0.1;
  /// Standard deviation of the Gaussian range noise along the ray [m] (0 = exact).
  double range_noise_sigma_m = 0.0;
  /// Probability that a hit is lost (not returned, not a free-space ray either) [-].
  double dropout_probability = 0.0;
  /// Sparse "features only" mode mimicking SVIn's feature cloud: keep only hits on depth
  /// discontinuities and on "textured" patches of the surfaces.
  bool features_only = false;
  /// Features mode: a hit is an edge feature if a 4-neighbour ray is a no-return or its range
  /// differs by more than this [m].
  double feature_edge_jump_m = 0.3;
  /// Features mode: fraction of surface patches that carry texture (all their hits kept) [-].
  double feature_texture_fraction = 0.1;
  /// Features mode: edge length of the map-fixed cubic texture patches [m]; patches are fixed
  /// in the map frame so the same features are seen again from other poses (as tracked ones).
  double feature_texture_cell_m = 0.25;
  /// Radius of the spheres that render the points of `cloud` obstacles [m].
  double cloud_point_radius_m = 0.05;
  /// Seed of the noise / dropout generator.
  std::uint64_t seed = 1;
};

/// One simulated image: hits in the camera frame plus the free-space rays.
struct CameraFrame {
  /// Pose of the camera in the body frame (constant, CameraModel::T_body_camera()).
  Eigen::Isometry3d T_body_camera = Eigen::Isometry3d::Identity();
  /// Hit points in the camera frame [m] (range noise applied along the ray).
  std::vector<Eigen::Vector3d> points_camera;
  /// Rays without a return within range_max_m, as the point at range_max_m along the ray, camera
  /// frame [m]: free-space evidence for the map. Empty in features mode (a feature tracker gives
  /// no free-space information).
  std::vector<Eigen::Vector3d> no_return_camera;
  /// Rays cast [-].
  int rays = 0;
  /// Rays that hit a surface within [range_min_m, range_max_m], before dropout/feature
  /// selection [-].
  int hits = 0;
  /// Hits removed by dropout [-].
  int dropped = 0;
};

/// Simulated front camera over a ground-truth scene (static obstacles, floor, movers).
class CameraModel {
 public:
  /// Builds the acceleration structures of the scene's obstacles and movers (meshes: BVH).
  /// @throws std::invalid_argument on a bad config (naming the field).
  CameraModel(const Scene& scene, const CameraModelConfig& config = CameraModelConfig());
  ~CameraModel();
  CameraModel(const CameraModel&) = delete;
  CameraModel& operator=(const CameraModel&) = delete;

  /**
   * @brief Casts the ray grid from the body pose.
   * @param T_map_body vehicle pose in the map frame.
   * @param T_map_movers pose of each scene mover's shape (scene.movers order). Empty: movers at
   *        the pose of their `shape` as parsed. Any other size: std::invalid_argument.
   */
  CameraFrame capture(const Eigen::Isometry3d& T_map_body,
                      const std::vector<Eigen::Isometry3d>& T_map_movers = {});

  /// Camera pose in the body frame (see the file comment for the convention).
  const Eigen::Isometry3d& T_body_camera() const;
  /// Unit ray directions in the camera frame, row-major (row 0 = top of the image).
  const std::vector<Eigen::Vector3d>& rayDirectionsCamera() const;
  const CameraModelConfig& config() const;

  /// Range of the first surface along a map-frame ray (unit direction), +inf if none before
  /// max_range_m; movers as in capture(). For tests and ground-truth checks.
  double castRay(const Eigen::Vector3d& origin_map, const Eigen::Vector3d& direction_map,
                 double max_range_m, const std::vector<Eigen::Isometry3d>& T_map_movers = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aquanav
