/**
 * @file test_escape.cpp
 * @brief The escape rule (escape.h): remaining path, escape clearance, escape acceptance.
 */
#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <stdexcept>

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/escape.h"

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

TEST(Escape, ClearanceIsRelaxedOnlyBelowDMin) {
  const EscapeConfig c;
  EXPECT_DOUBLE_EQ(escapeClearance(c, 0.6, 1.0), 0.6);
  EXPECT_NEAR(escapeClearance(c, 0.6, 0.3), 0.25, 1e-12);
  // Never more than the start keeps: half of it when very close.
  EXPECT_NEAR(escapeClearance(c, 0.6, 0.08), 0.04, 1e-12);
  EXPECT_NEAR(escapeClearance(c, 0.6, 0.02), 0.01, 1e-12);
  // Touching or inside: the start's clearance minus the margin, so that moving away can pass.
  EXPECT_NEAR(escapeClearance(c, 0.6, 0.0), -0.05, 1e-12);
  EXPECT_NEAR(escapeClearance(c, 0.6, -0.02), -0.07, 1e-12);
}

TEST(Escape, BadConfigNamesTheField) {
  EscapeConfig c;
  c.escape_margin_m = -0.1;
  try {
    validate(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("escape_margin_m"), std::string::npos);
  }
  c = EscapeConfig();
  c.escape_max_corrections = -1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = EscapeConfig();
  c.escape_relatch_hold_s = std::numeric_limits<double>::quiet_NaN();
  try {
    validate(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("escape_relatch_hold_s"), std::string::npos);
  }
}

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
  EscapeConfig config;
  const double first_m = escapeClearance(config, 0.6, start_m);  // start - 0.05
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
  config = EscapeConfig();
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
  EXPECT_THROW(validate(config), std::invalid_argument);
}

double yawOf(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x = T.rotation() * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

TEST(HeadingAttitudes, TheBodyTurnsToItsBearingFirstAndFacesAlongEachSegment) {
  // A plan that slides sideways (+y) with the nose kept on +x, then on along +x, pitched up.
  Eigen::Isometry3d pitched = test::at(1.0, 1.0, -2.0);
  pitched.linear() = Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pitched.translation() = Eigen::Vector3d(1.0, 1.0, -2.0);
  const std::vector<Eigen::Isometry3d> planned{test::at(0, 0, -2), test::at(0, 1, -2), pitched};
  const auto swum = headingAttitudes(planned, 0.3);
  ASSERT_EQ(swum.size(), 4u);
  // The start, then the turn on the spot towards (0, 1): +90 deg.
  EXPECT_TRUE(swum[0].isApprox(planned[0]));
  EXPECT_TRUE(swum[1].translation().isApprox(planned[0].translation()));
  EXPECT_NEAR(yawOf(swum[1]), M_PI / 2, 1e-9);
  EXPECT_NEAR(yawOf(swum[2]), M_PI / 2, 1e-9);
  // Along +x, with the path's pitch kept.
  EXPECT_NEAR(yawOf(swum[3]), 0.0, 1e-9);
  EXPECT_NEAR((swum[3].rotation() * Eigen::Vector3d::UnitX()).z(),
              (pitched.rotation() * Eigen::Vector3d::UnitX()).z(), 1e-9);
  // A climb straight up (no bearing) keeps the planned yaw; fewer than two poses: unchanged.
  const std::vector<Eigen::Isometry3d> up{test::at(0, 0, -3, 0.4), test::at(0.05, 0, -2, 0.4)};
  const auto swum_up = headingAttitudes(up, 0.3);
  ASSERT_EQ(swum_up.size(), 2u);
  EXPECT_NEAR(yawOf(swum_up[1]), 0.4, 1e-9);
  EXPECT_EQ(headingAttitudes({up[0]}, 0.3).size(), 1u);
}

TEST(HeadingAttitudes, AnEscapeThatOnlyPassesAsPlannedIsRefusedAsSwum) {
  // A wall face at y = 0.5 on the left; the body starts 0.275 m from it (d_min 0.6) and a plan
  // keeps the nose on +x while sliding 0.6 m towards -y, away from it. As planned, it passes;
  // swum, the body first turns on the spot to face -y, and its rear corner (0.395 m from its
  // centre) swings up to 0.5 - 0.395 = 0.105 m from the wall, closer than the start.
  Scene scene;
  scene.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-5, -5, -5), Eigen::Vector3d(5, 5, 0));
  scene.surface_z = 0.0;
  Obstacle wall;
  wall.name = "wall";
  wall.type = Obstacle::Type::Box;
  wall.box_size_m = Eigen::Vector3d(4.0, 1.0, 4.0);
  wall.T_map_obstacle = test::at(0.0, 1.0, -2.0);
  scene.obstacles.push_back(wall);
  const CollisionWorld world(scene);
  const PathValidator validator(scene);
  const Eigen::Isometry3d T = test::at(0, 0, -2);
  const double start_m = world.bodyDistance(T).distance_m;
  ASSERT_NEAR(start_m, 0.275, 1e-3);
  const std::vector<Eigen::Isometry3d> slide{T, test::at(0, -0.6, -2)};
  const EscapeConfig config;
  const double first_m = escapeClearance(config, 0.6, start_m);
  EXPECT_TRUE(checkEscapePath(validator, slide, 0.6, first_m, start_m, config, 0.01).valid);
  const auto swum = checkEscapePath(validator, headingAttitudes(slide, 0.3), 0.6, first_m, start_m,
                                    config, 0.01);
  EXPECT_FALSE(swum.valid);
  EXPECT_NEAR(swum.min_clearance_m, 0.5 - std::hypot(0.325, 0.225), 0.02);
}

}  // namespace
}  // namespace aquanav
