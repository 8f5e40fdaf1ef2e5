// "One test body, every planner" (after OMPL's planner tests): every planner of
// plannerNames() on every bundled scene in AQUANAV_SCENES_DIR, with the same assertions.
//
// Time limits: RRT-Connect, BiT-RRT and the optimisers stop at their first valid path, so they get
// a generous 10 s; RRT* and BIT* always use their whole limit, so they get 1 s (they solve every
// bundled scene well within it, see the bench table) to keep the binary under ~60 s.
//
// `trajopt` is the optimiser alone from a straight line: a local method that by design gets stuck
// where the straight line crosses an obstacle (paper Fig. 4, the motivation for the correction
// step), so it is held to the contract of a failed plan (a reason, an honest clearance) instead
// of success. Every other planner must succeed. A placeholder planner (reason "not implemented
// yet") is skipped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/planner.h"
#include "aquanav_core/scene/scene.h"

namespace aquanav {
namespace {

std::vector<std::string> bundledScenes() {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(AQUANAV_SCENES_DIR, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

double timeLimitFor(const std::string& planner) {
  return (planner == "rrtstar" || planner == "bitstar") ? 1.0 : 10.0;
}

/// Planners that may fail by design (see the file comment).
bool mayFailByDesign(const std::string& planner) { return planner == "trajopt"; }

class EveryPlanner : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(EveryPlanner, SolvesTheBundledSceneWithTheRequiredClearance) {
  const std::string planner_name = std::get<0>(GetParam());
  const std::string scene_file = std::get<1>(GetParam());
  auto scene = std::make_shared<const Scene>(loadScene(scene_file));
  for (const auto& o : scene->obstacles) {
    if (o.type == Obstacle::Type::Cloud) GTEST_SKIP() << "cloud obstacles need the mapping module";
  }
  PlannerConfig config;
  for (const auto& [name, value] : scene->planner_params) setPlannerParam(config, name, value);
  auto world = std::make_shared<const CollisionWorld>(*scene);
  ASSERT_EQ(checkQuery(*scene, *world), "") << "bundled scene has a bad query";
  PlanningContext context;
  context.scene = scene;
  context.world = world;
  context.validator = std::make_shared<const PathValidator>(*scene);

  auto planner = makePlanner(planner_name, context, config);
  ASSERT_EQ(planner->name(), planner_name);
  PlanRequest request;
  request.start_map.translation() = scene->start.position_map;
  request.start_map.linear() = scene->start.orientation_map->normalized().toRotationMatrix();
  request.goal_position_map = scene->goal.position_map;
  request.goal_orientation_map = scene->goal.orientation_map;
  request.time_limit_s = timeLimitFor(planner_name);
  request.seed = 0;

  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = planner->plan(request);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.success && r.reason == "not implemented yet") GTEST_SKIP() << planner_name << ": placeholder";

  // Every planner: time within the limit (baselines may spend up to the limit again simplifying),
  // an honest clearance and a reason exactly when failing.
  EXPECT_LE(wall_s, 2.0 * request.time_limit_s + 1.0);
  EXPECT_EQ(r.success, r.reason.empty()) << r.reason;
  if (!r.waypoints_map.empty()) {
    const ValidationResult check = context.validator->validate(r.waypoints_map, config.d_min, 0.01);
    EXPECT_EQ(check.valid, r.success) << check.reason;
    EXPECT_NEAR(r.min_clearance_m, check.min_clearance_m, 1e-6);
    EXPECT_NEAR(r.path_length_m, pathLength(r.waypoints_map), 1e-6);
  }
  if (mayFailByDesign(planner_name) && !r.success) {
    SUCCEED() << planner_name << " failed as a local method may: " << r.reason;
    return;
  }

  ASSERT_TRUE(r.success) << planner_name << " on " << scene->name << ": " << r.reason;
  EXPECT_GE(r.min_clearance_m, config.d_min - 0.01);
  ASSERT_GE(r.waypoints_map.size(), 2u);
  EXPECT_LT((r.waypoints_map.front().translation() - scene->start.position_map).norm(), 1e-4);
  EXPECT_LT(Eigen::Quaterniond(r.waypoints_map.front().linear())
                .angularDistance(*scene->start.orientation_map),
            1e-3);
  EXPECT_LT((r.waypoints_map.back().translation() - scene->goal.position_map).norm(), 1e-4);
  if (scene->goal.orientation_map) {
    EXPECT_LT(Eigen::Quaterniond(r.waypoints_map.back().linear())
                  .angularDistance(*scene->goal.orientation_map),
              1e-3);
  }
  const double straight_m = (scene->goal.position_map - scene->start.position_map).norm();
  EXPECT_GE(r.path_length_m, straight_m - 1e-6);
}

std::string paramName(const ::testing::TestParamInfo<EveryPlanner::ParamType>& info) {
  std::string scene = std::filesystem::path(std::get<1>(info.param)).stem().string();
  std::string name = std::get<0>(info.param) + "_" + scene;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(BundledScenes, EveryPlanner,
                         ::testing::Combine(::testing::ValuesIn(plannerNames()),
                                            ::testing::ValuesIn(bundledScenes())),
                         paramName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(EveryPlanner);

TEST(EveryPlannerSetup, BundledScenesExist) {
  EXPECT_FALSE(bundledScenes().empty()) << "no *.yaml in " << AQUANAV_SCENES_DIR;
}

}  // namespace
}  // namespace aquanav
