// Trajopt-style SE(3) trajectory optimiser (paper section III-B; the planners using it are in
// corrector.cpp). The SQP follows Schulman et al. 2013 (IJRR 2014 version), Algorithm 1 "l1
// penalty SQP with trust region": outer loop over penalty increases, middle loop of
// convexifications, inner loop of trust-region trials judged by the ratio of true to model merit
// improvement.
//
// Deliberate differences from Trajopt, each for a measured reason:
//  - the collision hinge weight is raised with the penalty coefficient (a pure cost of weight
//    obstacle_coeff leaves a few cm of violation against the length cost), and it counts as
//    satisfied below kCollisionToleranceM (half the validator's 1 cm tolerance);
//  - the trust region is reopened to >= 1/10 of its initial size at a penalty increase (else
//    the new round crawls with the box the last round's rejections left);
//  - a round ending deeper than OptimizerProblem::abandon_hinge_m in collision, an accepted step
//    leaving a segment deeper than abandon_penetration_m inside an obstacle, or two rounds
//    without an accepted step, end the optimisation (the correction step does better);
//  - the rotation-cost weight is length_coeff * rotation_coeff (PlannerConfig documents
//    rotation_coeff as relative to the length weight).
// QPs, one problem per linearisation, objective scaled to O(1) entries, and hinges that cannot
// become positive inside the trust box left out:
//  - default: DAQP (Arnstrom et al., IEEE TAC 2022), dense dual active set; the hinges are soft
//    rows priced linearly (Trajopt's l1 penalty without slack variables), the trust box is
//    simple bounds, and each trust-region shrink re-solves from the last working set; the
//    Hessian (length + the rotation cost's Gauss-Newton term at Jr^-1 = I) and its scale are
//    the same for every linearisation of a penalty round, so DAQP keeps its factorisation
//    and only the rows, gradient and bounds change (faster on wreck: scripts/plan --runs N);
//  - qp_proxqp, QPs above qp_daqp_max_variables, or a QP DAQP gives up on: ProxQP's sparse
//    backend with one slack per hinge, warm-started at dz = 0 / slacks = hinge values, then
//    re-solved from the previous primal-dual solution for each shrink; finite tight bounds.
#include "aquanav_core/planning/trajectory_optimizer.h"
#include "aquanav_core/common/log.h"
#include "aquanav_core/common/timing.h"
#include "daqp_qp.h"

#include <proxsuite/proxqp/sparse/sparse.hpp>

#include <Eigen/SparseCore>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>


namespace aquanav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A collision hinge max(0, d_min - d) counts as satisfied below this [m]: half the 1 cm
/// tolerance with which the planners' PathValidator check accepts a clearance.
constexpr double kCollisionToleranceM = 5e-3;

