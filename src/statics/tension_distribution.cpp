#include "cablekit/statics/tension_distribution.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace cablekit {

const char* toString(TensionStatus s) {
  switch (s) {
    case TensionStatus::Ok:
      return "tensions found within the bounds";
    case TensionStatus::Infeasible:
      return "infeasible: no tensions within [f_min, f_max] produce the wrench";
    case TensionStatus::NotWrenchClosed:
      return "the null vector of A is not strictly of one sign (no wrench closure)";
    case TensionStatus::RankDeficient:
      return "structure matrix is rank deficient";
    case TensionStatus::WrongSize:
      return "inconsistent sizes of A, w and the bounds (or n != m + 1 for a CRPM method)";
    case TensionStatus::NonFinite:
      return "an input is NaN or infinite";
    case TensionStatus::MaxIterations:
      return "iteration limit reached";
  }
  return "?";
}

std::string TensionOptions::validate() const {
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(tolerance > 0.0 && tolerance < 1e-2)) return "tolerance must be in (0, 1e-2)";
  return {};
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using SquareCable =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCables, kMaxCables>;

/// Common size checks: A is m x n, w has m entries, each bound n entries.
TensionStatus checkInputs(const StructureMatrix& A, const Wrench& w, const CableVector& lo,
                          const CableVector& hi, bool allowInfiniteBounds) noexcept {
  const Eigen::Index m = A.rows(), n = A.cols();
  if (n < 1 || w.size() != m || lo.size() != n || hi.size() != n) return TensionStatus::WrongSize;
  if (!A.allFinite() || !w.allFinite()) return TensionStatus::NonFinite;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isnan(lo[i]) || std::isnan(hi[i])) return TensionStatus::NonFinite;
    if (!allowInfiniteBounds && (!std::isfinite(lo[i]) || !std::isfinite(hi[i])))
      return TensionStatus::NonFinite;
  }
  return TensionStatus::Ok;
}

void setFailure(TensionResult& r, TensionStatus s, Eigen::Index n) noexcept {
  r.status = s;
  r.f.setZero(std::max<Eigen::Index>(n, 0));
  r.residual = 0.0;
  r.iterations = 0;
}

/// A f for small fixed-capacity operands (coefficient-based: no GEMV dispatch).
Wrench times(const StructureMatrix& A, const CableVector& f) noexcept {
  Wrench r = Wrench::Zero(A.rows());
  for (Eigen::Index j = 0; j < A.cols(); ++j) r += A.col(j) * f[j];
  return r;
}

/// |A f - w|.
double residualNorm(const StructureMatrix& A, const CableVector& f, const Wrench& w) noexcept {
  return A.rows() ? (times(A, f) - w).norm() : 0.0;
}

/// out = A^T (A A^T)^-1 rhs, the minimum-norm solution of A out = rhs; false if rank A < m.
template <int M>
bool minNormSolveFixed(const StructureMatrix& A, const Wrench& rhs, CableVector& out) noexcept {
  const Eigen::Matrix<double, M, Eigen::Dynamic, 0, M, kMaxCables> Af = A;
  Eigen::Matrix<double, M, M> G = Eigen::Matrix<double, M, M>::Zero();
  for (Eigen::Index j = 0; j < Af.cols(); ++j) G.noalias() += Af.col(j) * Af.col(j).transpose();
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(G);
  if (llt.info() != Eigen::Success) return false;
  const auto L = llt.matrixLLT().diagonal();
  if (!(L.minCoeff() > 1e-7 * L.maxCoeff())) return false;
  const Eigen::Matrix<double, M, 1> y = llt.solve(Eigen::Matrix<double, M, 1>(rhs));
  out.resize(Af.cols());
  for (Eigen::Index j = 0; j < Af.cols(); ++j) out[j] = Af.col(j).dot(y);
  return true;
}

