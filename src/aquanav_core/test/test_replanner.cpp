/**
 * @file test_replanner.cpp
 * @brief Replanning policy (replanner.h): remaining path, fixed-rate and clearance-loss triggers,
 * hold, warm start, escape clearance.
 */
#include <gtest/gtest.h>

#include <stdexcept>

#include "aquanav_core/planning/replanner.h"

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

TEST(Replanner, NoPeriodicReplanNearTheGoal) {
  Replanner r;
  r.setGoal(Eigen::Vector3d(8, 4, -2));
  r.notePlanned(0.0, true, lPath());
  EXPECT_EQ(r.decide(1.0, Eigen::Vector3d(7.8, 4, -2)), ReplanReason::None);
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
  EXPECT_LE(r.requiredClearance(0.6, 0.0), 0.0);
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

}  // namespace
}  // namespace aquanav
