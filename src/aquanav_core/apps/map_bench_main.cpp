/**
 * @file map_bench_main.cpp
 * @brief aquanav_map_bench: cost of the online map (ObservationHistory + ConvexHullMap) per
 * camera cloud.
 *
 *  1. Update time per 100 x 75 camera cloud against the number of points accumulated in the map
 *     (1k, 10k, 100k, 1M): the map is pre-filled with clouds from random poses in the scene, then
 *     the next clouds are timed (median over --samples).
 *  2. Steady state: the camera at 5 Hz along a swim through the scene (0.5 m/s along a
 *     collision-free polyline through scenes/cluttered.yaml), median and p90 of the octomap
 *     insertion, the hull rebuild and their sum - dense camera and sparse features mode.
 *  3. Hover (--only hover; not in the default run): the camera at 5 Hz for ten simulated
 *     minutes (3000 clouds) 2.2 m in front of a wall, 2 cm range noise, uniform pose jitter of
 *     +-2 cm / +-1 deg: octree nodes, occupied voxels, octree and hull-map memory, polytopes and
 *     the process's resident memory (VmRSS of /proc/self/status) at 1, 5 and 10 minutes, and
 *     the update time of each interval (issue 5: memory bounded by the explored volume).
 *  4. Explore (--only explore; not in the default run): the whole per-cloud pipeline of online
 *     navigation (OnlineMap: observation history, hulls, observed-free water, and the snapshot,
 *     as runClosedLoop times it) with the camera at 5 Hz, 0.5 m/s along the scene's start-goal
 *     line, the scene's floor known, the online map's default configuration: every 10 m swum, the observed-free volume, the per-cloud
 *     wall and CPU time over that stretch (median, p90, and p90 as a share of the 100 ms
 *     replanning cycle) and the memory of the three maps and the process (issue 19: does the map
 *     keep up on real-scale terrain, and does its memory follow the explored volume).
 *  Times are wall clock; "CPU ms" is the mapping thread's CPU time, which does not include
 *  waiting for a core (the 2-core machine is shared) - compare both.
 *  --clearing raycast runs ObservationHistoryConfig::FreeSpace::ClearOccupiedRayCast (the former
 *  ray-casting implementation of free-space clearing) for A/B comparisons.
 *
 * Usage: aquanav_map_bench [--scene FILE] [--quick] [--only swim|size|hover|explore] [--samples N]
 *                          [--resolution M] [--block M] [--clearing projective|raycast]
 *                          [--threads N]   (ConvexHullMapConfig::rebuild_threads, default 1)
 *                          [--covered-deferral N] [--covered-tolerance F]
 *                          (ConvexHullMapConfig::rebuild_covered_max_deferred_updates /
 *                           rebuild_covered_tolerance_factor; --covered-deferral 0: rule off)
 *                          [--param NAME=VALUE ...]  (--only explore: an online map parameter,
 *                           the names of docs/parameters.md and scripts/campaign --param)
 * Output: tables on stdout. Exit status 2 on bad input (one-line cause on stderr).
 */
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "aquanav_core/common/timing.h"
#include "aquanav_core/mapping/convex_hull_map.h"
#include "aquanav_core/mapping/free_space_map.h"
#include "aquanav_core/mapping/observation_history.h"
#include "aquanav_core/mapping/online_map.h"
#include "aquanav_core/scene/scene.h"
#include "aquanav_core/sim/camera_model.h"

#ifndef AQUANAV_SCENES_DIR
#define AQUANAV_SCENES_DIR "scenes"
#endif

