/**
 * @file test_convex_hull_map.cpp
 * @brief ConvexHullMap: polytopes of scanned obstacles contain the true surface and give the
 * true body distance within ~one voxel; concave shapes are split; only touched blocks are
 * rebuilt; snapshots are immutable and consistent under a concurrent writer;
 * polytopesFromPoints; memory bounded while hovering ten simulated minutes; config errors; the
 * height-field fast path; OnlineMap's free-space thread leaves the maps unchanged.
 */
#include "aquanav_core/mapping/convex_hull_map.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/mapping/observation_history.h"
#include "aquanav_core/mapping/online_map.h"
#include "aquanav_core/sim/camera_model.h"

#include "test_builders.h"

namespace aquanav {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d pose(const Eigen::Vector3d& p, double yaw = 0.0, double pitch = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

using test::box;
using test::cylinder;

/// 2 m blocks (the block indices of the tests below are for 2 m).
ObservationHistoryConfig history2m() {
  ObservationHistoryConfig c;
  c.block_size_m = 2.0;
  return c;
}
ConvexHullMapConfig hulls2m() {
  ConvexHullMapConfig c;
  c.block_size_m = 2.0;
  return c;
}

/// Scans a scene with the simulated camera from the given body poses into history + hull map.
/// Returns the (noise-free) hits, map frame.
std::vector<Eigen::Vector3d> scan(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses,
                                  ObservationHistory* history, ConvexHullMap* map) {
  CameraModel camera(scene);
  std::vector<Eigen::Vector3d> hits;
  for (const Eigen::Isometry3d& T_map_body : poses) {
    const CameraFrame f = camera.capture(T_map_body);
    const Eigen::Isometry3d T_map_camera = T_map_body * f.T_body_camera;
    const InsertStats s = history->insert(f.points_camera, T_map_camera, f.no_return_camera);
    map->update(*history, s.changed_blocks);
    for (const auto& p : f.points_camera) hits.push_back(T_map_camera * p);
  }
  map->flush(*history);  // small deferred changes too: the map must match the history
  return hits;
}

/// Poses around a target, facing it, camera 40 deg down -> body above the target's level.
std::vector<Eigen::Vector3d> aroundPositions(const Eigen::Vector3d& target, double dist,
                                             const std::vector<double>& bearings_rad, double up) {
  std::vector<Eigen::Vector3d> out;
  for (double b : bearings_rad) {
    out.push_back(target + Eigen::Vector3d(dist * std::cos(b), dist * std::sin(b), up));
  }
  return out;
}
std::vector<Eigen::Isometry3d> facing(const std::vector<Eigen::Vector3d>& positions,
                                      const Eigen::Vector3d& target) {
  std::vector<Eigen::Isometry3d> out;
  for (const auto& p : positions) {
    const Eigen::Vector3d d = target - p;
    out.push_back(pose(p, std::atan2(d.y(), d.x()), 0.0));
  }
  return out;
}

/// Signed distance of a map point to the union of the polytopes (a 1 mm cube as the "body").
double pointDistance(const CollisionWorld& world, const Eigen::Vector3d& p) {
  return world.bodyDistance(pose(p)).distance_m + 0.0005 * std::sqrt(3.0);
}

struct Scanned {
  ObservationHistory history;
  ConvexHullMap map;
  std::vector<Eigen::Vector3d> hits;
};

void expectPolytopesCoverTheSurfaceAndTrackTheDistance(const Obstacle& truth,
                                                       const std::vector<Eigen::Isometry3d>& poses,
                                                       const std::vector<Eigen::Isometry3d>& probes) {
  Scene scene;
  scene.obstacles.push_back(truth);
  Scanned s;
  s.hits = scan(scene, poses, &s.history, &s.map);
  const auto snap = s.map.snapshot();
  ASSERT_GT(snap->polytopes.size(), 0u);
  ASSERT_GT(s.hits.size(), 500u);
  const double res = s.map.config().resolution_m;

  CollisionWorld points(Eigen::Vector3d::Constant(0.001));
  points.addPolytopes(snap->polytopes);
  std::size_t outside = 0;
  for (std::size_t i = 0; i < s.hits.size(); i += 3) {
    if (pointDistance(points, s.hits[i]) > 1e-3) ++outside;
  }
  EXPECT_EQ(outside, 0u) << "true surface points not covered by any polytope";

  // No polytope reaches farther than ~two voxels from the obstacle (voxel centre + growth).
  CollisionWorld truth_points(Eigen::Vector3d::Constant(0.001));
  truth_points.addObstacle(truth);
  double worst_vertex = 0.0;
  for (const ConvexPolytope& p : snap->polytopes) {
    for (const auto& v : p.vertices_map) worst_vertex = std::max(worst_vertex, pointDistance(truth_points, v));
  }
  EXPECT_LT(worst_vertex, 2.5 * res);

  // Aqua2 body distances on the observed side: map vs ground truth.
  CollisionWorld from_map, from_truth;
  from_map.addPolytopes(snap->polytopes);
  from_truth.addObstacle(truth);
  for (const auto& T : probes) {
    const double d_map = from_map.bodyDistance(T).distance_m;
    const double d_true = from_truth.bodyDistance(T).distance_m;
    EXPECT_NEAR(d_map, d_true, 1.5 * res) << "probe at " << T.translation().transpose();
    EXPECT_LE(d_map, d_true + 0.02) << "map must not be optimistic, probe " << T.translation().transpose();
  }
}

TEST(ConvexHullMap, ScannedBoxIsCoveredAndDistancesMatch) {
  const Eigen::Vector3d c(3.0, 0.5, -2.0);
  const Obstacle truth = box("box", {1.0, 0.8, 1.2}, pose(c, 0.4));
  const auto positions = aroundPositions(c, 2.5, {kPi, 0.75 * kPi, 1.25 * kPi}, 1.8);
  std::vector<Eigen::Isometry3d> probes;
  for (const auto& p : aroundPositions(c, 1.6, {kPi, 0.8 * kPi, 1.2 * kPi}, 0.0)) probes.push_back(pose(p));
  for (const auto& p : aroundPositions(c, 1.2, {kPi}, 0.8)) probes.push_back(pose(p, 0.3));
  expectPolytopesCoverTheSurfaceAndTrackTheDistance(truth, facing(positions, c), probes);
}

TEST(ConvexHullMap, ScannedCylinderIsCoveredAndDistancesMatch) {
  const Eigen::Vector3d c(2.5, -0.5, -2.5);
  const Obstacle truth = cylinder("pillar", 0.4, 2.0, pose(c));
  const auto positions = aroundPositions(c, 2.3, {kPi, 0.7 * kPi, 1.3 * kPi}, 1.5);
  std::vector<Eigen::Isometry3d> probes;
  for (const auto& p : aroundPositions(c, 1.3, {kPi, 0.8 * kPi, 1.2 * kPi}, 0.3)) probes.push_back(pose(p));
  expectPolytopesCoverTheSurfaceAndTrackTheDistance(truth, facing(positions, c), probes);
}

TEST(ConvexHullMap, ConcaveCornerIsSplitSoItsFreeSpaceStaysFree) {
  // Two walls meeting at a right angle, seen from inside the corner.
  Scene scene;
  scene.obstacles.push_back(box("wall_x", {0.1, 1.8, 1.8}, pose({3.0, 0.9, -2.0})));
  scene.obstacles.push_back(box("wall_y", {1.8, 0.1, 1.8}, pose({2.1, 1.8, -2.0})));
  const std::vector<Eigen::Isometry3d> poses = {pose({0.9, 0.0, -0.9}, 0.6), pose({1.2, 0.2, -0.8}, 0.9)};
  const Eigen::Vector3d inside_corner(2.5, 1.3, -2.0);  // 0.45 m from each wall, open water

  const ConvexHullMapConfig split_cfg = hulls2m();  // the L lies within one 2 m block column
  ObservationHistory h1(history2m());
  ConvexHullMap split(split_cfg);
  scan(scene, poses, &h1, &split);
  ConvexHullMapConfig no_split_cfg = hulls2m();
  no_split_cfg.concavity_tolerance_m = 100.0;
  ObservationHistory h2(history2m());
  ConvexHullMap whole(no_split_cfg);
  scan(scene, poses, &h2, &whole);

  CollisionWorld w_split(Eigen::Vector3d::Constant(0.001)), w_whole(Eigen::Vector3d::Constant(0.001));
  w_split.addPolytopes(split.snapshot()->polytopes);
  w_whole.addPolytopes(whole.snapshot()->polytopes);
  EXPECT_LT(pointDistance(w_whole, inside_corner), 1e-3) << "control: the hull of an L fills its corner";
  EXPECT_GT(pointDistance(w_split, inside_corner), 0.25);
}

/// Scans a scene like scan() and sums the triangles the greedy projection made.
std::size_t scanTriangles(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses,
                          ObservationHistory* history, ConvexHullMap* map) {
  CameraModel camera(scene);
  std::size_t triangles = 0;
  for (const Eigen::Isometry3d& T_map_body : poses) {
    const CameraFrame f = camera.capture(T_map_body);
    const InsertStats s = history->insert(f.points_camera, T_map_body * f.T_body_camera, f.no_return_camera);
    triangles += map->update(*history, s.changed_blocks).triangles;
  }
  return triangles + map->flush(*history).triangles;
}

TEST(ConvexHullMap, SeabedSheetsSkipTheTriangulationWallsDoNot) {
  // A seabed patch seen from above: a block's voxels form one flat component, so its hull is
  // kept without the triangulation, and the hulls still cover every seen voxel.
  Scene seabed;
  seabed.obstacles.push_back(box("seabed", {6.0, 6.0, 0.3}, pose({3.0, 0.0, -3.15})));
  const std::vector<Eigen::Isometry3d> poses = {pose({0.0, 0.0, -1.5}), pose({1.0, 0.3, -1.5}, 0.3)};
  ConvexHullMapConfig fast = hulls2m(), full = hulls2m();
  full.whole_hull_tolerance_m = 0.0;
  ObservationHistory h_fast(history2m()), h_full(history2m());
  ConvexHullMap m_fast(fast), m_full(full);
  const std::size_t tri_fast = scanTriangles(seabed, poses, &h_fast, &m_fast);
  const std::size_t tri_full = scanTriangles(seabed, poses, &h_full, &m_full);
  // Far blocks, seen at grazing angles, have gaps wider than the tolerance between their rays'
  // voxels and are still triangulated; most of the patch is not.
  EXPECT_GT(tri_full, 1000u) << "control: the full pipeline triangulates the seabed";
  EXPECT_LT(4 * tri_fast, tri_full) << "most seabed blocks must take the whole-component path";
  {
    CollisionWorld w(Eigen::Vector3d::Constant(0.001));
    w.addPolytopes(m_fast.snapshot()->polytopes);
    std::size_t outside = 0, voxels = 0;
    for (const auto& kv : m_fast.snapshot()->block_ranges) {
      for (const Eigen::Vector3d& v : h_fast.occupiedVoxelsInBlock(kv.first)) {
        ++voxels;
        if (pointDistance(w, v) > 1e-3) ++outside;
      }
    }
    EXPECT_GT(voxels, 500u);
    EXPECT_EQ(outside, 0u) << "seen voxels outside the whole-component hulls";
  }
  // Both maps keep the water 0.5 m above the seabed free.
  CollisionWorld w_fast(Eigen::Vector3d::Constant(0.001)), w_full(Eigen::Vector3d::Constant(0.001));
  w_fast.addPolytopes(m_fast.snapshot()->polytopes);
  w_full.addPolytopes(m_full.snapshot()->polytopes);
  EXPECT_GT(pointDistance(w_fast, {2.0, 0.0, -2.5}), 0.35);
  EXPECT_NEAR(pointDistance(w_fast, {2.0, 0.0, -2.5}), pointDistance(w_full, {2.0, 0.0, -2.5}), 0.05);

  // Walls are not height fields: the L of two walls (whose whole hull would also fill the
  // corner) runs the full pipeline.
  Scene corner;
  corner.obstacles.push_back(box("wall_x", {0.1, 1.8, 1.8}, pose({3.0, 0.9, -2.0})));
  corner.obstacles.push_back(box("wall_y", {1.8, 0.1, 1.8}, pose({2.1, 1.8, -2.0})));
  ObservationHistory h_corner(history2m());
  ConvexHullMap m_corner(fast);
  EXPECT_GT(scanTriangles(corner, {pose({0.9, 0.0, -0.9}, 0.6), pose({1.2, 0.2, -0.8}, 0.9)},
                          &h_corner, &m_corner),
            0u);
}

TEST(OnlineMap, TheFreeSpaceThreadDoesNotChangeTheMaps) {
  Scene scene;
  scene.floor_z = -4.0;
  scene.obstacles.push_back(box("seabed", {6.0, 6.0, 0.3}, pose({3.0, 0.0, -3.15})));
  scene.obstacles.push_back(cylinder("pillar", 0.3, 2.0, pose({2.5, 0.4, -2.0})));
  CameraModel camera(scene);
  OnlineMapConfig threaded, serial;
  threaded.free_space_thread = true;
  serial.free_space_thread = false;
  OnlineMap a(threaded), b(serial);
  std::size_t free_voxels = 0;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Isometry3d T = pose({0.2 * k, 0.1 * k, -1.5}, 0.1 * k);
    const CameraFrame f = camera.capture(T);
    a.addBody(T, scene.vehicle_size_m);
    b.addBody(T, scene.vehicle_size_m);
    const OnlineMapUpdate ua = a.integrate(f.points_camera, T * f.T_body_camera, f.no_return_camera);
    const OnlineMapUpdate ub = b.integrate(f.points_camera, T * f.T_body_camera, f.no_return_camera);
    EXPECT_EQ(ua.free.free_voxels_updated, ub.free.free_voxels_updated);
    EXPECT_EQ(ua.hulls.polytopes_total, ub.hulls.polytopes_total);
    free_voxels = a.snapshot().free->numFreeVoxels();
  }
  EXPECT_GT(free_voxels, 1000u);
  EXPECT_EQ(a.snapshot().free->toBinary(), b.snapshot().free->toBinary());
  const auto pa = a.snapshot().hulls->polytopes, pb = b.snapshot().hulls->polytopes;
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 0u);
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i].vertices_map, pb[i].vertices_map);
}