bool minNormSolve(const StructureMatrix& A, const Wrench& rhs, CableVector& out) noexcept {
  switch (A.rows()) {
    case 2:
      return minNormSolveFixed<2>(A, rhs, out);
    case 3:
      return minNormSolveFixed<3>(A, rhs, out);
    case 6:
      return minNormSolveFixed<6>(A, rhs, out);
    default:
      break;
  }
  if (A.rows() == 0) {
    out.setZero(A.cols());
    return true;
  }
  const DofMatrix G = A.lazyProduct(A.transpose());
  const Eigen::LLT<DofMatrix> llt(G);
  if (llt.info() != Eigen::Success) return false;
  const double lmin = llt.matrixLLT().diagonal().minCoeff(),
               lmax = llt.matrixLLT().diagonal().maxCoeff();
  if (!(lmin > 1e-7 * lmax)) return false;
  const Wrench y = llt.solve(rhs);
  out.noalias() = A.transpose().lazyProduct(y);
  return true;
}

/// Determinant of A without column skip (m x m, n = m + 1).
double minorDeterminant(const StructureMatrix& A, int skip) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  if (m == 2) {
    Eigen::Matrix2d B;
    for (int j = 0, c = 0; j < n; ++j)
      if (j != skip) B.col(c++) = A.col(j);
    return B.determinant();
  }
  if (m == 3) {
    Eigen::Matrix3d B;
    for (int j = 0, c = 0; j < n; ++j)
      if (j != skip) B.col(c++) = A.col(j);
    return B.determinant();
  }
  DofMatrix B(m, m);
  for (int j = 0, c = 0; j < n; ++j)
    if (j != skip) B.col(c++) = A.col(j);
  return B.determinant();
}

/// Signed minors h_i = (-1)^i det(A_i) (i from 0): A h = 0 for n = m + 1 (thesis (5.45)).
void signedMinors(const StructureMatrix& A, CableVector& h) noexcept {
  const int n = static_cast<int>(A.cols());
  h.resize(n);
  for (int i = 0; i < n; ++i) h[i] = (i % 2 == 0 ? 1.0 : -1.0) * minorDeterminant(A, i);
}

/// Solution of A f = w with f_skip = 0 (A without column skip is square and regular).
void particularWithZero(const StructureMatrix& A, const Wrench& w, int skip,
                        CableVector& f) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  f.setZero(n);
  if (m == 2) {
    Eigen::Matrix2d B;
    for (int j = 0, c = 0; j < n; ++j)
      if (j != skip) B.col(c++) = A.col(j);
    const Eigen::Vector2d y = B.inverse() * Eigen::Vector2d(w);
    for (int j = 0, c = 0; j < n; ++j)
      if (j != skip) f[j] = y[c++];
    return;
  }
  if (m == 3) {
    Eigen::Matrix3d B;
    for (int j = 0, c = 0; j < n; ++j)
      if (j != skip) B.col(c++) = A.col(j);
    const Eigen::Vector3d y = B.inverse() * Eigen::Vector3d(w);
    for (int j = 0, c = 0; j < n; ++j)
      if (j != skip) f[j] = y[c++];
    return;
  }
  DofMatrix B(m, m);
  for (int j = 0, c = 0; j < n; ++j)
    if (j != skip) B.col(c++) = A.col(j);
  const Wrench y = B.partialPivLu().solve(w);
  for (int j = 0, c = 0; j < n; ++j)
    if (j != skip) f[j] = y[c++];
}

