/**
 * @file scene.cpp
 * @brief Strict scene-file parser (docs/scene-format.md, `movers:` included).
 *
 * Every error is a SceneError with the one-line message "FILE:LINE: FIELD: cause" (LINE from
 * yaml-cpp's Mark, 1-based; omitted when unknown). The parser reads every mapping through a
 * KeyedMap that rejects duplicate and unknown keys, so that a typo never silently drops data.
 */
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <utility>

#include "aquanav_core/scene/scene.h"
#include "scene_io.h"

namespace aquanav {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;  // [rad/deg]

/// Formats a computed number for a message (values read from the file are quoted verbatim).
std::string num(double v) {
  std::ostringstream out;
  out << std::setprecision(6) << v;
  return out.str();
}

std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

/// A scalar as written in the file, shortened for messages.
std::string shown(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  std::string text = oneLine(node.Scalar());
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return node.Tag() == "!" ? "\"" + text + "\"" : text;
}

/// Where errors are reported: the scene file label and the directory for relative paths.
struct Context {
  std::string file_label;
  std::filesystem::path base_dir;

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& field,
                         const std::string& cause) const {
    std::string msg = file_label;
    if (mark.line >= 0) msg += ":" + std::to_string(mark.line + 1);
    msg += ": ";
    if (!field.empty()) msg += field + ": ";
    msg += cause;
    throw SceneError(oneLine(msg));
  }
  /// Reports at the node's line; for an empty (null) mapping value yaml-cpp marks the *next*
  /// token, so the line of its key (registered by KeyedMap) is used instead.
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field,
                         const std::string& cause) const {
    if (node.IsDefined() && node.IsNull()) {
      for (const auto& [value, key_mark] : null_value_key_marks) {
        if (value.is(node)) fail(key_mark, field, cause);
      }
    }
    fail(node.Mark(), field, cause);
  }

  /// Null values of mappings with the mark of their key (see fail()).
  mutable std::vector<std::pair<YAML::Node, YAML::Mark>> null_value_key_marks;
};

std::string joinKeys(const std::vector<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

/**
 * A YAML mapping read strictly: the node must be a mapping with scalar, unique keys.
 * checkKeys() then rejects keys outside an allowed set.
 */
class KeyedMap {
 public:
  KeyedMap(const Context& ctx, const YAML::Node& node, std::string path)
      : ctx_(ctx), node_(node), path_(std::move(path)) {
    if (!node.IsMap()) {
      ctx.fail(node, path_.empty() ? "scene" : path_,
               "expected a mapping {key: value, ...}, got " + shown(node));
    }
    for (YAML::const_iterator it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) ctx.fail(key, path_, "keys must be plain names");
      const std::string name = key.Scalar();
      for (const Entry& e : entries_) {
        if (e.name == name) {
          ctx.fail(key, field(name),
                   "duplicate key (first at line " + std::to_string(e.key.Mark().line + 1) + ")");
        }
      }
      entries_.push_back({name, key, it->second});
      if (it->second.IsNull()) ctx.null_value_key_marks.emplace_back(it->second, key.Mark());
    }
  }

  /// Rejects keys not in `allowed`; `what` names the mapping kind in messages ("a box obstacle").
  void checkKeys(const std::vector<std::string>& allowed, const std::string& what) const {
    for (const Entry& e : entries_) {
      if (std::find(allowed.begin(), allowed.end(), e.name) == allowed.end()) {
        ctx_.fail(e.key, field(e.name),
                  "unknown key for " + what + " (allowed: " + joinKeys(allowed) + ")");
      }
    }
  }

  bool has(const std::string& key) const { return find(key) != nullptr; }
  /// The value of `key`; an undefined node if absent.
  YAML::Node get(const std::string& key) const {
    const Entry* e = find(key);
    return e ? e->value : YAML::Node(YAML::NodeType::Undefined);
  }
  /// The value of a required key; a "missing required field" error on the mapping's line if absent.
  YAML::Node require(const std::string& key) const {
    const Entry* e = find(key);
    if (e == nullptr) ctx_.fail(node_, field(key), "missing required field");
    return e->value;
  }
  std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const YAML::Node& node() const { return node_; }
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    for (const Entry& e : entries_) out.push_back(e.name);
    return out;
  }

 private:
  struct Entry {
    std::string name;
    YAML::Node key;
    YAML::Node value;
  };
  const Entry* find(const std::string& key) const {
    for (const Entry& e : entries_) {
      if (e.name == key) return &e;
    }
    return nullptr;
  }
  const Context& ctx_;
  YAML::Node node_;
  std::string path_;
  std::vector<Entry> entries_;
};