namespace {

using namespace aquanav;

struct Options {
  std::string scene = std::string(AQUANAV_SCENES_DIR) + "/cluttered.yaml";
  bool quick = false;
  int samples = 15;
  double resolution_m = 0.1;
  double block_m = 1.0;
  std::string only;  ///< "", "swim", "size", "hover" or "explore"
  bool ray_cast = false;  ///< --clearing raycast
  int threads = ConvexHullMapConfig().rebuild_threads;  ///< --threads
  int covered_deferral = ConvexHullMapConfig().rebuild_covered_max_deferred_updates;
  double covered_tolerance = ConvexHullMapConfig().rebuild_covered_tolerance_factor;
  std::vector<std::pair<std::string, std::string>> params;  ///< --param NAME=VALUE (explore)
};

/// Resident set size of this process [kB] (VmRSS of /proc/self/status; 0 if unreadable).
long residentKb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return 0;
  char line[256];
  long kb = 0;
  while (std::fgets(line, sizeof(line), f) != nullptr) {
    if (std::sscanf(line, "VmRSS: %ld kB", &kb) == 1) break;
  }
  std::fclose(f);
  return kb;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

Eigen::Isometry3d bodyPose(const Eigen::Vector3d& p, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

struct Mapper {
  ObservationHistory history;
  ConvexHullMap hulls;
  Mapper(const ObservationHistoryConfig& h, const ConvexHullMapConfig& c) : history(h), hulls(c) {}
};

/// One camera frame into the map; returns {octomap ms, hull ms, blocks rebuilt}.
struct StepTimes {
  double octomap_ms = 0, hull_ms = 0, reconstruction_ms = 0, decomposition_ms = 0;
  double cpu_ms = 0;      ///< thread CPU time of insertion + hull update
  double cpu_oct_ms = 0;  ///< ... of the insertion alone
  std::size_t blocks = 0, points = 0;
};
StepTimes step(Mapper& m, const CameraFrame& f, const Eigen::Isometry3d& T_map_body) {
  StepTimes t;
  const Eigen::Isometry3d T_map_camera = T_map_body * f.T_body_camera;
  const double cpu0 = threadCpuMs();
  const InsertStats ins = m.history.insert(f.points_camera, T_map_camera, f.no_return_camera);
  t.cpu_oct_ms = threadCpuMs() - cpu0;
  const HullMapUpdateStats up = m.hulls.update(m.history, ins.changed_blocks);
  t.cpu_ms = threadCpuMs() - cpu0 + up.helper_cpu_ms;  // the rebuild helpers included
  t.octomap_ms = ins.time_ms;
  t.hull_ms = up.time_ms;
  t.reconstruction_ms = up.reconstruction_ms;
  t.decomposition_ms = up.decomposition_ms;
  t.blocks = up.blocks_rebuilt;
  t.points = f.points_camera.size();
  return t;
}

Eigen::Isometry3d randomPose(const Scene& scene, std::mt19937_64& rng) {
  const Eigen::Vector3d lo = scene.bounds.min(), hi = scene.bounds.max();
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  std::uniform_real_distribution<double> uz(lo.z() + 0.2 * (hi.z() - lo.z()), hi.z() - 0.5);
  std::uniform_real_distribution<double> yaw(-3.14159, 3.14159);
  return bodyPose(Eigen::Vector3d(ux(rng), uy(rng), uz(rng)), yaw(rng));
}

void sizeTable(const Scene& scene, const Options& opt, const ObservationHistoryConfig& hc,
               const ConvexHullMapConfig& cc) {
  std::vector<std::size_t> sizes = {1000, 10000, 100000, 1000000};
  if (opt.quick) sizes.pop_back();
  std::printf("\n1) Map update per 100x75 camera cloud vs points accumulated (%s, res %.2f m, "
              "blocks %.1f m, median of %d clouds, times in ms)\n",
              scene.name.c_str(), hc.resolution_m, hc.block_size_m, opt.samples);
  std::printf("(map columns: after the pre-fill, before the timed clouds, which add to the map)\n");
  std::printf("%10s %10s %9s %8s %9s | %11s %9s %9s %9s %7s | %10s\n", "points", "occ.voxels",
              "nodes", "mem MB", "polytopes", "octomap CPU", "hull CPU", "total CPU", "total wall",
              "blocks", "fill+build s");
  CameraModel camera(scene);
  for (std::size_t target : sizes) {
    Mapper m(hc, cc);
    std::mt19937_64 rng(42);
    std::size_t accumulated = 0;
    std::vector<BlockIndex> dirty;
    const auto t0 = std::chrono::steady_clock::now();
    while (accumulated < target) {
      const Eigen::Isometry3d T = randomPose(scene, rng);
      CameraFrame f = camera.capture(T);
      if (f.points_camera.empty()) continue;
      const std::size_t keep = std::min(f.points_camera.size(), target - accumulated);
      f.points_camera.resize(keep);
      const InsertStats ins = m.history.insert(f.points_camera, T * f.T_body_camera, f.no_return_camera);
      dirty.insert(dirty.end(), ins.changed_blocks.begin(), ins.changed_blocks.end());
      accumulated += keep;
    }
    m.hulls.update(m.history, dirty);  // build the hull map of the pre-filled history once
    m.hulls.flush(m.history);
    const double fill_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t occupied = m.history.numOccupiedVoxels(), nodes = m.history.numNodes();
    const double mem_mb = m.history.memoryBytes() / 1e6;
    const std::size_t polytopes = m.hulls.snapshot()->polytopes.size();
    std::vector<double> oct, hull, total, blocks, cpu;
    while (static_cast<int>(oct.size()) < opt.samples) {
      const Eigen::Isometry3d T = randomPose(scene, rng);
      const CameraFrame f = camera.capture(T);
      if (f.points_camera.size() < 500) continue;  // time real clouds, not views of open water
      const StepTimes s = step(m, f, T);
      oct.push_back(s.cpu_oct_ms);
      hull.push_back(s.cpu_ms - s.cpu_oct_ms);
      total.push_back(s.octomap_ms + s.hull_ms);
      blocks.push_back(static_cast<double>(s.blocks));
      cpu.push_back(s.cpu_ms);
    }
    std::printf("%10zu %10zu %9zu %8.1f %9zu | %11.1f %9.1f %9.1f %10.1f %7.0f | %10.1f\n", target,
                occupied, nodes, mem_mb, polytopes, percentile(oct, 0.5), percentile(hull, 0.5),
                percentile(cpu, 0.5), percentile(total, 0.5), percentile(blocks, 0.5), fill_s);
  }
}

/// Collision-free swim through cluttered.yaml (the straight start-goal line crosses pillar_1 and
/// the X braces); other scenes: the straight line from start to goal.
std::vector<Eigen::Vector3d> swimPolyline(const Scene& scene) {
  if (scene.name == "cluttered") {
    return {{0.0, 0.0, -4.0},  {3.0, -1.3, -4.0}, {5.0, -1.3, -4.0}, {7.5, 0.0, -4.0},
            {10.0, 0.0, -2.5}, {12.0, 0.0, -2.5}, {14.0, 0.0, -4.0}, {16.0, -3.0, -4.0},
            {18.0, -3.0, -4.0}, {20.0, 0.0, -2.5}, {22.0, 0.0, -2.5}, {24.0, 0.0, -4.0}};
  }
  return {scene.start.position_map, scene.goal.position_map};
}

void swimTable(const Scene& scene, const Options& opt, const ObservationHistoryConfig& hc,
               const ConvexHullMapConfig& cc) {
  const double speed_mps = 0.5, rate_hz = 5.0;
  const std::vector<Eigen::Vector3d> line = swimPolyline(scene);
  std::vector<Eigen::Isometry3d> poses;
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const Eigen::Vector3d d = line[k + 1] - line[k];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / (speed_mps / rate_hz))));
    const double yaw = std::atan2(d.y(), d.x());
    for (int i = 0; i < n; ++i) poses.push_back(bodyPose(line[k] + d * (static_cast<double>(i) / n), yaw));
  }
  if (opt.quick) poses.resize(std::min<std::size_t>(poses.size(), 80));
  std::printf("\n2) Steady state: camera at %.0f Hz, %.1f m/s along a swim through %s (%zu frames)\n",
              rate_hz, speed_mps, scene.name.c_str(), poses.size());
  std::printf("CPU = the mapping thread's CPU time; wall = elapsed (includes waiting for a core)\n");
  std::printf("%-9s %7s | %13s | %13s | %13s | %13s | %7s %7s | %9s %9s | %s\n", "camera",
              "pts/frm", "octomap CPU", "hull CPU", "total CPU ms", "total wall ms", "blocks",
              "blk max", "polytopes", "capture CPU", "hull wall = gp3 + decomposition (medians)");
  std::printf("%-9s %7s | %6s %6s | %6s %6s | %6s %6s | %6s %6s | %7s %7s | %9s %9s |\n", "", "",
              "median", "p90", "median", "p90", "median", "p90", "median", "p90", "median", "",
              "final", "median");
  for (bool features : {false, true}) {
    CameraModelConfig camcfg;
    camcfg.features_only = features;
    CameraModel camera(scene, camcfg);
    Mapper m(hc, cc);
    std::vector<double> oct, hull, total, blocks, capture, pts, rec, dec, cpu;
    double blocks_max = 0;
    for (const Eigen::Isometry3d& T : poses) {
      const double cpu0 = threadCpuMs();
      const CameraFrame f = camera.capture(T);
      capture.push_back(threadCpuMs() - cpu0);
      const StepTimes s = step(m, f, T);
      oct.push_back(s.cpu_oct_ms);
      hull.push_back(s.cpu_ms - s.cpu_oct_ms);
      total.push_back(s.octomap_ms + s.hull_ms);
      blocks.push_back(static_cast<double>(s.blocks));
      blocks_max = std::max(blocks_max, static_cast<double>(s.blocks));
      pts.push_back(static_cast<double>(s.points));
      rec.push_back(s.reconstruction_ms);
      cpu.push_back(s.cpu_ms);
      dec.push_back(s.decomposition_ms);
    }
    std::printf("%-9s %7.0f | %6.1f %6.1f | %6.1f %6.1f | %6.1f %6.1f | %6.1f %6.1f | %7.0f %7.0f | %9zu %9.2f | %.1f + %.1f\n",
                features ? "features" : "dense", percentile(pts, 0.5), percentile(oct, 0.5),
                percentile(oct, 0.9), percentile(hull, 0.5), percentile(hull, 0.9),
                percentile(cpu, 0.5), percentile(cpu, 0.9), percentile(total, 0.5),
                percentile(total, 0.9), percentile(blocks, 0.5), blocks_max,
                m.hulls.snapshot()->polytopes.size(), percentile(capture, 0.5), percentile(rec, 0.5),
                percentile(dec, 0.5));
  }
}