/// The whole CRPM closed form (5.44)-(5.45) with fixed sizes (m = M): status, f and residual.
template <int M>
void crpmFixed(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
               const CableVector& f_max, TensionResult& result) noexcept {
  constexpr int N = M + 1;
  const Eigen::Matrix<double, M, N> Af = A;
  const Eigen::Matrix<double, M, 1> wf = w;
  Eigen::Matrix<double, M, M> B;
  Eigen::Matrix<double, N, 1> h, f = Eigen::Matrix<double, N, 1>::Zero();
  for (int i = 0; i < N; ++i) {
    for (int j = 0, c = 0; j < N; ++j)
      if (j != i) B.col(c++) = Af.col(j);
    h[i] = (i % 2 == 0 ? 1.0 : -1.0) * B.determinant();  // thesis (5.45)
  }
  int best = 0;
  const double hmax = h.cwiseAbs().maxCoeff(&best);
  const double amax = Af.cwiseAbs().maxCoeff();
  double amaxPow = 1.0;
  for (int k = 0; k < M; ++k) amaxPow *= amax;
  if (!(hmax > 1e-12 * amaxPow)) return setFailure(result, TensionStatus::RankDeficient, N);
  for (int j = 0, c = 0; j < N; ++j)
    if (j != best) B.col(c++) = Af.col(j);
  const Eigen::Matrix<double, M, 1> y = B.inverse() * wf;  // f~_i of (5.44), i = best
  for (int j = 0, c = 0; j < N; ++j)
    if (j != best) f[j] = y[c++];
  if (h[best] < 0) h = -h;
  result.iterations = 0;
  if (!(h.minCoeff() > 1e-12 * hmax)) {
    result.status = TensionStatus::NotWrenchClosed;
  } else {
    double beta = -kInf;  // thesis (5.44)
    for (int t = 0; t < N; ++t) beta = std::max(beta, (f_min[t] - f[t]) / h[t]);
    f += beta * h;
    double scale = 1.0;
    for (int t = 0; t < N; ++t)
      if (std::isfinite(f_max[t])) scale = std::max(scale, std::abs(f_max[t]));
    result.status = TensionStatus::Ok;
    for (int t = 0; t < N; ++t) {
      f[t] = std::max(f[t], f_min[t]);  // exact at the cable that defines beta
      if (f[t] > f_max[t] + 1e-10 * scale) result.status = TensionStatus::Infeasible;
    }
  }
  result.f = f;
  result.residual = (Af * f - wf).norm();
}

