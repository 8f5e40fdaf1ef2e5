// Tests of the DAQP wrapper the trajectory optimiser solves its convex subproblems with: soft rows
// must behave as Trajopt's exact l1 penalties (Schulman et al. 2013), box bounds as hard bounds,
// and a box update must re-solve from the previous working set.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Dense>

#include "../src/planning/daqp_qp.h"

namespace aquanav {
namespace {

using detail::DaqpQp;

// min 0.5 x^2 - 2 x (unconstrained optimum x = 2) with the soft row x <= 1 priced at w.
bool solve1d(double w, double lb, double ub, double* x) {
  DaqpQp qp;
  Eigen::MatrixXd H(1, 1), A(1, 1);
  H << 1.0;
  A << 1.0;
  Eigen::VectorXd f(1), l(1), u(1), b(1), wv(1);
  f << -2.0;
  l << lb;
  u << ub;
  b << 1.0;
  wv << w;
  if (!qp.setup(H, f, l, u, A, b, wv, 1e6) || !qp.solve()) return false;
  *x = qp.x()[0];
  return true;
}

TEST(DaqpQp, SoftRowIsALinearPenaltyBelowItsWeightAndExactAboveIt) {
  double x = 0;
  // Penalty slope 0.5 < gradient 1 at x = 1: the row is violated, x = 2 - w.
  ASSERT_TRUE(solve1d(0.5, -10, 10, &x));
  EXPECT_NEAR(x, 1.5, 1e-4);
  // Penalty slope 3 > 1: the l1 penalty is exact, the row holds.
  ASSERT_TRUE(solve1d(3.0, -10, 10, &x));
  EXPECT_NEAR(x, 1.0, 1e-4);
  // The box is hard: below the soft row's bound it decides alone.
  ASSERT_TRUE(solve1d(0.5, -10, 0.8, &x));
  EXPECT_NEAR(x, 0.8, 1e-9);
}

TEST(DaqpQp, BoxUpdateResolvesFromTheLastWorkingSet) {
  // Two variables, min |x - (3, -3)|^2 / 2 with the soft row x0 + x1 <= -1 (weight 10, exact).
  DaqpQp qp;
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2), A(1, 2);
  A << 1.0, 1.0;
  Eigen::VectorXd f(2), l(2), u(2), b(1), w(1);
  f << -3.0, 3.0;
  l << -10, -10;
  u << 10, 10;
  b << -1.0;
  w << 10.0;
  ASSERT_TRUE(qp.setup(H, f, l, u, A, b, w, 1e6));
  ASSERT_TRUE(qp.solve());
  // Projection of (3, -3) onto x0 + x1 <= -1: (2.5, -3.5).
  EXPECT_NEAR(qp.x()[0], 2.5, 1e-4);
  EXPECT_NEAR(qp.x()[1], -3.5, 1e-4);
  // Shrink the box to +-1: x1 stops at its bound -1, and x0 stops at 0, where the row binds:
  // the objective pulls x0 up with slope 3 < 10, the row's weight, so the row is not violated.
  l << -1, -1;
  u << 1, 1;
  ASSERT_TRUE(qp.updateBox(l, u));
  ASSERT_TRUE(qp.solve());
  EXPECT_NEAR(qp.x()[0], 0.0, 1e-4) << "x0 gives way to the exact penalty";
  EXPECT_NEAR(qp.x()[1], -1.0, 1e-9);
  EXPECT_LE(qp.x()[0] + qp.x()[1], -1.0 + 1e-4);
}

// The optimiser's linearisations share their Hessian: a set-up with the same H keeps the
// factorisation and only replaces rows, f and bounds. Its optimum must be a fresh set-up's.
TEST(DaqpQp, SetUpWithTheSameHessianKeepsTheFactorAndGivesTheFreshOptimum) {
  const int n = 12;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    H(i, i) = 2.0;
    if (i + 1 < n) H(i, i + 1) = H(i + 1, i) = -0.9;
  }
  const Eigen::VectorXd l = Eigen::VectorXd::Constant(n, -2.0), u = Eigen::VectorXd::Constant(n, 2.0);
  auto rows = [&](int m, double phase, Eigen::MatrixXd* A, Eigen::VectorXd* b, Eigen::VectorXd* w) {
    *A = Eigen::MatrixXd::Zero(m, n);
    *b = Eigen::VectorXd(m);
    *w = Eigen::VectorXd(m);
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < n; ++c) (*A)(r, c) = std::sin(phase + 1.3 * r + 0.7 * c);
      (*b)[r] = -0.2 - 0.1 * r;
      (*w)[r] = 5.0 + r;
    }
  };
  Eigen::MatrixXd A;
  Eigen::VectorXd b, w, f(n);
  for (int i = 0; i < n; ++i) f[i] = std::cos(0.5 * i);
  DaqpQp qp;
  rows(3, 0.0, &A, &b, &w);
  ASSERT_TRUE(qp.setup(H, f, l, u, A, b, w, 1e6));
  ASSERT_TRUE(qp.solve());
  EXPECT_EQ(qp.reused_setups(), 0);
  // New rows (more of them, within the room of a full set-up), f and bounds; same H.
  const Eigen::VectorXd l2 = 0.5 * l, u2 = 0.8 * u;
  const Eigen::VectorXd f2 = -2.0 * f;
  for (int m : {5, 2, 0, 6}) {
    rows(m, 0.3 * m, &A, &b, &w);
    ASSERT_TRUE(qp.setup(H, f2, l2, u2, A, b, w, 1e6)) << m;
    ASSERT_TRUE(qp.solve()) << m;
    DaqpQp fresh;
    ASSERT_TRUE(fresh.setup(H, f2, l2, u2, A, b, w, 1e6));
    ASSERT_TRUE(fresh.solve());
    EXPECT_LT((qp.x() - fresh.x()).norm(), 1e-7) << m << " rows";
  }
  EXPECT_EQ(qp.reused_setups(), 4);
  // More rows than there is room for, or another H: a full set-up.
  rows(20, 1.0, &A, &b, &w);
  ASSERT_TRUE(qp.setup(H, f, l, u, A, b, w, 1e6));
  ASSERT_TRUE(qp.solve());
  EXPECT_EQ(qp.reused_setups(), 4);
  rows(2, 1.0, &A, &b, &w);
  ASSERT_TRUE(qp.setup(1.5 * H, f, l, u, A, b, w, 1e6));
  ASSERT_TRUE(qp.solve());
  EXPECT_EQ(qp.reused_setups(), 4);
}

