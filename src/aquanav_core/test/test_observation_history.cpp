/**
 * @file test_observation_history.cpp
 * @brief ObservationHistory: free-space clearing of a moved obstacle (all three modes), projective
 * clearing keeps voxels behind / at the return and matches ray casting, non-finite points dropped
 * and counted, range limit, per-block change detection, voxels per block, bounded memory.
 */
#include "aquanav_core/mapping/observation_history.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace aquanav {
namespace {

/// Points of the rectangle x = x0, y in [y0, y1], z in [z0, z1] at spacing s.
std::vector<Eigen::Vector3d> wall(double x0, double y0, double y1, double z0, double z1, double s) {
  std::vector<Eigen::Vector3d> pts;
  for (double y = y0; y <= y1 + 1e-9; y += s) {
    for (double z = z0; z <= z1 + 1e-9; z += s) pts.emplace_back(x0, y, z);
  }
  return pts;
}

std::vector<Eigen::Vector3d> concat(std::vector<Eigen::Vector3d> a, const std::vector<Eigen::Vector3d>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const Eigen::Vector3d kOrigin(0.05, 0.05, -1.95);

class BothFreeSpaceModes : public ::testing::TestWithParam<ObservationHistoryConfig::FreeSpace> {
 protected:
  ObservationHistoryConfig config() const {
    ObservationHistoryConfig c;
    c.free_space = GetParam();
    return c;
  }
};
INSTANTIATE_TEST_SUITE_P(ObservationHistory, BothFreeSpaceModes,
                         ::testing::Values(ObservationHistoryConfig::FreeSpace::ClearOccupied,
                                           ObservationHistoryConfig::FreeSpace::Full,
                                           ObservationHistoryConfig::FreeSpace::ClearOccupiedRayCast));

TEST_P(BothFreeSpaceModes, FreeSpaceClearingRemovesAMovedObstacle) {
  ObservationHistory map(config());
  const auto back = wall(4.0, -1.5, 1.5, -3.5, -0.5, 0.05);
  const auto front = wall(2.0, -0.3, 0.3, -2.3, -1.7, 0.05);  // obstacle in front of the wall
  const Eigen::Vector3d obstacle_point(2.0, 0.0, -2.0);
  for (int i = 0; i < 3; ++i) map.insert(concat(back, front), kOrigin);
  ASSERT_EQ(map.occupancy(obstacle_point), 1);
  ASSERT_EQ(map.occupancy(Eigen::Vector3d(4.0, 0.0, -2.0)), 0 + 1);
  // The obstacle swims away: the rays now reach the back wall through where it was.
  InsertStats last;
  bool block_reported = false;
  for (int i = 0; i < 10 && map.occupancy(obstacle_point) != 0; ++i) {
    last = map.insert(back, kOrigin);
    for (const auto& b : last.changed_blocks) block_reported |= (b == map.blockOf(obstacle_point));
  }
  EXPECT_EQ(map.occupancy(obstacle_point), 0);
  EXPECT_TRUE(block_reported) << "the obstacle's block must be reported changed when it clears";
  EXPECT_EQ(map.occupancy(Eigen::Vector3d(4.0, 0.0, -2.0)), 1);
}

TEST_P(BothFreeSpaceModes, NoReturnRaysClearObstaclesWithOpenWaterBehind) {
  ObservationHistoryConfig cfg = config();
  cfg.max_range_m = 6.0;
  const auto front = wall(2.0, -0.3, 0.3, -2.3, -1.7, 0.05);
  const Eigen::Vector3d obstacle_point(2.0, 0.0, -2.0);
  // Rays through the obstacle's place that return nothing (open water up to the range limit).
  std::vector<Eigen::Vector3d> no_return;
  for (const auto& p : front) no_return.push_back(kOrigin + 6.0 * (p - kOrigin).normalized());

  ObservationHistory with_rays(cfg), without_rays(cfg);
  for (ObservationHistory* m : {&with_rays, &without_rays}) {
    for (int i = 0; i < 3; ++i) m->insert(front, kOrigin);
    ASSERT_EQ(m->occupancy(obstacle_point), 1);
  }
  for (int i = 0; i < 10; ++i) {
    const InsertStats s = with_rays.insert(std::vector<Eigen::Vector3d>{}, kOrigin, no_return);
    EXPECT_EQ(s.free_rays, no_return.size());
    without_rays.insert(std::vector<Eigen::Vector3d>{}, kOrigin);
  }
  EXPECT_EQ(with_rays.occupancy(obstacle_point), 0);
  EXPECT_EQ(without_rays.occupancy(obstacle_point), 1);  // no evidence, no clearing
  // Known free space is stored only in Full mode; nothing beyond the range in either.
  EXPECT_EQ(with_rays.occupancy(kOrigin + 5.9 * (obstacle_point - kOrigin).normalized()),
            GetParam() == ObservationHistoryConfig::FreeSpace::Full ? 0 : -1);
  EXPECT_EQ(with_rays.occupancy(kOrigin + 6.3 * (obstacle_point - kOrigin).normalized()), -1);
}

/// Occupied voxel centres of a history, sorted (for set comparisons).
std::set<std::vector<double>> occupiedSet(const ObservationHistory& map) {
  std::set<std::vector<double>> out;
  for (const BlockIndex& b : map.occupiedBlocks()) {
    for (const Eigen::Vector3d& c : map.occupiedVoxelsInBlock(b)) {
      out.insert({std::round(c.x() * 1e3), std::round(c.y() * 1e3), std::round(c.z() * 1e3)});
    }
  }
  return out;
}

TEST(ObservationHistory, ProjectiveClearingKeepsVoxelsBehindOrAtTheReturn) {
  // Occupied voxels at 3 depths along the line of sight through (3.05, 0.05, -1.95): in front of
  // a wall at x = 4 (cleared), within the margin of the wall's hits (kept), behind the wall (kept).
  for (const auto mode : {ObservationHistoryConfig::FreeSpace::ClearOccupied,
                          ObservationHistoryConfig::FreeSpace::ClearOccupiedRayCast}) {
    SCOPED_TRACE(mode == ObservationHistoryConfig::FreeSpace::ClearOccupied ? "projective" : "ray cast");
    ObservationHistoryConfig cfg;
    cfg.free_space = mode;
    cfg.clear_margin_voxels = 1.0;  // the projective mode's noise margin under test
    ObservationHistory map(cfg);
    const Eigen::Vector3d in_front(3.05, 0.05, -1.95), at_margin(3.95, 0.05, -1.95),
        behind(5.05, 0.05, -1.95);
    for (int i = 0; i < 3; ++i) map.insert(std::vector<Eigen::Vector3d>{in_front, at_margin, behind}, kOrigin);
    ASSERT_EQ(map.occupancy(in_front), 1);
    ASSERT_EQ(map.occupancy(at_margin), 1);
    ASSERT_EQ(map.occupancy(behind), 1);
    const auto back = wall(4.02, -1.0, 1.0, -3.0, -1.0, 0.02);  // hits 2 cm behind x = 4.0
    for (int i = 0; i < 10; ++i) map.insert(back, kOrigin);
    EXPECT_EQ(map.occupancy(in_front), 0);
    EXPECT_EQ(map.occupancy(behind), 1) << "a voxel behind the return must not be cleared";
    // Voxel [3.9, 4.0): the rays leave it 2 cm before their return. Ray casting clears it (not
    // the return's voxel); projective clearing keeps it (inside clear_margin_voxels = 1).
    EXPECT_EQ(map.occupancy(at_margin), mode == ObservationHistoryConfig::FreeSpace::ClearOccupied ? 1 : 0);
  }
}

TEST(ObservationHistory, ProjectiveClearingMatchesRayCastingWithoutMargin) {
  // The projective test is exact (slab test against every ray whose direction falls in the
  // voxel's angular footprint): without margin it clears what ray casting clears. Unorganised
  // clouds of random directions (as SVIn's), a box that appears and then swims away, walls.
  ObservationHistoryConfig projective_cfg, ray_cast_cfg;
  projective_cfg.clear_margin_voxels = 0.0;
  ray_cast_cfg.free_space = ObservationHistoryConfig::FreeSpace::ClearOccupiedRayCast;
  ObservationHistory projective(projective_cfg), ray_cast(ray_cast_cfg);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Axis-aligned boxes as slabs: ray-box intersection by the slab method.
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  const std::vector<Box> walls = {{{4.0, -3.0, -4.0}, {4.2, 3.0, 0.0}}, {{-1.0, 2.5, -4.0}, {4.0, 2.7, 0.0}},
                                  {{-1.0, -3.0, -4.2}, {4.0, 3.0, -4.0}}};
  const Box mover{{2.0, -0.6, -2.6}, {2.4, 0.4, -1.4}};
  auto cast = [](const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    const Eigen::Array3d inv = d.cwiseInverse().array();
    const Eigen::Array3d t0 = (b.lo - o).array() * inv, t1 = (b.hi - o).array() * inv;
    const double tin = t0.min(t1).maxCoeff(), tout = t0.max(t1).minCoeff();
    return tin <= tout && tout > 0.0 ? std::max(tin, 0.0) : std::numeric_limits<double>::infinity();
  };
  std::size_t cleared_somewhere = 0;
  for (int frame = 0; frame < 24; ++frame) {
    const Eigen::Vector3d origin(0.3 * u(rng), 0.5 * u(rng), -2.0 + 0.5 * u(rng));
    std::vector<Eigen::Vector3d> hits, no_return;
    for (int k = 0; k < 1500; ++k) {
      const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.8 * u(rng), 0.8 * u(rng)).normalized();
      double t = std::numeric_limits<double>::infinity();
      for (const Box& w : walls) t = std::min(t, cast(w, origin, d));
      if (frame < 8) t = std::min(t, cast(mover, origin, d));
      if (t < 6.0) hits.push_back(origin + (t + 0.01) * d);
      else no_return.push_back(origin + 6.0 * d);
    }
    const std::size_t before = projective.numOccupiedVoxels();
    projective.insert(hits, origin, no_return);
    ray_cast.insert(hits, origin, no_return);
    if (projective.numOccupiedVoxels() < before) ++cleared_somewhere;
  }
  const auto a = occupiedSet(projective), b = occupiedSet(ray_cast);
  std::vector<std::vector<double>> diff;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
  ASSERT_GT(a.size(), 1000u);
  EXPECT_GT(cleared_somewhere, 3u) << "the sequence must exercise clearing";
  EXPECT_LE(diff.size(), a.size() / 200) << "projective " << a.size() << " vs ray cast " << b.size();
  EXPECT_EQ(projective.occupancy(Eigen::Vector3d(2.05, -0.05, -2.05)), 0) << "the mover is cleared";
  EXPECT_EQ(projective.numIndexedVoxels(), projective.numOccupiedVoxels());
}

TEST(ObservationHistory, NonFinitePointsAreDroppedAndCounted) {
  ObservationHistory map;
  const std::vector<Eigen::Vector3d> finite = wall(3.0, -1.0, 1.0, -3.0, -1.0, 0.1);
  std::vector<Eigen::Vector3d> pts = finite;
  const std::size_t good = pts.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  pts.insert(pts.begin() + 5, Eigen::Vector3d(nan, 0, 0));
  pts.emplace_back(1.0, nan, -2.0);
  pts.emplace_back(1.0, 0.0, inf);
  pts.emplace_back(-inf, 0.0, -2.0);
  const InsertStats s = map.insert(pts, kOrigin);
  EXPECT_EQ(s.points_in, good + 4);
  EXPECT_EQ(s.points_nonfinite, 4u);
  EXPECT_EQ(s.points_inserted, good);
  for (const auto& p : finite) ASSERT_EQ(map.occupancy(p), 1);

  const InsertStats bad_origin = map.insert(pts, Eigen::Vector3d(nan, 0, 0));
  EXPECT_EQ(bad_origin.points_nonfinite, pts.size());
  EXPECT_EQ(bad_origin.points_inserted, 0u);
  EXPECT_EQ(map.occupancy(Eigen::Vector3d(nan, 0, 0)), -1);
}

TEST(ObservationHistory, HitsBeyondMaxRangeOnlyClearFreeSpace) {
  ObservationHistoryConfig cfg;
  cfg.max_range_m = 3.0;
  cfg.free_space = ObservationHistoryConfig::FreeSpace::Full;  // to see the free voxels
  ObservationHistory map(cfg);
  const auto far = wall(5.0, -0.5, 0.5, -2.5, -1.5, 0.1);
  const InsertStats s = map.insert(far, kOrigin);
  EXPECT_EQ(s.points_beyond_range, far.size());
  EXPECT_EQ(s.points_inserted, 0u);
  EXPECT_EQ(map.numOccupiedVoxels(), 0u);
  EXPECT_EQ(map.occupancy(Eigen::Vector3d(2.5, 0.0, -2.0)), 0);
  EXPECT_EQ(map.occupancy(Eigen::Vector3d(5.0, 0.0, -2.0)), -1);
}

TEST(ObservationHistory, ReportsExactlyTheBlocksWhoseOccupiedVoxelsChanged) {
  ObservationHistoryConfig cfg;
  cfg.block_size_m = 2.0;
  ObservationHistory map(cfg);
  // A wall crossing four blocks (y and z boundaries at 0 and -2).
  const auto pts = wall(3.0, -1.0, 1.0, -3.0, -1.0, 0.05);
  const InsertStats first = map.insert(pts, kOrigin);
  std::set<BlockIndex> expected;
  for (const auto& p : pts) expected.insert(map.blockOf(p));
  EXPECT_EQ(expected.size(), 4u);
  EXPECT_EQ(std::set<BlockIndex>(first.changed_blocks.begin(), first.changed_blocks.end()), expected);
  // The same view again: occupancy only reinforced, no block changes (free voxels never count).
  const InsertStats again = map.insert(pts, kOrigin);
  EXPECT_TRUE(again.changed_blocks.empty());
  // A new small obstacle in one block only.
  const auto blob = wall(1.5, 0.2, 0.4, -1.8, -1.6, 0.05);
  const InsertStats third = map.insert(concat(pts, blob), kOrigin);
  ASSERT_EQ(third.changed_blocks.size(), 1u);
  EXPECT_EQ(third.changed_blocks[0], map.blockOf(Eigen::Vector3d(1.5, 0.3, -1.7)));
}

TEST(ObservationHistory, OccupiedVoxelsInBlockPartitionTheMap) {
  ObservationHistory map;
  const auto pts = concat(wall(3.0, -1.0, 1.0, -3.0, -1.0, 0.05), wall(1.5, 0.2, 0.4, -1.8, -1.6, 0.05));
  for (int i = 0; i < 5; ++i) map.insert(pts, kOrigin);
  std::size_t total = 0;
  const double res = map.config().resolution_m;
  for (const BlockIndex& b : map.occupiedBlocks()) {
    const auto voxels = map.occupiedVoxelsInBlock(b);
    EXPECT_FALSE(voxels.empty());
    for (const auto& c : voxels) {
      ASSERT_TRUE(map.blockBox(b).contains(c));
      ASSERT_EQ(map.occupancy(c), 1);
      double nearest = 1e9;
      for (const auto& p : pts) nearest = std::min(nearest, (p - c).cwiseAbs().maxCoeff());
      ASSERT_LE(nearest, 0.5 * res + 1e-6);  // a voxel centre is within half a voxel of a hit
    }
    total += voxels.size();
  }
  EXPECT_EQ(total, map.numOccupiedVoxels());
  EXPECT_EQ(map.numIndexedVoxels(), map.numOccupiedVoxels());
  EXPECT_GT(total, 400u);  // 2 x 2 m wall at 0.1 m: ~21 x 21 voxels (+ the blob)
}

TEST_P(BothFreeSpaceModes, MemoryStaysConstantUnderRepeatedViews) {
  ObservationHistoryConfig cfg = config();
  cfg.resolution_m = 0.2;
  ObservationHistory map(cfg);
  const auto pts = wall(3.0, -1.0, 1.0, -3.0, -1.0, 0.1);
  map.insert(pts, kOrigin);
  const std::size_t nodes_after_first = map.numNodes();
  const std::size_t bytes_after_first = map.memoryBytes();
  std::size_t nodes_at_100 = 0;
  for (int i = 1; i < 1000; ++i) {
    map.insert(pts, kOrigin);
    ASSERT_LE(map.numNodes(), nodes_after_first) << "grew at insertion " << i;
    ASSERT_LE(map.memoryBytes(), bytes_after_first) << "grew at insertion " << i;
    if (i == 100) nodes_at_100 = map.numNodes();
    if (i > 100) {
      ASSERT_EQ(map.numNodes(), nodes_at_100) << "changed at insertion " << i;
    }
  }
  EXPECT_EQ(map.numInsertions(), 1000u);
  // Control: a view of a new surface does add nodes (the test can see growth).
  map.insert(wall(3.0, 2.0, 4.0, -3.0, -1.0, 0.1), kOrigin);
  EXPECT_GT(map.numNodes(), nodes_at_100);
}

TEST(ObservationHistory, BadConfigNamesTheField) {
  ObservationHistoryConfig cfg;
  cfg.block_size_m = 0.25;  // not a multiple of 0.1
  try {
    ObservationHistory map(cfg);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("block_size_m"), std::string::npos);
  }
  cfg = ObservationHistoryConfig();
  cfg.resolution_m = std::nan("");
  EXPECT_THROW(ObservationHistory{cfg}, std::invalid_argument);
  cfg = ObservationHistoryConfig();
  cfg.clear_margin_voxels = -1.0;
  try {
    ObservationHistory map(cfg);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("clear_margin_voxels"), std::string::npos);
  }
}

}  // namespace
}  // namespace aquanav
