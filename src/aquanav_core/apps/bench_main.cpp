/**
 * @file bench_main.cpp
 * @brief `aquanav_bench` (behind scripts/bench): every planner on every scene of a directory,
 * docs/cli.md. Runs go through OMPL's own ompl::tools::Benchmark, which writes one
 * log per scene (DIR/<scene name>.log, one experiment) that `ompl_benchmark_statistics` turns
 * into a Planner Arena database. Each aquanav::Planner (made by makePlanner, i.e. exactly what
 * `aquanav_plan --planner NAME` runs) is wrapped in an ompl::base::Planner adapter:
 *  - run r uses seed r (the same as `aquanav_plan --seed r`);
 *  - "solved" is our success (a path that passed the independent PathValidator); only such
 *    paths are handed to OMPL, so the standard solution fields describe validated paths;
 *  - "time" is overwritten with our planning time (set-up and validation excluded, as time_ms
 *    of aquanav_plan); extra run fields "min clearance REAL", "corrections INTEGER",
 *    "path length REAL" (position polyline) and "waypoints INTEGER";
 *  - OMPL's own simplification is off (req.simplify = false): the baselines simplify inside.
 * Placeholder planners (reason "not implemented yet") are reported in the table and left out of
 * the logs. The table goes to stdout, progress to stderr.
 * Exit status: 0, or 2 on bad input (options; a scene that cannot be loaded is reported, skipped,
 * and makes the exit status 2 after the other scenes ran).
 */
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "aquanav_core/common/log.h"
#include "aquanav_core/planning/ompl_planners.h"
#include "aquanav_core/planning/planner.h"
#include "cli_common.h"

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace fs = std::filesystem;
using aquanav::cli::InputError;

/// Command-line options with their documented defaults (docs/cli.md, scripts/bench).
struct Options {
  std::string scenes_dir = "scenes";       ///< relative to the current directory
  std::vector<std::string> planners;       ///< empty = every planner (plannerNames())
  long runs = 10;                          ///< runs per planner and scene
  double time_limit_s = 1.0;               ///< planning time limit per run [s]
  std::string log_dir = "bench-results";   ///< one OMPL log per scene
  bool verbose = false;                    ///< the core's debug messages on stderr
  bool help = false;
};

void printUsage(std::ostream& os) {
  os << "usage: aquanav_bench [--scenes DIR] [--planners a,b,...] [--runs N] [--time-limit SEC]\n"
        "                     [--log-dir DIR] [--verbose]\n"
        "  --scenes DIR       directory of scene files *.yaml (default scenes/)\n"
        "  --planners LIST    comma-separated, default every planner:";
  for (const auto& n : aquanav::plannerNames()) os << " " << n;
  os << "\n"
        "  --runs N           runs per planner and scene (default 10)\n"
        "  --time-limit SEC   planning time limit per run [s] (default 1)\n"
        "  --log-dir DIR      OMPL benchmark logs DIR/<scene>.log (default bench-results/);\n"
        "                     ompl_benchmark_statistics DIR/*.log -d DB makes a Planner Arena DB\n"
        "  --verbose          the core's debug messages (and OMPL's) on stderr\n";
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
    } else if (a == "--scenes") {
      o.scenes_dir = value(i, a);
    } else if (a == "--planners") {
      o.planners = aquanav::cli::splitList(value(i, a));
      if (o.planners.empty()) throw InputError("--planners: empty list");
    } else if (a == "--runs") {
      o.runs = aquanav::cli::parseInteger(a, value(i, a));
      if (o.runs < 1) throw InputError("--runs: must be >= 1");
    } else if (a == "--time-limit") {
      o.time_limit_s = aquanav::cli::parseDouble(a, value(i, a));
      if (o.time_limit_s <= 0) throw InputError("--time-limit: must be > 0");
    } else if (a == "--log-dir") {
      o.log_dir = value(i, a);
    } else if (a == "--verbose") {
      o.verbose = true;
    } else {
      throw InputError("unknown option or argument '" + a + "' (see --help)");
    }
  }
  const auto names = aquanav::plannerNames();
  if (o.planners.empty()) o.planners = names;
  for (const auto& p : o.planners) {
    if (std::find(names.begin(), names.end(), p) == names.end()) {
      throw InputError("--planners: unknown planner '" + p + "'");
    }
  }
  return o;
}

