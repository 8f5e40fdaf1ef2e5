/**
 * @file cli_common.h
 * @brief Shared by `aquanav_plan` and `aquanav_bench` (docs/cli.md): loading
 * a scene into a planning problem, strict parsing of option values, the JSON result line and
 * the path YAML. Every input problem is reported as a cli::InputError whose message is one line
 * naming the file or option; the tools turn it into exit status 2.
 */
#pragma once

#include <memory>
#include <ostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "aquanav_core/planning/planner.h"
#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {
namespace cli {

/// Bad input (scene, option, parameter): one-line message, exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/**
 * @brief The tools' main(): runs `run`, maps InputError to "TOOL: message" and exit status 2, any
 * other exception to "TOOL: internal error: message" and exit status 2 (never a crash).
 */
int runMain(const char* tool, int (*run)(int, char**), int argc, char** argv);

/// Reason a placeholder planner answers with; such planners are "not supported" by the tools.
constexpr const char* kNotImplementedReason = "not implemented yet";

/// A scene ready to plan in: the scene, its collision world, validator and planner parameters.
struct Problem {
  std::shared_ptr<const Scene> scene;
  PlanningContext context;
  /// Defaults, then the scene's `planner:` overrides, then `--param` overrides.
  PlannerConfig config;
};

/// One `--param NAME=VALUE`.
using ParamOverride = std::pair<std::string, std::string>;

/**
 * @brief Loads a scene file and builds everything a planner needs. Order: loadScene (strict
 * format), scene `planner:` overrides, then `params` (command line wins), cloud obstacles to
 * convex polytopes (polytopesFromPoints, the online map's pipeline), collision world and
 * validator, then checkQuery (start/goal in collision, out of bounds, above the surface; exit 2)
 * and checkQueryClearance (start/goal closer than d_min: a warning on stderr).
 * @throws InputError with a one-line message naming the file (and field/obstacle where known).
 */
Problem loadProblem(const std::string& scene_path, const std::vector<ParamOverride>& params);

/// The scene's query as a request: start pose, goal position, goal attitude if given.
PlanRequest makeRequest(const Scene& scene, double time_limit_s, unsigned long seed);

/// True iff the planner is a placeholder (answered kNotImplementedReason).
bool isNotImplemented(const PlanResult& result);

/// Strict number parsing of an option value: the whole text must be a finite number / integer.
/// @throws InputError "OPTION: 'TEXT' is not a ...".
double parseDouble(const std::string& option, const std::string& text);
long parseInteger(const std::string& option, const std::string& text);
/// Splits "NAME=VALUE". @throws InputError when there is no '=' or NAME is empty.
ParamOverride parseParamOverride(const std::string& text);
/// Splits "a,b,c" (empty items dropped).
std::vector<std::string> splitList(const std::string& text);

/// The JSON object of one run, one line, fields in the order of docs/cli.md. Non-finite
/// numbers (e.g. min_clearance_m in an empty world) and min_clearance_m of a run without a path
/// are written as null.
std::string runJsonLine(const std::string& scene_name, const std::string& planner, int run,
                        const PlanResult& result, double d_min_m);

/// The path YAML of docs/cli.md (scene, planner, frame: map, waypoints with
/// position and orientation_xyzw, w >= 0).
std::string pathYaml(const std::string& scene_name, const std::string& planner,
                     const std::vector<Eigen::Isometry3d>& waypoints_map);

/// Median of the values (NaN when empty).
double median(std::vector<double> values);

/// A parameter table for --help, one line per parameter:
/// `  NAME TYPE DEFAULT [UNIT]: MEANING (allowed: RANGE)`, the unit and range only when set
/// (scripts/param_table reads these lines into docs/parameters.md).
void printParamTable(std::ostream& out, const std::vector<ParamInfo>& params);

}  // namespace cli
}  // namespace aquanav
