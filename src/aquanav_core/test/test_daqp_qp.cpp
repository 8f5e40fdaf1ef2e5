// Tests of the DAQP wrapper the trajectory optimiser solves its convex subproblems with: soft rows
// must behave as Trajopt's exact l1 penalties (Schulman et al. 2013), box bounds as hard bounds,
// and a box update must re-solve from the previous working set.
#include <gtest/gtest.h>

#include <Eigen/Core>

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

}  // namespace
}  // namespace aquanav