TEST(ConvexHullMap, OnlyTouchedBlocksAreRebuilt) {
  Scene scene;
  scene.floor_z = -4.0;
  scene.obstacles.push_back(box("a", {0.6, 0.6, 1.0}, pose({3.0, 1.0, -2.5})));
  scene.obstacles.push_back(box("b", {0.6, 0.6, 1.0}, pose({3.0, -1.0, -2.5})));
  ObservationHistory history(history2m());
  ConvexHullMap map(hulls2m());
  const std::vector<Eigen::Isometry3d> poses = {pose({0.5, 0.0, -1.5})};
  scan(scene, poses, &history, &map);
  const auto before = map.snapshot();
  const std::size_t rebuilt_before = map.totalBlocksRebuilt();
  ASSERT_GT(before->block_ranges.size(), 2u);

  // The same view again: nothing changes, nothing is rebuilt, no new version.
  CameraModel camera(scene);
  const Eigen::Isometry3d T_map_camera = poses[0] * camera.T_body_camera();
  CameraFrame f = camera.capture(poses[0]);
  InsertStats ins = history.insert(f.points_camera, T_map_camera, f.no_return_camera);
  HullMapUpdateStats up = map.update(history, ins.changed_blocks);
  EXPECT_EQ(up.blocks_rebuilt, 0u);
  EXPECT_EQ(map.snapshot()->version, before->version);

  // A new object appears inside one block (x in [2, 4), y in [0, 2), z in [-2, 0)).
  Scene with_new = scene;
  with_new.obstacles.push_back(box("new", {0.3, 0.3, 0.3}, pose({2.5, 0.5, -1.8})));
  CameraModel camera2(with_new);
  f = camera2.capture(poses[0]);
  ins = history.insert(f.points_camera, T_map_camera, f.no_return_camera);
  up = map.update(history, ins.changed_blocks);
  const BlockIndex new_block{1, 0, -1};
  ASSERT_EQ(ins.changed_blocks.size(), 1u);
  EXPECT_EQ(ins.changed_blocks[0], new_block);
  EXPECT_EQ(up.blocks_rebuilt, 1u);
  EXPECT_EQ(map.totalBlocksRebuilt(), rebuilt_before + 1);
  const auto after = map.snapshot();
  EXPECT_EQ(after->version, before->version + 1);
  // Every other block kept exactly its polytopes.
  for (const auto& kv : before->block_ranges) {
    if (kv.first == new_block) continue;
    ASSERT_EQ(after->block_ranges.count(kv.first), 1u);
    const auto [b0, n0] = kv.second;
    const auto [b1, n1] = after->block_ranges.at(kv.first);
    ASSERT_EQ(n0, n1);
    for (std::size_t k = 0; k < n0; ++k) {
      EXPECT_EQ(before->polytopes[b0 + k].vertices_map, after->polytopes[b1 + k].vertices_map);
    }
  }
}