// ------------------------------------------------------------------ typed scalar readers

double readNumber(const Context& ctx, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar() || node.Tag() == "!") {  // "!" = quoted scalar: a string, not a number
    ctx.fail(node, field, "expected a number, got " + shown(node));
  }
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value)) {
    ctx.fail(node, field, "expected a finite number, got " + shown(node));
  }
  if (!std::isfinite(value)) ctx.fail(node, field, "must be finite (got " + shown(node) + ")");
  return value;
}

double readPositive(const Context& ctx, const YAML::Node& node, const std::string& field) {
  const double value = readNumber(ctx, node, field);
  if (!(value > 0.0)) ctx.fail(node, field, "must be > 0 (got " + shown(node) + ")");
  return value;
}

std::string readString(const Context& ctx, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) ctx.fail(node, field, "expected a string, got " + shown(node));
  return node.Scalar();
}

bool readBool(const Context& ctx, const YAML::Node& node, const std::string& field) {
  bool value = false;
  if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<bool>::decode(node, value)) {
    ctx.fail(node, field, "expected true or false, got " + shown(node));
  }
  return value;
}

Eigen::Vector3d readVec3(const Context& ctx, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) ctx.fail(node, field, "expected a list [x, y, z], got " + shown(node));
  if (node.size() != 3) {
    ctx.fail(node, field, "expected 3 numbers [x, y, z], got " + std::to_string(node.size()));
  }
  Eigen::Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) {
    v[static_cast<int>(i)] = readNumber(ctx, node[i], field + "[" + std::to_string(i) + "]");
  }
  return v;
}

Eigen::Vector3d readPositiveVec3(const Context& ctx, const YAML::Node& node,
                                 const std::string& field) {
  const Eigen::Vector3d v = readVec3(ctx, node, field);
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(v[static_cast<int>(i)] > 0.0)) {
      ctx.fail(node[i], field + "[" + std::to_string(i) + "]",
               "must be > 0 (got " + shown(node[i]) + ")");
    }
  }
  return v;
}

Eigen::Matrix3d readRpyDeg(const Context& ctx, const YAML::Node& node, const std::string& field) {
  const Eigen::Vector3d rpy_rad = kDegToRad * readVec3(ctx, node, field);
  return rotationFromRpy(rpy_rad.x(), rpy_rad.y(), rpy_rad.z());
}

/// "obstacles[3]" or "obstacles[3] 'pillar'": the prefix of an element's fields in messages.
std::string elementLabel(const std::string& list, std::size_t i, const std::string& name) {
  std::string label = list + "[" + std::to_string(i) + "]";
  if (!name.empty()) label += " '" + name + "'";
  return label;
}

/// Reads the optional `name` before the other keys so that every later message names the element.
std::string readElementName(const Context& ctx, const KeyedMap& map, const std::string& list,
                            std::size_t i) {
  if (!map.has("name")) return "";
  const std::string name =
      readString(ctx, map.get("name"), elementLabel(list, i, "") + ".name");
  if (name.empty()) {
    ctx.fail(map.get("name"), elementLabel(list, i, "") + ".name", "must not be empty");
  }
  return name;
}

/// Size fields of the primitive types (shared by obstacles and movers).
void readPrimitiveSize(const Context& ctx, const KeyedMap& map, Obstacle& ob) {
  switch (ob.type) {
    case Obstacle::Type::Box:
      ob.box_size_m = readPositiveVec3(ctx, map.require("size"), map.field("size"));
      break;
    case Obstacle::Type::Cylinder:
      ob.radius_m = readPositive(ctx, map.require("radius"), map.field("radius"));
      ob.length_m = readPositive(ctx, map.require("length"), map.field("length"));
      break;
    case Obstacle::Type::Sphere:
      ob.radius_m = readPositive(ctx, map.require("radius"), map.field("radius"));
      break;
    default:
      break;
  }
}