void hoverTable(const Options& opt, const ObservationHistoryConfig& hc, const ConvexHullMapConfig& cc) {
  Scene scene;
  scene.name = "wall";
  scene.floor_z = -8.0;
  Obstacle wall;
  wall.type = Obstacle::Type::Box;
  wall.name = "wall";
  wall.box_size_m = Eigen::Vector3d(0.3, 8.0, 5.0);
  wall.T_map_obstacle = Eigen::Isometry3d::Identity();
  wall.T_map_obstacle.translation() = Eigen::Vector3d(3.0, 0.0, -3.0);
  scene.obstacles.push_back(wall);
  CameraModelConfig camcfg;
  camcfg.range_noise_sigma_m = 0.02;
  camcfg.seed = 5;
  CameraModel camera(scene, camcfg);
  Mapper m(hc, cc);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  const Eigen::Vector3d station(0.8, 0.0, -1.5);
  const int rate_hz = 5, minutes = opt.quick ? 2 : 10;
  std::printf("\n3) Hover: camera at %d Hz for %d simulated minutes 2.2 m in front of a 8 x 5 m wall "
              "(2 cm range noise, +-2 cm / +-1 deg jitter), %s clearing\n", rate_hz, minutes,
              opt.ray_cast ? "ray-cast" : "projective");
  std::printf("%6s %7s %9s %10s %8s %9s %11s %10s %9s %8s | %11s %11s %9s\n", "minute", "clouds",
              "nodes", "occ.voxels", "oct. MB", "polytopes", "hull blocks", "built-from",
              "hull MB", "RSS MB", "total CPU ms", "(interval)", "rebuilt");
  std::printf("%6s %7s %9s %10s %8s %9s %11s %10s %9s %8s | %5s %5s %9s\n", "", "", "", "", "", "", "",
              "voxels", "", "", "med", "p90", "/cloud");
  std::vector<double> cpu;
  std::size_t rebuilt_before = 0;
  for (int k = 1; k <= minutes * 60 * rate_hz; ++k) {
    const Eigen::Vector3d p = station + 0.02 * Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    Eigen::Isometry3d T = bodyPose(p, 0.0175 * jitter(rng));
    T.linear() = T.linear() * Eigen::AngleAxisd(0.0175 * jitter(rng), Eigen::Vector3d::UnitY()).toRotationMatrix();
    const CameraFrame f = camera.capture(T);
    cpu.push_back(step(m, f, T).cpu_ms);
    const int minute = k / (60 * rate_hz);
    if (k % (60 * rate_hz) == 0 && (minute == 1 || minute == 5 || minute == minutes)) {
      const HullMapMemory mem = m.hulls.memory();
      const std::size_t rebuilt = m.hulls.totalBlocksRebuilt();
      std::printf("%6d %7d %9zu %10zu %8.2f %9zu %11zu %10zu %9.2f %8.1f | %5.1f %5.1f %9.2f\n", minute,
                  k, m.history.numNodes(), m.history.numOccupiedVoxels(), m.history.memoryBytes() / 1e6,
                  m.hulls.snapshot()->polytopes.size(), mem.block_states, mem.built_from_points,
                  mem.bytes / 1e6, residentKb() / 1e3, percentile(cpu, 0.5), percentile(cpu, 0.9),
                  static_cast<double>(rebuilt - rebuilt_before) / static_cast<double>(cpu.size()));
      rebuilt_before = rebuilt;
      cpu.clear();
    }
  }
}

