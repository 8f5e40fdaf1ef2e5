// Tests of the SQP trajectory optimiser (paper III-B): toy problems with known optima on an
// analytic distance oracle, then body-shaped problems on the FCL CollisionWorld.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/planner_config.h"
#include "aquanav_core/planning/trajectory_optimizer.h"
#include "aquanav_core/scene/scene.h"

#include "test_builders.h"

namespace aquanav {
namespace {

struct Ball {
  Eigen::Vector3d center_map;
  double radius_m;
};

/// Analytic oracle: the body is a point (plus body_radius_m) moving on the segment; obstacles
/// are balls. Exact distance, normal and witness parameter t.
SweptDistanceFn ballOracle(std::vector<Ball> balls, double body_radius_m = 0.0) {
  return [balls, body_radius_m](const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                double radius_m) {
    std::vector<DistanceResult> out;
    const Eigen::Vector3d p0 = T0.translation(), p1 = T1.translation();
    for (size_t i = 0; i < balls.size(); ++i) {
      const Eigen::Vector3d seg = p1 - p0;
      const double len2 = seg.squaredNorm();
      const double t =
          len2 > 1e-12 ? std::clamp((balls[i].center_map - p0).dot(seg) / len2, 0.0, 1.0) : 0.0;
      const Eigen::Vector3d q = p0 + t * seg;
      const Eigen::Vector3d v = q - balls[i].center_map;
      DistanceResult d;
      d.distance_m = v.norm() - balls[i].radius_m - body_radius_m;
      if (d.distance_m >= radius_m) continue;
      d.obstacle_index = static_cast<int>(i);
      d.normal_map = v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::UnitY();
      d.t = t;
      d.point_body_map = q;
      d.point_obstacle_map = balls[i].center_map + balls[i].radius_m * d.normal_map;
      out.push_back(d);
    }
    return out;
  };
}

using test::at;
using test::atRpy;
using test::box;
using test::worstNextSegmentRise;

OptimizerProblem lineProblem(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, int n) {
  OptimizerProblem p;
  p.initial_map = straightLineTrajectory(at(start), goal, Eigen::Quaterniond::Identity(), n);
  p.goal_position_map = goal;
  p.goal_orientation_map = Eigen::Quaterniond::Identity();
  p.bounds_map = Eigen::AlignedBox3d(Eigen::Vector3d(-5, -10, -10), Eigen::Vector3d(15, 10, 0));
  p.surface_z = 0.0;
  return p;
}

/// Shortest path length between a and b around a ball of radius r (tangent + arc + tangent).
double ballGeodesic(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    double r) {
  const Eigen::Vector3d va = a - c, vb = b - c;
  const double theta = std::acos(va.normalized().dot(vb.normalized()));
  const double arc = theta - std::acos(r / va.norm()) - std::acos(r / vb.norm());
  if (arc <= 0) return (b - a).norm();
  return std::sqrt(va.squaredNorm() - r * r) + std::sqrt(vb.squaredNorm() - r * r) + r * arc;
}

double segmentPointDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                            const Eigen::Vector3d& c) {
  const Eigen::Vector3d seg = p1 - p0;
  const double t = std::clamp((c - p0).dot(seg) / seg.squaredNorm(), 0.0, 1.0);
  return (p0 + t * seg - c).norm();
}

TEST(WaypointCount, SpacingAndClamp) {
  PlannerConfig c;
  c.waypoint_spacing_m = 1.5;
  c.min_waypoints = 6;
  c.max_waypoints = 20;
  EXPECT_EQ(waypointCount(15.0, c), 11);
  EXPECT_EQ(waypointCount(1.0, c), 6);
  EXPECT_EQ(waypointCount(1000.0, c), 20);
  EXPECT_EQ(waypointCount(std::nan(""), c), 6);
}

TEST(ResamplePath, EvenArcLength) {
  std::vector<Eigen::Isometry3d> path = {at({0, 0, -1}), at({1, 0, -1}),
                                         atRpy({1, 3, -1}, 0, 0, M_PI / 2)};
  const auto out = resamplePath(path, 5);
  ASSERT_EQ(out.size(), 5u);
  for (size_t i = 1; i < out.size(); ++i) {
    EXPECT_NEAR((out[i].translation() - out[i - 1].translation()).norm(), 1.0, 1e-9);
  }
  EXPECT_TRUE(out.back().isApprox(path.back()));
}

TEST(TrajectoryOptimizer, StatusCodeAndItsTextAgree) {
  // OptimizerResult::code is what callers compare; status is its text.
  PlannerConfig c;
  const OptimizerResult ok = TrajectoryOptimizer(c).optimize(lineProblem({0, 0, -3}, {9, 0, -3}, 7));
  EXPECT_EQ(ok.code, OptStatus::Converged);
  EXPECT_TRUE(ok.converged);
  EXPECT_EQ(ok.status, "converged");
  OptimizerProblem one = lineProblem({0, 0, -3}, {9, 0, -3}, 7);
  one.initial_map.resize(1);
  const OptimizerResult bad = TrajectoryOptimizer(c).optimize(one);
  EXPECT_EQ(bad.code, OptStatus::QpFailure);
  EXPECT_FALSE(bad.converged);
  EXPECT_EQ(bad.status.rfind(toString(OptStatus::QpFailure), 0), 0u) << bad.status;
  c.max_iterations = 1;
  OptimizerProblem zigzag = lineProblem({0, 0, -3}, {9, 0, -3}, 7);
  for (size_t k = 1; k + 1 < zigzag.initial_map.size(); ++k) {
    zigzag.initial_map[k].translation().y() = (k % 2 ? 1.0 : -1.0);
  }
  const OptimizerResult limited = TrajectoryOptimizer(c).optimize(zigzag);
  EXPECT_EQ(limited.code, OptStatus::IterationLimit) << limited.status;
  EXPECT_EQ(limited.status, "iteration limit");
  const std::set<std::string> texts = {
      toString(OptStatus::Converged), toString(OptStatus::ConstraintsViolated),
      toString(OptStatus::StuckInCollision), toString(OptStatus::IterationLimit),
      toString(OptStatus::TimeLimit), toString(OptStatus::QpFailure)};
  EXPECT_EQ(texts.size(), 6u);
}

TEST(TrajectoryOptimizer, NoObstaclesGivesEvenlySpacedStraightLine) {
  PlannerConfig c;
  OptimizerProblem p = lineProblem({0, 0, -3}, {9, 0, -3}, 7);
  // Start from a zig-zag so the optimiser has something to do.
  for (size_t k = 1; k + 1 < p.initial_map.size(); ++k) {
    p.initial_map[k].translation() += Eigen::Vector3d(0.3, (k % 2 ? 0.8 : -0.6), -0.4);
    p.initial_map[k].linear() = rotationFromRpy(0.3, -0.2, 0.5);
  }
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_TRUE(r.converged) << r.status;
  ASSERT_EQ(r.waypoints_map.size(), 7u);
  for (size_t k = 0; k < r.waypoints_map.size(); ++k) {
    const Eigen::Vector3d expected(1.5 * k, 0, -3);
    EXPECT_LT((r.waypoints_map[k].translation() - expected).norm(), 5e-3) << "waypoint " << k;
    EXPECT_LT(Eigen::AngleAxisd(r.waypoints_map[k].linear()).angle(), 5e-3) << "waypoint " << k;
  }
}

// Both QP solvers (DAQP, the default, and ProxQP) must give the same known optimum.
class TrajectoryOptimizerQp : public ::testing::TestWithParam<bool> {};
INSTANTIATE_TEST_SUITE_P(Solvers, TrajectoryOptimizerQp, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "ProxQP" : "DAQP"; });

