#include "cablekit/statics/wrench_closure.hpp"

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>

namespace cablekit {

const char* toString(ClosureStatus s) {
  switch (s) {
    case ClosureStatus::Closed:
      return "wrench closure holds";
    case ClosureStatus::TooFewCables:
      return "too few cables: n <= m cannot give wrench closure (IRPM)";
    case ClosureStatus::RankDeficient:
      return "structure matrix is rank deficient";
    case ClosureStatus::NoPositiveNullVector:
      return "no strictly positive tension vector in the null space of A";
  }
  return "?";
}

int structureRank(const StructureMatrix& A) noexcept {
  if (A.size() == 0) return 0;
  Eigen::ColPivHouseholderQR<StructureMatrix> qr(A);
  qr.setThreshold(1e-10);
  return static_cast<int>(qr.rank());
}

namespace {

/// det(A without column skip), fixed-size closed forms for m <= 3.
double minorDeterminant(const StructureMatrix& A, int skip) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  int cols[kMaxCables];
  for (int j = 0, c = 0; j < n; ++j)
    if (j != skip) cols[c++] = j;
  if (m == 1) return A(0, cols[0]);
  if (m == 2) return A(0, cols[0]) * A(1, cols[1]) - A(0, cols[1]) * A(1, cols[0]);
  if (m == 3) {
    Mat3 M;
    for (int c = 0; c < 3; ++c) M.col(c) = A.col(cols[c]);
    return M.determinant();
  }
  DofMatrix M(m, m);
  for (int c = 0; c < m; ++c) M.col(c) = A.col(cols[c]);
  return M.determinant();
}

}  // namespace

ClosureResult crpmWrenchClosure(const StructureMatrix& A) noexcept {
  ClosureResult r;
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  r.null_vector.setZero(n);
  if (n != m + 1) {
    r.rank = structureRank(A);
    r.status = n <= m ? ClosureStatus::TooFewCables : ClosureStatus::RankDeficient;
    return r;
  }
  // h_i = (-1)^(i+1) det(A_i) with i counted from 1; h spans the null space of A, and h != 0
  // exactly when rank A = m, so the rank needs a decomposition only when h (nearly) vanishes.
  CableVector h = CableVector::Zero(n);
  for (int i = 0; i < n; ++i) h[i] = (i % 2 == 0 ? 1.0 : -1.0) * minorDeterminant(A, i);
  const double scale = h.cwiseAbs().maxCoeff();
  const double colScale = A.colwise().norm().maxCoeff();
  if (!(scale > 1e-10 * std::pow(colScale, m))) {
    r.rank = structureRank(A);
    if (r.rank < m) {
      r.status = ClosureStatus::RankDeficient;
      return r;
    }
  }
  r.rank = m;
  const double eps = 1e-12 * scale;
  const bool pos = (h.array() > eps).all(), neg = (h.array() < -eps).all();
  if (!(pos || neg)) {
    r.status = ClosureStatus::NoPositiveNullVector;
    return r;
  }
  r.null_vector = (pos ? h : CableVector(-h));
  r.null_vector /= r.null_vector.minCoeff();
  r.status = ClosureStatus::Closed;
  return r;
}

namespace {

using ColMatrix = StructureMatrix;

/// Lawson-Hanson NNLS: min |E x - f| subject to x >= 0. Returns the residual norm.
double nnls(const ColMatrix& E, const Wrench& f, CableVector& x) noexcept {
  const int m = static_cast<int>(E.rows()), n = static_cast<int>(E.cols());
  x.setZero(n);
  Eigen::Matrix<bool, Eigen::Dynamic, 1, 0, kMaxCables, 1> inP(n);
  inP.setConstant(false);
  const double tol = 1e-13 * (E.cwiseAbs().maxCoeff() + 1.0) * (f.norm() + 1.0);
  CableVector z(n);
  Eigen::Matrix<int, Eigen::Dynamic, 1, 0, kMaxCables, 1> idx(n);
  ColMatrix EP(m, n);
  for (int outer = 0; outer < 3 * n + 3; ++outer) {
    const CableVector w = E.transpose() * (f - E * x);
    int t = -1;
    double wmax = tol;
    for (int j = 0; j < n; ++j)
      if (!inP[j] && w[j] > wmax) wmax = w[j], t = j;
    if (t < 0) break;
    inP[t] = true;
    for (int inner = 0; inner < 3 * n + 3; ++inner) {
      int k = 0;
      for (int j = 0; j < n; ++j)
        if (inP[j]) idx[k++] = j;
      EP.resize(m, k);
      for (int c = 0; c < k; ++c) EP.col(c) = E.col(idx[c]);
      Eigen::ColPivHouseholderQR<ColMatrix> qr(EP);
      const CableVector zp = qr.solve(f);
      z.setZero(n);
      for (int c = 0; c < k; ++c) z[idx[c]] = zp[c];
      bool allPos = true;
      for (int c = 0; c < k; ++c) allPos = allPos && z[idx[c]] > 0;
      if (allPos) {
        x = z;
        break;
      }
      double alpha = 1.0;
      for (int c = 0; c < k; ++c) {
        const int j = idx[c];
        if (z[j] <= 0) alpha = std::min(alpha, x[j] / (x[j] - z[j]));
      }
      x += alpha * (z - x);
      for (int c = 0; c < k; ++c) {
        const int j = idx[c];
        if (x[j] <= 1e-15) inP[j] = false, x[j] = 0;
      }
    }
  }
  return (E * x - f).norm();
}

}  // namespace

double nonNegativeLeastSquares(const StructureMatrix& E, const Wrench& f, CableVector& x) noexcept {
  return nnls(E, f, x);
}

ClosureResult wrenchClosure(const StructureMatrix& A) noexcept {
  return A.cols() == A.rows() + 1 ? crpmWrenchClosure(A) : nullSpaceWrenchClosure(A);
}

ClosureResult nullSpaceWrenchClosure(const StructureMatrix& A) noexcept {
  ClosureResult r;
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  r.rank = structureRank(A);
  r.null_vector.setZero(n);
  if (n <= m) {
    r.status = ClosureStatus::TooFewCables;
    return r;
  }
  if (r.rank < m) {
    r.status = ClosureStatus::RankDeficient;
    return r;
  }
  const Wrench f = -(A * CableVector::Ones(n));
  CableVector beta(n);
  const double res = nnls(A, f, beta);
  const double scale = A.cwiseAbs().maxCoeff() * n;
  if (!(res <= 1e-9 * scale)) {
    r.status = ClosureStatus::NoPositiveNullVector;
    return r;
  }
  r.null_vector = CableVector::Ones(n) + beta;
  r.null_vector /= r.null_vector.minCoeff();
  r.status = ClosureStatus::Closed;
  return r;
}

}  // namespace cablekit
