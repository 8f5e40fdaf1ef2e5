/**
 * @file test_path_validator.cpp
 * @brief PathValidator: collisions, clearance against analytic and dense references, the
 * sampling bound, surface / bounds / malformed-path rejection with reasons, thread safety.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"

#include "test_builders.h"

namespace aquanav {
namespace {

// Builders and the body box of test_builders.h.
using namespace test;

/// Empty scene "test" in x [-5, 15], y [-5, 5], z [-6, 0] [m], surface at z = 0.
Scene baseScene() { return test::boundedScene("test", {-5, -5, -6}, {15, 5, 0}); }

/// Smallest body distance along the path by CollisionWorld (other code than the validator) at
/// uniform steps of <= 2 mm body-point displacement, with the obstacle that gives it.
DistanceResult denseMinimum(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& path) {
  DistanceResult best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double angle = Eigen::Quaterniond(path[i].linear())
                             .angularDistance(Eigen::Quaterniond(path[i + 1].linear()));
    const double L = (path[i + 1].translation() - path[i].translation()).norm() +
                     angle * 0.5 * kBodySize_m.norm();
    const int n = std::max(1, static_cast<int>(std::ceil(L / 0.002)));
    for (int j = 0; j <= n; ++j) {
      const DistanceResult d =
          world.bodyDistance(interpolatePose(path[i], path[i + 1], double(j) / n));
      if (d.distance_m < best.distance_m) best = d;
    }
  }
  return best;
}

TEST(PathValidator, PathThroughObstacleIsInvalidWithNegativeClearance) {
  Scene scene = baseScene();
  scene.obstacles = {box("wall", {0.2, 2.0, 2.0}, {5, 0, -2})};
  PathValidator validator(scene);
  const ValidationResult r = validator.validate({at({0, 0, -2}), at({10, 0, -2})}, 0.5);
  EXPECT_FALSE(r.valid);
  // Body centred in the wall: the smallest push-out is along x, (0.65 + 0.2) / 2 = 0.425 m.
  EXPECT_NEAR(r.min_clearance_m, -0.425, 0.011);
  EXPECT_EQ(r.worst_obstacle, "wall");
  EXPECT_EQ(r.worst_segment, 0);
  EXPECT_NEAR(r.worst_position_map.x(), 5.0, 0.05);
  EXPECT_EQ(r.reason.rfind("clearance -0.4", 0), 0u) << r.reason;
  EXPECT_NE(r.reason.find("< d_min 0.50 m near obstacle 'wall' (segment 0)"), std::string::npos)
      << r.reason;
}

TEST(PathValidator, ClearStraightPathMatchesAnalyticClearance) {
  Scene scene = baseScene();
  scene.obstacles = {sphere("ball", 0.5, {5.0, 1.0, -2.0})};
  PathValidatorConfig config;
  config.max_sample_displacement_m = 0.01;
  PathValidator validator(scene, config);
  // Level pass: the sphere centre is 1.0 m off the path, the body side 0.225 m -> 0.275 m.
  const ValidationResult r =
      validator.validate({at({0, 0, -2}), at({4, 0, -2}), at({10, 0, -2})}, 0.25);
  EXPECT_TRUE(r.valid) << r.reason;
  EXPECT_EQ(r.reason, "");
  EXPECT_GE(r.min_clearance_m, 0.275 - 1e-6);  // exact at samples: never below the truth
  EXPECT_LE(r.min_clearance_m, 0.275 + config.max_sample_displacement_m);
  EXPECT_EQ(r.worst_obstacle, "ball");
  EXPECT_EQ(r.worst_segment, 1);
  EXPECT_NEAR(r.max_body_z, -2.0 + kBodyHalf_m.z(), 1e-12);
  // Same path, d_min above the clearance: invalid with the documented reason.
  const ValidationResult bad =
      validator.validate({at({0, 0, -2}), at({4, 0, -2}), at({10, 0, -2})}, 0.6);
  EXPECT_FALSE(bad.valid);
  EXPECT_EQ(bad.reason, "clearance 0.28 m < d_min 0.60 m near obstacle 'ball' (segment 1)");
  // Tolerance lets a clearance just below d_min pass.
  EXPECT_TRUE(validator.validate({at({0, 0, -2}), at({10, 0, -2})}, 0.3, 0.03).valid);
}

TEST(PathValidator, RotatingPathMatchesDenseAnalyticReference) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uy(0.5, 1.2), uyaw(-1.5, 1.5), ur(0.1, 0.5);
  for (double step : {0.01, 0.03}) {
    for (int trial = 0; trial < 10; ++trial) {
      const double radius = ur(rng);
      const Eigen::Vector3d c(3.0, uy(rng), -2.0);
      Scene scene = baseScene();
      scene.obstacles = {sphere("ball", radius, c)};
      PathValidatorConfig config;
      config.max_sample_displacement_m = step;
      PathValidator validator(scene, config);
      const std::vector<Eigen::Isometry3d> path = {at({0, 0, -2}, yawRotation(uyaw(rng))),
                                                   at({6, 0, -2}, yawRotation(uyaw(rng)))};
      // Reference: 0.5 mm displacement steps, analytic sphere-box distance.
      double reference = std::numeric_limits<double>::infinity();
      const int n = 20000;
      for (int i = 0; i <= n; ++i) {
        const Eigen::Isometry3d T = interpolatePose(path[0], path[1], double(i) / n);
        reference = std::min(reference, pointBoxSd(T.inverse() * c, kBodyHalf_m) - radius);
      }
      const ValidationResult r = validator.validate(path, 0.0);
      EXPECT_GE(r.min_clearance_m, reference - 1e-3);
      EXPECT_LE(r.min_clearance_m, reference + step + 1e-9) << "step " << step;
    }
  }
}

TEST(PathValidator, MultiSegmentPathsMatchDenseCollisionWorldSampling) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> ux(0.0, 10.0), uy(-2.0, 2.0), uz(-3.5, -1.0),
      ua(-0.8, 0.8);
  Scene scene = baseScene();
  scene.floor_z = -4.0;
  scene.obstacles = {box("wall", {0.3, 2.0, 3.0}, {3, -1.0, -2}),
                     sphere("ball", 0.4, {6, 1.0, -2.5}),
                     cylinder("pillar", 0.2, 5.0, {8, -0.5, -2})};
  ConvexPolytope hull;
  hull.name = "rock";
  for (const auto& v : {Eigen::Vector3d(1, 1, -3), Eigen::Vector3d(1.6, 1, -3),
                        Eigen::Vector3d(1.2, 1.7, -3), Eigen::Vector3d(1.3, 1.3, -2.3)}) {
    hull.vertices_map.push_back(v);
  }
  PathValidator validator(scene, {}, {hull});
  CollisionWorld world(scene);
  world.addPolytopes({hull});
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Eigen::Isometry3d> path;
    for (int k = 0; k < 4; ++k) {
      path.push_back(at(Eigen::Vector3d(ux(rng), uy(rng), uz(rng)),
                          (Eigen::AngleAxisd(ua(rng), Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(ua(rng), Eigen::Vector3d::UnitY()))
                              .toRotationMatrix()));
    }
    // Reference (other code: CollisionWorld + uniform steps of <= 2 mm body displacement).
    const DistanceResult ref = denseMinimum(world, path);
    const double reference = ref.distance_m;
    const std::string reference_name =
        ref.obstacle_index >= 0 ? world.obstacleName(ref.obstacle_index) : std::string();
    const ValidationResult r = validator.validate(path, 0.0);
    EXPECT_GE(r.min_clearance_m, reference - 0.003) << "trial " << trial;
    EXPECT_LE(r.min_clearance_m, reference + 0.01 + 1e-6) << "trial " << trial;
    if (std::abs(r.min_clearance_m - reference) < 1e-3) {
      EXPECT_EQ(r.worst_obstacle, reference_name);
    }
  }
}

TEST(PathValidator, AgreesWithSweptHullsOfCollisionWorld) {
  // Two independent implementations of the same quantity: dense sampling here, convex hulls of
  // the swept body there (within the hull's 1 cm error and the 1 cm sampling step).
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> ux(0.0, 10.0), uy(-1.5, 1.5), uz(-3.0, -1.5),
      ua(-1.0, 1.0);
  Scene scene = baseScene();
  scene.floor_z = -4.0;
  scene.obstacles = {box("wall", {0.3, 2.0, 3.0}, {3, -1.5, -2}),
                     sphere("ball", 0.4, {6, 1.5, -2.5}),
                     cylinder("pillar", 0.2, 5.0, {8, -1.0, -2})};
  PathValidator validator(scene);
  CollisionWorld world(scene);
  int compared = 0;
  for (int trial = 0; trial < 200 && compared < 8; ++trial) {
    std::vector<Eigen::Isometry3d> path;
    for (int k = 0; k < 4; ++k) {
      path.push_back(at(Eigen::Vector3d(ux(rng), uy(rng), uz(rng)),
                          (Eigen::AngleAxisd(ua(rng), Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(0.5 * ua(rng), Eigen::Vector3d::UnitX()))
                              .toRotationMatrix()));
    }
    double swept = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      swept = std::min(swept, world.sweptDistance(path[i], path[i + 1]).distance_m);
    }
    const ValidationResult r = validator.validate(path, 0.0);
    if (r.min_clearance_m < -0.05) continue;  // deep penetrations: depth definitions differ
    EXPECT_LE(swept, r.min_clearance_m + 0.002) << "trial " << trial;
    EXPECT_GE(swept, r.min_clearance_m - 0.01 - 0.01) << "trial " << trial;
    ++compared;
  }
  EXPECT_EQ(compared, 8);
}

TEST(PathValidator, HullBoundKeepsHalfAStepNearTheClearanceOnPrimitivesAndMeshes) {
  // Paths that skim obstacles at about d_min inside a segment, turning by up to about 0.5 rad
  // per segment, as optimised paths do: the hull bound settles most of each segment, so it must neither skip the closest
  // pass (reported >= reference - 2 mm: the reference's own 2 mm steps) nor report more than half
  // a sample step above it. Meshes go through FCL's BVH distance with a cutoff.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uoff(-0.05, 0.15), ua(-0.8, 0.8);
  Scene scene = baseScene();
  scene.floor_z = -4.5;
  scene.obstacles = {box("wall", {0.3, 2.0, 3.0}, {3, -1.2, -2}),
                     sphere("ball", 0.4, {6, 1.0, -2.5}), cylinder("pillar", 0.2, 5.0, {9, -1.0, -2}),
                     meshCube("crate", 0.8, {12, 0.8, -2.0})};
  const double d_min = 0.6, step = 0.01;
  PathValidatorConfig config;
  config.max_sample_displacement_m = step;
  PathValidator validator(scene, config);
  CollisionWorld world(scene);
  // Lateral positions that pass each obstacle's near face at about d_min (body half-width
  // 0.225 m): wall face y = -1.05, ball y = 0.6, pillar y = -0.8, crate y = 0.4.
  const double y_at[4] = {-1.05 + 0.225 + d_min, 0.6 - 0.225 - d_min, -0.8 + 0.225 + d_min,
                          0.4 - 0.225 - d_min};
  const double x_at[4] = {3, 6, 9, 12};
  int close_passes = 0;
  for (int trial = 0; trial < 8; ++trial) {
    std::vector<Eigen::Isometry3d> path = {at({0, 0, -2})};
    // Two waypoints 1.6 m apart around each obstacle: the closest pass is inside a segment.
    for (int k = 0; k < 4; ++k) {
      const double side = y_at[k] > 0 ? 1.0 : -1.0;  // away from the obstacle
      for (double dx : {-0.8, 0.8}) {
        path.push_back(at(Eigen::Vector3d(x_at[k] + dx + 0.1 * ua(rng),
                                          y_at[k] + side * uoff(rng), -2.0 + 0.2 * ua(rng)),
                          (Eigen::AngleAxisd(0.3 * ua(rng), Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(0.3 * ua(rng), Eigen::Vector3d::UnitX()))
                              .toRotationMatrix()));
      }
    }
    path.push_back(at({14, 0, -2}));
    const double reference = denseMinimum(world, path).distance_m;
    const ValidationResult r = validator.validate(path, d_min, 0.01);
    EXPECT_GE(r.min_clearance_m, reference - 0.002) << "trial " << trial;
    EXPECT_LE(r.min_clearance_m, reference + 0.5 * step + 0.002) << "trial " << trial;
    EXPECT_EQ(r.valid, r.min_clearance_m >= d_min - 0.01) << "trial " << trial;
    if (reference < d_min + 0.05) ++close_passes;
  }
  EXPECT_GE(close_passes, 6);
}

TEST(PathValidator, ConservativeAdvancementDoesNotSkipASmallObstacle) {
  Scene scene = baseScene();
  // A 2 cm ball 5 cm beside the body's path after a long free run.
  scene.obstacles = {sphere("pebble", 0.02, {7.3, kBodyHalf_m.y() + 0.07, -2.0})};
  PathValidator validator(scene);
  const ValidationResult r = validator.validate({at({-4, 0, -2}), at({14, 0, -2})}, 0.0);
  EXPECT_NEAR(r.min_clearance_m, 0.05, 0.01);
  EXPECT_GE(r.min_clearance_m, 0.05 - 1e-9);
  EXPECT_EQ(r.worst_obstacle, "pebble");
}

TEST(PathValidator, FloorClearance) {
  Scene scene = baseScene();
  scene.floor_z = -4.0;
  PathValidator validator(scene);
  const ValidationResult r = validator.validate({at({0, 0, -2}), at({5, 0, -3.5})}, 0.3);
  EXPECT_TRUE(r.valid) << r.reason;
  EXPECT_NEAR(r.min_clearance_m, 0.5 - kBodyHalf_m.z(), 1e-9);  // endpoint sample is exact
  EXPECT_EQ(r.worst_obstacle, "floor");
  const ValidationResult low = validator.validate({at({0, 0, -2}), at({5, 0, -3.9})}, 0.3);
  EXPECT_FALSE(low.valid);
  EXPECT_NE(low.reason.find("near obstacle 'floor'"), std::string::npos) << low.reason;
}

TEST(PathValidator, BodyAboveSurfaceIsRejectedEvenBetweenWaypoints) {
  Scene scene = baseScene();
  PathValidator validator(scene);
  // Endpoint too shallow: top face at -0.03 + 0.065 = 0.035 m.
  const ValidationResult r = validator.validate({at({0, 0, -1}), at({2, 0, -0.03})}, 0.0);
  EXPECT_FALSE(r.valid);
  EXPECT_NEAR(r.max_body_z, 0.035, 1e-9);
  EXPECT_EQ(r.reason, "body rises above the surface: max body z 0.04 m > surface_z 0.00 m");
  // Both waypoints fine (level and rolled 170 deg: top at -0.15 + ~0.07), but the roll through
  // 85 deg in between lifts the body's side to about -0.15 + 0.23 > 0.
  const std::vector<Eigen::Isometry3d> rolling = {
      at({0, 0, -0.15}), at({2, 0, -0.15}, rollRotation(170.0 * M_PI / 180.0))};
  const ValidationResult m = validator.validate(rolling, 0.0);
  EXPECT_FALSE(m.valid);
  EXPECT_GT(m.max_body_z, 0.07);
  EXPECT_LT(m.max_body_z, 0.09);
  EXPECT_NE(m.reason.find("above the surface"), std::string::npos) << m.reason;
  // Deep enough: fine.
  EXPECT_TRUE(
      validator.validate({at({0, 0, -0.4}), at({2, 0, -0.4}, rollRotation(3.0))}, 0.0).valid);
}

TEST(PathValidator, OutOfBoundsAndMalformedPathsAreRejected) {
  Scene scene = baseScene();
  PathValidator validator(scene);
  const ValidationResult out =
      validator.validate({at({0, 0, -2}), at({16, 0, -2}), at({10, 0, -2})}, 0.0);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.reason, "waypoint 1 at (16.00, 0.00, -2.00) is outside bounds");

  const ValidationResult one = validator.validate({at({0, 0, -2})}, 0.0);
  EXPECT_FALSE(one.valid);
  EXPECT_EQ(one.reason, "path has 1 waypoint(s), needs at least 2");

  Eigen::Isometry3d nan_pose = at({0, 0, -2});
  nan_pose.translation().y() = std::numeric_limits<double>::quiet_NaN();
  const ValidationResult nan = validator.validate({at({0, 0, -2}), nan_pose}, 0.0);
  EXPECT_FALSE(nan.valid);
  EXPECT_EQ(nan.reason, "waypoint 1: non-finite pose");

  Eigen::Isometry3d sheared = at({1, 0, -2});
  sheared.linear()(0, 1) = 0.3;
  const ValidationResult bad_rot = validator.validate({at({0, 0, -2}), sheared}, 0.0);
  EXPECT_FALSE(bad_rot.valid);
  EXPECT_EQ(bad_rot.reason, "waypoint 1: orientation is not a rotation");

  PathValidatorConfig bad_config;
  bad_config.max_sample_displacement_m = 0.0;
  EXPECT_THROW(PathValidator(scene, bad_config), std::invalid_argument);
  ConvexPolytope tiny;
  tiny.name = "tiny";
  tiny.vertices_map = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(PathValidator(scene, {}, {tiny}), std::invalid_argument);
  // A flat polytope (planar patch of a map hull) is a thin plate, not an error.
  ConvexPolytope flat;
  flat.name = "flat";
  flat.vertices_map = {{0, -1, -3}, {2, -1, -3}, {0, 1, -3}, {2, 1, -3}};
  const PathValidator plate(scene, {}, {flat});
  const ValidationResult over = plate.validate({at({1, 0, -2}), at({1.5, 0, -2})}, 0.0);
  EXPECT_NEAR(over.min_clearance_m, 1.0 - kBodyHalf_m.z(), 1e-6);
  EXPECT_EQ(over.worst_obstacle, "flat");
}

TEST(PathValidator, ExtraPolytopesCountAndValidateIsThreadSafe) {
  Scene scene = baseScene();
  scene.obstacles = {sphere("ball", 0.3, {4, 0.8, -2})};
  ConvexPolytope block;
  block.name = "map hull 7";
  for (int i = 0; i < 8; ++i) {
    block.vertices_map.emplace_back((i & 1) ? 7.2 : 6.8, (i & 2) ? 0.2 : -0.2,
                                    (i & 4) ? -1.8 : -2.2);
  }
  PathValidator without(scene);
  PathValidator with(scene, {}, {block});
  const std::vector<Eigen::Isometry3d> path = {at({0, 0, -2}), at({10, 0, -2}, yawRotation(0.5))};
  EXPECT_TRUE(without.validate(path, 0.0).valid);
  const ValidationResult blocked = with.validate(path, 0.0);
  EXPECT_FALSE(blocked.valid);
  EXPECT_EQ(blocked.worst_obstacle, "map hull 7");
  EXPECT_LT(blocked.min_clearance_m, 0.0);

  std::vector<ValidationResult> results(4);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] { results[k] = with.validate(path, 0.0); });
  }
  for (auto& t : threads) t.join();
  for (const auto& r : results) {
    EXPECT_EQ(r.min_clearance_m, blocked.min_clearance_m);
    EXPECT_EQ(r.reason, blocked.reason);
  }
}

TEST(InterpolatePose, LerpsPositionAndSlerpsOrientation) {
  const Eigen::Isometry3d T0 = at({0, 0, 0}, yawRotation(0.2));
  const Eigen::Isometry3d T1 = at({2, -4, 6}, yawRotation(1.0));
  const Eigen::Isometry3d Tm = interpolatePose(T0, T1, 0.25);
  EXPECT_LT((Tm.translation() - Eigen::Vector3d(0.5, -1.0, 1.5)).norm(), 1e-12);
  EXPECT_LT((Tm.linear() - yawRotation(0.4)).norm(), 1e-12);
  EXPECT_LT((interpolatePose(T0, T1, 0.0).matrix() - T0.matrix()).norm(), 1e-12);
  EXPECT_LT((interpolatePose(T0, T1, 1.0).matrix() - T1.matrix()).norm(), 1e-12);
}

}  // namespace
}  // namespace aquanav
