/**
 * @file test_scene.cpp
 * @brief Scene parser: values and defaults of a valid scene, one test per error kind (file, line,
 * field, single line), mesh/cloud loading, rotations, movers and every bundled scene.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "aquanav_core/scene/scene.h"

namespace aquanav {
namespace {

const std::string kDataDir = std::string(AQUANAV_SOURCE_DIR) + "/test/data";
/// Label of inline scenes: relative mesh/cloud paths resolve to test/data/.
const std::string kLabel = kDataDir + "/inline_scene.yaml";
constexpr double kDeg = M_PI / 180.0;

/// A valid scene using every feature; line numbers below refer to this text (1-based).
const std::vector<std::string> kBase = {
    /*  1 */ "name: test_scene",
    /*  2 */ "description: \"fixture with every feature\"",
    /*  3 */ "surface_z: 0.5",
    /*  4 */ "floor_z: -6.0",
    /*  5 */ "bounds:",
    /*  6 */ "  min: [-5.0, -5.0, -6.0]",
    /*  7 */ "  max: [15.0, 5.0, 0.5]",
    /*  8 */ "vehicle:",
    /*  9 */ "  size: [0.7, 0.5, 0.2]",
    /* 10 */ "planner:",
    /* 11 */ "  d_min: 1.0",
    /* 12 */ "start: {position: [0.0, 0.0, -2.0], rpy_deg: [0, 0, 90]}",
    /* 13 */ "goal:  {position: [10.0, 0.0, -2.5]}",
    /* 14 */ "obstacles:",
    /* 15 */ "  - {type: box, size: [2.0, 0.2, 4.0], position: [5, 0, -2], rpy_deg: [0, 0, 30]}",
    /* 16 */ "  - {name: pillar, type: cylinder, radius: 0.15, length: 4.0, position: [3, 1, -2]}",
    /* 17 */ "  - {type: sphere, radius: 0.5, position: [7, -1, -1.5]}",
    /* 18 */ "  - {name: hull, type: mesh, file: cube.stl, scale: 2.0, position: [1, 2, -3], rpy_deg: [90, 0, 0]}",
    /* 19 */ "  - {type: cloud, file: cloud.pcd, position: [0, 0, -1]}",
    /* 20 */ "movers:",
    /* 21 */ "  - {name: diver, type: sphere, radius: 0.3, waypoints: [[0, 3, -2], [10, 3, -2]], speed: 0.5, loop: true, start_time: 2.0}",
};

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

/// kBase with line `line` (1-based) replaced by `text`.
std::string baseWith(int line, const std::string& text) {
  std::vector<std::string> lines = kBase;
  lines.at(static_cast<std::size_t>(line - 1)) = text;
  return join(lines);
}

/// kBase without line `line`.
std::string baseWithout(int line) {
  std::vector<std::string> lines = kBase;
  lines.erase(lines.begin() + (line - 1));
  return join(lines);
}

