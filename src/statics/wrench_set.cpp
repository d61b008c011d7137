// Available wrench set by hyperplane shifting, capacity margins and manipulability indices.
#include "cablekit/statics/wrench_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cablekit {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Relative threshold below which m-1 columns are taken as linearly dependent.
constexpr double kDependent = 1e-9;
/// Norm below which the force or moment part of a unit facet normal counts as zero.
constexpr double kZeroPart = 1e-12;

bool computed(const WrenchSetWorkspace& ws) {
  return ws.dof >= 2 && ws.facets > 0;
}

/// Orthonormalised prefix of the current subset: q[j] depends on cols[0..j] only, so after the
/// enumeration changes cols[j..] only q[j..] is recomputed (valid = rows still up to date).
struct GramSchmidt {
  double q[kMaxDof][kMaxDof];
  int valid = 0;
};

/// Unit normal c of the hyperplane spanned by the k = m - 1 columns cols[0..k) of a (column-major
/// m x n, leading dimension kMaxDof); false when they are dependent.
bool subsetNormal(const double* a, int m, const int* cols, GramSchmidt& gs, double* c) {
  if (m == 2) {  // thesis 2.1 (m = 2): the facet normals are perpendicular to single columns
    const double* p = a + cols[0] * kMaxDof;
    const double nrm = std::hypot(p[0], p[1]);
    if (!(nrm > 0)) return false;
    c[0] = -p[1] / nrm;
    c[1] = p[0] / nrm;
    return true;
  }
  if (m == 3) {  // cross product of the two columns
    const double* p = a + cols[0] * kMaxDof;
    const double* q = a + cols[1] * kMaxDof;
    const double x = p[1] * q[2] - p[2] * q[1];
    const double y = p[2] * q[0] - p[0] * q[2];
    const double z = p[0] * q[1] - p[1] * q[0];
    const double nrm = std::sqrt(x * x + y * y + z * z);
    const double scale = std::sqrt((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) *
                                   (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
    if (!(nrm > kDependent * scale)) return false;
    c[0] = x / nrm;
    c[1] = y / nrm;
    c[2] = z / nrm;
    return true;
  }
  // Modified Gram-Schmidt (twice) on the k columns, then the orthogonal complement from the
  // standard basis vector with the largest residual.
  const int k = m - 1;
  double(&q)[kMaxDof][kMaxDof] = gs.q;
  for (int j = gs.valid; j < k; ++j) {
    const double* p = a + cols[j] * kMaxDof;
    double n0 = 0;
    for (int r = 0; r < m; ++r) q[j][r] = p[r], n0 += p[r] * p[r];
    n0 = std::sqrt(n0);
    for (int pass = 0; pass < 2; ++pass)
      for (int l = 0; l < j; ++l) {
        double d = 0;
        for (int r = 0; r < m; ++r) d += q[l][r] * q[j][r];
        for (int r = 0; r < m; ++r) q[j][r] -= d * q[l][r];
      }
    double nj = 0;
    for (int r = 0; r < m; ++r) nj += q[j][r] * q[j][r];
    nj = std::sqrt(nj);
    if (!(nj > kDependent * n0)) {
      gs.valid = j;
      return false;
    }
    for (int r = 0; r < m; ++r) q[j][r] /= nj;
    gs.valid = j + 1;
  }
  int best = 0;
  double best_res = -1;
  for (int e = 0; e < m; ++e) {
    double s = 1;
    for (int l = 0; l < k; ++l) s -= q[l][e] * q[l][e];
    if (s > best_res) best_res = s, best = e;
  }
  for (int r = 0; r < m; ++r) c[r] = (r == best) ? 1.0 : 0.0;
  for (int pass = 0; pass < 2; ++pass)
    for (int l = 0; l < k; ++l) {
      double d = 0;
      for (int r = 0; r < m; ++r) d += q[l][r] * c[r];
      for (int r = 0; r < m; ++r) c[r] -= d * q[l][r];
    }
  double nc = 0;
  for (int r = 0; r < m; ++r) nc += c[r] * c[r];
  nc = std::sqrt(nc);
  if (!(nc > 0)) return false;
  for (int r = 0; r < m; ++r) c[r] /= nc;
  return true;
}

/// Norms of the force and moment parts of facet k's normal.
void splitNorms(const WrenchSetWorkspace& ws, int k, int fd, double& cf, double& cm) {
  cf = 0;
  cm = 0;
  for (int r = 0; r < fd; ++r) cf += ws.normal(r, k) * ws.normal(r, k);
  for (int r = fd; r < ws.dof; ++r) cm += ws.normal(r, k) * ws.normal(r, k);
  cf = std::sqrt(cf);
  cm = std::sqrt(cm);
}

}  // namespace

const char* toString(WrenchSetStatus s) {
  switch (s) {
    case WrenchSetStatus::Ok:
      return "ok";
    case WrenchSetStatus::WrongSize:
      return "inconsistent sizes of A, tension bounds or wrench";
    case WrenchSetStatus::NonFinite:
      return "an input entry is NaN or infinite";
    case WrenchSetStatus::BadBounds:
      return "some f_min exceeds its f_max";
    case WrenchSetStatus::RankDeficient:
      return "no m-1 columns of A span a hyperplane: the wrench set has no facets";
    case WrenchSetStatus::NotComputed:
      return "the workspace holds no available wrench set";
    case WrenchSetStatus::BadSplit:
      return "force dimensions outside [1, m]";
  }
  return "unknown";
}

WrenchSetStatus availableWrenchSet(const StructureMatrix& A, const CableVector& f_min,
                                   const CableVector& f_max, WrenchSetWorkspace& ws) noexcept {
  ws.dof = 0;
  ws.facets = 0;
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  if (m < 2 || m > kMaxDof || n < 1 || n > kMaxCables || f_min.size() != n || f_max.size() != n)
    return WrenchSetStatus::WrongSize;
  if (!A.allFinite() || !f_min.allFinite() || !f_max.allFinite()) return WrenchSetStatus::NonFinite;
  if ((f_min.array() > f_max.array()).any()) return WrenchSetStatus::BadBounds;
  const int k = m - 1;
  if (k > n) return WrenchSetStatus::RankDeficient;

  double a[kMaxCables * kMaxDof];  // columns of A, leading dimension kMaxDof
  double mid[kMaxCables], half[kMaxCables];
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < m; ++r) a[i * kMaxDof + r] = A(r, i);
    mid[i] = 0.5 * (f_min[i] + f_max[i]);
    half[i] = 0.5 * (f_max[i] - f_min[i]);
  }
  int cols[kMaxDof];
  for (int j = 0; j < k; ++j) cols[j] = j;
  int count = 0;
  double c[kMaxDof];
  GramSchmidt gs;
  for (;;) {
    if (subsetNormal(a, m, cols, gs, c)) {
      double centre = 0, spread = 0;  // c.(A f_mid), sum |c.a_i| (f_max - f_min) / 2
      for (int i = 0; i < n; ++i) {
        double p = 0;
        for (int r = 0; r < m; ++r) p += c[r] * a[i * kMaxDof + r];
        centre += p * mid[i];
        spread += std::abs(p) * half[i];
      }
      for (int r = 0; r < m; ++r) {
        ws.normal(r, count) = c[r];
        ws.normal(r, count + 1) = -c[r];
      }
      ws.offset[count] = centre + spread;  // Gouttefarde & Gosselin hyperplane shifting
      ws.offset[count + 1] = -centre + spread;
      count += 2;
    }
    int j = k - 1;  // next k-subset in lexicographic order
    while (j >= 0 && cols[j] == n - k + j) --j;
    if (j < 0) break;
    gs.valid = std::min(gs.valid, j);
    ++cols[j];
    for (int l = j + 1; l < k; ++l) cols[l] = cols[l - 1] + 1;
  }
  if (count == 0) return WrenchSetStatus::RankDeficient;
  ws.dof = m;
  ws.facets = count;
  return WrenchSetStatus::Ok;
}

