#include "aquanav_ros/params.h"

#include <XmlRpcValue.h>

#include <sstream>
#include <stdexcept>
#include <vector>

namespace aquanav_ros {
namespace {

template <typename T>
void get(const ros::NodeHandle& nh, const std::string& name, T& value) {
  nh.param(name, value, value);  // keeps the in-class default when the parameter is absent
}

void get(const ros::NodeHandle& nh, const std::string& name, unsigned int& value) {
  int v = static_cast<int>(value);
  nh.param(name, v, v);
  if (v < 0) throw std::invalid_argument("parameter '" + name + "' must be >= 0");
  value = static_cast<unsigned int>(v);
}

void get(const ros::NodeHandle& nh, const std::string& name, Eigen::Vector3d& value) {
  std::vector<double> v;
  if (!nh.getParam(name, v)) return;
  if (v.size() != 3) throw std::invalid_argument("parameter '" + name + "' must be [x, y, z]");
  value = Eigen::Vector3d(v[0], v[1], v[2]);
}

/// Text of a parameter value as setPlannerParam expects it ("" if absent or of another type).
std::string paramText(const ros::NodeHandle& nh, const std::string& name) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(name, v)) return "";
  std::ostringstream os;
  os.precision(17);
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt: os << static_cast<int>(v); return os.str();
    case XmlRpc::XmlRpcValue::TypeDouble: os << static_cast<double>(v); return os.str();
    case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(v);
    default: throw std::invalid_argument("parameter '" + name + "': not a number or bool");
  }
}

/// A Config from a core parameter table: every parameter of the table set on nh goes through the
/// table's setter, which range-checks it and names a bad one.
template <typename Config>
Config loadTable(const ros::NodeHandle& nh, const std::vector<aquanav::ParamInfo>& params,
                 void (*set)(Config&, const std::string&, const std::string&)) {
  Config c;
  for (const auto& info : params) {
    const std::string text = paramText(nh, info.name);
    if (!text.empty()) set(c, info.name, text);
  }
  return c;
}

}  // namespace

FrameParams loadFrameParams(const ros::NodeHandle& nh) {
  FrameParams p;
  get(nh, "map_frame", p.map_frame);
  get(nh, "odom_frame", p.odom_frame);
  get(nh, "base_frame", p.base_frame);
  return p;
}

OnlinePlannerParams loadOnlinePlannerParams(const ros::NodeHandle& nh,
                                            const ros::NodeHandle& pnh) {
  OnlinePlannerParams p;
  std::string mode;
  nh.param<std::string>("/aquanav/mode", mode, "known");
  p.online = mode == "online";
  get(pnh, "online", p.online);
  get(pnh, "max_pose_age_s", p.max_pose_age_s);
  if (!(p.max_pose_age_s > 0.0)) throw std::invalid_argument("parameter 'max_pose_age_s' must be > 0");
  return p;
}

aquanav::OnlineNavigatorConfig loadOnlineNavigatorConfig(const ros::NodeHandle& nh) {
  return loadTable<aquanav::OnlineNavigatorConfig>(nh, aquanav::onlineNavigatorParamInfo(),
                                                   aquanav::setOnlineNavigatorParam);
}

aquanav::MoverTrackerConfig loadMoverTrackerConfig(const ros::NodeHandle& nh) {
  return loadTable<aquanav::MoverTrackerConfig>(nh, aquanav::moverTrackerParamInfo(),
                                                aquanav::setMoverTrackerParam);
}

aquanav::OnlineMapConfig loadOnlineMapConfig(const ros::NodeHandle& nh) {
  return loadTable<aquanav::OnlineMapConfig>(nh, aquanav::onlineMapParamInfo(),
                                             aquanav::setOnlineMapParam);
}

PlannerNodeParams loadPlannerNodeParams(const ros::NodeHandle& nh) {
  PlannerNodeParams p;
  p.frames = loadFrameParams(nh);
  get(nh, "scene_file", p.scene_file);
  get(nh, "planner", p.planner);
  get(nh, "time_limit_s", p.time_limit_s);
  get(nh, "seed", p.seed);
  get(nh, "plan_on_start", p.plan_on_start);
  get(nh, "tf_timeout_s", p.tf_timeout_s);
  get(nh, "swept_samples_per_segment", p.swept_samples_per_segment);
  get(nh, "validator_tolerance_m", p.validator_tolerance_m);
  return p;
}