std::string errorOf(const std::string& yaml) {
  try {
    parseScene(yaml, kLabel);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "<no error>";
}

/// The message starts with "FILE:LINE: ", names `field`, contains `cause` and is one line.
void expectError(const std::string& yaml, int line, const std::string& field,
                 const std::string& cause) {
  const std::string msg = errorOf(yaml);
  const std::string prefix = kLabel + ":" + std::to_string(line) + ": ";
  EXPECT_EQ(msg.rfind(prefix, 0), 0u) << "expected prefix '" << prefix << "' in: " << msg;
  EXPECT_NE(msg.find(field + ": "), std::string::npos) << "field '" << field << "' not in: " << msg;
  EXPECT_NE(msg.find(cause), std::string::npos) << "cause '" << cause << "' not in: " << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
}

// ------------------------------------------------------------------ valid scene

TEST(SceneParse, ValidSceneValues) {
  const Scene s = parseScene(join(kBase), kLabel);
  EXPECT_EQ(s.name, "test_scene");
  EXPECT_EQ(s.description, "fixture with every feature");
  EXPECT_EQ(s.file, kLabel);
  EXPECT_DOUBLE_EQ(s.surface_z, 0.5);
  ASSERT_TRUE(s.floor_z.has_value());
  EXPECT_DOUBLE_EQ(*s.floor_z, -6.0);
  EXPECT_TRUE(s.bounds.min().isApprox(Eigen::Vector3d(-5, -5, -6)));
  EXPECT_TRUE(s.bounds.max().isApprox(Eigen::Vector3d(15, 5, 0.5)));
  EXPECT_TRUE(s.vehicle_size_m.isApprox(Eigen::Vector3d(0.7, 0.5, 0.2)));
  ASSERT_EQ(s.planner_params.count("d_min"), 1u);
  EXPECT_EQ(s.planner_params.at("d_min"), "1.0");

  EXPECT_TRUE(s.start.position_map.isApprox(Eigen::Vector3d(0, 0, -2)));
  ASSERT_TRUE(s.start.orientation_map.has_value());
  // yaw 90 deg: body x axis points along map y.
  EXPECT_TRUE((s.start.orientation_map->toRotationMatrix() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_EQ(s.start.line, 12);
  EXPECT_TRUE(s.goal.position_map.isApprox(Eigen::Vector3d(10, 0, -2.5)));
  EXPECT_FALSE(s.goal.orientation_map.has_value()) << "goal without rpy_deg has free attitude";
  EXPECT_EQ(s.goal.line, 13);

  ASSERT_EQ(s.obstacles.size(), 5u);
  const Obstacle& box = s.obstacles[0];
  EXPECT_EQ(box.type, Obstacle::Type::Box);
  EXPECT_EQ(box.name, "obstacles[0]");
  EXPECT_EQ(box.line, 15);
  EXPECT_TRUE(box.box_size_m.isApprox(Eigen::Vector3d(2.0, 0.2, 4.0)));
  EXPECT_TRUE(box.T_map_obstacle.translation().isApprox(Eigen::Vector3d(5, 0, -2)));
  EXPECT_TRUE((box.T_map_obstacle.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d(std::cos(30 * kDeg), std::sin(30 * kDeg), 0), 1e-12));

  const Obstacle& cyl = s.obstacles[1];
  EXPECT_EQ(cyl.type, Obstacle::Type::Cylinder);
  EXPECT_EQ(cyl.name, "pillar");
  EXPECT_DOUBLE_EQ(cyl.radius_m, 0.15);
  EXPECT_DOUBLE_EQ(cyl.length_m, 4.0);
  EXPECT_TRUE(cyl.T_map_obstacle.linear().isIdentity(1e-15)) << "rpy_deg defaults to 0 0 0";

  const Obstacle& sph = s.obstacles[2];
  EXPECT_EQ(sph.type, Obstacle::Type::Sphere);
  EXPECT_DOUBLE_EQ(sph.radius_m, 0.5);

  const Obstacle& mesh = s.obstacles[3];
  EXPECT_EQ(mesh.type, Obstacle::Type::Mesh);
  EXPECT_EQ(mesh.file, kDataDir + "/cube.stl") << "relative to the scene file's directory";
  EXPECT_DOUBLE_EQ(mesh.scale, 2.0);
  EXPECT_EQ(mesh.mesh_triangles.size(), 12u);
  EXPECT_EQ(mesh.mesh_vertices_obstacle.size(), 8u) << "JoinIdenticalVertices merges corners";
  for (const Eigen::Vector3d& v : mesh.mesh_vertices_obstacle) {
    // unit cube scaled by 2, stored in the obstacle frame (pose not applied)
    EXPECT_TRUE(v.cwiseAbs().isApprox(Eigen::Vector3d::Constant(1.0))) << v.transpose();
  }
  // roll 90 deg: obstacle y axis points along map z.
  EXPECT_TRUE((mesh.T_map_obstacle.linear() * Eigen::Vector3d::UnitY())
                  .isApprox(Eigen::Vector3d::UnitZ(), 1e-12));

  const Obstacle& cloud = s.obstacles[4];
  EXPECT_EQ(cloud.type, Obstacle::Type::Cloud);
  ASSERT_EQ(cloud.cloud_points_map.size(), 3u) << "the NaN point is dropped";
  EXPECT_TRUE(cloud.cloud_points_map[0].isApprox(Eigen::Vector3d(1, 0, -1)))
      << "cloud points are moved into the map frame by the pose";
  EXPECT_TRUE(cloud.cloud_points_map[2].isApprox(Eigen::Vector3d(0, 0, 2)));

  ASSERT_EQ(s.movers.size(), 1u);
  const Mover& diver = s.movers[0];
  EXPECT_EQ(diver.name, "diver");
  EXPECT_EQ(diver.line, 21);
  EXPECT_EQ(diver.shape.type, Obstacle::Type::Sphere);
  EXPECT_DOUBLE_EQ(diver.shape.radius_m, 0.3);
  ASSERT_EQ(diver.waypoints_map.size(), 2u);
  EXPECT_TRUE(diver.waypoints_map[1].isApprox(Eigen::Vector3d(10, 3, -2)));
  EXPECT_DOUBLE_EQ(diver.speed_mps, 0.5);
  EXPECT_TRUE(diver.loop);
  EXPECT_DOUBLE_EQ(diver.start_time_s, 2.0);
  EXPECT_TRUE(diver.shape.T_map_obstacle.translation().isApprox(Eigen::Vector3d(0, 3, -2)));
}

TEST(SceneParse, Defaults) {
  const Scene s = parseScene(
      "name: minimal\n"
      "bounds: {min: [0, 0, -3], max: [20, 5, 0]}\n"
      "start: {position: [1, 1, -1]}\n"
      "goal: {position: [15, 1, -1], rpy_deg: [0, 10, 0]}\n"
      "obstacles: []\n",
      kLabel);
  EXPECT_DOUBLE_EQ(s.surface_z, 0.0);
  EXPECT_FALSE(s.floor_z.has_value());
  EXPECT_TRUE(s.vehicle_size_m.isApprox(Eigen::Vector3d(0.65, 0.45, 0.13))) << "Aqua2 body box";
  ASSERT_TRUE(s.start.orientation_map.has_value());
  EXPECT_TRUE(s.start.orientation_map->isApprox(Eigen::Quaterniond::Identity()));
  ASSERT_TRUE(s.goal.orientation_map.has_value());
  EXPECT_NEAR(s.goal.orientation_map->angularDistance(Eigen::Quaterniond::Identity()), 10 * kDeg,
              1e-12);
  EXPECT_TRUE(s.description.empty());
  EXPECT_TRUE(s.planner_params.empty());
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_TRUE(s.movers.empty());
  // `obstacles:` with nothing under it is an empty list too.
  EXPECT_NO_THROW(parseScene(
      "name: m\nbounds: {min: [0, 0, -3], max: [20, 5, 0]}\nstart: {position: [1, 1, -1]}\n"
      "goal: {position: [15, 1, -1]}\nobstacles:\n",
      kLabel));
}

TEST(SceneParse, LoadSceneFromFileResolvesRelativeMeshAndCloud) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "aquanav_test_scene";
  std::filesystem::create_directories(dir / "meshes");
  std::filesystem::copy_file(kDataDir + "/tetra.obj", dir / "meshes" / "tetra.obj",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(kDataDir + "/cloud.ply", dir / "c.ply",
                             std::filesystem::copy_options::overwrite_existing);
  const std::string path = (dir / "s.yaml").string();
  {
    std::ofstream out(path);
    out << "name: from_file\nbounds: {min: [-9, -9, -9], max: [9, 9, 0]}\n"
           "start: {position: [0, 0, -1]}\ngoal: {position: [5, 0, -1]}\nobstacles:\n"
           "  - {type: mesh, file: meshes/tetra.obj, scale: 3}\n"
           "  - {type: cloud, file: c.ply}\n";
  }
  const Scene s = loadScene(path);
  EXPECT_EQ(s.file, path);
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.obstacles[0].file, (dir / "meshes" / "tetra.obj").string());
  EXPECT_EQ(s.obstacles[0].mesh_triangles.size(), 4u);
  double max_coord = 0.0;
  for (const Eigen::Vector3d& v : s.obstacles[0].mesh_vertices_obstacle) {
    max_coord = std::max(max_coord, v.maxCoeff());
  }
  EXPECT_DOUBLE_EQ(max_coord, 3.0) << "scale applied";
  EXPECT_TRUE(s.obstacles[0].T_map_obstacle.isApprox(Eigen::Isometry3d::Identity()))
      << "mesh pose defaults to the map origin";
  EXPECT_EQ(s.obstacles[1].cloud_points_map.size(), 3u);
  std::filesystem::remove_all(dir);
}

TEST(SceneParse, PlyMeshLoads) {
  const Scene s = parseScene(baseWith(18, "  - {type: mesh, file: tetra.ply, position: [1, 2, -3]}"),
                             kLabel);
  EXPECT_EQ(s.obstacles[3].mesh_triangles.size(), 4u);
  EXPECT_EQ(s.obstacles[3].mesh_vertices_obstacle.size(), 4u);
}

// ------------------------------------------------------------------ one test per error kind

TEST(SceneErrors, YamlSyntaxError) {
  const std::string msg = errorOf(baseWith(16, "  - {type: cylinder, radius: 0.15, : : ]"));
  EXPECT_EQ(msg.rfind(kLabel + ":16: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST(SceneErrors, SecondDocumentOrStrayCharacter) {
  expectError(join(kBase) + "---\nname: other\n", 22, "", "unexpected content after the YAML document");
  // yaml-cpp's LoadAll would allocate documents without end on this input.
  std::vector<std::string> lines = kBase;
  lines.insert(lines.begin(), "- 1");
  lines[1] = ",";
  const std::string msg = errorOf(join(lines));
  EXPECT_EQ(msg.rfind(kLabel + ":2: ", 0), 0u) << msg;
}

TEST(SceneErrors, EmptyFileAndNotAMapping) {
  const std::string msg = errorOf("");
  EXPECT_EQ(msg.rfind(kLabel + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
  expectError("- just\n- a list\n", 1, "scene", "expected a mapping");
}

TEST(SceneErrors, UnknownTopLevelKey) {
  expectError(baseWith(3, "surfce_z: 0.5"), 3, "surfce_z", "unknown key for a scene");
}

TEST(SceneErrors, UnknownNestedKeys) {
  expectError(baseWith(9, "  size: [0.7, 0.5, 0.2]\n  mass: 10"), 10, "vehicle.mass", "unknown key");
  expectError(baseWith(12, "start: {position: [0, 0, -2], rpy: [0, 0, 0]}"), 12, "start.rpy",
              "unknown key");
  expectError(baseWith(7, "  max: [15.0, 5.0, 0.5]\n  mid: [1, 1, 1]"), 8, "bounds.mid",
              "unknown key");
}

TEST(SceneErrors, UnknownKeyPerObstacleType) {
  // A radius on a box is an error, so is a size on a sphere or a scale on a cloud.
  expectError(baseWith(16, "  - {name: wall, type: box, size: [1, 1, 1], radius: 0.1, position: [3, 1, -2]}"),
              16, "obstacles[1] 'wall'.radius", "unknown key for a box obstacle");
  expectError(baseWith(17, "  - {type: sphere, radius: 0.5, size: [1, 1, 1], position: [7, -1, -1.5]}"),
              17, "obstacles[2].size", "unknown key for a sphere obstacle");
  expectError(baseWith(19, "  - {type: cloud, file: cloud.pcd, scale: 2}"), 19,
              "obstacles[4].scale", "unknown key for a cloud obstacle");
  expectError(baseWith(16, "  - {name: pillar, type: cylinder, radius: 0.15, length: 4.0, lenght: 4,\n"
                           "     position: [3, 1, -2]}"),
              16, "obstacles[1] 'pillar'.lenght", "unknown key");
}

TEST(SceneErrors, DuplicateKey) {
  expectError(baseWith(17, "  - {type: sphere, radius: 0.5, radius: 0.7, position: [7, -1, -1.5]}"),
              17, "obstacles[2].radius", "duplicate key");
}

TEST(SceneErrors, WrongTypes) {
  expectError(baseWith(16, "  - {name: pillar, type: cylinder, radius: abc, length: 4.0, position: [3, 1, -2]}"),
              16, "obstacles[1] 'pillar'.radius", "expected a finite number, got abc");
  expectError(baseWith(16, "  - {name: pillar, type: cylinder, radius: \"0.15\", length: 4.0, position: [3, 1, -2]}"),
              16, "obstacles[1] 'pillar'.radius", "expected a number, got \"0.15\"");
  expectError(baseWith(1, "name: [a, b]"), 1, "name", "expected a string");
  expectError(baseWith(6, "  min: 3"), 6, "bounds.min", "expected a list");
  const std::string head =
      "name: t\nbounds: {min: [0, 0, -3], max: [20, 5, 0]}\nstart: {position: [1, 1, -1]}\n"
      "goal: {position: [15, 1, -1]}\n";
  expectError(head + "obstacles: {type: box}\n", 5, "obstacles", "expected a list");
  expectError(head + "obstacles: []\nmovers: 3\n", 6, "movers", "expected a list");
  expectError(baseWith(15, "  - box"), 15, "obstacles[0]", "expected a mapping");
  expectError(baseWith(21, "  - {type: sphere, radius: 0.3, waypoints: [[0, 3, -2], [10, 3, -2]], speed: 0.5, loop: maybe}"),
              21, "movers[0].loop", "expected true or false");
}

TEST(SceneErrors, MissingRequiredFields) {
  expectError(baseWithout(13), 1, "goal", "missing required field");
  expectError(baseWithout(1), 1, "name", "missing required field");
  expectError(baseWithout(14).substr(0, baseWithout(14).find("  - {type: box")) + "obstacles_: []\n",
              14, "obstacles_", "unknown key");
  expectError(baseWith(16, "  - {name: pillar, type: cylinder, radius: 0.15, position: [3, 1, -2]}"),
              16, "obstacles[1] 'pillar'.length", "missing required field");
  expectError(baseWith(17, "  - {radius: 0.5, position: [7, -1, -1.5]}"), 17, "obstacles[2].type",
              "missing required field");
  expectError(baseWith(15, "  - {type: box, size: [2.0, 0.2, 4.0]}"), 15, "obstacles[0].position",
              "missing required field");
  expectError(baseWith(12, "start: {rpy_deg: [0, 0, 0]}"), 12, "start.position",
              "missing required field");
}

TEST(SceneErrors, NonFiniteNumbers) {
  expectError(baseWith(17, "  - {type: sphere, radius: 0.5, position: [.nan, -1, -1.5]}"), 17,
              "obstacles[2].position[0]", "must be finite");
  expectError(baseWith(3, "surface_z: .inf"), 3, "surface_z", "must be finite");
  expectError(baseWith(13, "goal:  {position: [10.0, 0.0, -2.5], rpy_deg: [0, -.inf, 0]}"), 13,
              "goal.rpy_deg[1]", "must be finite");
  expectError(baseWith(17, "  - {type: sphere, radius: 1e999, position: [7, -1, -1.5]}"), 17,
              "obstacles[2].radius", "finite");
}

TEST(SceneErrors, NonPositiveSizes) {
  expectError(baseWith(16, "  - {name: pillar, type: cylinder, radius: -0.1, length: 4.0, position: [3, 1, -2]}"),
              16, "obstacles[1] 'pillar'.radius", "must be > 0 (got -0.1)");
  expectError(baseWith(16, "  - {name: pillar, type: cylinder, radius: 0.1, length: 0, position: [3, 1, -2]}"),
              16, "obstacles[1] 'pillar'.length", "must be > 0 (got 0)");
  expectError(baseWith(15, "  - {type: box, size: [2.0, 0.0, 4.0], position: [5, 0, -2]}"), 15,
              "obstacles[0].size[1]", "must be > 0");
  expectError(baseWith(17, "  - {type: sphere, radius: 0, position: [7, -1, -1.5]}"), 17,
              "obstacles[2].radius", "must be > 0");
  expectError(baseWith(18, "  - {name: hull, type: mesh, file: cube.stl, scale: -2.0}"), 18,
              "obstacles[3] 'hull'.scale", "must be > 0");
  expectError(baseWith(9, "  size: [0.7, -0.5, 0.2]"), 9, "vehicle.size[1]", "must be > 0");
}

TEST(SceneErrors, BoundsMinNotBelowMax) {
  expectError(baseWith(7, "  max: [15.0, -5.0, 0.5]"), 7, "bounds", "min must be < max");
}

TEST(SceneErrors, WrongVectorLength) {
  expectError(baseWith(12, "start: {position: [0.0, 0.0]}"), 12, "start.position",
              "expected 3 numbers");
  expectError(baseWith(15, "  - {type: box, size: [2.0, 0.2, 4.0, 1.0], position: [5, 0, -2]}"), 15,
              "obstacles[0].size", "expected 3 numbers");
}

TEST(SceneErrors, UnknownObstacleType) {
  expectError(baseWith(16, "  - {name: cone1, type: cone, radius: 0.15, position: [3, 1, -2]}"), 16,
              "obstacles[1] 'cone1'.type", "unknown obstacle type 'cone'");
}

TEST(SceneErrors, BadMeshFiles) {
  expectError(baseWith(18, "  - {name: hull, type: mesh, file: nope.stl}"), 18,
              "obstacles[3] 'hull'.file", "does not exist");
  expectError(baseWith(18, "  - {name: hull, type: mesh, file: empty.stl}"), 18,
              "obstacles[3] 'hull'.file", "is empty");
  expectError(baseWith(18, "  - {name: hull, type: mesh, file: garbage.stl}"), 18,
              "obstacles[3] 'hull'.file", "cannot read mesh file");
  expectError(baseWith(18, "  - {name: hull, type: mesh, file: cube.dae}"), 18,
              "obstacles[3] 'hull'.file", "unsupported mesh format");
  // A directory is not a mesh file.
  expectError(baseWith(18, "  - {name: hull, type: mesh, file: .}"), 18, "obstacles[3] 'hull'.file",
              "unsupported mesh format");
}

/// Triangles as three corners each [m].
using Facets = std::vector<std::array<Eigen::Vector3f, 3>>;

/// Writes a binary STL with `facets` in a fresh temporary directory; `declared` overrides the
/// header's triangle count (default: facets.size()). Returns its path.
std::string writeBinaryStl(const std::string& name, const Facets& facets, long long declared = -1) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "aquanav_test_mesh";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream out(path, std::ios::binary);
  const std::string header(80, 'x');
  out.write(header.data(), 80);
  const std::uint32_t count =
      static_cast<std::uint32_t>(declared >= 0 ? declared : static_cast<long long>(facets.size()));
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& f : facets) {
    const float normal[3] = {0.f, 0.f, 0.f};
    out.write(reinterpret_cast<const char*>(normal), 12);
    for (const Eigen::Vector3f& v : f) out.write(reinterpret_cast<const char*>(v.data()), 12);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
  return path;
}

/// Two triangles of a unit square in the z = 0 plane (an open surface).
Facets unitSquare() {
  return {{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(1, 1, 0)},
          {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 1, 0), Eigen::Vector3f(0, 1, 0)}};
}

std::string meshLine(const std::string& path) {
  return "  - {name: hull, type: mesh, file: '" + path + "'}";
}

TEST(SceneErrors, MeshDeclaringTenMillionTrianglesIsRejectedBeforeParsing) {
  // The header declares 10M triangles but the body holds two: rejected from the header alone.
  const std::string path = writeBinaryStl("huge_declared.stl", unitSquare(), 10000000);
  expectError(baseWith(18, meshLine(path)), 18, "obstacles[3] 'hull'.file",
              "'" + path + "' declares 10000000 triangles, more than the limit of 2000000");
}

TEST(SceneErrors, MeshFileLargerThanTheLimitIsRejectedBeforeParsing) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "aquanav_test_mesh";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "huge.obj").string();
  { std::ofstream(path) << "v 0 0 0\n"; }
  std::filesystem::resize_file(path, (std::uintmax_t{1} << 30) + 1);  // sparse: no disk used
  expectError(baseWith(18, meshLine(path)), 18, "obstacles[3] 'hull'.file",
              "bytes, more than the limit of 1073741824");
  std::filesystem::remove(path);
}

TEST(SceneErrors, MeshWithNonFiniteOrFarVertexIsRejected) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const float bad : {nan, inf, -inf}) {
    Facets f = unitSquare();
    f[1][2].x() = bad;
    const std::string path = writeBinaryStl("non_finite.stl", f);
    expectError(baseWith(18, meshLine(path)), 18, "obstacles[3] 'hull'.file",
                "'" + path + "' contains a non-finite vertex");
  }
  Facets far = unitSquare();
  far[0][1].y() = 2.0e7f;
  const std::string path = writeBinaryStl("far.stl", far);
  expectError(baseWith(18, meshLine(path)), 18, "obstacles[3] 'hull'.file",
              "has a vertex farther than 1000000 m");
}

