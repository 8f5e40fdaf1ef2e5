#include "aquanav_ros/markers.h"

#include <tf2_eigen/tf2_eigen.h>

#include <algorithm>

#include "aquanav_core/collision/path_validator.h"
#include "aquanav_ros/conversions.h"

namespace aquanav_ros {

namespace {

std_msgs::ColorRGBA rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

/// Red (touching) -> yellow (at d_min) -> green (2 d_min and beyond).
std_msgs::ColorRGBA clearanceColor(double clearance_m, double d_min_m, float alpha) {
  const double d = std::max(d_min_m, 1e-3);
  const double s = std::clamp(clearance_m / (2.0 * d), 0.0, 1.0);
  return s < 0.5 ? rgba(1.0f, static_cast<float>(2 * s), 0.0f, alpha)
                 : rgba(static_cast<float>(2 * (1 - s)), 1.0f, 0.0f, alpha);
}

}  // namespace

visualization_msgs::MarkerArray planMarkers(const std::vector<Eigen::Isometry3d>& wps,
                                            const std::vector<Eigen::Vector3d>& virtual_obstacles_map,
                                            const std::vector<Eigen::AlignedBox3d>& mover_boxes_map,
                                            const aquanav::CollisionWorld& world,
                                            const Eigen::Vector3d& size, double d_min_m,
                                            double virtual_radius_m, int samples_per_segment,
                                            const std_msgs::Header& header) {
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  array.markers.push_back(clear);
  int id = 0;
  const int samples = std::max(1, samples_per_segment);
  for (size_t i = 0; i + 1 < wps.size(); ++i) {
    const double clearance_m = world.sweptDistance(wps[i], wps[i + 1]).distance_m;
    for (int k = 0; k < samples; ++k) {
      const Eigen::Isometry3d T =
          aquanav::interpolatePose(wps[i], wps[i + 1], static_cast<double>(k) / samples);
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "swept_volume";
      m.id = id++;
      m.type = visualization_msgs::Marker::CUBE;
      m.pose = toPose(T);
      m.scale.x = size.x();
      m.scale.y = size.y();
      m.scale.z = size.z();
      m.color = clearanceColor(clearance_m, d_min_m, 0.35f);
      array.markers.push_back(m);
    }
  }
  for (const auto& box : mover_boxes_map) {
    // A mover's hulls swept over the prediction horizon (MoverTracker), as planned around.
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "predicted_movers";
    m.id = id++;
    m.type = visualization_msgs::Marker::CUBE;
    m.pose.position = tf2::toMsg(Eigen::Vector3d(box.center()));
    m.pose.orientation.w = 1.0;
    m.scale.x = box.sizes().x();
    m.scale.y = box.sizes().y();
    m.scale.z = box.sizes().z();
    m.color = rgba(1.0f, 0.5f, 0.0f, 0.3f);
    array.markers.push_back(m);
  }
  for (const auto& c : virtual_obstacles_map) {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "virtual_obstacles";
    m.id = id++;
    m.type = visualization_msgs::Marker::SPHERE;
    m.pose.position = tf2::toMsg(c);
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = 2.0 * virtual_radius_m;
    m.color = rgba(0.6f, 0.2f, 0.9f, 0.4f);
    array.markers.push_back(m);
  }
  if (!wps.empty()) {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "goal";
    m.id = id++;
    m.type = visualization_msgs::Marker::ARROW;
    m.pose = toPose(wps.back());
    m.scale.x = 0.6;
    m.scale.y = 0.08;
    m.scale.z = 0.08;
    m.color = rgba(0.1f, 0.4f, 1.0f, 1.0f);
    array.markers.push_back(m);
  }
  return array;
}

visualization_msgs::MarkerArray obstacleMarkers(const aquanav::Scene& scene,
                                                const std_msgs::Header& header) {
  visualization_msgs::MarkerArray array;
  int id = 0;
  for (const auto& o : scene.obstacles) {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "obstacles";
    m.id = id++;
    m.pose = toPose(o.T_map_obstacle);
    m.color = rgba(0.55f, 0.55f, 0.6f, 0.9f);
    switch (o.type) {
      case aquanav::Obstacle::Type::Box:
        m.type = visualization_msgs::Marker::CUBE;
        m.scale.x = o.box_size_m.x();
        m.scale.y = o.box_size_m.y();
        m.scale.z = o.box_size_m.z();
        break;
      case aquanav::Obstacle::Type::Cylinder:
        m.type = visualization_msgs::Marker::CYLINDER;
        m.scale.x = m.scale.y = 2.0 * o.radius_m;
        m.scale.z = o.length_m;
        break;
      case aquanav::Obstacle::Type::Sphere:
        m.type = visualization_msgs::Marker::SPHERE;
        m.scale.x = m.scale.y = m.scale.z = 2.0 * o.radius_m;
        break;
      case aquanav::Obstacle::Type::Mesh:
        m.type = visualization_msgs::Marker::TRIANGLE_LIST;
        m.scale.x = m.scale.y = m.scale.z = 1.0;
        for (const auto& t : o.mesh_triangles) {
          for (int k = 0; k < 3; ++k) m.points.push_back(tf2::toMsg(Eigen::Vector3d(o.mesh_vertices_obstacle[t[k]])));
        }
        break;
      case aquanav::Obstacle::Type::Cloud:
        m.type = visualization_msgs::Marker::POINTS;
        m.pose = geometry_msgs::Pose();
        m.pose.orientation.w = 1.0;
        m.scale.x = m.scale.y = 0.03;
        for (const auto& p : o.cloud_points_map) m.points.push_back(tf2::toMsg(Eigen::Vector3d(p)));
        break;
    }
    array.markers.push_back(m);
  }
  if (scene.floor_z) {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "floor";
    m.id = id++;
    m.type = visualization_msgs::Marker::CUBE;
    const Eigen::Vector3d c = scene.bounds.center();
    const Eigen::Vector3d s = scene.bounds.sizes();
    m.pose.position.x = c.x();
    m.pose.position.y = c.y();
    m.pose.position.z = *scene.floor_z - 0.05;
    m.pose.orientation.w = 1.0;
    m.scale.x = s.x();
    m.scale.y = s.y();
    m.scale.z = 0.1;
    m.color = rgba(0.76f, 0.7f, 0.5f, 0.6f);
    array.markers.push_back(m);
  }
  {
    // Planning bounds as a wire box.
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "bounds";
    m.id = id++;
    m.type = visualization_msgs::Marker::LINE_LIST;
    m.pose.orientation.w = 1.0;
    m.scale.x = 0.02;
    m.color = rgba(0.3f, 0.6f, 1.0f, 0.5f);
    const auto& b = scene.bounds;
    for (int e = 0; e < 12; ++e) {
      const int axis = e / 4, k = e % 4;
      Eigen::Vector3d p0, p1;
      for (int a = 0, bit = 0; a < 3; ++a) {
        if (a == axis) {
          p0[a] = b.min()[a];
          p1[a] = b.max()[a];
        } else {
          const double v = ((k >> bit) & 1) ? b.max()[a] : b.min()[a];
          p0[a] = p1[a] = v;
          ++bit;
        }
      }
      m.points.push_back(tf2::toMsg(p0));
      m.points.push_back(tf2::toMsg(p1));
    }
    array.markers.push_back(m);
  }
  return array;
}

}  // namespace aquanav_ros
