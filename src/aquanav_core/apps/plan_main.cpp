/**
 * @file plan_main.cpp
 * @brief `aquanav_plan` (behind scripts/plan): plans on a known map (contract: docs/cli.md).
 * stdout carries exactly one JSON object per run and line; everything else goes to stderr.
 * Exit status: 0 every run succeeded, 1 some run failed, 2 bad input.
 */
#include <algorithm>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "aquanav_core/common/log.h"
#include "aquanav_core/planning/ompl_planners.h"
#include "aquanav_core/planning/planner.h"
#include "cli_common.h"

namespace {

using aquanav::cli::InputError;

/// Command-line options with their documented defaults.
struct Options {
  std::string scene_path;
  std::string planner = "aquanav";  ///< the default planner (docs/cli.md)
  long runs = 1;                    ///< number of runs
  long seed = 0;                    ///< seed of run 0; run r uses seed + r
  double time_limit_s = 1.0;        ///< planning time limit per run [s]
  std::vector<aquanav::cli::ParamOverride> params;
  std::string out_path;  ///< "" = no path file
  bool verbose = false;  ///< the core's debug messages on stderr
  bool help = false;
};

void printUsage(std::ostream& os) {
  os << "usage: aquanav_plan SCENE.yaml [--planner NAME] [--runs N] [--seed S] [--time-limit SEC]\n"
        "                    [--param NAME=VALUE ...] [--out PATH.yaml] [--verbose]\n"
        "  --planner NAME     one of:";
  for (const auto& n : aquanav::plannerNames()) os << " " << n;
  os << " (default aquanav)\n"
        "  --runs N           number of runs, N >= 1 (default 1)\n"
        "  --seed S           seed of run 0, run r uses S + r (default 0)\n"
        "  --time-limit SEC   planning time limit per run [s] (default 1)\n"
        "  --param NAME=VALUE planner parameter (repeatable; after the scene's planner: block)\n"
        "  --out PATH.yaml    write the last run's path (docs/cli.md, scripts/plan)\n"
        "  --verbose          the core's debug messages (and OMPL's) on stderr\n"
        "Prints one JSON object per run on stdout. Exit 0: all runs succeeded, 1: some failed,\n"
        "2: bad input.\n"
        "Planner parameters (name type default [unit]: meaning (allowed values)):\n";
  aquanav::cli::printParamTable(os, aquanav::plannerParamInfo());
}

Options parseArgs(int argc, char** argv) {
  Options o;
  auto value = [&](int& i, const std::string& option) -> std::string {
    if (i + 1 >= argc) throw InputError(option + ": missing value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--planner") {
      o.planner = value(i, a);
    } else if (a == "--runs") {
      o.runs = aquanav::cli::parseInteger(a, value(i, a));
      if (o.runs < 1) throw InputError("--runs: must be >= 1");
    } else if (a == "--seed") {
      o.seed = aquanav::cli::parseInteger(a, value(i, a));
      if (o.seed < 0) throw InputError("--seed: must be >= 0");
    } else if (a == "--time-limit") {
      o.time_limit_s = aquanav::cli::parseDouble(a, value(i, a));
      if (o.time_limit_s <= 0) throw InputError("--time-limit: must be > 0");
    } else if (a == "--param") {
      o.params.push_back(aquanav::cli::parseParamOverride(value(i, a)));
    } else if (a == "--out") {
      o.out_path = value(i, a);
    } else if (a == "--verbose") {
      o.verbose = true;
    } else if (a.size() > 1 && a[0] == '-') {
      throw InputError("unknown option '" + a + "' (see --help)");
    } else if (o.scene_path.empty()) {
      o.scene_path = a;
    } else {
      throw InputError("unexpected argument '" + a + "' (one scene file only)");
    }
  }
  if (!o.help && o.scene_path.empty()) throw InputError("missing SCENE.yaml (see --help)");
  const auto names = aquanav::plannerNames();
  if (std::find(names.begin(), names.end(), o.planner) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw InputError("--planner: unknown planner '" + o.planner + "' (known: " + known + ")");
  }
  return o;
}

int run(int argc, char** argv) {
  const Options o = parseArgs(argc, argv);
  if (o.help) {
    printUsage(std::cout);
    return 0;
  }
  if (o.verbose) aquanav::useStderrLogSink(aquanav::LogLevel::Debug);
  aquanav::setOmplGlobalSeed(static_cast<unsigned long>(o.seed));
  const aquanav::cli::Problem problem = aquanav::cli::loadProblem(o.scene_path, o.params);
  std::ofstream out_file;
  if (!o.out_path.empty()) {
    out_file.open(o.out_path);
    if (!out_file) throw InputError("--out: cannot write '" + o.out_path + "'");
  }
  std::unique_ptr<aquanav::Planner> planner;
  try {
    planner = aquanav::makePlanner(o.planner, problem.context, problem.config);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--planner: ") + e.what());
  }

  const aquanav::Scene& scene = *problem.scene;
  bool all_succeeded = true;
  aquanav::PlanResult last;
  for (long r = 0; r < o.runs; ++r) {
    const aquanav::PlanRequest request = aquanav::cli::makeRequest(
        scene, o.time_limit_s, static_cast<unsigned long>(o.seed + r));
    aquanav::PlanResult result = planner->plan(request);
    if (aquanav::cli::isNotImplemented(result)) {
      throw InputError("planner '" + o.planner + "': " + aquanav::cli::kNotImplementedReason);
    }
    std::cout << aquanav::cli::runJsonLine(scene.name, o.planner, static_cast<int>(r), result,
                                           problem.config.d_min)
              << std::endl;
    std::cerr << "aquanav_plan: " << scene.name << " " << o.planner << " run " << r << ": "
              << (result.success ? "success" : "FAILED (" + result.reason + ")") << ", "
              << result.time_ms << " ms\n";
    all_succeeded = all_succeeded && result.success;
    last = std::move(result);
  }
  if (out_file.is_open()) {
    if (last.waypoints_map.empty()) {
      std::cerr << "aquanav_plan: last run found no path; " << o.out_path
                << " has no waypoints\n";
    }
    out_file << aquanav::cli::pathYaml(scene.name, o.planner, last.waypoints_map);
    out_file.close();
    if (!out_file) throw InputError("--out: cannot write '" + o.out_path + "'");
  }
  return all_succeeded ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) { return aquanav::cli::runMain("aquanav_plan", run, argc, argv); }