std::vector<std::string> withKeys(std::vector<std::string> base,
                                  const std::vector<std::string>& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

/// Keys specific to each obstacle type (besides type, name, position, rpy_deg).
const std::vector<std::string>& typeKeys(Obstacle::Type type) {
  static const std::vector<std::string> box{"size"}, cylinder{"radius", "length"},
      sphere{"radius"}, mesh{"file", "scale"}, cloud{"file"};
  switch (type) {
    case Obstacle::Type::Box: return box;
    case Obstacle::Type::Cylinder: return cylinder;
    case Obstacle::Type::Sphere: return sphere;
    case Obstacle::Type::Mesh: return mesh;
    case Obstacle::Type::Cloud: return cloud;
  }
  return box;
}

std::string resolvePath(const Context& ctx, const std::string& file) {
  std::filesystem::path p(file);
  if (p.is_relative()) p = ctx.base_dir / p;
  return std::filesystem::absolute(p).lexically_normal().string();
}

// ------------------------------------------------------------------ obstacles and movers

Obstacle readObstacle(const Context& ctx, const YAML::Node& node, std::size_t i) {
  const std::string bare = elementLabel("obstacles", i, "");
  const KeyedMap raw(ctx, node, bare);
  const std::string name = readElementName(ctx, raw, "obstacles", i);
  const std::string label = elementLabel("obstacles", i, name);
  const KeyedMap map(ctx, node, label);

  Obstacle ob;
  ob.name = name.empty() ? bare : name;
  ob.line = node.Mark().line + 1;
  const YAML::Node type_node = map.require("type");
  const std::string type = readString(ctx, type_node, map.field("type"));
  if (type == "box") {
    ob.type = Obstacle::Type::Box;
  } else if (type == "cylinder") {
    ob.type = Obstacle::Type::Cylinder;
  } else if (type == "sphere") {
    ob.type = Obstacle::Type::Sphere;
  } else if (type == "mesh") {
    ob.type = Obstacle::Type::Mesh;
  } else if (type == "cloud") {
    ob.type = Obstacle::Type::Cloud;
  } else {
    ctx.fail(type_node, map.field("type"),
             "unknown obstacle type '" + type +
                 "' (expected box, cylinder, sphere, mesh or cloud)");
  }
  map.checkKeys(withKeys({"type", "name", "position", "rpy_deg"}, typeKeys(ob.type)),
                std::string("a ") + type + " obstacle");

  // Primitives need a position; mesh and cloud default to the map origin (their file's frame).
  const bool position_required =
      ob.type != Obstacle::Type::Mesh && ob.type != Obstacle::Type::Cloud;
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();
  if (position_required || map.has("position")) {
    position_map = readVec3(ctx, map.require("position"), map.field("position"));
  }
  Eigen::Matrix3d R_map_obstacle = Eigen::Matrix3d::Identity();
  if (map.has("rpy_deg")) {
    R_map_obstacle = readRpyDeg(ctx, map.get("rpy_deg"), map.field("rpy_deg"));
  }
  ob.T_map_obstacle.linear() = R_map_obstacle;
  ob.T_map_obstacle.translation() = position_map;

  readPrimitiveSize(ctx, map, ob);
  if (ob.type == Obstacle::Type::Mesh || ob.type == Obstacle::Type::Cloud) {
    const YAML::Node file_node = map.require("file");
    const std::string file = readString(ctx, file_node, map.field("file"));
    if (file.empty()) ctx.fail(file_node, map.field("file"), "must not be empty");
    ob.file = resolvePath(ctx, file);
    if (ob.type == Obstacle::Type::Mesh) {
      if (map.has("scale")) ob.scale = readPositive(ctx, map.get("scale"), map.field("scale"));
      try {
        scene_io::TriangleMesh mesh = scene_io::loadMesh(ob.file, ob.scale);
        ob.mesh_vertices_obstacle = std::move(mesh.vertices);
        ob.mesh_triangles = std::move(mesh.triangles);
      } catch (const std::runtime_error& e) {
        ctx.fail(file_node, map.field("file"), e.what());
      }
    } else {
      try {
        for (const Eigen::Vector3d& p : scene_io::loadCloud(ob.file)) {
          ob.cloud_points_map.push_back(ob.T_map_obstacle * p);
        }
      } catch (const std::runtime_error& e) {
        ctx.fail(file_node, map.field("file"), e.what());
      }
    }
  }
  return ob;
}

Mover readMover(const Context& ctx, const YAML::Node& node, std::size_t i) {
  const std::string bare = elementLabel("movers", i, "");
  const KeyedMap raw(ctx, node, bare);
  const std::string name = readElementName(ctx, raw, "movers", i);
  const std::string label = elementLabel("movers", i, name);
  const KeyedMap map(ctx, node, label);

  Mover mover;
  mover.name = name.empty() ? bare : name;
  mover.line = node.Mark().line + 1;
  Obstacle& shape = mover.shape;
  shape.name = mover.name;
  shape.line = mover.line;
  const YAML::Node type_node = map.require("type");
  const std::string type = readString(ctx, type_node, map.field("type"));
  if (type == "box") {
    shape.type = Obstacle::Type::Box;
  } else if (type == "cylinder") {
    shape.type = Obstacle::Type::Cylinder;
  } else if (type == "sphere") {
    shape.type = Obstacle::Type::Sphere;
  } else {
    ctx.fail(type_node, map.field("type"),
             "unknown mover type '" + type + "' (expected sphere, box or cylinder)");
  }
  map.checkKeys(withKeys({"type", "name", "rpy_deg", "waypoints", "speed", "loop", "start_time"},
                         typeKeys(shape.type)),
                std::string("a ") + type + " mover");
  readPrimitiveSize(ctx, map, shape);

  const YAML::Node wps = map.require("waypoints");
  const std::string wps_field = map.field("waypoints");
  if (!wps.IsSequence()) {
    ctx.fail(wps, wps_field, "expected a list of [x, y, z], got " + shown(wps));
  }
  if (wps.size() < 2) {
    ctx.fail(wps, wps_field, "needs at least 2 waypoints, got " + std::to_string(wps.size()));
  }
  for (std::size_t k = 0; k < wps.size(); ++k) {
    mover.waypoints_map.push_back(
        readVec3(ctx, wps[k], wps_field + "[" + std::to_string(k) + "]"));
  }
  mover.speed_mps = readPositive(ctx, map.require("speed"), map.field("speed"));
  if (map.has("loop")) mover.loop = readBool(ctx, map.get("loop"), map.field("loop"));
  if (map.has("start_time")) {
    const YAML::Node t = map.get("start_time");
    mover.start_time_s = readNumber(ctx, t, map.field("start_time"));
    if (mover.start_time_s < 0.0) {
      ctx.fail(t, map.field("start_time"), "must be >= 0 (got " + shown(t) + ")");
    }
  }
  if (map.has("rpy_deg")) {
    shape.T_map_obstacle.linear() = readRpyDeg(ctx, map.get("rpy_deg"), map.field("rpy_deg"));
  }
  shape.T_map_obstacle.translation() = mover.waypoints_map.front();
  return mover;
}

// ------------------------------------------------------------------ query poses and checks

QueryPose readPose(const Context& ctx, const YAML::Node& node, const std::string& field,
                   bool rpy_default_zero) {
  const KeyedMap map(ctx, node, field);
  map.checkKeys({"position", "rpy_deg"}, field);
  QueryPose pose;
  pose.line = node.Mark().line + 1;
  pose.position_map = readVec3(ctx, map.require("position"), map.field("position"));
  if (map.has("rpy_deg")) {
    pose.orientation_map =
        Eigen::Quaterniond(readRpyDeg(ctx, map.get("rpy_deg"), map.field("rpy_deg"))).normalized();
  } else if (rpy_default_zero) {
    pose.orientation_map = Eigen::Quaterniond::Identity();
  }
  return pose;
}

/// Bounds and surface checks of a start or goal pose (collision is checkQuery()'s job).
void checkPose(const Context& ctx, const YAML::Node& node, const std::string& field,
               const QueryPose& pose, const Scene& scene) {
  static const char* kAxis = "xyz";
  for (int a = 0; a < 3; ++a) {
    const double v = pose.position_map[a];
    if (v < scene.bounds.min()[a] || v > scene.bounds.max()[a]) {
      ctx.fail(node, field + ".position",
               std::string("outside bounds (") + kAxis[a] + " = " + num(v) + " not in [" +
                   num(scene.bounds.min()[a]) + ", " + num(scene.bounds.max()[a]) + "])");
    }
  }
  const Eigen::Vector3d half = 0.5 * scene.vehicle_size_m;
  if (pose.orientation_map) {
    // Highest corner of the rotated body box: z + sum_j |R(2,j)| * half_j.
    const Eigen::Matrix3d R = pose.orientation_map->toRotationMatrix();
    const double top_z = pose.position_map.z() + R.row(2).cwiseAbs().dot(half);
    if (top_z > scene.surface_z) {
      ctx.fail(node, field,
               "vehicle body rises above the surface (highest corner z = " + num(top_z) +
                   " > surface_z " + num(scene.surface_z) + ")");
    }
  } else {
    // Free attitude: the body must fit below the surface in its flattest attitude.
    const double top_z = pose.position_map.z() + half.minCoeff();
    if (top_z > scene.surface_z) {
      ctx.fail(node, field,
               "vehicle body cannot be below the surface in any attitude (z + " +
                   num(half.minCoeff()) + " = " + num(top_z) + " > surface_z " +
                   num(scene.surface_z) + ")");
    }
  }
}

Scene parseRoot(const Context& ctx, const YAML::Node& root) {
  if (!root.IsDefined() || root.IsNull()) {
    ctx.fail(YAML::Mark::null_mark(), "",
             "scene is empty (expected a mapping with name, bounds, start, goal, obstacles)");
  }
  const KeyedMap top(ctx, root, "");
  top.checkKeys({"name", "description", "surface_z", "floor_z", "bounds", "vehicle", "planner",
                 "start", "goal", "obstacles", "movers"},
                "a scene");
  Scene scene;
  scene.name = readString(ctx, top.require("name"), "name");
  if (scene.name.empty()) ctx.fail(top.get("name"), "name", "must not be empty");
  if (top.has("description")) {
    scene.description = readString(ctx, top.get("description"), "description");
  }
  if (top.has("surface_z")) scene.surface_z = readNumber(ctx, top.get("surface_z"), "surface_z");

  // Bounds.
  const YAML::Node bounds_node = top.require("bounds");
  const KeyedMap bounds(ctx, bounds_node, "bounds");
  bounds.checkKeys({"min", "max"}, "bounds");
  const Eigen::Vector3d lo = readVec3(ctx, bounds.require("min"), "bounds.min");
  const Eigen::Vector3d hi = readVec3(ctx, bounds.require("max"), "bounds.max");
  for (int a = 0; a < 3; ++a) {
    if (!(lo[a] < hi[a])) {
      ctx.fail(bounds.get("max"), "bounds",
               std::string("min must be < max on every axis (") + "xyz"[a] + ": " + num(lo[a]) +
                   " >= " + num(hi[a]) + ")");
    }
  }
  scene.bounds = Eigen::AlignedBox3d(lo, hi);

  if (top.has("floor_z")) {
    const YAML::Node floor_node = top.get("floor_z");
    const double floor_z = readNumber(ctx, floor_node, "floor_z");
    if (!(floor_z < scene.surface_z)) {
      ctx.fail(floor_node, "floor_z",
               "must be below surface_z (" + num(floor_z) + " >= " + num(scene.surface_z) + ")");
    }
    if (floor_z < lo.z() || floor_z > hi.z()) {
      ctx.fail(floor_node, "floor_z",
               "must lie within bounds z [" + num(lo.z()) + ", " + num(hi.z()) + "] (got " +
                   num(floor_z) + ")");
    }
    scene.floor_z = floor_z;
  }

  if (top.has("vehicle")) {
    const KeyedMap vehicle(ctx, top.get("vehicle"), "vehicle");
    vehicle.checkKeys({"size"}, "vehicle");
    scene.vehicle_size_m = readPositiveVec3(ctx, vehicle.require("size"), "vehicle.size");
  }

  if (top.has("planner")) {
    const YAML::Node planner_node = top.get("planner");
    if (!planner_node.IsNull()) {  // `planner:` with nothing under it = no overrides
      const KeyedMap planner(ctx, planner_node, "planner");
      for (const std::string& key : planner.keys()) {
        const YAML::Node value = planner.get(key);
        if (!value.IsScalar()) {
          ctx.fail(value, planner.field(key), "expected a single value, got " + shown(value));
        }
        scene.planner_params[key] = value.Scalar();
      }
    }
  }

  const YAML::Node start_node = top.require("start");
  scene.start = readPose(ctx, start_node, "start", /*rpy_default_zero=*/true);
  const YAML::Node goal_node = top.require("goal");
  scene.goal = readPose(ctx, goal_node, "goal", /*rpy_default_zero=*/false);

  const YAML::Node obstacles = top.require("obstacles");
  if (!obstacles.IsNull()) {  // `obstacles:` or `obstacles: []` = none
    if (!obstacles.IsSequence()) {
      ctx.fail(obstacles, "obstacles", "expected a list of obstacles, got " + shown(obstacles));
    }
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      scene.obstacles.push_back(readObstacle(ctx, obstacles[i], i));
    }
  }
  if (top.has("movers")) {
    const YAML::Node movers = top.get("movers");
    if (!movers.IsNull()) {
      if (!movers.IsSequence()) {
        ctx.fail(movers, "movers", "expected a list of movers, got " + shown(movers));
      }
      for (std::size_t i = 0; i < movers.size(); ++i) {
        scene.movers.push_back(readMover(ctx, movers[i], i));
      }
    }
  }

  checkPose(ctx, start_node, "start", scene.start, scene);
  checkPose(ctx, goal_node, "goal", scene.goal, scene);
  return scene;
}

