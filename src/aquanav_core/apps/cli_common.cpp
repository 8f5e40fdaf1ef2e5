#include "cli_common.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/mapping/convex_hull_map.h"

namespace aquanav {
namespace cli {

Problem loadProblem(const std::string& scene_path, const std::vector<ParamOverride>& params) {
  Scene scene;
  try {
    scene = loadScene(scene_path);
  } catch (const SceneError& e) {
    throw InputError(e.what());
  } catch (const std::exception& e) {  // e.g. a library error while reading a mesh
    throw InputError(scene_path + ": " + e.what());
  }
  // Cloud obstacles: convex polytopes by the online map's pipeline (polytopesFromPoints), so a
  // cloud in a scene file is handled exactly like the map the vehicle builds.
  std::vector<ConvexPolytope> cloud_polytopes;
  for (const auto& obstacle : scene.obstacles) {
    if (obstacle.type != Obstacle::Type::Cloud) continue;
    std::vector<ConvexPolytope> hulls;
    try {
      hulls = polytopesFromPoints(obstacle.cloud_points_map, ConvexHullMapConfig{});
    } catch (const std::exception& e) {
      throw InputError(scene_path + ": obstacle '" + obstacle.name + "': " + e.what());
    }
    if (hulls.empty()) {
      throw InputError(scene_path + ": obstacle '" + obstacle.name +
                       "': cloud gives no obstacle (too few finite points)");
    }
    for (size_t i = 0; i < hulls.size(); ++i) {
      hulls[i].name = obstacle.name + "/hull" + std::to_string(i);
      cloud_polytopes.push_back(std::move(hulls[i]));
    }
  }

  Problem problem;
  for (const auto& [name, value] : scene.planner_params) {
    try {
      setPlannerParam(problem.config, name, value);
    } catch (const std::invalid_argument& e) {
      throw InputError(scene_path + ": planner: " + e.what());
    }
  }
  for (const auto& [name, value] : params) {
    try {
      setPlannerParam(problem.config, name, value);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--param: ") + e.what());
    }
  }

  auto scene_ptr = std::make_shared<const Scene>(std::move(scene));
  std::shared_ptr<const CollisionWorld> world;
  std::shared_ptr<const PathValidator> validator;
  try {
    auto mutable_world = std::make_shared<CollisionWorld>(*scene_ptr);
    if (!cloud_polytopes.empty()) mutable_world->addPolytopes(cloud_polytopes);
    world = mutable_world;
    validator = std::make_shared<const PathValidator>(*scene_ptr, PathValidatorConfig{},
                                                      cloud_polytopes);
  } catch (const std::exception& e) {
    throw InputError(scene_path + ": " + e.what());
  }
  const std::string query_problem = checkQuery(*scene_ptr, *world);
  if (!query_problem.empty()) throw InputError(scene_path + ": " + query_problem);
  const std::string clearance_warning =
      checkQueryClearance(*scene_ptr, *world, problem.config.d_min);
  if (!clearance_warning.empty()) {
    std::cerr << "warning: " << scene_path << ": " << clearance_warning << "\n";
  }

  problem.scene = scene_ptr;
  problem.context.scene = scene_ptr;
  problem.context.world = world;
  problem.context.validator = validator;
  return problem;
}

PlanRequest makeRequest(const Scene& scene, double time_limit_s, unsigned long seed) {
  PlanRequest request;
  request.start_map = Eigen::Isometry3d::Identity();
  request.start_map.translation() = scene.start.position_map;
  if (scene.start.orientation_map) {
    request.start_map.linear() = scene.start.orientation_map->normalized().toRotationMatrix();
  }
  request.goal_position_map = scene.goal.position_map;
  request.goal_orientation_map = scene.goal.orientation_map;
  request.time_limit_s = time_limit_s;
  request.seed = seed;
  return request;
}

bool isNotImplemented(const PlanResult& result) {
  return !result.success && result.reason == kNotImplementedReason;
}

double parseDouble(const std::string& option, const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw InputError(option + ": '" + text + "' is not a finite number");
  }
  return v;
}

long parseInteger(const std::string& option, const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(begin, &end, 10);
  if (text.empty() || end != begin + text.size() || errno == ERANGE) {
    throw InputError(option + ": '" + text + "' is not an integer");
  }
  return v;
}

ParamOverride parseParamOverride(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--param: '" + text + "' is not NAME=VALUE");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

namespace {
/// Finite numbers as numbers, anything else as null (JSON has no inf/NaN).
nlohmann::ordered_json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}
}  // namespace

std::string runJsonLine(const std::string& scene_name, const std::string& planner, int run,
                        const PlanResult& result, double d_min_m) {
  nlohmann::ordered_json j;
  j["scene"] = scene_name;
  j["planner"] = planner;
  j["run"] = run;
  j["success"] = result.success;
  j["time_ms"] = number(result.time_ms);
  j["path_length_m"] = number(result.path_length_m);
  j["min_clearance_m"] =
      result.waypoints_map.empty() ? nlohmann::ordered_json(nullptr) : number(result.min_clearance_m);
  j["d_min_m"] = number(d_min_m);
  j["waypoints"] = result.waypoints_map.size();
  j["corrections"] = result.corrections;
  j["reason"] = result.reason;
  // Invalid UTF-8 (e.g. from a file name in a reason) is replaced rather than thrown on.
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

std::string pathYaml(const std::string& scene_name, const std::string& planner,
                     const std::vector<Eigen::Isometry3d>& waypoints_map) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap;
  out << YAML::Key << "scene" << YAML::Value << scene_name;
  out << YAML::Key << "planner" << YAML::Value << planner;
  out << YAML::Key << "frame" << YAML::Value << "map";
  out << YAML::Key << "waypoints" << YAML::Value << YAML::BeginSeq;
  for (const auto& T : waypoints_map) {
    Eigen::Quaterniond q(T.linear());
    q.normalize();
    if (q.w() < 0) q.coeffs() *= -1.0;
    const Eigen::Vector3d p = T.translation();
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.x()
        << p.y() << p.z() << YAML::EndSeq;
    out << YAML::Key << "orientation_xyzw" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << q.x() << q.y() << q.z() << q.w() << YAML::EndSeq;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

double median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

int runMain(const char* tool, int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const InputError& e) {
    std::cerr << tool << ": " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << tool << ": internal error: " << e.what() << std::endl;
    return 2;
  }
}

void printParamTable(std::ostream& out, const std::vector<ParamInfo>& params) {
  for (const auto& p : params) {
    out << "  " << p.name << " " << p.type << " " << p.default_value;
    if (!p.unit.empty()) out << " [" << p.unit << "]";
    out << ": " << p.doc;
    if (!p.range.empty()) out << " (allowed: " << p.range << ")";
    out << "\n";
  }
}

}  // namespace cli
}  // namespace aquanav