/// Developer traces (channel "sqp": every trust-region trial; "qp": every QP solve) go to the
/// core's log hook at debug level (common/log.h: --verbose, ROS_DEBUG).
bool debugEnabled(const char* /*channel*/) { return logEnabled(LogLevel::Debug); }


Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// SO(3) exponential map.
Eigen::Matrix3d expSo3(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

/// SO(3) logarithm, angle in [0, pi].
Eigen::Vector3d logSo3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {  // Eigen may return (2pi - a, -axis)
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return angle * axis;
}

/// Inverse of the right Jacobian of SO(3): Log(Exp(r) Exp(d)) ~= r + Jr^{-1}(r) d.
Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& r) {
  const double theta = std::min(r.norm(), M_PI - 1e-3);
  const Eigen::Matrix3d K = skew(r);
  if (theta < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * K + K * K / 12.0;
  const double coef =
      1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() + 0.5 * K + coef * K * K;
}

/// Which optimisation variables each waypoint owns (-1 = fixed).
struct Layout {
  std::vector<int> pos;  ///< offset of the 3 position variables of waypoint k
  std::vector<int> rot;  ///< offset of the 3 rotation-increment variables of waypoint k
  int num_vars = 0;
};

Layout makeLayout(int n, bool goal_attitude_free) {
  Layout layout;
  layout.pos.assign(n, -1);
  layout.rot.assign(n, -1);
  for (int k = 1; k + 1 < n; ++k) {
    layout.pos[k] = layout.num_vars;
    layout.rot[k] = layout.num_vars + 3;
    layout.num_vars += 6;
  }
  if (goal_attitude_free && n >= 2) {
    layout.rot[n - 1] = layout.num_vars;
    layout.num_vars += 3;
  }
  return layout;
}

/// Penalty weights of one penalty round.
struct Weights {
  double obstacle = 0.0;  ///< weight of the collision hinge [1/m]
  double mu = 0.0;        ///< l1 penalty on constraint violations
};

/// True values of every term at one trajectory (+ the distances, reused for convexification).
struct Evaluation {
  std::vector<std::vector<DistanceResult>> segment_distances;
  double length_cost = 0.0;
  double rotation_cost = 0.0;
  double depth_hinge_m = 0.0;
  double visibility_cost = 0.0;  ///< visibility_coeff x the visibility hinges (0 when off)
  double collision_hinge_m = 0.0;
  double max_collision_hinge_m = 0.0;
  double surface_violation_m = 0.0;
  double level_violation = 0.0;
  double min_distance_m = kInf;

  double cost(const PlannerConfig& c, const Weights& w) const {
    return length_cost + rotation_cost + c.depth_coeff * depth_hinge_m + visibility_cost +
           w.obstacle * collision_hinge_m;
  }
  double violation() const { return surface_violation_m + level_violation; }
  double merit(const PlannerConfig& c, const Weights& w) const {
    return cost(c, w) + w.mu * violation();
  }
};

/// A linearised hinge weight * max(0, a + c^T dz) of the convex model (one slack each).
struct Hinge {
  double a = 0.0;
  std::vector<std::pair<int, double>> coeffs;
  double weight = 0.0;
  double value(const Eigen::VectorXd& dz) const {
    double v = a;
    for (const auto& [i, c] : coeffs) v += c * dz[i];
    return std::max(0.0, v);
  }
};

/// Convex model of the merit around the current trajectory: a quadratic in dz plus hinges.
struct ConvexModel {
  Eigen::MatrixXd H;  ///< Hessian of the quadratic part (num_vars x num_vars)
  Eigen::VectorXd g;  ///< gradient of the quadratic part
  double constant = 0.0;
  std::vector<Hinge> hinges;
  /// Largest weight any hinge of this penalty round can have (obstacle, depth, constraint).
  double max_hinge_weight = 0.0;
  double value(const Eigen::VectorXd& dz) const {
    double v = constant + g.dot(dz) + 0.5 * dz.dot(H * dz);
    for (const auto& h : hinges) v += h.weight * h.value(dz);
    return v;
  }
};

/// Scale that brings a model's QP to O(1) entries (the minimiser does not change): the largest
/// hinge weight of its penalty round (every weight that may occur, not only the active hinges')
/// or Hessian entry. It is the same for every linearisation of a round, so that H / scale is too
/// (see convexify) and DaqpQp::setup keeps its factorisation.
double qpScale(const ConvexModel& model) {
  double scale = std::max(1e-9, model.max_hinge_weight);
  if (model.H.size() > 0) scale = std::max(scale, model.H.cwiseAbs().maxCoeff());
  return scale;
}

/// The SQP's iterate and its progress within SqpSolver::run().
struct SqpIterate {
  std::vector<Eigen::Isometry3d> traj;
  Evaluation ev;          ///< true values at traj
  Weights w;              ///< penalty weights of the current round
  double box_m = 0.0;     ///< trust region, positions [m]
  double box_rad = 0.0;   ///< trust region, rotations [rad]
  int iterations = 0;     ///< SQP iterations so far (all rounds)
  int round = 0;          ///< penalty round, the skipped ones included
  std::optional<OptStatus> status;  ///< set when the SQP stops
};

class SqpSolver {
 public:
  SqpSolver(const PlannerConfig& config, const OptimizerProblem& problem)
      : c_(config), p_(problem) {
    const Eigen::Vector3d half = 0.5 * p_.body_size_m;
    for (int i = 0; i < 8; ++i) {
      corners_body_.emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                                 (i & 4) ? half.z() : -half.z());
    }
    lower_ = p_.bounds_map.min();
    upper_ = p_.bounds_map.max();
    setUpVisibility();
    if (c_.max_depth_m > 0.0) lower_.z() = std::max(lower_.z(), p_.surface_z - c_.max_depth_m);
    upper_ = upper_.cwiseMax(lower_);
  }

  OptimizerResult run();

 private:
  /// `init` normalised: unit attitudes, the goal pose imposed, interior positions in bounds.
  std::vector<Eigen::Isometry3d> initialTrajectory(const std::vector<Eigen::Isometry3d>& init) const;
  /// True values at traj; obstacles are queried out to d_min + min(collision_margin_m,
  /// reach_m), reach_m = how far the body can move within the next trust region [m].
  /// With weights and a finite merit_bound, stops querying distances as soon as the merit at
  /// those weights reaches the bound (it only grows with each hinge) and returns +inf hinges.
  Evaluation evaluate(const std::vector<Eigen::Isometry3d>& traj, double reach_m,
                      const Weights* weights = nullptr, double merit_bound = kInf);
  /// Largest displacement of a body point within a trust region of this size after one
  /// expansion [m] (positions + rotations times the body's circumradius).
  double reachOfBox(double box_m, double box_rad) const {
    return c_.trust_expand_ratio * (std::sqrt(3.0) * box_m +
                                    std::sqrt(3.0) * box_rad * 0.5 * p_.body_size_m.norm());
  }
  /// Starts `it` from the initialisation of lowest merit: it->traj (p_.initial_map normalised)
  /// or one of p_.alternative_initial_map (recorded in result->initialisation); sets it->ev.
  void chooseInitialisation(int n, SqpIterate* it, OptimizerResult* result);
  /// SQP iterations at the round's weights until the round converges or the SQP stops
  /// (it->status set).
  void penaltyRound(SqpIterate* it, OptimizerResult* result);
  /// The trust-region trials of one SQP iteration on `model`: true when the round converged
  /// (no useful model improvement, or the trust region collapsed); false after an accepted
  /// step or a stop (it->status set).
  bool trustRegionStep(const ConvexModel& model, SqpIterate* it, OptimizerResult* result);
  /// Why the SQP stops after a penalty round (no_step: the round accepted no step), or none.
  std::optional<OptStatus> roundEndStatus(const SqpIterate& it, bool no_step,
                                          int* rounds_without_step) const;
  /// The next penalty round: higher weights, a reopened trust region, a new QP.
  void increasePenalty(SqpIterate* it, OptimizerResult* result);
  /// Fills the result from the final iterate (moves its trajectory out).
  void finish(int n, int skip, SqpIterate* it, OptimizerResult* result) const;
  ConvexModel convexify(const std::vector<Eigen::Isometry3d>& traj, const Evaluation& ev,
                        const Weights& w) const;
  std::vector<Eigen::Isometry3d> applyStep(const std::vector<Eigen::Isometry3d>& traj,
                                           const Eigen::VectorXd& dz) const;
  /// Solves min model(dz) within the trust box; false if ProxQP fails.
  bool solveQp(const std::vector<Eigen::Isometry3d>& traj, const ConvexModel& model,
               bool model_changed, double box_m, double box_rad, Eigen::VectorXd* dz);
  double topOffset(const Eigen::Matrix3d& R, Eigen::Vector3d* corner_body) const;
  /// The visibility term's frustum planes (PlannerConfig visibility_*); off when its weight is
  /// 0, with keep_level or face_floor, or when the margin closes the field of view.
  void setUpVisibility();
  /// Direction waypoint k must see: the next segment's, its elevation clamped to
  /// visibility_max_pitch_deg; false for a segment without length. *clamped: the elevation
  /// was clamped (the direction then does not follow the positions to first order).
  bool viewDirection(const std::vector<Eigen::Isometry3d>& traj, int k, Eigen::Vector3d* u,
                     double* length_m, bool* clamped) const;
  bool timeUp() const {
    return p_.time_limit_s > 0.0 && msSince(t0_) > 1e3 * p_.time_limit_s;
  }

  const PlannerConfig& c_;
  const OptimizerProblem& p_;
  Layout layout_;
  std::vector<Eigen::Vector3d> corners_body_;
  Eigen::Vector3d lower_, upper_;
  /// Outward unit normals of the shrunk camera frustum's four side planes, body frame; empty
  /// when the visibility term is off.
  std::vector<Eigen::Vector3d> frustum_normals_body_;
  double max_view_elevation_rad_ = 0.0;
  Clock::time_point t0_ = Clock::now();
  int distance_queries_ = 0;
  int qp_solves_ = 0;
  double distance_ms_ = 0.0;
  double qp_ms_ = 0.0;
  int qp_fallbacks_ = 0;  ///< QPs DAQP refused that ProxQP solved instead
  double dbg_setup_ms_ = 0.0;
  // ProxQP (sparse backend) problem of the current linearisation, warm-started across
  // trust-region trials.
  std::unique_ptr<proxsuite::proxqp::sparse::QP<double, int>> qp_;
  // DAQP problem of the current linearisation (the default solver), warm-started across
  // trust-region trials from its working set.
  detail::DaqpQp daqp_;
  std::vector<int> active_hinges_;  ///< model hinges present in the QP
  /// Forgets the current QP (a new linearisation, new weights, or a failed solve).
  void resetQp() {
    qp_.reset();
    daqp_.release();
  }
  /// DAQP path of solveQp (Config::qp_proxqp false).
  bool solveDaqp(const ConvexModel& model, bool model_changed, const Eigen::VectorXd& lbox_x,
                 const Eigen::VectorXd& ubox_x, Eigen::VectorXd* dz);
};

