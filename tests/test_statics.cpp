// Wrench closure: Theorem 2.1.1 (iii), the general null-space test and a convex-hull test agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "support.hpp"

using namespace cablekit;

namespace {

/// Independent exact test: with rank A = m, a strictly positive null vector exists iff the origin
/// lies strictly inside the convex hull of the columns of A. The hull's facets are found by brute
/// force: hyperplanes through m affinely independent columns with every column on one side.
bool originInsideHull(const StructureMatrix& A) {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  if (Eigen::FullPivLU<Eigen::MatrixXd>(Eigen::MatrixXd(A)).rank() < m) return false;
  std::vector<int> idx(static_cast<size_t>(m));
  std::vector<bool> pick(static_cast<size_t>(n), false);
  std::fill(pick.begin(), pick.begin() + m, true);
  int facets = 0;
  do {
    int k = 0;
    for (int j = 0; j < n; ++j)
      if (pick[static_cast<size_t>(j)]) idx[static_cast<size_t>(k++)] = j;
    // Hyperplane normal: null vector of the (m-1) x m matrix of differences.
    Eigen::MatrixXd D(m - 1, m);
    for (int r = 1; r < m; ++r)
      D.row(r - 1) = (A.col(idx[static_cast<size_t>(r)]) - A.col(idx[0])).transpose();
    Eigen::FullPivLU<Eigen::MatrixXd> lu(D);
    if (lu.rank() < m - 1) continue;
    const Eigen::VectorXd nrm = lu.kernel().col(0).normalized();
    const double off = nrm.dot(A.col(idx[0]));
    int above = 0, below = 0;
    for (int j = 0; j < n; ++j) {
      const double s = nrm.dot(A.col(j)) - off;
      above += s > 1e-12;
      below += s < -1e-12;
    }
    if (above > 0 && below > 0) continue;  // not a supporting hyperplane
    ++facets;
    const double side = above > 0 ? 1.0 : -1.0;       // the hull lies where side * (n.x - off) >= 0
    if (!(side * (0.0 - off) > 1e-12)) return false;  // origin on or beyond this facet
  } while (std::prev_permutation(pick.begin(), pick.end()));
  return facets > 0;
}

}  // namespace

TEST(WrenchClosure, CrpmTheoremAgreesWithGeneralTest) {
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> g(0, 1);
  int closed = 0, open = 0;
  for (int t = 0; t < 10000; ++t) {
    const int m = 2 + t % 5;  // 2..6
    StructureMatrix A(m, m + 1);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
    const ClosureResult a = crpmWrenchClosure(A), b = nullSpaceWrenchClosure(A);
    ASSERT_EQ(a.closed(), b.closed()) << A;
    ASSERT_EQ(wrenchClosure(A).status, a.status) << A;  // n = m + 1 is Theorem 2.1.1
    if (a.closed()) {
      ++closed;
      EXPECT_LT((A * a.null_vector).norm(), 1e-9 * a.null_vector.norm());
      EXPECT_LT((A * b.null_vector).norm(), 1e-8 * b.null_vector.norm());
      EXPECT_GE(b.null_vector.minCoeff(), 1.0 - 1e-12);
    } else {
      ++open;
    }
  }
  EXPECT_GT(closed, 100);
  EXPECT_GT(open, 100);
}

TEST(WrenchClosure, GeneralTestAgreesWithConvexHullTest) {
  std::mt19937_64 rng(77);
  std::normal_distribution<double> g(0, 1);
  int closed = 0, open = 0;
  for (int t = 0; t < 400; ++t) {
    const int m = 2 + t % 3, n = m + 2 + t % 3;
    StructureMatrix A(m, n);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
    const ClosureResult r = wrenchClosure(A);
    ASSERT_EQ(r.closed(), originInsideHull(A)) << A;
    (r.closed() ? closed : open)++;
    if (r.closed()) {
      EXPECT_LT((A * r.null_vector).norm(), 1e-8 * r.null_vector.norm());
    }
  }
  EXPECT_GT(closed, 20);
  EXPECT_GT(open, 20);
}

TEST(WrenchClosure, ReasonsAreSpecific) {
  StructureMatrix A(2, 2);
  A << 1, 0, 0, 1;
  EXPECT_EQ(wrenchClosure(A).status, ClosureStatus::TooFewCables);
  StructureMatrix B(2, 3);
  B << 1, -1, 2, 0, 0, 0;  // all cables along x
  EXPECT_EQ(wrenchClosure(B).status, ClosureStatus::RankDeficient);
  EXPECT_EQ(crpmWrenchClosure(B).status, ClosureStatus::RankDeficient);
  EXPECT_EQ(crpmWrenchClosure(B).rank, 1);
  StructureMatrix C(2, 3);
  C << 1, 0, 1, 0, 1, 1;  // all in the first quadrant: nothing pulls toward -x
  EXPECT_EQ(wrenchClosure(C).status, ClosureStatus::NoPositiveNullVector);
  EXPECT_EQ(crpmWrenchClosure(C).status, ClosureStatus::NoPositiveNullVector);
  EXPECT_EQ(nullSpaceWrenchClosure(B).status, ClosureStatus::RankDeficient);
  EXPECT_EQ(nullSpaceWrenchClosure(C).status, ClosureStatus::NoPositiveNullVector);
}
