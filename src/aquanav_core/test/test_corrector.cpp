// Tests of the iterative BiT-RRT correction (paper III-C) and the `aquanav` / `trajopt` planners.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <tuple>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/corrector.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/scene/scene.h"

#include "test_builders.h"

namespace aquanav {
namespace {

using test::at;
using test::atRpy;
using test::box;

TEST(BodyPointDistance, BoxGeometry) {
  const Eigen::Vector3d size(0.65, 0.45, 0.13);
  EXPECT_DOUBLE_EQ(bodyPointDistance(at({0, 0, 0}), size, {0.1, 0.1, 0}), 0.0);
  EXPECT_NEAR(bodyPointDistance(at({0, 0, 0}), size, {1.325, 0, 0}), 1.0, 1e-12);
  // Rolled 90 deg: the body's y axis points up, so a point 1 m above the centre is 0.775 m away.
  EXPECT_NEAR(bodyPointDistance(atRpy({0, 0, 0}, M_PI / 2), size, {0, 0, 1}), 0.775, 1e-9);
}

TEST(WorstWaypoint, HighestInteriorCostElseNearestToFallback) {
  std::vector<Eigen::Isometry3d> wps;
  for (int k = 0; k < 5; ++k) wps.push_back(at({1.0 * k, 0, 0}));
  EXPECT_EQ(worstWaypoint(wps, {9, 0.1, 0.5, 0.2, 9}, {0, 0, 0}), 2);  // ends never chosen
  EXPECT_EQ(worstWaypoint(wps, {0, 0, 0, 0, 0}, {3.2, 0, 0}), 3);
  EXPECT_EQ(worstWaypoint({wps[0], wps[1]}, {1, 1}, {0, 0, 0}), -1);
}

struct Fixture {
  std::shared_ptr<Scene> scene;
  PlanningContext context;
  PlannerConfig config;
  PlanRequest request;
};

Fixture makeFixture(Scene scene) {
  Fixture f;
  f.scene = std::make_shared<Scene>(std::move(scene));
  f.context.scene = f.scene;
  f.context.world = std::make_shared<CollisionWorld>(*f.scene);
  f.context.validator = std::make_shared<PathValidator>(*f.scene);
  for (const auto& [name, value] : f.scene->planner_params) setPlannerParam(f.config, name, value);
  f.request.start_map = at(f.scene->start.position_map);
  f.request.start_map.linear() = f.scene->start.orientation_map->toRotationMatrix();
  f.request.goal_position_map = f.scene->goal.position_map;
  f.request.goal_orientation_map = f.scene->goal.orientation_map;
  f.request.time_limit_s = 2.0;
  return f;
}

Scene windowScene() { return loadScene(std::string(AQUANAV_SCENES_DIR) + "/window.yaml"); }

TEST(Corrector, VirtualObstaclesBlockBitRrtAndSpareStartAndGoal) {
  Fixture f = makeFixture(windowScene());
  Corrector corrector(f.context, f.config);
  const Eigen::Vector3d free_point(-2.0, -2.0, -5.0);
  EXPECT_TRUE(corrector.isValid(at(free_point)));
  ASSERT_TRUE(corrector.addVirtualObstacle(free_point, f.request));
  EXPECT_FALSE(corrector.isValid(at(free_point)));
  EXPECT_NEAR(corrector.virtualObstacles().back().radius_m, f.config.d_min, 1e-12);
  // A sphere on top of the start is shrunk until the start body is outside it.
  corrector.addVirtualObstacle(f.request.start_map.translation() + Eigen::Vector3d(0.5, 0, 0),
                               f.request);
  EXPECT_LT(corrector.virtualObstacles().back().radius_m, 0.5 - 0.325);
  EXPECT_TRUE(corrector.isValid(f.request.start_map));
  // Above the surface and out of bounds are invalid.
  EXPECT_FALSE(corrector.isValid(at({-4, -2, -0.02})));
  EXPECT_FALSE(corrector.isValid(at({-4, -2, -20})));
}

// The correction's BiT-RRT checks motions every correction_check_step_ratio x its clearance:
// between checks the body must still keep (1 - ratio / 2) of that clearance from the real
// obstacles (dense PathValidator re-check) and stay out of the virtual obstacle.
TEST(Corrector, CoarseCorrectionChecksKeepTheirShareOfTheClearance) {
  Fixture f = makeFixture(windowScene());
  for (const double ratio : {0.5, 1.0}) {
    f.config.correction_check_step_ratio = ratio;
    Corrector corrector(f.context, f.config);
    const Eigen::Vector3d wall_point(2.0, -2.0, -5.0);  // on the straight line, in the wall
    ASSERT_TRUE(corrector.addVirtualObstacle(wall_point, f.request));
    const CorrectionStep step = corrector.replan(f.request, 1.0, 7);
    ASSERT_TRUE(step.ok) << step.reason;
    const double clearance_m = f.config.correction_clearance_ratio * f.config.d_min;
    const ValidationResult v = f.context.validator->validate(step.path_map, 0.0, 0.0);
    EXPECT_GE(v.min_clearance_m, (1.0 - 0.5 * ratio) * clearance_m - 0.01) << "ratio " << ratio;
    const VirtualObstacle& sphere = corrector.virtualObstacles().front();
    for (size_t i = 0; i + 1 < step.path_map.size(); ++i) {
      for (int k = 0; k <= 100; ++k) {
        const Eigen::Isometry3d T = interpolatePose(step.path_map[i], step.path_map[i + 1], k / 100.0);
        // Between checks the body may move up to half a check step into the sphere.
        EXPECT_GE(bodyPointDistance(T, f.scene->vehicle_size_m, sphere.center_map),
                  sphere.radius_m - 0.5 * ratio * clearance_m - 1e-6);
      }
    }
  }
}

/// openScene's water (x in [-2, 12], y in [-5, 5], z in [-6, 0] [m], d_min 0.3 m) cut by a wall
/// at x = 5 spanning the whole bounds (0.2 m thick, 20 m wide, 10 m high) except a square hole
/// of hole_m x hole_m centred at (5, hole_y_m, -3).
Scene wallWithHole(double hole_y_m, double hole_m = 1.6);
Scene openScene();

/// The straight line from (0, 0, -3) to (10, 0, -3) as a failed optimum: 11 level waypoints
/// 1 m apart, collision cost on the three around the wall (x = 4, 5, 6), the worst at x = 5.
std::vector<Eigen::Isometry3d> straightThroughWall() {
  std::vector<Eigen::Isometry3d> path;
  for (int k = 0; k <= 10; ++k) path.push_back(at({1.0 * k, 0, -3}));
  return path;
}
const std::vector<double> kWallCost = {0, 0, 0, 0, 0.2, 0.6, 0.2, 0, 0, 0, 0};

TEST(Corrector, CollisionWindowSpansTheBlockedStretchAroundTheWorstWaypoint) {
  Fixture f = makeFixture(openScene());
  Corrector corrector(f.context, f.config);
  const std::vector<Eigen::Isometry3d> path = straightThroughWall();
  std::vector<double> cost = kWallCost;
  cost[8] = 0.1;  // a second, separate stretch stays outside the window
  CorrectionWindow w = corrector.collisionWindow(path, cost, 5);
  EXPECT_TRUE(w.valid());
  EXPECT_EQ(w.first, 3);
  EXPECT_EQ(w.last, 7);
  // Spanning every blocked stretch: from before the first (x = 4) to after the last (x = 8).
  w = corrector.collisionWindow(path, cost, 5, /*all_stretches=*/true);
  EXPECT_EQ(w.first, 3);
  EXPECT_EQ(w.last, 9);
  w = corrector.collisionWindow(path, cost, 8, /*all_stretches=*/true);
  EXPECT_EQ(w.first, 3);
  EXPECT_EQ(w.last, 9);
  // Cost from the first interior waypoint on: the window starts at the start itself.
  cost = {0, 0.3, 0.3, 0.6, 0, 0, 0, 0, 0, 0, 0};
  w = corrector.collisionWindow(path, cost, 3);
  EXPECT_EQ(w.first, 0);
  EXPECT_EQ(w.last, 4);
  // A waypoint inside a virtual obstacle is not an end: the window grows past it.
  ASSERT_TRUE(corrector.addVirtualObstacle(path[7].translation(), f.request));
  w = corrector.collisionWindow(path, kWallCost, 5);
  EXPECT_EQ(w.first, 3);
  EXPECT_EQ(w.last, 8);
  // The start and the goal are never the worst waypoint.
  EXPECT_FALSE(corrector.collisionWindow(path, kWallCost, 0).valid());
  EXPECT_FALSE(corrector.collisionWindow(path, kWallCost, 10).valid());
}

TEST(Corrector, LocalCorrectionCrossesTheWallThroughTheHoleAndKeepsTheRestOfThePath) {
  Fixture f = makeFixture(wallWithHole(1.2));
  f.config.correction_local_margin_m = 2.0;
  Corrector corrector(f.context, f.config);
  const std::vector<Eigen::Isometry3d> path = straightThroughWall();
  ASSERT_TRUE(corrector.addVirtualObstacle(path[5].translation(), f.request));
  const CorrectionWindow w = corrector.collisionWindow(path, kWallCost, 5);
  ASSERT_TRUE(w.valid());
  const CorrectionStep step = corrector.replanLocal(path, w, 1.0, 3);
  ASSERT_TRUE(step.ok) << step.reason;
  EXPECT_TRUE(step.local);
  ASSERT_GE(step.path_map.size(), 3u);
  // Outside the window the optimiser's waypoints are kept as they were.
  const size_t n = step.path_map.size();
  for (int k = 0; k <= w.first; ++k) EXPECT_TRUE(step.path_map[k].isApprox(path[k])) << k;
  for (int k = w.last; k < static_cast<int>(path.size()); ++k) {
    EXPECT_TRUE(step.path_map[n - path.size() + k].isApprox(path[k])) << k;
  }
  // In between: inside the local box (window +- 2 m), through the hole, clear of the real
  // obstacles by the share of the correction clearance the check step keeps.
  const Eigen::AlignedBox3d box(Eigen::Vector3d(3 - 2.0, -2.0, -5.0), Eigen::Vector3d(7 + 2.0, 2.0, -1.0));
  for (size_t i = w.first; i + path.size() - w.last < n; ++i) {
    EXPECT_TRUE(box.contains(step.path_map[i].translation())) << i;
  }
  const double clearance_m = f.config.correction_clearance_ratio * f.config.d_min;
  const ValidationResult v = f.context.validator->validate(step.path_map, 0.0, 0.0);
  EXPECT_GE(v.min_clearance_m, (1.0 - 0.5 * f.config.correction_check_step_ratio) * clearance_m - 0.01);
  EXPECT_LT(v.min_clearance_m, 10.0);  // the wall is in reach: a real clearance
}

TEST(Corrector, ShortcutBypassesTheDetourButNotTheWall) {
  // Hole at y = 2: the local correction leaves the straight line at x = 3 and rejoins it at
  // x = 7, keeping the failed optimum's waypoints either side, so the splice detours.
  Fixture f = makeFixture(wallWithHole(2.0));
  f.config.correction_local_margin_m = 2.5;
  Corrector corrector(f.context, f.config);
  const std::vector<Eigen::Isometry3d> path = straightThroughWall();
  ASSERT_TRUE(corrector.addVirtualObstacle(path[5].translation(), f.request));
  const CorrectionWindow w = corrector.collisionWindow(path, kWallCost, 5);
  const CorrectionStep step = corrector.replanLocal(path, w, 1.0, 3);
  ASSERT_TRUE(step.ok) << step.reason;
  const std::vector<Eigen::Isometry3d> cut = corrector.shortcut(step.path_map);
  // Same ends, a subsequence, shorter: the start and the goal see the hole directly.
  ASSERT_GE(cut.size(), 3u);  // the wall is not cut through: the hole is a vertex
  EXPECT_LT(cut.size(), step.path_map.size());
  EXPECT_TRUE(cut.front().isApprox(step.path_map.front()));
  EXPECT_TRUE(cut.back().isApprox(step.path_map.back()));
  size_t i = 0;
  for (const auto& T : cut) {
    while (i < step.path_map.size() && !step.path_map[i].isApprox(T)) ++i;
    EXPECT_LT(i, step.path_map.size()) << "a shortcut vertex is not a vertex of the splice";
  }
  EXPECT_LT(pathLength(cut), pathLength(step.path_map) - 0.5) << pathLength(step.path_map);
  EXPECT_LT(pathLength(cut), 11.5);  // (0,0) -> hole centre -> (10,0) is 10.8 m
  // Every new edge keeps the share of the correction clearance its checks guarantee, and no
  // waypoint is left on the blocked straight stretch.
  const double clearance_m = f.config.correction_clearance_ratio * f.config.d_min;
  const ValidationResult v = f.context.validator->validate(cut, 0.0, 0.0);
  EXPECT_GE(v.min_clearance_m, (1.0 - 0.5 * f.config.correction_check_step_ratio) * clearance_m - 0.01);
  bool crosses_in_hole = false;
  for (size_t k = 0; k + 1 < cut.size(); ++k) {
    const Eigen::Vector3d a = cut[k].translation(), b = cut[k + 1].translation();
    if ((a.x() - 5.0) * (b.x() - 5.0) > 0.0) continue;
    const Eigen::Vector3d c = a + (5.0 - a.x()) / (b.x() - a.x()) * (b - a);
    crosses_in_hole = std::abs(c.y() - 2.0) < 0.8 && std::abs(c.z() + 3.0) < 0.8;
  }
  EXPECT_TRUE(crosses_in_hole);
  // Nothing to cut: a two-point path and a path whose bypass is blocked stay as they are.
  const std::vector<Eigen::Isometry3d> two = {path.front(), path.back()};
  EXPECT_EQ(corrector.shortcut(two).size(), 2u);
  const std::vector<Eigen::Isometry3d> blocked = {path[3], path[5], path[7]};
  EXPECT_EQ(corrector.shortcut(blocked).size(), 3u);
}

TEST(Corrector, BlockedLocalWindowFailsAndTheCorrectionFallsBackToTheFullQuery) {
  // The hole at y = 3.5 is outside the local box (window +- 1 m: y in [-1, 1]).
  Fixture f = makeFixture(wallWithHole(3.5));
  f.config.correction_local_margin_m = 1.0;
  f.config.correction_local_time_s = 0.05;
  {
    Corrector corrector(f.context, f.config);
    const std::vector<Eigen::Isometry3d> path = straightThroughWall();
    ASSERT_TRUE(corrector.addVirtualObstacle(path[5].translation(), f.request));
    const CorrectionWindow w = corrector.collisionWindow(path, kWallCost, 5);
    ASSERT_TRUE(w.valid());
    const CorrectionStep step = corrector.replanLocal(path, w, 0.05, 3);
    EXPECT_FALSE(step.ok);
    EXPECT_EQ(step.reason.rfind("local: ", 0), 0u) << step.reason;
    EXPECT_TRUE(step.path_map.empty());
    // The full query finds the hole.
    const CorrectionStep full = corrector.replan(f.request, 2.0, 3);
    EXPECT_TRUE(full.ok) << full.reason;
    EXPECT_FALSE(full.local);
  }
  // The planner: the straight line is stuck at the wall, the local correction cannot pass it,
  // the same correction's start-to-goal query does, and the optimum through the hole is valid.
  f.request.seed = 1;
  const PlanResult r = makePlanner("aquanav", f.context, f.config)->plan(f.request);
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_GE(r.corrections, 1);
  const ValidationResult v = f.context.validator->validate(r.waypoints_map, f.config.d_min, 0.01);
  EXPECT_TRUE(v.valid) << v.reason;
  double max_y = -1e9;
  for (const auto& T : r.waypoints_map) max_y = std::max(max_y, T.translation().y());
  EXPECT_GT(max_y, 2.0);  // through the hole at y = 3.5
}

TEST(Corrector, CorrectionPathTakesTheSteadyAttitudeWhereItIsFree) {
  // Open water with a virtual obstacle on the straight line: BiT-RRT's states (uniform SO(3)
  // samples) get the slerp between the start and the goal attitude (both level, heading +x),
  // where the motions to their neighbours stay valid.
  Fixture f = makeFixture(openScene());
  Corrector corrector(f.context, f.config);
  ASSERT_TRUE(corrector.addVirtualObstacle({5, 0, -3}, f.request));
  int interior = 0, steady = 0;
  for (unsigned long seed : {1ul, 2ul, 3ul, 4ul, 5ul}) {
    const CorrectionStep step = corrector.replan(f.request, 1.0, seed);
    ASSERT_TRUE(step.ok) << step.reason;
    for (size_t i = 1; i + 1 < step.path_map.size(); ++i) {
      ++interior;
      const Eigen::Quaterniond q(step.path_map[i].linear());
      if (q.angularDistance(Eigen::Quaterniond::Identity()) < 1e-6) ++steady;
    }
  }
  // A state next to the virtual obstacle may keep its own attitude (the steady one would swing
  // the body into the sphere); uniform SO(3) samples are never level by themselves.
  ASSERT_GT(interior, 0);
  EXPECT_GE(4 * steady, 3 * interior) << steady << " of " << interior << " interior states steady";
}

TEST(Corrector, LocalCorrectionParametersAreValidated) {
  PlannerConfig c;
  EXPECT_NO_THROW(setPlannerParam(c, "correction_local_time_s", "0"));
  EXPECT_NO_THROW(setPlannerParam(c, "correction_local_margin_m", "2.5"));
  EXPECT_DOUBLE_EQ(c.correction_local_margin_m, 2.5);
  EXPECT_NO_THROW(setPlannerParam(c, "correction_range_m", "2"));
  EXPECT_DOUBLE_EQ(c.correction_range_m, 2.0);
  EXPECT_NO_THROW(setPlannerParam(c, "correction_grown_box", "false"));
  EXPECT_FALSE(c.correction_grown_box);
  test::expectParamsRejected(c, {{"correction_local_time_s", "-0.1"},
                                 {"correction_local_margin_m", "0"},
                                 {"correction_range_m", "0"},
                                 {"correction_range_m", "-1"},
                                 {"correction_grown_box", "maybe"},
                                 {"max_corrections", "99999999999"}});
}

TEST(OptimizerPlanners, WindowTrajoptFailsAquanavSucceeds) {
  Fixture f = makeFixture(windowScene());
  const auto trajopt = makePlanner("trajopt", f.context, f.config);
  const PlanResult r_t = trajopt->plan(f.request);
  EXPECT_FALSE(r_t.success);
  EXPECT_EQ(r_t.corrections, 0);
  EXPECT_FALSE(r_t.reason.empty());
  EXPECT_LT(r_t.min_clearance_m, f.config.d_min - 0.01);

  const auto aquanav = makePlanner("aquanav", f.context, f.config);
  f.request.seed = 3;
  const PlanResult r = aquanav->plan(f.request);
  EXPECT_TRUE(r.success) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_GE(r.corrections, 1);
  EXPECT_EQ(r.virtual_obstacles_map.size(), static_cast<size_t>(r.corrections));
  EXPECT_GE(r.min_clearance_m, f.config.d_min - 0.01);
  EXPECT_GT(r.iterations, 0);
  EXPECT_NEAR(r.path_length_m, pathLength(r.waypoints_map), 1e-9);
  // Independent re-check of the returned path.
  const ValidationResult v = f.context.validator->validate(r.waypoints_map, f.config.d_min, 0.01);
  EXPECT_TRUE(v.valid) << v.reason;
  EXPECT_TRUE(r.waypoints_map.front().isApprox(f.request.start_map));
  EXPECT_LT((r.waypoints_map.back().translation() - f.request.goal_position_map).norm(), 1e-9);
}

TEST(OptimizerPlanners, BulgedInitialisationPassesTheStaggeredPipesOnOneSide) {
  // pool_d: pipes at x = -6, 0, 6, 0.4 m to alternate sides of the line. From the straight line
  // the optimiser weaves (each pipe passed on its near side); started from the bulge that the
  // merit prefers, it passes all three on one side, which is shorter.
  Fixture f = makeFixture(loadScene(std::string(AQUANAV_SCENES_DIR) + "/pool_d.yaml"));
  const PlanResult bulged = makePlanner("aquanav", f.context, f.config)->plan(f.request);
  PlannerConfig line_only = f.config;
  line_only.init_bulge_directions = 0;
  const PlanResult weave = makePlanner("aquanav", f.context, line_only)->plan(f.request);
  ASSERT_TRUE(bulged.success) << bulged.reason;
  ASSERT_TRUE(weave.success) << weave.reason;
  EXPECT_GE(bulged.min_clearance_m, f.config.d_min - 0.01);
  EXPECT_LT(bulged.path_length_m, weave.path_length_m - 0.05);
  // Side of each pipe, from the waypoint nearest to its x.
  auto sideAt = [](const PlanResult& r, double x, double pipe_y) {
    const Eigen::Isometry3d* nearest = &r.waypoints_map.front();
    for (const auto& T : r.waypoints_map) {
      if (std::abs(T.translation().x() - x) < std::abs(nearest->translation().x() - x)) nearest = &T;
    }
    return nearest->translation().y() > pipe_y ? 1 : -1;
  };
  EXPECT_EQ(sideAt(weave, -6, 0.4), -1);
  EXPECT_EQ(sideAt(weave, 0, -0.4), 1);
  EXPECT_EQ(sideAt(weave, 6, 0.4), -1);
  const int side = sideAt(bulged, 0, -0.4);
  EXPECT_EQ(sideAt(bulged, -6, 0.4), side);
  EXPECT_EQ(sideAt(bulged, 6, 0.4), side);
  // trajopt, the ablation, keeps the straight line as its only initialisation.
  const PlanResult trajopt = makePlanner("trajopt", f.context, f.config)->plan(f.request);
  ASSERT_TRUE(trajopt.success) << trajopt.reason;
  EXPECT_NEAR(trajopt.path_length_m, weave.path_length_m, 1e-6);
}

TEST(OptimizerPlanners, BulgeParametersAreValidated) {
  PlannerConfig c;
  EXPECT_NO_THROW(setPlannerParam(c, "init_bulge_directions", "8"));
  EXPECT_EQ(c.init_bulge_directions, 8);
  EXPECT_NO_THROW(setPlannerParam(c, "init_bulge_directions", "0"));
  EXPECT_NO_THROW(setPlannerParam(c, "init_bulge_m", "0.5"));
  EXPECT_DOUBLE_EQ(c.init_bulge_m, 0.5);
  test::expectParamsRejected(c, {{"init_bulge_directions", "3"},
                                 {"init_bulge_directions", "-4"},
                                 {"init_bulge_m", "0"},
                                 {"init_bulge_m", "-1"}});
}

TEST(OptimizerPlanners, InitialGuessIsUsed) {
  // The window scene from a guess through the window: trajopt (no corrections) succeeds.
  Fixture f = makeFixture(windowScene());
  f.request.initial_guess_map = {f.request.start_map, at({0.0, 2.75, -3.5}),
                                 at({4.0, 2.75, -3.5}),
                                 at(f.request.goal_position_map)};
  const PlanResult r = makePlanner("trajopt", f.context, f.config)->plan(f.request);
  EXPECT_TRUE(r.success) << r.reason;
  EXPECT_EQ(r.corrections, 0);
}

TEST(OptimizerPlanners, InfeasibleWindowFailsCleanlyWithinTimeLimit) {
  // Window only 1.5 m high: the body needs 0.13 + 2 * d_min = 2.13 m. BiT-RRT at the reduced
  // correction clearance still gets through, so every correction is tried until the budget ends.
  Scene s = windowScene();
  for (auto& o : s.obstacles) {
    if (o.name == "wall_below_window") {
      o.box_size_m.z() = 4.5;
      o.T_map_obstacle.translation().z() = -7.5 + 2.25;
    }
  }
  Fixture f = makeFixture(s);
  f.request.time_limit_s = 1.0;
  const PlanResult r = makePlanner("aquanav", f.context, f.config)->plan(f.request);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_LT(r.time_ms, 1000.0 + 150.0);
  EXPECT_LT(r.min_clearance_m, f.config.d_min - 0.01);
  EXPECT_FALSE(r.waypoints_map.empty());
}

/// test::openWaterScene (level start at (0, 0, -3), goal (10, 0, -3) [m] with free attitude, no
/// obstacle) with d_min 0.3 m.
Scene openScene() {
  Scene s = test::openWaterScene();
  s.planner_params = {{"d_min", "0.3"}};
  return s;
}

Scene wallWithHole(double hole_y_m, double hole_m) {
  Scene s = openScene();
  const double h = 0.5 * hole_m, t = 0.2;
  const double y_lo = hole_y_m - h, y_hi = hole_y_m + h, z_lo = -3 - h, z_hi = -3 + h;
  // Below, above, left of and right of the hole; 10 m wide each side, beyond the bounds.
  s.obstacles = {box("below", {t, 20, 10}, {5, 0, z_lo - 5}),
                 box("above", {t, 20, 10}, {5, 0, z_hi + 5}),
                 box("left", {t, 10, hole_m}, {5, y_lo - 5, -3}),
                 box("right", {t, 10, hole_m}, {5, y_hi + 5, -3})};
  return s;
}

/// Largest |roll| [rad] (Z-Y-X Euler roll, atan2(R21, R22): the rotation about the body's own
/// x axis, whatever its pitch) over the poses sampled along the path (linear / slerp, as the
/// validator moves) within 0.5 m of x_m.
double maxRollNear(const std::vector<Eigen::Isometry3d>& path, double x_m) {
  double max_roll = 0.0;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const Eigen::Quaterniond q0(path[k].linear()), q1(path[k + 1].linear());
    for (int i = 0; i <= 20; ++i) {
      const double s = i / 20.0;
      const Eigen::Vector3d x = (1 - s) * path[k].translation() + s * path[k + 1].translation();
      if (std::abs(x.x() - x_m) > 0.5) continue;
      const Eigen::Matrix3d R = q0.slerp(s, q1).toRotationMatrix();
      max_roll = std::max(max_roll, std::abs(std::atan2(R(2, 1), R(2, 2))));
    }
  }
  return max_roll;
}

/// (lateral position of the slot [m], goal attitude fixed level instead of free)
class RollSlot : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(RollSlot, AquanavRollsThroughSlotFromLevelStart) {
  // A vertical slot 0.9 m wide (centred at y = GetParam()) in a wall at x = 5 that spans the
  // whole water column and the bounds: upright the body needs 0.45 + 2 * 0.3 = 1.05 m, rolled
  // 90 deg only 0.13 + 0.6 = 0.73 m. Start level, goal attitude free or level.
  const double gap = 0.9, y_slot = std::get<0>(GetParam());
  Scene s = openScene();
  s.obstacles = {box("left", {0.2, 10, 8}, {5, y_slot - gap / 2 - 5, -3}),
                 box("right", {0.2, 10, 8}, {5, y_slot + gap / 2 + 5, -3})};
  if (std::get<1>(GetParam())) s.goal.orientation_map = Eigen::Quaterniond::Identity();
  Fixture f = makeFixture(s);
  f.request.time_limit_s = 1.0;
  // The upright body does not fit: trajopt (no correction) fails.
  const PlanResult r_t = makePlanner("trajopt", f.context, f.config)->plan(f.request);
  EXPECT_FALSE(r_t.success);
  const PlanResult r = makePlanner("aquanav", f.context, f.config)->plan(f.request);
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_LT(r.time_ms, 1000.0 + 150.0);
  const ValidationResult v = f.context.validator->validate(r.waypoints_map, f.config.d_min, 0.01);
  EXPECT_TRUE(v.valid) << v.reason;
  EXPECT_GE(v.min_clearance_m, f.config.d_min - 0.01);
  EXPECT_GT(maxRollNear(r.waypoints_map, 5.0), M_PI / 3);
}

INSTANTIATE_TEST_SUITE_P(SlotOnAndOffTheStraightLine, RollSlot,
                         ::testing::Combine(::testing::Values(0.0, 2.0),
                                            ::testing::Values(false, true)));

TEST(OptimizerPlanners, SlotNarrowerThanRolledBodyFailsCleanlyWithinTimeLimit) {
  // 0.6 m slot: even rolled the body needs 0.13 + 2 * 0.3 = 0.73 m.
  const double gap = 0.6;
  Scene s = openScene();
  s.obstacles = {box("left", {0.2, 10, 8}, {5, -gap / 2 - 5, -3}),
                 box("right", {0.2, 10, 8}, {5, gap / 2 + 5, -3})};
  Fixture f = makeFixture(s);
  f.request.time_limit_s = 0.5;
  const PlanResult r = makePlanner("aquanav", f.context, f.config)->plan(f.request);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_LT(r.time_ms, 500.0 + 150.0);
  EXPECT_LT(r.min_clearance_m, f.config.d_min - 0.01);
  EXPECT_GT(r.min_clearance_m, -1.0);  // an honest clearance, not a placeholder
}

TEST(OptimizerPlanners, EnclosedGoalFailsCleanlyWithinTimeLimit) {
  // The goal sits free inside a closed box (walls 0.2 m thick, 3 m inside): no path exists.
  Scene s = openScene();
  const Eigen::Vector3d g = s.goal.position_map;
  const double h = 1.5, t = 0.2;
  s.obstacles = {box("enc_xm", {t, 2 * h + 2 * t, 2 * h + 2 * t}, g + Eigen::Vector3d(-h - t / 2, 0, 0)),
                 box("enc_xp", {t, 2 * h + 2 * t, 2 * h + 2 * t}, g + Eigen::Vector3d(h + t / 2, 0, 0)),
                 box("enc_ym", {2 * h, t, 2 * h + 2 * t}, g + Eigen::Vector3d(0, -h - t / 2, 0)),
                 box("enc_yp", {2 * h, t, 2 * h + 2 * t}, g + Eigen::Vector3d(0, h + t / 2, 0)),
                 box("enc_zm", {2 * h, 2 * h, t}, g + Eigen::Vector3d(0, 0, -h - t / 2)),
                 box("enc_zp", {2 * h, 2 * h, t}, g + Eigen::Vector3d(0, 0, h + t / 2))};
  s.bounds.max().z() = 0.0;
  s.bounds.min().z() = -6.0;
  Fixture f = makeFixture(s);
  ASSERT_EQ(checkQuery(*f.scene, *f.context.world), "") << "start and goal themselves are free";
  for (const std::string name : {"aquanav", "trajopt"}) {
    f.request.time_limit_s = 1.0;
    const PlanResult r = makePlanner(name, f.context, f.config)->plan(f.request);
    EXPECT_FALSE(r.success) << name;
    EXPECT_FALSE(r.reason.empty()) << name;
    EXPECT_LT(r.time_ms, 1000.0 + 150.0) << name;
    EXPECT_LT(r.min_clearance_m, f.config.d_min - 0.01) << name;
  }
}

}  // namespace
}  // namespace aquanav