std::vector<Eigen::Isometry3d> SqpSolver::initialTrajectory(
    const std::vector<Eigen::Isometry3d>& init) const {
  std::vector<Eigen::Isometry3d> traj = init;
  for (auto& T : traj) {
    Eigen::Quaterniond q(T.linear());
    q.normalize();
    const Eigen::Vector3d x = T.translation();
    T = Eigen::Isometry3d::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = x;
  }
  traj.back().translation() = p_.goal_position_map;
  if (p_.goal_orientation_map) traj.back().linear() = p_.goal_orientation_map->normalized().toRotationMatrix();
  for (size_t k = 1; k + 1 < traj.size(); ++k) {
    traj[k].translation() = traj[k].translation().cwiseMax(lower_).cwiseMin(upper_);
  }
  return traj;
}

void SqpSolver::setUpVisibility() {
  frustum_normals_body_.clear();
  if (c_.visibility_coeff <= 0.0 || c_.keep_level || c_.face_floor) return;
  const double deg = M_PI / 180.0;
  const double h = (0.5 * c_.visibility_hfov_deg - c_.visibility_margin_deg) * deg;
  const double v = (0.5 * c_.visibility_vfov_deg - c_.visibility_margin_deg) * deg;
  if (h <= 0.0 || v <= 0.0) return;
  // Camera axes in the body frame (x forward, y left, z up): optical axis a tilted down about
  // body y, image up b, image left l. A side plane through the camera centre at angle h from
  // the axis has the outward normal cos(h) e - sin(h) a for its edge direction e in {b, -b, l, -l}:
  // a direction d is inside iff n . d <= 0.
  const double t = c_.visibility_tilt_deg * deg;
  const Eigen::Vector3d a(std::cos(t), 0.0, -std::sin(t));
  const Eigen::Vector3d b(std::sin(t), 0.0, std::cos(t));
  const Eigen::Vector3d l = Eigen::Vector3d::UnitY();
  frustum_normals_body_ = {std::cos(v) * b - std::sin(v) * a, -std::cos(v) * b - std::sin(v) * a,
                           std::cos(h) * l - std::sin(h) * a, -std::cos(h) * l - std::sin(h) * a};
  max_view_elevation_rad_ = c_.visibility_max_pitch_deg * deg;
}

bool SqpSolver::viewDirection(const std::vector<Eigen::Isometry3d>& traj, int k,
                              Eigen::Vector3d* u, double* length_m, bool* clamped) const {
  const Eigen::Vector3d d = traj[k + 1].translation() - traj[k].translation();
  *length_m = d.norm();
  if (*length_m < 1e-3) return false;
  *u = d / *length_m;
  const double horizontal = std::hypot(u->x(), u->y());
  *clamped = std::atan2(std::abs(u->z()), horizontal) > max_view_elevation_rad_;
  if (*clamped) {
    // Steeper than the vehicle may pitch: look along the steepest allowed elevation, towards
    // the segment's heading (the body's heading for a vertical segment).
    Eigen::Vector2d heading = horizontal > 1e-6 ? Eigen::Vector2d(u->x(), u->y())
                                                : traj[k].linear().col(0).head<2>();
    if (heading.norm() < 1e-6) heading = Eigen::Vector2d::UnitX();
    heading.normalize();
    const double e = max_view_elevation_rad_;
    *u = Eigen::Vector3d(std::cos(e) * heading.x(), std::cos(e) * heading.y(),
                         std::copysign(std::sin(e), d.z()));
  }
  return true;
}

double SqpSolver::topOffset(const Eigen::Matrix3d& R, Eigen::Vector3d* corner_body) const {
  double best = -kInf;
  for (const auto& cb : corners_body_) {
    const double z = R.row(2).dot(cb);
    if (z > best) {
      best = z;
      if (corner_body) *corner_body = cb;
    }
  }
  return best;
}

Evaluation SqpSolver::evaluate(const std::vector<Eigen::Isometry3d>& traj, double reach_m,
                               const Weights* weights, double merit_bound) {
  Evaluation ev;
  const int n = static_cast<int>(traj.size());
  const double weight_rot = c_.length_coeff * c_.rotation_coeff;
  for (int k = 0; k + 1 < n; ++k) {
    const Eigen::Vector3d dx = traj[k + 1].translation() - traj[k].translation();
    ev.length_cost += c_.length_coeff * dx.squaredNorm();
    const Eigen::Vector3d r = logSo3(traj[k].linear().transpose() * traj[k + 1].linear());
    ev.rotation_cost += weight_rot * r.squaredNorm();
  }
  for (int k = 0; k < n; ++k) {
    const double z = traj[k].translation().z();
    if (layout_.pos[k] >= 0) {
      ev.depth_hinge_m += std::max(0.0, z - (p_.surface_z - c_.d_min) + c_.depth_eps_m);
    }
    if (layout_.pos[k] >= 0 || layout_.rot[k] >= 0) {
      ev.surface_violation_m += std::max(0.0, z + topOffset(traj[k].linear(), nullptr) - p_.surface_z);
    }
    if ((c_.keep_level || c_.face_floor) && layout_.rot[k] >= 0) {
      const Eigen::Vector3d up_body_map = traj[k].linear().col(2);
      ev.level_violation += std::abs(up_body_map.x()) + std::abs(up_body_map.y());
    }
    Eigen::Vector3d u;
    double length_m = 0.0;
    bool clamped = false;
    if (!frustum_normals_body_.empty() && layout_.rot[k] >= 0 && k + 1 < n &&
        viewDirection(traj, k, &u, &length_m, &clamped)) {
      const Eigen::Vector3d u_body = traj[k].linear().transpose() * u;
      for (const auto& nj : frustum_normals_body_) {
        ev.visibility_cost += c_.visibility_coeff * std::max(0.0, nj.dot(u_body));
      }
    }
  }
  ev.segment_distances.resize(n - 1);
  if (!p_.swept_distances) return ev;
  // Obstacles beyond this cannot reach d_min within the next trust region, so they are neither
  // hinges now nor useful in the next linearisation (a smaller radius lets the broadphase cull).
  const double query_radius_m = c_.d_min + std::min(c_.collision_margin_m, reach_m);
  for (int k = 0; k + 1 < n; ++k) {
    if (weights && ev.merit(c_, *weights) >= merit_bound) {
      ev.collision_hinge_m = kInf;
      ev.max_collision_hinge_m = kInf;
      return ev;
    }
    ++distance_queries_;
    auto& out = ev.segment_distances[k];
    const auto tq = Clock::now();
    const std::vector<DistanceResult> found = p_.swept_distances(traj[k], traj[k + 1], query_radius_m);
    distance_ms_ += msSince(tq);
    for (const auto& d : found) {
      if (!std::isfinite(d.distance_m) || !d.normal_map.allFinite() || d.obstacle_index < 0)
        continue;
      if (d.distance_m >= query_radius_m) continue;
      out.push_back(d);
      ev.min_distance_m = std::min(ev.min_distance_m, d.distance_m);
      const double hinge = std::max(0.0, c_.d_min - d.distance_m);
      ev.collision_hinge_m += hinge;
      ev.max_collision_hinge_m = std::max(ev.max_collision_hinge_m, hinge);
    }
  }
  return ev;
}