TEST_P(TrajectoryOptimizerQp, BendsAroundBallWithClearanceAndNearGeodesicLength) {
  PlannerConfig c;
  c.d_min = 0.6;
  c.qp_proxqp = GetParam();
  const Eigen::Vector3d start(0, 0, -5), goal(10, 0, -5), centre(5, 0.2, -5);
  const double radius = 1.0;
  OptimizerProblem p = lineProblem(start, goal, 8);
  p.bounds_map = Eigen::AlignedBox3d(Eigen::Vector3d(-5, -10, -10), Eigen::Vector3d(15, 10, 0));
  p.swept_distances = ballOracle({{centre, radius}});
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_TRUE(r.converged) << r.status;
  double min_clearance = 1e9, length = 0;
  for (size_t k = 0; k + 1 < r.waypoints_map.size(); ++k) {
    const Eigen::Vector3d a = r.waypoints_map[k].translation(), b = r.waypoints_map[k + 1].translation();
    min_clearance = std::min(min_clearance, segmentPointDistance(a, b, centre) - radius);
    length += (b - a).norm();
  }
  EXPECT_GE(min_clearance, c.d_min - 0.01);
  const double geodesic = ballGeodesic(start, goal, centre, radius + c.d_min);
  EXPECT_GT(geodesic, 10.2);  // the detour is real
  EXPECT_GE(length, geodesic - 0.01);
  EXPECT_LE(length, geodesic * 1.03);
  // It went round the side away from the ball's offset (ball at +y).
  EXPECT_LT(r.waypoints_map[4].translation().y(), -0.5);

  // SQP property: merit strictly decreases over accepted steps within a penalty round.
  ASSERT_GE(r.merit_history.size(), 2u);
  int accepted = 0;
  for (size_t i = 1; i < r.merit_history.size(); ++i) {
    if (r.penalty_round_of_merit[i] != r.penalty_round_of_merit[i - 1]) continue;
    EXPECT_LT(r.merit_history[i], r.merit_history[i - 1]) << "step " << i;
    ++accepted;
  }
  EXPECT_GE(accepted, 2);
  EXPECT_GT(r.qp_solves, 0);
  EXPECT_EQ(r.distance_queries % 7, 0);  // whole-trajectory evaluations, 7 segments each
}