ControllerNodeParams loadControllerNodeParams(const ros::NodeHandle& nh) {
  ControllerNodeParams p;
  p.frames = loadFrameParams(nh);
  get(nh, "odom_topic", p.odom_topic);
  get(nh, "rate_hz", p.rate_hz);
  get(nh, "trail_min_step_m", p.trail_min_step_m);
  if (!(p.rate_hz > 0.0)) throw std::invalid_argument("parameter 'rate_hz' must be > 0");
  return p;
}

SwimmerNodeParams loadSwimmerNodeParams(const ros::NodeHandle& nh) {
  SwimmerNodeParams p;
  p.frames = loadFrameParams(nh);
  get(nh, "scene_file", p.scene_file);
  get(nh, "rate", p.rate);
  get(nh, "step_s", p.step_s);
  get(nh, "publish_clock", p.publish_clock);
  get(nh, "publish_tf", p.publish_tf);
  get(nh, "command_timeout_s", p.command_timeout_s);
  get(nh, "camera_frame", p.camera_frame);
  get(nh, "camera_xyz_m", p.camera_xyz_m);
  get(nh, "camera_rpy_rad", p.camera_rpy_rad);
  if (!(p.rate > 0.0)) throw std::invalid_argument("parameter 'rate' must be > 0");
  if (!(p.step_s > 0.0)) throw std::invalid_argument("parameter 'step_s' must be > 0");
  return p;
}

EstimatorNodeParams loadEstimatorNodeParams(const ros::NodeHandle& nh) {
  EstimatorNodeParams p;
  p.frames = loadFrameParams(nh);
  get(nh, "scene_file", p.scene_file);
  get(nh, "rate_hz", p.rate_hz);
  get(nh, "publish_tf", p.publish_tf);
  get(nh, "speed_time_constant_s", p.speed_time_constant_s);
  if (!(p.rate_hz > 0.0)) throw std::invalid_argument("parameter 'rate_hz' must be > 0");
  return p;
}

std::map<std::string, std::string> readPlannerParams(const ros::NodeHandle& nh) {
  std::map<std::string, std::string> values;
  for (const auto& info : aquanav::plannerParamInfo()) {
    const std::string text = paramText(nh, info.name);
    if (!text.empty()) values[info.name] = text;
  }
  return values;
}

aquanav::WaypointControllerConfig loadControllerConfig(const ros::NodeHandle& nh) {
  aquanav::WaypointControllerConfig c;
  get(nh, "cruise_speed_mps", c.cruise_speed_mps);
  get(nh, "min_speed_mps", c.min_speed_mps);
  get(nh, "max_reverse_distance_m", c.max_reverse_distance_m);
  get(nh, "reverse_speed_mps", c.reverse_speed_mps);
  get(nh, "slow_down_radius_m", c.slow_down_radius_m);
  get(nh, "turn_in_place_rad", c.turn_in_place_rad);
  get(nh, "max_sideslip_mps", c.max_sideslip_mps);
  get(nh, "d_reached_m", c.d_reached_m);
  get(nh, "shrink_epsilon_m", c.shrink_epsilon_m);
  get(nh, "goal_tolerance_m", c.goal_tolerance_m);
  get(nh, "stale_odom_s", c.stale_odom_s);
  get(nh, "max_path_age_s", c.max_path_age_s);
  get(nh, "kp_depth", c.kp_depth);
  get(nh, "kd_depth", c.kd_depth);
  get(nh, "max_heave_mps", c.max_heave_mps);
  get(nh, "follow_path_attitude", c.follow_path_attitude);
  get(nh, "max_path_tilt_rad", c.max_path_tilt_rad);
  get(nh, "min_bearing_distance_m", c.min_bearing_distance_m);
  return c;
}