double wrenchSetMargin(const WrenchSetWorkspace& ws, const Wrench& w) noexcept {
  if (!computed(ws) || w.size() != ws.dof) return kNaN;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < ws.facets; ++k) {
    double s = ws.offset[k];
    for (int r = 0; r < ws.dof; ++r) s -= ws.normal(r, k) * w[r];
    best = std::min(best, s);
  }
  return best;
}

double capacityMarginBox(const WrenchSetWorkspace& ws, const Wrench& centre,
                         const Wrench& half_width) noexcept {
  if (!computed(ws) || centre.size() != ws.dof || half_width.size() != ws.dof) return kNaN;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < ws.facets; ++k) {
    double s = ws.offset[k];
    for (int r = 0; r < ws.dof; ++r)
      s -= ws.normal(r, k) * centre[r] + std::abs(ws.normal(r, k)) * std::abs(half_width[r]);
    best = std::min(best, s);
  }
  return best;
}

double capacityMarginBall(const WrenchSetWorkspace& ws, const Wrench& centre,
                          double radius) noexcept {
  return wrenchSetMargin(ws, centre) - radius;
}

int forceDimensions(MotionPattern m) noexcept {
  return (m == MotionPattern::PlanarPoint || m == MotionPattern::PlanarRigid) ? 2 : 3;
}