/// A unit ball 0.2 m off the 10 m line from (0, 0, -5): the QP solver tests' problem.
OptimizerProblem ballProblem() {
  OptimizerProblem p = lineProblem({0, 0, -5}, {10, 0, -5}, 8);
  p.swept_distances = ballOracle({{Eigen::Vector3d(5, 0.2, -5), 1.0}});
  return p;
}

TEST(BulgedTrajectories, OffsetsAcrossTheLineBySineOfTheArcFraction) {
  const auto line = straightLineTrajectory(at({0, 0, -5}), {10, 0, -5},
                                           Eigen::Quaterniond::Identity(), 11);
  const auto four = bulgedTrajectories(line, 2.0, 4);
  ASSERT_EQ(four.size(), 4u);
  const std::vector<Eigen::Vector3d> dirs = {{0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (size_t i = 0; i < four.size(); ++i) {
    ASSERT_EQ(four[i].size(), line.size());
    EXPECT_TRUE(four[i].front().isApprox(line.front()));
    EXPECT_TRUE(four[i].back().isApprox(line.back()));
    for (size_t k = 1; k + 1 < line.size(); ++k) {
      const Eigen::Vector3d off = four[i][k].translation() - line[k].translation();
      EXPECT_LT((off - 2.0 * std::sin(M_PI * k / 10.0) * dirs[i]).norm(), 1e-9) << i << " " << k;
      EXPECT_TRUE(four[i][k].linear().isApprox(line[k].linear()));
    }
  }
  const auto eight = bulgedTrajectories(line, 2.0, 8);
  ASSERT_EQ(eight.size(), 8u);
  const Eigen::Vector3d diag = eight[4][5].translation() - line[5].translation();
  EXPECT_NEAR(diag.norm(), 2.0, 1e-9);
  EXPECT_NEAR(std::abs(diag.y()), std::abs(diag.z()), 1e-9);
  EXPECT_NEAR(diag.x(), 0.0, 1e-9);
  // A vertical line still gets four directions across it; nothing for 0 or a degenerate line.
  const auto vline =
      straightLineTrajectory(at({0, 0, -9}), {0, 0, -1}, Eigen::Quaterniond::Identity(), 6);
  const auto vertical = bulgedTrajectories(vline, 1.0, 4);
  ASSERT_EQ(vertical.size(), 4u);
  for (const auto& t : vertical) {
    const Eigen::Vector3d off = t[2].translation() - vline[2].translation();
    EXPECT_NEAR(off.z(), 0.0, 1e-9);
    EXPECT_NEAR(off.norm(), std::sin(M_PI * 2.0 / 5.0), 1e-9);
  }
  EXPECT_TRUE(bulgedTrajectories(line, 2.0, 0).empty());
  EXPECT_TRUE(bulgedTrajectories(line, 0.0, 4).empty());
}

TEST(TrajectoryOptimizer, StartsFromTheInitialisationOfLowestMerit) {
  PlannerConfig c;
  c.d_min = 0.6;
  // The ball sits on the straight line: a bulge that clears it has a far lower merit.
  OptimizerProblem p = lineProblem({0, 0, -5}, {10, 0, -5}, 8);
  p.swept_distances = ballOracle({{Eigen::Vector3d(5, 0.0, -5), 1.0}});
  std::vector<Eigen::Isometry3d> through = p.initial_map;  // zig-zag through the ball: worse
  for (size_t k = 1; k + 1 < through.size(); ++k) through[k].translation().y() += (k % 2 ? 1 : -1);
  std::vector<Eigen::Isometry3d> down = bulgedTrajectories(p.initial_map, 2.2, 4).at(3);
  std::vector<Eigen::Isometry3d> wrong_size(down.begin(), down.end() - 1);

  p.alternative_initial_map = {through, wrong_size};
  const OptimizerResult from_line = TrajectoryOptimizer(c).optimize(p);
  EXPECT_EQ(from_line.initialisation, 0);

  p.alternative_initial_map = {through, wrong_size, down};
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_EQ(r.initialisation, 3);
  EXPECT_TRUE(r.converged) << r.status;
  // It went round below the ball, as the chosen bulge does, and keeps d_min.
  EXPECT_LT(r.waypoints_map[4].translation().z(), -5.0 - 1.0);
  for (size_t k = 0; k + 1 < r.waypoints_map.size(); ++k) {
    EXPECT_GE(segmentPointDistance(r.waypoints_map[k].translation(),
                                   r.waypoints_map[k + 1].translation(), {5, 0, -5}) - 1.0,
              c.d_min - 0.01);
  }
  // The first merit is the chosen initialisation's: below the straight line's.
  EXPECT_LT(r.merit_history.front(), from_line.merit_history.front());
}

TEST(TrajectoryOptimizer, QpsDaqpGivesUpOnGoToProxQpAndTheOptimumIsTheSame) {
  // One DAQP iteration solves no QP with an active hinge: those fall back to ProxQP.
  const OptimizerProblem p = ballProblem();
  PlannerConfig c;
  c.d_min = 0.6;
  const OptimizerResult normal = TrajectoryOptimizer(c).optimize(p);
  c.qp_daqp_max_iterations = 1;
  const OptimizerResult starved = TrajectoryOptimizer(c).optimize(p);
  EXPECT_EQ(normal.qp_fallbacks, 0);
  EXPECT_GT(starved.qp_fallbacks, 0);
  EXPECT_TRUE(starved.converged) << starved.status;
  ASSERT_EQ(starved.waypoints_map.size(), normal.waypoints_map.size());
  for (size_t k = 0; k < normal.waypoints_map.size(); ++k) {
    EXPECT_LT((starved.waypoints_map[k].translation() - normal.waypoints_map[k].translation()).norm(),
              0.05)
        << "waypoint " << k;
  }
}

TEST(TrajectoryOptimizer, QpsAboveTheDaqpSizeLimitGoToProxQp) {
  const OptimizerProblem p = ballProblem();
  PlannerConfig c;
  c.d_min = 0.6;
  c.qp_proxqp = true;
  const OptimizerResult proxqp = TrajectoryOptimizer(c).optimize(p);
  c.qp_proxqp = false;
  const OptimizerResult daqp = TrajectoryOptimizer(c).optimize(p);
  c.qp_daqp_max_variables = 0;  // every QP is larger
  const OptimizerResult limited = TrajectoryOptimizer(c).optimize(p);
  ASSERT_TRUE(proxqp.converged && daqp.converged && limited.converged);
  // Deterministic: the size-limited run repeats the ProxQP run exactly, the DAQP run does not.
  EXPECT_EQ(limited.merit_history, proxqp.merit_history);
  EXPECT_NE(daqp.merit_history, proxqp.merit_history);
  EXPECT_EQ(limited.qp_fallbacks, 0);
}

TEST(TrajectoryOptimizer, QpSolverParametersAreValidated) {
  PlannerConfig c;
  EXPECT_NO_THROW(setPlannerParam(c, "qp_proxqp", "true"));
  EXPECT_TRUE(c.qp_proxqp);
  EXPECT_NO_THROW(setPlannerParam(c, "qp_daqp_max_variables", "0"));
  EXPECT_EQ(c.qp_daqp_max_variables, 0);
  test::expectParamsRejected(c, {{"qp_soft_rho", "0"},
                                 {"qp_soft_rho", "-1"},
                                 {"qp_daqp_max_iterations", "0"},
                                 {"qp_daqp_max_variables", "-1"},
                                 {"qp_proxqp", "maybe"}});
}

TEST(TrajectoryOptimizer, DepthCostKeepsWaypointsDMinBelowSurface) {
  PlannerConfig c;
  c.d_min = 0.6;
  OptimizerProblem p = lineProblem({0, 0, -0.3}, {10, 0, -0.3}, 8);
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_TRUE(r.converged) << r.status;
  for (size_t k = 1; k + 1 < r.waypoints_map.size(); ++k) {
    EXPECT_LE(r.waypoints_map[k].translation().z(), p.surface_z - c.d_min + 1e-3) << k;
  }
  // Control: without the depth cost the straight line at -0.3 m is optimal.
  c.depth_coeff = 0.0;
  const OptimizerResult r0 = TrajectoryOptimizer(c).optimize(p);
  EXPECT_NEAR(r0.waypoints_map[3].translation().z(), -0.3, 1e-3);
}

TEST(TrajectoryOptimizer, BodyStaysBelowSurfaceAndInsideBounds) {
  PlannerConfig c;
  c.depth_coeff = 0.0;
  OptimizerProblem p = lineProblem({0, 0, -0.2}, {10, 0, -0.2}, 8);
  // Initial guess above the surface and outside the y bounds; rolled 90 deg (top 0.225 m up).
  p.bounds_map = Eigen::AlignedBox3d(Eigen::Vector3d(-5, -1, -10), Eigen::Vector3d(15, 1, 0));
  for (size_t k = 1; k + 1 < p.initial_map.size(); ++k) {
    p.initial_map[k].translation() += Eigen::Vector3d(0, 3.0, 0.5);
    p.initial_map[k].linear() = rotationFromRpy(M_PI / 2, 0, 0);
  }
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_TRUE(r.converged) << r.status;
  const Eigen::Vector3d half = 0.5 * p.body_size_m;
  for (const auto& T : r.waypoints_map) {
    EXPECT_TRUE(p.bounds_map.contains(T.translation()));
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                                   (i & 4) ? half.z() : -half.z());
      EXPECT_LE((T * corner).z(), p.surface_z + 2e-3);
    }
  }
}