// Blocks are rebuilt on ConvexHullMapConfig::rebuild_threads threads: the same map whatever
// the count, the helpers' CPU time reported.
TEST(ConvexHullMap, RebuildThreadsDoNotChangeTheMap) {
  Scene scene;
  scene.floor_z = -4.0;
  scene.obstacles.push_back(box("a", {0.6, 0.6, 1.0}, pose({3.0, 1.0, -2.5})));
  scene.obstacles.push_back(cylinder("c", 0.3, 3.0, pose({3.5, -1.2, -2.5})));
  const std::vector<Eigen::Isometry3d> poses = {pose({0.5, 0.0, -1.5}), pose({1.0, 0.3, -1.6}, 0.2)};
  std::vector<std::shared_ptr<const MapSnapshot>> snapshots;
  double helper_cpu_ms = 0.0;
  for (const int threads : {1, 2, 3}) {
    ObservationHistory history;
    ConvexHullMapConfig config;
    config.rebuild_threads = threads;
    ConvexHullMap map(config);
    CameraModel camera(scene);
    for (const auto& T : poses) {
      const CameraFrame f = camera.capture(T);
      const InsertStats ins = history.insert(f.points_camera, T * f.T_body_camera, f.no_return_camera);
      const HullMapUpdateStats up = map.update(history, ins.changed_blocks);
      if (threads == 1) {
        EXPECT_EQ(up.helper_cpu_ms, 0.0);
      }
      if (threads == 3) helper_cpu_ms += up.helper_cpu_ms;
    }
    snapshots.push_back(map.snapshot());
  }
  ASSERT_GT(snapshots[0]->polytopes.size(), 3u);
  EXPECT_GT(helper_cpu_ms, 0.0);
  for (std::size_t k = 1; k < snapshots.size(); ++k) {
    ASSERT_EQ(snapshots[k]->polytopes.size(), snapshots[0]->polytopes.size());
    EXPECT_EQ(snapshots[k]->block_ranges, snapshots[0]->block_ranges);
    for (std::size_t i = 0; i < snapshots[0]->polytopes.size(); ++i) {
      EXPECT_EQ(snapshots[k]->polytopes[i].name, snapshots[0]->polytopes[i].name);
      EXPECT_EQ(snapshots[k]->polytopes[i].vertices_map, snapshots[0]->polytopes[i].vertices_map);
    }
  }
  ConvexHullMapConfig bad;
  bad.rebuild_threads = 0;
  EXPECT_THROW(ConvexHullMap{bad}, std::invalid_argument);
}

