#include "aquanav_core/sim/closed_loop.h"

#include "aquanav_core/collision/collision_world.h"
#include "aquanav_core/common/log.h"
#include "aquanav_core/collision/path_validator.h"
#include "aquanav_core/planning/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

namespace aquanav {

namespace {

double wallNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Ground truth: the scene's static obstacles and floor, and each mover in a world of its own
/// (the body expressed in the mover's frame, as the swimmer nodelet does).
class GroundTruth {
 public:
  explicit GroundTruth(const Scene& scene) : scene_(scene), world_(scene) {
    for (const auto& m : scene.movers) {
      Obstacle shape = m.shape;
      shape.T_map_obstacle = Eigen::Isometry3d::Identity();
      auto w = std::make_unique<CollisionWorld>(scene.vehicle_size_m);
      w->addObstacle(shape);
      mover_worlds_.push_back(std::move(w));
    }
  }
  std::vector<Eigen::Isometry3d> moverPoses(double t_s) const {
    std::vector<Eigen::Isometry3d> poses;
    for (const auto& m : scene_.movers) {
      Eigen::Isometry3d T = m.shape.T_map_obstacle;
      T.translation() = moverPositionAt(m, t_s);
      poses.push_back(T);
    }
    return poses;
  }
  /// The static obstacles and the floor.
  const CollisionWorld& staticWorld() const { return world_; }
  /// Distance of the body from the static obstacles only [m].
  double staticClearance(const Eigen::Isometry3d& T_map_body) const {
    return world_.bodyDistance(T_map_body).distance_m;
  }
  double clearance(const Eigen::Isometry3d& T_map_body, double t_s) const {
    double d = staticClearance(T_map_body);
    const auto poses = moverPoses(t_s);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      d = std::min(d, mover_worlds_[i]->bodyDistance(poses[i].inverse() * T_map_body).distance_m);
    }
    return d;
  }

 private:
  const Scene& scene_;
  CollisionWorld world_;
  std::vector<std::unique_ptr<CollisionWorld>> mover_worlds_;
};

/// What explainPathClearance compares the truth with: the navigator's latest map and the world
/// it plans in (those hulls, movers swept, unseen-water blocks).
struct NavigatorView {
  const OnlineMapSnapshot* map = nullptr;
  const CollisionWorld* planning_world = nullptr;
};

/// Why a path given to the controller came closer to the truth than target_m (debug log,
/// `scripts/campaign --verbose`): the true obstacle point nearest to the path pose, whether the
/// map's hulls cover it and how far the pose keeps from the planning world (below D_min: an
/// escape), and what the free space says of that point (a voxel seen free, a seen surface or its
/// shadow, or water never observed).
void explainPathClearance(const CollisionWorld& truth_world, const NavigatorView& view,
                          const Eigen::Isometry3d& T_map_body, double clearance_m, double t_s) {
  const OnlineMapSnapshot& map = *view.map;
  if (!map.hulls || !map.free) return;
  const DistanceResult w = truth_world.bodyDistance(T_map_body);
  CollisionWorld point_world(Eigen::Vector3d::Constant(0.002));  // a point, nearly
  point_world.addPolytopes(map.hulls->polytopes);
  Eigen::Isometry3d T_point = Eigen::Isometry3d::Identity();
  T_point.translation() = w.point_obstacle_map;
  const double point_to_hulls_m = point_world.bodyDistance(T_point).distance_m;
  const double body_to_map_m = view.planning_world->bodyDistance(T_map_body).distance_m;
  const char* free_space = map.free->isFree(w.point_obstacle_map) ? "a voxel seen free"
                           : map.free->boxFree(T_point, Eigen::Vector3d::Constant(0.001), 0.0)
                               ? "a seen surface or its shadow"
                               : "water never observed";
  const Eigen::Vector3d p = T_map_body.translation(), q = w.point_obstacle_map;
  logPrintf(LogLevel::Debug, "closed_loop",
            "t %.2f path pose (%.2f %.2f %.2f) %.3f m from '%s' at (%.2f %.2f %.2f): that point "
            "is %.3f m %s the hulls, the pose %.3f m from the planner's map; the free space has "
            "it in %s",
            t_s, p.x(), p.y(), p.z(), clearance_m, truth_world.obstacleName(w.obstacle_index).c_str(),
            q.x(), q.y(), q.z(), std::abs(point_to_hulls_m),
            point_to_hulls_m <= 0.0 ? "inside" : "outside", body_to_map_m, free_space);
}

/// Records the smallest true static clearance along a path given to the controller; with a
/// navigator view, a new smallest below target_m is explained in the debug log.
void notePathClearance(const GroundTruth& truth, const std::vector<Eigen::Isometry3d>& path,
                       double t_s, ClosedLoopResult& out, const NavigatorView* explain = nullptr,
                       double target_m = 0.0) {
  constexpr double kStepM = 0.1;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double seg_m = (path[i + 1].translation() - path[i].translation()).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(seg_m / kStepM)));
    for (int k = (i == 0 ? 0 : 1); k <= n; ++k) {
      const Eigen::Isometry3d T = interpolatePose(path[i], path[i + 1], static_cast<double>(k) / n);
      const double d = truth.staticClearance(T);
      if (d < out.min_path_clearance_m) {
        out.min_path_clearance_m = d;
        out.min_path_clearance_t_s = t_s;
        out.min_path_clearance_position_m = T.translation();
        if (explain && d < target_m) {
          explainPathClearance(truth.staticWorld(), *explain, T, d, t_s);
        }
      }
    }
  }
}

