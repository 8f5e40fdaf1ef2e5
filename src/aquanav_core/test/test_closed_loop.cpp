/**
 * @file test_closed_loop.cpp
 * @brief The in-process closed loop (closed_loop.h): camera, map, online policy, controller and
 * swimmer reach the goal past an obstacle they discover, keep the clearance, are deterministic
 * for a given configuration, and the known-map loop agrees on the way.
 */
#include <gtest/gtest.h>

#include <stdexcept>

#include "aquanav_core/sim/closed_loop.h"

#include "test_builders.h"

namespace aquanav {
namespace {

/// A 16 x 8 x 4 m pool, floor at -4, one vertical cylinder (r 0.2) just off the start-goal line.
Scene pool() {
  Scene s = test::sceneWithQuery("small_pool", {-4, -4, -4}, {12, 4, 0}, {-2, 0, -2}, {8, 0, -2});
  s.floor_z = -4.0;
  s.obstacles.push_back(test::cylinder("pillar", 0.2, 4.4, Eigen::Vector3d(3.0, 0.3, -2.0)));
  return s;
}

ClosedLoopConfig config(const std::string& mode) {
  ClosedLoopConfig c;
  c.mode = mode;
  c.timeout_s = 120.0;
  c.camera.seed = 7;
  return c;
}

TEST(ClosedLoop, OnlineRunDiscoversTheObstacleAndKeepsItsClearance) {
  const Scene scene = pool();
  const ClosedLoopResult r = runClosedLoop(scene, config("online"));
  EXPECT_TRUE(r.reached) << r.reason;
  EXPECT_FALSE(r.contact);
  EXPECT_GE(r.min_clearance_m, 0.6 - 0.15);
  EXPECT_GT(r.replans, 50);
  EXPECT_FALSE(r.map_ms.empty());
  EXPECT_EQ(r.replan_latency_ms.size(), static_cast<std::size_t>(r.replans));
  // It passed the pillar: more than the straight 10 m swum.
  EXPECT_GT(r.path_length_m, 9.5);
}

TEST(ClosedLoop, DeterministicForAGivenConfiguration) {
  const Scene scene = pool();
  ClosedLoopConfig c = config("online");
  c.camera.range_noise_sigma_m = 0.01;
  c.camera.dropout_probability = 0.05;
  const ClosedLoopResult a = runClosedLoop(scene, c);
  const ClosedLoopResult b = runClosedLoop(scene, c);
  EXPECT_EQ(a.reached, b.reached);
  EXPECT_DOUBLE_EQ(a.sim_time_s, b.sim_time_s);
  EXPECT_DOUBLE_EQ(a.min_clearance_m, b.min_clearance_m);
  EXPECT_EQ(a.replans, b.replans);
  EXPECT_EQ(a.looks, b.looks);
  // Another camera seed sees other noise: the run differs.
  c.camera.seed = 8;
  const ClosedLoopResult other = runClosedLoop(scene, c);
  EXPECT_TRUE(other.min_clearance_m != a.min_clearance_m || other.sim_time_s != a.sim_time_s);
}

TEST(ClosedLoop, KnownMapRunIsTheBenchmarkOfTimeToGoal) {
  const Scene scene = pool();
  const ClosedLoopResult known = runClosedLoop(scene, config("known"));
  ASSERT_TRUE(known.reached) << known.reason;
  EXPECT_FALSE(known.contact);
  EXPECT_EQ(known.replans, 1);
  const ClosedLoopResult online = runClosedLoop(scene, config("online"));
  ASSERT_TRUE(online.reached);
  // Online is never faster than knowing the map, and not much slower here.
  EXPECT_GE(online.sim_time_s, known.sim_time_s - 1.0);
  EXPECT_LE(online.sim_time_s, 2.0 * known.sim_time_s);
}

TEST(ClosedLoop, StartInsideAnObstacleIsAContactFromTheFirstStep) {
  Scene scene = pool();
  scene.obstacles.push_back(test::sphere("on_start", 0.5, Eigen::Vector3d(-2, 0, -2)));
  ClosedLoopConfig c = config("online");
  c.stop_on_contact = true;
  const ClosedLoopResult r = runClosedLoop(scene, c);
  EXPECT_TRUE(r.contact);
  EXPECT_FALSE(r.reached);
  EXPECT_EQ(r.reason, "contact");
  EXPECT_LT(r.min_clearance_m, 0.0);
}

TEST(ClosedLoop, BadConfigurationIsRefused) {
  ClosedLoopConfig c = config("sideways");
  EXPECT_THROW(runClosedLoop(pool(), c), std::invalid_argument);
  c = config("online");
  c.control_period_s = 0.0;
  EXPECT_THROW(runClosedLoop(pool(), c), std::invalid_argument);
}

}  // namespace
}  // namespace aquanav