namespace aquanav {
namespace {

/// A 90 m route (x 0 -> 90 at z = -4) in a 100 x 12 x 8 m volume: pillars every 10 m, 0.3 m
/// off the line on alternating sides, and a 1 m ball on the line at x = 15, where the route's
/// first via point (a sixth of the way, 15 m segments) would be.
Fixture longRouteFixture() {
  Scene s = test::sceneWithQuery("long", {-5, -6, -8}, {95, 6, 0}, {0, 0, -4}, {90, 0, -4});
  s.floor_z = -8.0;
  for (int k = 1; k < 9; ++k) {
    s.obstacles.push_back(test::cylinder("pillar_" + std::to_string(k), 0.2, 8.4,
                                         Eigen::Vector3d(10.0 * k, k % 2 ? 0.3 : -0.3, -4.0)));
  }
  s.obstacles.push_back(test::sphere("ball", 1.0, {15.0, 0.0, -4.0}));
  Fixture f = makeFixture(std::move(s));
  f.request.time_limit_s = 10.0;
  return f;
}

TEST(PlanRoute, LongRouteInSegmentsIsOneValidatedPathFromStartToGoal) {
  Fixture f = longRouteFixture();
  const PlanResult r = planRoute(f.context, f.config, f.request);
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_TRUE(r.waypoints_map.front().isApprox(f.request.start_map));
  EXPECT_LT((r.waypoints_map.back().translation() - f.request.goal_position_map).norm(), 1e-9);
  // Certified as a whole by the independent validator, like any other plan.
  const ValidationResult val = f.context.validator->validate(r.waypoints_map, f.config.d_min, 0.01);
  EXPECT_TRUE(val.valid) << val.reason;
  EXPECT_NEAR(r.min_clearance_m, val.min_clearance_m, 1e-9);
  EXPECT_LT(r.path_length_m, 95.0);
  // Joined segments: no repeated pose at the joins.
  for (size_t i = 1; i < r.waypoints_map.size(); ++i) {
    EXPECT_GT((r.waypoints_map[i].translation() - r.waypoints_map[i - 1].translation()).norm(),
              1e-6);
  }
}

TEST(PlanRoute, ReoptimisedJoinsAreNeverLonger) {
  Fixture f = longRouteFixture();
  PlannerConfig plain = f.config;
  plain.route_join_detour_m = 0.0;  // joins left as the segments end
  const PlanResult joined = planRoute(f.context, plain, f.request);
  const PlanResult smoothed = planRoute(f.context, f.config, f.request);
  ASSERT_TRUE(joined.success) << joined.reason;
  ASSERT_TRUE(smoothed.success) << smoothed.reason;
  EXPECT_LE(smoothed.path_length_m, joined.path_length_m + 1e-9);
  EXPECT_TRUE(f.context.validator->validate(smoothed.waypoints_map, f.config.d_min, 0.01).valid);
  EXPECT_LT((smoothed.waypoints_map.back().translation() - f.request.goal_position_map).norm(),
            1e-9);
}

TEST(PlanRoute, ShortRouteIsPlannedInOnePieceALongGuessInSegments) {
  Fixture f = longRouteFixture();
  PlannerConfig one_piece = f.config;
  one_piece.route_split_above_m = 1e9;
  const PlanResult whole = planRoute(f.context, one_piece, f.request);
  const PlanResult direct = planWithCorrections(f.context, f.config, f.request);
  ASSERT_EQ(whole.waypoints_map.size(), direct.waypoints_map.size());
  for (size_t i = 0; i < whole.waypoints_map.size(); ++i) {
    EXPECT_TRUE(whole.waypoints_map[i].isApprox(direct.waypoints_map[i], 1e-12)) << i;
  }
  // With the default segmentation the same query is split: a different path.
  const PlanResult split = planRoute(f.context, f.config, f.request);
  ASSERT_TRUE(split.success) << split.reason;
  EXPECT_NE(split.waypoints_map.size(), whole.waypoints_map.size());
  // Replanning from the split plan (the guess): split along the guess, and valid.
  PlanRequest warm = f.request;
  warm.initial_guess_map = split.waypoints_map;
  const PlanResult warm_route = planRoute(f.context, f.config, warm);
  ASSERT_TRUE(warm_route.success) << warm_route.reason;
  EXPECT_TRUE(f.context.validator->validate(warm_route.waypoints_map, f.config.d_min, 0.01).valid);
  EXPECT_LT(warm_route.path_length_m, split.path_length_m + 0.5);
  // A guess no longer than route_split_above_m is planned in one piece.
  PlanRequest short_warm = f.request;
  short_warm.goal_position_map = Eigen::Vector3d(30.0, 0.0, -4.0);
  short_warm.initial_guess_map = {f.request.start_map, test::at({30.0, 0.0, -4.0})};
  const PlanResult short_route = planRoute(f.context, f.config, short_warm);
  const PlanResult short_direct = planWithCorrections(f.context, f.config, short_warm);
  ASSERT_EQ(short_route.waypoints_map.size(), short_direct.waypoints_map.size());
  for (size_t i = 0; i < short_route.waypoints_map.size(); ++i) {
    EXPECT_TRUE(short_route.waypoints_map[i].isApprox(short_direct.waypoints_map[i], 1e-12)) << i;
  }
}

/// A 30 m route (x 0 -> 30 at z = -4) along a double row of thin pillars (r 0.15 m) every 2 m
/// at y = +-row_y_m on alternating sides, plus one pillar 0.1 m off the line at x = 10 so that
/// the optimiser has work.
Fixture pillarRowFixture(double row_y_m) {
  Scene s = test::sceneWithQuery("rows", {-5, -6, -8}, {35, 6, 0}, {0, 0, -4}, {30, 0, -4});
  s.floor_z = -8.0;
  for (int k = 1; k < 15; ++k) {
    s.obstacles.push_back(test::cylinder("row_" + std::to_string(k), 0.15, 8.4,
                                         Eigen::Vector3d(2.0 * k + 1.0, k % 2 ? row_y_m : -row_y_m, -4.0)));
  }
  s.obstacles.push_back(test::cylinder("on_line", 0.15, 8.4, Eigen::Vector3d(10.0, 0.1, -4.0)));
  Fixture f = makeFixture(std::move(s));
  f.request.time_limit_s = 10.0;
  return f;
}

bool samePath(const PlanResult& a, const PlanResult& b) {
  if (a.waypoints_map.size() != b.waypoints_map.size()) return false;
  for (size_t i = 0; i < a.waypoints_map.size(); ++i) {
    if (!a.waypoints_map[i].isApprox(b.waypoints_map[i], 1e-12)) return false;
  }
  return true;
}

TEST(PlanRoute, ShortRouteThroughDenseClutterIsPlannedInSegments) {
  // Rows 1.2 m off the line: 15 obstacles within d_min + collision_margin_m (1.1 m) of the
  // swept body on 30 m, 5 per 10 m, above route_dense_obstacles_per_10m (4); 30 m is above
  // route_dense_split_above_m (20) and below route_split_above_m (40).
  Fixture dense = pillarRowFixture(1.2);
  const PlanResult split = planRoute(dense.context, dense.config, dense.request);
  ASSERT_TRUE(split.success) << split.reason;
  EXPECT_TRUE(dense.context.validator->validate(split.waypoints_map, dense.config.d_min, 0.01).valid);
  EXPECT_LT((split.waypoints_map.back().translation() - dense.request.goal_position_map).norm(), 1e-9);
  const PlanResult whole = planWithCorrections(dense.context, dense.config, dense.request);
  EXPECT_FALSE(samePath(split, whole));
  PlannerConfig never = dense.config;
  never.route_dense_obstacles_per_10m = 0.0;  // the density rule off: one piece
  EXPECT_TRUE(samePath(planRoute(dense.context, never, dense.request), whole));
  // Rows 2.5 m off the line are beyond 1.1 m of the body: only the one pillar on the line is
  // near it, and the route is planned in one piece.
  Fixture sparse = pillarRowFixture(2.5);
  EXPECT_TRUE(samePath(planRoute(sparse.context, sparse.config, sparse.request),
                       planWithCorrections(sparse.context, sparse.config, sparse.request)));
}

}  // namespace
}  // namespace aquanav