TEST(TrajectoryOptimizer, KeepLevelDrivesRollAndPitchToZero) {
  PlannerConfig c;
  OptimizerProblem p = lineProblem({0, 0, -3}, {9, 0, -3}, 7);
  p.goal_orientation_map.reset();  // free goal attitude
  p.initial_map = straightLineTrajectory(atRpy({0, 0, -3}, 0.5, -0.3, 0.2), {9, 0, -3},
                                         std::nullopt, 7);
  c.keep_level = true;
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_TRUE(r.converged) << r.status;
  for (size_t k = 1; k < r.waypoints_map.size(); ++k) {
    const Eigen::Vector3d rpy = rpyFromRotation(r.waypoints_map[k].linear());
    EXPECT_LT(std::abs(rpy.x()), 1e-2) << k;
    EXPECT_LT(std::abs(rpy.y()), 1e-2) << k;
  }
  // Control: roll and pitch are free by default; the rotation cost keeps the start attitude.
  c.keep_level = false;
  const OptimizerResult r0 = TrajectoryOptimizer(c).optimize(p);
  EXPECT_GT(std::abs(rpyFromRotation(r0.waypoints_map.back().linear()).x()), 0.3);
}

TEST(TrajectoryOptimizer, VisibilityPitchesAClimbSoTheCameraSeesTheNextSegment) {
  PlannerConfig c;
  c.visibility_coeff = 200.0;
  OptimizerProblem p = lineProblem({0, 0, -8}, {9, 0, -3}, 8);  // a 29 deg climb
  p.goal_orientation_map.reset();
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_LT(worstNextSegmentRise(r.waypoints_map), 0.02);
  for (size_t k = 2; k + 2 < r.waypoints_map.size(); ++k) {
    const double pitch_up = -rpyFromRotation(r.waypoints_map[k].linear()).y();
    EXPECT_GT(pitch_up, 0.4) << k;  // about the climb's 0.51 rad
  }
  // Control: without the term the body stays level and the climb is out of view.
  c.visibility_coeff = 0.0;
  const OptimizerResult r0 = TrajectoryOptimizer(c).optimize(p);
  ASSERT_TRUE(r0.converged) << r0.status;
  EXPECT_GT(worstNextSegmentRise(r0.waypoints_map), 0.4);
  // keep_level leaves the camera no freedom: the term is off, the body level.
  c.visibility_coeff = 200.0;
  c.keep_level = true;
  const OptimizerResult rl = TrajectoryOptimizer(c).optimize(p);
  ASSERT_TRUE(rl.converged) << rl.status;
  for (size_t k = 1; k < rl.waypoints_map.size(); ++k) {
    EXPECT_LT(std::abs(rpyFromRotation(rl.waypoints_map[k].linear()).y()), 1e-2) << k;
  }
}