double isotropicForce(const WrenchSetWorkspace& ws, int force_dimensions, double moment) noexcept {
  if (!computed(ws) || force_dimensions < 1 || force_dimensions > ws.dof) return kNaN;
  const double M = std::abs(moment);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < ws.facets; ++k) {
    double cf, cm;
    splitNorms(ws, k, force_dimensions, cf, cm);
    const double slack = ws.offset[k] - M * cm;  // worst moment direction: c_M . M = |c_M| M
    if (cf > kZeroPart)
      best = std::min(best, slack / cf);
    else if (slack < 0)
      best = 0;  // the moment alone leaves W
  }
  return std::max(0.0, best);
}

WrenchSetStatus manipulabilityIndices(const WrenchSetWorkspace& ws, int force_dimensions,
                                      ManipulabilityIndices& out) noexcept {
  out = {0.0, 0.0, kNaN};
  if (!computed(ws)) return WrenchSetStatus::NotComputed;
  if (force_dimensions < 1 || force_dimensions > ws.dof) return WrenchSetStatus::BadSplit;
  // f(M) = min_j (alpha_j + beta_j M): one line per facet with a force part (thesis (2.3)).
  double alpha[kMaxWrenchFacets], beta[kMaxWrenchFacets];
  int lines = 0;
  double iF = std::numeric_limits<double>::infinity();
  double iM = std::numeric_limits<double>::infinity();
  // The origin counts as inside only by more than round-off of W's size: on the boundary iF and
  // iM are rounding noise and their ratio in iI would be meaningless.
  const double tol = 1e-12 * ws.offset.head(ws.facets).cwiseAbs().maxCoeff();
  bool origin_inside = true;
  for (int k = 0; k < ws.facets; ++k) {
    double cf, cm;
    splitNorms(ws, k, force_dimensions, cf, cm);
    const double d = ws.offset[k];
    if (d <= tol) origin_inside = false;
    if (cm > kZeroPart) iM = std::min(iM, d / cm);
    if (cf > kZeroPart) {
      alpha[lines] = d / cf;
      beta[lines] = -cm / cf;
      iF = std::min(iF, alpha[lines]);
      ++lines;
    }
  }
  if (!origin_inside || lines == 0) return WrenchSetStatus::Ok;  // iF = iM = 0
  out.force = std::max(0.0, iF);
  if (force_dimensions == ws.dof) return WrenchSetStatus::Ok;  // point mass: no moments
  out.moment = std::max(0.0, std::isfinite(iM) ? iM : 0.0);
  if (!(out.force > 0) || !(out.moment > 0)) return WrenchSetStatus::Ok;
  // Exact integral of the concave lower envelope on [0, iM]: walk from M = 0 along the minimum
  // line, switching at each crossing to the line of smaller slope that crosses first.
  int cur = -1;
  for (int j = 0; j < lines; ++j)
    if (cur < 0 || alpha[j] < alpha[cur] || (alpha[j] == alpha[cur] && beta[j] < beta[cur]))
      cur = j;
  const double end = out.moment;
  double M = 0, integral = 0;
  for (int steps = 0; steps <= lines; ++steps) {
    int next = -1;
    double Mx = end;
    for (int j = 0; j < lines; ++j) {
      if (!(beta[j] < beta[cur])) continue;
      double x = (alpha[j] - alpha[cur]) / (beta[cur] - beta[j]);
      x = std::max(x, M);
      if (x < Mx || (x == Mx && next >= 0 && beta[j] < beta[next])) Mx = x, next = j;
    }
    const double g0 = std::max(0.0, alpha[cur] + beta[cur] * M);
    const double g1 = std::max(0.0, alpha[cur] + beta[cur] * Mx);
    integral += 0.5 * (g0 + g1) * (Mx - M);
    M = Mx;
    if (next < 0 || M >= end) break;
    cur = next;
  }
  out.coupling = integral / (out.force * out.moment);  // thesis (2.3)
  return WrenchSetStatus::Ok;
}

ManipulabilityMaxima planarCrpmIndexMaxima(double f_max, double r) noexcept {
  return {f_max, 2.0 * r * f_max};  // thesis 2.5.4.1
}

}  // namespace cablekit
