/**
 * @file campaign_main.cpp
 * @brief `aquanav_campaign` (scripts/campaign): closed-loop batches faster than real time, no ROS
 * master. Per scene, N runs of aquanav::runClosedLoop that vary the seed (camera noise and
 * dropout, start offset, movers' start times), spread over J worker processes; one JSON line
 * per scene on stdout (docs/cli.md), progress on stderr. Exit 0 iff no run had a contact, 1
 * otherwise, 2 on bad input.
 */
#include "cli_common.h"

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/common/log.h"
#include "aquanav_core/sim/closed_loop.h"

#include <nlohmann/json.hpp>

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using aquanav::cli::InputError;
using json = nlohmann::json;

struct Options {
  std::vector<std::string> scenes;
  std::string mode = "online";
  int runs = 200;
  int first_run = 0;       // index of the first run (a run is reproduced by its index)
  long seed = 0;
  int jobs = 0;
  double timeout_s = 0.0;  // 0: from the scene (see timeoutFor)
  double compute_speed = 1.0;
  bool measured_latency = false;
  std::vector<aquanav::cli::ParamOverride> params;
  std::string runs_out;    // per-run JSON lines
  bool verbose = false;    // decisions of every run on stderr
};

void usage(std::ostream& out) {
  out << "usage: campaign SCENE.yaml [SCENE.yaml ...] [--mode online|known] [--runs N] [--seed S]\n"
         "                [--jobs J] [--param NAME=VALUE ...] [--timeout SIM_SEC]\n"
         "                [--measured-latency] [--compute-speed X] [--runs-out FILE.jsonl]\n"
         "                [--first-run K] [--verbose]\n"
         "Closed-loop batches without ROS (camera, map, online planner, controller, swimmer in\n"
         "one process per job), deterministic per seed: a snapshot and a plan take effect 50 ms\n"
         "after their input (--measured-latency: after the wall time they took, / --compute-speed).\n"
         "Defaults: online, 200 runs, seed 0, one job per core. --first-run K: runs K..K+N-1\n"
         "(run r of a batch is reproduced by --first-run r --runs 1). --param takes the planner\n"
         "parameters of scripts/plan and the parameters below (name type default [unit]:\n"
         "meaning (allowed values)).\n"
         "Online navigator parameters:\n";
  aquanav::cli::printParamTable(out, aquanav::onlineNavigatorParamInfo());
  out << "Mover tracker parameters:\n";
  aquanav::cli::printParamTable(out, aquanav::moverTrackerParamInfo());
  out << "Online map parameters:\n";
  aquanav::cli::printParamTable(out, aquanav::onlineMapParamInfo());
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError(a + ": missing value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      std::exit(0);
    } else if (a == "--mode") {
      o.mode = value();
      if (o.mode != "online" && o.mode != "known") {
        throw InputError("--mode: '" + o.mode + "' is not online or known");
      }
    } else if (a == "--runs") {
      const long n = aquanav::cli::parseInteger(a, value());
      if (n < 1 || n > 100000) throw InputError("--runs: must be in [1, 100000]");
      o.runs = static_cast<int>(n);
    } else if (a == "--first-run") {
      const long k = aquanav::cli::parseInteger(a, value());
      if (k < 0 || k > 100000) throw InputError("--first-run: must be in [0, 100000]");
      o.first_run = static_cast<int>(k);
    } else if (a == "--seed") {
      o.seed = aquanav::cli::parseInteger(a, value());
    } else if (a == "--jobs") {
      const long n = aquanav::cli::parseInteger(a, value());
      if (n < 1 || n > 256) throw InputError("--jobs: must be in [1, 256]");
      o.jobs = static_cast<int>(n);
    } else if (a == "--timeout") {
      o.timeout_s = aquanav::cli::parseDouble(a, value());
      if (!(o.timeout_s > 0.0)) throw InputError("--timeout: must be > 0");
    } else if (a == "--measured-latency") {
      o.measured_latency = true;
    } else if (a == "--compute-speed") {
      o.compute_speed = aquanav::cli::parseDouble(a, value());
      if (!(o.compute_speed > 0.0)) throw InputError("--compute-speed: must be > 0");
      o.measured_latency = true;
    } else if (a == "--param") {
      o.params.push_back(aquanav::cli::parseParamOverride(value()));
    } else if (a == "--verbose") {
      o.verbose = true;
    } else if (a == "--runs-out") {
      o.runs_out = value();
    } else if (!a.empty() && a[0] == '-') {
      throw InputError("unknown option '" + a + "' (see --help)");
    } else {
      o.scenes.push_back(a);
    }
  }
  if (o.scenes.empty()) throw InputError("no scene given (see --help)");
  if (o.jobs == 0) o.jobs = std::max(1u, std::thread::hardware_concurrency());
  return o;
}

