/**
 * @file ompl_planners.cpp
 * @brief OMPL 1.5 baselines in SE(3): BiT-RRT (Devaurs, Simeon, Cortes, "Enhancing the
 * Transition-based RRT to Deal with Complex Cost Spaces", ICRA 2013), RRT-Connect (Kuffner and
 * LaValle, ICRA 2000), RRT* (Karaman and Frazzoli, IJRR 2011) and BIT* (Gammell, Srinivasa,
 * Barfoot, ICRA 2015), as compared against in Xanthidis et al., ICRA 2020 (section IV), and the
 * `Planner` wrapper that makes them comparable with the optimiser: the same state validity
 * (bounds, surface, clearance D_min), the same time limit and the same independent validator.
 *
 * Reproducibility. ompl::RNG::setSeed() is process-global and effective only once, so each solve
 * seeds the generators it owns from OmplQuery::seed instead: the R^3 and SO(3) state samplers
 * (through the subspaces' sampler allocators, so every sampler any planner allocates is seeded),
 * the planner's own generator (RRT-Connect, RRT*; BiT-RRT has none) and the path simplifier's.
 * Limits: BIT*'s implicit graph and the informed sampler's own generators cannot be seeded and
 * draw from OMPL's global seed sequence (setOmplGlobalSeed()); RRT* and BIT* run for the whole
 * time limit, so their result depends on how many iterations fit in it. RRT-Connect and BiT-RRT
 * stop at their first solution and are repeatable for a given seed.
 *
 * Objectives. RRT* and BIT* minimise path length (OMPL's default, threshold 0: never satisfied,
 * so they refine until the time limit). BiT-RRT uses OMPL's default for T-RRT
 * (MechanicalWorkOptimizationObjective, constant state cost, so the transition test never
 * rejects) unless OmplQuery::clearance_m is set (PlannerConfig::bitrrt_clearance_cost), then the
 * clearance costmap below. Simplification always shortcuts for path length.
 *
 * Free goal attitude: chooseGoalOrientation() (level, facing along start->goal, else the first
 * valid level yaw in 15 deg steps) - one goal state, so every planner can connect to it exactly.
 */
#include "aquanav_core/planning/ompl_planners.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/objectives/MechanicalWorkOptimizationObjective.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/base/spaces/SO3StateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "aquanav_core/common/log.h"
#include "planner_factories.h"

namespace aquanav {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// Smallest clearance used in the BiT-RRT costmap 1/clearance, avoids division by zero [m].
constexpr double kMinCostClearanceM = 0.01;

// ------------------------------------------------------------------------------ logging
/// OMPL's messages go to the core's log hook (common/log.h), channel "ompl": never to stdout,
/// which carries the command-line tools' JSON. OMPL's info and debug chatter is our debug level.
class HookOutputHandler : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    const LogLevel ours = level >= ompl::msg::LOG_ERROR  ? LogLevel::Error
                          : level >= ompl::msg::LOG_WARN ? LogLevel::Warn
                                                         : LogLevel::Debug;
    logMessage(ours, "ompl", text);
  }
};

// ------------------------------------------------------------------------------ seeding
/// SplitMix64 finaliser: decorrelates the seeds of the streams derived from one query seed.
std::uint_fast32_t mixSeed(unsigned long seed, std::uint64_t stream) {
  std::uint64_t z = static_cast<std::uint64_t>(seed) + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<std::uint_fast32_t>(z & 0xffffffffULL) | 1u;  // never 0
}

/// A state sampler of OMPL type Base whose generator is seeded locally.
template <class Base>
class SeededSampler : public Base {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed) : Base(space) {
    this->rng_.setLocalSeed(seed);
  }
};

/// An OMPL planner or simplifier of type Base whose protected generator is seeded locally.
template <class Base>
class SeededRng : public Base {
 public:
  template <class... Args>
  SeededRng(std::uint_fast32_t seed, Args&&... args) : Base(std::forward<Args>(args)...) {
    this->rng_.setLocalSeed(seed);
  }
};

// ------------------------------------------------------------------------------ costmap
/**
 * BiT-RRT's costmap (T-RRT, Jaillet et al. 2010): state cost 1 / max(clearance, 0.01 m) [1/m],
 * motion cost = mechanical work (positive cost increase) as in OMPL's default objective for
 * T-RRT, so the transition test resists climbing towards obstacles.
 */
