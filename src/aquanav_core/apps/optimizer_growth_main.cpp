// aquanav_optimizer_growth: how the SE(3) optimiser's time grows with the number of waypoints
// (10..80, via waypoint_spacing_m), with the number of obstacles (10..1000 random vertical
// pillars, in a 40 x 20 m field, where the density grows until the field is impassable, and in
// a 100 x 60 m one, passable at every count, and at constant density in a widening field of
// thin pillars), with the triangles of one seabed mesh (1k..200k,
// the same height field sampled finer) and with the route length (10..200 m along a pillar
// corridor of constant density), against the `bitrrt` baseline (with simplification) on the
// same queries, and a per-scene profile (oracle / QP / validator split).
//
//   aquanav_optimizer_growth [--runs N] [--seed S] [--sweep NAME]   growth tables
//       NAME: all (default), waypoints, pillars, field, triangles, length; dense (not in
//       all: the 300 and 1000 cells of the 100 x 60 m field alone, for A/Bs)
//   aquanav_optimizer_growth --scene FILE.yaml [--runs N]  profile of one scene (straight line)
//   --param NAME=VALUE: a planner parameter (docs/parameters.md) for every table (A/B runs)
//   --verbose: the core's debug messages (plan, correction and SQP traces) on stderr
//
// Tables go to stdout; nothing is written to disk.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <time.h>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/planning/trajectory_optimizer.h"
#include "aquanav_core/common/log.h"
#include "aquanav_core/common/timing.h"
#include "aquanav_core/scene/scene.h"

namespace {

using namespace aquanav;



double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// A field of `count` vertical pillars (radius 0.1..0.3 m) in a 6 m deep volume whose
/// horizontal extent is x in [15 - length_m / 2, 15 + length_m / 2], |y| <= width_m / 2, none
/// within 2 m of the start (0, 0, -3) or the goal (30, 0, -3); the first two stand on the
/// straight line (x = 10 and 20) so that the optimiser always has work, the others are
/// uniformly random in the field.
Scene pillarScene(int count, unsigned seed, double length_m = 40.0, double width_m = 20.0) {
  Scene s;
  s.name = "pillars_" + std::to_string(count);
  const double x0 = 15.0 - 0.5 * length_m, x1 = 15.0 + 0.5 * length_m, hy = 0.5 * width_m;
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(x0, -hy, -6), Eigen::Vector3d(x1, hy, 0));
  s.floor_z = -6.0;
  s.start.position_map = Eigen::Vector3d(0, 0, -3);
  s.start.orientation_map = Eigen::Quaterniond::Identity();
  s.goal.position_map = Eigen::Vector3d(30, 0, -3);
  s.goal.orientation_map = Eigen::Quaterniond::Identity();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(-hy, hy), ur(0.1, 0.3);
  while (static_cast<int>(s.obstacles.size()) < count) {
    const int i = static_cast<int>(s.obstacles.size());
    const Eigen::Vector3d c = i < 2 ? Eigen::Vector3d(10.0 + 10.0 * i, 0.1 - 0.2 * i, -3.0)
                                    : Eigen::Vector3d(ux(rng), uy(rng), -3.0);
    if ((c - s.start.position_map).norm() < 2.0 || (c - s.goal.position_map).norm() < 2.0) continue;
    Obstacle o;
    o.type = Obstacle::Type::Cylinder;
    o.name = "pillar_" + std::to_string(s.obstacles.size());
    o.radius_m = ur(rng);
    o.length_m = 6.4;
    o.T_map_obstacle = Eigen::Isometry3d::Identity();
    o.T_map_obstacle.translation() = c;
    s.obstacles.push_back(o);
  }
  return s;
}

/// Seabed height [m] of the growth tool's terrain site at (x, y): two swells and a ripple,
/// 3.6 m peak to trough.
double seabedZ(double x, double y) {
  return -10.0 + 1.5 * std::sin(x / 6.0) * std::cos(y / 7.0) + 0.3 * std::sin(x / 2.3 + y / 3.1);
}