TEST(ConvexHullMap, SmallChangesAreDeferredForABoundedNumberOfUpdates) {
  ConvexHullMapConfig cfg;  // 1 m blocks
  cfg.rebuild_min_changed_voxels = 10;
  cfg.rebuild_max_deferred_updates = 2;
  cfg.rebuild_covered_max_deferred_updates = 0;  // the coverage rule: the next test
  ObservationHistory history;
  ConvexHullMap map(cfg);
  auto patch = [](double y0, double y1) {  // points on the plane x = 0.55 within block (0, 0, -1)
    std::vector<Eigen::Vector3d> pts;
    for (double y = y0; y < y1 - 1e-9; y += 0.1) {
      for (double z = -0.95; z < -0.05; z += 0.1) pts.emplace_back(0.55, y, z);
    }
    return pts;
  };
  const Eigen::Vector3d origin(-1.5, 0.5, -0.5);
  auto insert = [&](const std::vector<Eigen::Vector3d>& pts) {
    return map.update(history, history.insert(pts, origin).changed_blocks);
  };
  HullMapUpdateStats s = insert(patch(0.05, 0.45));  // new block: immediate
  EXPECT_EQ(s.blocks_rebuilt, 1u);
  const std::uint64_t v1 = map.snapshot()->version;
  auto grown = patch(0.05, 0.45);
  grown.emplace_back(0.55, 0.55, -0.55);  // +3 voxels: a small change
  grown.emplace_back(0.55, 0.55, -0.45);
  grown.emplace_back(0.55, 0.55, -0.35);
  s = insert(grown);
  EXPECT_EQ(s.blocks_rebuilt, 0u);
  EXPECT_EQ(s.blocks_deferred, 1u);
  EXPECT_EQ(map.snapshot()->version, v1);
  s = map.update(history, {});  // deferred once more
  EXPECT_EQ(s.blocks_deferred, 1u);
  s = map.update(history, {});  // limit reached: rebuilt
  EXPECT_EQ(s.blocks_rebuilt, 1u);
  EXPECT_EQ(map.snapshot()->version, v1 + 1);
  // A large change (a second column of 9 voxels + more) is rebuilt at once.
  s = insert(patch(0.05, 0.95));
  EXPECT_EQ(s.blocks_rebuilt, 1u);
  EXPECT_EQ(s.blocks_deferred, 0u);
  // flush() rebuilds what is pending.
  auto more = patch(0.05, 0.95);
  more.emplace_back(0.45, 0.95, -0.95);
  s = insert(more);
  EXPECT_EQ(s.blocks_deferred, 1u);
  EXPECT_EQ(map.flush(history).blocks_rebuilt, 1u);
  EXPECT_EQ(map.flush(history).blocks_rebuilt, 0u);
}

