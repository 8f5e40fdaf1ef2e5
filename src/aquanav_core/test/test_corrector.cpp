// Tests of the iterative BiT-RRT correction (paper III-C) and the `aquanav` / `trajopt` planners.
#include <gtest/gtest.h>

#include <memory>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/corrector.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {
namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& p, double roll = 0, double pitch = 0,
                       double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotationFromRpy(roll, pitch, yaw);
  T.translation() = p;
  return T;
}

TEST(BodyPointDistance, BoxGeometry) {
  const Eigen::Vector3d size(0.65, 0.45, 0.13);
  EXPECT_DOUBLE_EQ(bodyPointDistance(pose({0, 0, 0}), size, {0.1, 0.1, 0}), 0.0);
  EXPECT_NEAR(bodyPointDistance(pose({0, 0, 0}), size, {1.325, 0, 0}), 1.0, 1e-12);
  // Rolled 90 deg: the body's y axis points up, so a point 1 m above the centre is 0.775 m away.
  EXPECT_NEAR(bodyPointDistance(pose({0, 0, 0}, M_PI / 2), size, {0, 0, 1}), 0.775, 1e-9);
}

TEST(WorstWaypoint, HighestInteriorCostElseNearestToFallback) {
  std::vector<Eigen::Isometry3d> wps;
  for (int k = 0; k < 5; ++k) wps.push_back(pose({1.0 * k, 0, 0}));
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
  f.request.start_map = pose(f.scene->start.position_map);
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
  EXPECT_TRUE(corrector.isValid(pose(free_point)));
  ASSERT_TRUE(corrector.addVirtualObstacle(free_point, f.request));
  EXPECT_FALSE(corrector.isValid(pose(free_point)));
  EXPECT_NEAR(corrector.virtualObstacles().back().radius_m, f.config.d_min, 1e-12);
  // A sphere on top of the start is shrunk until the start body is outside it.
  corrector.addVirtualObstacle(f.request.start_map.translation() + Eigen::Vector3d(0.5, 0, 0),
                               f.request);
  EXPECT_LT(corrector.virtualObstacles().back().radius_m, 0.5 - 0.325);
  EXPECT_TRUE(corrector.isValid(f.request.start_map));
  // Above the surface and out of bounds are invalid.
  EXPECT_FALSE(corrector.isValid(pose({-4, -2, -0.02})));
  EXPECT_FALSE(corrector.isValid(pose({-4, -2, -20})));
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
  f.request.initial_guess_map = {f.request.start_map, pose({0.0, 2.75, -3.5}),
                                 pose({4.0, 2.75, -3.5}),
                                 pose(f.request.goal_position_map)};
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

}  // namespace
}  // namespace aquanav
