// Batched closed-form eigenvalue ratios (src/indices/eigen_batch.hpp; docs/task-design.md).
//
// S = q I + p B with q = tr(S) / 3, p^2 = |S - q I|_F^2 / 6, det B = 2 r: the eigenvalues are
// q + 2 p x for the three roots x of 4 x^3 - 3 x = r (cos 3 phi = r). The largest root is
// c(r) = cos(acos(r) / 3) and, the cubic being odd, the smallest is -c(-r). With
// h = sqrt((1 + r) / 2) = cos(acos(r) / 2), c = T(h) = cos(2/3 acos h): T is analytic on [0, 1]
// (at h = 1 it is even in the square root of 1 - h) with its nearest singularity at h = -1, so
// its Chebyshev interpolant on [0, 1] converges as (3 + 2 sqrt 2)^-k: degree 17 reaches 2e-15.
// The interpolant is built once, in long double, and evaluated as a polynomial in t = 2 h - 1 by
// Estrin's scheme (its monomial coefficients decay, so the conversion loses nothing).
#include "eigen_batch.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace cablekit::detail {

namespace {

constexpr int kDegree = 17;
using Coefficients = std::array<double, kDegree + 1>;

/// Monomial coefficients in t = 2 h - 1 of the Chebyshev interpolant of T(h) on [0, 1].
Coefficients makeCoefficients() {
  constexpr int N = kDegree + 1;
  using LD = long double;
  std::array<LD, N> cheb{};
  for (int j = 0; j < N; ++j) {  // Chebyshev points of the first kind
    const LD th = std::numbers::pi_v<LD> * (j + LD(0.5)) / N;
    const LD t = std::cos(th), h = (t + 1) / 2;
    const LD f = std::cos(LD(2) / 3 * std::acos(h));
    for (int k = 0; k < N; ++k) cheb[static_cast<size_t>(k)] += 2 * f * std::cos(k * th) / N;
  }
  cheb[0] /= 2;
  // sum_k cheb_k T_k(t) in monomials: T_{k+1} = 2 t T_k - T_{k-1}.
  std::array<LD, N> mono{}, prev{}, cur{}, next{};
  prev[0] = 1, cur[1] = 1;
  mono[0] = cheb[0], mono[1] = cheb[1];
  for (int k = 2; k < N; ++k) {
    next.fill(0);
    for (int i = 0; i + 1 < N; ++i)
      next[static_cast<size_t>(i + 1)] = 2 * cur[static_cast<size_t>(i)];
    for (int i = 0; i < N; ++i) next[static_cast<size_t>(i)] -= prev[static_cast<size_t>(i)];
    for (int i = 0; i < N; ++i)
      mono[static_cast<size_t>(i)] += cheb[static_cast<size_t>(k)] * next[static_cast<size_t>(i)];
    prev = cur, cur = next;
  }
  Coefficients c{};
  for (int i = 0; i < N; ++i)
    c[static_cast<size_t>(i)] = static_cast<double>(mono[static_cast<size_t>(i)]);
  return c;
}

const Coefficients kCoefficients = makeCoefficients();

/// c(r) by Estrin's scheme (degree 17: 9 pairs, then t^2, t^4, t^8, t^16).
inline double cosThird(double r, const double* c) noexcept {
  const double h = std::sqrt(std::max(0.5 * (1.0 + r), 0.0)), t = 2.0 * h - 1.0;
  const double t2 = t * t, t4 = t2 * t2, t8 = t4 * t4, t16 = t8 * t8;
  const double p0 = c[0] + c[1] * t, p1 = c[2] + c[3] * t, p2 = c[4] + c[5] * t;
  const double p3 = c[6] + c[7] * t, p4 = c[8] + c[9] * t, p5 = c[10] + c[11] * t;
  const double p6 = c[12] + c[13] * t, p7 = c[14] + c[15] * t, p8 = c[16] + c[17] * t;
  const double q0 = p0 + p1 * t2, q1 = p2 + p3 * t2, q2 = p4 + p5 * t2, q3 = p6 + p7 * t2;
  return (q0 + q1 * t4) + (q2 + q3 * t4) * t8 + p8 * t16;
}

}  // namespace

double cosThirdAcos(double r) noexcept {
  return cosThird(std::clamp(r, -1.0, 1.0), kCoefficients.data());
}

// Branch-free so that the compiler vectorises the loop (this file is built without
// -ftrapping-math, see src/CMakeLists.txt); on x86-64 a second clone uses AVX2 and FMA.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void eigenRatios3(const Sym3Batch& m, int n, double* out) noexcept {
  double c[kDegree + 1];
  std::copy(kCoefficients.begin(), kCoefficients.end(), c);
  for (int k = 0; k < n; ++k) {
    const double s00 = m.a00[k], s11 = m.a11[k], s22 = m.a22[k];
    const double b01 = m.a01[k], b02 = m.a02[k], b12 = m.a12[k];
    const double q = (s00 + s11 + s22) * (1.0 / 3.0);
    const double d0 = s00 - q, d1 = s11 - q, d2 = s22 - q;
    const double p2 =
        (d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (b01 * b01 + b02 * b02 + b12 * b12)) * (1.0 / 6.0);
    const double p = std::sqrt(p2);
    // det(S - q I) = 2 r p^3
    const double det =
        d0 * (d1 * d2 - b12 * b12) - b01 * (b01 * d2 - b12 * b02) + b02 * (b01 * b12 - d1 * b02);
    const bool isotropic = p2 <= 1e-30 * q * q;
    const double r = std::clamp(det / (isotropic ? 1.0 : 2.0 * p2 * p), -1.0, 1.0);
    const double lmax = q + 2.0 * p * cosThird(r, c), lmin = q - 2.0 * p * cosThird(-r, c);
    const double ratio = std::max(lmin, 0.0) / std::max(lmax, 1e-300);
    out[k] = !(q > 0) ? 0.0 : isotropic ? 1.0 : ratio;
  }
}

}  // namespace cablekit::detail