TEST(SceneErrors, DegenerateMeshTrianglesAreDroppedAndAllDegenerateIsAnError) {
  Facets f = unitSquare();
  f.push_back({Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(1, 0, 0)});
  f.push_back({Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 1, 1), Eigen::Vector3f(2, 2, 2)});
  const Scene s = parseScene(baseWith(18, meshLine(writeBinaryStl("some_degenerate.stl", f))),
                             kLabel);
  EXPECT_EQ(s.obstacles[3].mesh_triangles.size(), 2u) << "the two zero-area triangles dropped";
  const Facets all_bad(f.begin() + 2, f.end());
  const std::string path = writeBinaryStl("all_degenerate.stl", all_bad);
  expectError(baseWith(18, meshLine(path)), 18, "obstacles[3] 'hull'.file",
              "'" + path + "' contains only degenerate (zero-area) triangles");
}

TEST(SceneParse, OpenAndFlippedMeshesLoadAsSurfaces) {
  // Not closed: an open square plate is a valid surface obstacle (a seabed is one).
  const Scene open = parseScene(baseWith(18, meshLine(writeBinaryStl("open.stl", unitSquare()))),
                                kLabel);
  EXPECT_EQ(open.obstacles[3].mesh_triangles.size(), 2u);
  // Flipped normals (reversed winding) keep every triangle: normals are not used.
  Facets flipped = unitSquare();
  for (auto& t : flipped) std::swap(t[1], t[2]);
  const Scene s = parseScene(baseWith(18, meshLine(writeBinaryStl("flipped.stl", flipped))),
                             kLabel);
  EXPECT_EQ(s.obstacles[3].mesh_triangles.size(), 2u);
  EXPECT_EQ(s.obstacles[3].mesh_vertices_obstacle.size(), 4u);
}

