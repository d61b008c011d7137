// Wrench closure: can positive cable tensions balance every wrench? (thesis Theorem 2.1.1)
#pragma once

#include "cablekit/types.hpp"

namespace cablekit {

/// Why a pose is or is not wrench-closed.
enum class ClosureStatus {
  Closed,                ///< rank A = m and A has a strictly positive null vector.
  TooFewCables,          ///< n <= m: positive tensions cannot balance every wrench (IRPM).
  RankDeficient,         ///< rank A < m: some wrench direction cannot be produced at all.
  NoPositiveNullVector,  ///< every null vector of A has a non-positive entry (a cable would push).
};
/// Readable reason.
const char* toString(ClosureStatus s);

/// Result of a wrench-closure test.
struct ClosureResult {
  ClosureStatus status = ClosureStatus::RankDeficient;
  int rank = 0;             ///< Numerical rank of A.
  CableVector null_vector;  ///< A witness alpha > 0 with A alpha = 0, scaled so min(alpha) = 1
                            ///< (when closed).
  bool closed() const { return status == ClosureStatus::Closed; }
};

/// Theorem 2.1.1 (iii) for n = m + 1 cables: the signed minors h_i = (-1)^(i+1) det(A_i) are all
/// strictly of one sign. Allocation-free.
ClosureResult crpmWrenchClosure(const StructureMatrix& A) noexcept;

/// Any n: rank A = m and a strictly positive null vector exists, found as alpha = 1 + beta with
/// beta >= 0 minimising |A beta + A 1| (Lawson-Hanson non-negative least squares). Allocation-free.
ClosureResult nullSpaceWrenchClosure(const StructureMatrix& A) noexcept;

/// Wrench closure for any n: Theorem 2.1.1 (crpmWrenchClosure) when n = m + 1, where the null
/// space is one-dimensional, else nullSpaceWrenchClosure. Allocation-free.
ClosureResult wrenchClosure(const StructureMatrix& A) noexcept;

/// Lawson-Hanson non-negative least squares: x >= 0 minimising |E x - f|; returns the residual.
double nonNegativeLeastSquares(const StructureMatrix& E, const Wrench& f, CableVector& x) noexcept;

/// Numerical rank of A (column-pivoting QR with relative threshold 1e-10).
int structureRank(const StructureMatrix& A) noexcept;

}  // namespace cablekit
