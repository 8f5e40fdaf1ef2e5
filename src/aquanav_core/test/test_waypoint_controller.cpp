// Tests of the waypoint-seeking law (paper section III-D, eqs. 3 and 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "aquanav_core/control/waypoint_controller.h"

#include "test_builders.h"

namespace aquanav {
namespace {

using test::at;

VehicleState stateAt(const Eigen::Isometry3d& T, double stamp_s) {
  VehicleState s;
  s.T_map_body = T;
  s.stamp_s = stamp_s;
  return s;
}

double yawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

TEST(TrackingError, MatchesBruteForceDistanceToLine) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)),
        p(u(rng), u(rng), u(rng));
    // Brute force: minimum over a dense sampling of the infinite line.
    double best = 1e9;
    for (double s = -20.0; s <= 20.0; s += 1e-3) best = std::min(best, (a + s * (b - a) - p).norm());
    EXPECT_NEAR(trackingError(p, a, b), best, 2e-3 * (b - a).norm() + 1e-6);
  }
  // Degenerate segment: distance to the point.
  EXPECT_NEAR(trackingError({3, 4, 0}, {0, 0, 0}, {0, 0, 0}), 5.0, 1e-12);
}

TEST(WaypointController, DesiredDepthInterpolatesAlongSegment) {
  // Paper eq. 3: at 40% of the segment from z=-1 to z=-3, the desired depth is z = -1.8.
  WaypointController controller;
  controller.setPath({at(0, 0, -1), at(10, 0, -3)});
  for (double fraction : {0.1, 0.4, 0.7}) {
    // On the segment, offset sideways by 0.5 m (perpendicular: same progress).
    const Eigen::Vector3d p(10 * fraction, 0.5, -1.0 - 2.0 * fraction);
    const ControlOutput out = controller.update(stateAt(at(p.x(), p.y(), p.z()), 1.0), 1.0);
    EXPECT_FALSE(out.command.hold);
    EXPECT_NEAR(out.progress, fraction, 1e-9);
    EXPECT_NEAR(out.command.depth_z_m, -1.0 - 2.0 * fraction, 1e-9);
    EXPECT_NEAR(out.tracking_error_m, 0.5, 1e-9);
    // Descending segment: the feed-forward heave is downwards even at the desired depth.
    EXPECT_LT(out.command.heave_mps, 0.0);
    // 0.3 m below the desired depth: the PD law commands a larger (upward) heave.
    const ControlOutput below =
        controller.update(stateAt(at(p.x(), p.y(), p.z() - 0.3), 1.0), 1.0);
    EXPECT_GT(below.command.heave_mps, out.command.heave_mps + 0.2);
  }
}

TEST(WaypointController, YawFacesCurrentWaypoint) {
  WaypointController controller;
  controller.setPath({at(0, 0, -2), at(0, 5, -2), at(5, 5, -2)});
  const ControlOutput out = controller.update(stateAt(at(0, 0, -2, 0.0), 0.0), 0.0);
  EXPECT_NEAR(yawOf(out.command.orientation_map), M_PI / 2, 1e-9);
  // Heading error of 90 deg (above turn_in_place_rad=1.2? no: 1.57 > 1.2): slow turn in place.
  EXPECT_NEAR(out.command.forward_speed_mps, controller.config().min_speed_mps, 1e-12);
}

TEST(WaypointController, SlowsDownWhileTurningSoThatTheBodyStaysNearItsLine) {
  // Target bearing 21.8 deg off the nose: at v cos(e) (0.37 m/s) the body, which cannot sway,
  // would leave the line to the target at 0.14 m/s; capped at max_sideslip_mps.
  WaypointController controller;
  controller.setPath({at(0, 0, -2), at(5, 2, -2)});
  const double e = std::atan2(2.0, 5.0);
  const ControlOutput out = controller.update(stateAt(at(0, 0, -2, 0.0), 0.0), 0.0);
  const double cap = controller.config().max_sideslip_mps;
  ASSERT_GT(cap, 0.0);
  EXPECT_NEAR(out.command.forward_speed_mps, cap / std::sin(e), 1e-9);
  EXPECT_LT(out.command.forward_speed_mps, 0.5 * controller.config().cruise_speed_mps * std::cos(e));
  // Nearly on course (3 deg): cruise times cos(e), the cap does not bind.
  WaypointController on_course;
  on_course.setPath({at(0, 0, -2), at(5, 5 * std::tan(3.0 * M_PI / 180.0), -2)});
  const ControlOutput straight = on_course.update(stateAt(at(0, 0, -2, 0.0), 0.0), 0.0);
  EXPECT_NEAR(straight.command.forward_speed_mps,
              on_course.config().cruise_speed_mps * std::cos(3.0 * M_PI / 180.0), 1e-9);
  // Off: v cos(e).
  WaypointControllerConfig off;
  off.max_sideslip_mps = 0.0;
  WaypointController uncapped(off);
  uncapped.setPath({at(0, 0, -2), at(5, 2, -2)});
  EXPECT_NEAR(uncapped.update(stateAt(at(0, 0, -2, 0.0), 0.0), 0.0).command.forward_speed_mps,
              off.cruise_speed_mps * std::cos(e), 1e-9);
}

