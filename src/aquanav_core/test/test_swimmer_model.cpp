// Tests of the kinematic swimmer and of the closed loop swimmer + waypoint controller.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "aquanav_core/control/waypoint_controller.h"
#include "aquanav_core/sim/swimmer_model.h"

#include "test_builders.h"

namespace aquanav {
namespace {

using test::at;

VehicleCommand forward(double v, double yaw = 0.0) {
  VehicleCommand c;
  c.hold = false;
  c.forward_speed_mps = v;
  c.orientation_map = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  return c;
}

TEST(SwimmerModel, ForwardSpeedFollowsFirstOrderLag) {
  SwimmerModelConfig config;
  config.speed_time_constant_s = 0.5;
  SwimmerModel swimmer(config);
  swimmer.reset(at(0, 0, -2));
  swimmer.step(forward(0.4), 0.5);  // one time constant: 1 - 1/e of the command
  EXPECT_NEAR(swimmer.state().forward_speed_mps, 0.4 * (1 - std::exp(-1.0)), 1e-3);
  swimmer.step(forward(0.4), 5.0);
  EXPECT_NEAR(swimmer.state().forward_speed_mps, 0.4, 1e-3);
  // Moves along the body x axis, stays at depth.
  EXPECT_GT(swimmer.state().T_map_body.translation().x(), 1.5);
  EXPECT_NEAR(swimmer.state().T_map_body.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(swimmer.state().T_map_body.translation().z(), -2.0, 1e-9);
}

TEST(SwimmerModel, RatesAreBounded) {
  SwimmerModelConfig config;
  config.max_yaw_rate_radps = 0.5;
  config.max_speed_mps = 0.6;
  config.max_heave_mps = 0.2;
  SwimmerModel swimmer(config);
  swimmer.reset(at(0, 0, -2));
  VehicleCommand c = forward(3.0, M_PI / 2);
  c.heave_mps = -5.0;
  swimmer.step(c, 1.0);
  const Eigen::Matrix3d R = swimmer.state().T_map_body.rotation();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.5, 1e-3);  // 1 s at the yaw-rate bound
  swimmer.step(c, 10.0);
  EXPECT_LE(swimmer.state().forward_speed_mps, 0.6 + 1e-9);
  EXPECT_NEAR(swimmer.state().heave_mps, -0.2, 1e-3);
}

TEST(SwimmerModel, HoldKeepsDepthAndCurrentDrifts) {
  SwimmerModelConfig config;
  config.current_map_mps = Eigen::Vector3d(0.1, 0.0, 0.0);
  SwimmerModel swimmer(config);
  swimmer.reset(at(0, 0, -1.5));
  VehicleCommand hold;
  hold.hold = true;
  hold.depth_z_m = -2.0;
  swimmer.step(hold, 20.0);
  EXPECT_NEAR(swimmer.state().T_map_body.translation().z(), -2.0, 0.01);
  EXPECT_NEAR(swimmer.state().T_map_body.translation().x(), 2.0, 1e-6);  // current only
}

TEST(SwimmerModel, NoiseIsSeededAndReproducible) {
  SwimmerModelConfig config;
  config.velocity_noise_std_mps = 0.05;
  config.seed = 7;
  SwimmerModel a(config), b(config);
  a.reset(at(0, 0, -2));
  b.reset(at(0, 0, -2));
  for (int i = 0; i < 100; ++i) {
    a.step(forward(0.4), 0.05);
    b.step(forward(0.4), 0.05);
  }
  EXPECT_TRUE(a.state().T_map_body.isApprox(b.state().T_map_body, 1e-12));
  config.seed = 8;
  SwimmerModel c(config);
  c.reset(at(0, 0, -2));
  for (int i = 0; i < 100; ++i) c.step(forward(0.4), 0.05);
  EXPECT_GT((c.state().T_map_body.translation() - a.state().T_map_body.translation()).norm(), 1e-4);
}

/// End of a closed-loop flight: the controller's last output and the simulated time [s].
struct Flight {
  ControlOutput out;
  double t_s = 0.0;
};

/**
 * Flies the swimmer from T_start under the controller at 20 Hz until the goal is reached or
 * t_max_s [s]. before_step(t_s, T_map_body) runs before each control step (e.g. to replan);
 * observe(state, output) after it.
 */
Flight fly(WaypointController& controller, SwimmerModel& swimmer, double t_max_s,
           const std::function<void(double, const Eigen::Isometry3d&)>& before_step,
           const std::function<void(const VehicleState&, const ControlOutput&)>& observe) {
  Flight f;
  const double dt_s = 0.05;
  for (; f.t_s < t_max_s; f.t_s += dt_s) {
    if (before_step) before_step(f.t_s, swimmer.state().T_map_body);
    VehicleState s;
    s.T_map_body = swimmer.state().T_map_body;
    s.velocity_map = swimmer.state().velocity_map;
    s.stamp_s = f.t_s;
    f.out = controller.update(s, f.t_s);
    if (observe) observe(s, f.out);
    if (f.out.state == ControllerState::GoalReached) break;
    swimmer.step(f.out.command, dt_s);
  }
  return f;
}

TEST(ClosedLoop, ControllerDrivesSwimmerThroughWaypoints) {
  // A path with turns and depth changes, 1.5 m waypoint spacing like the paper's plans.
  const std::vector<Eigen::Isometry3d> path = {at(0, 0, -2),   at(1.5, 0, -2),
                                               at(3, 1, -2.5), at(4.5, 1, -3),
                                               at(5, 2.5, -3), at(6.5, 3, -2)};
  WaypointController controller;
  SwimmerModel swimmer;
  swimmer.reset(path.front());
  controller.setPath(path);
  double max_error_m = 0.0;
  int arrivals = 0;
  const Flight f = fly(controller, swimmer, 120.0, nullptr,
                       [&](const VehicleState&, const ControlOutput& out) {
                         max_error_m = std::max(max_error_m, out.tracking_error_m);
                         arrivals += out.waypoint_reached ? 1 : 0;
                       });
  EXPECT_EQ(f.out.state, ControllerState::GoalReached);
  EXPECT_EQ(arrivals, static_cast<int>(path.size()) - 1);
  EXPECT_LT((swimmer.state().T_map_body.translation() - path.back().translation()).norm(),
            controller.config().d_reached_m);
  EXPECT_LT(max_error_m, 0.6);  // below the paper's D_min
  EXPECT_LT(f.t_s, 60.0);       // ~10 m at 0.4 m/s with turns
}

// Online replanning restarts the path at the vehicle's pose every 0.1 s with the warm start's
// waypoint count, so near the goal waypoint 1 is a few cm away. Starting 0.7 m from the goal and
// facing 90 deg away from it, the vehicle must still arrive (it used to circle the goal at
// ~0.7 m: waypoint 1 gave no bearing, so it swam at the ramped speed along the path attitude).
TEST(ClosedLoop, ArrivesWhenReplannedEveryTenthOfASecondNearTheGoal) {
  const Eigen::Vector3d goal_map(8.0, 0.0, -2.0);
  const int waypoint_count = 6;
  auto freshPath = [&](const Eigen::Isometry3d& T_map_body) {
    std::vector<Eigen::Isometry3d> path{T_map_body};
    const Eigen::Vector3d p = T_map_body.translation();
    const Eigen::Vector3d d = goal_map - p;
    const double yaw = std::atan2(d.y(), d.x());
    for (int i = 1; i < waypoint_count; ++i) {
      const Eigen::Vector3d q = p + d * (static_cast<double>(i) / (waypoint_count - 1));
      path.push_back(at(q.x(), q.y(), q.z(), yaw));
    }
    return path;
  };
  WaypointController controller;
  SwimmerModel swimmer;
  // 0.7 m from the goal (north-east of it), heading along +y: 90 deg away from the bearing.
  swimmer.reset(at(8.5, 0.49, -2.0, M_PI / 2));
  double next_plan_s = 0.0, farthest_m = 0.0;
  const Flight f = fly(
      controller, swimmer, 60.0,
      [&](double t_s, const Eigen::Isometry3d& T_map_body) {
        if (t_s < next_plan_s - 1e-9) return;
        controller.setPath(freshPath(T_map_body));
        next_plan_s += 0.1;
      },
      [&](const VehicleState& s, const ControlOutput&) {
        farthest_m = std::max(farthest_m, (s.T_map_body.translation() - goal_map).norm());
      });
  EXPECT_EQ(f.out.state, ControllerState::GoalReached);
  EXPECT_LT((swimmer.state().T_map_body.translation() - goal_map).norm(),
            controller.config().d_reached_m);
  EXPECT_LT(f.t_s, 20.0);
  EXPECT_LT(farthest_m, 1.0);  // it turns towards the goal, it does not swim away first
}

// The heave escape (a straight heave): a path straight down from the vehicle's pose.
// The vehicle must heave there in place, not swim forward (towards whatever is ahead) at the
// minimum speed while it does.
TEST(ClosedLoop, HeavesStraightDownWithoutSwimmingForward) {
  const Eigen::Isometry3d T0 = at(2.0, 1.0, -3.0, 0.7);
  Eigen::Isometry3d T1 = T0;
  T1.translation().z() -= 0.6;
  WaypointController controller;
  SwimmerModel swimmer;
  swimmer.reset(T0);
  controller.setPath({T0, T1});
  double max_horizontal_m = 0.0;
  bool first = true;
  const Flight f = fly(controller, swimmer, 20.0, nullptr,
                       [&](const VehicleState& s, const ControlOutput& out) {
                         max_horizontal_m = std::max(
                             max_horizontal_m,
                             (s.T_map_body.translation() - T0.translation()).head<2>().norm());
                         if (!first) return;
                         first = false;
                         EXPECT_LT(out.command.forward_speed_mps, 1e-9);
                         EXPECT_LT(out.command.heave_mps, -0.1);
                       });
  EXPECT_EQ(f.out.state, ControllerState::GoalReached);
  EXPECT_LT(f.t_s, 5.0);
  EXPECT_LT(max_horizontal_m, 0.05);
}

// A dive steeper than 45 deg (0.5 m forward, 1.5 m down): the heave limits the forward speed so
// the body stays on the segment instead of swimming on at cruise speed while it sinks (it did,
// ~1 m past the segment, into the X-brace of cluttered_online).
TEST(ClosedLoop, SteepDiveIsFlownOnTheSegment) {
  const Eigen::Isometry3d T0 = at(0.0, 0.0, -2.0), T1 = at(0.5, 0.0, -3.5), T2 = at(4.5, 0.0, -3.5);
  WaypointController controller;
  SwimmerModel swimmer;
  swimmer.reset(T0);
  controller.setPath({T0, T1, T2});
  double max_error_m = 0.0;
  const Flight f = fly(controller, swimmer, 60.0, nullptr,
                       [&](const VehicleState& s, const ControlOutput& out) {
                         if (out.waypoint_index != 1) return;
                         max_error_m = std::max(
                             max_error_m, trackingError(s.T_map_body.translation(),
                                                        T0.translation(), T1.translation()));
                       });
  EXPECT_EQ(f.out.state, ControllerState::GoalReached);
  EXPECT_LT(max_error_m, 0.25);
}

// Backing off (a short back-off): a 0.6 m level segment
// straight behind the body is swum in reverse with the yaw held, not by turning round on the
// spot (which swings the nose through what the body faces). A long segment behind is turned to.
TEST(ClosedLoop, BacksOffAShortSegmentBehindWithoutTurning) {
  const double yaw = 0.4;
  const Eigen::Isometry3d T0 = at(1.0, 2.0, -3.0, yaw);
  const Eigen::Vector3d back(-std::cos(yaw), -std::sin(yaw), 0.0);
  const Eigen::Isometry3d T1 = at(1.0 + 0.6 * back.x(), 2.0 + 0.6 * back.y(), -3.0, yaw);
  WaypointController controller;
  SwimmerModel swimmer;
  swimmer.reset(T0);
  controller.setPath({T0, T1});
  double max_yaw_error = 0.0, max_forward_m = 0.0, max_error_m = 0.0;
  const Flight f = fly(controller, swimmer, 20.0, nullptr,
                       [&](const VehicleState& s, const ControlOutput& out) {
                         const Eigen::Matrix3d R = s.T_map_body.rotation();
                         max_yaw_error = std::max(
                             max_yaw_error, std::abs(std::remainder(std::atan2(R(1, 0), R(0, 0)) - yaw, 2 * M_PI)));
                         max_forward_m = std::max(
                             max_forward_m, -(s.T_map_body.translation() - T0.translation()).dot(back));
                         max_error_m = std::max(max_error_m, out.tracking_error_m);
                         EXPECT_LE(out.command.forward_speed_mps, 1e-9);
                       });
  EXPECT_EQ(f.out.state, ControllerState::GoalReached);
  EXPECT_LT((swimmer.state().T_map_body.translation() - T1.translation()).norm(),
            controller.config().d_reached_m);
  EXPECT_LT(max_yaw_error, 0.05);
  EXPECT_LT(max_forward_m, 0.01);
  EXPECT_LT(max_error_m, 0.05);
  EXPECT_LT(f.t_s, 12.0);
  // The swimmer's reverse is bounded.
  SwimmerModel reverse;
  reverse.reset(at(0, 0, -2));
  VehicleCommand full_astern;
  full_astern.forward_speed_mps = -5.0;
  full_astern.hold = false;
  full_astern.orientation_map = Eigen::Quaterniond::Identity();
  full_astern.depth_z_m = -2.0;
  for (int i = 0; i < 100; ++i) reverse.step(full_astern, 0.05);
  EXPECT_NEAR(reverse.state().forward_speed_mps, -SwimmerModelConfig().max_reverse_speed_mps, 1e-3);
  EXPECT_LT(reverse.state().T_map_body.translation().x(), -0.5);
  // A 3 m segment behind, a short one that turns the attitude, or the same short segment as
  // the first of a longer path (a plan, not a back-off): turned to, never in reverse.
  for (const auto& path : {std::vector<Eigen::Isometry3d>{T0, at(1.0 + 3 * back.x(), 2.0 + 3 * back.y(), -3.0, yaw)},
                           std::vector<Eigen::Isometry3d>{T0, at(T1.translation().x(), T1.translation().y(), -3.0, yaw + 1.0)},
                           std::vector<Eigen::Isometry3d>{T0, T1, at(1.0 + 2 * back.x(), 2.0 + 2 * back.y(), -3.0, yaw)}}) {
    WaypointController turning;
    turning.setPath(path);
    VehicleState s;
    s.T_map_body = T0;
    const ControlOutput out = turning.update(s, 0.0);
    EXPECT_GT(out.command.forward_speed_mps, 0.0);
  }
}

}  // namespace
}  // namespace aquanav