TEST(TrajectoryOptimizer, VisibilityAsksForNoMoreThanTheMaximumPitch) {
  PlannerConfig c;
  c.visibility_coeff = 200.0;
  c.visibility_max_pitch_deg = 30.0;
  OptimizerProblem p = lineProblem({0, 0, -9}, {3, 0, -1}, 8);  // a 69 deg climb
  p.goal_orientation_map.reset();
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  ASSERT_TRUE(r.converged) << r.status;
  double max_pitch_up = 0.0;
  for (size_t k = 1; k + 1 < r.waypoints_map.size(); ++k) {
    max_pitch_up = std::max(max_pitch_up, -rpyFromRotation(r.waypoints_map[k].linear()).y());
  }
  EXPECT_GT(max_pitch_up, 25.0 * M_PI / 180.0);
  EXPECT_LT(max_pitch_up, 32.0 * M_PI / 180.0);
}

TEST(TrajectoryOptimizer, SkippedPenaltyRoundsStartAtLaterWeights) {
  // A ball on the straight line: the first round starts at the weights of round `skip`, so the
  // merit of the same initial trajectory is higher (hinge weight x10 per skipped round).
  PlannerConfig c;
  c.d_min = 0.3;
  OptimizerProblem p = lineProblem({0, 0, -3}, {9, 0, -3}, 7);
  p.swept_distances = ballOracle({{Eigen::Vector3d(4.5, 0.05, -3), 0.5}});
  const OptimizerResult r0 = TrajectoryOptimizer(c).optimize(p);
  p.skip_penalty_rounds = 1;
  const OptimizerResult r1 = TrajectoryOptimizer(c).optimize(p);
  EXPECT_TRUE(r1.converged) << r1.status;
  ASSERT_FALSE(r1.penalty_round_of_merit.empty());
  EXPECT_EQ(r0.penalty_round_of_merit.front(), 0);
  EXPECT_EQ(r1.penalty_round_of_merit.front(), 1);
  EXPECT_GT(r1.merit_history.front(), r0.merit_history.front());
  EXPECT_LE(r1.penalty_rounds, r0.penalty_rounds);
}