TEST(ConvexHullMap, ChangesCoveredByTheHullsAreDeferredForABoundedNumberOfUpdates) {
  ConvexHullMapConfig cfg;  // 1 m blocks, 0.1 m voxels, hulls grown by 0.05 m
  cfg.rebuild_min_changed_voxels = 1;  // the voxel-count rule off: coverage alone decides
  cfg.rebuild_covered_max_deferred_updates = 2;
  cfg.rebuild_covered_tolerance_factor = 0.6;
  auto column = [](double y) {  // 9 voxel centres on the plane x = 0.55 within block (0, 0, -1)
    std::vector<Eigen::Vector3d> pts;
    for (double z = -0.85; z < -0.05; z += 0.1) pts.emplace_back(0.55, y, z);
    return pts;
  };
  auto columns = [&](std::initializer_list<double> ys) {
    std::vector<Eigen::Vector3d> pts;
    for (double y : ys) {
      const auto c = column(y);
      pts.insert(pts.end(), c.begin(), c.end());
    }
    return pts;
  };
  const Eigen::Vector3d origin(-1.5, 0.5, -0.5);
  for (int covered_max : {2, 0}) {
    cfg.rebuild_covered_max_deferred_updates = covered_max;
    ObservationHistory history;
    ConvexHullMap map(cfg);
    auto insert = [&](const std::vector<Eigen::Vector3d>& pts) {
      return map.update(history, history.insert(pts, origin).changed_blocks);
    };
    // A wall patch y in [0.05, 0.45]: its hull reaches y = 0.5 (grown by 0.05 m).
    ASSERT_EQ(insert(columns({0.05, 0.15, 0.25, 0.35, 0.45})).blocks_rebuilt, 1u);
    const std::uint64_t v1 = map.snapshot()->version;
    // The next column, y = 0.55 (9 voxels, centres 0.05 m beyond the hull: within the 0.06 m
    // tolerance), creeps in: deferred twice, then rebuilt; without the rule, rebuilt at once.
    HullMapUpdateStats s = insert(columns({0.05, 0.15, 0.25, 0.35, 0.45, 0.55}));
    if (covered_max == 0) {
      EXPECT_EQ(s.blocks_rebuilt, 1u);
      EXPECT_EQ(s.blocks_deferred_covered, 0u);
      continue;
    }
    EXPECT_EQ(s.blocks_rebuilt, 0u);
    EXPECT_EQ(s.blocks_deferred, 1u);
    EXPECT_EQ(s.blocks_deferred_covered, 1u);
    EXPECT_EQ(map.snapshot()->version, v1);
    EXPECT_EQ(map.update(history, {}).blocks_deferred_covered, 1u);
    s = map.update(history, {});  // the limit reached
    EXPECT_EQ(s.blocks_rebuilt, 1u);
    EXPECT_EQ(map.snapshot()->version, v1 + 1);
    // Its hull now reaches y = 0.6. A column with a one-voxel gap (y = 0.75: 0.15 m beyond the
    // hull) is new surface: rebuilt at once, however few voxels it has.
    std::vector<Eigen::Vector3d> gap = columns({0.05, 0.15, 0.25, 0.35, 0.45, 0.55});
    gap.emplace_back(0.55, 0.75, -0.45);
    s = insert(gap);
    EXPECT_EQ(s.blocks_rebuilt, 1u);
    EXPECT_EQ(s.blocks_deferred, 0u);
    EXPECT_EQ(map.snapshot()->version, v1 + 2);
  }
  ConvexHullMapConfig bad;
  bad.rebuild_covered_tolerance_factor = -0.1;
  EXPECT_THROW(ConvexHullMap{bad}, std::invalid_argument);
  bad = ConvexHullMapConfig();
  bad.rebuild_covered_max_deferred_updates = -1;
  EXPECT_THROW(ConvexHullMap{bad}, std::invalid_argument);
}