TEST(SceneErrors, BadCloudFiles) {
  expectError(baseWith(19, "  - {type: cloud, file: missing.pcd}"), 19, "obstacles[4].file",
              "does not exist");
  expectError(baseWith(19, "  - {type: cloud, file: cloud_nan.pcd}"), 19, "obstacles[4].file",
              "no finite point");
  expectError(baseWith(19, "  - {type: cloud, file: garbage.stl}"), 19, "obstacles[4].file",
              "unsupported cloud format");
  // PCL reads this header-only garbage as an empty cloud (or fails): either way an error.
  const std::string msg = errorOf(baseWith(19, "  - {type: cloud, file: garbage.pcd}"));
  EXPECT_EQ(msg.rfind(kLabel + ":19: obstacles[4].file: ", 0), 0u) << msg;
  EXPECT_TRUE(msg.find("contains no points") != std::string::npos ||
              msg.find("cannot read cloud file") != std::string::npos) << msg;
}

TEST(SceneErrors, StartGoalOutsideBounds) {
  expectError(baseWith(12, "start: {position: [-6.0, 0.0, -2.0]}"), 12, "start.position",
              "outside bounds (x = -6");
  expectError(baseWith(13, "goal:  {position: [10.0, 0.0, -7]}"), 13, "goal.position",
              "outside bounds (z = -7");
}

