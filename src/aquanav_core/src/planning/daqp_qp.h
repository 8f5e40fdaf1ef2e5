// Thin RAII wrapper around DAQP (Arnström, Bemporad, Axehill, "A dual active-set solver for
// embedded quadratic programming using recursive LDL^T updates", IEEE TAC 2022), the QP solver
// of the trajectory optimiser's convex subproblems. Internal to aquanav_planning.
//
//   min 0.5 x^T H x + f^T x   s.t.  lb <= x <= ub  (hard)
//                                   a_i^T x <= b_i  (soft: violation s costs w_i s + s^2/(2 rho))
//
// The soft rows are Trajopt's l1 penalties (Schulman et al. 2013, eq. 11) without slack variables:
// DAQP prices a row's violation linearly with weight w_i, plus a vanishing quadratic term.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace aquanav {
namespace detail {

class DaqpQp {
 public:
  DaqpQp();
  ~DaqpQp();
  DaqpQp(const DaqpQp&) = delete;
  DaqpQp& operator=(const DaqpQp&) = delete;

  /// Sets up a new problem. H (n x n, symmetric positive semidefinite), f (n), box bounds
  /// lb/ub (n), soft rows A (m x n) with upper bounds b (m) and linear weights w (m, > 0).
  /// rho_soft: reciprocal quadratic weight of the soft rows; max_iterations: active-set
  /// iterations before solve() gives up (DAQP exit flag -4).
  /// Returns false (with the DAQP exit flag in exitflag()) if the set-up fails.
  /// When a problem is set up with the same H (bitwise), dimension and rho_soft, and at most as
  /// many rows as it has room for, only the rows, f and bounds are replaced
  /// (daqp_update_ldp without DAQP_UPDATE_Rinv): the factorisation and R^-1, the bulk of a
  /// set-up, are kept. Room is left for twice the rows of a full set-up (zero rows with
  /// infinite bounds, which DAQP skips).
  bool setup(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::VectorXd& lb,
             const Eigen::VectorXd& ub, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
             const Eigen::VectorXd& w, double rho_soft, int max_iterations = 1000);
  /// New box bounds for the problem set up last, warm-started from the last working set.
  bool updateBox(const Eigen::VectorXd& lb, const Eigen::VectorXd& ub);
  /// Solves; true when DAQP reports an optimum (hard or with soft rows violated).
  bool solve();

  const Eigen::VectorXd& x() const { return x_; }
  int exitflag() const { return exitflag_; }
  int iterations() const { return iterations_; }
  /// Set-ups that kept the factorisation of the one before (since construction).
  int reused_setups() const { return reused_setups_; }
  bool ready() const { return ready_; }
  /// Frees the problem; ready() is false until the next setup().
  void release();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Eigen::VectorXd x_;
  int exitflag_ = 0;
  int iterations_ = 0;
  int reused_setups_ = 0;
  bool ready_ = false;
  /// Fills the rows, f and bounds of the problem arrays (rows beyond A's are zero and
  /// unbounded).
  void fillRows(const Eigen::VectorXd& f, const Eigen::VectorXd& lb, const Eigen::VectorXd& ub,
                const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& w);
};

}  // namespace detail
}  // namespace aquanav