// ------------------------------------------------------------------------------ OMPL adapter
/// SE(3) pose <-> OMPL state.
void toState(const Eigen::Isometry3d& T, ob::State* state) {
  auto* s = state->as<ob::SE3StateSpace::StateType>();
  const Eigen::Quaterniond q(T.linear());
  s->setXYZ(T.translation().x(), T.translation().y(), T.translation().z());
  s->rotation().x = q.x();
  s->rotation().y = q.y();
  s->rotation().z = q.z();
  s->rotation().w = q.w();
}

Eigen::Isometry3d toPose(const ob::State* state) {
  const auto* s = state->as<ob::SE3StateSpace::StateType>();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(s->getX(), s->getY(), s->getZ());
  T.linear() = Eigen::Quaterniond(s->rotation().w, s->rotation().x, s->rotation().y,
                                  s->rotation().z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

/// The baselines' state validity, plus clearance for OMPL's "solution clearance" fields.
class BaselineValidityChecker : public ob::StateValidityChecker {
 public:
  BaselineValidityChecker(const ob::SpaceInformationPtr& si, const aquanav::cli::Problem& problem)
      : ob::StateValidityChecker(si),
        is_valid_(aquanav::makeBaselineValidity(problem.context, problem.config)),
        world_(problem.context.world) {}
  bool isValid(const ob::State* state) const override { return is_valid_(toPose(state)); }
  double clearance(const ob::State* state) const override {
    const double d = world_->bodyDistance(toPose(state)).distance_m;
    return std::isfinite(d) ? d : 0.0;
  }

 private:
  std::function<bool(const Eigen::Isometry3d&)> is_valid_;
  std::shared_ptr<const aquanav::CollisionWorld> world_;
};

/// An aquanav::Planner seen by ompl::tools::Benchmark. solve() plans the scene's query with run
/// index = seed and hands OMPL the path only when it passed the validator.
class PlannerAdapter : public ob::Planner {
 public:
  PlannerAdapter(const ob::SpaceInformationPtr& si, const std::string& name,
                 std::unique_ptr<aquanav::Planner> planner, const aquanav::Scene& scene,
                 double time_limit_s)
      : ob::Planner(si, name), planner_(std::move(planner)), scene_(scene),
        time_limit_s_(time_limit_s) {}

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& /*ptc: own time limit*/) override {
    checkValidity();
    const aquanav::PlanRequest request =
        aquanav::cli::makeRequest(scene_, time_limit_s_, static_cast<unsigned long>(run_));
    ++run_;
    last_ = planner_->plan(request);
    if (!last_.success) {
      return last_.waypoints_map.empty() ? ob::PlannerStatus::TIMEOUT
                                         : ob::PlannerStatus::ABORT;
    }
    auto path = std::make_shared<og::PathGeometric>(si_);
    ob::State* state = si_->allocState();
    for (const auto& T : last_.waypoints_map) {
      toState(T, state);
      path->append(state);
    }
    si_->freeState(state);
    pdef_->addSolutionPath(path, /*approximate=*/false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
  }
  /// Benchmark calls clear() before every run; the run counter (= seed) keeps counting.
  void clear() override { ob::Planner::clear(); }

  const aquanav::PlanResult& lastResult() const { return last_; }

 private:
  std::unique_ptr<aquanav::Planner> planner_;
  const aquanav::Scene& scene_;
  double time_limit_s_;
  long run_ = 0;
  aquanav::PlanResult last_;
};

// ------------------------------------------------------------------------------ table
struct RunRecord {
  bool success = false;
  double time_ms = 0.0;
  double path_length_m = 0.0;
  double min_clearance_m = 0.0;
  int corrections = 0;
};

struct Summary {
  bool supported = true;
  int runs = 0;
  int successes = 0;
  double median_time_ms = NAN;         ///< over all runs
  double median_length_m = NAN;        ///< over successful runs
  double median_clearance_m = NAN;     ///< over successful runs
  double median_corrections = NAN;     ///< over successful runs
};

Summary summarise(const std::vector<RunRecord>& runs) {
  Summary s;
  std::vector<double> t, l, c, k;
  for (const auto& r : runs) {
    ++s.runs;
    t.push_back(r.time_ms);
    if (!r.success) continue;
    ++s.successes;
    l.push_back(r.path_length_m);
    c.push_back(r.min_clearance_m);
    k.push_back(r.corrections);
  }
  s.median_time_ms = aquanav::cli::median(t);
  s.median_length_m = aquanav::cli::median(l);
  s.median_clearance_m = aquanav::cli::median(c);
  s.median_corrections = aquanav::cli::median(k);
  return s;
}

std::string cell(double v, int precision) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << v;
  return os.str();
}

void printTable(std::ostream& os, const std::string& scene, double d_min_m,
                const std::vector<std::string>& planners,
                const std::map<std::string, Summary>& summaries) {
  os << "\nscene " << scene << " (d_min " << cell(d_min_m, 2) << " m)\n";
  os << std::left << std::setw(12) << "planner" << std::right << std::setw(9) << "success"
     << std::setw(12) << "time_ms" << std::setw(11) << "length_m" << std::setw(13)
     << "clearance_m" << std::setw(13) << "corrections" << std::setw(12) << "time/bitrrt"
     << std::setw(14) << "length/bitrrt" << "\n";
  const auto ref = summaries.find("bitrrt");
  for (const auto& p : planners) {
    const Summary& s = summaries.at(p);
    os << std::left << std::setw(12) << p << std::right;
    if (!s.supported) {
      os << "  not implemented yet (skipped)\n";
      continue;
    }
    std::ostringstream rate;
    rate << s.successes << "/" << s.runs;
    double time_ratio = NAN, length_ratio = NAN;
    if (ref != summaries.end() && ref->second.supported) {
      time_ratio = s.median_time_ms / ref->second.median_time_ms;
      length_ratio = s.median_length_m / ref->second.median_length_m;
    }
    os << std::setw(9) << rate.str() << std::setw(12) << cell(s.median_time_ms, 1)
       << std::setw(11) << cell(s.median_length_m, 2) << std::setw(13)
       << cell(s.median_clearance_m, 3) << std::setw(13) << cell(s.median_corrections, 1)
       << std::setw(12) << cell(time_ratio, 2) << std::setw(14) << cell(length_ratio, 2) << "\n";
  }
  os << std::flush;
}

// ------------------------------------------------------------------------------ main loop
/// Benchmarks the supported planners on one scene, writes its log; returns the summaries.
std::map<std::string, Summary> benchScene(const aquanav::cli::Problem& problem,
                                          const Options& o,
                                          std::map<std::string, bool>& supported,
                                          const fs::path& log_path) {
  const aquanav::Scene& scene = *problem.scene;
  auto space = std::make_shared<ob::SE3StateSpace>();
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(i, scene.bounds.min()(i));
    bounds.setHigh(i, scene.bounds.max()(i));
  }
  space->setBounds(bounds);
  og::SimpleSetup setup(space);
  const ob::SpaceInformationPtr si = setup.getSpaceInformation();
  setup.setStateValidityChecker(std::make_shared<BaselineValidityChecker>(si, problem));

  // Start and goal as the baselines see them (the goal attitude is only bookkeeping for OMPL:
  // every planner chooses its own when the scene leaves it free).
  const aquanav::PlanRequest request = aquanav::cli::makeRequest(scene, o.time_limit_s, 0);
  aquanav::OmplQuery goal_query;
  goal_query.start_map = request.start_map;
  goal_query.goal_position_map = request.goal_position_map;
  goal_query.goal_orientation_map = request.goal_orientation_map;
  goal_query.is_valid = aquanav::makeBaselineValidity(problem.context, problem.config);
  Eigen::Isometry3d T_goal = Eigen::Isometry3d::Identity();
  T_goal.translation() = request.goal_position_map;
  T_goal.linear() = aquanav::chooseGoalOrientation(goal_query)
                        .value_or(Eigen::Quaterniond::Identity())
                        .toRotationMatrix();
  ob::ScopedState<ob::SE3StateSpace> start(space), goal(space);
  toState(request.start_map, start.get());
  toState(T_goal, goal.get());
  setup.setStartAndGoalStates(start, goal);

  std::map<std::string, Summary> summaries;
  std::map<std::string, std::vector<RunRecord>> records;
  ompl::tools::Benchmark benchmark(setup, scene.name);
  int benchmarked = 0;
  for (const auto& name : o.planners) {
    auto planner = aquanav::makePlanner(name, problem.context, problem.config);
    auto it = supported.find(name);
    if (it == supported.end()) {
      bool is_ompl = false;
      for (const auto& n : aquanav::omplPlannerNames()) is_ompl = is_ompl || n == name;
      // Probe non-OMPL planners once with a short run: placeholders answer immediately.
      it = supported
               .emplace(name, is_ompl || !aquanav::cli::isNotImplemented(planner->plan(
                                             aquanav::cli::makeRequest(scene, 0.05, 0))))
               .first;
    }
    if (!it->second) {
      summaries[name].supported = false;
      std::cerr << "aquanav_bench: " << name << ": " << aquanav::cli::kNotImplementedReason
                << ", skipped\n";
      continue;
    }
    benchmark.addPlanner(std::make_shared<PlannerAdapter>(si, name, std::move(planner), scene,
                                                          o.time_limit_s));
    ++benchmarked;
  }
  benchmark.setPostRunEvent([&records](const ob::PlannerPtr& p,
                                       ompl::tools::Benchmark::RunProperties& run) {
    const auto* adapter = dynamic_cast<const PlannerAdapter*>(p.get());
    if (!adapter) return;
    const aquanav::PlanResult& r = adapter->lastResult();
    RunRecord rec;
    rec.success = r.success;
    rec.time_ms = r.time_ms;
    rec.path_length_m = r.path_length_m;
    rec.min_clearance_m = r.min_clearance_m;
    rec.corrections = r.corrections;
    records[p->getName()].push_back(rec);
    std::ostringstream t, c, l;
    t << std::setprecision(10) << r.time_ms / 1000.0;
    run["time REAL"] = t.str();
    // No path: no clearance to report (an empty field is NULL in the database).
    if (!r.waypoints_map.empty() && std::isfinite(r.min_clearance_m)) {
      c << std::setprecision(10) << r.min_clearance_m;
      run["min clearance REAL"] = c.str();
      l << std::setprecision(10) << r.path_length_m;
      run["path length REAL"] = l.str();
    }
    run["corrections INTEGER"] = std::to_string(r.corrections);
    run["waypoints INTEGER"] = std::to_string(r.waypoints_map.size());
    std::cerr << "aquanav_bench: " << p->getName() << " run " << records[p->getName()].size() - 1
              << ": " << (r.success ? "success" : "FAILED (" + r.reason + ")") << ", "
              << r.time_ms << " ms\n";
  });

  if (benchmarked > 0) {
    ompl::tools::Benchmark::Request req;
    req.maxTime = o.time_limit_s;
    req.maxMem = 4096.0;
    req.runCount = static_cast<unsigned int>(o.runs);
    req.displayProgress = false;   // it would print to stdout
    req.saveConsoleOutput = false;
    req.simplify = false;          // baselines simplify inside; the optimiser must not be
    benchmark.benchmark(req);
    if (!benchmark.saveResultsToFile(log_path.string().c_str())) {
      throw std::runtime_error("cannot write " + log_path.string());
    }
    std::cerr << "aquanav_bench: wrote " << log_path.string() << "\n";
  }
  for (const auto& name : o.planners) {
    if (summaries.count(name)) continue;  // unsupported
    summaries[name] = summarise(records[name]);
  }
  return summaries;
}