TEST(ConvexHullMap, SnapshotsAreImmutableAndConsistentUnderAConcurrentWriter) {
  ConvexHullMap map(hulls2m());
  auto blob = [](const Eigen::Vector3d& c) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = -3; i <= 3; ++i) {
      for (int j = -3; j <= 3; ++j) pts.push_back(c + Eigen::Vector3d(0.1 * i, 0.1 * j, 0.02 * (i * i + j * j)));
    }
    return pts;
  };
  map.updateBlocks({{BlockIndex{0, 0, -1}, blob({1.05, 1.05, -1.05})}});
  const std::shared_ptr<const MapSnapshot> old = map.snapshot();
  const MapSnapshot copy = *old;  // deep copy
  ASSERT_EQ(old->version, 1u);
  ASSERT_FALSE(old->polytopes.empty());

  std::atomic<bool> stop{false};
  std::atomic<int> inconsistent{0};
  std::atomic<int> reads{0};
  std::thread reader([&] {
    std::uint64_t last = 0;
    while (!stop.load()) {
      const auto s = map.snapshot();
      std::size_t n = 0;
      for (const auto& kv : s->block_ranges) {
        if (kv.second.first != n) ++inconsistent;
        n += kv.second.second;
      }
      if (n != s->polytopes.size() || s->version < last) ++inconsistent;
      last = s->version;
      ++reads;
    }
  });
  for (int k = 1; k <= 20; ++k) {
    map.updateBlocks({{BlockIndex{k, 0, -1}, blob({2.0 * k + 1.05, 1.05, -1.05})}});
  }
  map.updateBlocks({{BlockIndex{0, 0, -1}, {}}});  // remove the first block
  stop = true;
  reader.join();
  EXPECT_EQ(inconsistent.load(), 0);
  EXPECT_GT(reads.load(), 0);

  // The old snapshot did not change.
  EXPECT_EQ(old->version, copy.version);
  ASSERT_EQ(old->polytopes.size(), copy.polytopes.size());
  for (std::size_t i = 0; i < copy.polytopes.size(); ++i) {
    EXPECT_EQ(old->polytopes[i].vertices_map, copy.polytopes[i].vertices_map);
    EXPECT_EQ(old->polytopes[i].name, copy.polytopes[i].name);
  }
  EXPECT_EQ(old->block_ranges, copy.block_ranges);
  const auto now = map.snapshot();
  EXPECT_EQ(now->version, 22u);
  EXPECT_EQ(now->block_ranges.count(BlockIndex{0, 0, -1}), 0u);
  EXPECT_EQ(now->block_ranges.size(), 20u);
}