class ClearanceCostObjective : public ob::MechanicalWorkOptimizationObjective {
 public:
  ClearanceCostObjective(const ob::SpaceInformationPtr& si,
                         std::function<double(const ob::State*)> clearance_m)
      : ob::MechanicalWorkOptimizationObjective(si), clearance_m_(std::move(clearance_m)) {
    description_ = "clearance costmap 1/max(d, 0.01 m)";
  }
  ob::Cost stateCost(const ob::State* s) const override {
    const double d = clearance_m_(s);
    if (!std::isfinite(d)) return ob::Cost(0.0);  // empty world
    return ob::Cost(1.0 / std::max(d, kMinCostClearanceM));
  }

 private:
  std::function<double(const ob::State*)> clearance_m_;
};

// ------------------------------------------------------------------------------ conversions
Eigen::Isometry3d toIsometry(const ob::State* state) {
  const auto* s = state->as<ob::SE3StateSpace::StateType>();
  const auto& r = s->rotation();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(s->getX(), s->getY(), s->getZ());
  T.linear() = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
  return T;
}

void fromPose(const Eigen::Vector3d& p_map, const Eigen::Quaterniond& q_map, ob::State* state) {
  auto* s = state->as<ob::SE3StateSpace::StateType>();
  s->setXYZ(p_map.x(), p_map.y(), p_map.z());
  const Eigen::Quaterniond q = q_map.normalized();
  s->rotation().x = q.x();
  s->rotation().y = q.y();
  s->rotation().z = q.z();
  s->rotation().w = q.w();
}

/// Circumradius of the body box [m]: the farthest body point from its centre.
double bodyCircumradius(const Eigen::Vector3d& size_m) { return 0.5 * size_m.norm(); }

std::string formatSeconds(double s) {
  std::ostringstream os;
  os << s;
  return os.str();
}

// ------------------------------------------------------------------------------ Planner wrapper
/// The eight corners of the body box at T_map_body, map frame [m].
std::array<Eigen::Vector3d, 8> bodyCorners(const Eigen::Isometry3d& T_map_body,
                                           const Eigen::Vector3d& size_m) {
  std::array<Eigen::Vector3d, 8> corners;
  const Eigen::Vector3d h = 0.5 * size_m;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c_body((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                 (i & 4) ? h.z() : -h.z());
    corners[i] = T_map_body * c_body;
  }
  return corners;
}

/// An OMPL baseline behind the common Planner interface: state validity makeBaselineValidity(),
/// success decided by the independent PathValidator (tolerance 0.01 m).
class OmplPlanner : public Planner {
 public:
  OmplPlanner(std::string name, PlanningContext context, PlannerConfig config)
      : name_(std::move(name)), context_(std::move(context)), config_(std::move(config)) {}

  std::string name() const override { return name_; }

  PlanResult plan(const PlanRequest& request) override {
    PlanResult result;
    const Scene& scene = *context_.scene;
    const CollisionWorld& world = *context_.world;
    const double d_min_m = config_.d_min;

    OmplQuery query;
    query.start_map = request.start_map;
    query.goal_position_map = request.goal_position_map;
    query.goal_orientation_map = request.goal_orientation_map;
    query.time_limit_s = request.time_limit_s;
    query.seed = request.seed + static_cast<unsigned long>(config_.seed_offset);
    query.simplify = config_.ompl_simplify;
    query.is_valid = makeBaselineValidity(context_, config_);
    if (config_.bitrrt_clearance_cost) {
      query.clearance_m = [&world](const Eigen::Isometry3d& T_map_body) {
        return world.bodyDistance(T_map_body).distance_m;
      };
    }

    OmplResult ompl_result;
    try {
      ompl_result = solveOmpl(name_, scene, config_, query);
    } catch (const std::exception& e) {
      result.reason = std::string("ompl: ") + e.what();
      return result;
    }
    result.time_ms = ompl_result.time_ms;
    if (!ompl_result.solved) {
      result.reason = ompl_result.reason;
      return result;
    }
    result.waypoints_map = std::move(ompl_result.path_map);
    result.path_length_m = pathLength(result.waypoints_map);
    const ValidationResult check =
        context_.validator->validate(result.waypoints_map, d_min_m, /*tolerance_m=*/0.01);
    result.min_clearance_m = check.min_clearance_m;
    result.success = check.valid;
    if (!check.valid) {
      result.reason = "validator: " + (check.reason.empty() ? std::string("path rejected")
                                                            : check.reason);
    }
    return result;
  }