/// The configuration every run of a scene shares: defaults, the scene's `planner:` overrides,
/// then --param (planner, navigator, mover tracker or online map names).
aquanav::ClosedLoopConfig baseConfig(const aquanav::Scene& scene, const Options& o) {
  aquanav::ClosedLoopConfig c;
  c.mode = o.mode;
  c.compute_speed = o.compute_speed;
  c.measured_latency = o.measured_latency;
  c.verbose = o.verbose;
  for (const auto& [name, value] : scene.planner_params) {
    try {
      aquanav::setPlannerParam(c.planner, name, value);
    } catch (const std::exception& e) {
      throw InputError(scene.file + ": planner." + name + ": " + e.what());
    }
  }
  for (const auto& [name, value] : o.params) {
    try {
      if (aquanav::isOnlineNavigatorParam(name)) {
        aquanav::setOnlineNavigatorParam(c.navigator, name, value);
      } else if (aquanav::isMoverTrackerParam(name)) {
        aquanav::setMoverTrackerParam(c.movers, name, value);
      } else if (aquanav::isOnlineMapParam(name)) {
        aquanav::setOnlineMapParam(c.map, name, value);
      } else {
        aquanav::setPlannerParam(c.planner, name, value);
      }
    } catch (const std::exception& e) {
      throw InputError(std::string("--param ") + name + ": " + e.what());
    }
  }
  // A generous limit: 3x the straight line at 0.2 m/s (half the cruise speed), at least 120 s.
  const double line_m = (scene.goal.position_map - scene.start.position_map).norm();
  c.timeout_s = o.timeout_s > 0.0 ? o.timeout_s : std::max(120.0, 3.0 * line_m / 0.2);
  return c;
}

/// Run r's variation of the base configuration (deterministic in seed and r).
aquanav::ClosedLoopConfig runConfig(const aquanav::Scene& scene,
                                    const aquanav::ClosedLoopConfig& base,
                                    const aquanav::CollisionWorld& world, long seed, int run) {
  aquanav::ClosedLoopConfig c = base;
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 1000003ull + static_cast<std::uint64_t>(run));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  c.camera.seed = rng();
  c.camera.range_noise_sigma_m = 0.02 * u(rng);
  c.camera.dropout_probability = 0.1 * u(rng);
  c.swimmer.seed = static_cast<unsigned int>(rng());
  c.planner.seed_offset = static_cast<int>(rng() % 100000);
  c.mover_start_shift_s = scene.movers.empty() ? 0.0 : 4.0 * u(rng) - 2.0;
  // Start offset up to 0.2 m per axis, kept only if the start stays d_min clear.
  const Eigen::Vector3d offset(0.4 * u(rng) - 0.2, 0.4 * u(rng) - 0.2, 0.4 * u(rng) - 0.2);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = scene.start.position_map + offset;
  if (scene.start.orientation_map) T.linear() = scene.start.orientation_map->toRotationMatrix();
  if (run > 0 && scene.bounds.contains(T.translation()) &&
      world.bodyDistance(T).distance_m >= c.planner.d_min) {
    c.start_offset_m = offset;
  }
  return c;
}

json resultJson(int run, const aquanav::ClosedLoopResult& r) {
  json j;
  j["run"] = run;
  j["reached"] = r.reached;
  j["contact"] = r.contact;
  j["stopped"] = r.stopped;
  j["reason"] = r.reason;
  j["sim_time_s"] = r.sim_time_s;
  j["min_clearance_m"] = std::isfinite(r.min_clearance_m) ? json(r.min_clearance_m) : json(nullptr);
  j["min_clearance_position_m"] = {r.min_clearance_position_m.x(), r.min_clearance_position_m.y(),
                                   r.min_clearance_position_m.z()};
  j["min_clearance_t_s"] = r.min_clearance_t_s;
  j["min_path_clearance_m"] =
      std::isfinite(r.min_path_clearance_m) ? json(r.min_path_clearance_m) : json(nullptr);
  j["min_path_clearance_position_m"] = {r.min_path_clearance_position_m.x(),
                                        r.min_path_clearance_position_m.y(),
                                        r.min_path_clearance_position_m.z()};
  j["min_path_clearance_t_s"] = r.min_path_clearance_t_s;
  j["path_length_m"] = r.path_length_m;
  j["max_tracking_error_m"] = r.max_tracking_error_m;
  j["replans"] = r.replans;
  j["looks"] = r.looks;
  j["replan_latency_ms"] = r.replan_latency_ms;
  j["plan_ms"] = r.plan_ms;
  j["map_ms"] = r.map_ms;
  j["mode_steps"] = r.mode_steps;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t k = std::min(v.size() - 1, i + 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[k] - v[i]);
}

