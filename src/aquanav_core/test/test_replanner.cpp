/**
 * @file test_replanner.cpp
 * @brief Replanning policy (replanner.h): remaining path, fixed-rate and clearance-loss triggers,
 * hold, warm start, escape clearance.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/replanner.h"

#include "test_builders.h"

namespace aquanav {
namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

std::vector<Eigen::Isometry3d> lPath() {
  return {at(0, 0, -2), at(4, 0, -2), at(4, 4, -2), at(8, 4, -2)};
}

TEST(RemainingPath, StartsAtVehicleAndDropsPassedWaypoints) {
  const auto rest = remainingPath(lPath(), at(4.1, 2.0, -2));  // on the second segment
  ASSERT_EQ(rest.size(), 3u);
  EXPECT_TRUE(rest[0].translation().isApprox(Eigen::Vector3d(4.1, 2.0, -2)));
  EXPECT_TRUE(rest[1].translation().isApprox(Eigen::Vector3d(4, 4, -2)));
  EXPECT_TRUE(rest[2].translation().isApprox(Eigen::Vector3d(8, 4, -2)));
}

TEST(RemainingPath, AtStartKeepsEverythingButTheStart) {
  const auto rest = remainingPath(lPath(), at(0.2, -0.1, -2));
  ASSERT_EQ(rest.size(), 4u);
  EXPECT_TRUE(rest[1].translation().isApprox(Eigen::Vector3d(4, 0, -2)));
}

TEST(RemainingPath, PastTheEndIsVehicleThenGoal) {
  const auto rest = remainingPath(lPath(), at(9, 4, -2));
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_TRUE(rest[1].translation().isApprox(Eigen::Vector3d(8, 4, -2)));
}

TEST(RemainingPath, DegenerateInputs) {
  EXPECT_EQ(remainingPath({}, at(1, 2, 3)).size(), 1u);
  const auto one = remainingPath({at(5, 5, -1)}, at(1, 2, 3));
  ASSERT_EQ(one.size(), 2u);
  EXPECT_TRUE(one[1].translation().isApprox(Eigen::Vector3d(5, 5, -1)));
}

TEST(Replanner, NoGoalNoPlan) {
  Replanner r;
  EXPECT_EQ(r.decide(10.0, Eigen::Vector3d::Zero()), ReplanReason::None);
  EXPECT_FALSE(r.mustHold());
}

TEST(Replanner, FixedRateWhileMoving) {
  ReplannerConfig c;
  c.replan_period_s = 0.2;
  Replanner r(c);
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  const Eigen::Vector3d p(1, 0, -2);
  EXPECT_EQ(r.decide(0.0, p), ReplanReason::NewGoal);
  r.notePlanned(0.0, true, lPath());
  EXPECT_FALSE(r.mustHold());
  EXPECT_EQ(r.decide(0.1, p), ReplanReason::None);
  EXPECT_EQ(r.decide(0.2, p), ReplanReason::Periodic);
  // Count the plans of 2 s at a fine time step: 10 at 5 Hz.
  int plans = 0;
  for (int k = 1; k <= 200; ++k) {
    const double t = 0.01 * k;
    if (r.decide(t, p) != ReplanReason::None) {
      ++plans;
      r.notePlanned(t, true, lPath());
    }
  }
  EXPECT_EQ(plans, 10);
}

TEST(Replanner, PollingDelaysDoNotLowerTheRate) {
  // The nodelet polls every few ms, so decisions come late by up to one poll. 10 Hz for 2 s
  // polled every 7 ms must still give the 20 slots (0.1 ... 2.0 s), not one plan per
  // (period + delay) = 19.
  ReplannerConfig c;
  c.replan_period_s = 0.1;
  Replanner r(c);
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  const Eigen::Vector3d p(1, 0, -2);
  r.notePlanned(0.0, true, lPath());
  int plans = 0;
  for (int k = 1; 0.007 * k <= 2.05; ++k) {
    const double t = 0.007 * k;
    if (r.decide(t, p) != ReplanReason::None) {
      ++plans;
      r.notePlanned(t, true, lPath());
    }
  }
  EXPECT_EQ(plans, 20);
  // A plan far behind schedule (a long planning stall) restarts the schedule: no burst of
  // catch-up plans afterwards.
  r.notePlanned(5.0, true, lPath());
  EXPECT_EQ(r.decide(5.05, p), ReplanReason::None);
  EXPECT_EQ(r.decide(5.1, p), ReplanReason::Periodic);
}

TEST(Replanner, ReplansUpToTheGoalByDefault) {
  Replanner r;
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  r.notePlanned(0.0, true, lPath());
  EXPECT_EQ(r.decide(1.0, Eigen::Vector3d(7.8, 4, -2)), ReplanReason::Periodic);
}

TEST(Replanner, NoPeriodicReplanWithinTheGoalHoldDistance) {
  ReplannerConfig c;
  c.goal_hold_distance_m = 0.75;
  Replanner r(c);
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  r.notePlanned(0.0, true, lPath());
  EXPECT_EQ(r.decide(1.0, Eigen::Vector3d(7.8, 4, -2)), ReplanReason::None);
  EXPECT_EQ(r.decide(1.0, Eigen::Vector3d(7.0, 4, -2)), ReplanReason::Periodic);
  // ... but a clearance loss still replans there.
  r.noteSnapshotCheck(0.1, 0.6);
  EXPECT_EQ(r.decide(1.0, Eigen::Vector3d(7.8, 4, -2)), ReplanReason::ClearanceLoss);
}

TEST(Replanner, ClearanceLossReplansAtOnceAndHoldsUntilANewPlan) {
  ReplannerConfig c;
  c.replan_period_s = 1.0;
  Replanner r(c);
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  r.notePlanned(0.0, true, lPath());
  const Eigen::Vector3d p(1, 0, -2);
  r.noteSnapshotCheck(0.7, 0.6);  // still fine
  EXPECT_EQ(r.decide(0.05, p), ReplanReason::None);
  EXPECT_FALSE(r.mustHold());
  r.noteSnapshotCheck(0.3, 0.6);  // a new obstacle on the path
  EXPECT_EQ(r.decide(0.05, p), ReplanReason::ClearanceLoss);
  EXPECT_TRUE(r.mustHold());
  r.notePlanned(0.06, false, {});  // planning failed: still holding, still urgent
  EXPECT_TRUE(r.mustHold());
  EXPECT_EQ(r.decide(0.07, p), ReplanReason::ClearanceLoss);
  r.notePlanned(0.08, true, {at(1, 0, -2), at(1, 2, -2), at(8, 4, -2)});
  EXPECT_FALSE(r.mustHold());
  EXPECT_EQ(r.decide(0.09, p), ReplanReason::None);
}

TEST(Replanner, FailedPeriodicPlanKeepsAValidPath) {
  Replanner r;
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  r.notePlanned(0.0, true, lPath());
  r.notePlanned(0.1, false, {});
  EXPECT_FALSE(r.mustHold());
  EXPECT_EQ(r.currentPath().size(), lPath().size());
}

TEST(Replanner, NoPlanYetHoldsAndRetriesAtTheRate) {
  ReplannerConfig c;
  c.replan_period_s = 0.5;
  Replanner r(c);
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  r.notePlanned(0.0, false, {});
  EXPECT_TRUE(r.mustHold());
  EXPECT_EQ(r.decide(0.2, Eigen::Vector3d::Zero()), ReplanReason::None);
  EXPECT_EQ(r.decide(0.5, Eigen::Vector3d::Zero()), ReplanReason::NoPath);
}

TEST(Replanner, WarmStartIsTheRemainingPath) {
  Replanner r;
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  EXPECT_TRUE(r.warmStart(at(0, 0, -2)).empty());
  r.notePlanned(0.0, true, lPath());
  const auto guess = r.warmStart(at(4.0, 1.0, -2));
  ASSERT_EQ(guess.size(), 3u);
  EXPECT_TRUE(guess.front().translation().isApprox(Eigen::Vector3d(4, 1, -2)));
  EXPECT_TRUE(guess.back().translation().isApprox(Eigen::Vector3d(8, 4, -2)));
  r.clearGoal();
  EXPECT_TRUE(r.warmStart(at(4.0, 1.0, -2)).empty());
  EXPECT_EQ(r.decide(5.0, Eigen::Vector3d::Zero()), ReplanReason::None);
}

TEST(Replanner, EscapeClearance) {
  Replanner r;
  EXPECT_DOUBLE_EQ(r.requiredClearance(0.6, 1.0), 0.6);
  EXPECT_NEAR(r.requiredClearance(0.6, 0.3), 0.25, 1e-12);
  // Never more than the start keeps: half of it when very close.
  EXPECT_NEAR(r.requiredClearance(0.6, 0.08), 0.04, 1e-12);
  EXPECT_NEAR(r.requiredClearance(0.6, 0.02), 0.01, 1e-12);
  // Touching or inside: the start's clearance minus the margin, so that moving away can pass.
  EXPECT_NEAR(r.requiredClearance(0.6, 0.0), -0.05, 1e-12);
  EXPECT_NEAR(r.requiredClearance(0.6, -0.02), -0.07, 1e-12);
}

TEST(Replanner, BadConfigNamesTheField) {
  ReplannerConfig c;
  c.replan_period_s = 0.0;
  try {
    Replanner r(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("replan_period_s"), std::string::npos);
  }
}


TEST(Replanner, BadEscapeHeaveConfigNamesTheField) {
  ReplannerConfig c;
  c.escape_heave_m = -0.1;
  EXPECT_THROW(
      {
        try {
          Replanner r(c);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("escape_heave_m"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  c = ReplannerConfig();
  c.escape_min_gain_m = 0.0;
  EXPECT_THROW(Replanner r(c), std::invalid_argument);
  c = ReplannerConfig();
  c.escape_max_corrections = -1;
  EXPECT_THROW(Replanner r(c), std::invalid_argument);
}

// ------------------------------------------------------------------ heave escape

/// Open water 20 x 20 x 10 m (z in [-10, 0]) with the given obstacles.
Scene escapeScene(const std::vector<Obstacle>& obstacles) {
  Scene s = test::boundedScene("escape", {-10, -10, -10}, {10, 10, 0});
  s.obstacles = obstacles;
  return s;
}

// ------------------------------------------------------------------ escape acceptance

/// A square pillar (0.3 m, tall) beside a straight swim along +x at z = -4.5: the body's left
/// side passes 0.3 m from it, closest at x = 0.612 m; from the start at the origin the corner
/// distance is 0.33 m (front 0.137 m short of the pillar's near face).
Scene pillarBesideSwim() {
  return escapeScene({test::box("pillar", {0.3, 0.3, 8.0}, {0.612, 0.225 + 0.3 + 0.15, -4.5})});
}

TEST(CheckEscapePath, NoCreepingPastAPillarAfterTheDip) {
  // Measured in cluttered_online: each plan from a start inside D_min passed pillar_1 a little
  // closer than the start (the margin for a turning body applied to the whole first segment),
  // and the vehicle, replanning every 4 cm of swim, crept 0.45 -> 0.24 m from it in 0.9 s.
  const Scene scene = pillarBesideSwim();
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, std::hypot(0.137, 0.3), 1e-3);
  const std::vector<Eigen::Isometry3d> past{T, test::at(1.224, 0, -4.5), test::at(3.0, 0, -4.5)};
  ASSERT_NEAR(validator.validate(past, 0.0).min_clearance_m, 0.3, 2e-3);
  ReplannerConfig config;
  const double first_m = Replanner(config).requiredClearance(0.6, start_m);  // start - 0.05
  ASSERT_LT(first_m, 0.3);
  // The 0.03 m dip lies beyond the first 0.25 m: refused, on the segment of the dip.
  const auto refused = checkEscapePath(validator, past, 0.6, first_m, start_m, config, 0.01);
  EXPECT_FALSE(refused.valid);
  EXPECT_EQ(refused.worst_segment, 0);
  EXPECT_NEAR(refused.min_clearance_m, 0.3, 2e-3);
  // The old rule (the whole first segment has the margin) is a dip as long as that segment.
  config.escape_dip_length_m = 1.3;
  EXPECT_TRUE(checkEscapePath(validator, past, 0.6, first_m, start_m, config, 0.01).valid);
  // Turning away (a turn on the spot is no length) and swimming away from the pillar: accepted.
  config = ReplannerConfig();
  Eigen::Isometry3d turned = T;
  turned.linear() = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d away = turned;
  away.translation() += turned.linear() * Eigen::Vector3d(1.5, 0, 0);
  const auto accepted =
      checkEscapePath(validator, {T, turned, away}, 0.6, first_m, start_m, config, 0.01);
  EXPECT_TRUE(accepted.valid) << accepted.reason;
  EXPECT_GE(accepted.min_clearance_m, first_m - 0.01);
  // Not an escape (first_m = D_min): the plain check, D_min everywhere.
  EXPECT_FALSE(checkEscapePath(validator, {T, turned, away}, 0.6, 0.6, start_m, config, 0.01).valid);
  // Bad config: named.
  config.escape_dip_length_m = -1.0;
  EXPECT_THROW(Replanner r(config), std::invalid_argument);
}

TEST(VerticalEscape, HeavesDownAwayFromAHullJustAbove) {
  // A slab 0.2 m above the body's top face (D_min 0.6 violated), open water below.
  const Scene scene = escapeScene({test::box("slab", {4, 4, 0.5}, {0, 0, -4.5 + 0.065 + 0.2 + 0.25})});
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, 0.2, 1e-6);
  double end_m = 0.0;
  const auto path = verticalEscape(world, validator, T, ReplannerConfig(), 0.01, &end_m);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_TRUE(path[0].isApprox(T));
  // Straight down by escape_heave_m, attitude kept.
  EXPECT_NEAR(path[1].translation().z(), -4.5 - ReplannerConfig().escape_heave_m, 1e-9);
  EXPECT_NEAR((path[1].translation() - T.translation()).head<2>().norm(), 0.0, 1e-12);
  EXPECT_TRUE(path[1].rotation().isApprox(T.rotation()));
  EXPECT_NEAR(end_m, 0.2 + ReplannerConfig().escape_heave_m, 1e-6);
  EXPECT_TRUE(validator.validate(path, start_m, 0.01).valid);
}

TEST(VerticalEscape, NeverUpEvenWhenBelowIsBlocked) {
  // A slab just below the body: down is blocked. Up is open on the map, but the down-tilted
  // camera never looked there: no escape (the caller keeps holding).
  const Scene scene =
      escapeScene({test::box("floor_slab", {4, 4, 0.5}, {0, 0, -4.5 - 0.065 - 0.2 - 0.25})});
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  EXPECT_TRUE(verticalEscape(world, validator, test::at(0, 0, -4.5), ReplannerConfig(), 0.01).empty());
  // The same slab above the body instead: down is taken.
  const Scene above =
      escapeScene({test::box("slab", {4, 4, 0.5}, {0, 0, -4.5 + 0.065 + 0.2 + 0.25})});
  const CollisionWorld world_above(above);
  const PathValidator validator_above(above);
  EXPECT_EQ(verticalEscape(world_above, validator_above, test::at(0, 0, -4.5), ReplannerConfig(),
                           0.01).size(), 2u);
}

TEST(VerticalEscape, HalfHeaveInsideTheBoundsAndNothingThatGainsTooLittle) {
  // A pier 0.135 m above the body's top face, the bounds' bottom 0.4 m below the body's centre:
  // 0.6 m down leaves the bounds, 0.3 m down is accepted.
  Scene scene = test::boundedScene("shallow", {-10, -10, -5.0}, {10, 10, 0});
  scene.obstacles = {test::box("pier", {4, 4, 0.2}, {0, 0, -4.3})};
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.6);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, 0.135, 1e-6);
  const auto path = verticalEscape(world, validator, T, ReplannerConfig(), 0.01);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_NEAR(path[1].translation().z(), -4.9, 1e-9);
  // Demanding a gain of 1 m: neither 0.3 m down nor anything up gives it.
  ReplannerConfig c;
  c.escape_min_gain_m = 1.0;
  EXPECT_TRUE(verticalEscape(world, validator, T, c, 0.01).empty());
}

TEST(VerticalEscape, NotThroughTheFloorOfTheBounds) {
  // Bounds' bottom 0.2 m below the body's centre, a slab 0.1 m above it: no heave down fits.
  Scene scene = test::boundedScene("shallow", {-10, -10, -5.0}, {10, 10, 0});
  scene.obstacles = {test::box("pier", {4, 4, 0.2}, {0, 0, -4.8 + 0.065 + 0.1 + 0.1})};
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  EXPECT_TRUE(verticalEscape(world, validator, test::at(0, 0, -4.8), ReplannerConfig(), 0.01).empty());
}

TEST(VerticalEscape, OffWithAZeroHeave) {
  const Scene scene = escapeScene({test::box("slab", {4, 4, 0.5}, {0, 0, -4.5 + 0.065 + 0.2 + 0.25})});
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  ReplannerConfig c;
  c.escape_heave_m = 0.0;
  EXPECT_TRUE(verticalEscape(world, validator, test::at(0, 0, -4.5), c, 0.01).empty());
}

// ------------------------------------------------------------------ give-way to movers

/// A diver-like mover's predicted volume (0.6 m across, 4 m along its motion, 0.6 m high) beside
/// a level body at (0, 0, -4.5): its near face 0.4 m in front of the body's nose (D_min 0.6).
Scene diverBeside() {
  return escapeScene({test::box("diver_swept", {0.6, 4.0, 0.6}, {0.325 + 0.4 + 0.3, 0, -4.5})});
}

TEST(GiveWay, HeavesDeepEnoughToPassUnderAMoverAlongside) {
  const Scene scene = diverBeside();
  const CollisionWorld world(scene);  // the movers alone (the map has nothing else here)
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5);
  const double low_z = -4.5 - 0.3;
  const GiveWay g = giveWayToMovers(world, low_z, T, scene.vehicle_size_m, 0.6, ReplannerConfig());
  ASSERT_TRUE(g.needed);
  EXPECT_NEAR(g.mover_clearance_m, 0.4, 1e-6);
  // The body's top (-4.435) D_min + margin below the mover's bottom (-4.8).
  EXPECT_NEAR(g.heave_m, -4.435 - (low_z - 0.6) + ReplannerConfig().give_way_margin_m, 1e-9);
  ReplannerConfig deep;
  deep.escape_heave_m = g.heave_m;
  double end_m = 0.0;
  const auto path = verticalEscape(world, validator, T, deep, 0.01, &end_m);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_NEAR(path[1].translation().z(), -4.5 - g.heave_m, 1e-9);
  EXPECT_GE(end_m, 0.6);  // out of the mover's way: D_min from its predicted volume
  // The plain heave escape (escape_heave_m 0.6, then 0.3) ends still beside the mover, 0.46 m
  // from it: less than escape_min_gain_m gained, refused (the caller would swim instead).
  EXPECT_TRUE(verticalEscape(world, validator, T, ReplannerConfig(), 0.01).empty());
}

TEST(GiveWay, OnlyNearAMoverAndTheHeaveIsBounded) {
  const Scene scene = diverBeside();
  const CollisionWorld world(scene);
  const ReplannerConfig c;
  // 1.5 m behind the first pose: 1.9 m from the mover, nothing to give way to.
  const GiveWay far = giveWayToMovers(world, -4.8, test::at(-1.5, 0, -4.5),
                                      scene.vehicle_size_m, 0.6, c);
  EXPECT_FALSE(far.needed);
  EXPECT_NEAR(far.mover_clearance_m, 1.9, 1e-6);
  EXPECT_EQ(far.heave_m, 0.0);
  // A mover reaching far down: the heave stops at give_way_max_heave_m.
  const GiveWay deep = giveWayToMovers(world, -9.0, test::at(0, 0, -4.5), scene.vehicle_size_m,
                                       0.6, c);
  EXPECT_TRUE(deep.needed);
  EXPECT_DOUBLE_EQ(deep.heave_m, c.give_way_max_heave_m);
  // A mover whose lowest point is above the body: at least the plain escape_heave_m.
  const GiveWay high = giveWayToMovers(world, -3.0, test::at(0, 0, -4.5), scene.vehicle_size_m,
                                       0.6, c);
  EXPECT_DOUBLE_EQ(high.heave_m, c.escape_heave_m);
  // No movers: never needed.
  const Scene empty = escapeScene({});
  EXPECT_FALSE(giveWayToMovers(CollisionWorld(empty), -4.8, test::at(0, 0, -4.5),
                               scene.vehicle_size_m, 0.6, c).needed);
  // A pitched body: its raised nose counts, the heave is deeper than for the level body.
  Eigen::Isometry3d pitched = test::at(0, 0, -4.5);
  pitched.linear() = Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const GiveWay level = giveWayToMovers(world, -4.8, test::at(0, 0, -4.5), scene.vehicle_size_m,
                                        0.6, c);
  const GiveWay nose_up = giveWayToMovers(world, -4.8, pitched, scene.vehicle_size_m, 0.6, c);
  ASSERT_TRUE(nose_up.needed);
  EXPECT_GT(nose_up.heave_m, level.heave_m + 0.05);
}

TEST(GiveWay, BadConfigNamesTheField) {
  ReplannerConfig c;
  c.give_way_max_heave_m = -1.0;
  try {
    Replanner r(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("give_way_max_heave_m"), std::string::npos);
  }
  c = ReplannerConfig();
  c.give_way_margin_m = std::nan("");
  EXPECT_THROW(Replanner r(c), std::invalid_argument);
}

// ------------------------------------------------------------------ observed space

/// Camera optical frame (z forward, x right, y down) of a level body at position_map heading +x,
/// the camera tilted tilt_deg down (the Aqua2 front camera: 40 deg).
Eigen::Isometry3d camera(const Eigen::Vector3d& position_map, double tilt_deg) {
  Eigen::Matrix3d R_body_optical;
  R_body_optical.col(0) = Eigen::Vector3d(0, -1, 0);
  R_body_optical.col(1) = Eigen::Vector3d(0, 0, -1);
  R_body_optical.col(2) = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = position_map;
  T.linear() =
      Eigen::AngleAxisd(tilt_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      R_body_optical;
  return T;
}

TEST(ObservedSpace, FrustumOfTheDownTiltedCamera) {
  ObservedSpaceConfig c;
  c.voxel_m = 0.1;
  ObservedSpace space(c);
  EXPECT_FALSE(space.observed(Eigen::Vector3d(2, 0, -0.5)));
  space.addView(camera(Eigen::Vector3d::Zero(), 40.0));
  EXPECT_GT(space.size(), 0u);
  EXPECT_TRUE(space.observed(Eigen::Vector3d(2.0, 0.0, -0.5)));   // ahead, below the horizon
  EXPECT_TRUE(space.observed(Eigen::Vector3d(2.0, 1.5, -1.0)));   // to the side, inside 120 deg
  EXPECT_TRUE(space.observed(Eigen::Vector3d(1.0, 0.0, -3.0)));   // steeply down (-72 deg)
  // The top edge of the image is 5 deg above the horizon: 0.5 m above at 2 m (14 deg) is unseen.
  EXPECT_FALSE(space.observed(Eigen::Vector3d(2.0, 0.0, 0.5)));
  EXPECT_FALSE(space.observed(Eigen::Vector3d(-2.0, 0.0, -0.5)));  // behind
  EXPECT_FALSE(space.observed(Eigen::Vector3d(6.5, 0.0, -1.0)));   // beyond range (6 m)
  EXPECT_FALSE(space.observed(Eigen::Vector3d(0.5, 2.0, -0.5)));   // beyond the 60 deg half-width
}

TEST(ObservedSpace, BodyBoxIsObservedAndMemoryIsBoundedByVolume) {
  ObservedSpace space;
  space.addBox(Eigen::Isometry3d(Eigen::Translation3d(5, 5, -5)),
               Eigen::Vector3d(0.65, 0.45, 0.13));
  EXPECT_TRUE(space.observed(Eigen::Vector3d(5.3, 5.2, -5.0)));
  EXPECT_FALSE(space.observed(Eigen::Vector3d(5.0, 5.0, -4.5)));
  space.addView(camera(Eigen::Vector3d(0, 0, -2), 40.0));
  const std::size_t once = space.size();
  for (int i = 0; i < 20; ++i) space.addView(camera(Eigen::Vector3d(0, 0, -2), 40.0));
  EXPECT_EQ(space.size(), once);  // hovering: the same view adds nothing
}

TEST(ObservedSpace, SeenObstacleTopIsExtrudedUntilTheWaterAboveItIsSeen) {
  ObservedSpaceConfig c;
  c.voxel_m = 0.1;
  ObservedSpace space(c);
  // A wall 1.5 m ahead of a level camera at z = 0, seen up to z = 0.1 (the image top, +5 deg,
  // reaches only z = 0.13 there): the water above its seen top was never observed.
  space.addView(camera(Eigen::Vector3d::Zero(), 40.0));
  const std::vector<Eigen::Vector3d> wall{{1.5, -1, -2},  {1.6, -1, -2},  {1.5, 1, -2},
                                          {1.6, 1, -2},   {1.5, -1, 0.1}, {1.6, -1, 0.1},
                                          {1.5, 1, 0.1},  {1.6, 1, 0.1}};
  double lifted_m = 0.0;
  const auto extruded = extrudeIntoUnobserved(wall, space, 1.5, 0.05, 0.7, &lifted_m);
  EXPECT_GT(lifted_m, 1.0);
  EXPECT_GT(extruded.size(), wall.size());
  double top = -1e9;
  for (const auto& p : extruded) top = std::max(top, p.z());
  EXPECT_NEAR(top, 0.1 + 1.5, 1e-9);
  // Only the first 0.7 m above the top matter: seen from 2.5 m back at 0.4 m, the image top
  // reaches 0.62 m at the wall, the voxel [0.7, 0.8] stays unseen: still extruded.
  space.addView(camera(Eigen::Vector3d(-1.0, 0, 0.4), 40.0));
  extrudeIntoUnobserved(wall, space, 1.5, 0.05, 0.7, &lifted_m);
  EXPECT_DOUBLE_EQ(lifted_m, 1.5);
  // Seen from 5 m back at 0.5 m, the water above the wall's top is in the image (up to 0.94 m at
  // the wall): no extrusion any more.
  space.addView(camera(Eigen::Vector3d(-3.5, 0, 0.5), 40.0));
  const auto again = extrudeIntoUnobserved(wall, space, 1.5, 0.05, 0.7, &lifted_m);
  EXPECT_DOUBLE_EQ(lifted_m, 0.0);
  EXPECT_EQ(again.size(), wall.size());
}

TEST(ObservedSpace, RejectsBadConfig) {
  ObservedSpaceConfig c;
  c.voxel_m = 0.0;
  EXPECT_THROW(ObservedSpace{c}, std::invalid_argument);
  c = ObservedSpaceConfig();
  c.hfov_rad = 4.0;
  EXPECT_THROW(ObservedSpace{c}, std::invalid_argument);
}

// ------------------------------------------------------------------ swim escape

/// A tall square pillar (0.3 m) beside the rear half of a body at (0, 0, -4.5) facing +x, 0.15 m
/// from its left side: heaving down keeps the same clearance, swimming on leaves it behind.
Scene pillarBesideTail() {
  return escapeScene({test::box("pillar", {0.3, 0.3, 8.0}, {-0.15, 0.225 + 0.15 + 0.15, -4.5})});
}

/// The body's trail: where it swam along the x axis at z = -4.5 up to the origin (2 m).
ObservedSpace trailAlongX() {
  ObservedSpace trail;
  for (double x = -2.0; x <= 0.0; x += 0.25) {
    trail.addBox(test::at(x, 0, -4.5), Eigen::Vector3d(0.65, 0.45, 0.13));
  }
  return trail;
}

TEST(SwimEscape, SwimsOnWhenTheHeaveDownGainsNothing) {
  const Scene scene = pillarBesideTail();
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, 0.15, 1e-6);
  // The heave escape cannot help here: the pillar reaches far below the body.
  ASSERT_TRUE(verticalEscape(world, validator, T, ReplannerConfig(), 0.01).empty());
  double end_m = 0.0;
  const auto path = swimEscape(world, validator, T, ReplannerConfig(), 0.01, nullptr, &end_m);
  ASSERT_GE(path.size(), 2u);
  EXPECT_TRUE(path.front().isApprox(T));
  EXPECT_GE(end_m, start_m + ReplannerConfig().escape_min_gain_m);
  EXPECT_NEAR(world.bodyDistance(path.back()).distance_m, end_m, 1e-9);
  // The relaxed escape clearance kept on the way (turn included), level, within 60 deg ahead.
  const double required_m = start_m - ReplannerConfig().escape_margin_m;
  EXPECT_TRUE(validator.validate(path, required_m, 0.01).valid);
  const Eigen::Vector3d move = path.back().translation() - T.translation();
  EXPECT_NEAR(move.z(), 0.0, 1e-9);
  EXPECT_GT(move.x(), move.head<2>().norm() * std::cos(M_PI / 3.0) - 1e-9);
  EXPECT_NEAR((path.back().rotation() * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-9);
}

TEST(SwimEscape, TurnsBackOnlyIntoObservedWater) {
  // Nose-on to a wall 0.28 m ahead, heading 17 deg off its normal (reproduced in the wreck under
  // load): every heading within 60 deg stays near the wall; turning round on the spot (a corner
  // swings 0.02 m closer, within the escape margin) and swimming back gains, but only into water
  // known to be free.
  const double yaw = 0.3;
  const double nose_m = 0.325 * std::cos(yaw) + 0.225 * std::sin(yaw);
  const Scene scene = escapeScene({test::box("wall", {0.2, 8, 8}, {nose_m + 0.28 + 0.1, 0, -4.5})});
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5, yaw);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, 0.28, 1e-6);
  ASSERT_TRUE(verticalEscape(world, validator, T, ReplannerConfig(), 0.01).empty());
  EXPECT_TRUE(swimEscape(world, validator, T, ReplannerConfig(), 0.01).empty());
  // Observed: only a box far away.
  ObservedSpace far_away;
  far_away.addBox(test::at(5, 5, -4.5), Eigen::Vector3d(1, 1, 1));
  EXPECT_TRUE(swimEscape(world, validator, T, ReplannerConfig(), 0.01, &far_away).empty());
  // Observed: the body's trail behind it.
  const ObservedSpace trail = trailAlongX();
  double end_m = 0.0;
  const auto path = swimEscape(world, validator, T, ReplannerConfig(), 0.01, &trail, &end_m);
  // Backing off along the trail (no turn): a turn round on the spot ends in the same place.
  ASSERT_EQ(path.size(), 2u);
  EXPECT_TRUE(trail.observed(path.back().translation()));
  EXPECT_LT(path.back().translation().x(), -0.2);
  EXPECT_NEAR(std::atan2(path.back().rotation()(1, 0), path.back().rotation()(0, 0)), yaw, 1e-9);
  EXPECT_GE(end_m, start_m + ReplannerConfig().escape_min_gain_m);
  EXPECT_TRUE(validator.validate(path, start_m - ReplannerConfig().escape_margin_m, 0.01).valid);
  // Observed: only the water 150 deg round from the heading, not the water straight behind:
  // the escape turns on the spot (beyond 60 deg) and swims there.
  const double turned_yaw = yaw + 5.0 * M_PI / 6.0;
  const Eigen::Vector3d turned_end_map = T.translation() + ReplannerConfig().escape_swim_m *
      Eigen::Vector3d(std::cos(turned_yaw), std::sin(turned_yaw), 0.0);
  ObservedSpace side;
  side.addBox(test::at(turned_end_map.x(), turned_end_map.y(), turned_end_map.z()), Eigen::Vector3d(0.01, 0.01, 0.01));
  ASSERT_FALSE(side.observed(T.translation() - ReplannerConfig().escape_swim_m *
                                                   Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0)));
  const auto turned = swimEscape(world, validator, T, ReplannerConfig(), 0.01, &side, &end_m);
  ASSERT_EQ(turned.size(), 3u);  // turned on the spot first
  EXPECT_TRUE(turned[1].translation().isApprox(T.translation()));
  EXPECT_TRUE(turned.back().translation().isApprox(turned_end_map, 1e-9));
  EXPECT_GE(end_m, start_m + ReplannerConfig().escape_min_gain_m);
  EXPECT_TRUE(validator.validate(turned, start_m - ReplannerConfig().escape_margin_m, 0.01).valid);
}

TEST(SwimEscape, BacksOffWhenNoseOnToAPillar) {
  // Nose-on to a tall square pillar 0.04 m ahead (reproduced in cluttered_online: 80 s at
  // pillar_1): the heave gains nothing, every turn sweeps the nose into the pillar, only the
  // swim straight back along the trail helps.
  const Scene scene = escapeScene({test::box("pillar", {0.3, 0.3, 8.0}, {0.325 + 0.04 + 0.15, 0.0, -4.5})});
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, 0.04, 1e-6);
  ASSERT_TRUE(verticalEscape(world, validator, T, ReplannerConfig(), 0.01).empty());
  const ObservedSpace trail = trailAlongX();
  double end_m = 0.0;
  const auto path = swimEscape(world, validator, T, ReplannerConfig(), 0.01, &trail, &end_m);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_NEAR(path.back().translation().x(), -ReplannerConfig().escape_swim_m, 1e-9);
  EXPECT_NEAR(path.back().translation().y(), 0.0, 1e-9);
  EXPECT_TRUE(path.back().linear().isApprox(T.linear(), 1e-9));
  EXPECT_NEAR(end_m, start_m + ReplannerConfig().escape_swim_m, 1e-6);
  // Not into unobserved water: without the trail nothing (or a swim ahead, never backwards).
  const auto blind = swimEscape(world, validator, T, ReplannerConfig(), 0.01);
  for (const auto& pose : blind) EXPECT_GE(pose.translation().x(), -1e-9);
}

TEST(SwimEscape, BacksOffWhenTouchingAPillar) {
  // A case seen in CI: the nose 0.02 m inside pillar_1's hull (true clearance -0.02 m),
  // then every escape refused for 175 s, as they demanded a clearance of 0 from the start on.
  const Scene scene =
      escapeScene({test::box("pillar", {0.3, 0.3, 8.0}, {0.325 - 0.02 + 0.15, 0.0, -4.5})});
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, -0.02, 1e-3);
  const ObservedSpace trail = trailAlongX();
  double end_m = 0.0;
  const auto path = swimEscape(world, validator, T, ReplannerConfig(), 0.01, &trail, &end_m);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_LT(path.back().translation().x(), -0.1);  // backwards along the trail
  EXPECT_GT(end_m, start_m + ReplannerConfig().escape_min_gain_m);
  // The online acceptance of a plan from there: backing off passes, swimming on does not.
  const ReplannerConfig config;
  const double first_m = Replanner(config).requiredClearance(0.6, start_m);
  EXPECT_TRUE(checkEscapePath(validator, {T, test::at(-1.5, 0, -4.5)}, 0.6, first_m, start_m,
                              config, 0.01)
                  .valid);
  EXPECT_FALSE(checkEscapePath(validator, {T, test::at(1.5, 0, -4.5)}, 0.6, first_m, start_m,
                               config, 0.01)
                   .valid);
}

TEST(SwimEscape, NothingWhenBoxedInOrSwitchedOff) {
  // Walls 0.15 m from both sides and the nose: every turn sweeps closer, no swim gains.
  const Scene boxed = escapeScene({test::box("left", {4, 0.2, 8}, {0, 0.225 + 0.15 + 0.1, -4.5}),
                                   test::box("right", {4, 0.2, 8}, {0, -0.225 - 0.15 - 0.1, -4.5}),
                                   test::box("front", {0.2, 4, 8}, {0.325 + 0.15 + 0.1, 0, -4.5})});
  const CollisionWorld world(boxed);
  const PathValidator validator(boxed);
  double end_m = 0.0;
  EXPECT_TRUE(swimEscape(world, validator, test::at(0, 0, -4.5), ReplannerConfig(), 0.01, nullptr,
                         &end_m).empty());
  EXPECT_TRUE(std::isnan(end_m));
  // Switched off.
  const Scene scene = pillarBesideTail();
  const CollisionWorld world2(scene);
  const PathValidator validator2(scene);
  ReplannerConfig off;
  off.escape_swim_m = 0.0;
  EXPECT_TRUE(swimEscape(world2, validator2, test::at(0, 0, -4.5), off, 0.01).empty());
  ReplannerConfig bad;
  bad.escape_swim_m = -1.0;
  EXPECT_THROW(Replanner r(bad), std::invalid_argument);
}

TEST(SwimEscape, TurnsAwayFromALongWallBesideTheBodyWhileSwimming) {
  // A long wall 0.24 m from the body's left side (a stall seen on wreck, reproduced under
  // load): straight on gains nothing, a turn on the spot swings the tail towards the wall; a
  // turn made while swimming away gains.
  const Scene scene = escapeScene({test::box("wall", {8, 0.2, 8}, {0, 0.225 + 0.24 + 0.1, -4.5})});
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -4.5);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, 0.24, 1e-6);
  ASSERT_TRUE(verticalEscape(world, validator, T, ReplannerConfig(), 0.01).empty());
  double end_m = 0.0;
  const auto path = swimEscape(world, validator, T, ReplannerConfig(), 0.01, nullptr, &end_m);
  ASSERT_EQ(path.size(), 2u);  // no turn on the spot
  EXPECT_LT(path.back().translation().y(), -0.1);  // away from the wall
  EXPECT_GE(end_m, start_m + ReplannerConfig().escape_min_gain_m);
  const double required_m = start_m - ReplannerConfig().escape_margin_m;
  EXPECT_TRUE(validator.validate(path, required_m, 0.01).valid);
  // The same heading turned on the spot first is refused: the tail would swing closer.
  Eigen::Isometry3d T_turned = path.back();
  T_turned.translation() = T.translation();
  EXPECT_FALSE(validator.validate({T, T_turned, path.back()}, required_m, 0.01).valid);
}

}  // namespace
}  // namespace aquanav