TEST(TrajectoryOptimizer, StepLeftDeepInAnObstacleAbandonsAtOnceOnlyWhenAsked) {
  // A ball of radius 3 m centred on the straight line: one trust-region step (0.5 m) cannot
  // pull the middle waypoints out, so with abandon_penetration_m the SQP stops after its first
  // accepted step, still deeper than that inside the ball.
  PlannerConfig c;
  c.d_min = 0.6;
  OptimizerProblem p = lineProblem({0, 0, -3}, {12, 0, -3}, 9);
  p.swept_distances = ballOracle({{Eigen::Vector3d(6, 0.1, -3), 3.0}});
  const OptimizerResult full = TrajectoryOptimizer(c).optimize(p);
  EXPECT_FALSE(full.abandoned_deep);
  p.abandon_penetration_m = 0.3 * c.d_min;
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_EQ(r.status, "stuck in collision");
  EXPECT_TRUE(r.abandoned_deep);
  EXPECT_EQ(r.merit_history.size(), 2u);  // the initial merit and one accepted step
  EXPECT_LT(r.iterations, full.iterations);
  EXPECT_LT(r.min_swept_distance_m, -0.3 * c.d_min);
  // The waypoints' collision cost is that of the returned trajectory (the correction's input).
  double cost = 0.0;
  for (double v : r.waypoint_collision_cost) cost += v;
  EXPECT_NEAR(cost, r.collision_hinge_m, 1e-9);
  // A shallow contact (a small ball 5 cm off the line) is never abandoned: it converges clear.
  OptimizerProblem shallow = lineProblem({0, 0, -3}, {9, 0, -3}, 7);
  shallow.swept_distances = ballOracle({{Eigen::Vector3d(4.5, 0.05, -3), 0.3}});
  shallow.abandon_penetration_m = 0.3 * c.d_min;
  const OptimizerResult rs = TrajectoryOptimizer(c).optimize(shallow);
  EXPECT_TRUE(rs.converged) << rs.status;
  EXPECT_FALSE(rs.abandoned_deep);
}