TEST(WaypointController, AdvancesWhenPassingTheNormalPlane) {
  WaypointController controller;
  controller.setPath({at(0, 0, -2), at(5, 0, -2), at(10, 0, -2)});
  // Far from waypoint 1 laterally (2 m > d_reached) but past its normal plane: reached.
  ControlOutput out = controller.update(stateAt(at(5.1, 2.0, -2), 0.0), 0.0);
  EXPECT_EQ(out.waypoint_index, 2);
  EXPECT_TRUE(out.waypoint_reached);
  // Before the plane and outside d_reached: not reached.
  controller.setPath({at(0, 0, -2), at(5, 0, -2), at(10, 0, -2)});
  out = controller.update(stateAt(at(4.0, 2.0, -2), 0.0), 0.0);
  EXPECT_EQ(out.waypoint_index, 1);
  EXPECT_FALSE(out.waypoint_reached);
}

TEST(WaypointController, ReachedOnlyWhenDistanceStopsShrinking) {
  WaypointControllerConfig config;
  config.d_reached_m = 0.5;
  WaypointController controller(config);
  controller.setPath({at(0, 0, -2), at(5, 0, -2), at(5, 5, -2)});
  // Inside d_reached, approaching (shrinking distance, sideways so the plane is not crossed).
  ControlOutput out = controller.update(stateAt(at(4.8, -0.4, -2), 0.0), 0.0);
  EXPECT_EQ(out.waypoint_index, 1);
  out = controller.update(stateAt(at(4.85, -0.3, -2), 0.1), 0.1);
  EXPECT_EQ(out.waypoint_index, 1);
  // Distance grows again: reached.
  out = controller.update(stateAt(at(4.7, -0.4, -2), 0.2), 0.2);
  EXPECT_EQ(out.waypoint_index, 2);
  EXPECT_TRUE(out.waypoint_reached);
}

TEST(WaypointController, GoalReachedHoldsAndSlowsDownBefore) {
  WaypointController controller;
  controller.setPath({at(0, 0, -2), at(5, 0, -2)});
  const ControlOutput far = controller.update(stateAt(at(1, 0, -2), 0.0), 0.0);
  const ControlOutput near = controller.update(stateAt(at(4.5, 0, -2), 0.1), 0.1);
  EXPECT_NEAR(far.command.forward_speed_mps, controller.config().cruise_speed_mps, 1e-9);
  EXPECT_LT(near.command.forward_speed_mps, 0.75 * far.command.forward_speed_mps);
  const ControlOutput at_goal = controller.update(stateAt(at(4.9, 0, -2.05), 0.2), 0.2);
  EXPECT_EQ(at_goal.state, ControllerState::GoalReached);
  EXPECT_TRUE(at_goal.command.hold);
  EXPECT_DOUBLE_EQ(at_goal.command.forward_speed_mps, 0.0);
  EXPECT_NEAR(at_goal.command.depth_z_m, -2.05, 1e-12);
  // Stays in hold afterwards.
  EXPECT_TRUE(controller.update(stateAt(at(4.0, 0, -2), 0.3), 0.3).command.hold);
}

TEST(WaypointController, StaleOdometryHoldsDepthThenResumes) {
  WaypointControllerConfig config;
  config.stale_odom_s = 0.5;
  WaypointController controller(config);
  controller.setPath({at(0, 0, -2), at(10, 0, -3)});
  ControlOutput out = controller.update(stateAt(at(1, 0, -2.1), 1.0), 1.2);
  EXPECT_FALSE(out.command.hold);
  // Odometry stamped 1.0 s, now 1.6 s: stale.
  out = controller.update(stateAt(at(1, 0, -2.1), 1.0), 1.6);
  EXPECT_EQ(out.state, ControllerState::StaleOdometry);
  EXPECT_TRUE(out.command.hold);
  EXPECT_DOUBLE_EQ(out.command.forward_speed_mps, 0.0);
  EXPECT_NEAR(out.command.depth_z_m, -2.1, 1e-12);
  // Fresh odometry again: following.
  out = controller.update(stateAt(at(1, 0, -2.1), 2.0), 2.0);
  EXPECT_EQ(out.state, ControllerState::Following);
  EXPECT_GT(out.command.forward_speed_mps, 0.0);
}

TEST(WaypointController, NoPathHolds) {
  WaypointController controller;
  const ControlOutput out = controller.update(stateAt(at(1, 2, -3), 0.0), 0.0);
  EXPECT_EQ(out.state, ControllerState::Idle);
  EXPECT_TRUE(out.command.hold);
  EXPECT_NEAR(out.command.depth_z_m, -3.0, 1e-12);
}

