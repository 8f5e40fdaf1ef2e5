/**
 * @file swimmer_model.h
 * @brief Kinematic Aqua2-like swimmer: integrates the autopilot command <v, h, d, o>
 * (paper section III-D) with first-order lags and bounded rates. It stands in for the vehicle and
 * its on-board attitude/depth autopilot in simulation.
 *
 * Model (map frame, z up, body x forward):
 *   forward speed u:  du/dt = (clamp(v, 0, max_speed) - u) / speed_time_constant_s
 *   vertical speed w: dw/dt = (clamp(w_cmd, +-max_heave) - w) / heave_time_constant_s,
 *                     w_cmd = h, or hold_depth_gain * (d - z) when the command holds;
 *   attitude: body rate omega = log(R^T R_des) / attitude_time_constant_s, each body axis bounded
 *             by max_roll/pitch/yaw_rate; R <- R exp(omega dt);
 *   position: dp/dt = u R e_x + w e_z + current_map_mps (+ seeded white noise).
 * Header depends on Eigen and std only. Not thread-safe.
 */
#pragma once

#include <Eigen/Geometry>

#include <memory>

#include "aquanav_core/control/waypoint_controller.h"

namespace aquanav {

struct SwimmerModelConfig {
  /// Time constant of the forward-speed response [s].
  double speed_time_constant_s = 0.5;
  /// Time constant of the heave response [s].
  double heave_time_constant_s = 0.4;
  /// Time constant of the attitude response [s].
  double attitude_time_constant_s = 0.3;
  /// Largest forward speed [m/s] (Aqua2 swims up to about 1 m/s).
  double max_speed_mps = 1.0;
  /// Largest backward speed (a negative forward command; the Aqua2 reverses its flippers) [m/s].
  double max_reverse_speed_mps = 0.2;
  /// Largest vertical speed [m/s].
  double max_heave_mps = 0.5;
  /// Largest roll rate about body x [rad/s].
  double max_roll_rate_radps = 1.5;
  /// Largest pitch rate about body y [rad/s].
  double max_pitch_rate_radps = 1.0;
  /// Largest yaw rate about body z [rad/s].
  double max_yaw_rate_radps = 1.0;
  /// Depth-hold gain used while the command holds [1/s].
  double hold_depth_gain = 1.0;
  /// Constant water current added to the velocity, map frame [m/s].
  Eigen::Vector3d current_map_mps = Eigen::Vector3d::Zero();
  /// Standard deviation of white velocity noise per axis [m/s]; 0 = deterministic.
  double velocity_noise_std_mps = 0.0;
  /// Seed of the noise generator.
  unsigned int seed = 0;
};

/// Kinematic state of the swimmer.
struct SwimmerState {
  Eigen::Isometry3d T_map_body = Eigen::Isometry3d::Identity();
  /// Linear velocity of the body origin, map frame [m/s].
  Eigen::Vector3d velocity_map = Eigen::Vector3d::Zero();
  /// Angular velocity, body frame [rad/s].
  Eigen::Vector3d angular_velocity_body = Eigen::Vector3d::Zero();
  /// Current forward speed u [m/s].
  double forward_speed_mps = 0.0;
  /// Current vertical speed w [m/s].
  double heave_mps = 0.0;
  /// Simulated time since reset [s].
  double time_s = 0.0;
};

class SwimmerModel {
 public:
  explicit SwimmerModel(const SwimmerModelConfig& config = {});
  ~SwimmerModel();
  SwimmerModel(const SwimmerModel&) = delete;
  SwimmerModel& operator=(const SwimmerModel&) = delete;

  /// Places the vehicle at rest at T_map_body, time 0, noise generator re-seeded.
  void reset(const Eigen::Isometry3d& T_map_body);
  /// Advances by dt_s [s] (internally sub-stepped at <= 10 ms). Non-positive dt: no-op.
  void step(const VehicleCommand& command, double dt_s);
  const SwimmerState& state() const { return state_; }
  const SwimmerModelConfig& config() const { return config_; }

 private:
  void substep(const VehicleCommand& command, double dt_s);

  SwimmerModelConfig config_;
  SwimmerState state_;
  struct Noise;
  std::unique_ptr<Noise> noise_;
};

}  // namespace aquanav