 private:
  std::string name_;
  PlanningContext context_;
  PlannerConfig config_;
};

}  // namespace

// ------------------------------------------------------------------------------ public API
void configureOmplLogging() {
  static HookOutputHandler handler;
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::useOutputHandler(&handler); });
  // Follows the hook's level (a sink installed later, e.g. --verbose, takes effect at the next call).
  ompl::msg::setLogLevel(logEnabled(LogLevel::Debug) ? ompl::msg::LOG_DEBUG : ompl::msg::LOG_WARN);
}

void setOmplGlobalSeed(unsigned long seed) {
  configureOmplLogging();
  ompl::RNG::setSeed(mixSeed(seed, 0xfeed));
}

std::function<bool(const Eigen::Isometry3d&)> makeBaselineValidity(const PlanningContext& context,
                                                                   const PlannerConfig& config) {
  std::shared_ptr<const Scene> scene = context.scene;
  std::shared_ptr<const CollisionWorld> world = context.world;
  if (!scene || !world) throw std::invalid_argument("makeBaselineValidity: incomplete context");
  const double d_min_m = config.d_min;
  const double surface_margin_m = 0.5 * config.ompl_check_step_m;
  return [scene, world, d_min_m, surface_margin_m](const Eigen::Isometry3d& T_map_body) {
    if (!scene->bounds.contains(T_map_body.translation())) return false;
    for (const auto& c : bodyCorners(T_map_body, scene->vehicle_size_m)) {
      if (c.z() > scene->surface_z - surface_margin_m) return false;
    }
    return world->bodyClear(T_map_body, d_min_m);
  };
}

std::vector<std::string> omplPlannerNames() { return {"bitrrt", "rrtconnect", "rrtstar", "bitstar"}; }

std::optional<Eigen::Quaterniond> chooseGoalOrientation(const OmplQuery& query) {
  if (query.goal_orientation_map) return query.goal_orientation_map->normalized();
  const Eigen::Vector3d d = query.goal_position_map - query.start_map.translation();
  double yaw0_rad = std::atan2(d.y(), d.x());
  if (std::hypot(d.x(), d.y()) < 1e-6) {
    const Eigen::Vector3d x_map = query.start_map.linear().col(0);
    yaw0_rad = std::atan2(x_map.y(), x_map.x());
  }
  const double step_rad = 15.0 * M_PI / 180.0;
  for (int k = 0; k <= 12; ++k) {
    for (int sign : {1, -1}) {
      if ((k == 0 || k == 12) && sign < 0) continue;  // 0 and 180 deg once
      const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw0_rad + sign * k * step_rad,
                                                   Eigen::Vector3d::UnitZ()));
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = query.goal_position_map;
      T.linear() = q.toRotationMatrix();
      if (!query.is_valid || query.is_valid(T)) return q;
    }
  }
  return std::nullopt;
}