json num(double v) { return std::isfinite(v) ? json(std::round(v * 1e4) / 1e4) : json(nullptr); }

/// Runs the given runs in worker processes; returns the per-run JSON objects in run order.
std::vector<json> runBatch(const aquanav::Scene& scene, const aquanav::ClosedLoopConfig& base,
                           const Options& o, int runs) {
  const aquanav::CollisionWorld world(scene);
  const int jobs = std::min(o.jobs, runs);
  std::vector<int> fds;
  std::vector<pid_t> pids;
  for (int j = 0; j < jobs; ++j) {
    int fd[2];
    if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      close(fd[0]);
      FILE* out = fdopen(fd[1], "w");
      for (int i = j; i < runs; i += jobs) {
        const int r = o.first_run + i;
        json line;
        try {
          const auto c = runConfig(scene, base, world, o.seed, r);
          line = resultJson(r, aquanav::runClosedLoop(scene, c));
        } catch (const std::exception& e) {
          line = {{"run", r}, {"error", e.what()}};
        }
        const std::string text = line.dump() + "\n";
        std::fwrite(text.data(), 1, text.size(), out);
        std::fflush(out);
      }
      std::fclose(out);
      _exit(0);
    }
    close(fd[1]);
    fds.push_back(fd[0]);
    pids.push_back(pid);
  }
  // Read every worker's pipe as its lines arrive (poll): read one after the other, a worker
  // blocked on a full pipe (a run's line carries its per-frame timings, tens of kB) until the
  // workers before it had finished, and the batch ran on one core.
  std::vector<json> results(static_cast<std::size_t>(runs));
  std::vector<std::string> pending(fds.size());
  std::vector<pollfd> polls;
  for (int fd : fds) polls.push_back({fd, POLLIN, 0});
  std::size_t open_fds = fds.size();
  std::vector<char> chunk(1 << 16);
  const auto take_lines = [&](std::string& text) {
    std::size_t begin = 0;
    for (std::size_t nl; (nl = text.find('\n', begin)) != std::string::npos; begin = nl + 1) {
      json line = json::parse(text.substr(begin, nl - begin), nullptr, false);
      if (line.is_discarded() || !line.contains("run")) continue;
      const int r = line["run"].get<int>() - o.first_run;
      if (r >= 0 && r < runs) results[static_cast<std::size_t>(r)] = std::move(line);
    }
    text.erase(0, begin);
  };
  while (open_fds > 0) {
    if (poll(polls.data(), polls.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("poll failed");
    }
    for (std::size_t j = 0; j < polls.size(); ++j) {
      if (polls[j].fd < 0 || !(polls[j].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(polls[j].fd, chunk.data(), chunk.size());
      if (n > 0) {
        pending[j].append(chunk.data(), static_cast<std::size_t>(n));
        take_lines(pending[j]);
      } else if (n == 0 || errno != EINTR) {
        close(polls[j].fd);
        polls[j].fd = -1;  // poll() skips negative descriptors
        --open_fds;
      }
    }
  }
  for (pid_t pid : pids) {
    int status = 0;
    waitpid(pid, &status, 0);
  }
  return results;
}

int run(int argc, char** argv) {
  const Options o = parse(argc, argv);
  // --verbose: the decisions the closed loop logs at debug level (and the core's other debug
  // messages) on stderr.
  if (o.verbose) aquanav::useStderrLogSink(aquanav::LogLevel::Debug);
  std::ofstream runs_out;
  if (!o.runs_out.empty()) {
    runs_out.open(o.runs_out);
    if (!runs_out) throw InputError("--runs-out: cannot write '" + o.runs_out + "'");
  }
  // Everything that can be bad input is checked before any run starts.
  std::vector<aquanav::Scene> scenes;
  std::vector<aquanav::ClosedLoopConfig> bases;
  for (const auto& path : o.scenes) {
    aquanav::Scene scene;
    try {
      scene = aquanav::loadScene(path);
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    const aquanav::CollisionWorld world(scene);
    aquanav::Scene query = scene;
    const std::string query_error = aquanav::checkQuery(query, world);
    if (!query_error.empty()) throw InputError(path + ": " + query_error);
    bases.push_back(baseConfig(scene, o));
    try {
      aquanav::OnlineNavigator probe(scene, bases.back().planner, bases.back().navigator);
    } catch (const std::exception& e) {
      throw InputError(path + ": " + e.what());
    }
    scenes.push_back(std::move(scene));
  }
  bool any_contact = false;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const aquanav::Scene& scene = scenes[s];
    const auto& base = bases[s];
    std::cerr << "campaign: " << scene.name << ": " << o.runs << " " << o.mode << " runs on "
              << std::min(o.jobs, o.runs) << " jobs" << std::endl;
    const auto wall0 = std::chrono::steady_clock::now();
    // The same scene in known-map closed loop, for comparison (one run, no variation).
    aquanav::ClosedLoopConfig known = base;
    known.mode = "known";
    const aquanav::ClosedLoopResult known_result = aquanav::runClosedLoop(scene, known);
    const std::vector<json> results = runBatch(scene, base, o, o.runs);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    int reached = 0, contacts = 0, stopped = 0, errors = 0, below_target = 0;
    std::vector<double> clearance, times, latency, plan_ms, map_ms, looks;
    int paths_below_target = 0;
    double sim_total_s = 0.0;
    std::map<std::string, int> reasons;
    const double target_m = base.planner.d_min - aquanav::kClearanceAllowanceM;
    for (const auto& r : results) {
      if (r.is_null() || r.contains("error")) {
        ++errors;
        reasons[r.is_null() ? std::string("worker died") : "error: " + r["error"].get<std::string>()]++;
        continue;
      }
      if (runs_out) {
        json l = r;
        l["scene"] = scene.name;
        runs_out << l.dump() << "\n";
      }
      const bool c = r["contact"].get<bool>();
      contacts += c;
      if (r["reached"].get<bool>()) {
        ++reached;
        times.push_back(r["sim_time_s"].get<double>());
      } else if (!c) {
        ++stopped;
        // Counted by the cause before its details ("no observed-free way after 8 looks: ...").
        std::string why = r["reason"].get<std::string>();
        why = why.substr(0, why.find(':'));
        reasons[why]++;
      }
      if (!r["min_clearance_m"].is_null()) {
        const double m = r["min_clearance_m"].get<double>();
        clearance.push_back(m);
        if (m < target_m) ++below_target;
      }
      if (!r["min_path_clearance_m"].is_null() &&
          r["min_path_clearance_m"].get<double>() < target_m) {
        ++paths_below_target;
      }
      sim_total_s += r["sim_time_s"].get<double>();
      for (const auto& v : r["replan_latency_ms"]) latency.push_back(v.get<double>());
      for (const auto& v : r["plan_ms"]) plan_ms.push_back(v.get<double>());
      for (const auto& v : r["map_ms"]) map_ms.push_back(v.get<double>());
      looks.push_back(r["looks"].get<double>());
    }
    any_contact = any_contact || contacts > 0 || errors > 0;
    json line;
    line["scene"] = scene.name;
    line["mode"] = o.mode;
    line["runs"] = o.runs;
    line["reached"] = reached;
    line["contacts"] = contacts;
    line["min_clearance_m"] = num(clearance.empty() ? NAN : *std::min_element(clearance.begin(), clearance.end()));
    line["clearance_p1_m"] = num(percentile(clearance, 0.01));
    line["clearance_p5_m"] = num(percentile(clearance, 0.05));
    line["clearance_median_m"] = num(percentile(clearance, 0.5));
    line["d_min_m"] = base.planner.d_min;
    line["time_to_goal_median_s"] = num(percentile(times, 0.5));
    line["known_time_to_goal_s"] = num(known_result.reached ? known_result.sim_time_s : NAN);
    line["replan_latency_p50_ms"] = num(percentile(latency, 0.5));
    line["replan_latency_p99_ms"] = num(percentile(latency, 0.99));
    line["stopped"] = stopped;
    line["reasons"] = reasons;
    // Additions.
    line["errors"] = errors;
    line["clearance_target_m"] = num(target_m);
    line["runs_below_clearance_target"] = below_target;
    line["runs_with_path_below_clearance_target"] = paths_below_target;
    line["time_to_goal_ratio"] =
        num(known_result.reached ? percentile(times, 0.5) / known_result.sim_time_s : NAN);
    line["plan_ms_median"] = num(percentile(plan_ms, 0.5));
    line["plan_ms_p90"] = num(percentile(plan_ms, 0.9));
    line["map_ms_median"] = num(percentile(map_ms, 0.5));
    line["map_ms_p90"] = num(percentile(map_ms, 0.9));
    line["looks_median"] = num(percentile(looks, 0.5));
    line["sim_time_total_s"] = num(sim_total_s);
    line["wall_time_s"] = num(wall_s);
    line["speedup_vs_real_time"] = num(sim_total_s / wall_s);
    line["jobs"] = std::min(o.jobs, o.runs);
    line["seed"] = o.seed;
    std::cout << line.dump() << std::endl;
  }
  return any_contact ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) { return aquanav::cli::runMain("campaign", run, argc, argv); }
