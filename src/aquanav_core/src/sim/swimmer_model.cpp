#include "aquanav_core/sim/swimmer_model.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace aquanav {

struct SwimmerModel::Noise {
  std::mt19937 generator;
  std::normal_distribution<double> normal{0.0, 1.0};
};

SwimmerModel::SwimmerModel(const SwimmerModelConfig& config)
    : config_(config), noise_(std::make_unique<Noise>()) {
  reset(Eigen::Isometry3d::Identity());
}

SwimmerModel::~SwimmerModel() = default;

void SwimmerModel::reset(const Eigen::Isometry3d& T_map_body) {
  state_ = SwimmerState();
  state_.T_map_body = T_map_body;
  noise_->generator.seed(config_.seed);
}

void SwimmerModel::step(const VehicleCommand& command, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  constexpr double kMaxSubstep_s = 0.01;
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / kMaxSubstep_s)));
  for (int i = 0; i < n; ++i) substep(command, dt_s / n);
}

void SwimmerModel::substep(const VehicleCommand& command, double dt_s) {
  // First-order lag towards a bounded target; exact discretisation of dx/dt = (x* - x)/tau.
  auto lag = [dt_s](double x, double target, double tau_s) {
    if (tau_s <= 0.0) return target;
    return target + (x - target) * std::exp(-dt_s / tau_s);
  };
  const double v_cmd = command.hold ? 0.0
                                    : std::clamp(command.forward_speed_mps,
                                                 -config_.max_reverse_speed_mps,
                                                 config_.max_speed_mps);
  const double w_raw = command.hold
                           ? config_.hold_depth_gain * (command.depth_z_m -
                                                        state_.T_map_body.translation().z())
                           : command.heave_mps;
  const double w_cmd = std::clamp(w_raw, -config_.max_heave_mps, config_.max_heave_mps);
  state_.forward_speed_mps = lag(state_.forward_speed_mps, v_cmd, config_.speed_time_constant_s);
  state_.heave_mps = lag(state_.heave_mps, w_cmd, config_.heave_time_constant_s);

  // Attitude: proportional body rate towards the desired orientation, bounded per axis.
  const Eigen::Matrix3d R = state_.T_map_body.rotation();
  const Eigen::Quaterniond q_des = command.orientation_map.normalized();
  const Eigen::AngleAxisd error(R.transpose() * q_des.toRotationMatrix());
  Eigen::Vector3d omega = error.angle() * error.axis() /
                          std::max(config_.attitude_time_constant_s, dt_s);
  const Eigen::Vector3d max_rate(config_.max_roll_rate_radps, config_.max_pitch_rate_radps,
                                 config_.max_yaw_rate_radps);
  for (int k = 0; k < 3; ++k) omega[k] = std::clamp(omega[k], -max_rate[k], max_rate[k]);
  state_.angular_velocity_body = omega;

  Eigen::Vector3d velocity = state_.forward_speed_mps * (R * Eigen::Vector3d::UnitX()) +
                             state_.heave_mps * Eigen::Vector3d::UnitZ() + config_.current_map_mps;
  if (config_.velocity_noise_std_mps > 0.0) {
    for (int k = 0; k < 3; ++k) {
      velocity[k] += config_.velocity_noise_std_mps * noise_->normal(noise_->generator);
    }
  }
  state_.velocity_map = velocity;

  Eigen::Isometry3d T = state_.T_map_body;
  T.translation() += velocity * dt_s;
  const double angle = omega.norm() * dt_s;
  if (angle > 1e-12) {
    T.linear() = R * Eigen::AngleAxisd(angle, omega.normalized()).toRotationMatrix();
  }
  // Re-orthonormalise to keep the rotation a rotation after many steps.
  T.linear() = Eigen::Quaterniond(T.rotation()).normalized().toRotationMatrix();
  state_.T_map_body = T;
  state_.time_s += dt_s;
}

}  // namespace aquanav