ConvexModel SqpSolver::convexify(const std::vector<Eigen::Isometry3d>& traj, const Evaluation& ev,
                                 const Weights& w) const {
  const int n = static_cast<int>(traj.size());
  const int nv = layout_.num_vars;
  ConvexModel m;
  m.H = Eigen::MatrixXd::Zero(nv, nv);
  m.g = Eigen::VectorXd::Zero(nv);
  m.max_hinge_weight = std::max({w.obstacle, w.mu, c_.depth_coeff,
                                 frustum_normals_body_.empty() ? 0.0 : c_.visibility_coeff});

  // Quadratic sum weight * |r0 + sum_j J_j dz_j|^2 for one residual with blocks at offsets:
  // exact gradient 2 weight J^T r0; Hessian 2 weight J^T J, or, with hessian_signs, the one of
  // J_j = sign_j I (see the rotation cost below).
  auto addSquared = [&](double weight, const Eigen::Vector3d& r0,
                        const std::vector<std::pair<int, Eigen::Matrix3d>>& blocks,
                        const double* hessian_signs = nullptr) {
    m.constant += weight * r0.squaredNorm();
    for (size_t i = 0; i < blocks.size(); ++i) {
      const auto& [oi, Ji] = blocks[i];
      m.g.segment<3>(oi) += 2.0 * weight * Ji.transpose() * r0;
      for (size_t j = 0; j < blocks.size(); ++j) {
        const auto& [oj, Jj] = blocks[j];
        if (hessian_signs) {
          m.H.block<3, 3>(oi, oj).diagonal().array() +=
              2.0 * weight * hessian_signs[i] * hessian_signs[j];
        } else {
          m.H.block<3, 3>(oi, oj) += 2.0 * weight * Ji.transpose() * Jj;
        }
      }
    }
  };

  const double weight_rot = c_.length_coeff * c_.rotation_coeff;
  for (int k = 0; k + 1 < n; ++k) {
    // Length: x_{k+1} - x_k, exact (linear in the position variables).
    std::vector<std::pair<int, Eigen::Matrix3d>> blocks;
    if (layout_.pos[k + 1] >= 0) blocks.emplace_back(layout_.pos[k + 1], Eigen::Matrix3d::Identity());
    if (layout_.pos[k] >= 0) blocks.emplace_back(layout_.pos[k], -Eigen::Matrix3d::Identity());
    addSquared(c_.length_coeff, traj[k + 1].translation() - traj[k].translation(), blocks);

    // Rotation: Log(Exp(-w_k) Exp(r) Exp(w_{k+1})) ~= r + Jr^-1(r) w_{k+1} - Jr^-1(r)^T w_k.
    // Exact gradient; the Hessian takes Jr^-1 ~= I (the Laplacian of the rotation increments,
    // exact at r = 0; consecutive attitudes differ by a few tenths of a rad), so that H is the
    // same at every linearisation and DAQP keeps its factorisation (DaqpQp::setup). Checked
    // with `scripts/plan SCENE --runs 11 --verbose`: the SQP iterations per plan stay about
    // the same on the bundled scenes.
    const Eigen::Vector3d r = logSo3(traj[k].linear().transpose() * traj[k + 1].linear());
    const Eigen::Matrix3d Jinv = rightJacobianInverse(r);
    blocks.clear();
    double signs[2];
    if (layout_.rot[k + 1] >= 0) {
      signs[blocks.size()] = 1.0;
      blocks.emplace_back(layout_.rot[k + 1], Jinv);
    }
    if (layout_.rot[k] >= 0) {
      signs[blocks.size()] = -1.0;
      blocks.emplace_back(layout_.rot[k], -Jinv.transpose());
    }
    addSquared(weight_rot, r, blocks, signs);

    // Collision hinge max(0, d_min - d) with d linearised at the swept-volume witness:
    // the witness moves with the body pose at parameter t, approximated as (1-t) of the motion
    // of waypoint k plus t of waypoint k+1 (exact for positions; for rotations the same body
    // point p_local is rotated at both ends: dp/domega_k = -R_k [p_local]x).
    for (const auto& d : ev.segment_distances[k]) {
      Hinge h;
      h.a = c_.d_min - d.distance_m;
      h.weight = w.obstacle;
      const Eigen::Vector3d nrm = d.normal_map.normalized();
      const double t = std::clamp(d.t, 0.0, 1.0);
      const std::pair<int, double> ends[2] = {{k, 1.0 - t}, {k + 1, t}};
      for (const auto& [wp, s] : ends) {
        if (s <= 0.0) continue;
        if (layout_.pos[wp] >= 0) {
          for (int i = 0; i < 3; ++i) h.coeffs.emplace_back(layout_.pos[wp] + i, -s * nrm[i]);
        }
        if (layout_.rot[wp] >= 0) {
          const Eigen::Vector3d grad = d.point_body_local.cross(traj[wp].linear().transpose() * nrm);
          for (int i = 0; i < 3; ++i) h.coeffs.emplace_back(layout_.rot[wp] + i, -s * grad[i]);
        }
      }
      if (!h.coeffs.empty()) m.hinges.push_back(std::move(h));
    }
  }

  for (int k = 0; k < n; ++k) {
    const double z = traj[k].translation().z();
    const int ip = layout_.pos[k];
    const int ir = layout_.rot[k];
    // Depth cost of paper eq. 1: depth_coeff * max(0, z - (surface - d_min) + eps), exact.
    if (ip >= 0) {
      Hinge h;
      h.a = z - (p_.surface_z - c_.d_min) + c_.depth_eps_m;
      h.coeffs.emplace_back(ip + 2, 1.0);
      h.weight = c_.depth_coeff;
      m.hinges.push_back(std::move(h));
    }
    // Body top below the surface: z + max_c (R c)_z <= surface_z, linear in z, linearised in
    // omega at the highest corner: d (R Exp(w) c)_z / dw = c x (R^T e_z).
    if (ip >= 0 || ir >= 0) {
      Eigen::Vector3d corner = Eigen::Vector3d::Zero();
      Hinge h;
      h.a = z + topOffset(traj[k].linear(), &corner) - p_.surface_z;
      if (ip >= 0) h.coeffs.emplace_back(ip + 2, 1.0);
      if (ir >= 0) {
        const Eigen::Vector3d grad = corner.cross(traj[k].linear().row(2).transpose());
        for (int i = 0; i < 3; ++i) h.coeffs.emplace_back(ir + i, grad[i]);
      }
      h.weight = w.mu;
      m.hinges.push_back(std::move(h));
    }
    // keep_level / face_floor: the body z axis R e_z has zero x and y components (roll = pitch
    // = 0, or upside down for face_floor): |v_i + J_i w| as two hinges, J = -R [e_z]x.
    if ((c_.keep_level || c_.face_floor) && ir >= 0) {
      const Eigen::Vector3d v = traj[k].linear().col(2);
      const Eigen::Matrix3d J = -traj[k].linear() * skew(Eigen::Vector3d::UnitZ());
      for (int row = 0; row < 2; ++row) {
        for (double sign : {1.0, -1.0}) {
          Hinge h;
          h.a = sign * v[row];
          for (int i = 0; i < 3; ++i) h.coeffs.emplace_back(ir + i, sign * J(row, i));
          h.weight = w.mu;
          m.hinges.push_back(std::move(h));
        }
      }
    }
    // Visibility (AquaVis): visibility_coeff * max(0, (R_k n_j) . u_k) per frustum plane j,
    // linearised in omega_k (d/dw (R Exp(w) n) . u = (n x R^T u) . w) and, unless the elevation
    // was clamped, in both ends' positions (du = (I - u u^T) / L (dp_{k+1} - dp_k)).
    Eigen::Vector3d u;
    double length_m = 0.0;
    bool clamped = false;
    if (!frustum_normals_body_.empty() && ir >= 0 && k + 1 < n &&
        viewDirection(traj, k, &u, &length_m, &clamped)) {
      const Eigen::Matrix3d& R = traj[k].linear();
      const Eigen::Vector3d u_body = R.transpose() * u;
      const Eigen::Matrix3d P = (Eigen::Matrix3d::Identity() - u * u.transpose()) / length_m;
      for (const auto& nj : frustum_normals_body_) {
        Hinge h;
        h.a = nj.dot(u_body);
        h.weight = c_.visibility_coeff;
        const Eigen::Vector3d grad_rot = nj.cross(u_body);
        for (int i = 0; i < 3; ++i) h.coeffs.emplace_back(ir + i, grad_rot[i]);
        if (!clamped) {
          const Eigen::Vector3d grad_pos = P * (R * nj);
          if (layout_.pos[k + 1] >= 0) {
            for (int i = 0; i < 3; ++i) h.coeffs.emplace_back(layout_.pos[k + 1] + i, grad_pos[i]);
          }
          if (ip >= 0) {
            for (int i = 0; i < 3; ++i) h.coeffs.emplace_back(ip + i, -grad_pos[i]);
          }
        }
        m.hinges.push_back(std::move(h));
      }
    }
  }
  return m;
}

