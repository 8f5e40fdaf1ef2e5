/**
 * @file test_online_navigator.cpp
 * @brief The online policy (online_navigator.h) in situations built directly: the committed
 * part stays in observed-free water (a pillar with an unseen top, an overhang, a start next to
 * unknown water), stop and look, giving up with a reason, a mover, the paper's rule as baseline,
 * parameters by name.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "aquanav_core/mapping/free_space_map.h"
#include "aquanav_core/navigation/online_navigator.h"

#include "test_builders.h"

namespace aquanav {
namespace {

using test::at;
using test::kBodySize_m;
using test::worstNextSegmentRise;

/// 30 x 10 x 8 m channel, floor at -8, start (0, 0, -6) facing +x, goal (20, 0, -6).
Scene channel() {
  Scene s = test::sceneWithQuery("channel", {-3, -5, -8}, {27, 5, 0}, {0, 0, -6}, {20, 0, -6});
  s.floor_z = -8.0;
  return s;
}

/// Box polytope (8 corners) with the given min and max corners [m].
ConvexPolytope boxPolytope(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           const std::string& name) {
  ConvexPolytope p;
  p.name = name;
  for (int i = 0; i < 8; ++i) {
    p.vertices_map.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                                i & 4 ? hi.z() : lo.z());
  }
  return p;
}

/// Observed-free water: the boxes given (min, max corners), as the body's own volume would be.
std::shared_ptr<const FreeSpaceSnapshot> observed(
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes, double floor_z = -8.0) {
  FreeSpaceMap map(FreeSpaceMapConfig(), 0.0, floor_z);
  for (const auto& [lo, hi] : boxes) map.addBox(at(0.5 * (lo + hi)), hi - lo);
  return map.snapshot();
}

OnlineNavigatorConfig quickConfig() {
  OnlineNavigatorConfig c;
  c.look_dwell_s = 0.0;
  return c;
}

/// Every pose of the committed part (sampled) lies in observed-free water with the margin,
/// but for the exemption around its first pose.
void expectCommittedObserved(const std::vector<Eigen::Isometry3d>& committed,
                             const FreeSpaceSnapshot& free, double margin_m) {
  ASSERT_FALSE(committed.empty());
  const Eigen::Vector3d start = committed.front().translation();
  const double exempt = 0.5 * kBodySize_m.norm() + margin_m;
  for (std::size_t i = 0; i + 1 < committed.size(); ++i) {
    for (double s = 0.0; s <= 1.0; s += 0.05) {
      const Eigen::Isometry3d T = interpolatePose(committed[i], committed[i + 1], s);
      EXPECT_TRUE(free.boxFree(T, kBodySize_m, margin_m - 0.11, start, exempt))
          << "segment " << i << " s " << s << " at " << T.translation().transpose();
    }
  }
}

TEST(CommittedPrefix, EndsBeforeUnobservedWaterAndSaysWhere) {
  // Observed: x in [-2, 6], |y| <= 1.5, z in [-7, -5].
  const auto free = observed({{{-2, -1.5, -7}, {6, 1.5, -5}}});
  const std::vector<Eigen::Isometry3d> path{at(0, 0, -6), at(5, 0, -6), at(10, 0, -6)};
  const CommitResult c = committedPrefix(path, free.get(), kBodySize_m, 0.4, 20.0, 0.1, 0.15);
  EXPECT_TRUE(c.blocked);
  EXPECT_FALSE(c.whole_path);
  // Front face + margin (0.325 + 0.4) within the observed 6 m, with a voxel's slack.
  EXPECT_GT(c.length_m, 6.0 - 0.725 - 0.3);
  EXPECT_LT(c.length_m, 6.0 - 0.725 + 0.2);
  EXPECT_GT(c.first_unknown_map.x(), 5.8);
  EXPECT_NEAR(c.committed_map.back().translation().x(), c.length_m, 1e-6);
  // Cut by length, not by unknown water.
  const CommitResult shorter = committedPrefix(path, free.get(), kBodySize_m, 0.4, 2.0, 0.1, 0.15);
  EXPECT_FALSE(shorter.blocked);
  EXPECT_NEAR(shorter.length_m, 2.0, 1e-9);
  EXPECT_NEAR(shorter.committed_map.back().translation().x(), 2.0, 1e-9);
  // No free space: the whole path (the paper's rule).
  const CommitResult all = committedPrefix(path, nullptr, kBodySize_m, 0.4, 100.0, 0.1, 0.15);
  EXPECT_TRUE(all.whole_path);
  EXPECT_EQ(all.committed_map.size(), 3u);
}

TEST(LookPose, PointsTheTiltedCameraAtTheTarget) {
  const double tilt = 40.0 * M_PI / 180.0, max_pitch = 45.0 * M_PI / 180.0;
  const Eigen::Isometry3d T = at(1, 2, -3, 0.3);
  // Straight ahead at the same depth: nose up by the tilt, so the camera axis is level.
  Eigen::Isometry3d L = lookPose(T, {11, 2, -3}, tilt, max_pitch);
  EXPECT_TRUE(L.translation().isApprox(T.translation()));
  const Eigen::Vector3d camera_axis =
      L.rotation() * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(camera_axis.z(), 0.0, 1e-9);
  EXPECT_NEAR(std::atan2(camera_axis.y(), camera_axis.x()), 0.0, 1e-9);  // yawed to +x
  EXPECT_GT((L.rotation() * Eigen::Vector3d::UnitX()).z(), 0.5);          // nose up
  // High above: the pitch is limited.
  L = lookPose(T, {2, 2, 5}, tilt, max_pitch);
  EXPECT_NEAR(std::asin((L.rotation() * Eigen::Vector3d::UnitX()).z()), max_pitch, 1e-9);
  // Straight above: the yaw is kept.
  L = lookPose(T, {1, 2, 5}, tilt, max_pitch);
  const Eigen::Vector3d x = L.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(x.y(), x.x()), 0.3, 1e-9);
}

TEST(OnlineNavigator, StartNextToUnknownWaterLooksInsteadOfSwimming) {
  OnlineNavigator nav(channel(), PlannerConfig(), quickConfig());
  nav.setGoal({20, 0, -6});
  // Only the body's neighbourhood is observed.
  nav.setMap({}, observed({{{-0.5, -0.4, -6.2}, {0.5, 0.4, -5.8}}}), 0.0, at(0, 0, -6));
  const NavDecision d = nav.step(at(0, 0, -6), 0.0);
  EXPECT_TRUE(d.planned);
  EXPECT_TRUE(d.plan.success);
  EXPECT_EQ(d.mode, NavMode::Look) << d.reason;
  EXPECT_TRUE(d.path_changed);
  ASSERT_EQ(d.committed_map.size(), 2u);
  // A turn on the spot: no translation.
  EXPECT_LT((d.committed_map[1].translation() - d.committed_map[0].translation()).norm(), 1e-9);
  EXPECT_NE(d.reason.find("unobserved"), std::string::npos);
  // The optimistic plan to the goal is there (unknown treated as free).
  EXPECT_GT(pathLength(d.optimistic_map), 19.0);
}

TEST(OnlineNavigator, PillarWithAnUnseenTopIsNotClimbedBlind) {
  // The lower part of a pillar on the route is seen (a hull up to z = -4.5); the water is
  // observed up to z = -4.6 only, so the optimistic plan over it climbs into unseen water.
  Scene scene = channel();
  scene.goal.position_map = Eigen::Vector3d(10, 0, -2.5);
  OnlineNavigator nav(scene, PlannerConfig(), quickConfig());
  nav.setGoal(scene.goal.position_map);
  const auto free = observed({{{-2, -4.9, -8}, {12, 4.9, -4.6}}});
  nav.setMap({boxPolytope({4, -4.9, -8}, {5, 4.9, -4.5}, "pillar")}, free, 0.0, at(0, 0, -6));
  NavDecision d = nav.step(at(0, 0, -6), 0.0);
  ASSERT_TRUE(d.plan.success) << d.plan.reason;
  // The plan goes over the seen part; what is committed stays in observed water.
  double top = -1e9;
  for (const auto& T : d.optimistic_map) top = std::max(top, T.translation().z());
  EXPECT_GT(top, -4.5 + 0.6);
  if (d.mode == NavMode::Follow) {
    expectCommittedObserved(d.committed_map, *free, nav.freeMargin());
    double committed_top = -1e9;
    for (const auto& T : d.committed_map) committed_top = std::max(committed_top, T.translation().z());
    EXPECT_LT(committed_top + 0.065 + nav.freeMargin(), -4.6 + 0.21);
  } else {
    EXPECT_EQ(d.mode, NavMode::Look) << d.reason;
  }
}

TEST(OnlineNavigator, OverhangAboveTheRouteIsLookedAt) {
  // Observed everywhere on the way except a slab above the route from x = 2 on (an overhang
  // the down-tilted camera has not seen); the goal is up there.
  Scene scene = channel();
  scene.goal.position_map = Eigen::Vector3d(2.8, 0, -4.5);
  const auto free = observed({{{-3, -4.9, -8}, {12, 4.9, -5.3}}, {{-3, -4.9, -5.3}, {2, 4.9, -1}}});
  // Far from the slab the vehicle follows; the committed part stays out of it.
  OnlineNavigator far(scene, PlannerConfig(), quickConfig());
  far.setGoal(scene.goal.position_map);
  far.setMap({}, free, 0.0, at(-1.5, 0, -6));
  NavDecision d = far.step(at(-1.5, 0, -6), 0.0);
  ASSERT_TRUE(d.plan.success) << d.plan.reason;
  ASSERT_EQ(d.mode, NavMode::Follow) << d.reason;
  expectCommittedObserved(d.committed_map, *free, far.freeMargin());
  // At its edge, with the goal up in it, it looks nose up towards the unobserved water.
  OnlineNavigator edge(scene, PlannerConfig(), quickConfig());
  edge.setGoal(scene.goal.position_map);
  edge.setMap({}, free, 0.0, at(1.6, 0, -5.9));
  d = edge.step(at(1.6, 0, -5.9), 0.0);
  ASSERT_EQ(d.mode, NavMode::Look) << d.reason;
  ASSERT_EQ(d.committed_map.size(), 2u);
  EXPECT_GT((d.committed_map[1].rotation() * Eigen::Vector3d::UnitX()).z(), 0.2);
}

TEST(OnlineNavigator, StopsForGoodAfterMaxLooksWithAReason) {
  OnlineNavigatorConfig config = quickConfig();
  config.max_looks = 3;
  OnlineNavigator nav(channel(), PlannerConfig(), config);
  nav.setGoal({20, 0, -6});
  nav.setMap({}, observed({{{-0.5, -0.4, -6.2}, {0.5, 0.4, -5.8}}}), 0.0, at(0, 0, -6));
  double t = 0.0;
  NavDecision d;
  int looks = 0;
  for (int i = 0; i < 40 && d.mode != NavMode::Stopped; ++i, t += 0.1) {
    // The look is executed at once (the body takes the look attitude), nothing new is seen.
    const Eigen::Isometry3d T =
        nav.mode() == NavMode::Look && nav.committed().size() == 2 ? nav.committed()[1] : at(0, 0, -6);
    d = nav.step(T, t);
    if (d.path_changed && d.mode == NavMode::Look) ++looks;
  }
  EXPECT_EQ(d.mode, NavMode::Stopped);
  EXPECT_EQ(looks, 3);
  EXPECT_NE(d.reason.find("no observed-free way after 3 looks"), std::string::npos) << d.reason;
  EXPECT_TRUE(d.committed_map.empty());
  // Stopped stays stopped until a new goal.
  EXPECT_EQ(nav.step(at(0, 0, -6), t + 1.0).mode, NavMode::Stopped);
  nav.setGoal({20, 0, -6});
  EXPECT_NE(nav.step(at(0, 0, -6), t + 2.0).mode, NavMode::Stopped);
}

TEST(OnlineNavigator, PaperRuleCommitsTheWholePlanThroughUnknownWater) {
  OnlineNavigatorConfig config = quickConfig();
  config.commit_observed_free = false;
  OnlineNavigator nav(channel(), PlannerConfig(), config);
  nav.setGoal({20, 0, -6});
  nav.setMap({}, nullptr, 0.0, at(0, 0, -6));
  const NavDecision d = nav.step(at(0, 0, -6), 0.0);
  EXPECT_EQ(d.mode, NavMode::Follow) << d.reason;
  EXPECT_NEAR(d.committed_length_m, pathLength(d.optimistic_map), 1e-9);
  EXPECT_NEAR(d.committed_map.back().translation().x(), 20.0, 1e-6);
}

TEST(OnlineNavigator, LookAheadCoeffPitchesOnlinePlansAlongTheirClimb) {
  OnlineNavigatorConfig config = quickConfig();
  config.commit_observed_free = false;  // the plan alone matters here
  const Eigen::Vector3d goal(12, 0, -2);  // a 18 deg climb from (0, 0, -6)
  double rise[2];
  for (int on = 0; on < 2; ++on) {
    config.look_ahead_coeff = on ? 200.0 : 0.0;
    OnlineNavigator nav(channel(), PlannerConfig(), config);
    ASSERT_EQ(nav.setGoal(goal), "");
    nav.setMap({}, nullptr, 0.0, at(0, 0, -6));
    const NavDecision d = nav.step(at(0, 0, -6), 0.0);
    ASSERT_TRUE(d.plan.success) << d.plan.reason;
    rise[on] = worstNextSegmentRise(d.optimistic_map);
    EXPECT_EQ(nav.plannerConfig().visibility_coeff, 0.0) << "the planner's own config is kept";
  }
  EXPECT_GT(rise[0], 0.2);   // level body, the climb above the camera's view
  EXPECT_LT(rise[1], 0.03);  // pitched along it
}

TEST(OnlineNavigator, KeepsTheCommittedPartWhenANewPlanCannotCommitAndReplansOnLoss) {
  OnlineNavigator nav(channel(), PlannerConfig(), quickConfig());
  nav.setGoal({20, 0, -6});
  const auto wide = observed({{{-2, -4.9, -8}, {8, 4.9, -3}}});
  nav.setMap({}, wide, 0.0, at(0, 0, -6));
  NavDecision d = nav.step(at(0, 0, -6), 0.0);
  ASSERT_EQ(d.mode, NavMode::Follow) << d.reason;
  const auto committed = d.committed_map;
  EXPECT_GT(d.committed_length_m, 2.9);
  // A new map sees an obstacle right across the committed part: it is dropped, the vehicle holds
  // or replans at once (no waiting for the period).
  nav.setMap({boxPolytope({1.5, -4.9, -8}, {1.8, 4.9, -0.2}, "wall")}, wide, 0.05, at(0.1, 0, -6));
  EXPECT_EQ(nav.counters().clearance_losses, 1u);
  d = nav.step(at(0.1, 0, -6), 0.06);
  EXPECT_TRUE(d.planned);
  EXPECT_NE(d.mode, NavMode::Follow);
}

TEST(OnlineNavigator, AnEscapeEpisodeDoesNotCreepTowardsTheWall) {
  // A start closer than d_min (0.6) in a corridor, 0.44 m from both walls (inner faces at
  // |y| = 0.665), open water after it (x > 3).
  OnlineNavigator nav(channel(), PlannerConfig(), quickConfig());
  ASSERT_EQ(nav.setGoal({20, 0, -6}), "");
  const std::vector<ConvexPolytope> walls{
      boxPolytope({-3, 0.665, -8}, {3, 4.9, -0.2}, "left"),
      boxPolytope({-3, -4.9, -8}, {3, -0.665, -0.2}, "right")};
  const auto wide = observed({{{-3, -4.9, -8}, {27, 4.9, -3}}});
  nav.setMap(walls, wide, 0.0, at(-1, 0, -6));
  nav.step(at(-1, 0, -6), 0.0);
  ASSERT_NEAR(nav.context().world->bodyDistance(at(-1, 0, -6)).distance_m, 0.44, 0.005);
  // The body has drifted 0.03 m towards the left wall (within escape_margin_m), as a turn or
  // the tracking error does. Referred to its present clearance (0.41), a plan along the wall at
  // that distance would pass, and the next drift would take it closer again; the episode began
  // at 0.44, so whatever is committed now keeps that after its dip.
  const Eigen::Isometry3d drifted = at(-1, 0.03, -6);
  nav.setMap(walls, wide, 0.2, drifted);
  const NavDecision d = nav.step(drifted, 0.2);
  ASSERT_TRUE(d.planned);
  const EscapeConfig escape;
  double arc_m = 0.0;
  for (std::size_t i = 0; i + 1 < d.committed_map.size(); ++i) {
    const double seg_m =
        (d.committed_map[i + 1].translation() - d.committed_map[i].translation()).norm();
    for (double s = 0.0; s <= 1.0; s += 0.1) {
      const Eigen::Isometry3d T = interpolatePose(d.committed_map[i], d.committed_map[i + 1], s);
      const double clearance_m = nav.context().world->bodyDistance(T).distance_m;
      EXPECT_GE(clearance_m, 0.44 - escape.escape_margin_m - 0.01) << "at " << T.translation().transpose();
      if (arc_m + s * seg_m > escape.escape_dip_length_m + 0.05) {
        EXPECT_GE(clearance_m, 0.44 - 0.011) << "after the dip, at " << T.translation().transpose();
      }
    }
    arc_m += seg_m;
  }
}

TEST(OnlineNavigator, AnEscapeReferenceFallsWithTheMapNotWithTheBody) {
  // The corridor of the test above: the body 0.44 m from both walls (d_min 0.6).
  OnlineNavigator nav(channel(), PlannerConfig(), quickConfig());
  ASSERT_EQ(nav.setGoal({20, 0, -6}), "");
  auto walls = [](double left_face_y, double right_face_y = -0.665) {
    return std::vector<ConvexPolytope>{
        boxPolytope({-3, left_face_y, -8}, {3, 4.9, -0.2}, "left"),
        boxPolytope({-3, -4.9, -8}, {3, right_face_y, -0.2}, "right")};
  };
  const auto wide = observed({{{-3, -4.9, -8}, {27, 4.9, -3}}});
  nav.setMap(walls(0.665), wide, 0.0, at(-1, 0, -6));
  NavDecision d = nav.step(at(-1, 0, -6), 0.0);
  ASSERT_TRUE(d.planned);
  const double latched_m = nav.escapeReferenceM();
  EXPECT_NEAR(latched_m, 0.44, 0.005);
  // An escape commits only a short part, which the controller swims slowly.
  if (d.mode == NavMode::Follow) {
    EXPECT_LE(d.committed_length_m, nav.config().escape_commit_max_m + 1e-9);
  }
  // Drifted 0.08 m towards the left wall (beyond escape_margin_m: a turn, the tracking error):
  // the reference stays, and no committed part leaves the body closer than that after its dip.
  const Eigen::Isometry3d drifted = at(-1, 0.08, -6);
  nav.setMap(walls(0.665), wide, 0.1, drifted);
  const double drifted_m = nav.context().world->bodyDistance(drifted).distance_m;
  ASSERT_LT(drifted_m, latched_m - EscapeConfig().escape_margin_m);
  d = nav.step(drifted, 0.1);
  ASSERT_TRUE(d.planned);
  EXPECT_NEAR(nav.escapeReferenceM(), latched_m, 1e-9);
  if (d.mode == NavMode::Follow) {
    const Eigen::Isometry3d end = d.committed_map.back();
    EXPECT_GE(nav.context().world->bodyDistance(end).distance_m, latched_m - 0.011);
  }
  // The map grows 0.05 m onto the body (the left wall's face seen closer): the reference falls
  // by as much.
  nav.setMap(walls(0.615), wide, 0.2, drifted);
  EXPECT_NEAR(nav.escapeReferenceM(), latched_m - 0.05, 0.005);
  // Back in the middle (0.415 m from both walls), further than the reference: it rises to the
  // body's clearance (a ratchet).
  const Eigen::Isometry3d middle = at(-1, -0.025, -6);
  nav.setMap(walls(0.615), wide, 0.3, middle);
  nav.step(middle, 0.3);
  EXPECT_NEAR(nav.escapeReferenceM(), nav.context().world->bodyDistance(middle).distance_m, 1e-9);
  EXPECT_GT(nav.escapeReferenceM(), latched_m - 0.05 + 0.01);
}

TEST(OnlineNavigator, MoverIsSweptAlongItsVelocityBeforePlanning) {
  // A 0.5 m box crossing the route ahead at 0.5 m/s (+y), seen every 0.2 s.
  OnlineNavigatorConfig config = quickConfig();
  config.commit_observed_free = false;
  OnlineNavigator nav(channel(), PlannerConfig(), config);
  nav.setGoal({20, 0, -6});
  double t = 0.0;
  for (int i = 0; i <= 12; ++i, t += 0.2) {
    const double y = -2.5 + 0.5 * t;
    nav.setMap({boxPolytope({6, y - 0.25, -6.25}, {6.5, y + 0.25, -5.75}, "diver")}, nullptr, t,
               at(0, 0, -6));
  }
  // The diver was last seen at y = -1.3 and heads for the route: the world the plan keeps d_min
  // from holds its volume swept 1.5 m on (3 s at 0.5 m/s), across the route.
  const double d_route = nav.context().world->bodyDistance(at(6.25, 0, -6)).distance_m;
  const double d_far = nav.context().world->bodyDistance(at(6.25, 3.5, -6)).distance_m;
  EXPECT_LT(d_route, 0.3);
  EXPECT_GT(d_far, 0.5);
  const NavDecision d = nav.step(at(0, 0, -6), t - 0.2);
  ASSERT_TRUE(d.plan.success) << d.plan.reason;
  for (std::size_t i = 0; i + 1 < d.committed_map.size(); ++i) {
    const Eigen::Vector3d p = d.committed_map[i].translation();
    if (std::abs(p.x() - 6.25) < 0.3) {
      EXPECT_GT(std::abs(p.y()) + std::abs(p.z() + 6), 0.5);
    }
  }
}

TEST(OnlineNavigator, BadGoalsAreRefusedWithTheirCause) {
  OnlineNavigator nav(channel(), PlannerConfig(), quickConfig());
  EXPECT_NE(nav.setGoal({40, 0, -6}).find("bounds"), std::string::npos);
  EXPECT_FALSE(nav.hasGoal());
  EXPECT_NE(nav.setGoal({5, 0, 0.5}), "");  // above the surface
  EXPECT_NE(nav.setGoal({5, 0, -7.98}), "");  // in the floor
  EXPECT_NE(nav.setGoal({std::nan(""), 0, -6}).find("not finite"), std::string::npos);
  EXPECT_FALSE(nav.hasGoal());
  EXPECT_EQ(nav.setGoal({5, 0, -6}), "");
  EXPECT_TRUE(nav.hasGoal());
}

TEST(OnlineNavigator, GoalInsideAnObstacleSeenOnTheWayStopsWithAReason) {
  OnlineNavigatorConfig config = quickConfig();
  config.max_hold_s = 1.0;
  config.commit_observed_free = false;
  OnlineNavigator nav(channel(), PlannerConfig(), config);
  ASSERT_EQ(nav.setGoal({10, 0, -6}), "");
  // The map shows a rock around the goal.
  nav.setMap({boxPolytope({9, -1, -7}, {11, 1, -5}, "rock")}, nullptr, 0.0, at(0, 0, -6));
  NavDecision d;
  for (double t = 0.0; t < 3.0 && d.mode != NavMode::Stopped; t += 0.1) d = nav.step(at(0, 0, -6), t);
  EXPECT_EQ(d.mode, NavMode::Stopped);
  EXPECT_NE(d.reason.find("rock"), std::string::npos) << d.reason;
  EXPECT_TRUE(d.committed_map.empty());
}

TEST(OnlineNavigator, ParametersByNameRejectBadValuesAndKeepTheConfig) {
  OnlineNavigatorConfig c;
  setOnlineNavigatorParam(c, "commit_max_m", "2.5");
  EXPECT_DOUBLE_EQ(c.commit_max_m, 2.5);
  setOnlineNavigatorParam(c, "look_max_pitch_deg", "30");
  EXPECT_NEAR(c.look_max_pitch_rad, M_PI / 6.0, 1e-12);
  setOnlineNavigatorParam(c, "replan_rate_hz", "5");
  EXPECT_NEAR(c.replan_period_s, 0.2, 1e-12);
  setOnlineNavigatorParam(c, "commit_observed_free", "false");
  EXPECT_FALSE(c.commit_observed_free);
  for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
           {"commit_max_m", "abc"}, {"replan_rate_hz", "0"}, {"max_looks", "1.5"},
           {"commit_observed_free", "maybe"}, {"free_margin_m", "nan"}}) {
    const OnlineNavigatorConfig before = c;
    try {
      setOnlineNavigatorParam(c, name, value);
      ADD_FAILURE() << name << "=" << value << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_EQ(c.commit_max_m, before.commit_max_m);
    EXPECT_EQ(c.max_looks, before.max_looks);
    EXPECT_EQ(c.replan_period_s, before.replan_period_s);
  }
  EXPECT_THROW(setOnlineNavigatorParam(c, "nonsense", "1"), std::invalid_argument);
  EXPECT_TRUE(isOnlineNavigatorParam("free_margin_m"));
  EXPECT_FALSE(isOnlineNavigatorParam("d_min"));
  // Every documented parameter reads back its default.
  OnlineNavigatorConfig defaults;
  for (const auto& p : onlineNavigatorParamInfo()) {
    OnlineNavigatorConfig copy = defaults;
    EXPECT_NO_THROW(setOnlineNavigatorParam(copy, p.name, p.default_value)) << p.name;
  }
  // Bad configs are refused at construction, naming the field.
  OnlineNavigatorConfig bad;
  bad.commit_min_m = 5.0;
  try {
    OnlineNavigator nav(channel(), PlannerConfig(), bad);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("commit_min_m"), std::string::npos);
  }
  bad = OnlineNavigatorConfig();
  bad.escape_commit_max_m = 0.2;  // shorter than commit_min_m: an escape could never commit
  try {
    OnlineNavigator nav(channel(), PlannerConfig(), bad);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("escape_commit_max_m"), std::string::npos) << e.what();
  }
  bad = OnlineNavigatorConfig();
  bad.planner = "no_such_planner";
  EXPECT_THROW(OnlineNavigator(channel(), PlannerConfig(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace aquanav
