// Tests of the OMPL baselines (ompl_planners.cpp): each baseline solves a two-obstacle scene
// built in code, the independent PathValidator agrees with OMPL's motion checks, seeding makes
// first-solution planners repeatable, free goal attitude, bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/ompl_planners.h"
#include "aquanav_core/planning/planner.h"

#include "test_builders.h"

namespace aquanav {
namespace {

using test::box;

/// Two staggered walls across a 14 x 8 x 4 m volume: the path must weave left then right.
/// Each wall leaves a 3 m gap (body 0.45 m wide + 2 x d_min 0.6 m needs 1.65 m).
Scene twoWallScene() {
  Scene s = test::sceneWithQuery("two_walls", {-2, -4, -4}, {12, 4, 0}, {0, 0, -2}, {10, 0, -2});
  s.obstacles.push_back(box("wall_a", {0.4, 5.0, 5.0}, {3.5, -1.5, -2.0}));  // gap y in [1, 4]
  s.obstacles.push_back(box("wall_b", {0.4, 5.0, 5.0}, {6.5, 1.5, -2.0}));   // gap y in [-4, -1]
  return s;
}

struct Fixture {
  explicit Fixture(const Scene& s) {
    scene = std::make_shared<const Scene>(s);
    world = std::make_shared<const CollisionWorld>(*scene);
    validator = std::make_shared<const PathValidator>(*scene);
    context.scene = scene;
    context.world = world;
    context.validator = validator;
  }
  PlanRequest request(double time_limit_s, unsigned long seed) const {
    PlanRequest r;
    r.start_map.translation() = scene->start.position_map;
    r.goal_position_map = scene->goal.position_map;
    r.time_limit_s = time_limit_s;
    r.seed = seed;
    return r;
  }
  OmplQuery query(const PlannerConfig& config, double time_limit_s, unsigned long seed) const {
    OmplQuery q;
    q.start_map.translation() = scene->start.position_map;
    q.goal_position_map = scene->goal.position_map;
    q.time_limit_s = time_limit_s;
    q.seed = seed;
    q.is_valid = makeBaselineValidity(context, config);
    return q;
  }
  std::shared_ptr<const Scene> scene;
  std::shared_ptr<const CollisionWorld> world;
  std::shared_ptr<const PathValidator> validator;
  PlanningContext context;
};

TEST(OmplPlanners, EveryBaselineSolvesTwoWallsAndTheValidatorAgrees) {
  const Fixture f(twoWallScene());
  PlannerConfig config;
  for (const auto& name : omplPlannerNames()) {
    SCOPED_TRACE(name);
    // RRT* and BIT* use the whole limit; RRT-Connect and BiT-RRT stop at the first solution.
    const double limit_s = (name == "rrtstar" || name == "bitstar") ? 0.8 : 3.0;
    auto planner = makePlanner(name, f.context, config);
    ASSERT_EQ(planner->name(), name);
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = planner->plan(f.request(limit_s, 1));
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(r.success) << r.reason;
    EXPECT_TRUE(r.reason.empty());
    ASSERT_GE(r.waypoints_map.size(), 2u);
    EXPECT_LT((r.waypoints_map.front().translation() - f.scene->start.position_map).norm(), 1e-6);
    EXPECT_LT((r.waypoints_map.back().translation() - f.scene->goal.position_map).norm(), 1e-6);
    // The walls force a detour: longer than the 10 m straight line.
    EXPECT_GT(r.path_length_m, 10.5);
    EXPECT_NEAR(r.path_length_m, pathLength(r.waypoints_map), 1e-9);
    const ValidationResult check = f.validator->validate(r.waypoints_map, config.d_min, 0.01);
    EXPECT_TRUE(check.valid) << check.reason;
    EXPECT_NEAR(r.min_clearance_m, check.min_clearance_m, 1e-9);
    EXPECT_GE(r.min_clearance_m, config.d_min - 0.01);
    EXPECT_LE(check.max_body_z, f.scene->surface_z);
    EXPECT_GT(r.time_ms, 0.0);
    EXPECT_LE(r.time_ms, 1000.0 * wall_s + 1.0);  // planning time is part of the call
    EXPECT_EQ(r.corrections, 0);
  }
}

// OMPL checks motions at discrete states; the validator samples the same lerp/slerp motion
// densely. With the default check step (1.5 cm of body-point motion) the clearance between two
// checks can dip at most 0.75 cm below d_min: unsimplified and simplified paths must agree.
TEST(OmplPlanners, MotionCheckResolutionIsFineEnoughForTheValidator) {
  const Fixture f(twoWallScene());
  PlannerConfig config;
  for (bool simplify : {false, true}) {
    for (unsigned long seed = 0; seed < 4; ++seed) {
      SCOPED_TRACE("simplify " + std::to_string(simplify) + " seed " + std::to_string(seed));
      OmplQuery q = f.query(config, 3.0, seed);
      q.simplify = simplify;
      const OmplResult r = solveOmpl("rrtconnect", *f.scene, config, q);
      ASSERT_TRUE(r.solved) << r.reason;
      const ValidationResult check = f.validator->validate(r.path_map, config.d_min, 0.0);
      EXPECT_GE(check.min_clearance_m, config.d_min - 0.5 * config.ompl_check_step_m - 1e-3)
          << "worst segment " << check.worst_segment << " near " << check.worst_obstacle;
    }
  }
}

TEST(OmplPlanners, BitRrtSolvesALargeSiteAtTheFixedRange) {
  // A 100 x 60 x 6 m site with one pillar on the 30 m line: 1 % of its SE(3) extent (1.17 m) is
  // more than the 1 m range, so OMPL's default frontier threshold would make every extension
  // a refinement and T-RRT's expansion control would stop both trees (0/5 within 5 s). The
  // threshold is capped at half the range.
  Scene s = test::sceneWithQuery("large_site", {-35, -30, -6}, {65, 30, 0}, {0, 0, -3}, {30, 0, -3});
  s.obstacles.push_back(box("pillar", {0.4, 0.4, 6.4}, {10.0, 0.1, -3.0}));
  const Fixture f(s);
  PlannerConfig config;
  ASSERT_GT(0.01 * std::hypot(100.0, 60.0, 6.0), config.ompl_range_m);
  for (unsigned long seed = 0; seed < 3; ++seed) {
    const PlanResult r = makePlanner("bitrrt", f.context, config)->plan(f.request(2.0, seed));
    EXPECT_TRUE(r.success) << "seed " << seed << ": " << r.reason;
    EXPECT_LT(r.time_ms, 1000.0) << "seed " << seed;
  }
}

TEST(OmplPlanners, SameSeedSameFirstSolutionPath) {
  const Fixture f(twoWallScene());
  PlannerConfig config;
  for (const std::string name : {"rrtconnect", "bitrrt"}) {
    SCOPED_TRACE(name);
    const OmplResult a = solveOmpl(name, *f.scene, config, f.query(config, 3.0, 7));
    const OmplResult b = solveOmpl(name, *f.scene, config, f.query(config, 3.0, 7));
    const OmplResult c = solveOmpl(name, *f.scene, config, f.query(config, 3.0, 8));
    ASSERT_TRUE(a.solved && b.solved && c.solved);
    ASSERT_EQ(a.path_map.size(), b.path_map.size());
    for (size_t i = 0; i < a.path_map.size(); ++i) {
      EXPECT_TRUE(a.path_map[i].isApprox(b.path_map[i], 1e-12)) << "waypoint " << i;
    }
    bool same_as_other_seed = a.path_map.size() == c.path_map.size();
    for (size_t i = 0; same_as_other_seed && i < a.path_map.size(); ++i) {
      same_as_other_seed = a.path_map[i].isApprox(c.path_map[i], 1e-9);
    }
    EXPECT_FALSE(same_as_other_seed) << "seed 8 gave the path of seed 7";
  }
}

TEST(OmplPlanners, FreeGoalAttitudeIsLevelAlongTheTravelDirection) {
  OmplQuery q;
  q.start_map.translation() = Eigen::Vector3d(0, 0, -2);
  q.goal_position_map = Eigen::Vector3d(3, 3, -2);
  const auto q_free = chooseGoalOrientation(q);
  ASSERT_TRUE(q_free.has_value());
  Eigen::Vector3d x_goal = q_free->toRotationMatrix().col(0);
  EXPECT_NEAR(x_goal.z(), 0.0, 1e-12);
  EXPECT_NEAR(std::atan2(x_goal.y(), x_goal.x()), M_PI / 4, 1e-9);
  EXPECT_NEAR(q_free->toRotationMatrix().col(2).z(), 1.0, 1e-12);  // level: z up

  // If facing along the travel direction is invalid, another level yaw is chosen.
  q.is_valid = [](const Eigen::Isometry3d& T) {
    const Eigen::Vector3d x = T.linear().col(0);
    return std::abs(std::atan2(x.y(), x.x()) - M_PI / 4) > 0.5;
  };
  const auto q_other = chooseGoalOrientation(q);
  ASSERT_TRUE(q_other.has_value());
  x_goal = q_other->toRotationMatrix().col(0);
  EXPECT_GT(std::abs(std::atan2(x_goal.y(), x_goal.x()) - M_PI / 4), 0.5);
  EXPECT_NEAR(x_goal.z(), 0.0, 1e-12);

  // A given goal orientation is kept.
  q.goal_orientation_map = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(chooseGoalOrientation(q)->isApprox(*q.goal_orientation_map));
  q.goal_orientation_map.reset();
  q.is_valid = [](const Eigen::Isometry3d&) { return false; };
  EXPECT_FALSE(chooseGoalOrientation(q).has_value());
}

TEST(OmplPlanners, BlockedQueryFailsWithReasonWithinTheTimeLimit) {
  Scene s = twoWallScene();
  s.obstacles.push_back(box("full_wall", {0.4, 9.0, 5.0}, {5.0, 0.0, -2.0}));  // blocks all
  const Fixture f(s);
  PlannerConfig config;
  auto planner = makePlanner("rrtconnect", f.context, config);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = planner->plan(f.request(0.3, 0));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_TRUE(r.waypoints_map.empty());
  EXPECT_LT(wall_s, 1.0);
}

TEST(OmplPlanners, InvalidStartIsReportedNotPlanned) {
  Scene s = twoWallScene();
  s.start.position_map = Eigen::Vector3d(3.5, -1.5, -2.0);  // inside wall_a
  const Fixture f(s);
  PlannerConfig config;
  const PlanResult r = makePlanner("bitrrt", f.context, config)->plan(f.request(1.0, 0));
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.reason.find("start"), std::string::npos) << r.reason;
}

TEST(OmplPlanners, BadInputThrows) {
  const Fixture f(twoWallScene());
  PlannerConfig config;
  EXPECT_THROW(solveOmpl("rrt_sharp", *f.scene, config, f.query(config, 1.0, 0)),
               std::invalid_argument);
  EXPECT_THROW(makePlanner("rrt_sharp", f.context, config), std::invalid_argument);
  OmplQuery no_validity = f.query(config, 1.0, 0);
  no_validity.is_valid = nullptr;
  EXPECT_THROW(solveOmpl("rrtconnect", *f.scene, config, no_validity), std::invalid_argument);
  OmplQuery no_time = f.query(config, 0.0, 0);
  EXPECT_THROW(solveOmpl("rrtconnect", *f.scene, config, no_time), std::invalid_argument);
  const auto names = omplPlannerNames();
  EXPECT_EQ(names, (std::vector<std::string>{"bitrrt", "rrtconnect", "rrtstar", "bitstar"}));
}

}  // namespace
}  // namespace aquanav
