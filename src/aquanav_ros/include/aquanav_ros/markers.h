/**
 * @file markers.h
 * @brief RViz markers of the planner nodelet: a plan's swept volumes coloured by clearance,
 * predicted movers, the correction's virtual obstacles and the goal; the known map's obstacles,
 * floor and bounds.
 */
#pragma once

#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>

#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav_ros {

/// Swept volumes (samples_per_segment body boxes per segment, red touching -> yellow at d_min ->
/// green at 2 d_min), mover boxes (orange), virtual obstacles (purple spheres), the goal arrow.
/// ns_prefix is prepended to every namespace (e.g. "committed_").
visualization_msgs::MarkerArray planMarkers(const std::vector<Eigen::Isometry3d>& waypoints_map,
                                            const std::vector<Eigen::Vector3d>& virtual_obstacles_map,
                                            const std::vector<Eigen::AlignedBox3d>& mover_boxes_map,
                                            const aquanav::CollisionWorld& world,
                                            const Eigen::Vector3d& body_size_m, double d_min_m,
                                            double virtual_radius_m, int samples_per_segment,
                                            const std_msgs::Header& header);

/// The scene's obstacles, floor and bounds.
visualization_msgs::MarkerArray obstacleMarkers(const aquanav::Scene& scene,
                                                const std_msgs::Header& header);

}  // namespace aquanav_ros