/// Counts documents and remembers where the second one starts (events are otherwise ignored).
class DocumentCounter : public YAML::EventHandler {
 public:
  int documents = 0;
  YAML::Mark second_start = YAML::Mark::null_mark();
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents == 2) second_start = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

Scene parseWithContext(const std::string& yaml_text, const Context& ctx) {
  // Not YAML::LoadAll: yaml-cpp 0.7 produces empty documents without end (until bad_alloc) after
  // a stray ',' at the start of a line. Stop at the second document instead.
  YAML::Node root;
  try {
    std::istringstream in(yaml_text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    while (counter.documents < 2 && parser.HandleNextDocument(counter)) {
    }
    if (counter.documents > 1) {
      ctx.fail(counter.second_start, "",
               "unexpected content after the YAML document (a second document or a stray "
               "character; a scene file holds one mapping)");
    }
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    ctx.fail(e.mark, "", "YAML syntax error: " + e.msg);
  }
  try {
    return parseRoot(ctx, root);
  } catch (const SceneError&) {
    throw;
  } catch (const YAML::Exception& e) {  // defensive: a yaml-cpp call we did not anticipate
    ctx.fail(e.mark, "", "invalid YAML: " + e.msg);
  } catch (const std::exception& e) {  // e.g. std::filesystem errors on odd paths
    ctx.fail(YAML::Mark::null_mark(), "", e.what());
  }
}

}  // namespace