TEST(WaypointController, StalePathHoldsUntilReplacedOrConfirmed) {
  WaypointControllerConfig config;
  config.max_path_age_s = 1.0;
  WaypointController controller(config);
  controller.setPath({at(0, 0, -2), at(10, 0, -2)}, 10.0);
  ControlOutput out = controller.update(stateAt(at(1, 0, -2), 10.5), 10.5);
  EXPECT_EQ(out.state, ControllerState::Following);
  EXPECT_GT(out.command.forward_speed_mps, 0.0);
  // 1.2 s without a new or confirmed path: hold where it is.
  out = controller.update(stateAt(at(1.2, 0, -2), 11.2), 11.2);
  EXPECT_EQ(out.state, ControllerState::StalePath);
  EXPECT_TRUE(out.command.hold);
  EXPECT_DOUBLE_EQ(out.command.forward_speed_mps, 0.0);
  EXPECT_EQ(toString(out.state), "stale_path");
  // The planner confirms the path: following again.
  controller.refreshPath(11.3);
  out = controller.update(stateAt(at(1.2, 0, -2), 11.4), 11.4);
  EXPECT_EQ(out.state, ControllerState::Following);
  EXPECT_GT(out.command.forward_speed_mps, 0.0);
  // Stale again, then replaced by a new path.
  out = controller.update(stateAt(at(1.3, 0, -2), 12.5), 12.5);
  EXPECT_EQ(out.state, ControllerState::StalePath);
  controller.setPath({at(1.3, 0, -2), at(10, 0, -2)}, 12.6);
  out = controller.update(stateAt(at(1.3, 0, -2), 12.7), 12.7);
  EXPECT_EQ(out.state, ControllerState::Following);
  // Off (0), or a path without a stamp: never stale.
  WaypointController off;
  off.setPath({at(0, 0, -2), at(10, 0, -2)}, 0.0);
  EXPECT_EQ(off.update(stateAt(at(1, 0, -2), 100.0), 100.0).state, ControllerState::Following);
  WaypointController unstamped(config);
  unstamped.setPath({at(0, 0, -2), at(10, 0, -2)});
  EXPECT_EQ(unstamped.update(stateAt(at(1, 0, -2), 100.0), 100.0).state,
            ControllerState::Following);
}

TEST(WaypointController, ThePathAttitudeIsTakenAtMostMaxPathTiltFromLevel) {
  // An online plan that starts at a body pitched nose up by 80 deg (left by a look and crept)
  // and levels off along the path: the command is no steeper than max_path_tilt_rad, so the
  // forward speed is not turned into a climb the heave has to cancel.
  Eigen::Isometry3d start = at(0, 0, -2, 0.0);
  start.linear() = Eigen::AngleAxisd(-80.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Isometry3d next = at(2, 0, -2, 0.0);
  // Pitch [rad] of a command, positive nose up.
  const auto nose_up = [](const VehicleCommand& cmd) {
    return std::asin(std::clamp(cmd.orientation_map.toRotationMatrix()(2, 0), -1.0, 1.0));
  };
  WaypointController controller;
  controller.setPath({start, next}, 0.0);
  const ControlOutput out = controller.update(stateAt(start, 0.0), 0.0);
  ASSERT_EQ(out.state, ControllerState::Following);
  EXPECT_NEAR(nose_up(out.command), controller.config().max_path_tilt_rad, 1e-6);
  // A pitch within the limit is the path's (slerp at the body's progress, here 0).
  Eigen::Isometry3d mild = start;
  mild.linear() = Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  controller.setPath({mild, next}, 0.0);
  EXPECT_NEAR(nose_up(controller.update(stateAt(mild, 0.0), 0.0).command), 0.3, 1e-6);
  // Without the limit (a large one) the 80 deg are commanded.
  WaypointControllerConfig c;
  c.max_path_tilt_rad = M_PI;
  WaypointController unlimited(c);
  unlimited.setPath({start, next}, 0.0);
  EXPECT_NEAR(nose_up(unlimited.update(stateAt(start, 0.0), 0.0).command), 80.0 * M_PI / 180.0, 1e-6);
}

}  // namespace
}  // namespace aquanav

namespace aquanav {
namespace {

TEST(WaypointController, ATurnOnTheSpotHoversInTheAttitudeThePathEndsIn) {
  // A look of online navigation: the same position, the body pitched nose up and yawed.
  const Eigen::Isometry3d start = at(1, 2, -3, 0.0);
  Eigen::Isometry3d look = start;
  look.linear() = (Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  WaypointController controller;
  controller.setPath({start, look}, 0.0);
  const ControlOutput out = controller.update(stateAt(start, 0.0), 0.0);
  EXPECT_EQ(out.state, ControllerState::GoalReached);
  EXPECT_TRUE(out.command.hold);
  EXPECT_EQ(out.command.forward_speed_mps, 0.0);
  EXPECT_NEAR(out.command.depth_z_m, -3.0, 1e-9);
  EXPECT_LT(out.command.orientation_map.angularDistance(Eigen::Quaterniond(look.rotation())), 1e-9);
  // Without the option it holds the attitude it has.
  WaypointControllerConfig c;
  c.hold_path_end_attitude = false;
  WaypointController plain(c);
  plain.setPath({start, look}, 0.0);
  EXPECT_LT(plain.update(stateAt(start, 0.0), 0.0)
                .command.orientation_map.angularDistance(Eigen::Quaterniond::Identity()),
            1e-9);
}

}  // namespace
}  // namespace aquanav
