// Tension distribution: cable tensions f with A f = w and f_min <= f <= f_max (thesis 5.6.5,
// (5.39)-(5.45); Ennaiem (7)-(8); Pott's closed forms), and saturation scaling (thesis 5.7).
// Convention everywhere: w is the wrench the cables exert on the platform, F = A f (thesis (5.39));
// for Pott's convention A f + w_ext = 0 pass w = -w_ext. All solvers are real-time: noexcept,
// allocation-free (fixed-capacity Eigen types), and report a status.
#pragma once

#include <cstdint>
#include <string>

#include "cablekit/types.hpp"

namespace cablekit {

/// Outcome of a tension-distribution call.
enum class TensionStatus {
  Ok,               ///< f satisfies A f = w and the bounds (to tolerance).
  Infeasible,       ///< No tensions within the bounds produce w (for the closed forms: none found).
  NotWrenchClosed,  ///< CRPM closed form: the null vector of A is not strictly of one sign.
  RankDeficient,    ///< A has rank < m where the method needs full row rank.
  WrongSize,        ///< Inconsistent sizes, or a method for n = m + 1 called with another n.
  NonFinite,        ///< An input entry was NaN or infinite.
  MaxIterations,    ///< Iteration limit reached (should not happen with the defaults).
};
/// Readable name of a status.
const char* toString(TensionStatus s);

/// Options of the exact solvers (minimumNormTensions, nearestTensions).
struct TensionOptions {
  int max_iterations = 200;  ///< Active-set changes before MaxIterations.
  double tolerance = 1e-10;  ///< Relative feasibility tolerance (scaled by the bound magnitudes).
  /// Returns an empty string when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Result of a tension-distribution call.
struct TensionResult {
  TensionStatus status = TensionStatus::Infeasible;
  CableVector f;          ///< Tensions (N); well defined (finite, size n) on every status.
  double residual = 0.0;  ///< |A f - w| (Euclidean).
  int iterations = 0;     ///< Active-set changes, cables fixed, or 0 for closed forms.
  bool ok() const { return status == TensionStatus::Ok; }
};

/// Which bound of each cable is active: -1 at f_min, +1 at f_max, 0 strictly inside.
using ActiveSet = Eigen::Matrix<std::int8_t, Eigen::Dynamic, 1, 0, kMaxCables, 1>;

/// Result of the exact solvers, with the KKT multipliers that certify optimality:
/// f - f_ref = A^T y + z, z_i >= 0 only at f_min, z_i <= 0 only at f_max, z_i = 0 when free.
struct MinimumNormResult : TensionResult {
  ActiveSet active;               ///< Active bounds at the solution.
  Wrench multipliers;             ///< y: multipliers of A f = w.
  CableVector bound_multipliers;  ///< z: multipliers of the bounds (sign as above).
};

/// Exact min |f|_2 s.t. A f = w, f_min <= f <= f_max (thesis (5.43)); any n <= 12, m <= 6.
/// Goldfarb-Idnani dual active-set method (finite, exact up to rounding); Infeasible when no
/// such f exists.
void minimumNormTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                         const CableVector& f_max, const TensionOptions& options,
                         MinimumNormResult& result) noexcept;
/// Exact min |f - f_ref|_2 s.t. A f = w, f_min <= f <= f_max (e.g. f_ref = (f_min + f_max) / 2).
void nearestTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                     const CableVector& f_max, const CableVector& f_ref,
                     const TensionOptions& options, MinimumNormResult& result) noexcept;

/// nearestTensions on the row space of A: the exact solvers need independent rows, and a robot
/// whose A has rank r < m (CUBE^2 at zero orientation: rank 5) has dependent ones. The rows are
/// reduced to U_r^T A with U_r the left singular vectors whose singular values exceed
/// rank_tolerance sigma_max; the part of w outside their span cannot be exerted and is dropped,
/// its norm returned in `dropped` (Ok means A f equals w less that part). Full rank:
/// nearestTensions.
void rowSpaceNearestTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                             const CableVector& f_max, const CableVector& f_ref,
                             const TensionOptions& options, double rank_tolerance,
                             MinimumNormResult& result, double& dropped) noexcept;

/// CRPM closed form, thesis (5.44)-(5.45), n = m + 1: f = f~_i + beta h with h the signed-minor
/// null vector made positive and beta = max_t (f_min - f~_i(t)) / h(t), the smallest beta with
/// f >= f_min (for f_min >= 0 also the minimum-norm one); Infeasible when then some f > f_max.
void crpmClosedFormTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                            const CableVector& f_max, TensionResult& result) noexcept;

/// Pott's closed form: f = f_m + A^+ (w - A f_m), f_m = (f_min + f_max) / 2 (Pott 2009, with
/// F = A f); Infeasible when f leaves the bounds (f is still returned).
void pottClosedFormTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                            const CableVector& f_max, TensionResult& result) noexcept;
/// Pott's improved closed form (Pott 2014): while the closed form violates a bound, fix the cable
/// with the largest violation at that bound and repeat on the remaining cables; Infeasible when
/// fewer than m cables remain free or the square remainder violates a bound. Sound (every Ok
/// result is feasible) but may miss feasible cases that minimumNormTensions finds.
void improvedPottClosedFormTensions(const StructureMatrix& A, const Wrench& w,
                                    const CableVector& f_min, const CableVector& f_max,
                                    TensionResult& result) noexcept;

/// How nullSpaceTensions picks lambda inside the feasible interval.
enum class LambdaChoice {
  Centre,       ///< Midpoint of [lambda_min, lambda_max].
  MinimumNorm,  ///< The point of the interval closest to 0: min |f| (A^+ w is orthogonal to N).
};

/// Result of nullSpaceTensions.
struct NullSpaceResult : TensionResult {
  CableVector particular;   ///< T_p = A^+ w (Ennaiem (7)).
  CableVector null_vector;  ///< Unit null vector N of A (signed minors, sign with sum >= 0).
  double lambda_min = 0.0;  ///< Feasible interval of (8): f_min <= T_p + lambda N <= f_max.
  double lambda_max = 0.0;  ///< (empty, lambda_min > lambda_max, when Infeasible).
  double lambda = 0.0;      ///< Chosen lambda.
};

/// Ennaiem (7)-(8), n = m + 1: T = A^+ w + lambda N with the exact feasible lambda interval.
void nullSpaceTensions(const StructureMatrix& A, const Wrench& w, const CableVector& f_min,
                       const CableVector& f_max, LambdaChoice choice,
                       NullSpaceResult& result) noexcept;

/// Result of saturationScaling.
struct SaturationResult {
  CableVector f;        ///< Scaled tensions: max(f) <= f_max (equal when scaled).
  double scale = 1.0;   ///< s in (0, 1]: the exerted wrench is s A f, the direction of A f.
  bool scaled = false;  ///< Whether some tension exceeded its f_max.
  bool valid = true;    ///< False if no s > 0 works (the pretension f0 already exceeds f_max).
};

/// Thesis 5.6.5 / 5.7: f' = s f with s the largest scale keeping every f'_i <= f_max_i. Note that
/// s f may fall below f_min; the pretension overload avoids that.
SaturationResult saturationScaling(const CableVector& f, const CableVector& f_max) noexcept;
/// Thesis 5.7 about a pretension f0 with A f0 = 0: f' = f0 + s (f - f0), so A f' = s A f keeps its
/// direction and f' >= f_min still holds when f, f0 >= f_min.
SaturationResult saturationScaling(const CableVector& f, const CableVector& f0,
                                   const CableVector& f_max) noexcept;

}  // namespace cablekit