const char* obstacleTypeName(Obstacle::Type type) {
  switch (type) {
    case Obstacle::Type::Box: return "box";
    case Obstacle::Type::Cylinder: return "cylinder";
    case Obstacle::Type::Sphere: return "sphere";
    case Obstacle::Type::Mesh: return "mesh";
    case Obstacle::Type::Cloud: return "cloud";
  }
  return "unknown";
}

Eigen::Vector3d moverPositionAt(const Mover& mover, double t_s) {
  const std::vector<Eigen::Vector3d>& wps = mover.waypoints_map;
  if (wps.empty()) return mover.shape.T_map_obstacle.translation();
  std::vector<Eigen::Vector3d> polyline = wps;
  if (mover.loop && wps.size() > 1) polyline.push_back(wps.front());
  double total_m = 0.0;
  for (std::size_t k = 1; k < polyline.size(); ++k) {
    total_m += (polyline[k] - polyline[k - 1]).norm();
  }
  double s_m = std::max(0.0, t_s - mover.start_time_s) * mover.speed_mps;
  if (total_m <= 0.0 || !std::isfinite(s_m)) return polyline.front();
  if (mover.loop) {
    s_m = std::fmod(s_m, total_m);
  } else if (s_m >= total_m) {
    return polyline.back();
  }
  for (std::size_t k = 1; k < polyline.size(); ++k) {
    const double seg_m = (polyline[k] - polyline[k - 1]).norm();
    if (s_m <= seg_m && seg_m > 0.0) {
      return polyline[k - 1] + (s_m / seg_m) * (polyline[k] - polyline[k - 1]);
    }
    s_m -= seg_m;
  }
  return polyline.back();
}

Scene parseScene(const std::string& yaml_text, const std::string& file_label) {
  Context ctx;
  ctx.file_label = file_label;
  ctx.base_dir = std::filesystem::path(file_label).parent_path();
  Scene scene = parseWithContext(yaml_text, ctx);
  scene.file = file_label;
  return scene;
}

Scene loadScene(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw SceneError(path + ": is a directory, expected a scene file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open scene file (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  Context ctx;
  ctx.file_label = path;
  ctx.base_dir = std::filesystem::path(path).parent_path();
  Scene scene = parseWithContext(text.str(), ctx);
  scene.file = std::filesystem::absolute(path).lexically_normal().string();
  return scene;
}

}  // namespace aquanav
