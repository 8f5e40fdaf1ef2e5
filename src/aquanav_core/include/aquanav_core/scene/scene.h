/**
 * @file scene.h
 * @brief Scene model (known map + planning query) and the strict scene-file parser.
 *
 * The file format is the public contract of docs/scene-format.md. Units: metres,
 * degrees in files (`*_deg`), radians in code. Frame: map, z up, the water surface at surface_z.
 * Euler angles: R = Rz(yaw) * Ry(pitch) * Rx(roll).
 *
 * This header depends on Eigen and the standard library only.
 */
#pragma once

#include <Eigen/Geometry>

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace aquanav {

/// Rotation from roll, pitch, yaw [rad] about fixed x, y, z: R = Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Matrix3d rotationFromRpy(double roll_rad, double pitch_rad, double yaw_rad);
/// Inverse of rotationFromRpy: (roll, pitch, yaw) [rad].
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);

/// A geometric obstacle of the known map.
struct Obstacle {
  enum class Type { Box, Cylinder, Sphere, Mesh, Cloud };
  Type type = Type::Box;
  /// Name from the file, or "obstacles[i]" when none is given. Used in errors and reports.
  std::string name;
  /// Line (1-based) of the obstacle's entry in the scene file, 0 if not from a file.
  int line = 0;
  /// Box edge lengths along the obstacle's local x, y, z [m].
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();
  /// Cylinder / sphere radius [m].
  double radius_m = 0.0;
  /// Cylinder length along its local z axis [m].
  double length_m = 0.0;
  /// Mesh / cloud file, resolved to an absolute path.
  std::string file;
  /// Uniform mesh scale (applied in the obstacle frame before the pose).
  double scale = 1.0;
  /// Pose of the obstacle frame in the map frame.
  Eigen::Isometry3d T_map_obstacle = Eigen::Isometry3d::Identity();
  /// Mesh geometry in the obstacle frame, scale applied [m] (Type::Mesh only).
  std::vector<Eigen::Vector3d> mesh_vertices_obstacle;
  std::vector<Eigen::Vector3i> mesh_triangles;
  /// Cloud points in the map frame [m] (Type::Cloud only).
  std::vector<Eigen::Vector3d> cloud_points_map;
};

/// Lower-case type name as written in scene files ("box", "cylinder", "sphere", "mesh", "cloud").
const char* obstacleTypeName(Obstacle::Type type);

/**
 * Optional moving obstacle (`movers:`, the "diver"): a shape that follows waypoints.
 *
 * Scene-file entry under the optional top-level `movers:` list:
 * @code{.yaml}
 * movers:
 *   - name: diver                  # optional, default "movers[i]"
 *     type: cylinder               # sphere | box | cylinder, with that type's size fields
 *     radius: 0.3
 *     length: 1.8
 *     rpy_deg: [0, 90, 0]          # optional fixed orientation of the shape, default 0 0 0
 *     waypoints: [[0, 0, -2], [10, 0, -2]]   # >= 2 positions [m], map frame
 *     speed: 0.3                   # [m/s] > 0
 *     loop: false                  # optional, default false
 *     start_time: 0.0              # optional [s] >= 0
 * @endcode
 */
struct Mover {
  std::string name;
  int line = 0;
  Obstacle shape;                          ///< geometry; its pose is overridden by the motion
  std::vector<Eigen::Vector3d> waypoints_map;  ///< positions visited in order [m]
  double speed_mps = 0.3;                  ///< along the polyline [m/s]
  bool loop = false;                       ///< restart from the first waypoint at the end
  double start_time_s = 0.0;               ///< sim time at which it starts moving [s]
};

/**
 * @brief Position of a mover's shape origin at time t_s [s] (map frame) [m].
 *
 * Before start_time_s it waits at the first waypoint; then it moves at speed_mps along the
 * polyline. Without loop it stops at the last waypoint; with loop the closing segment
 * last -> first is travelled too and the motion repeats (continuous, no jump).
 */
Eigen::Vector3d moverPositionAt(const Mover& mover, double t_s);

/// A start or goal pose of the planning query.
struct QueryPose {
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();
  /// Orientation; for the goal it may be absent (free attitude).
  std::optional<Eigen::Quaterniond> orientation_map;
  int line = 0;  ///< line in the scene file (for errors)
};

/// A scene: a known map plus a planning query (docs/scene-format.md).
struct Scene {
  std::string name;
  std::string description;
  std::string file;  ///< absolute path of the scene file ("" if built in code)
  double surface_z = 0.0;
  std::optional<double> floor_z;
  Eigen::AlignedBox3d bounds;
  /// Vehicle body box: length (x), width (y), height (z) [m]. Aqua2 default.
  Eigen::Vector3d vehicle_size_m{0.65, 0.45, 0.13};
  /// Per-scene planner parameter overrides, by documented name, value as written in the file.
  std::map<std::string, std::string> planner_params;
  QueryPose start;  ///< orientation always set
  QueryPose goal;   ///< orientation optional
  std::vector<Obstacle> obstacles;
  std::vector<Mover> movers;
};

/// Bad input: the message is one line "FILE:LINE: FIELD: cause" (LINE omitted when unknown).
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/**
 * @brief Parse and check a scene file strictly: unknown keys, wrong types, missing fields,
 * non-finite numbers, non-positive sizes, start/goal outside bounds or above the surface.
 * Meshes (STL/OBJ/PLY via assimp) and clouds (PCD/PLY via PCL) are loaded.
 * Collision of start/goal with obstacles is checked by checkQuery() in collision/, which needs
 * the collision world.
 * @throws SceneError with a one-line message naming file, line and field/obstacle.
 */
Scene loadScene(const std::string& path);

/// Same as loadScene() but from YAML text; `file_label` is used in messages and to resolve
/// relative mesh paths (its directory). Scene::file is set to `file_label` as given.
Scene parseScene(const std::string& yaml_text, const std::string& file_label);

}  // namespace aquanav