TEST(SceneErrors, StartGoalBodyAboveSurface) {
  // surface_z 0.5, body height 0.2: level at z = 0.45 sticks out by 0.05.
  expectError(baseWith(12, "start: {position: [0.0, 0.0, 0.45]}"), 12, "start",
              "rises above the surface");
  // Level at z = 0.2 fits (top 0.3), but pitched 90 deg the 0.7 m length is vertical (top 0.55).
  EXPECT_NO_THROW(parseScene(baseWith(12, "start: {position: [0.0, 0.0, 0.2]}"), kLabel));
  expectError(baseWith(12, "start: {position: [0.0, 0.0, 0.2], rpy_deg: [0, 90, 0]}"), 12, "start",
              "rises above the surface");
  expectError(baseWith(13, "goal:  {position: [10.0, 0.0, 0.3], rpy_deg: [90, 0, 0]}"), 13, "goal",
              "rises above the surface");
  // Free-attitude goal: fits iff it fits in the flattest attitude (half of 0.2 m).
  EXPECT_NO_THROW(parseScene(baseWith(13, "goal:  {position: [10.0, 0.0, 0.39]}"), kLabel));
  expectError(baseWith(13, "goal:  {position: [10.0, 0.0, 0.45]}"), 13, "goal", "surface");
}