/// The same 60 x 60 m seabed site at every size: a height-field mesh of about `triangles`
/// triangles (a square grid of 2 n^2 triangles) over x, y in [-30, 30], floor z = -14, and a
/// 50 m query 1.5 m above the seabed at (-25, 0) and (25, 0), whose straight line runs into the
/// swells in between.
Scene terrainScene(int triangles) {
  Scene s;
  const int n = std::max(2, static_cast<int>(std::lround(std::sqrt(0.5 * triangles))));
  s.name = "terrain_" + std::to_string(2 * n * n);
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-30, -30, -14), Eigen::Vector3d(30, 30, 0));
  s.floor_z = -14.0;
  Obstacle o;
  o.type = Obstacle::Type::Mesh;
  o.name = "seabed";
  o.T_map_obstacle = Eigen::Isometry3d::Identity();
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double x = -30.0 + 60.0 * i / n, y = -30.0 + 60.0 * j / n;
      o.mesh_vertices_obstacle.emplace_back(x, y, seabedZ(x, y));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      o.mesh_triangles.emplace_back(a, b, d);
      o.mesh_triangles.emplace_back(a, d, c);
    }
  }
  s.obstacles.push_back(o);
  // 1.5 m above the highest seabed within 2 m (the grid's own heights, not just seabedZ).
  auto above = [](double x, double y) {
    double top = -1e9;
    for (double dx = -2.0; dx <= 2.0; dx += 0.25) {
      for (double dy = -2.0; dy <= 2.0; dy += 0.25) top = std::max(top, seabedZ(x + dx, y + dy));
    }
    return top + 1.5;
  };
  s.start.position_map = Eigen::Vector3d(-25, 0, above(-25, 0));
  s.start.orientation_map = Eigen::Quaterniond::Identity();
  s.goal.position_map = Eigen::Vector3d(25, 0, above(25, 0));
  s.goal.orientation_map = Eigen::Quaterniond::Identity();
  return s;
}

/// A survey corridor length_m + 10 long with one thin pillar (r 0.15 m, floor to surface) per
/// 10 m^2 in `rows` staggered rows 2.4 m apart centred on the route (y = 0, +-2.4, ...), 4 m
/// spacing along x, each pillar then shifted at random by up to 0.15 m, so every surface gap is
/// >= 2.3 m; none within 2 m of the start (0, 0, -5) or the goal (length_m, 0, -5). The bounds
/// are |y| <= max(6, the outer rows + 1.2 m). Each row has its own random stream (seed, row), so
/// the rows near the route are the same whatever `rows` is.
Scene corridorScene(double length_m, unsigned seed, int rows = 5) {
  Scene s;
  s.name = "corridor_" + std::to_string(static_cast<int>(length_m)) + "_" + std::to_string(rows);
  const int half_rows = rows / 2;
  const double half_width = std::max(6.0, 2.4 * half_rows + 1.2);
  s.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-5, -half_width, -10),
                                 Eigen::Vector3d(length_m + 5, half_width, 0));
  s.floor_z = -10.0;
  s.start.position_map = Eigen::Vector3d(0, 0, -5);
  s.start.orientation_map = Eigen::Quaterniond::Identity();
  s.goal.position_map = Eigen::Vector3d(length_m, 0, -5);
  s.goal.orientation_map = Eigen::Quaterniond::Identity();
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  for (int row = -half_rows; row <= half_rows; ++row) {
    std::mt19937 rng(seed * 1000003u + static_cast<unsigned>(row + 100000));
    const double y = 2.4 * row;
    for (double x = -3.0 + 2.0 * (std::abs(row) % 2); x <= length_m + 3.0; x += 4.0) {
      const Eigen::Vector3d c(x + jitter(rng), y + jitter(rng), -5.0);
      if ((c - s.start.position_map).head<2>().norm() < 2.0 ||
          (c - s.goal.position_map).head<2>().norm() < 2.0) {
        continue;
      }
      Obstacle o;
      o.type = Obstacle::Type::Cylinder;
      o.name = "pillar_" + std::to_string(s.obstacles.size());
      o.radius_m = 0.15;
      o.length_m = 10.4;
      o.T_map_obstacle = Eigen::Isometry3d::Identity();
      o.T_map_obstacle.translation() = c;
      s.obstacles.push_back(o);
    }
  }
  return s;
}