aquanav::SwimmerModelConfig loadSwimmerConfig(const ros::NodeHandle& nh) {
  aquanav::SwimmerModelConfig c;
  get(nh, "speed_time_constant_s", c.speed_time_constant_s);
  get(nh, "heave_time_constant_s", c.heave_time_constant_s);
  get(nh, "attitude_time_constant_s", c.attitude_time_constant_s);
  get(nh, "max_speed_mps", c.max_speed_mps);
  get(nh, "max_reverse_speed_mps", c.max_reverse_speed_mps);
  get(nh, "max_heave_mps", c.max_heave_mps);
  get(nh, "max_roll_rate_radps", c.max_roll_rate_radps);
  get(nh, "max_pitch_rate_radps", c.max_pitch_rate_radps);
  get(nh, "max_yaw_rate_radps", c.max_yaw_rate_radps);
  get(nh, "hold_depth_gain", c.hold_depth_gain);
  get(nh, "current_map_mps", c.current_map_mps);
  get(nh, "velocity_noise_std_mps", c.velocity_noise_std_mps);
  get(nh, "seed", c.seed);
  return c;
}

aquanav::PrimitiveEstimatorConfig loadEstimatorConfig(const ros::NodeHandle& nh) {
  aquanav::PrimitiveEstimatorConfig c;
  get(nh, "speed_noise_std_mps", c.speed_noise_std_mps);
  get(nh, "drift_noise_std_mps", c.drift_noise_std_mps);
  get(nh, "attitude_noise_std_radps", c.attitude_noise_std_radps);
  get(nh, "imu_roll_pitch_std_rad", c.imu_roll_pitch_std_rad);
  get(nh, "imu_yaw_std_rad", c.imu_yaw_std_rad);
  get(nh, "depth_std_m", c.depth_std_m);
  get(nh, "max_step_s", c.max_step_s);
  return c;
}

aquanav::CameraModelConfig loadCameraConfig(const ros::NodeHandle& nh) {
  aquanav::CameraModelConfig c;
  get(nh, "hfov_deg", c.hfov_deg);
  get(nh, "vfov_deg", c.vfov_deg);
  get(nh, "cols", c.cols);
  get(nh, "rows", c.rows);
  get(nh, "tilt_down_deg", c.tilt_down_deg);
  get(nh, "range_max_m", c.range_max_m);
  get(nh, "range_min_m", c.range_min_m);
  get(nh, "range_noise_sigma_m", c.range_noise_sigma_m);
  get(nh, "dropout_probability", c.dropout_probability);
  get(nh, "features_only", c.features_only);
  get(nh, "feature_edge_jump_m", c.feature_edge_jump_m);
  get(nh, "feature_texture_fraction", c.feature_texture_fraction);
  get(nh, "feature_texture_cell_m", c.feature_texture_cell_m);
  int seed = static_cast<int>(c.seed);
  get(nh, "seed", seed);
  c.seed = static_cast<std::uint64_t>(seed);
  return c;
}

CameraNodeParams loadCameraNodeParams(const ros::NodeHandle& nh) {
  CameraNodeParams p;
  p.frames = loadFrameParams(nh);
  get(nh, "scene_file", p.scene_file);
  get(nh, "camera_frame", p.camera_frame);
  get(nh, "rate_hz", p.rate_hz);
  if (!(p.rate_hz > 0.0)) throw std::invalid_argument("parameter 'rate_hz' must be > 0");
  return p;
}

MapNodeParams loadMapNodeParams(const ros::NodeHandle& nh) {
  MapNodeParams p;
  p.frames = loadFrameParams(nh);
  get(nh, "max_points_per_cloud", p.max_points_per_cloud);
  get(nh, "tf_wait_s", p.tf_wait_s);
  get(nh, "markers_period_s", p.markers_period_s);
  get(nh, "warn_throttle_s", p.warn_throttle_s);
  get(nh, "use_no_return", p.use_no_return);
  get(nh, "scene_file", p.scene_file);
  if (p.max_points_per_cloud < 1) {
    throw std::invalid_argument("parameter 'max_points_per_cloud' must be >= 1");
  }
  return p;
}

}  // namespace aquanav_ros