TEST(DaqpQp, IndefiniteHessianIsRefusedNotSolved) {
  DaqpQp qp;
  Eigen::MatrixXd H(1, 1), A(0, 1);
  H << -1.0;
  Eigen::VectorXd f(1), l(1), u(1), b(0), w(0);
  f << 0.0;
  l << -1;
  u << 1;
  const bool ok = qp.setup(H, f, l, u, A, b, w, 1e6) && qp.solve();
  EXPECT_FALSE(ok) << "x = " << (qp.ready() ? qp.x()[0] : 0.0);
  EXPECT_LT(qp.exitflag(), 0);
}

// The optimiser's Hessians are banded (path length between consecutive waypoints); DaqpQp hands
// DAQP a sparse Cholesky factor of them. The optimum must be the one of the unfactored problem:
// KKT conditions of min 0.5 x^T H x + f^T x in a box (gradient zero inside, pointing out at a
// bound), checked independently of DAQP.
void expectBoxKkt(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::VectorXd& l,
                  const Eigen::VectorXd& u, const Eigen::VectorXd& x) {
  const Eigen::VectorXd g = H * x + f;
  for (int i = 0; i < x.size(); ++i) {
    ASSERT_GE(x[i], l[i] - 1e-9);
    ASSERT_LE(x[i], u[i] + 1e-9);
    if (x[i] > l[i] + 1e-6 && x[i] < u[i] - 1e-6) {
      EXPECT_NEAR(g[i], 0.0, 1e-6) << "free variable " << i;
    } else if (x[i] >= u[i] - 1e-6) {
      EXPECT_LE(g[i], 1e-6) << "variable " << i << " at its upper bound";
    } else {
      EXPECT_GE(g[i], -1e-6) << "variable " << i << " at its lower bound";
    }
  }
}