/// The planner configuration every table starts from: the defaults, then --param NAME=VALUE
/// (g_params, in order; with --scene after the scene's planner: block).
PlannerConfig g_base_config;
std::vector<std::pair<std::string, std::string>> g_params;

struct Row {
  std::vector<double> plan_ms, plan_cpu_ms, corrections;
  int plan_successes = 0;
  std::vector<double> bitrrt_ms;  ///< the baseline's time, every run (failed ones included)
  int bitrrt_successes = 0;
  std::vector<double> total_ms, cpu_ms, opt_ms, dist_ms, qp_ms, val_ms, iters, qps, queries;
  int successes = 0;
  std::string last_status;
  double last_clearance_m = 0.0;
};

/// Runs the `aquanav` planner (optimiser + corrections) and the `bitrrt` baseline, 5 s limit
/// each, and, for the cost split, the optimiser alone from the straight line followed by the
/// validator, `runs` times each.
Row profile(const Scene& scene, const PlannerConfig& config, int runs,
            bool optimiser_alone = true) {
  auto scene_ptr = std::make_shared<Scene>(scene);
  auto world_ptr = std::make_shared<CollisionWorld>(scene);
  auto validator_ptr = std::make_shared<PathValidator>(scene);
  const CollisionWorld& world = *world_ptr;
  const PathValidator& validator = *validator_ptr;
  Row row;
  PlanningContext context{scene_ptr, world_ptr, validator_ptr};
  const auto planner = makePlanner("aquanav", context, config);
  const auto baseline = makePlanner("bitrrt", context, config);
  for (int r = 0; r < runs; ++r) {
    PlanRequest request;
    request.start_map.linear() = scene.start.orientation_map->toRotationMatrix();
    request.start_map.translation() = scene.start.position_map;
    request.goal_position_map = scene.goal.position_map;
    request.goal_orientation_map = scene.goal.orientation_map;
    request.time_limit_s = 5.0;
    request.seed = static_cast<unsigned long>(r);
    const double cpu0 = threadCpuMs();
    const PlanResult pr = planner->plan(request);
    row.plan_cpu_ms.push_back(threadCpuMs() - cpu0);
    row.plan_ms.push_back(pr.time_ms);
    row.corrections.push_back(pr.corrections);
    if (pr.success) ++row.plan_successes;
    const PlanResult br = baseline->plan(request);
    row.bitrrt_ms.push_back(br.time_ms);
    if (br.success) ++row.bitrrt_successes;
  }
  for (int r = 0; optimiser_alone && r < runs; ++r) {
    const auto t0 = Clock::now();
    const double cpu0 = threadCpuMs();
    Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
    start.linear() = scene.start.orientation_map->toRotationMatrix();
    start.translation() = scene.start.position_map;
    const int n = waypointCount((scene.goal.position_map - scene.start.position_map).norm(), config);
    OptimizerProblem p;
    p.initial_map = straightLineTrajectory(start, scene.goal.position_map, scene.goal.orientation_map, n);
    p.goal_position_map = scene.goal.position_map;
    p.goal_orientation_map = scene.goal.orientation_map;
    p.bounds_map = scene.bounds;
    p.surface_z = scene.surface_z;
    p.body_size_m = world.bodySize();
    p.swept_distances = [&world](const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                 double radius_m) { return world.sweptDistances(T0, T1, radius_m); };
    p.time_limit_s = 10.0;
    const OptimizerResult o = TrajectoryOptimizer(config).optimize(p);
    const auto tv = Clock::now();
    const ValidationResult v = validator.validate(o.waypoints_map, config.d_min, 0.01);
    row.val_ms.push_back(msSince(tv));
    row.total_ms.push_back(msSince(t0));
    row.cpu_ms.push_back(threadCpuMs() - cpu0);
    row.last_status = o.status;
    row.last_clearance_m = v.min_clearance_m;
    row.opt_ms.push_back(o.time_ms);
    row.dist_ms.push_back(o.distance_ms);
    row.qp_ms.push_back(o.qp_ms);
    row.iters.push_back(o.iterations);
    row.qps.push_back(o.qp_solves);
    row.queries.push_back(o.distance_queries);
    if (v.valid) ++row.successes;
  }
  return row;
}

