/**
 * @file test_builders.h
 * @brief Builders shared by the core library's gtests: poses, obstacles (box, sphere, cylinder),
 * scenes with bounds and a start / goal query, and the Aqua2 body box. Header-only (inline), so
 * each test binary links nothing more. Frame: map, z up, the water surface at z = 0 unless a
 * test says otherwise.
 */
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {
namespace test {

/// Each (name, value) must make setPlannerParam throw std::invalid_argument naming the parameter.
inline void expectParamsRejected(PlannerConfig& config,
                                 const std::vector<std::pair<std::string, std::string>>& bad) {
  for (const auto& [name, value] : bad) {
    const std::string before = getPlannerParam(config, name);
    try {
      setPlannerParam(config, name, value);
      ADD_FAILURE() << name << "=" << value << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    // A rejected value leaves the configuration as it was.
    EXPECT_EQ(getPlannerParam(config, name), before) << name << "=" << value;
  }
}

/// Aqua2 body box (length x, width y, height z) [m], the CollisionWorld default.
inline const Eigen::Vector3d kBodySize_m(0.65, 0.45, 0.13);
/// Half extents of the body box [m].
inline const Eigen::Vector3d kBodyHalf_m = 0.5 * kBodySize_m;

/// Pose at position p_map [m] with rotation R_map (identity: level, facing +x).
inline Eigen::Isometry3d at(const Eigen::Vector3d& p_map,
                            const Eigen::Matrix3d& R_map = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_map;
  T.translation() = p_map;
  return T;
}

/// Level pose at (x_m, y_m, z_m) [m] turned by yaw_rad [rad] about +z.
inline Eigen::Isometry3d at(double x_m, double y_m, double z_m, double yaw_rad = 0.0) {
  return at(Eigen::Vector3d(x_m, y_m, z_m),
            Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix());
}

/// Pose at p_map [m] with roll, pitch, yaw [rad] (rotationFromRpy: R = Rz(yaw) Ry(pitch) Rx(roll)).
inline Eigen::Isometry3d atRpy(const Eigen::Vector3d& p_map, double roll_rad = 0.0,
                               double pitch_rad = 0.0, double yaw_rad = 0.0) {
  return at(p_map, rotationFromRpy(roll_rad, pitch_rad, yaw_rad));
}

/// Rotation by yaw_rad [rad] about +z.
inline Eigen::Matrix3d yawRotation(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// Rotation by roll_rad [rad] about +x.
inline Eigen::Matrix3d rollRotation(double roll_rad) {
  return Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

/// Largest rise of the next segment above the body's x-y plane (its sine) over a path's
/// interior waypoints (start and goal excluded): > 0 means the camera of the visibility term's
/// defaults (tilt 40, vfov 90, 5 deg margin: top edge on the body's x-y plane) cannot see it.
inline double worstNextSegmentRise(const std::vector<Eigen::Isometry3d>& path_map) {
  double worst = -1.0;
  for (std::size_t k = 1; k + 2 < path_map.size(); ++k) {
    const Eigen::Vector3d u =
        (path_map[k + 1].translation() - path_map[k].translation()).normalized();
    worst = std::max(worst, (path_map[k].linear().transpose() * u).z());
  }
  return worst;
}

/// Obstacle of the given type and name placed at T_map_obstacle, its shape fields left at their
/// defaults (the box, sphere and cylinder builders below fill them in).
inline Obstacle obstacleAt(Obstacle::Type type, const std::string& name,
                           const Eigen::Isometry3d& T_map_obstacle) {
  Obstacle o;
  o.type = type;
  o.name = name;
  o.T_map_obstacle = T_map_obstacle;
  return o;
}

/// Box obstacle of edge lengths size_m [m] with its centre and axes at T_map_obstacle.
inline Obstacle box(const std::string& name, const Eigen::Vector3d& size_m,
                    const Eigen::Isometry3d& T_map_obstacle) {
  Obstacle o = obstacleAt(Obstacle::Type::Box, name, T_map_obstacle);
  o.box_size_m = size_m;
  return o;
}

/// Box obstacle of edge lengths size_m [m] centred at centre_map [m], axes R_map.
inline Obstacle box(const std::string& name, const Eigen::Vector3d& size_m,
                    const Eigen::Vector3d& centre_map,
                    const Eigen::Matrix3d& R_map = Eigen::Matrix3d::Identity()) {
  return box(name, size_m, at(centre_map, R_map));
}

/// Sphere obstacle of radius radius_m [m] centred at centre_map [m].
inline Obstacle sphere(const std::string& name, double radius_m,
                       const Eigen::Vector3d& centre_map) {
  Obstacle o = obstacleAt(Obstacle::Type::Sphere, name, at(centre_map));
  o.radius_m = radius_m;
  return o;
}

/// Cylinder obstacle of radius radius_m and length length_m [m] along the z axis of
/// T_map_obstacle, centred at its origin.
inline Obstacle cylinder(const std::string& name, double radius_m, double length_m,
                         const Eigen::Isometry3d& T_map_obstacle) {
  Obstacle o = obstacleAt(Obstacle::Type::Cylinder, name, T_map_obstacle);
  o.radius_m = radius_m;
  o.length_m = length_m;
  return o;
}

/// Cylinder obstacle of radius radius_m and length length_m [m] centred at centre_map [m],
/// axis along the z column of R_map (identity: vertical).
inline Obstacle cylinder(const std::string& name, double radius_m, double length_m,
                         const Eigen::Vector3d& centre_map,
                         const Eigen::Matrix3d& R_map = Eigen::Matrix3d::Identity()) {
  return cylinder(name, radius_m, length_m, at(centre_map, R_map));
}

/// Scene `name` without obstacles or query, bounded by [min_map, max_map] [m], surface at
/// z = 0 [m].
/// Closed triangle mesh of an axis-aligned cube of edge `edge` centred at the obstacle origin.
inline Obstacle meshCube(const std::string& name, double edge, const Eigen::Vector3d& p) {
  Obstacle o = obstacleAt(Obstacle::Type::Mesh, name, at(p));
  const double h = 0.5 * edge;
  for (int i = 0; i < 8; ++i) {
    o.mesh_vertices_obstacle.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    o.mesh_triangles.emplace_back(q[0], q[1], q[2]);
    o.mesh_triangles.emplace_back(q[0], q[2], q[3]);
  }
  return o;
}

inline Scene boundedScene(const std::string& name, const Eigen::Vector3d& min_map,
                          const Eigen::Vector3d& max_map) {
  Scene s;
  s.name = name;
  s.surface_z = 0.0;
  s.bounds = Eigen::AlignedBox3d(min_map, max_map);
  return s;
}

/// boundedScene with a query: a level start facing +x at start_map [m] and the goal position
/// goal_map [m] with a free attitude.
inline Scene sceneWithQuery(const std::string& name, const Eigen::Vector3d& min_map,
                        const Eigen::Vector3d& max_map, const Eigen::Vector3d& start_map,
                        const Eigen::Vector3d& goal_map) {
  Scene s = boundedScene(name, min_map, max_map);
  s.start.position_map = start_map;
  s.start.orientation_map = Eigen::Quaterniond::Identity();
  s.goal.position_map = goal_map;
  return s;
}

/// 14 x 10 x 6 m of open water (x in [-2, 12], y in [-5, 5], z in [-6, 0] [m]): level start at
/// (0, 0, -3), goal (10, 0, -3) [m] with a free attitude, no obstacle.
inline Scene openWaterScene() {
  return sceneWithQuery("test", {-2, -5, -6}, {12, 5, 0}, {0, 0, -3}, {10, 0, -3});
}

/// Signed distance [m] of point p (box frame) to a centred box with half extents h [m]:
/// negative inside (the depth to the nearest face), Euclidean outside.
inline double pointBoxSd(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  const Eigen::Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

}  // namespace test
}  // namespace aquanav