// ---------------------------------------------------------------- body box on the FCL world
OptimizerProblem worldProblem(const Scene& scene, const CollisionWorld& world,
                              const Eigen::Isometry3d& start, const Eigen::Vector3d& goal,
                              int n) {
  OptimizerProblem p;
  p.initial_map = straightLineTrajectory(start, goal, std::nullopt, n);
  p.goal_position_map = goal;
  p.bounds_map = scene.bounds;
  p.surface_z = scene.surface_z;
  p.body_size_m = world.bodySize();
  p.swept_distances = [&world](const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                               double r) { return world.sweptDistances(T0, T1, r); };
  return p;
}

class TrajectoryOptimizerWorldQp : public ::testing::TestWithParam<bool> {};
INSTANTIATE_TEST_SUITE_P(Solvers, TrajectoryOptimizerWorldQp, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "ProxQP" : "DAQP"; });

TEST_P(TrajectoryOptimizerWorldQp, PassesThroughHoleInWall) {
  // Wall at x = 5 with a 2 m x 2 m hole centred at (y, z) = (1, -3); the straight line crosses
  // the wall 0.5 m off the hole's centre, too close to its edge for d_min = 0.4.
  Scene s = test::openWaterScene();
  const double x = 5, t = 0.2;
  s.obstacles = {box("left", {t, 10, 8}, {x, 1 - 1 - 5, -3}), box("right", {t, 10, 8}, {x, 1 + 1 + 5, -3}),
                 box("below", {t, 2, 8}, {x, 1, -3 - 1 - 4}), box("above", {t, 2, 8}, {x, 1, -3 + 1 + 4})};
  CollisionWorld world(s);
  PathValidator validator(s);
  PlannerConfig c;
  c.d_min = 0.4;
  c.qp_proxqp = GetParam();
  OptimizerProblem p = worldProblem(s, world, at({0, 1.5, -3}), {10, 1.5, -3}, 8);
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  EXPECT_TRUE(r.converged) << r.status;
  const ValidationResult v = validator.validate(r.waypoints_map, c.d_min, 0.01);
  EXPECT_TRUE(v.valid) << v.reason << " clearance " << v.min_clearance_m;
  EXPECT_GE(v.min_clearance_m, c.d_min - 0.01);
}

TEST(TrajectoryOptimizerWorld, RollsThroughNarrowVerticalSlot) {
  // A vertical slot 0.9 m wide in a wall spanning the whole water column: upright the body
  // needs 0.45 + 2 * 0.3 = 1.05 m, rolled 90 deg only 0.13 + 0.6 = 0.73 m.
  Scene s = test::openWaterScene();
  const double gap = 0.9;
  s.obstacles = {box("left", {0.2, 10, 8}, {5, -gap / 2 - 5, -3}),
                 box("right", {0.2, 10, 8}, {5, gap / 2 + 5, -3})};
  CollisionWorld world(s);
  PathValidator validator(s);
  PlannerConfig c;
  c.d_min = 0.3;
  // The body's y extent 0.225 cos(roll) + 0.065 |sin(roll)| first grows with roll (maximum at
  // 16 deg), so upright is a local optimum of any local method; a start rolled 0.5 rad is past
  // that hump (the `aquanav` planner finds the roll from a level start by its turned
  // re-initialisation, test_corrector RollSlot).
  OptimizerProblem p = worldProblem(s, world, atRpy({0, 0, -3}, 0.5, 0, 0), {10, 0, -3}, 8);
  const OptimizerResult r = TrajectoryOptimizer(c).optimize(p);
  const ValidationResult v = validator.validate(r.waypoints_map, c.d_min, 0.01);
  EXPECT_TRUE(v.valid) << v.reason << " clearance " << v.min_clearance_m << " " << r.status;
  // The waypoints either side of the wall are rolled by well over 45 deg.
  double max_roll = 0;
  for (const auto& T : r.waypoints_map) {
    if (std::abs(T.translation().x() - 5) < 1.5) {
      const Eigen::Vector3d y_body = T.linear().col(1);
      max_roll = std::max(max_roll, std::asin(std::min(1.0, std::abs(y_body.z()))));
    }
  }
  EXPECT_GT(max_roll, M_PI / 4);
}

}  // namespace
}  // namespace aquanav