bool SqpSolver::solveQp(const std::vector<Eigen::Isometry3d>& traj, const ConvexModel& model,
                        bool model_changed, double box_m, double box_rad, Eigen::VectorXd* dz) {
  namespace pq = proxsuite::proxqp;
  const int nv = layout_.num_vars;

  // Trust box intersected with the bounds (positions), +-box_rad (rotations).
  Eigen::VectorXd lbox_x = Eigen::VectorXd::Zero(nv), ubox_x = Eigen::VectorXd::Zero(nv);
  const int n = static_cast<int>(traj.size());
  for (int k = 0; k < n; ++k) {
    if (layout_.pos[k] >= 0) {
      const Eigen::Vector3d x = traj[k].translation();
      for (int i = 0; i < 3; ++i) {
        // x is inside the bounds (clamped), so lo <= 0 <= hi up to rounding: dz = 0 feasible.
        lbox_x[layout_.pos[k] + i] = std::min(std::max(-box_m, lower_[i] - x[i]), 0.0);
        ubox_x[layout_.pos[k] + i] = std::max(std::min(box_m, upper_[i] - x[i]), 0.0);
      }
    }
    if (layout_.rot[k] >= 0) {
      lbox_x.segment<3>(layout_.rot[k]).setConstant(-box_rad);
      ubox_x.segment<3>(layout_.rot[k]).setConstant(box_rad);
    }
  }
  // Within the trust box a hinge's argument is at most a + reach, reach = sum |c_j| |box_j|.
  auto reachOf = [&](const Hinge& h) {
    double reach = 0.0;
    for (const auto& [j, cj] : h.coeffs) reach += std::abs(cj) * std::max(-lbox_x[j], ubox_x[j]);
    return reach;
  };
  if (model_changed || !qp_) {
    // Hinges that cannot become positive inside the box are exactly zero there: leave them out
    // (most depth / surface hinges and distant obstacles), which keeps the QP small. The box only
    // shrinks until the next linearisation, so the set stays valid for the re-solves.
    active_hinges_.clear();
    for (int i = 0; i < static_cast<int>(model.hinges.size()); ++i) {
      if (model.hinges[i].a + reachOf(model.hinges[i]) > 0.0) active_hinges_.push_back(i);
    }
  }
  // DAQP factorises densely (time ~ n^3): long paths go to ProxQP's sparse backend.
  if (!c_.qp_proxqp && nv <= c_.qp_daqp_max_variables) {
    if (solveDaqp(model, model_changed, lbox_x, ubox_x, dz)) return true;
    // DAQP refused (e.g. cycling or its iteration limit): this QP goes to ProxQP instead.
    ++qp_fallbacks_;
    if (debugEnabled("qp"))
      logPrintf(LogLevel::Debug, "qp", "daqp exit %d: ProxQP fallback\n", daqp_.exitflag());
    daqp_.release();
    model_changed = true;
  }
  const int nh = static_cast<int>(active_hinges_.size());
  const int dim = nv + nh;    // [dz, one slack per active hinge]
  const int n_in = nh + dim;  // hinge rows, then the trust box / bounds as identity rows
  Eigen::VectorXd lbox = Eigen::VectorXd::Zero(dim), ubox = Eigen::VectorXd::Zero(dim);
  lbox.head(nv) = lbox_x;
  ubox.head(nv) = ubox_x;
  // Finite, tight bounds (ProxQP's equilibration and infeasibility detection dislike huge ones).
  Eigen::VectorXd l(n_in), u(n_in);
  for (int i = 0; i < nh; ++i) {
    const Hinge& h = model.hinges[active_hinges_[i]];
    const double reach = reachOf(h);
    const double s_max = std::max(0.0, h.a + reach) + 1.0;
    ubox[nv + i] = s_max;
    // a + c^T dz <= s  <=>  c^T dz - s <= -a
    l[i] = -reach - s_max - 1.0;
    u[i] = -h.a;
  }
  l.tail(dim) = lbox;
  u.tail(dim) = ubox;

  if (model_changed || !qp_) {
    // New linearisation: new sparsity pattern, so a new sparse ProxQP problem, warm-started at
    // the feasible point dz = 0 with the slacks at their hinge values.
    // The objective is scaled to O(1) entries (this does not change the minimiser): ProxQP
    // converges much faster on well-scaled problems.
    const double scale = qpScale(model);
    std::vector<Eigen::Triplet<double>> h_trip, c_trip;
    for (int r = 0; r < nv; ++r) {
      for (int c = 0; c < nv; ++c) {
        if (model.H(r, c) != 0.0) h_trip.emplace_back(r, c, model.H(r, c) / scale);
      }
    }
    Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
    g.head(nv) = model.g / scale;
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(dim);
    for (int i = 0; i < nh; ++i) {
      const Hinge& h = model.hinges[active_hinges_[i]];
      for (const auto& [j, cj] : h.coeffs) c_trip.emplace_back(i, j, cj);
      c_trip.emplace_back(i, nv + i, -1.0);
      g[nv + i] = h.weight / scale;
      x0[nv + i] = std::max(0.0, h.a);
    }
    for (int j = 0; j < dim; ++j) c_trip.emplace_back(nh + j, j, 1.0);
    Eigen::SparseMatrix<double> H(dim, dim), C(n_in, dim);
    H.setFromTriplets(h_trip.begin(), h_trip.end());  // duplicates are summed
    C.setFromTriplets(c_trip.begin(), c_trip.end());
    qp_ = std::make_unique<pq::sparse::QP<double, int>>(dim, 0, n_in);
    qp_->settings.eps_abs = 1e-6;
    qp_->settings.eps_rel = 0.0;
    qp_->settings.max_iter = 300;
    qp_->settings.verbose = false;
    qp_->init(H, g, proxsuite::nullopt, proxsuite::nullopt, C, l, u);
    Eigen::VectorXd z0 = Eigen::VectorXd::Zero(n_in);
    qp_->solve(x0, proxsuite::nullopt, z0);
  } else {
    // Same linearisation, new trust box: warm start from the previous solution and duals.
    qp_->settings.initial_guess = pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
    qp_->update(proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt,
                proxsuite::nullopt, l, u, false);
    qp_->solve();
  }
  ++qp_solves_;
  const auto status = qp_->results.info.status;
  if (debugEnabled("qp")) {
    logPrintf(LogLevel::Debug, "qp", "qp dim %d n_in %d status %d iter %d\n", dim, n_in,
                 static_cast<int>(status), static_cast<int>(qp_->results.info.iter));
  }
  // Any finite answer is usable: the step is judged by the exact model value and the ratio test
  // (ProxQP's infeasibility detection can misfire on these always-feasible LP-like problems).
  if (status == pq::QPSolverOutput::PROXQP_NOT_RUN) return false;
  if (!qp_->results.x.allFinite()) return false;
  *dz = qp_->results.x.head(nv).cwiseMax(lbox.head(nv)).cwiseMin(ubox.head(nv));
  return true;
}