namespace {

/// The query's end poses are valid (the goal in the attitude chosen for it); else the cause.
std::string checkQueryEnds(const OmplQuery& query, std::optional<Eigen::Quaterniond>* goal_q) {
  if (!query.is_valid(query.start_map)) return "start pose invalid (clearance, bounds or surface)";
  *goal_q = chooseGoalOrientation(query);
  if (!*goal_q) return "goal: no valid level attitude (clearance, bounds or surface)";
  Eigen::Isometry3d T_goal = Eigen::Isometry3d::Identity();
  T_goal.translation() = query.goal_position_map;
  T_goal.linear() = (*goal_q)->toRotationMatrix();
  if (!query.is_valid(T_goal)) return "goal pose invalid (clearance, bounds or surface)";
  return "";
}

/// R^3 inside the scene bounds x SO(3), each allocated sampler with its own seeded stream (the
/// counter is shared by both subspaces).
std::shared_ptr<ob::SE3StateSpace> makeSeededSpace(const Scene& scene, unsigned long seed) {
  auto space = std::make_shared<ob::SE3StateSpace>();
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(i, scene.bounds.min()(i));
    bounds.setHigh(i, scene.bounds.max()(i));
  }
  space->setBounds(bounds);
  auto sampler_count = std::make_shared<std::atomic<std::uint64_t>>(0);
  space->getSubspace(0)->setStateSamplerAllocator(
      [seed, sampler_count](const ob::StateSpace* s) -> ob::StateSamplerPtr {
        return std::make_shared<SeededSampler<ob::RealVectorStateSampler>>(
            s, mixSeed(seed, 100 + (*sampler_count)++));
      });
  space->getSubspace(1)->setStateSamplerAllocator(
      [seed, sampler_count](const ob::StateSpace* s) -> ob::StateSamplerPtr {
        return std::make_shared<SeededSampler<ob::SO3StateSampler>>(
            s, mixSeed(seed, 100 + (*sampler_count)++));
      });
  return space;
}

/// Motion checks: SE(3) distance = translation [m] + quaternion half-angle [rad]; a body point
/// at radius r moves at most translation + 2 r * half-angle, so a state-space step of
/// check_step / max(1, 2 r) moves no body point more than check_step. OMPL checks a motion in
/// validSegmentCountFactor pieces per "longest valid segment"; BiT-RRT derives its tree
/// connection range from that segment (10 x), so the segment is kept near kSegmentM and split
/// into k checks rather than made tiny.
void configureMotionChecks(ob::SE3StateSpace& space, ob::SpaceInformation& si, const Scene& scene,
                           const PlannerConfig& config) {
  const double extent = space.getMaximumExtent();
  const double body_factor = std::max(1.0, 2.0 * bodyCircumradius(scene.vehicle_size_m));
  const double step_state =
      std::min(config.ompl_motion_resolution * extent, config.ompl_check_step_m / body_factor);
  constexpr double kSegmentM = 0.1;
  const unsigned int k = static_cast<unsigned int>(std::max(1.0, std::floor(kSegmentM / step_state)));
  si.setStateValidityCheckingResolution(k * step_state / extent);
  space.setValidSegmentCountFactor(k);
}

/// The named OMPL planner with its parameters set explicitly from config (BiT-RRT optionally on
/// the clearance costmap of the query, set on `setup`).
ob::PlannerPtr makeOmplPlanner(const std::string& planner_name, const PlannerConfig& config,
                               const OmplQuery& query, unsigned long seed,
                               og::SimpleSetup& setup) {
  const ob::SpaceInformationPtr& si = setup.getSpaceInformation();
  if (planner_name == "bitrrt") {
    auto p = std::make_shared<og::BiTRRT>(si);
    p->setRange(config.ompl_range_m);
    p->setTempChangeFactor(config.bitrrt_temp_change_factor);
    p->setInitTemperature(config.bitrrt_init_temperature);
    // 0 = OMPL's own default, 1 % of the space extent, set here explicitly, but at most half
    // the range: OMPL pairs it with a range of 20 % of the extent, and with our fixed range a
    // large site would make every extension a refinement, which T-RRT's expansion control
    // caps, so the trees stopped growing (aquanav_optimizer_growth's large field shows it).
    p->setFrontierThreshold(config.bitrrt_frontier_threshold_m > 0.0
                                ? config.bitrrt_frontier_threshold_m
                                : std::min(0.01 * si->getStateSpace()->getMaximumExtent(),
                                           0.5 * config.ompl_range_m));
    if (query.clearance_m) {
      setup.setOptimizationObjective(std::make_shared<ClearanceCostObjective>(
          si, [&query](const ob::State* s) { return query.clearance_m(toIsometry(s)); }));
    }
    return p;
  }
  if (planner_name == "rrtconnect") {
    auto p = std::make_shared<SeededRng<og::RRTConnect>>(mixSeed(seed, 1), si, false);
    p->setRange(config.ompl_range_m);
    return p;
  }
  if (planner_name == "rrtstar") {
    // Path-length objective with OMPL's default threshold: never satisfied, so RRT* refines
    // until the time limit.
    auto p = std::make_shared<SeededRng<og::RRTstar>>(mixSeed(seed, 1), si);
    p->setRange(config.ompl_range_m);
    p->setGoalBias(config.ompl_goal_bias);
    return p;
  }
  auto p = std::make_shared<og::BITstar>(si);  // bitstar
  p->setSamplesPerBatch(static_cast<unsigned int>(std::max(1, config.bitstar_samples_per_batch)));
  return p;
}