/// The online map's own defaults (OnlineMapConfig, as scripts/campaign runs it), so the map
/// options of this tool (--resolution, --block, ...) do not apply here.
void exploreTable(const Scene& scene, const Options& opt) {
  const double speed_mps = 0.5, rate_hz = 5.0, report_every_m = 10.0;
  OnlineMapConfig mc;
  mc.surface_z_m = scene.surface_z;
  mc.known_floor_z_m = scene.floor_z;
  for (const auto& [name, value] : opt.params) setOnlineMapParam(mc, name, value);
  OnlineMap map(mc);
  CameraModel camera(scene);
  const Eigen::Vector3d a = scene.start.position_map, b = scene.goal.position_map;
  const double length_m = (b - a).norm();
  const double yaw = std::atan2(b.y() - a.y(), b.x() - a.x());
  const int frames = std::max(1, static_cast<int>(std::ceil(length_m / (speed_mps / rate_hz))));
  const int last = opt.quick ? std::min(frames, 100) : frames;
  std::printf("\n4) Explore: OnlineMap per cloud (history + hulls + observed-free water + snapshot), "
              "camera at %.0f Hz, %.1f m/s along %s's start-goal line (%.1f m, %d clouds)\n",
              rate_hz, speed_mps, scene.name.c_str(), length_m, last);
  std::printf("%7s %7s %10s %9s | %13s %13s %9s | %23s | %8s %8s %8s %8s\n", "swum m", "clouds",
              "free m^3", "polytopes", "wall ms", "CPU ms", "p90 share", "median ms of the stages",
              "hist MB", "hulls MB", "free MB", "RSS MB");
  std::printf("%7s %7s %10s %9s | %6s %6s %6s %6s %9s | %5s %5s %5s %5s |\n", "", "", "", "", "median",
              "p90", "median", "p90", "of 100ms", "hist", "surf", "decomp", "free");
  std::vector<double> wall, cpu, hist_ms, surf_ms, decomp_ms, free_ms;
  double next_report_m = report_every_m;
  for (int k = 0; k < last; ++k) {
    const double swum_m = std::min(length_m, k * speed_mps / rate_hz);
    const Eigen::Isometry3d T = bodyPose(a + (b - a) * (swum_m / length_m), yaw);
    const CameraFrame f = camera.capture(T);
    const double cpu0 = threadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    map.addBody(T, scene.vehicle_size_m);
    const OnlineMapUpdate up = map.integrate(f.points_camera, T * f.T_body_camera, f.no_return_camera);
    const OnlineMapSnapshot snap = map.snapshot();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(threadCpuMs() - cpu0 + up.helper_cpu_ms);
    hist_ms.push_back(up.insert.time_ms);
    surf_ms.push_back(up.hulls.reconstruction_ms);
    decomp_ms.push_back(up.hulls.decomposition_ms);
    free_ms.push_back(up.free.time_ms);
    if (swum_m + 1e-9 >= next_report_m || k + 1 == last) {
      const double res = map.free().config().resolution_m;
      std::printf("%7.1f %7d %10.0f %9zu | %6.1f %6.1f %6.1f %6.1f %8.0f%% | %5.1f %5.1f %6.1f %5.1f | "
                  "%8.2f %8.2f %8.2f %8.1f\n",
                  swum_m, k + 1, static_cast<double>(snap.free->numFreeVoxels()) * res * res * res,
                  snap.hulls->polytopes.size(), percentile(wall, 0.5), percentile(wall, 0.9),
                  percentile(cpu, 0.5), percentile(cpu, 0.9), percentile(wall, 0.9),
                  percentile(hist_ms, 0.5), percentile(surf_ms, 0.5), percentile(decomp_ms, 0.5),
                  percentile(free_ms, 0.5), map.history().memoryBytes() / 1e6,
                  map.hulls().memory().bytes / 1e6, map.free().memoryBytes() / 1e6,
                  residentKb() / 1e3);
      for (auto* v : {&wall, &cpu, &hist_ms, &surf_ms, &decomp_ms, &free_ms}) v->clear();
      next_report_m += report_every_m;
    }
  }
}

