// The batched closed-form eigenvalue ratios of the task-design hot loop (src/indices/eigen_batch)
// against libm and Eigen's iterative symmetric solver.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>

#include "../src/indices/eigen_batch.hpp"

namespace {

using cablekit::detail::Sym3Batch;

void put(Sym3Batch& b, int k, const Eigen::Matrix3d& S) {
  b.set(k, S(0, 0), S(1, 1), S(2, 2), S(0, 1), S(0, 2), S(1, 2));
}

TEST(EigenBatch, CosThirdAcosMatchesLibm) {
  double worst = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double r = -1.0 + 2.0 * i / 200000;
    worst =
        std::max(worst, std::abs(cablekit::detail::cosThirdAcos(r) - std::cos(std::acos(r) / 3)));
  }
  EXPECT_LT(worst, 1e-15);
  // The roots at the ends: cos(0) = 1, cos(pi/3) = 1/2, and the clamp outside [-1, 1].
  EXPECT_NEAR(cablekit::detail::cosThirdAcos(1.0), 1.0, 1e-15);
  EXPECT_NEAR(cablekit::detail::cosThirdAcos(-1.0), 0.5, 1e-15);
  EXPECT_NEAR(cablekit::detail::cosThirdAcos(1.5), 1.0, 1e-15);
  // It is the largest root of 4 x^3 - 3 x = r.
  for (double r : {-0.9, -0.3, 0.0, 0.4, 0.99}) {
    const double x = cablekit::detail::cosThirdAcos(r);
    EXPECT_NEAR(4 * x * x * x - 3 * x, r, 1e-14) << r;
    EXPECT_GE(x, 0.5);
  }
}

TEST(EigenBatch, RatiosMatchTheIterativeSolver) {
  std::mt19937_64 rng(20261212);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-3, 3);
  Sym3Batch b;
  double out[Sym3Batch::kCapacity];
  double worstSeparated = 0, worstAll = 0;
  for (int batch = 0; batch < 500; ++batch) {
    Eigen::Matrix3d S[Sym3Batch::kCapacity];
    const int n = batch % 2 ? Sym3Batch::kCapacity : 1 + batch % Sym3Batch::kCapacity;
    for (int k = 0; k < n; ++k) {
      // Random spectra over 12 decades, some with double eigenvalues, some singular, in a
      // random orthonormal frame: A A^T of a 3x4 Jacobian is the case that matters.
      Eigen::Matrix3d Q =
          Eigen::Matrix3d::NullaryExpr([&] { return g(rng); }).householderQr().householderQ();
      Eigen::Vector3d ev(std::pow(10.0, u(rng)), std::pow(10.0, u(rng)), std::pow(10.0, u(rng)));
      switch (k % 5) {
        case 1:
          ev[1] = ev[0];
          break;  // double eigenvalue
        case 2:
          ev[2] = 0;
          break;  // singular
        case 3:
          ev = Eigen::Vector3d::Constant(ev[0]) + 1e-9 * ev;
          break;  // nearly isotropic
        default:
          break;
      }
      S[k] = Q * ev.asDiagonal() * Q.transpose();
      if (k % 7 == 6) {
        Eigen::Matrix<double, 3, 4> A =
            Eigen::Matrix<double, 3, 4>::NullaryExpr([&] { return g(rng); });
        S[k] = A * A.transpose();
      }
      put(b, k, S[k]);
    }
    cablekit::detail::eigenRatios3(b, n, out);
    for (int k = 0; k < n; ++k) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S[k], Eigen::EigenvaluesOnly);
      const Eigen::Vector3d ev = es.eigenvalues();
      const double ref = ev[2] > 0 ? std::max(ev[0], 0.0) / ev[2] : 0.0;
      // A closed form from the characteristic cubic loses half the digits at a double root:
      // r = cos 3 phi is computed to eps, and phi near 0 or pi/3 moves by sqrt(eps). Away from
      // double roots it is about eps / gap (gap > 1e-4 here; measured 3.6e-13).
      const double gap = std::min(ev[1] - ev[0], ev[2] - ev[1]) / ev[2];
      double& worst = gap > 1e-4 ? worstSeparated : worstAll;
      worst = std::max(worst, std::abs(out[k] - ref));
      ASSERT_GE(out[k], 0.0);
      ASSERT_LE(out[k], 1.0 + 1e-15);
    }
  }
  EXPECT_LT(worstSeparated, 1e-12);
  EXPECT_LT(worstAll, 4 * std::sqrt(std::numeric_limits<double>::epsilon()));
}

TEST(EigenBatch, SpecialMatrices) {
  Sym3Batch b;
  double out[6];
  put(b, 0, 2.5 * Eigen::Matrix3d::Identity());                      // isotropic
  put(b, 1, Eigen::Vector3d(2, 2, 1).asDiagonal().toDenseMatrix());  // r = -1
  put(b, 2, Eigen::Vector3d(2, 1, 1).asDiagonal().toDenseMatrix());  // r = +1
  put(b, 3, Eigen::Matrix3d::Zero());                                // no trace
  put(b, 4, -Eigen::Matrix3d::Identity());                           // negative
  put(b, 5, Eigen::Vector3d(4, 0, 1).asDiagonal().toDenseMatrix());  // singular
  cablekit::detail::eigenRatios3(b, 6, out);
  EXPECT_DOUBLE_EQ(out[0], 1.0);
  // Double roots: r = -1 and r = +1 (to sqrt(eps), see above).
  EXPECT_NEAR(out[1], 0.5, 1e-7);
  EXPECT_NEAR(out[2], 0.5, 1e-7);
  EXPECT_EQ(out[3], 0.0);
  EXPECT_EQ(out[4], 0.0);
  EXPECT_NEAR(out[5], 0.0, 1e-15);
}

}  // namespace