int run(int argc, char** argv) {
  const Options o = parseArgs(argc, argv);
  if (o.help) {
    printUsage(std::cout);
    return 0;
  }
  if (o.verbose) aquanav::useStderrLogSink(aquanav::LogLevel::Debug);
  std::error_code ec;
  if (!fs::is_directory(o.scenes_dir, ec)) {
    throw InputError("--scenes: '" + o.scenes_dir + "' is not a directory");
  }
  std::vector<fs::path> scene_files;
  for (const auto& entry : fs::directory_iterator(o.scenes_dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
      scene_files.push_back(entry.path());
    }
  }
  std::sort(scene_files.begin(), scene_files.end());
  if (scene_files.empty()) throw InputError("--scenes: no *.yaml scene in '" + o.scenes_dir + "'");
  fs::create_directories(o.log_dir, ec);
  if (!fs::is_directory(o.log_dir)) {
    throw InputError("--log-dir: cannot create '" + o.log_dir + "'");
  }

  aquanav::setOmplGlobalSeed(1);
  aquanav::configureOmplLogging();
  std::map<std::string, bool> supported;
  bool bad_scene = false;
  std::cout << "aquanav_bench: " << o.runs << " runs per planner, time limit " << o.time_limit_s
            << " s; medians (time over all runs; length, clearance, corrections over successful"
               " runs)\n";
  for (const auto& file : scene_files) {
    aquanav::cli::Problem problem;
    try {
      problem = aquanav::cli::loadProblem(file.string(), {});
    } catch (const InputError& e) {
      std::cerr << "aquanav_bench: " << e.what() << std::endl;
      std::cout << "\nscene " << file.filename().string() << ": skipped (invalid, see stderr)\n";
      bad_scene = true;
      continue;
    }
    const fs::path log_path = fs::path(o.log_dir) / (problem.scene->name + ".log");
    std::cerr << "aquanav_bench: scene " << problem.scene->name << " (" << file.string() << ")\n";
    const auto summaries = benchScene(problem, o, supported, log_path);
    printTable(std::cout, problem.scene->name, problem.config.d_min, o.planners, summaries);
  }
  return bad_scene ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) { return aquanav::cli::runMain("aquanav_bench", run, argc, argv); }
