/**
 * @file test_free_space_map.cpp
 * @brief Observed-free water (free_space_map.h): ray casting, returns, body volumes, the box
 * query with its margin and exemption, snapshots that do not change, serialisation, bad input.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "aquanav_core/mapping/free_space_map.h"

#include "test_builders.h"

namespace aquanav {
namespace {

using test::at;
using test::kBodySize_m;

/// A fan of free rays from the origin along +x, filling a box of water in front of it.
void observeSlab(FreeSpaceMap& map, const Eigen::Vector3d& origin, double length_m,
                 double half_y_m, double half_z_m) {
  std::vector<Eigen::Vector3d> ends;
  for (double y = -half_y_m; y <= half_y_m + 1e-9; y += 0.05) {
    for (double z = -half_z_m; z <= half_z_m + 1e-9; z += 0.05) {
      ends.push_back(origin + Eigen::Vector3d(length_m, y, z));
    }
  }
  // Origins spread over the slab's cross-section: the rays run parallel to x.
  for (const auto& e : ends) {
    const Eigen::Vector3d o(origin.x(), e.y(), e.z());
    map.insert({}, o, {e});
  }
}

TEST(FreeSpaceMap, RaysFreeTheWaterUpToTheirReturnOnly) {
  FreeSpaceMap map;
  map.insert({Eigen::Vector3d(3.0, 0.05, -2.05)}, Eigen::Vector3d(0.05, 0.05, -2.05));
  const auto snap = map.snapshot();
  EXPECT_TRUE(snap->isFree({1.0, 0.05, -2.05}));
  EXPECT_TRUE(snap->isFree({2.5, 0.05, -2.05}));
  EXPECT_FALSE(snap->isFree({3.05, 0.05, -2.05}));  // the return's voxel
  EXPECT_FALSE(snap->isFree({4.0, 0.05, -2.05}));   // behind it: never seen
  EXPECT_FALSE(snap->isFree({1.0, 1.05, -2.05}));   // beside the ray
}

TEST(FreeSpaceMap, FreeRaysStopAtTheMaximumRange) {
  FreeSpaceMapConfig config;
  config.max_range_m = 2.0;
  FreeSpaceMap map(config);
  map.insert({Eigen::Vector3d(10.0, 0.05, -2.05)}, Eigen::Vector3d(0.05, 0.05, -2.05),
             {Eigen::Vector3d(0.05, 10.0, -2.05)});
  const auto snap = map.snapshot();
  EXPECT_TRUE(snap->isFree({1.5, 0.05, -2.05}));
  EXPECT_FALSE(snap->isFree({3.0, 0.05, -2.05}));
  EXPECT_FALSE(snap->isFree({10.05, 0.05, -2.05}));  // a return beyond range is not mapped
  EXPECT_TRUE(snap->isFree({0.05, 1.5, -2.05}));
  EXPECT_FALSE(snap->isFree({0.05, 3.0, -2.05}));
}

TEST(FreeSpaceMap, SurfaceAndKnownFloorCountAsKnown) {
  FreeSpaceMap map(FreeSpaceMapConfig(), 0.0, -4.0);
  const auto snap = map.snapshot();
  EXPECT_TRUE(snap->isFree({0, 0, 0.5}));
  EXPECT_TRUE(snap->isFree({0, 0, -4.5}));
  EXPECT_FALSE(snap->isFree({0, 0, -2.0}));
}

TEST(FreeSpaceMap, BoxQueryNeedsTheMarginObservedUnlessExempt) {
  FreeSpaceMap map;
  observeSlab(map, {-1.0, 0.0, -2.0}, 6.0, 1.0, 0.6);  // x in [-1, 5], |y| <= 1, |z + 2| <= 0.6
  const auto snap = map.snapshot();
  const Eigen::Isometry3d T = at(2.0, 0.0, -2.0);
  EXPECT_TRUE(snap->boxFree(T, kBodySize_m, 0.3));
  Eigen::Vector3d unknown;
  // 0.065 + 0.6 m above the centre is beyond the observed slab.
  EXPECT_FALSE(snap->boxFree(T, kBodySize_m, 0.6, Eigen::Vector3d::Zero(), -1.0, &unknown));
  EXPECT_GT(std::abs(unknown.z() + 2.0), 0.6 - 0.2);
  // Exempt: all of it within reach of the centre.
  EXPECT_TRUE(snap->boxFree(T, kBodySize_m, 0.6, T.translation(), 2.0));
  // Beyond the slab's end.
  EXPECT_FALSE(snap->boxFree(at(4.9, 0.0, -2.0), kBodySize_m, 0.1));
}

/// Rays along +x that end on a wall at x = 3.05 (y in [-1, 1], z in [-2.6, -1.45]), and free
/// rays that end at x = 2.95 above it: the water in front of the wall's unseen top (voxels up to
/// x = 2.8) is observed free.
void observeWall(FreeSpaceMap& map) {
  for (double y = -1.0; y <= 1.0; y += 0.05) {
    for (double z = -2.6; z <= -1.45; z += 0.05) {
      map.insert({Eigen::Vector3d(3.05, y, z)}, Eigen::Vector3d(-1.0, y, z));
    }
    for (double z = -1.35; z <= -0.6; z += 0.05) {
      map.insert({}, Eigen::Vector3d(-1.0, y, z), {Eigen::Vector3d(2.95, y, z)});
    }
  }
}

TEST(FreeSpaceMap, WaterBehindASeenSurfacePassesButNotBeyondItsSeenEdge) {
  FreeSpaceMap map;
  observeWall(map);
  const auto snap = map.snapshot();
  // Margins that reach the wall's voxels (x in [3.0, 3.2]) and its shadow behind them.
  EXPECT_TRUE(snap->boxFree(at(2.4, 0.0, -2.0), kBodySize_m, 0.2));
  EXPECT_TRUE(snap->boxFree(at(2.8, 0.0, -2.0), kBodySize_m, 0.2));
  // Beyond the shadow (0.4 m) behind it is water never seen.
  EXPECT_FALSE(snap->boxFree(at(3.6, 0.0, -2.0), kBodySize_m, 0.2));
  // Above the wall's highest return, where the wall may go on: in no ray's shadow, unknown (a
  // band around every return would pass this).
  Eigen::Vector3d unknown;
  EXPECT_FALSE(snap->boxFree(at(2.3, 0.0, -1.25), kBodySize_m, 0.2, Eigen::Vector3d::Zero(), -1.0,
                             &unknown));
  EXPECT_GT(unknown.x(), 2.75);
  EXPECT_GT(unknown.z(), -1.41);
  // The same body lower, in front of the seen wall, passes.
  EXPECT_TRUE(snap->boxFree(at(2.3, 0.0, -1.9), kBodySize_m, 0.2));
  // With no shadow, the water just behind the wall is unknown.
  FreeSpaceMapConfig no_shadow;
  no_shadow.surface_band_m = 0.0;
  FreeSpaceMap strict(no_shadow);
  observeWall(strict);
  EXPECT_TRUE(strict.snapshot()->boxFree(at(2.4, 0.0, -2.0), kBodySize_m, 0.2));
  EXPECT_FALSE(strict.snapshot()->boxFree(at(2.8, 0.0, -2.0), kBodySize_m, 0.2));
}

TEST(FreeSpaceMap, SnapshotsDoNotChangeWhenTheMapDoes) {
  FreeSpaceMap map;
  map.insert({}, Eigen::Vector3d(0.05, 0.05, -2.05), {Eigen::Vector3d(4.0, 0.05, -2.05)});
  const auto before = map.snapshot();
  // A return where the water was free (something moved in).
  map.insert({Eigen::Vector3d(2.05, 0.05, -2.05)}, Eigen::Vector3d(0.05, 0.05, -2.05));
  const auto after = map.snapshot();
  EXPECT_TRUE(before->isFree({2.05, 0.05, -2.05}));
  EXPECT_FALSE(after->isFree({2.05, 0.05, -2.05}));
  // It left: a ray crosses that voxel again.
  map.insert({}, Eigen::Vector3d(0.05, 0.05, -2.05), {Eigen::Vector3d(4.0, 0.05, -2.05)});
  EXPECT_TRUE(map.snapshot()->isFree({2.05, 0.05, -2.05}));
  EXPECT_FALSE(after->isFree({2.05, 0.05, -2.05}));
}

TEST(FreeSpaceMap, TheBodysVolumeIsFree) {
  FreeSpaceMap map;
  map.addBox(at(1.0, 1.0, -3.0), kBodySize_m);
  const auto snap = map.snapshot();
  EXPECT_TRUE(snap->isFree({1.0, 1.0, -3.0}));
  EXPECT_TRUE(snap->isFree({1.3, 1.2, -3.0}));
  EXPECT_FALSE(snap->isFree({1.0, 1.0, -2.5}));
  EXPECT_TRUE(snap->boxFree(at(1.0, 1.0, -3.0), kBodySize_m - Eigen::Vector3d::Constant(0.2), 0.0));
}

TEST(FreeSpaceMap, SerialisationRoundTripsAndRejectsGarbage) {
  FreeSpaceMap map(FreeSpaceMapConfig(), 0.0, -6.0);
  observeSlab(map, {-1.0, 0.0, -2.0}, 3.0, 0.5, 0.3);
  map.insert({Eigen::Vector3d(2.5, 0.0, -2.0)}, Eigen::Vector3d(-1.0, 0.0, -2.0));
  const auto snap = map.snapshot();
  const auto copy = FreeSpaceSnapshot::fromBinary(snap->toBinary(), snap->resolution(), 0.0, -6.0);
  EXPECT_EQ(copy->numFreeVoxels(), snap->numFreeVoxels());
  EXPECT_GT(copy->numFreeVoxels(), 50u);
  for (double x = -1.0; x <= 3.0; x += 0.1) {
    const Eigen::Vector3d p(x, 0.02, -2.0);
    EXPECT_EQ(copy->isFree(p), snap->isFree(p)) << x;
  }
  EXPECT_THROW(FreeSpaceSnapshot::fromBinary("not a chunk", 0.2, 0.0, -6.0), std::invalid_argument);
  EXPECT_THROW(FreeSpaceSnapshot::fromBinary("", -1.0, 0.0, -6.0), std::invalid_argument);
  EXPECT_EQ(FreeSpaceSnapshot::fromBinary("", 0.2, 0.0, -6.0)->numFreeVoxels(), 0u);
}

TEST(FreeSpaceMap, NonFiniteInputIsDroppedAndCounted) {
  FreeSpaceMap map;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto stats = map.insert({Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(2.0, 0.0, -2.0)},
                          Eigen::Vector3d(0.0, 0.0, -2.0), {Eigen::Vector3d(0, nan, 0)});
  EXPECT_EQ(stats.nonfinite, 2u);
  EXPECT_EQ(stats.rays, 1u);
  stats = map.insert({Eigen::Vector3d(2.0, 0.0, -2.0)}, Eigen::Vector3d(nan, 0.0, -2.0));
  EXPECT_EQ(stats.rays, 0u);
  EXPECT_EQ(stats.nonfinite, 1u);
  map.addBox(at(nan, 0, 0), kBodySize_m);  // ignored
  EXPECT_FALSE(map.snapshot()->isFree(Eigen::Vector3d(nan, 0, 0)));
}

TEST(FreeSpaceMap, BadConfigNamesTheField) {
  FreeSpaceMapConfig c;
  c.resolution_m = 0.0;
  try {
    FreeSpaceMap map(c);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("resolution_m"), std::string::npos);
  }
  c = FreeSpaceMapConfig();
  c.max_range_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(FreeSpaceMap{c}, std::invalid_argument);
}

}  // namespace
}  // namespace aquanav
