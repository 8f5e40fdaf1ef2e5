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

/// Largest |roll| [rad] (angle of the body's y axis out of the horizontal plane) over the
/// poses sampled along the path (linear / slerp, as the validator moves) within 0.5 m of x_m.
double maxRollNear(const std::vector<Eigen::Isometry3d>& path, double x_m) {
  double max_roll = 0.0;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const Eigen::Quaterniond q0(path[k].linear()), q1(path[k + 1].linear());
    for (int i = 0; i <= 20; ++i) {
      const double s = i / 20.0;
      const Eigen::Vector3d x = (1 - s) * path[k].translation() + s * path[k + 1].translation();
      if (std::abs(x.x() - x_m) > 0.5) continue;
      const Eigen::Vector3d y_body = q0.slerp(s, q1).toRotationMatrix().col(1);
      max_roll = std::max(max_roll, std::asin(std::min(1.0, std::abs(y_body.z()))));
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