/// Shortcuts the solution for length, whatever objective the planner optimised (BiT-RRT:
/// costmap): OMPL's full simplify(), or one pass each of its building blocks (quick_simplify).
void simplifySolution(og::PathGeometric& path, og::SimpleSetup& setup, const OmplQuery& query,
                      unsigned long seed) {
  const ob::SpaceInformationPtr& si = setup.getSpaceInformation();
  SeededRng<og::PathSimplifier> simplifier(mixSeed(seed, 2), si, setup.getGoal(),
                                           std::make_shared<ob::PathLengthOptimizationObjective>(si));
  if (query.quick_simplify) {
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);
  } else {
    simplifier.simplify(path, query.time_limit_s);
  }
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

OmplResult solveOmpl(const std::string& planner_name, const Scene& scene,
                     const PlannerConfig& config, const OmplQuery& query) {
  const auto names = omplPlannerNames();
  if (std::find(names.begin(), names.end(), planner_name) == names.end()) {
    throw std::invalid_argument("unknown OMPL planner '" + planner_name + "'");
  }
  if (!query.is_valid) throw std::invalid_argument("solveOmpl: OmplQuery::is_valid is empty");
  if (!(query.time_limit_s > 0.0) || !std::isfinite(query.time_limit_s)) {
    throw std::invalid_argument("solveOmpl: time limit must be a positive number of seconds");
  }
  if (scene.bounds.isEmpty()) throw std::invalid_argument("solveOmpl: scene bounds are empty");
  configureOmplLogging();

  OmplResult result;
  std::optional<Eigen::Quaterniond> goal_q;
  result.reason = checkQueryEnds(query, &goal_q);
  if (!result.reason.empty()) return result;

  const unsigned long seed = query.seed;
  const auto space = makeSeededSpace(scene, seed);
  og::SimpleSetup setup(space);
  const ob::SpaceInformationPtr& si = setup.getSpaceInformation();
  setup.setStateValidityChecker(
      [&query](const ob::State* s) { return query.is_valid(toIsometry(s)); });
  configureMotionChecks(*space, *si, scene, config);
  ob::ScopedState<ob::SE3StateSpace> start(space), goal(space);
  fromPose(query.start_map.translation(), Eigen::Quaterniond(query.start_map.linear()),
           start.get());
  fromPose(query.goal_position_map, *goal_q, goal.get());
  setup.setStartAndGoalStates(start, goal);
  setup.setPlanner(makeOmplPlanner(planner_name, config, query, seed, setup));

  const auto t0 = std::chrono::steady_clock::now();
  ob::PlannerStatus status;
  try {
    setup.setup();
    status = setup.solve(query.time_limit_s);
  } catch (const ompl::Exception& e) {
    result.reason = std::string("ompl: ") + e.what();
    return result;
  }
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !setup.haveExactSolutionPath()) {
    result.time_ms = msSince(t0);
    result.reason = "no exact solution within " + formatSeconds(query.time_limit_s) + " s (" +
                    status.asString() + ")";
    return result;
  }
  og::PathGeometric path = setup.getSolutionPath();
  if (query.simplify) simplifySolution(path, setup, query, seed);
  result.time_ms = msSince(t0);
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    result.path_map.push_back(toIsometry(path.getState(i)));
  }
  result.solved = true;
  return result;
}

std::unique_ptr<Planner> makeOmplPlanner(const std::string& name, const PlanningContext& context,
                                         const PlannerConfig& config) {
  const auto names = omplPlannerNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw std::invalid_argument("unknown OMPL planner '" + name + "'");
  }
  if (!context.scene || !context.world || !context.validator) {
    throw std::invalid_argument("makeOmplPlanner: incomplete PlanningContext");
  }
  return std::make_unique<OmplPlanner>(name, context, config);
}

}  // namespace aquanav
