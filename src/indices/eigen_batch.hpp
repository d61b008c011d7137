// Smallest-over-largest eigenvalue ratios of many symmetric 3x3 matrices at once, for the hot
// loop of task-based design (Ennaiem (12)-(13)). The characteristic cubic is solved in closed
// form without acos and cos, so the loop vectorises; derivation in docs/task-design.md
// ("Speed: the eigenvalue ratios").
#pragma once

namespace cablekit::detail {

/// Symmetric 3x3 matrices in structure-of-arrays form: entries 00, 11, 22, 01, 02, 12.
struct Sym3Batch {
  static constexpr int kCapacity = 64;  ///< Matrices per batch.
  double a00[kCapacity], a11[kCapacity], a22[kCapacity];
  double a01[kCapacity], a02[kCapacity], a12[kCapacity];
  /// Stores S (entries as above) at slot k.
  void set(int k, double s00, double s11, double s22, double s01, double s02, double s12) noexcept {
    a00[k] = s00, a11[k] = s11, a22[k] = s22, a01[k] = s01, a02[k] = s02, a12[k] = s12;
  }
};

/// out[k] = max(lambda_min, 0) / lambda_max of the first n matrices (n <= kCapacity); 1 for a
/// multiple of the identity, 0 when the trace is not positive.
void eigenRatios3(const Sym3Batch& m, int n, double* out) noexcept;

/// cos(acos(r) / 3) for r in [-1, 1] (the largest root of 4 x^3 - 3 x = r), within 1e-15.
double cosThirdAcos(double r) noexcept;

}  // namespace cablekit::detail
