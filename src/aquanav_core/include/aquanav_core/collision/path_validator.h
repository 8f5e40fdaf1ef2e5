/**
 * @file path_validator.h
 * @brief Independent path check: minimum clearance of the vehicle body along the interpolated
 * path (linear in position, slerp in orientation) by sampling, with a rigorous hull lower bound
 * that skips stretches which provably keep the clearance. Separate code from CollisionWorld's
 * swept-volume routine: it decides `success` for every planner.
 */
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {

struct PathValidatorConfig {
  /// Sample accuracy [m]: the reported clearance is exact at samples, and the true clearance
  /// along the path is at most half of this below it (pieces on which no body point moves more
  /// than this are bounded by their end samples; longer ones by the hull bound).
  double max_sample_displacement_m = 0.01;
};

struct ValidationResult {
  bool valid = false;                 ///< clearance >= required, in bounds, below the surface
  double min_clearance_m = 0.0;       ///< smallest body-obstacle distance over all samples
  int worst_segment = -1;             ///< segment index (waypoint i to i+1) of the minimum
  Eigen::Vector3d worst_position_map = Eigen::Vector3d::Zero();
  std::string worst_obstacle;         ///< name of the closest obstacle
  /// Highest body corner over the samples [m, map]. Between samples the body stays below
  /// surface_z + max_sample_displacement_m (it is not tracked more closely than that).
  double max_body_z = 0.0;
  std::string reason;                 ///< "" when valid, else short cause
};

/// Interpolated pose between two waypoints at s in [0,1]: lerp position, slerp orientation.
Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                  double s);

class PathValidator {
 public:
  /// Builds its own geometry from the scene (obstacles, floor). Extra convex polytopes (map hulls,
  /// clouds) can be passed in.
  explicit PathValidator(const Scene& scene, const PathValidatorConfig& config = {},
                         const std::vector<ConvexPolytope>& extra_polytopes = {});
  ~PathValidator();
  /// Checks the path; valid iff min clearance >= required_clearance_m - tolerance_m, all
  /// waypoints inside bounds, and no body corner above surface_z.
  ValidationResult validate(const std::vector<Eigen::Isometry3d>& waypoints_map,
                            double required_clearance_m, double tolerance_m = 0.0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aquanav