void header(const char* first) {
  std::printf("%-10s | %-30s | %-22s | %s\n", first, "aquanav planner", "bitrrt baseline",
              "optimiser alone from the straight line + validator");
  std::printf("%-10s | %8s %8s %5s %6s | %8s %6s %6s | %8s %8s %8s %7s %7s %8s %5s %4s %7s %6s  %s\n", "",
              "plan_ms", "cpu_ms", "corr", "ok", "time_ms", "ok", "ratio", "total_ms", "cpu_ms", "optim_ms", "dist_ms",
              "qp_ms", "valid_ms", "iters", "QPs", "queries", "valid", "status, clearance");
}

void print(const std::string& first, const Row& r, int runs) {
  std::printf("%-10s | %8.1f %8.1f %5.0f %3d/%-2d | %8.1f %3d/%-2d %6.2f | %8.1f %8.1f %8.1f %7.1f %7.1f %8.1f %5.0f %4.0f "
              "%7.0f %3d/%-2d  %s, %.3f m\n",
              first.c_str(), median(r.plan_ms), median(r.plan_cpu_ms), median(r.corrections),
              r.plan_successes, runs, median(r.bitrrt_ms), r.bitrrt_successes, runs,
              median(r.plan_ms) / median(r.bitrrt_ms), median(r.total_ms), median(r.cpu_ms), median(r.opt_ms),
              median(r.dist_ms), median(r.qp_ms), median(r.val_ms), median(r.iters),
              median(r.qps), median(r.queries), r.successes, runs, r.last_status.c_str(),
              r.last_clearance_m);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  unsigned seed = 1;
  std::string scene_file;
  std::string sweep = "all";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--seed" && i + 1 < argc) {
      seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (a == "--sweep" && i + 1 < argc) {
      sweep = argv[++i];
      if (sweep != "all" && sweep != "waypoints" && sweep != "pillars" && sweep != "field" && sweep != "dense" &&
          sweep != "triangles" && sweep != "length") {
        std::cerr << "aquanav_optimizer_growth: unknown sweep '" << sweep
                  << "' (expected all, waypoints, pillars, field, triangles, length or dense)\n";
        return 2;
      }
    } else if (a == "--scene" && i + 1 < argc) {
      scene_file = argv[++i];
    } else if (a == "--param" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const size_t eq = kv.find('=');
      try {
        if (eq == std::string::npos) throw std::invalid_argument("--param needs NAME=VALUE, got '" + kv + "'");
        setPlannerParam(g_base_config, kv.substr(0, eq), kv.substr(eq + 1));
        g_params.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
      } catch (const std::exception& e) {
        std::cerr << "aquanav_optimizer_growth: " << e.what() << "\n";
        return 2;
      }
    } else if (a == "--verbose") {
      useStderrLogSink(LogLevel::Debug);
    } else {
      std::cerr << "aquanav_optimizer_growth: unknown option '" << a
                << "' (usage: [--runs N] [--seed S] [--sweep NAME] [--scene FILE.yaml] [--param NAME=VALUE] [--verbose])\n";
      return 2;
    }
  }
  try {
    if (!scene_file.empty()) {
      const Scene scene = loadScene(scene_file);
      PlannerConfig config;
      for (const auto& [name, value] : scene.planner_params) setPlannerParam(config, name, value);
      for (const auto& [name, value] : g_params) setPlannerParam(config, name, value);
      std::printf("scene %s, optimiser from the straight line, median of %d runs\n",
                  scene.name.c_str(), runs);
      header("scene");
      print(scene.name, profile(scene, config, runs), runs);
      return 0;
    }
    const bool all = sweep == "all";
    if (all || sweep == "waypoints") {
    std::printf("time vs waypoint count: 30 m, 20 pillars, d_min 0.6 m, median of %d runs\n", runs);
    header("waypoints");
    const Scene scene20 = pillarScene(20, seed);
    for (int n : {10, 20, 40, 80}) {
      PlannerConfig config = g_base_config;
      config.max_waypoints = 200;
      config.waypoint_spacing_m = 30.0 / (n - 1);
      print(std::to_string(n), profile(scene20, config, runs), runs);
    }
    }
    if (all || sweep == "pillars") {
    std::printf("\ntime vs obstacle count (fixed 40 x 20 m area, so the density grows: infeasible\n"
                "beyond a few hundred): 30 m, 21 waypoints, d_min 0.6 m, median of %d runs\n",
                runs);
    header("pillars");
    for (int count : {10, 30, 100, 300, 1000}) {
      PlannerConfig config = g_base_config;
      print(std::to_string(count), profile(pillarScene(count, seed), config, runs), runs);
    }
    // The same counts in a field large enough to stay passable at 1000 (0.17 pillars per m^2
    // there, against 0.125 for 100 pillars in the small field): the count grows, the planning
    // volume is the same for every row.
    std::printf("\ntime vs obstacle count (fixed 100 x 60 m area, passable at every count): 30 m, "
                "21 waypoints, d_min 0.6 m, median of %d runs\n",
                runs);
    header("pillars");
    for (int count : {10, 30, 100, 300, 1000}) {
      PlannerConfig config = g_base_config;
      print(std::to_string(count), profile(pillarScene(count, seed, 100.0, 60.0), config, runs),
            runs);
    }
    }
    if (all || sweep == "triangles") {
      std::printf("\ntime vs mesh triangles (the same 60 x 60 m seabed, 3.6 m relief, sampled finer):"
                  " 50 m, 1.5 m above the seabed, d_min 0.6 m, median of %d runs\n", runs);
      header("triangles");
      for (int t : {1000, 3000, 10000, 30000, 100000, 200000}) {
        const Scene scene = terrainScene(t);
        print(std::to_string(scene.obstacles[0].mesh_triangles.size()),
              profile(scene, g_base_config, runs), runs);
      }
    }
    if (sweep == "dense") {
      std::printf("\nthe dense cells of the 100 x 60 m field (300 and 1000 pillars), median of %d "
                  "runs; the optimiser-alone columns are not run\n", runs);
      header("pillars");
      for (int count : {300, 1000}) {
        print(std::to_string(count),
              profile(pillarScene(count, seed, 100.0, 60.0), g_base_config, runs, false), runs);
      }
    }
    if (all || sweep == "field") {
      std::printf("\ntime vs obstacle count at constant density (the corridor's field widened "
                  "from 1 to 101 rows, one pillar per 10 m^2, gaps >= 2.3 m): 30 m, d_min 0.6 m, "
                  "median of %d runs\n", runs);
      header("pillars");
      for (int rows : {1, 5, 15, 51, 101}) {
        const Scene scene = corridorScene(30.0, seed, rows);
        print(std::to_string(scene.obstacles.size()), profile(scene, g_base_config, runs), runs);
      }
    }
    if (all || sweep == "length") {
      std::printf("\ntime vs route length (a corridor 12 m wide, one thin pillar per 10 m^2, gaps "
                  ">= 2.3 m): d_min 0.6 m, median of %d runs; the optimiser-alone columns are "
                  "not run\n", runs);
      header("route_m");
      for (double length_m : {10.0, 25.0, 50.0, 100.0, 200.0}) {
        print(std::to_string(static_cast<int>(length_m)),
              profile(corridorScene(length_m, seed), g_base_config, runs, false), runs);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "aquanav_optimizer_growth: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