TEST(ConvexHullMap, PolytopesFromPointsCoverACloud) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 40; ++i) {      // a sphere of radius 0.8 m around (1, 1, -1): 4 blocks
    for (int j = 0; j < 80; ++j) {
      const double th = kPi * (i + 0.5) / 40.0, ph = 2.0 * kPi * j / 80.0;
      pts.emplace_back(1.0 + 0.8 * std::sin(th) * std::cos(ph), 1.0 + 0.8 * std::sin(th) * std::sin(ph),
                       -1.0 + 0.8 * std::cos(th));
    }
  }
  pts.emplace_back(std::nan(""), 0.0, 0.0);
  const ConvexHullMapConfig cfg;
  const auto polytopes = polytopesFromPoints(pts, cfg);
  ASSERT_FALSE(polytopes.empty());
  CollisionWorld world(Eigen::Vector3d::Constant(0.001));
  world.addPolytopes(polytopes);
  for (std::size_t i = 0; i + 1 < pts.size(); i += 7) {
    ASSERT_LE(pointDistance(world, pts[i]), 1e-3) << i;
  }
  // Nothing far outside the ball is covered (the hulls stay within ~a voxel of the surface).
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0),
                                   Eigen::Vector3d(0.6, 0.6, 0.5).normalized()}) {
    EXPECT_GT(pointDistance(world, Eigen::Vector3d(1.0, 1.0, -1.0) + 1.1 * d), 0.1);
  }
  // A few points: the small-cluster fast path gives one grown box.
  const auto tiny = polytopesFromPoints({{0.33, 0.33, -0.33}, {0.41, 0.36, -0.35}}, cfg);
  ASSERT_EQ(tiny.size(), 1u);
  EXPECT_EQ(tiny[0].vertices_map.size(), 8u);
  EXPECT_TRUE(polytopesFromPoints({}, cfg).empty());
}

/// Everything that could grow with the number of clouds, history and hull map.
struct MapSize {
  std::size_t nodes, occupied, indexed, octree_bytes, polytopes, hull_blocks, hull_states,
      built_from, vertices, hull_bytes;
};
MapSize mapSize(const ObservationHistory& h, const ConvexHullMap& m) {
  const HullMapMemory mem = m.memory();
  return {h.numNodes(), h.numOccupiedVoxels(), h.numIndexedVoxels(), h.memoryBytes(),
          m.snapshot()->polytopes.size(), mem.blocks, mem.block_states, mem.built_from_points,
          mem.polytope_vertices, mem.bytes};
}