TEST(SceneErrors, FloorAboveSurfaceOrOutsideBounds) {
  expectError(baseWith(4, "floor_z: 0.5"), 4, "floor_z", "must be below surface_z");
  expectError(baseWith(4, "floor_z: -7.0"), 4, "floor_z", "must lie within bounds z");
}

TEST(SceneErrors, PlannerValuesMustBeScalars) {
  expectError(baseWith(11, "  d_min: [1, 2]"), 11, "planner.d_min", "expected a single value");
  expectError(baseWith(11, "  d_min:"), 11, "planner.d_min", "expected a single value");
}

TEST(SceneErrors, MoverErrors) {
  const std::string pre = "  - {name: diver, type: sphere, radius: 0.3, ";
  expectError(baseWith(21, pre + "waypoints: [[0, 3, -2]], speed: 0.5}"), 21,
              "movers[0] 'diver'.waypoints", "at least 2 waypoints");
  expectError(baseWith(21, pre + "waypoints: [[0, 3, -2], [1, 2]], speed: 0.5}"), 21,
              "movers[0] 'diver'.waypoints[1]", "expected 3 numbers");
  expectError(baseWith(21, pre + "waypoints: [[0, 3, -2], [1, 2, 3]], speed: 0}"), 21,
              "movers[0] 'diver'.speed", "must be > 0");
  expectError(baseWith(21, pre + "waypoints: [[0, 3, -2], [1, 2, 3]], speed: 1, start_time: -1}"),
              21, "movers[0] 'diver'.start_time", "must be >= 0");
  expectError(baseWith(21, pre + "waypoints: [[0, 3, -2], [1, 2, 3]]}"), 21,
              "movers[0] 'diver'.speed", "missing required field");
  expectError(baseWith(21, pre + "size: [1, 1, 1], waypoints: [[0, 3, -2], [1, 2, 3]], speed: 1}"),
              21, "movers[0] 'diver'.size", "unknown key for a sphere mover");
  expectError(baseWith(21, "  - {type: mesh, file: cube.stl, waypoints: [[0, 3, -2], [1, 2, 3]], speed: 1}"),
              21, "movers[0].type", "unknown mover type 'mesh'");
}

