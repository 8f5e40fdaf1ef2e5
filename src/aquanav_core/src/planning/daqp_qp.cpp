#include "daqp_qp.h"

extern "C" {
#include <api.h>
#include <constants.h>
#include <utils.h>
}

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace aquanav {
namespace detail {

struct DaqpQp::Impl {
  DAQPWorkspace* work = nullptr;
  // Owned here, not by DAQP: its set-up, when it fails, drops a caller's settings pointer
  // without freeing it, and free_daqp_workspace frees whatever settings it still points to.
  DAQPSettings settings{};
  DAQPProblem qp{};
  // Row-major storage the DAQPProblem points into (DAQP keeps the pointers).
  std::vector<double> H, f, A, bupper, blower, lam;
  std::vector<int> sense;
  std::vector<double> rho_u, w_u;
  // The Hessian and soft-row weight of the last full set-up (the reuse test of setup()).
  Eigen::MatrixXd H_dense;
  double rho_soft = 0.0;
};

DaqpQp::DaqpQp() : impl_(std::make_unique<Impl>()) {}

DaqpQp::~DaqpQp() { release(); }

void DaqpQp::release() {
  if (impl_->work) {
    impl_->work->settings = nullptr;  // ours (Impl::settings)
    free_daqp_workspace(impl_->work);
    free_daqp_ldp(impl_->work);
    std::free(impl_->work);
    impl_->work = nullptr;
  }
  ready_ = false;
}

void DaqpQp::fillRows(const Eigen::VectorXd& f, const Eigen::VectorXd& lb,
                      const Eigen::VectorXd& ub, const Eigen::MatrixXd& A,
                      const Eigen::VectorXd& b, const Eigen::VectorXd& w) {
  Impl& s = *impl_;
  const int n = s.qp.n;
  const int rows = static_cast<int>(A.rows());
  const int capacity = s.qp.m - n;
  s.f.assign(f.data(), f.data() + n);
  std::fill(s.A.begin(), s.A.end(), 0.0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < n; ++c) s.A[static_cast<size_t>(r) * n + c] = A(r, c);
  for (int i = 0; i < n; ++i) {
    s.blower[i] = lb[i];
    s.bupper[i] = ub[i];
  }
  for (int i = 0; i < capacity; ++i) {
    s.blower[n + i] = -DAQP_INF;
    s.bupper[n + i] = i < rows ? b[i] : DAQP_INF;
    s.w_u[n + i] = i < rows ? w[i] : 1.0;
  }
}

bool DaqpQp::setup(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::VectorXd& lb,
                   const Eigen::VectorXd& ub, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                   const Eigen::VectorXd& w, double rho_soft, int max_iterations) {
  const int n = static_cast<int>(f.size());
  const int m_rows = static_cast<int>(A.rows());
  Impl& s = *impl_;
  // Same Hessian: keep the factorisation and R^-1, replace the rows, f and bounds.
  if (ready_ && n == s.qp.n && m_rows <= s.qp.m - n && rho_soft == s.rho_soft &&
      H.rows() == n && H.cols() == n && H == s.H_dense) {
    fillRows(f, lb, ub, A, b, w);
    s.settings.iter_limit = max_iterations;
    exitflag_ = daqp_update_ldp(DAQP_UPDATE_M + DAQP_UPDATE_v + DAQP_UPDATE_d, s.work, &s.qp);
    if (exitflag_ >= 0 &&
        daqp_set_soft_weights(s.work, nullptr, s.rho_u.data(), nullptr, s.w_u.data())) {
      x_.setZero();
      ++reused_setups_;
      return true;
    }
    // Fall through to a full set-up.
  }
  release();
  // Room for twice the rows (at least 8 more), so that later linearisations fit.
  const int capacity = m_rows > 0 ? std::max(2 * m_rows, m_rows + 8) : 0;
  const int m = n + capacity;
  s.H_dense = H;
  s.rho_soft = rho_soft;
  // The optimiser's Hessians are banded (consecutive waypoints only): factorising H = R^T R with
  // a sparse Cholesky in natural order costs O(n b^2) instead of DAQP's dense O(n^3 / 6), and
  // DAQP takes the factor as is (problem_type 2: R upper triangular, packed by rows). A
  // singular or badly conditioned H goes to DAQP unfactored, which regularises it.
  bool factored = false;
  if (n > 0) {
    Eigen::SparseMatrix<double> Hs = H.sparseView(0.0, 0.0);
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>>
        llt(Hs);
    if (llt.info() == Eigen::Success) {
      const Eigen::SparseMatrix<double> L = llt.matrixL();  // H = L L^T (no permutation)
      double dmin = INFINITY, dmax = 0.0;
      for (int c = 0; c < n; ++c) {
        const double d = L.coeff(c, c);
        dmin = std::min(dmin, d);
        dmax = std::max(dmax, d);
      }
      // Same acceptance as DAQP's own factorisation, with a margin: pivots d^2 > 1e-8 max.
      if (std::isfinite(dmin) && std::isfinite(dmax) && dmin > 1e-4 * dmax) {
        s.H.assign(static_cast<size_t>(n) * (n + 1) / 2, 0.0);
        for (int c = 0; c < n; ++c) {  // column c of L = row c of R
          const size_t row0 = static_cast<size_t>(DAQP_R_OFFSET(c, n));
          for (Eigen::SparseMatrix<double>::InnerIterator it(L, c); it; ++it) {
            s.H[row0 + static_cast<size_t>(it.row())] = it.value();
          }
        }
        factored = true;
      }
    }
  }
  if (!factored) {
    s.H.resize(static_cast<size_t>(n) * n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) s.H[static_cast<size_t>(r) * n + c] = H(r, c);
  }
  s.A.assign(static_cast<size_t>(capacity) * n, 0.0);
  s.bupper.resize(m);
  s.blower.resize(m);
  s.sense.assign(m, 0);
  s.rho_u.assign(m, 0.0);
  s.w_u.assign(m, 0.0);
  for (int i = 0; i < capacity; ++i) {
    s.sense[n + i] = DAQP_SOFT;
    s.rho_u[n + i] = rho_soft;
  }
  s.lam.assign(m, 0.0);
  s.qp = DAQPProblem{};
  s.qp.n = n;
  s.qp.m = m;
  s.qp.ms = n;
  fillRows(f, lb, ub, A, b, w);
  s.qp.H = s.H.data();
  s.qp.f = s.f.data();
  s.qp.A = capacity > 0 ? s.A.data() : nullptr;
  s.qp.bupper = s.bupper.data();
  s.qp.blower = s.blower.data();
  s.qp.sense = s.sense.data();
  s.qp.break_points = nullptr;
  s.qp.nh = 0;
  s.qp.problem_type = factored ? 2 : 0;

  s.work = static_cast<DAQPWorkspace*>(std::calloc(1, sizeof(DAQPWorkspace)));
  if (!s.work) {
    exitflag_ = DAQP_EXIT_UNSUPPORTED;
    return false;
  }
  daqp_default_settings(&s.settings);
  s.settings.iter_limit = max_iterations;
  s.work->settings = &s.settings;
  exitflag_ = setup_daqp(&s.qp, s.work, nullptr);
  if (exitflag_ < 0) {
    // setup_daqp frees the workspace's contents on failure (and forgets our settings).
    std::free(s.work);
    s.work = nullptr;
    return false;
  }
  if (capacity > 0 && !daqp_set_soft_weights(s.work, nullptr, s.rho_u.data(), nullptr, s.w_u.data())) {
    exitflag_ = DAQP_EXIT_UNSUPPORTED;
    release();
    return false;
  }
  x_ = Eigen::VectorXd::Zero(n);
  ready_ = true;
  return true;
}

bool DaqpQp::updateBox(const Eigen::VectorXd& lb, const Eigen::VectorXd& ub) {
  if (!ready_) return false;
  Impl& s = *impl_;
  for (int i = 0; i < s.qp.n; ++i) {
    s.blower[i] = lb[i];
    s.bupper[i] = ub[i];
  }
  exitflag_ = daqp_update_ldp(DAQP_UPDATE_d, s.work, &s.qp);
  return exitflag_ >= 0;
}

bool DaqpQp::solve() {
  if (!ready_) return false;
  Impl& s = *impl_;
  DAQPResult res{};
  res.x = x_.data();
  res.lam = s.lam.data();
  daqp_solve(&res, s.work);
  exitflag_ = res.exitflag;
  iterations_ = res.iter;
  return exitflag_ > 0 && x_.allFinite();
}

}  // namespace detail
}  // namespace aquanav