TEST(ConvexHullMap, MemoryIsBoundedByTheExploredVolumeWhileHovering) {
  // Issue 5: "hovering ten simulated minutes in front of a wall does not grow it". The camera at
  // 5 Hz for 10 min (3000 clouds) with 2 cm range noise and uniform pose jitter of +-2 cm /
  // +-1 deg (fixed seeds); the camera's angular ray spacing (1.2 deg) over a 24 x 18 deg field of
  // view to keep the test fast (the full camera: aquanav_map_bench --only hover). The wall's face
  // (x = 2.81) lies 1 cm from a voxel boundary, so the noise keeps flipping voxels and blocks
  // keep being rebuilt (hundreds of rebuilds, checked): a map keeping anything per cloud or per
  // rebuild fails this. Note: on a face mid-voxel seen obliquely, 2 cm noise tails slowly fill the
  // voxel layer behind the surface (never observable as free): bounded by the explored volume.
  Scene scene;
  scene.floor_z = -6.0;
  scene.obstacles.push_back(box("wall", {0.3, 8.0, 5.0}, pose({2.96, 0.0, -3.0})));
  CameraModelConfig cam_cfg;
  cam_cfg.hfov_deg = 24.0;
  cam_cfg.vfov_deg = 18.0;
  cam_cfg.cols = 20;
  cam_cfg.rows = 15;
  cam_cfg.range_noise_sigma_m = 0.02;
  cam_cfg.seed = 5;
  CameraModel camera(scene, cam_cfg);
  ObservationHistory history;
  ConvexHullMap map;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  auto hover = [&](const Eigen::Vector3d& at, int clouds) {
    for (int i = 0; i < clouds; ++i) {
      const Eigen::Vector3d p = at + 0.02 * Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
      const Eigen::Isometry3d T_map_body = pose(p, 0.0175 * jitter(rng), 0.0175 * jitter(rng));
      const CameraFrame f = camera.capture(T_map_body);
      const InsertStats s = history.insert(f.points_camera, T_map_body * f.T_body_camera, f.no_return_camera);
      map.update(history, s.changed_blocks);
    }
  };
  const Eigen::Vector3d station(0.8, 0.0, -1.5);
  hover(station, 300);  // the first simulated minute: warm-up
  const MapSize warm = mapSize(history, map);
  const std::size_t rebuilt_warm = map.totalBlocksRebuilt();
  ASSERT_GT(warm.occupied, 200u);
  ASSERT_GT(warm.polytopes, 3u);
  for (int minute = 2; minute <= 10; ++minute) {
    hover(station, 300);
    const MapSize now = mapSize(history, map);
    SCOPED_TRACE("minute " + std::to_string(minute));
    // Voxel measures: at most 5 % above the first minute. The decomposition of a (noisy) voxel
    // set into polytopes fluctuates from rebuild to rebuild: 20 % (accumulation would be ~10x).
    auto bounded = [](std::size_t value, std::size_t warm_value, double fraction, const char* what) {
      EXPECT_LE(static_cast<double>(value), (1.0 + fraction) * static_cast<double>(warm_value) + 2.0)
          << what << " grew: " << warm_value << " -> " << value;
    };
    bounded(now.nodes, warm.nodes, 0.05, "octree nodes");
    bounded(now.occupied, warm.occupied, 0.05, "occupied voxels");
    bounded(now.indexed, warm.indexed, 0.05, "occupied-key index");
    bounded(now.octree_bytes, warm.octree_bytes, 0.05, "octree bytes");
    bounded(now.hull_blocks, warm.hull_blocks, 0.05, "hull blocks");
    bounded(now.hull_states, warm.hull_states, 0.05, "hull block states");
    bounded(now.built_from, warm.built_from, 0.05, "built-from voxels");
    bounded(now.polytopes, warm.polytopes, 0.2, "polytopes");
    bounded(now.vertices, warm.vertices, 0.2, "polytope vertices");
    bounded(now.hull_bytes, warm.hull_bytes, 0.2, "hull map bytes");
  }
  EXPECT_EQ(history.numInsertions(), 3000u);
  EXPECT_GT(map.totalBlocksRebuilt(), rebuilt_warm + 200) << "the hover must keep the map changing";
  EXPECT_EQ(history.numIndexedVoxels(), history.numOccupiedVoxels());
  // Control: the same measures do see growth when new volume is explored (1.5 m to the side).
  hover(station + Eigen::Vector3d(0.0, 1.5, 0.0), 25);
  const MapSize moved = mapSize(history, map);
  EXPECT_GT(moved.occupied, warm.occupied + warm.occupied / 10);
  EXPECT_GT(moved.octree_bytes, warm.octree_bytes + warm.octree_bytes / 20);
  EXPECT_GT(moved.hull_states, warm.hull_states);
}

TEST(ConvexHullMap, BadConfigAndMismatchedHistoryAreClearErrors) {
  ConvexHullMapConfig cfg;
  cfg.gp3_mu = 0.5;
  try {
    ConvexHullMap map(cfg);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gp3_mu"), std::string::npos);
  }
  ConvexHullMapConfig nan_cfg;
  nan_cfg.whole_hull_tolerance_m = std::nan("");
  try {
    ConvexHullMap map(nan_cfg);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("whole_hull_tolerance_m"), std::string::npos);
  }
  ObservationHistoryConfig hcfg;
  hcfg.resolution_m = 0.2;
  ObservationHistory history(hcfg);
  ConvexHullMap map;
  EXPECT_THROW(map.update(history, {}), std::invalid_argument);
}

}  // namespace
}  // namespace aquanav