int usage(const char* why) {
  std::fprintf(stderr, "aquanav_map_bench: %s\nusage: aquanav_map_bench [--scene FILE] [--quick] "
                       "[--only swim|size|hover|explore] [--samples N] [--resolution M] [--block M] "
                       "[--clearing projective|raycast] [--threads N] [--covered-deferral N] "
                       "[--covered-tolerance F] [--param NAME=VALUE]\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)name;
      return argv[++i];
    };
    if (a == "--quick") {
      opt.quick = true;
    } else if (a == "--only") {
      const char* v = value("--only");
      if (!v || (std::string(v) != "swim" && std::string(v) != "size" && std::string(v) != "hover" &&
                 std::string(v) != "explore")) {
        return usage("--only needs swim, size, hover or explore");
      }
      opt.only = v;
    } else if (a == "--clearing") {
      const char* v = value("--clearing");
      if (!v || (std::string(v) != "projective" && std::string(v) != "raycast")) {
        return usage("--clearing needs projective or raycast");
      }
      opt.ray_cast = std::string(v) == "raycast";
    } else if (a == "--scene") {
      const char* v = value("--scene");
      if (!v) return usage("--scene needs a file");
      opt.scene = v;
    } else if (a == "--threads") {
      const char* v = value("--threads");
      const int n = v ? std::atoi(v) : 0;
      if (n < 1 || n > 64) return usage("--threads needs 1 to 64");
      opt.threads = n;
    } else if (a == "--covered-deferral") {
      const char* v = value("--covered-deferral");
      char* end = nullptr;
      const long n = v ? std::strtol(v, &end, 10) : -1;
      if (!v || end == v || *end != '\0' || n < 0 || n > 1000) {
        return usage("--covered-deferral needs 0 to 1000");
      }
      opt.covered_deferral = static_cast<int>(n);
    } else if (a == "--covered-tolerance") {
      const char* v = value("--covered-tolerance");
      char* end = nullptr;
      const double x = v ? std::strtod(v, &end) : -1.0;
      if (!v || end == v || *end != '\0' || !(x >= 0.0 && x <= 2.0)) {
        return usage("--covered-tolerance needs a number in [0, 2]");
      }
      opt.covered_tolerance = x;
    } else if (a == "--param") {
      const char* v = value("--param");
      const std::string kv = v ? v : "";
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) return usage("--param needs NAME=VALUE");
      try {  // an unknown name or a value out of range fails here, before any work
        OnlineMapConfig check;
        setOnlineMapParam(check, kv.substr(0, eq), kv.substr(eq + 1));
      } catch (const std::invalid_argument& e) {
        return usage((std::string("--param: ") + e.what()).c_str());
      }
      opt.params.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (a == "--samples" || a == "--resolution" || a == "--block") {
      const char* v = value(a.c_str());
      char* end = nullptr;
      const double x = v ? std::strtod(v, &end) : 0.0;
      if (!v || end == v || *end != '\0' || !(x > 0.0) || !std::isfinite(x)) {
        return usage((a + ": needs a positive number").c_str());
      }
      if (a == "--samples") opt.samples = std::max(1, static_cast<int>(x));
      if (a == "--resolution") opt.resolution_m = x;
      if (a == "--block") opt.block_m = x;
    } else {
      return usage(("unknown option '" + a + "'").c_str());
    }
  }
  try {
    const Scene scene = loadScene(opt.scene);
    ObservationHistoryConfig hc;
    hc.resolution_m = opt.resolution_m;
    hc.block_size_m = opt.block_m;
    if (opt.ray_cast) hc.free_space = ObservationHistoryConfig::FreeSpace::ClearOccupiedRayCast;
    ConvexHullMapConfig cc;
    cc.resolution_m = opt.resolution_m;
    cc.block_size_m = opt.block_m;
    cc.rebuild_threads = opt.threads;
    cc.rebuild_covered_max_deferred_updates = opt.covered_deferral;
    cc.rebuild_covered_tolerance_factor = opt.covered_tolerance;
    ObservationHistory check(hc);  // validates the config before any work
    ConvexHullMap check2(cc);
    std::printf("aquanav_map_bench: scene %s (%zu obstacles), camera 100x75 rays, 120x90 deg, "
                "tilt 40 deg, range 6 m\n", opt.only == "hover" ? "wall (built in)" : opt.scene.c_str(),
                opt.only == "hover" ? std::size_t{1} : scene.obstacles.size());
    if (opt.only == "hover") {
      hoverTable(opt, hc, cc);
      return 0;
    }
    if (opt.only == "explore") {
      exploreTable(scene, opt);
      return 0;
    }
    if (opt.only != "size") swimTable(scene, opt, hc, cc);
    if (opt.only != "swim") sizeTable(scene, opt, hc, cc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aquanav_map_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