/// Goldfarb-Idnani dual active-set method for min 1/2 |f - r|^2 s.t. A f = w, lo <= f <= hi
/// (Goldfarb & Idnani 1983 with G = I, so J starts as the identity).
void dualActiveSet(const StructureMatrix& A, const Wrench& w, const CableVector& lo,
                   const CableVector& hi, const CableVector& r, const TensionOptions& opt,
                   MinimumNormResult& res) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  res.iterations = 0;
  res.residual = 0.0;
  res.active.setZero(std::max(n, 0));
  res.multipliers.setZero(std::max(m, 0));
  res.bound_multipliers.setZero(std::max(n, 0));
  TensionStatus st = checkInputs(A, w, lo, hi, true);
  if (st == TensionStatus::Ok && (r.size() != n)) st = TensionStatus::WrongSize;
  if (st == TensionStatus::Ok && !r.allFinite()) st = TensionStatus::NonFinite;
  if (st == TensionStatus::Ok &&
      !(opt.max_iterations >= 1 && opt.tolerance > 0.0 && opt.tolerance < 1e-2))
    st = TensionStatus::WrongSize;  // invalid options (validate() says why); no allocation here
  if (st != TensionStatus::Ok) {
    res.status = st;
    res.f.setZero(std::max(n, 0));
    return;
  }

  double scale = 1.0;
  for (int i = 0; i < n; ++i) {
    scale = std::max(scale, std::abs(r[i]));
    if (std::isfinite(lo[i])) scale = std::max(scale, std::abs(lo[i]));
    if (std::isfinite(hi[i])) scale = std::max(scale, std::abs(hi[i]));
  }
  const double amax = A.size() ? A.cwiseAbs().maxCoeff() : 0.0;
  const double tolx = opt.tolerance * scale;
  const double wmax = m ? w.cwiseAbs().maxCoeff() : 0.0;
  const double toleq = opt.tolerance * std::max({1.0, wmax, amax * scale * n});

  SquareCable J = SquareCable::Identity(n, n);
  SquareCable R(n, n);
  CableVector x = r, d(n), z(n), rr(n);
  std::array<int, kMaxCables> act{};   // active constraint ids: j < m equality, m + i lower,
  std::array<double, kMaxCables> u{};  // m + n + i upper; u their multipliers
  std::array<double, kMaxDof> sgn{};
  int q = 0;
  for (int i = 0; i < n; ++i)
    if (lo[i] > hi[i]) st = TensionStatus::Infeasible;

  // d = J^T n_p for constraint id.
  auto normalProduct = [&](int id) {
    if (id < m) {
      for (int k = 0; k < n; ++k) d[k] = sgn[static_cast<size_t>(id)] * A.row(id).dot(J.col(k));
    } else if (id < m + n) {
      d = J.row(id - m).transpose();
    } else {
      d = -J.row(id - m - n).transpose();
    }
  };
  // z = J2 J2^T n_p and rr = R^-1 J1^T n_p; returns |J2^T n_p|^2 = z . n_p.
  auto step = [&]() {
    double zz = 0.0;
    z.setZero();
    for (int k = q; k < n; ++k) {
      z += d[k] * J.col(k);
      zz += d[k] * d[k];
    }
    for (int i = q - 1; i >= 0; --i) {
      double s = d[i];
      for (int k = i + 1; k < q; ++k) s -= R(i, k) * rr[k];
      rr[i] = s / R(i, i);
    }
    return zz;
  };
  // Adds the constraint whose d = J^T n_p is current: rotate d(q+1..n-1) into d(q).
  auto add = [&](int id, double mult) {
    for (int k = n - 1; k > q; --k) {
      const double a = d[k - 1], b = d[k];
      if (b == 0.0) continue;
      const double h = std::hypot(a, b), c = a / h, s = b / h;
      d[k - 1] = h;
      d[k] = 0.0;
      for (int i = 0; i < n; ++i) {
        const double p = J(i, k - 1), t = J(i, k);
        J(i, k - 1) = c * p + s * t;
        J(i, k) = -s * p + c * t;
      }
    }
    for (int i = 0; i <= q; ++i) R(i, q) = d[i];
    act[static_cast<size_t>(q)] = id;
    u[static_cast<size_t>(q)] = mult;
    ++q;
  };
  // Drops active constraint at position k and restores R to triangular form.
  auto drop = [&](int k) {
    for (int j = k; j < q - 1; ++j) {
      for (int i = 0; i <= j + 1; ++i) R(i, j) = R(i, j + 1);
      act[static_cast<size_t>(j)] = act[static_cast<size_t>(j + 1)];
      u[static_cast<size_t>(j)] = u[static_cast<size_t>(j + 1)];
    }
    --q;
    for (int j = k; j < q; ++j) {
      const double a = R(j, j), b = R(j + 1, j);
      if (b == 0.0) continue;
      const double h = std::hypot(a, b), c = a / h, s = b / h;
      for (int col = j; col < q; ++col) {
        const double p = R(j, col), t = R(j + 1, col);
        R(j, col) = c * p + s * t;
        R(j + 1, col) = -s * p + c * t;
      }
      R(j + 1, j) = 0.0;
      for (int i = 0; i < n; ++i) {
        const double p = J(i, j), t = J(i, j + 1);
        J(i, j) = c * p + s * t;
        J(i, j + 1) = -s * p + c * t;
      }
    }
  };

  // Equality constraints first; a dependent row must already hold.
  for (int j = 0; j < m && st == TensionStatus::Ok; ++j) {
    const double s = A.row(j).dot(x) - w[j];
    sgn[static_cast<size_t>(j)] = s > 0 ? -1.0 : 1.0;
    normalProduct(j);
    const double zz = step();
    const double nn = A.row(j).squaredNorm();
    if (!(zz > 1e-20 * nn) || nn == 0.0) {
      if (std::abs(s) > toleq) st = TensionStatus::Infeasible;  // w outside the range of A
      continue;
    }
    const double t = std::abs(s) / zz;
    x += t * z;
    for (int k = 0; k < q; ++k) u[static_cast<size_t>(k)] -= t * rr[k];
    add(j, t);
    ++res.iterations;
  }

  // Bound constraints: add the most violated one until none is violated.
  while (st == TensionStatus::Ok) {
    int p = -1;
    double vmax = tolx;
    for (int i = 0; i < n; ++i) {
      if (res.active[i] != 0) continue;
      if (lo[i] - x[i] > vmax) vmax = lo[i] - x[i], p = m + i;
      if (x[i] - hi[i] > vmax) vmax = x[i] - hi[i], p = m + n + i;
    }
    if (p < 0) break;
    const bool lower = p < m + n;
    const int ip = lower ? p - m : p - m - n;
    double uplus = 0.0;
    for (;;) {
      if (++res.iterations > opt.max_iterations) {
        st = TensionStatus::MaxIterations;
        break;
      }
      normalProduct(p);
      const double zz = step();
      const double cp = lower ? x[ip] - lo[ip] : hi[ip] - x[ip];
      double t1 = kInf;
      int kd = -1;
      for (int k = 0; k < q; ++k) {
        if (act[static_cast<size_t>(k)] < m || !(rr[k] > 1e-12)) continue;
        const double ratio = u[static_cast<size_t>(k)] / rr[k];
        if (ratio < t1) t1 = ratio, kd = k;
      }
      const double t2 = zz > 1e-20 ? -cp / zz : kInf;
      if (t1 == kInf && t2 == kInf) {
        st = TensionStatus::Infeasible;
        break;
      }
      const double t = std::min(t1, t2);
      if (t2 < kInf) x += t * z;
      for (int k = 0; k < q; ++k) u[static_cast<size_t>(k)] -= t * rr[k];
      uplus += t;
      if (t2 <= t1) {
        add(p, uplus);
        res.active[ip] = lower ? -1 : 1;
        break;
      }
      const int id = act[static_cast<size_t>(kd)];
      res.active[id >= m + n ? id - m - n : id - m] = 0;
      drop(kd);
    }
  }

  res.status = st;
  res.f = x;
  for (int i = 0; i < n; ++i) {
    res.f[i] = std::clamp(res.f[i], std::min(lo[i], hi[i]), std::max(lo[i], hi[i]));
    if (res.active[i] < 0) res.f[i] = lo[i];
    if (res.active[i] > 0) res.f[i] = hi[i];
  }
  for (int k = 0; k < q; ++k) {
    const int id = act[static_cast<size_t>(k)];
    const double uk = u[static_cast<size_t>(k)];
    if (id < m) {
      res.multipliers[id] = sgn[static_cast<size_t>(id)] * uk;
    } else if (id < m + n) {
      res.bound_multipliers[id - m] = uk;
    } else {
      res.bound_multipliers[id - m - n] = -uk;
    }
  }
  res.residual = residualNorm(A, res.f, w);
}

}  // namespace

void minimumNormTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                         const CableVector& f_max, const TensionOptions& options,
                         MinimumNormResult& result) noexcept {
  const CableVector zero = CableVector::Zero(A.cols());
  dualActiveSet(A, w, f_min, f_max, zero, options, result);
}

void nearestTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                     const CableVector& f_max, const CableVector& f_ref,
                     const TensionOptions& options, MinimumNormResult& result) noexcept {
  dualActiveSet(A, w, f_min, f_max, f_ref, options, result);
}

void rowSpaceNearestTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                             const CableVector& f_max, const CableVector& f_ref,
                             const TensionOptions& options, double rank_tolerance,
                             MinimumNormResult& result, double& dropped) noexcept {
  dropped = 0.0;
  const Eigen::Index m = A.rows();
  if (m == 0 || A.cols() == 0 || w.size() != m || !A.allFinite() || !w.allFinite() ||
      !(rank_tolerance >= 0))
    return nearestTensions(A, w, f_min, f_max, f_ref, options, result);  // it reports the input
  Eigen::JacobiSVD<StructureMatrix> svd(A, Eigen::ComputeFullU);
  const auto& sv = svd.singularValues();
  Eigen::Index rank = 0;
  while (rank < sv.size() && sv[rank] > rank_tolerance * sv[0]) ++rank;
  if (rank == m) return nearestTensions(A, w, f_min, f_max, f_ref, options, result);
  const auto U = svd.matrixU();
  double off = 0.0;
  for (Eigen::Index j = rank; j < m; ++j) off += std::pow(U.col(j).dot(w), 2);
  dropped = std::sqrt(off);
  StructureMatrix Ar(rank, A.cols());
  Wrench wr(rank);
  for (Eigen::Index j = 0; j < rank; ++j) {
    Ar.row(j) = U.col(j).transpose() * A;
    wr[j] = U.col(j).dot(w);
  }
  nearestTensions(Ar, wr, f_min, f_max, f_ref, options, result);
  Wrench y = Wrench::Zero(m);  // the multipliers back on the rows of A
  for (Eigen::Index j = 0; j < rank && j < result.multipliers.size(); ++j)
    y += result.multipliers[j] * U.col(j);
  result.multipliers = y;
  result.residual = residualNorm(A, result.f, w);
}

void crpmClosedFormTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                            const CableVector& f_max, TensionResult& result) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  TensionStatus st = checkInputs(A, w, f_min, f_max, true);
  if (st == TensionStatus::Ok && n != m + 1) st = TensionStatus::WrongSize;
  if (st == TensionStatus::Ok && !f_min.allFinite()) st = TensionStatus::NonFinite;
  if (st != TensionStatus::Ok) return setFailure(result, st, n);
  if (m == 2) return crpmFixed<2>(A, w, f_min, f_max, result);
  if (m == 3) return crpmFixed<3>(A, w, f_min, f_max, result);
  result.iterations = 0;
  CableVector h;
  {
    signedMinors(A, h);  // thesis (5.45)
    int b = 0;
    h.cwiseAbs().maxCoeff(&b);
    particularWithZero(A, w, b, result.f);  // f~_i of (5.44), i = best-conditioned minor
  }
  const double hmax = h.cwiseAbs().maxCoeff();
  double amaxPow = 1.0;
  const double amax = A.cwiseAbs().maxCoeff();
  for (int k = 0; k < m; ++k) amaxPow *= amax;
  if (!(hmax > 1e-12 * amaxPow)) return setFailure(result, TensionStatus::RankDeficient, n);
  if (h.sum() < 0) h = -h;
  if (!(h.minCoeff() > 1e-12 * hmax)) {
    result.status = TensionStatus::NotWrenchClosed;
    result.residual = residualNorm(A, result.f, w);
    return;
  }
  double beta = -kInf;  // thesis (5.44)
  for (int t = 0; t < n; ++t) beta = std::max(beta, (f_min[t] - result.f[t]) / h[t]);
  result.f += beta * h;
  double scale = 1.0;
  for (int t = 0; t < n; ++t)
    if (std::isfinite(f_max[t])) scale = std::max(scale, std::abs(f_max[t]));
  result.status = TensionStatus::Ok;
  for (int t = 0; t < n; ++t) {
    result.f[t] = std::max(result.f[t], f_min[t]);  // exact at the cable that defines beta
    if (result.f[t] > f_max[t] + 1e-10 * scale) result.status = TensionStatus::Infeasible;
  }
  result.residual = residualNorm(A, result.f, w);
}

void pottClosedFormTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                            const CableVector& f_max, TensionResult& result) noexcept {
  const int n = static_cast<int>(A.cols());
  const TensionStatus st = checkInputs(A, w, f_min, f_max, false);
  if (st != TensionStatus::Ok) return setFailure(result, st, n);
  result.iterations = 0;
  const CableVector fm = 0.5 * (f_min + f_max);
  CableVector fv(n);
  if (!minNormSolve(A, w - times(A, fm), fv)) {  // Pott: f_v = A^+ (w - A f_m)
    setFailure(result, TensionStatus::RankDeficient, n);
    result.f = fm;
    return;
  }
  result.f = fm + fv;
  const double tol =
      1e-10 * std::max({1.0, f_max.cwiseAbs().maxCoeff(), f_min.cwiseAbs().maxCoeff()});
  const bool inside =
      ((result.f - f_min).array() >= -tol).all() && ((f_max - result.f).array() >= -tol).all();
  result.status = inside ? TensionStatus::Ok : TensionStatus::Infeasible;
  result.residual = residualNorm(A, result.f, w);
}

void improvedPottClosedFormTensions(const StructureMatrix& A, const Wrench& w,
                                    const CableVector& f_min, const CableVector& f_max,
                                    TensionResult& result) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  const TensionStatus st = checkInputs(A, w, f_min, f_max, false);
  if (st != TensionStatus::Ok) return setFailure(result, st, n);
  const double tol =
      1e-10 * std::max({1.0, f_max.cwiseAbs().maxCoeff(), f_min.cwiseAbs().maxCoeff()});
  result.iterations = 0;
  result.f = 0.5 * (f_min + f_max);
  Eigen::Matrix<bool, Eigen::Dynamic, 1, 0, kMaxCables, 1> fixed(n);
  fixed.setConstant(false);
  std::array<int, kMaxCables> idx{};
  StructureMatrix Af(m, n);
  CableVector fmf(n), fv(n);
  for (;;) {
    int k = 0;
    Wrench wr = w;
    for (int i = 0; i < n; ++i) {
      if (fixed[i]) {
        wr -= A.col(i) * result.f[i];
      } else {
        idx[static_cast<size_t>(k++)] = i;
      }
    }
    if (k < m) {  // fewer free cables than DOF: the redundancy is exhausted
      result.status = TensionStatus::Infeasible;
      break;
    }
    Af.resize(m, k);
    fmf.resize(k);
    for (int c = 0; c < k; ++c) {
      const int i = idx[static_cast<size_t>(c)];
      Af.col(c) = A.col(i);
      fmf[c] = 0.5 * (f_min[i] + f_max[i]);
    }
    if (!minNormSolve(Af, wr - times(Af, fmf), fv)) {  // Pott's closed form on the free cables
      result.status = k == n ? TensionStatus::RankDeficient : TensionStatus::Infeasible;
      break;
    }
    int worst = -1;
    double vmax = tol;
    for (int c = 0; c < k; ++c) {
      const int i = idx[static_cast<size_t>(c)];
      result.f[i] = fmf[c] + fv[c];
      const double v = std::max(f_min[i] - result.f[i], result.f[i] - f_max[i]);
      if (v > vmax) vmax = v, worst = i;
    }
    if (worst < 0) {
      result.status = TensionStatus::Ok;
      break;
    }
    // Pott 2014: fix the most violating cable at its bound and recompute on the rest.
    result.f[worst] = result.f[worst] < f_min[worst] ? f_min[worst] : f_max[worst];
    fixed[worst] = true;
    ++result.iterations;
  }
  for (int i = 0; i < n; ++i)
    if (result.status == TensionStatus::Ok)
      result.f[i] = std::clamp(result.f[i], f_min[i], f_max[i]);
  result.residual = residualNorm(A, result.f, w);
}

void nullSpaceTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                       const CableVector& f_max, LambdaChoice choice,
                       NullSpaceResult& result) noexcept {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  TensionStatus st = checkInputs(A, w, f_min, f_max, true);
  if (st == TensionStatus::Ok && n != m + 1) st = TensionStatus::WrongSize;
  result.lambda_min = result.lambda_max = result.lambda = 0.0;
  result.particular.setZero(std::max(n, 0));
  result.null_vector.setZero(std::max(n, 0));
  if (st != TensionStatus::Ok) return setFailure(result, st, n);
  result.iterations = 0;
  if (!minNormSolve(A, w, result.particular))  // T_p = (J^T)^+ (...) of Ennaiem (7)
    return setFailure(result, TensionStatus::RankDeficient, n);
  signedMinors(A, result.null_vector);  // Null(J^T): the signed minors span the kernel
  const double hn = result.null_vector.norm();
  if (!(hn > 0)) return setFailure(result, TensionStatus::RankDeficient, n);
  result.null_vector /= hn;
  if (result.null_vector.sum() < 0) result.null_vector = -result.null_vector;
  const CableVector& tp = result.particular;
  const CableVector& N = result.null_vector;
  double scale = 1.0;
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(f_min[i])) scale = std::max(scale, std::abs(f_min[i]));
    if (std::isfinite(f_max[i])) scale = std::max(scale, std::abs(f_max[i]));
  }
  const double tol = 1e-10 * scale;
  double lo = -kInf, hi = kInf;
  bool feasible = true;
  for (int i = 0; i < n; ++i) {  // Ennaiem (8): f_min <= T_p,i + lambda N_i <= f_max
    if (std::abs(N[i]) > 1e-12) {
      const double a = (f_min[i] - tp[i]) / N[i], b = (f_max[i] - tp[i]) / N[i];
      lo = std::max(lo, std::min(a, b));
      hi = std::min(hi, std::max(a, b));
    } else if (tp[i] < f_min[i] - tol || tp[i] > f_max[i] + tol) {
      feasible = false;
    }
  }
  const double ltol = tol / std::max(N.cwiseAbs().maxCoeff(), 1e-12);
  if (lo > hi && lo <= hi + ltol) lo = hi = 0.5 * (lo + hi);
  feasible = feasible && lo <= hi;
  result.lambda_min = lo;
  result.lambda_max = hi;
  if (!feasible) {
    result.lambda = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 0.0;
  } else if (choice == LambdaChoice::MinimumNorm || !std::isfinite(lo) || !std::isfinite(hi)) {
    result.lambda = std::clamp(0.0, lo, hi);
  } else {
    result.lambda = 0.5 * (lo + hi);
  }
  result.f = tp + result.lambda * N;
  result.status = feasible ? TensionStatus::Ok : TensionStatus::Infeasible;
  result.residual = residualNorm(A, result.f, w);
}

SaturationResult saturationScaling(const CableVector& f, const CableVector& f0,
                                   const CableVector& f_max) noexcept {
  SaturationResult r;
  r.f = f;
  if (f0.size() != f.size() || f_max.size() != f.size()) {
    r.valid = false;
    return r;
  }
  double s = 1.0;  // thesis 5.7: the most stressed cable is kept at f_max
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    if (f0[i] > f_max[i] || !std::isfinite(f[i])) {
      r.valid = false;
    } else if (f[i] > f_max[i]) {
      s = std::min(s, (f_max[i] - f0[i]) / (f[i] - f0[i]));
    }
  }
  r.scaled = s < 1.0;
  r.valid = r.valid && s > 0.0;
  r.scale = r.valid ? s : 0.0;
  if (!r.valid || !r.scaled) return r;
  r.f = f0 + s * (f - f0);
  if (r.scaled)  // exact at the critical cable(s)
    for (Eigen::Index i = 0; i < f.size(); ++i) r.f[i] = std::min(r.f[i], f_max[i]);
  return r;
}

SaturationResult saturationScaling(const CableVector& f, const CableVector& f_max) noexcept {
  return saturationScaling(f, CableVector::Zero(f.size()), f_max);
}

}  // namespace cablekit