bool SqpSolver::solveDaqp(const ConvexModel& model, bool model_changed,
                          const Eigen::VectorXd& lbox_x, const Eigen::VectorXd& ubox_x,
                          Eigen::VectorXd* dz) {
  const int nv = layout_.num_vars;
  const int nh = static_cast<int>(active_hinges_.size());
  if (model_changed || !daqp_.ready()) {
    // min 0.5 dz^T H dz + g^T dz + sum_i w_i max(0, a_i + c_i^T dz) within the box: each hinge is
    // a soft row c_i^T dz <= -a_i whose violation DAQP prices at w_i (the l1 penalty, without
    // slack variables). Scaled to O(1) entries as for ProxQP; the minimiser is unchanged.
    const double scale = qpScale(model);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nh, nv);
    Eigen::VectorXd b(nh), w(nh);
    for (int i = 0; i < nh; ++i) {
      const Hinge& h = model.hinges[active_hinges_[i]];
      for (const auto& [j, cj] : h.coeffs) A(i, j) += cj;
      b[i] = -h.a;
      w[i] = h.weight / scale;
    }
    const auto t_setup = Clock::now();
    const bool setup_ok = daqp_.setup(model.H / scale, model.g / scale, lbox_x, ubox_x, A, b, w,
                                      c_.qp_soft_rho, c_.qp_daqp_max_iterations);
    dbg_setup_ms_ = msSince(t_setup);
    if (!setup_ok) {
      if (debugEnabled("qp"))
        logPrintf(LogLevel::Debug, "qp", "daqp setup failed: exit %d\n", daqp_.exitflag());
      return false;
    }
  } else if (!daqp_.updateBox(lbox_x, ubox_x)) {
    return false;
  }
  const auto t_solve = Clock::now();
  const bool ok = daqp_.solve();
  const double dbg_solve_ms = msSince(t_solve);
  if (debugEnabled("qp")) {
    logPrintf(LogLevel::Debug, "qp",
              "daqp dim %d rows %d exit %d iter %d setup %.3f solve %.3f reused %d\n",
                 nv, nh, daqp_.exitflag(), daqp_.iterations(), dbg_setup_ms_, dbg_solve_ms,
                 daqp_.reused_setups());
  }
  if (!ok) return false;  // not counted: the caller hands this QP to ProxQP
  ++qp_solves_;
  *dz = daqp_.x().cwiseMax(lbox_x).cwiseMin(ubox_x);
  return true;
}

std::vector<Eigen::Isometry3d> SqpSolver::applyStep(const std::vector<Eigen::Isometry3d>& traj,
                                                    const Eigen::VectorXd& dz) const {
  std::vector<Eigen::Isometry3d> out = traj;
  for (size_t k = 0; k < traj.size(); ++k) {
    if (layout_.pos[k] >= 0) out[k].translation() += dz.segment<3>(layout_.pos[k]);
    if (layout_.rot[k] >= 0) {
      Eigen::Quaterniond q(traj[k].linear() * expSo3(dz.segment<3>(layout_.rot[k])));
      out[k].linear() = q.normalized().toRotationMatrix();
    }
  }
  return out;
}

OptimizerResult SqpSolver::run() {
  OptimizerResult result;
  t0_ = Clock::now();
  const int n = static_cast<int>(p_.initial_map.size());
  if (n < 2) {
    result.code = OptStatus::QpFailure;
    result.status = toString(result.code);
    result.waypoints_map = p_.initial_map;
    return result;
  }
  layout_ = makeLayout(n, !p_.goal_orientation_map.has_value());
  SqpIterate it;
  it.traj = initialTrajectory(p_.initial_map);

  it.w = Weights{c_.obstacle_coeff, c_.initial_merit_coeff};
  const int skip = std::clamp(p_.skip_penalty_rounds, 0, std::max(0, c_.max_merit_coeff_increases));
  for (int i = 0; i < skip; ++i) {
    it.w.obstacle *= c_.merit_coeff_increase_ratio;
    it.w.mu *= c_.merit_coeff_increase_ratio;
  }
  chooseInitialisation(n, &it, &result);
  it.box_m = c_.trust_box_size_m;
  it.box_rad = c_.trust_box_size_rad;
  it.round = skip;
  result.merit_history.push_back(it.ev.merit(c_, it.w));
  result.penalty_round_of_merit.push_back(it.round);

  int rounds_without_step = 0;
  while (!it.status) {
    const size_t accepted_before = result.merit_history.size();
    penaltyRound(&it, &result);
    if (it.status) break;
    it.status = roundEndStatus(it, result.merit_history.size() == accepted_before,
                               &rounds_without_step);
    if (it.status) break;
    increasePenalty(&it, &result);
  }
  finish(n, skip, &it, &result);
  return result;
}