Eigen::Isometry3d startPose(const Scene& scene, const Eigen::Vector3d& offset_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = scene.start.position_map + offset_m;
  if (scene.start.orientation_map) T.linear() = scene.start.orientation_map->toRotationMatrix();
  return T;
}

}  // namespace

ClosedLoopResult runClosedLoop(const Scene& scene_in, const ClosedLoopConfig& config) {
  if (config.mode != "online" && config.mode != "known") {
    throw std::invalid_argument("closed loop: mode must be online or known (got '" + config.mode +
                                "')");
  }
  if (!(config.control_period_s > 0.0) || !(config.camera_period_s > 0.0) ||
      !(config.timeout_s > 0.0) || !(config.compute_speed > 0.0) ||
      !(config.map_latency_s >= 0.0) || !(config.plan_latency_s >= 0.0)) {
    throw std::invalid_argument(
        "closed loop: control_period_s, camera_period_s, timeout_s, compute_speed must be > 0, "
        "latencies >= 0");
  }
  const double wall0 = wallNowS();
  Scene scene = scene_in;
  for (auto& m : scene.movers) m.start_time_s = std::max(0.0, m.start_time_s + config.mover_start_shift_s);
  const GroundTruth truth(scene);
  OnlineMapSnapshot nav_snapshot;  // the map the navigator has (explainPathClearance)
  ClosedLoopResult out;
  out.min_clearance_m = std::numeric_limits<double>::infinity();

  SwimmerModel swimmer(config.swimmer);
  swimmer.reset(startPose(scene, config.start_offset_m));
  WaypointControllerConfig controller_config = config.controller;
  controller_config.max_path_age_s = 0.0;  // the planner runs in this loop: it cannot die
  WaypointController controller(controller_config);
  const double dt = config.control_period_s;
  const int camera_every = std::max(1, static_cast<int>(std::lround(config.camera_period_s / dt)));

  // Known mode: one plan on the whole scene, followed to the goal.
  std::unique_ptr<OnlineNavigator> navigator;
  std::unique_ptr<OnlineMap> map;
  std::unique_ptr<CameraModel> camera;
  if (config.mode == "known") {
    auto shared = std::make_shared<Scene>(scene);
    PlanningContext context{shared, std::make_shared<CollisionWorld>(*shared),
                            std::make_shared<PathValidator>(*shared)};
    PlanRequest request;
    request.start_map = swimmer.state().T_map_body;
    request.goal_position_map = scene.goal.position_map;
    request.goal_orientation_map = scene.goal.orientation_map;
    request.time_limit_s = config.known_time_limit_s;
    const PlanResult plan = makePlanner(config.known_planner, context, config.planner)->plan(request);
    out.replans = 1;
    out.plan_ms.push_back(plan.time_ms);
    if (!plan.success) {
      out.stopped = true;
      out.reason = "known-map plan failed: " + plan.reason;
      out.min_clearance_m = truth.clearance(swimmer.state().T_map_body, 0.0);
      out.wall_time_s = wallNowS() - wall0;
      return out;
    }
    notePathClearance(truth, plan.waypoints_map, 0.0, out);
    controller.setPath(plan.waypoints_map, 0.0);
  } else {
    OnlineMapConfig map_config = config.map;
    map_config.surface_z_m = scene.surface_z;
    map_config.known_floor_z_m = scene.floor_z;
    map = std::make_unique<OnlineMap>(map_config);
    camera = std::make_unique<CameraModel>(scene, config.camera);
    OnlineNavigatorConfig nav_config = config.navigator;
    nav_config.goal_tolerance_m = controller_config.goal_tolerance_m;
    navigator = std::make_unique<OnlineNavigator>(scene, config.planner, nav_config, config.movers);
    navigator->setGoal(scene.goal.position_map, scene.goal.orientation_map);
  }

  struct PendingMap {
    double ready_s;
    double observed_s;
    OnlineMapSnapshot snapshot;
  };
  struct PendingPath {
    double ready_s;
    std::vector<Eigen::Isometry3d> path;
  };
  std::deque<PendingMap> pending_maps;
  std::deque<PendingPath> pending_paths;
  double map_observed_s = 0.0;  // capture time of the snapshot the navigator has
  bool have_map = false;
  Eigen::Vector3d last_p = swimmer.state().T_map_body.translation();

  for (long step = 0;; ++step) {
    const double t = step * dt;
    const SwimmerState& s = swimmer.state();
    const Eigen::Isometry3d T = s.T_map_body;
    // Ground truth.
    const double clearance = truth.clearance(T, t);
    if (clearance < out.min_clearance_m) {
      out.min_clearance_m = clearance;
      out.min_clearance_position_m = T.translation();
      out.min_clearance_t_s = t;
    }
    if (clearance <= 0.0) {
      out.contact = true;
      if (config.stop_on_contact) {
        out.reason = "contact";
        out.sim_time_s = t;
        break;
      }
    }
    out.path_length_m += (T.translation() - last_p).norm();
    last_p = T.translation();
    if ((T.translation() - scene.goal.position_map).norm() < controller_config.goal_tolerance_m) {
      out.reached = true;
      out.sim_time_s = t;
      break;
    }
    if (t > config.timeout_s) {
      out.stopped = true;
      out.reason = "timeout";
      out.sim_time_s = t;
      break;
    }

    if (navigator) {
      // Camera and map.
      if (step % camera_every == 0) {
        const CameraFrame frame = camera->capture(T, truth.moverPoses(t));
        const Eigen::Isometry3d T_map_camera = T * frame.T_body_camera;
        map->addBody(T, scene.vehicle_size_m);
        const OnlineMapUpdate update =
            map->integrate(frame.points_camera, T_map_camera, frame.no_return_camera);
        const auto t0 = std::chrono::steady_clock::now();
        OnlineMapSnapshot snapshot = map->snapshot();
        const double snapshot_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const double map_ms = update.time_ms + snapshot_ms;
        if (config.verbose && step % (camera_every * 10) == 0) {
          logPrintf(LogLevel::Debug, "closed_loop",
                    "t %.2f map %.1f ms: history %.1f, hulls %.1f (%zu blocks), free %.1f, "
                    "snapshot %.1f", t, map_ms, update.insert.time_ms, update.hulls.time_ms,
                    update.hulls.blocks_rebuilt, update.free.time_ms, snapshot_ms);
        }
        out.map_ms.push_back(map_ms);
        const double latency_s =
            config.measured_latency ? map_ms / 1000.0 / config.compute_speed : config.map_latency_s;
        pending_maps.push_back({t + latency_s, t, std::move(snapshot)});
      }
      while (!pending_maps.empty() && pending_maps.front().ready_s <= t) {
        const PendingMap& m = pending_maps.front();
        // Every frame adds observed-free water, so every snapshot goes to the navigator.
        navigator->setMap(m.snapshot.hulls ? m.snapshot.hulls->polytopes
                                           : std::vector<ConvexPolytope>{},
                          m.snapshot.free, m.observed_s, T);
        map_observed_s = m.observed_s;
        nav_snapshot = m.snapshot;
        have_map = true;
        pending_maps.pop_front();
      }
      if (have_map) {
        const NavDecision d = navigator->step(T, t);
        out.mode_steps[toString(d.mode)] += 1;
        if (d.planned) {
          ++out.replans;
          out.plan_ms.push_back(d.plan.time_ms);
          out.replan_latency_ms.push_back(
              (t - map_observed_s) * 1000.0 +
              (config.measured_latency ? d.plan.time_ms / config.compute_speed
                                       : 1000.0 * config.plan_latency_s));
        }
        if (d.mode == NavMode::Stopped) {
          out.stopped = true;
          out.reason = d.reason;
          out.sim_time_s = t;
          break;
        }
        if (d.path_changed) {
          if (d.mode == NavMode::Look) ++out.looks;
          if (config.verbose) {
            const Eigen::Vector3d p = T.translation();
            const DistanceResult map_near = navigator->context().world->bodyDistance(T);
            logPrintf(LogLevel::Debug, "closed_loop",
                      "t %.2f at (%.2f %.2f %.2f) clearance %.2f (map %.2f to '%s', escape ref "
                      "%.2f): %s, committed %.2f m of %.2f m%s%s",
                      t, p.x(), p.y(), p.z(), clearance, map_near.distance_m,
                      map_near.obstacle_index >= 0
                          ? navigator->context().world->obstacleName(map_near.obstacle_index).c_str()
                          : "",
                      navigator->escapeReferenceM(), toString(d.mode), d.committed_length_m,
                      pathLength(d.optimistic_map), d.reason.empty() ? "" : ": ",
                      d.reason.c_str());
          }
          const double latency_s =
              config.measured_latency
                  ? (d.planned ? d.plan.time_ms : 0.0) / 1000.0 / config.compute_speed
                  : (d.planned ? config.plan_latency_s : 0.0);
          pending_paths.push_back({t + latency_s, d.committed_map});
        }
      }
      while (!pending_paths.empty() && pending_paths.front().ready_s <= t) {
        if (pending_paths.front().path.size() >= 2) {
          const NavigatorView view{&nav_snapshot, navigator->context().world.get()};
          notePathClearance(truth, pending_paths.front().path, t, out,
                            config.verbose ? &view : nullptr,
                            config.planner.d_min - kClearanceAllowanceM);
          controller.setPath(pending_paths.front().path, t);
        } else {
          controller.clearPath();
        }
        pending_paths.pop_front();
      }
    }

    VehicleState state;
    state.T_map_body = T;
    state.velocity_map = s.velocity_map;
    state.stamp_s = t;
    const ControlOutput control = controller.update(state, t);
    out.max_tracking_error_m = std::max(out.max_tracking_error_m, control.tracking_error_m);
    if (!navigator && control.state == ControllerState::GoalReached) {
      // Known mode: the controller holds at the end of its one path.
      const double to_goal = (T.translation() - scene.goal.position_map).norm();
      if (to_goal >= controller_config.goal_tolerance_m) {
        out.stopped = true;
        out.reason = "path ended short of the goal";
        out.sim_time_s = t;
        break;
      }
    }
    if (config.verbose && step % (camera_every * 10) == 0) {
      // What the controller commands and what the body does (yaw and pitch [deg], pitch
      // positive nose down as in the scene files).
      const auto yaw_pitch = [](const Eigen::Matrix3d& R) -> Eigen::Vector2d {
        const Eigen::Vector3d x = R.col(0);
        return Eigen::Vector2d(std::atan2(x.y(), x.x()), -std::asin(std::clamp(x.z(), -1.0, 1.0))) *
               180.0 / M_PI;
      };
      const Eigen::Vector2d cmd = yaw_pitch(control.command.orientation_map.toRotationMatrix());
      const Eigen::Vector2d body = yaw_pitch(T.rotation());
      logPrintf(LogLevel::Debug, "closed_loop",
                "t %.2f control %s: waypoint %d, v %.2f m/s, heave %.2f m/s, depth %.2f m, yaw/pitch "
                "%.0f/%.0f deg (body %.0f/%.0f deg, speed %.2f m/s), tracking %.2f m",
                t, toString(control.state).c_str(), control.waypoint_index,
                control.command.forward_speed_mps, control.command.heave_mps,
                control.command.depth_z_m, cmd.x(), cmd.y(), body.x(), body.y(),
                s.velocity_map.norm(), control.tracking_error_m);
    }
    swimmer.step(control.command, dt);
  }
  out.wall_time_s = wallNowS() - wall0;
  return out;
}

}  // namespace aquanav