TEST(SceneErrors, MissingSceneFile) {
  try {
    loadScene("/nonexistent/dir/scene.yaml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("/nonexistent/dir/scene.yaml: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  }
}

// ------------------------------------------------------------------ rotations and movers

TEST(Rotation, FixedAxisOrder) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): for roll = yaw = 90 deg the body y axis maps to map z
  // (Rx first: y -> z, then Rz leaves z). The opposite order would map y to -x.
  const Eigen::Matrix3d R = rotationFromRpy(90 * kDeg, 0, 90 * kDeg);
  EXPECT_TRUE((R * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // Pitch 90 deg turns the body x axis to point down.
  EXPECT_TRUE((rotationFromRpy(0, 90 * kDeg, 0) * Eigen::Vector3d::UnitX())
                  .isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(Rotation, RoundTripAndGimbalLock) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI + 1e-3, M_PI - 1e-3);
  std::uniform_real_distribution<double> pitch(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d rpy(angle(rng), pitch(rng), angle(rng));
    const Eigen::Vector3d back = rpyFromRotation(rotationFromRpy(rpy.x(), rpy.y(), rpy.z()));
    EXPECT_TRUE(back.isApprox(rpy, 1e-9)) << rpy.transpose() << " -> " << back.transpose();
  }
  for (double p : {M_PI / 2, -M_PI / 2}) {
    const Eigen::Matrix3d R = rotationFromRpy(0.3, p, -1.1);
    const Eigen::Vector3d rpy = rpyFromRotation(R);
    EXPECT_NEAR(rpy.y(), p, 1e-9);
    EXPECT_TRUE(rotationFromRpy(rpy.x(), rpy.y(), rpy.z()).isApprox(R, 1e-9));
  }
}

TEST(Mover, PositionAlongPolyline) {
  Mover m;
  m.waypoints_map = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 0, 0), Eigen::Vector3d(4, 3, 0)};
  m.speed_mps = 1.0;
  m.start_time_s = 1.0;
  EXPECT_TRUE(moverPositionAt(m, 0.0).isApprox(Eigen::Vector3d(0, 0, 0))) << "waits before start";
  EXPECT_TRUE(moverPositionAt(m, 3.0).isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_TRUE(moverPositionAt(m, 6.0).isApprox(Eigen::Vector3d(4, 1, 0)));
  EXPECT_TRUE(moverPositionAt(m, 100.0).isApprox(Eigen::Vector3d(4, 3, 0))) << "stops at the end";
  m.loop = true;  // closed polyline of length 4 + 3 + 5 = 12 m
  // 9.5 m along: 2.5 m into the closing segment (4, 3) -> (0, 0), direction (-0.8, -0.6).
  EXPECT_TRUE(moverPositionAt(m, 1.0 + 9.5).isApprox(Eigen::Vector3d(2.0, 1.5, 0)))
      << "travels the closing segment back to the first waypoint";
  EXPECT_TRUE(moverPositionAt(m, 1.0 + 12.0 + 2.0).isApprox(Eigen::Vector3d(2, 0, 0)));
}

// ------------------------------------------------------------------ bundled scenes