void SqpSolver::chooseInitialisation(int n, SqpIterate* it, OptimizerResult* result) {
  const double reach0_m = reachOfBox(c_.trust_box_size_m, c_.trust_box_size_rad);
  it->ev = evaluate(it->traj, reach0_m);
  // Multiple initialisations: start from the one of lowest merit. The hinges only need the
  // obstacles within d_min (reach 0), and an evaluation stops once it exceeds the best merit;
  // the chosen one is evaluated again out to the trust region's reach for its linearisation.
  double best_merit = it->ev.merit(c_, it->w);
  for (size_t i = 0; i < p_.alternative_initial_map.size(); ++i) {
    if (static_cast<int>(p_.alternative_initial_map[i].size()) != n) continue;
    std::vector<Eigen::Isometry3d> alt = initialTrajectory(p_.alternative_initial_map[i]);
    alt.front() = it->traj.front();
    const double merit = evaluate(alt, 0.0, &it->w, best_merit).merit(c_, it->w);
    if (merit < best_merit) {
      best_merit = merit;
      it->traj = std::move(alt);
      result->initialisation = static_cast<int>(i) + 1;
    }
  }
  if (result->initialisation > 0) it->ev = evaluate(it->traj, reach0_m);
}

void SqpSolver::penaltyRound(SqpIterate* it, OptimizerResult* result) {
  while (true) {
    if (layout_.num_vars == 0) return;  // nothing to optimise: converged
    if (it->iterations >= c_.max_iterations) {
      it->status = OptStatus::IterationLimit;
      return;
    }
    if (timeUp()) {
      it->status = OptStatus::TimeLimit;
      return;
    }
    ++it->iterations;
    const ConvexModel model = convexify(it->traj, it->ev, it->w);
    if (trustRegionStep(model, it, result) || it->status) return;
  }
}

bool SqpSolver::trustRegionStep(const ConvexModel& model, SqpIterate* it,
                                OptimizerResult* result) {
  const double merit_old = it->ev.merit(c_, it->w);
  const double min_box_m = c_.trust_box_size_m * c_.min_trust_box_ratio;
  bool model_changed = true;
  while (true) {  // trust-region trials
    Eigen::VectorXd dz;
    const auto tq = Clock::now();
    const bool qp_ok = solveQp(it->traj, model, model_changed, it->box_m, it->box_rad, &dz);
    qp_ms_ += msSince(tq);
    if (!qp_ok) {
      it->box_m *= c_.trust_shrink_ratio;
      it->box_rad *= c_.trust_shrink_ratio;
      model_changed = true;
      resetQp();  // re-initialise the solver on failure
      if (it->box_m < min_box_m) return true;
      continue;
    }
    model_changed = false;
    const double model_new = model.value(dz);
    const double approx_improve = merit_old - model_new;
    if (approx_improve < c_.min_approx_improve ||
        approx_improve < c_.min_approx_improve_frac * std::abs(merit_old)) {
      return true;  // the convex model predicts no useful progress
    }
    std::vector<Eigen::Isometry3d> candidate = applyStep(it->traj, dz);
    Evaluation ev_new = evaluate(candidate, reachOfBox(it->box_m, it->box_rad));
    const double exact_improve = merit_old - ev_new.merit(c_, it->w);
    const double ratio = exact_improve / approx_improve;
    if (debugEnabled("sqp")) {
      logPrintf(LogLevel::Debug, "sqp",
                   "round %d iter %d box %.4f merit %.4f approx %.4f exact %.4f ratio %.3f "
                   "hinge %.4f max %.4f viol %.4f hinges %zu\n",
                   it->round, it->iterations, it->box_m, merit_old, approx_improve, exact_improve,
                   ratio, ev_new.collision_hinge_m, ev_new.max_collision_hinge_m,
                   ev_new.violation(), active_hinges_.size());
    }
    if (ratio < c_.improve_ratio_threshold) {
      it->box_m *= c_.trust_shrink_ratio;
      it->box_rad *= c_.trust_shrink_ratio;
      if (it->box_m < min_box_m) return true;  // trust region collapsed
      if (timeUp()) {
        it->status = OptStatus::TimeLimit;
        return false;
      }
      continue;
    }
    it->traj = std::move(candidate);
    it->ev = std::move(ev_new);
    it->box_m = std::min(it->box_m * c_.trust_expand_ratio, 10.0 * c_.trust_box_size_m);
    it->box_rad = std::min(it->box_rad * c_.trust_expand_ratio, 10.0 * c_.trust_box_size_rad);
    result->merit_history.push_back(it->ev.merit(c_, it->w));
    result->penalty_round_of_merit.push_back(it->round);
    if (it->ev.max_collision_hinge_m - c_.d_min > p_.abandon_penetration_m) {
      it->status = OptStatus::StuckInCollision;
      result->abandoned_deep = true;
    }
    return false;
  }
}

std::optional<OptStatus> SqpSolver::roundEndStatus(const SqpIterate& it, bool no_step,
                                                   int* rounds_without_step) const {
  if (it.ev.violation() <= c_.cnt_tolerance &&
      it.ev.max_collision_hinge_m <= kCollisionToleranceM) {
    return OptStatus::Converged;
  }
  if (it.round >= c_.max_merit_coeff_increases) return OptStatus::ConstraintsViolated;
  if (it.ev.max_collision_hinge_m > p_.abandon_hinge_m) return OptStatus::StuckInCollision;
  // Two penalty rounds in a row without a single accepted step: the linearisation gives no
  // descent direction at any weight (e.g. a body straddling a wall), more rounds only rescale.
  *rounds_without_step = no_step ? *rounds_without_step + 1 : 0;
  if (*rounds_without_step >= 2) return OptStatus::ConstraintsViolated;
  return std::nullopt;
}

void SqpSolver::increasePenalty(SqpIterate* it, OptimizerResult* result) {
  // Penalty increase (Trajopt): both the constraint penalty and the collision hinge weight,
  // so that the l1 penalty becomes exact and the hinge is driven to zero where possible.
  ++it->round;
  it->w.mu *= c_.merit_coeff_increase_ratio;
  it->w.obstacle *= c_.merit_coeff_increase_ratio;
  // Trajopt keeps the trust region here; a region shrunk by the last round's rejected steps
  // would make the new round crawl, so it is reopened to at least a tenth of the initial one.
  it->box_m = std::max(it->box_m, 0.1 * c_.trust_box_size_m);
  it->box_rad = std::max(it->box_rad, 0.1 * c_.trust_box_size_rad);
  resetQp();  // weights changed the problem scale: re-initialise the QP
  result->merit_history.push_back(it->ev.merit(c_, it->w));
  result->penalty_round_of_merit.push_back(it->round);
}