TEST(DaqpQp, BandedHessianGivesTheOptimumOfTheUnfactoredProblem) {
  // 20 "waypoints" of 6 variables: position blocks coupled to the neighbours (path length with
  // both ends fixed), rotation blocks with 3 x 3 couplings that change with the attitude.
  const int k = 20, n = 6 * k;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < k; ++i) {
    H.block<3, 3>(6 * i, 6 * i) += 400.0 * Eigen::Matrix3d::Identity();
    Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
    J(0, 1) = 0.1 * std::sin(i);
    J(2, 0) = -0.05 * i / k;
    H.block<3, 3>(6 * i + 3, 6 * i + 3) += 2.0 * J.transpose() * J + 200.0 * Eigen::Matrix3d::Identity();
    if (i + 1 < k) {
      H.block<3, 3>(6 * i, 6 * (i + 1)) -= 200.0 * Eigen::Matrix3d::Identity();
      H.block<3, 3>(6 * (i + 1), 6 * i) -= 200.0 * Eigen::Matrix3d::Identity();
      H.block<3, 3>(6 * i + 3, 6 * (i + 1) + 3) -= 80.0 * J;
      H.block<3, 3>(6 * (i + 1) + 3, 6 * i + 3) -= 80.0 * J.transpose();
    }
  }
  Eigen::VectorXd f(n);
  for (int i = 0; i < n; ++i) f[i] = 30.0 * std::cos(1.7 * i);
  const Eigen::MatrixXd A(0, n);
  const Eigen::VectorXd b(0), w(0);
  // Loose box: the unconstrained optimum -H^-1 f.
  Eigen::VectorXd l = Eigen::VectorXd::Constant(n, -100.0), u = Eigen::VectorXd::Constant(n, 100.0);
  DaqpQp qp;
  ASSERT_TRUE(qp.setup(H, f, l, u, A, b, w, 1e6));
  ASSERT_TRUE(qp.solve());
  const Eigen::VectorXd x_free = -H.ldlt().solve(f);
  ASSERT_LT(x_free.cwiseAbs().maxCoeff(), 100.0);
  EXPECT_LT((qp.x() - x_free).cwiseAbs().maxCoeff(), 1e-6);
  // A tight box binds part of the variables.
  l.setConstant(-0.05);
  u.setConstant(0.05);
  ASSERT_TRUE(qp.updateBox(l, u));
  ASSERT_TRUE(qp.solve());
  int bound = 0;
  for (int i = 0; i < n; ++i) bound += std::abs(std::abs(qp.x()[i]) - 0.05) < 1e-9;
  EXPECT_GT(bound, 0);
  EXPECT_LT(bound, n);
  expectBoxKkt(H, f, l, u, qp.x());
}

TEST(DaqpQp, SingularHessianIsSolvedUnfactored) {
  // Variable 1 has no quadratic term (a Hessian the Cholesky refuses): DAQP regularises it, and
  // its linear cost drives it to its bound.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, 3), A(0, 3);
  H(0, 0) = 2.0;
  H(2, 2) = 1.0;
  H(0, 2) = H(2, 0) = 0.5;
  Eigen::VectorXd f(3), l = Eigen::VectorXd::Constant(3, -1.0), u = Eigen::VectorXd::Constant(3, 1.0);
  f << -1.0, 2.0, 0.5;
  const Eigen::VectorXd b(0), w(0);
  DaqpQp qp;
  ASSERT_TRUE(qp.setup(H, f, l, u, A, b, w, 1e6));
  ASSERT_TRUE(qp.solve());
  EXPECT_NEAR(qp.x()[1], -1.0, 1e-6);
  expectBoxKkt(H, f, l, u, qp.x());
}

}  // namespace
}  // namespace aquanav