/// Lower bound [m] of the distance from point p to an obstacle (exact for spheres and boxes,
/// capsule bound for cylinders, nearest triangle bounding box for meshes, nearest point for
/// clouds).
double distanceLowerBound(const Obstacle& ob, const Eigen::Vector3d& p_map) {
  const Eigen::Vector3d p = ob.T_map_obstacle.inverse() * p_map;
  auto boxDistance = [](const Eigen::Vector3d& q, const Eigen::Vector3d& lo,
                        const Eigen::Vector3d& hi) {
    return (q.cwiseMax(lo).cwiseMin(hi) - q).norm();
  };
  switch (ob.type) {
    case Obstacle::Type::Sphere:
      return p.norm() - ob.radius_m;
    case Obstacle::Type::Box:
      return boxDistance(p, -0.5 * ob.box_size_m, 0.5 * ob.box_size_m);
    case Obstacle::Type::Cylinder: {
      const double z = std::clamp(p.z(), -0.5 * ob.length_m, 0.5 * ob.length_m);
      return (p - Eigen::Vector3d(0, 0, z)).norm() - ob.radius_m;
    }
    case Obstacle::Type::Mesh: {
      double d = 1e9;
      for (const Eigen::Vector3i& t : ob.mesh_triangles) {
        Eigen::AlignedBox3d box;
        for (int k = 0; k < 3; ++k) box.extend(ob.mesh_vertices_obstacle[t[k]]);
        d = std::min(d, boxDistance(p, box.min(), box.max()));
      }
      return d;
    }
    case Obstacle::Type::Cloud: {
      double d = 1e9;
      for (const Eigen::Vector3d& q : ob.cloud_points_map) d = std::min(d, (q - p_map).norm());
      return d;
    }
  }
  return 0.0;
}

/// Every scene under scenes/, subdirectories (scenes/dynamic/) included.
std::vector<std::string> bundledScenes() {
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(AQUANAV_SCENES_DIR)) {
    if (entry.path().extension() == ".yaml") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(BundledScenes, AllExpectedScenesExist) {
  std::vector<std::string> names;
  for (const std::string& p : bundledScenes()) names.push_back(std::filesystem::path(p).stem());
  for (const char* expected : {"window", "cluttered", "pool_a", "pool_b", "pool_c", "pool_d",
                               "pool_online_two_cylinders", "wreck", "pool_diver",
                               "terrain_fault", "terrain_wreck", "forest", "survey_line",
                               "mixed_site"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
}

TEST(BundledScenes, ParseAndQueryIsWellClear) {
  const std::vector<std::string> paths = bundledScenes();
  ASSERT_FALSE(paths.empty());
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    Scene s;
    ASSERT_NO_THROW(s = loadScene(path));
    EXPECT_EQ(s.name, std::filesystem::path(path).stem().string()) << "name matches the file";
    const double d_min =
        s.planner_params.count("d_min") ? std::stod(s.planner_params.at("d_min")) : 0.6;
    const double dist = (s.goal.position_map - s.start.position_map).norm();
    // scenes/large/ holds the real-scale sites (40 m forest to 200 m survey line).
    const bool large = std::filesystem::path(path).parent_path().filename() == "large";
    EXPECT_GE(dist, large ? 40.0 : 10.0);
    EXPECT_LE(dist, large ? 260.0 : 40.0);
    const double body_radius = 0.5 * s.vehicle_size_m.norm();
    for (const QueryPose* pose : {&s.start, &s.goal}) {
      const Eigen::Matrix3d R = pose->orientation_map.value_or(Eigen::Quaterniond::Identity())
                                    .toRotationMatrix();
      const double half_z = R.row(2).cwiseAbs().dot(0.5 * s.vehicle_size_m);
      EXPECT_LE(pose->position_map.z() + half_z, s.surface_z - d_min) << "d_min below the surface";
      if (s.floor_z) {
        EXPECT_GE(pose->position_map.z() - half_z, *s.floor_z + d_min) << "d_min above the floor";
      }
      for (const Obstacle& ob : s.obstacles) {
        EXPECT_GE(distanceLowerBound(ob, pose->position_map) - body_radius, d_min)
            << ob.name << " too close to the query pose at line " << pose->line;
      }
    }
  }
}

TEST(BundledScenes, DiverCrossesTheRoute) {
  const Scene s = loadScene(std::string(AQUANAV_SCENES_DIR) + "/dynamic/pool_diver.yaml");
  ASSERT_EQ(s.movers.size(), 1u);
  const Mover& diver = s.movers[0];
  // Somewhere along its loop the diver is on the start-goal line (y = 0) ...
  double min_abs_y = 1e9;
  for (double t = 0.0; t < 100.0; t += 0.5) {
    min_abs_y = std::min(min_abs_y, std::abs(moverPositionAt(diver, t).y()));
  }
  EXPECT_LT(min_abs_y, 0.2);
  // ... but not while waiting at its first waypoint, well clear of start and goal.
  for (const QueryPose* pose : {&s.start, &s.goal}) {
    EXPECT_GT((moverPositionAt(diver, 0.0) - pose->position_map).norm(), 3.0);
  }
}

TEST(BundledScenes, WindowStraightLineIsBlocked) {
  const Scene s = loadScene(std::string(AQUANAV_SCENES_DIR) + "/window.yaml");
  EXPECT_EQ(s.planner_params.at("d_min"), "1.0");
  bool blocked = false;
  for (int i = 0; i <= 1000 && !blocked; ++i) {
    const Eigen::Vector3d p =
        s.start.position_map + (i / 1000.0) * (s.goal.position_map - s.start.position_map);
    for (const Obstacle& ob : s.obstacles) blocked = blocked || distanceLowerBound(ob, p) <= 0.0;
  }
  EXPECT_TRUE(blocked) << "the straight start-goal line must hit the wall";
}

}  // namespace
}  // namespace aquanav