void SqpSolver::finish(int n, int skip, SqpIterate* it, OptimizerResult* result) const {
  const Evaluation& ev = it->ev;
  result->code = it->status.value_or(OptStatus::ConstraintsViolated);
  result->status = toString(result->code);
  result->converged = result->code == OptStatus::Converged;
  result->iterations = it->iterations;
  result->qp_solves = qp_solves_;
  result->qp_fallbacks = qp_fallbacks_;
  result->distance_queries = distance_queries_;
  result->penalty_rounds = it->round - skip + 1;
  result->merit = ev.merit(c_, it->w);
  result->cost = ev.cost(c_, it->w);
  result->collision_hinge_m = ev.collision_hinge_m;
  result->constraint_violation = ev.violation();
  result->min_swept_distance_m = ev.min_distance_m;
  result->waypoint_collision_cost.assign(n, 0.0);
  for (int k = 0; k + 1 < n; ++k) {
    double hinge = 0.0;
    for (const auto& d : ev.segment_distances[k]) hinge += std::max(0.0, c_.d_min - d.distance_m);
    result->waypoint_collision_cost[k] += 0.5 * hinge;
    result->waypoint_collision_cost[k + 1] += 0.5 * hinge;
  }
  result->waypoints_map = std::move(it->traj);
  result->time_ms = msSince(t0_);
  result->distance_ms = distance_ms_;
  result->qp_ms = qp_ms_;
}

}  // namespace

TrajectoryOptimizer::TrajectoryOptimizer(const PlannerConfig& config) : config_(config) {}

OptimizerResult TrajectoryOptimizer::optimize(const OptimizerProblem& problem) const {
  try {
    SqpSolver solver(config_, problem);
    return solver.run();
  } catch (const std::exception& e) {
    OptimizerResult r;
    r.code = OptStatus::QpFailure;
    r.status = std::string("qp failure: ") + e.what();
    r.waypoints_map = problem.initial_map;
    return r;
  }
}

int waypointCount(double length_m, const PlannerConfig& config) {
  const double spacing = config.waypoint_spacing_m > 0 ? config.waypoint_spacing_m : 1.5;
  double n = std::isfinite(length_m) ? std::ceil(std::max(0.0, length_m) / spacing - 1e-9) + 1 : 2;
  n = std::clamp(n, static_cast<double>(std::max(2, config.min_waypoints)),
                 static_cast<double>(std::max({2, config.min_waypoints, config.max_waypoints})));
  return static_cast<int>(n);
}

std::vector<Eigen::Isometry3d> straightLineTrajectory(
    const Eigen::Isometry3d& start_map, const Eigen::Vector3d& goal_position_map,
    const std::optional<Eigen::Quaterniond>& goal_orientation_map, int num_waypoints) {
  const int n = std::max(2, num_waypoints);
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(start_map.linear()).normalized();
  const Eigen::Quaterniond q1 = goal_orientation_map ? goal_orientation_map->normalized() : q0;
  std::vector<Eigen::Isometry3d> out;
  for (int k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / (n - 1);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q0.slerp(s, q1).toRotationMatrix();
    T.translation() = (1.0 - s) * start_map.translation() + s * goal_position_map;
    out.push_back(T);
  }
  return out;
}

std::vector<std::vector<Eigen::Isometry3d>> bulgedTrajectories(
    const std::vector<Eigen::Isometry3d>& line_map, double amplitude_m, int directions) {
  std::vector<std::vector<Eigen::Isometry3d>> out;
  const int n = static_cast<int>(line_map.size());
  if (n < 3 || !(amplitude_m > 0.0) || !std::isfinite(amplitude_m) || directions < 4) return out;
  const Eigen::Vector3d along = line_map.back().translation() - line_map.front().translation();
  if (!(along.norm() > 1e-9)) return out;
  const Eigen::Vector3d dir = along.normalized();
  Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(dir);
  if (left.norm() < 1e-6) left = Eigen::Vector3d::UnitX();
  left.normalize();
  const Eigen::Vector3d up = dir.cross(left).normalized();
  std::vector<Eigen::Vector3d> offsets = {left, -left, up, -up};
  if (directions >= 8) {
    for (const double a : {1.0, -1.0}) {
      for (const double b : {1.0, -1.0}) offsets.push_back((a * left + b * up).normalized());
    }
  }
  for (const Eigen::Vector3d& u : offsets) {
    std::vector<Eigen::Isometry3d> traj = line_map;
    for (int k = 1; k + 1 < n; ++k) {
      const double s = static_cast<double>(k) / (n - 1);
      traj[k].translation() += amplitude_m * std::sin(M_PI * s) * u;
    }
    out.push_back(std::move(traj));
  }
  return out;
}

std::vector<Eigen::Isometry3d> resamplePath(const std::vector<Eigen::Isometry3d>& path_map,
                                            int num_waypoints) {
  if (path_map.size() < 2 || num_waypoints < 2) return path_map;
  std::vector<double> s(path_map.size(), 0.0);
  for (size_t i = 1; i < path_map.size(); ++i) {
    s[i] = s[i - 1] + (path_map[i].translation() - path_map[i - 1].translation()).norm();
  }
  const bool by_index = s.back() < 1e-9;
  if (by_index) {
    for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<double>(i);
  }
  std::vector<Eigen::Isometry3d> out;
  size_t seg = 0;
  for (int k = 0; k < num_waypoints; ++k) {
    const double target = s.back() * k / (num_waypoints - 1);
    while (seg + 2 < path_map.size() && s[seg + 1] < target) ++seg;
    const double len = s[seg + 1] - s[seg];
    const double u = len > 1e-12 ? std::clamp((target - s[seg]) / len, 0.0, 1.0) : 0.0;
    const Eigen::Quaterniond q0(path_map[seg].linear());
    const Eigen::Quaterniond q1(path_map[seg + 1].linear());
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q0.normalized().slerp(u, q1.normalized()).toRotationMatrix();
    T.translation() = (1.0 - u) * path_map[seg].translation() + u * path_map[seg + 1].translation();
    out.push_back(T);
  }
  out.front() = path_map.front();
  out.back() = path_map.back();
  return out;
}

const char* toString(OptStatus status) {
  switch (status) {
    case OptStatus::Converged: return "converged";
    case OptStatus::ConstraintsViolated: return "constraints violated";
    case OptStatus::StuckInCollision: return "stuck in collision";
    case OptStatus::IterationLimit: return "iteration limit";
    case OptStatus::TimeLimit: return "time limit";
    case OptStatus::QpFailure: return "qp failure";
  }
  return "unknown";
}

}  // namespace aquanav
