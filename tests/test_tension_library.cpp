// minimumNormTensions and nearestTensions against library and independent references, on random
// problems (fixed seed 20261212) and on the built-in robots at random poses (docs/testing.md):
// (a) feasibility from GLPK's simplex (presolve off, status checked): the margin LP
//     max t s.t. A f = w, f_min + t <= f <= f_max - t, whose optimum is certified here, not
//     trusted: t* > 0 by GLPK's point corrected onto A f = w and checked against the bounds, t* < 0
//     by a Farkas vector built from GLPK's row duals; |t*| < 1e-7 s is "borderline" and only
//     counted. GLPK's plain LP {A f = w, f_min <= f <= f_max} must give the same verdict, and
//     cablekit's status must match it;
// (b) the optimum from a primal-dual interior-point method (path following, written here), compared
//     through the box dual D(y) (see dualGap), so that the tolerance also follows from the
//     interior-point method's own duality gap, and within kAgree = 1e-7 (minimiser and objective);
// (b') for n <= 4 cables also the optimum from enumerating all 3^n faces of the box (exact, no
//     iteration), within the same 1e-7, and its feasibility verdict;
// (c) the KKT conditions of cablekit's own multipliers, checked here.
#include <glpk.h>
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "cablekit/cablekit.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCables, kMaxCables>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCables, 1>;

struct Case {
  StructureMatrix A;
  Wrench w;
  CableVector lo, hi, ref;
  bool nearest = false;       // nearestTensions (ref) rather than minimumNormTensions (ref = 0)
  bool nearBoundary = false;  // w deliberately placed near the boundary of the wrench set
  std::string what;
};

/// s = max(1, |bounds|, |ref|): the tension scale of every relative tolerance below.
double tensionScale(const Case& c) {
  return std::max(
      {1.0, c.lo.cwiseAbs().maxCoeff(), c.hi.cwiseAbs().maxCoeff(), c.ref.cwiseAbs().maxCoeff()});
}

// ---------------------------------------------------------------------------------------------
// Random problems.

double uniform(std::mt19937_64& rng) {
  return std::uniform_real_distribution<double>(0, 1)(rng);
}
int pick(std::mt19937_64& rng, int lo, int hi) {  // uniform integer in [lo, hi]
  return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1));
}

/// Bounds 0 <= lo < hi at a random scale (1, 10 or 100 N); one cable in five has lo = 0.
void randomBounds(std::mt19937_64& rng, int n, double scale, Case& c) {
  c.lo.resize(n);
  c.hi.resize(n);
  for (int j = 0; j < n; ++j) {
    c.lo[j] = pick(rng, 0, 4) == 0 ? 0.0 : 2 * scale * uniform(rng);
    c.hi[j] = c.lo[j] + scale * (0.05 + 5 * uniform(rng));
  }
}

/// Wrench: A f_true with f_true up to 15 % of the range outside the box (55 %), inside the box
/// (10 %), A f_true plus a far push of 2..20 times the wrench scale (15 %), Gaussian (10 %), or
/// near the boundary of the available wrench set (10 %): from the support point A f_s in a random
/// direction y (f_s,j = hi_j where (A^T y)_j > 0, else lo_j) a relative distance 1e-10..1e-3
/// inward (toward A of the box centre) or outward (along y, then certainly infeasible).
void randomWrench(std::mt19937_64& rng, Case& c) {
  std::normal_distribution<double> g(0, 1);
  const int m = static_cast<int>(c.A.rows()), n = static_cast<int>(c.A.cols());
  const int kind = pick(rng, 0, 19);
  CableVector ft(n);
  const double alpha = kind < 11 ? 0.15 : 0.0;
  for (int j = 0; j < n; ++j) {
    const double range = c.hi[j] - c.lo[j];
    ft[j] = c.lo[j] - alpha * range + (1 + 2 * alpha) * range * uniform(rng);
  }
  c.w = c.A * ft;
  const double wscale = c.A.cwiseAbs().maxCoeff() * c.hi.maxCoeff() * std::sqrt(double(n));
  Wrench dir(m);
  for (int k = 0; k < m; ++k) dir[k] = g(rng);
  dir.normalize();
  if (kind >= 18) {
    c.nearBoundary = true;
    const CableVector cy = c.A.transpose() * dir;
    CableVector fs(n);
    for (int j = 0; j < n; ++j) fs[j] = cy[j] > 0 ? c.hi[j] : c.lo[j];
    const double eta = std::pow(10.0, -3 - 7 * uniform(rng));
    if (kind == 18)
      c.w = c.A * (fs + eta * (0.5 * (c.lo + c.hi) - fs));
    else
      c.w = c.A * fs + eta * wscale * dir;
  } else if (kind >= 16) {
    c.w = dir * wscale * 2 * uniform(rng);
  } else if (kind >= 13) {
    c.w += dir * wscale * (2 + 18 * uniform(rng));
  }
}

/// Fills c.A (m x n) with a structure matrix of one of five kinds: 0 Gaussian with random column
/// scales 0.1..10; 1, 2 plain Gaussian; 3 rank-deficient (rank 1..m-1, a product of Gaussian
/// factors); 4 without wrench closure (every column has a positive first entry, so
/// w_0 < sum_j a_0j f_min_j is out of reach). Then random bounds, wrench and ref = 0.
void fillCase(std::mt19937_64& rng, int m, int n, int kind, Case& c) {
  std::normal_distribution<double> g(0, 1);
  Mat A(m, n);
  if (kind == 3) {
    const int k = pick(rng, 1, m - 1);
    Mat L(m, k), R(k, n);
    for (int i = 0; i < L.size(); ++i) L.data()[i] = g(rng);
    for (int i = 0; i < R.size(); ++i) R.data()[i] = g(rng);
    A = L * R;
    c.what = "rank " + std::to_string(k) + " ";
  } else {
    for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
    if (kind == 0)
      for (int j = 0; j < n; ++j) A.col(j) *= std::pow(10.0, 2 * uniform(rng) - 1);
    if (kind == 4) A.row(0) = A.row(0).cwiseAbs().array() + 0.1;
  }
  c.A = A;
  static constexpr double kScales[] = {1.0, 10.0, 100.0};
  randomBounds(rng, n, kScales[pick(rng, 0, 2)], c);
  randomWrench(rng, c);
  c.ref = CableVector::Zero(n);
  static const char* kKinds[] = {"scaled gaussian", "gaussian", "gaussian", "rank-deficient",
                                 "not closed"};
  c.what += std::string(kKinds[kind]) + " " + std::to_string(m) + "x" + std::to_string(n);
}

/// Random problem of any size m = 2..6, n = max(3, m)..12, of kind 0..4 as in fillCase, except
/// that kind 1 fixes n = m + 1 and kind 2 n = max(3, m) (square when m >= 3).
Case randomCase(std::mt19937_64& rng, int kind) {
  const int m = pick(rng, 2, 6);
  int n = pick(rng, std::max(3, m), kMaxCables);
  if (kind == 1) n = m + 1;
  if (kind == 2) n = std::max(3, m);
  Case c;
  fillCase(rng, m, n, kind, c);
  return c;
}

/// Structure matrix of a robot at a random pose; its own cable limits or random ones.
Case robotCase(const RobotModel& r, KinematicsData& d, std::mt19937_64& rng,
               const std::string& name) {
  for (;;) {
    const Pose x = test::randomPose(r, rng, 0.95);
    if (inverseKinematics(r, x, d) == KinematicsStatus::Ok) break;
  }
  Case c;
  const int n = r.numCables();
  c.A = d.A;
  double fmax = 1.0;
  for (int j = 0; j < n; ++j) fmax = std::max(fmax, r.cable(j).f_max);
  if (uniform(rng) < 0.5) {
    c.lo.resize(n);
    c.hi.resize(n);
    for (int j = 0; j < n; ++j) c.lo[j] = r.cable(j).f_min, c.hi[j] = r.cable(j).f_max;
  } else {
    randomBounds(rng, n, fmax / 5, c);
  }
  randomWrench(rng, c);
  c.ref = CableVector::Zero(n);
  c.what = name;
  return c;
}

/// Random reference for nearestTensions: anywhere within one range of the box, or its centre.
void randomReference(std::mt19937_64& rng, Case& c) {
  c.nearest = true;
  const int n = static_cast<int>(c.A.cols());
  c.ref.resize(n);
  const bool centre = pick(rng, 0, 4) == 0;
  for (int j = 0; j < n; ++j) {
    const double range = c.hi[j] - c.lo[j];
    c.ref[j] = centre ? 0.5 * (c.lo[j] + c.hi[j]) : c.lo[j] - range + 3 * range * uniform(rng);
  }
}

// ---------------------------------------------------------------------------------------------
// (a) Feasibility by GLPK, certified.

/// Runs glp_simplex (presolve off) and returns its status; fails the test on a solver error.
int runSimplex(glp_prob* lp) {
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  glp_scale_prob(lp, GLP_SF_AUTO);
  const int ret = glp_simplex(lp, &parm);
  EXPECT_EQ(ret, 0) << "glp_simplex failed with code " << ret;
  return ret == 0 ? glp_get_status(lp) : GLP_UNDEF;
}

/// Loads A into rows 1..m and columns 1..n of lp (rows fixed at w).
void loadEqualities(glp_prob* lp, const Case& c, std::vector<int>& ia, std::vector<int>& ja,
                    std::vector<double>& ar) {
  const int m = static_cast<int>(c.A.rows()), n = static_cast<int>(c.A.cols());
  for (int i = 0; i < m; ++i) {
    glp_set_row_bnds(lp, i + 1, GLP_FX, c.w[i], c.w[i]);
    for (int j = 0; j < n; ++j)
      if (c.A(i, j) != 0.0) ia.push_back(i + 1), ja.push_back(j + 1), ar.push_back(c.A(i, j));
  }
}

/// Plain feasibility LP {A f = w, lo <= f <= hi} with a zero objective: true when GLPK finds it
/// feasible (GLP_OPT), false for GLP_NOFEAS; any other status fails the test.
bool glpkFeasible(const Case& c) {
  const int m = static_cast<int>(c.A.rows()), n = static_cast<int>(c.A.cols());
  glp_prob* lp = glp_create_prob();
  glp_add_rows(lp, m);
  glp_add_cols(lp, n);
  for (int j = 0; j < n; ++j) glp_set_col_bnds(lp, j + 1, GLP_DB, c.lo[j], c.hi[j]);
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  loadEqualities(lp, c, ia, ja, ar);
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  const int st = runSimplex(lp);
  glp_delete_prob(lp);
  EXPECT_TRUE(st == GLP_OPT || st == GLP_NOFEAS) << c.what << ": GLPK status " << st;
  return st == GLP_OPT;
}

/// Farkas test of a candidate y: y^T w - max_{lo<=f<=hi} y^T A f, divided by a bound on its
/// rounding error; a value > 1 proves that no f in the box gives A f = w.
double farkasRatio(const Case& c, const Wrench& y) {
  const CableVector cy = c.A.transpose() * y;
  double sup = 0.0, mag = 0.0;
  for (Eigen::Index j = 0; j < cy.size(); ++j) {
    sup += std::max(cy[j] * c.lo[j], cy[j] * c.hi[j]);
    mag += std::abs(cy[j]) * std::max(std::abs(c.lo[j]), std::abs(c.hi[j]));
  }
  const double n = static_cast<double>(c.A.cols());
  const double err =
      1e-13 * (y.cwiseAbs().sum() *
                   (c.w.cwiseAbs().maxCoeff() + c.A.cwiseAbs().maxCoeff() * n * tensionScale(c)) +
               mag);
  return (y.dot(c.w) - sup) / std::max(err, 1e-300);
}

enum class Verdict { Feasible, Infeasible, Borderline, Uncertified };

struct Feasibility {
  Verdict verdict = Verdict::Uncertified;
  double margin = 0.0;     // t* / s (NaN when the margin LP has no solution: w not in range(A))
  double certificate = 0;  // feasible: max bound violation / s of the corrected point (<= 0);
                           // infeasible: Farkas ratio (> 1)
};

/// Margin LP max t s.t. A f = w, f_i - t >= lo_i, f_i + t <= hi_i (f, t free) by GLPK, then the
/// certificate of its sign computed here.
Feasibility certifiedFeasibility(const Case& c) {
  const int m = static_cast<int>(c.A.rows()), n = static_cast<int>(c.A.cols());
  const double s = tensionScale(c);
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  glp_add_rows(lp, m + 2 * n);
  glp_add_cols(lp, n + 1);
  for (int j = 0; j <= n; ++j) glp_set_col_bnds(lp, j + 1, GLP_FR, 0.0, 0.0);
  glp_set_obj_coef(lp, n + 1, 1.0);
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  loadEqualities(lp, c, ia, ja, ar);
  for (int j = 0; j < n; ++j) {
    const int lower = m + j + 1, upper = m + n + j + 1;
    glp_set_row_bnds(lp, lower, GLP_LO, c.lo[j], 0.0);  // f_j - t >= lo_j
    glp_set_row_bnds(lp, upper, GLP_UP, 0.0, c.hi[j]);  // f_j + t <= hi_j
    for (int row : {lower, upper}) {
      ia.push_back(row), ja.push_back(j + 1), ar.push_back(1.0);
      ia.push_back(row), ja.push_back(n + 1), ar.push_back(row == lower ? -1.0 : 1.0);
    }
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  const int st = runSimplex(lp);
  Feasibility out;
  Eigen::MatrixXd Ad = c.A;
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Ad);
  if (st == GLP_OPT) {
    EXPECT_EQ(glp_get_prim_stat(lp), GLP_FEAS);
    EXPECT_EQ(glp_get_dual_stat(lp), GLP_FEAS);
    const double t = glp_get_obj_val(lp);
    out.margin = t / s;
    if (t > 0) {
      // GLPK's point, moved onto A f = w by the least-squares correction, must lie in the box.
      Eigen::VectorXd f(n);
      for (int j = 0; j < n; ++j) f[j] = glp_get_col_prim(lp, j + 1);
      const Eigen::VectorXd res = Ad * f - Eigen::VectorXd(c.w);
      f -= cod.solve(res);
      const double viol =
          std::max((Eigen::VectorXd(c.lo) - f).maxCoeff(), (f - Eigen::VectorXd(c.hi)).maxCoeff());
      const double resid = (Ad * f - Eigen::VectorXd(c.w)).cwiseAbs().maxCoeff();
      out.certificate = viol / s;
      const bool ok =
          viol <= 0.0 && resid <= 1e-12 * std::max(1.0, c.A.cwiseAbs().maxCoeff() * s * n);
      out.verdict = ok ? Verdict::Feasible : Verdict::Uncertified;
    } else {
      Wrench y(m);
      for (int i = 0; i < m; ++i) y[i] = glp_get_row_dual(lp, i + 1);
      out.certificate = std::max(farkasRatio(c, y), farkasRatio(c, Wrench(-y)));
      out.verdict = out.certificate > 1.0 ? Verdict::Infeasible : Verdict::Uncertified;
    }
    if (std::abs(t) < 1e-7 * s) out.verdict = Verdict::Borderline;
  } else {
    // Only when w is not in the range of A: then y = w - A A^+ w is a Farkas vector. Borderline
    // when |y| < 1e-7 of the wrench scale max(1, |A|_max s sqrt(n)).
    EXPECT_EQ(st, GLP_NOFEAS) << c.what;
    out.margin = std::nan("");
    const Wrench y = c.w - c.A * CableVector(cod.solve(Eigen::VectorXd(c.w)));
    out.certificate = farkasRatio(c, y);
    out.verdict = out.certificate > 1.0 ? Verdict::Infeasible : Verdict::Uncertified;
    const double wscale = std::max(1.0, c.A.cwiseAbs().maxCoeff() * s * std::sqrt(double(n)));
    if (y.norm() < 1e-7 * wscale) out.verdict = Verdict::Borderline;
  }
  glp_delete_prob(lp);
  return out;
}

// ---------------------------------------------------------------------------------------------
// (b) Independent QP: primal-dual interior point on min 1/2 |f - ref|^2, A f = w, lo <= f <= hi.

struct QpSolution {
  CableVector f;  // strictly inside the box
  Wrench y;       // multipliers of A f = w
  int iterations = 0;
};

/// Infeasible-start path following (centring sigma = 0.2, step 0.995 of the way to the boundary;
/// Mehrotra's corrector was tried and cycles on some degenerate problems) with x = f - lo and
/// u = hi - f as separate slacks (so both can reach 1e-30 without cancellation) and the equality
/// rows reduced to an orthonormal basis of range(A) (rank-deficient A). Newton system: H dx - B^T
/// dy = g, B dx = r_p, H = 1 + z_l/x + z_u/u.
QpSolution interiorPoint(const Case& c) {
  constexpr double kSigma = 0.2;
  const int m = static_cast<int>(c.A.rows()), n = static_cast<int>(c.A.cols());
  const Mat A = c.A;
  Eigen::JacobiSVD<Mat> svd(A, Eigen::ComputeFullU);
  int r = 0;
  while (r < m && svd.singularValues()[r] > 1e-10 * svd.singularValues()[0]) ++r;
  const Mat U = svd.matrixU().leftCols(r);
  const Mat B = U.transpose() * A;
  const Vec lo = c.lo, hi = c.hi, ref = c.ref, d = hi - lo;
  const Vec b = U.transpose() * Vec(c.w) - B * lo;  // B x = b
  const double s = tensionScale(c);
  Vec x = 0.5 * d, u = 0.5 * d, zl = Vec::Constant(n, s), zu = Vec::Constant(n, s);
  Vec y = Vec::Zero(r);
  QpSolution out;
  Vec rd(n), rp(r), ru(n), H(n), dx(n), dy(r), dzl(n), dzu(n), du(n);
  auto solve = [&](const Vec& rcl, const Vec& rcu) {
    const Vec g = -rd + rcl.cwiseQuotient(x) - (rcu - zu.cwiseProduct(ru)).cwiseQuotient(u);
    const Mat BH = B * H.cwiseInverse().asDiagonal();
    const Mat M = BH * B.transpose();
    dy = M.ldlt().solve(rp - BH * g);
    dx = (g + B.transpose() * dy).cwiseQuotient(H);
    du = ru - dx;
    dzl = (rcl - zl.cwiseProduct(dx)).cwiseQuotient(x);
    dzu = (rcu - zu.cwiseProduct(du)).cwiseQuotient(u);
  };
  auto maxStep = [&]() {
    double a = 1.0;
    for (int i = 0; i < n; ++i) {
      if (dx[i] < 0) a = std::min(a, -x[i] / dx[i]);
      if (du[i] < 0) a = std::min(a, -u[i] / du[i]);
      if (dzl[i] < 0) a = std::min(a, -zl[i] / dzl[i]);
      if (dzu[i] < 0) a = std::min(a, -zu[i] / dzu[i]);
    }
    return a;
  };
  for (int it = 0; it < 150; ++it) {
    rd = x + lo - ref - B.transpose() * y - zl + zu;
    rp = b - B * x;
    ru = d - x - u;
    const double mu = (x.dot(zl) + u.dot(zu)) / (2 * n);
    out.iterations = it;
    if (mu < 1e-24 * s * s && rd.cwiseAbs().maxCoeff() < 1e-14 * s &&
        rp.cwiseAbs().maxCoeff() < 1e-14 * s * (1 + B.cwiseAbs().maxCoeff()) &&
        ru.cwiseAbs().maxCoeff() < 1e-14 * s)
      break;
    H = Vec::Ones(n) + zl.cwiseQuotient(x) + zu.cwiseQuotient(u);
    solve(Vec::Constant(n, kSigma * mu) - x.cwiseProduct(zl),
          Vec::Constant(n, kSigma * mu) - u.cwiseProduct(zu));
    const double a = std::min(1.0, 0.995 * maxStep());
    x += a * dx, u += a * du, zl += a * dzl, zu += a * dzu, y += a * dy;
  }
  out.f = (lo + x).cwiseMax(lo).cwiseMin(hi);
  out.y = U * y;
  return out;
}

/// The box dual of min 1/2 |f - ref|^2 s.t. A f = w, lo <= f <= hi is
///   D(y) = y^T w + sum_i min_{lo_i <= f_i <= hi_i} phi_i(f_i),  phi_i(f_i) = 1/2 (f_i - ref_i)^2 -
///   c_i f_i,
/// c = A^T y, a lower bound on the optimum for every y. L(f, y) = 1/2 |f - ref|^2 - y^T (A f - w)
/// is 1-strongly convex in f with box minimiser f_y = clamp(ref + c), so for every f in the box
///   1/2 |f - f_y|^2 <= L(f, y) - D(y) = sum_i 1/2 (f_i - f_y,i)(f_i + f_y,i - 2 (ref_i + c_i)),
/// and L(f, y) = 1/2 |f - ref|^2 when A f = w. dualGap returns L(f, y) - D(y), summed in that
/// cancellation-free form.
double dualGap(const Case& c, const CableVector& f, const Wrench& y) {
  const CableVector v = c.ref + c.A.transpose() * y;
  double gap = 0.0;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const double fy = std::clamp(v[i], c.lo[i], c.hi[i]);
    gap += 0.5 * (f[i] - fy) * (f[i] + fy - 2 * v[i]);
  }
  return gap;
}

// ---------------------------------------------------------------------------------------------
// (b') Independent QP for few cables: every face of the box.

struct FaceOptimum {
  bool feasible = false;  // some face holds a point of {A f = w, lo <= f <= hi}
  CableVector f;          // the kept point of least objective: the minimiser
  double objective = 0.0;
};

/// Exhaustive min 1/2 |f - ref|^2 s.t. A f = w, lo <= f <= hi: each of the 3^n faces (every cable
/// at lo, at hi or free, F the free ones) gives the face's equality-constrained minimiser
/// f_F = ref_F + A_F^+ r, r = w - A_B f_B - A_F ref_F, kept when A f = w holds (to rounding) and
/// f_F lies in its bounds (to 1e-11 s). The optimum f* is the point of its own face (its KKT
/// conditions restricted to F are those of the face problem, convex with the same optimality
/// conditions), and every kept point is feasible, so the kept point of least objective is f*; none
/// is kept exactly when the problem is infeasible.
FaceOptimum enumerateFaces(const Case& c) {
  const int m = static_cast<int>(c.A.rows()), n = static_cast<int>(c.A.cols());
  const double s = tensionScale(c);
  const double rtol = 1e-11 * std::max(1.0, c.A.cwiseAbs().maxCoeff() * s * n);
  const double btol = 1e-11 * s;
  int faces = 1;
  for (int j = 0; j < n; ++j) faces *= 3;
  FaceOptimum best;
  best.f = CableVector::Zero(n);
  std::vector<int> free;
  for (int k = 0; k < faces; ++k) {
    CableVector f = c.ref;
    free.clear();
    for (int j = 0, code = k; j < n; ++j, code /= 3) {
      if (code % 3 == 0) f[j] = c.lo[j];
      if (code % 3 == 1) f[j] = c.hi[j];
      if (code % 3 == 2) free.push_back(j);
    }
    const Wrench r = c.w - c.A * f;
    const int nf = static_cast<int>(free.size());
    if (nf > 0) {
      Mat AF(m, nf);
      for (int q = 0; q < nf; ++q) AF.col(q) = c.A.col(free[static_cast<size_t>(q)]);
      Eigen::CompleteOrthogonalDecomposition<Mat> cod(m, nf);
      cod.setThreshold(1e-10);
      cod.compute(AF);
      const Vec d = cod.solve(Vec(r));
      for (int q = 0; q < nf; ++q) f[free[static_cast<size_t>(q)]] += d[q];
    }
    if ((c.A * f - c.w).cwiseAbs().maxCoeff() > rtol) continue;
    if ((c.lo - f).maxCoeff() > btol || (f - c.hi).maxCoeff() > btol) continue;
    const double P = 0.5 * (f - c.ref).squaredNorm();
    if (!best.feasible || P < best.objective) {
      best.feasible = true;
      best.f = f;
      best.objective = P;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// The comparison of one case.

/// Agreement demanded of cablekit with both QP references: |f - f_ref|_inf <= kAgree s and
/// |P - P_ref| <= kAgree max(1, P) (P = 1/2 |f - ref|^2).
constexpr double kAgree = 1e-7;
/// Face enumeration (3^n faces) runs on the cases with at most this many cables.
constexpr int kEnumerateMaxCables = 4;

struct Stats {
  int cases = 0, feasible = 0, infeasible = 0, borderline = 0, uncertified = 0;
  int glpkPlainDisagree = 0, borderlineOk = 0, borderlineAgree = 0, statusMismatch = 0;
  int borderlineUnplanned = 0;  // borderline cases whose w was not placed near the boundary
  int borderlineSigned = 0;     // borderline cases with a finite t* (w in the range of A)
  int enumerated = 0, enumMismatch = 0;
  double minMargin = 1e300;   // smallest |t*| / s among the certified cases
  double maxVectorDev = 0;    // max |f_cablekit - f_ipm|_inf / s
  double maxVectorBound = 0;  // largest tolerance used for it (from the gaps), / s
  double maxObjDev = 0;       // max |P(f_cablekit) - P(f_ipm)| / max(1, P)
  double maxObjExcess = 0;   // max (P(f_cablekit) - P(f_ipm)) / max(1, P): > 0 means cablekit worse
  double maxIpmGap = 0;      // max interior-point duality gap / max(1, P)
  double maxEnumDev = 0;     // max |f_cablekit - f_faces|_inf / s
  double maxEnumObjDev = 0;  // max |P(f_cablekit) - P(f_faces)| / max(1, P)
  double maxKktStat = 0, maxKktCompl = 0, maxKktGap = 0, maxResidual = 0;
  int ipmIterations = 0;
  void print(const std::string& name) const {
    std::printf(
        "%s: %d cases: %d feasible, %d infeasible (certified), %d borderline (|t*| < 1e-7 s; "
        "%d of them not placed there; cablekit Ok on %d, agrees with GLPK's uncertified sign of "
        "t* on %d of %d), %d uncertified; GLPK plain LP "
        "disagrees on %d; min certified |t*|/s %.2e\n"
        "  vs interior point (max %d iterations, max gap %.1e): max |df|/s %.2e (bound %.1e), "
        "max |dP|/P %.1e, objective excess %.1e\n"
        "  vs face enumeration (%d cases, %d verdicts differ): max |df|/s %.2e, max |dP|/P %.1e\n"
        "  KKT: stationarity %.1e, complementarity %.1e, gap %.1e, |Af-w| %.1e\n",
        name.c_str(), cases, feasible, infeasible, borderline, borderlineUnplanned, borderlineOk,
        borderlineAgree, borderlineSigned, uncertified, glpkPlainDisagree, minMargin, ipmIterations,
        maxIpmGap, maxVectorDev, maxVectorBound, maxObjDev, maxObjExcess, enumerated, enumMismatch,
        maxEnumDev, maxEnumObjDev, maxKktStat, maxKktCompl, maxKktGap, maxResidual);
  }
};

void solveCablekit(const Case& c, MinimumNormResult& r) {
  if (c.nearest)
    nearestTensions(c.A, c.w, c.lo, c.hi, c.ref, TensionOptions{}, r);
  else
    minimumNormTensions(c.A, c.w, c.lo, c.hi, TensionOptions{}, r);
}

/// KKT conditions of cablekit's solution with its multipliers, from the definitions:
/// f - ref = A^T y + z, A f = w, lo <= f <= hi, z_i > 0 only at lo_i and z_i < 0 only at hi_i
/// (complementarity z_i (f_i - lo_i) = 0 and z_i (hi_i - f_i) = 0), and the duality gap
/// L(f, y) - D(y) of y itself, which is 0 exactly at the optimum.
void checkKkt(const Case& c, const MinimumNormResult& r, Stats& st) {
  const double s = tensionScale(c);
  const double amax = c.A.cwiseAbs().maxCoeff();
  const int n = static_cast<int>(c.A.cols());
  const double resid = (c.A * r.f - c.w).cwiseAbs().maxCoeff() / std::max(1.0, amax * s * n);
  EXPECT_LE(resid, 1e-9) << c.what << ": A f != w";
  st.maxResidual = std::max(st.maxResidual, resid);
  for (int i = 0; i < n; ++i)
    EXPECT_TRUE(r.f[i] >= c.lo[i] && r.f[i] <= c.hi[i]) << c.what << ": cable " << i;
  const CableVector stat = r.f - c.ref - c.A.transpose() * r.multipliers - r.bound_multipliers;
  const double multScale =
      s + amax * r.multipliers.cwiseAbs().sum() + r.bound_multipliers.cwiseAbs().maxCoeff();
  const double statRel = stat.cwiseAbs().maxCoeff() / multScale;
  EXPECT_LE(statRel, 1e-12) << c.what << ": stationarity";
  st.maxKktStat = std::max(st.maxKktStat, statRel);
  double compl_ = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = r.bound_multipliers[i];
    compl_ = std::max(compl_, z > 0 ? z * (r.f[i] - c.lo[i]) : -z * (c.hi[i] - r.f[i]));
  }
  const double complRel = compl_ / (s * multScale);
  EXPECT_LE(complRel, 1e-12) << c.what << ": sign or complementarity of the bound multipliers";
  st.maxKktCompl = std::max(st.maxKktCompl, complRel);
  const double P = 0.5 * (r.f - c.ref).squaredNorm();
  const double gapRel = dualGap(c, r.f, r.multipliers) / std::max(1.0, P);
  EXPECT_LE(std::abs(gapRel), 1e-12) << c.what << ": duality gap of cablekit's multipliers";
  st.maxKktGap = std::max(st.maxKktGap, std::abs(gapRel));
}

/// cablekit's optimum against the interior point's. With y the interior point's multipliers and
/// G = L(f_ipm, y) - D(y) + |y| |A f_ipm - w| (its duality gap, bounding P(f_ipm) - P* up to the
/// residual): the optimum f* and
/// cablekit's f both lie within sqrt(2 (L(f, y) - D(y))) of f_y, and cablekit must not be worse
/// than the interior point: 1/2 |f - ref|^2 <= 1/2 |f_ipm - ref|^2 + rounding.
void checkAgainstInteriorPoint(const Case& c, const MinimumNormResult& r, Stats& st) {
  const QpSolution q = interiorPoint(c);
  st.ipmIterations = std::max(st.ipmIterations, q.iterations);
  const double s = tensionScale(c);
  const double P = 0.5 * (r.f - c.ref).squaredNorm();
  const double Pq = 0.5 * (q.f - c.ref).squaredNorm();
  const double scaleP = std::max(1.0, P);
  const double gq = dualGap(c, q.f, q.y);
  const double gc = dualGap(c, r.f, q.y);
  const double G = gq + q.y.norm() * (c.A * q.f - c.w).norm();
  // Converged: G within 1e-12 of P, or of the rounding floor of |A f_ipm - w| times |y| (large
  // for a square, ill-conditioned A, whose multipliers are large while f is pinned by A f = w).
  const double resFloor = 1e-14 * std::max(1.0, c.A.cwiseAbs().maxCoeff() * s * c.A.cols());
  EXPECT_LE(G, 1e-12 * scaleP + q.y.norm() * resFloor)
      << c.what << ": interior point not converged (gap " << gq << ", |y| " << q.y.norm()
      << ", |A f - w| " << (c.A * q.f - c.w).norm() << ")";

  st.maxIpmGap = std::max(st.maxIpmGap, G / scaleP);
  const double rounding = 1e-13 * scaleP;
  const double bound =
      std::sqrt(2 * std::max(gq, 0.0) + rounding) + std::sqrt(2 * std::max(gc, 0.0) + rounding);
  const double dev = (r.f - q.f).norm();
  EXPECT_LE(dev, bound) << c.what << ": cablekit and interior point differ";
  EXPECT_LE(gc, G + q.y.norm() * (c.A * r.f - c.w).norm() + rounding)
      << c.what << ": cablekit's objective above the interior point's dual bound";
  const double devInf = (r.f - q.f).cwiseAbs().maxCoeff() / s;
  const double objDev = std::abs(P - Pq) / scaleP;
  EXPECT_LE(devInf, kAgree) << c.what << ": minimiser differs from the interior point's";
  EXPECT_LE(objDev, kAgree) << c.what << ": objective differs from the interior point's";
  st.maxVectorDev = std::max(st.maxVectorDev, devInf);
  st.maxObjDev = std::max(st.maxObjDev, objDev);
  st.maxVectorBound = std::max(st.maxVectorBound, bound / s);
  st.maxObjExcess = std::max(st.maxObjExcess, (P - Pq) / scaleP);
}

/// cablekit against the face enumeration: the same verdict as GLPK's certified one and, when
/// feasible, the same minimiser and objective.
void checkAgainstFaces(const Case& c, const MinimumNormResult& r, bool feasible, Stats& st) {
  ++st.enumerated;
  const FaceOptimum e = enumerateFaces(c);
  if (e.feasible != feasible) {
    ++st.enumMismatch;
    ADD_FAILURE() << c.what << ": face enumeration says "
                  << (e.feasible ? "feasible" : "infeasible") << ", GLPK the opposite";
    return;
  }
  if (!feasible) return;
  const double s = tensionScale(c);
  const double P = 0.5 * (r.f - c.ref).squaredNorm();
  const double dev = (r.f - e.f).cwiseAbs().maxCoeff() / s;
  const double objDev = std::abs(P - e.objective) / std::max(1.0, P);
  EXPECT_LE(dev, kAgree) << c.what << ": minimiser differs from the face enumeration's";
  EXPECT_LE(objDev, kAgree) << c.what << ": objective differs from the face enumeration's";
  st.maxEnumDev = std::max(st.maxEnumDev, dev);
  st.maxEnumObjDev = std::max(st.maxEnumObjDev, objDev);
}

void checkCase(const Case& c, Stats& st) {
  ++st.cases;
  MinimumNormResult r;
  solveCablekit(c, r);
  ASSERT_TRUE(r.status == TensionStatus::Ok || r.status == TensionStatus::Infeasible)
      << c.what << ": " << toString(r.status);
  ASSERT_EQ(r.f.size(), c.A.cols());
  ASSERT_TRUE(r.f.allFinite());
  const Feasibility fz = certifiedFeasibility(c);
  if (fz.verdict == Verdict::Borderline) {
    ++st.borderline;
    st.borderlineUnplanned += !c.nearBoundary;
    st.borderlineOk += r.ok();
    st.borderlineSigned += std::isfinite(fz.margin);
    st.borderlineAgree += std::isfinite(fz.margin) && r.ok() == (fz.margin > 0);
    return;
  }
  if (fz.verdict == Verdict::Uncertified) {
    ++st.uncertified;
    ADD_FAILURE() << c.what << ": GLPK margin " << fz.margin << " not certified (" << fz.certificate
                  << ")";
    return;
  }
  st.minMargin = std::min(st.minMargin, std::isnan(fz.margin) ? 1e300 : std::abs(fz.margin));
  const bool feasible = fz.verdict == Verdict::Feasible;
  ++(feasible ? st.feasible : st.infeasible);
  if (glpkFeasible(c) != feasible) ++st.glpkPlainDisagree;
  if (r.ok() != feasible) {
    ++st.statusMismatch;
    ADD_FAILURE() << c.what << ": cablekit says " << toString(r.status)
                  << ", certified margin t*/s " << fz.margin;
    return;
  }
  if (c.A.cols() <= kEnumerateMaxCables) checkAgainstFaces(c, r, feasible, st);
  if (!feasible) return;
  checkKkt(c, r, st);
  checkAgainstInteriorPoint(c, r, st);
}

/// GLPK keeps a per-thread environment: free it when a test ends (no leak reports under ASan).
struct GlpkSession {
  GlpkSession() { glp_term_out(GLP_OFF); }
  ~GlpkSession() { glp_free_env(); }
};

void expectShares(const Stats& st) {
  EXPECT_EQ(st.uncertified, 0);
  EXPECT_EQ(st.statusMismatch, 0);
  EXPECT_EQ(st.glpkPlainDisagree, 0);
  EXPECT_EQ(st.enumMismatch, 0);
  // Borderline cases (skipped): about 5 % come from the wrenches placed within 1e-10..1e-3 of the
  // boundary on purpose (one case in ten), hardly any from the others.
  EXPECT_LE(st.borderline, st.cases / 10);
  EXPECT_LE(st.borderlineUnplanned, st.cases / 200);
  EXPECT_GE(st.feasible, st.cases / 4);
  EXPECT_GE(st.infeasible, st.cases / 5);
}

/// The fixed seed of every test here.
constexpr std::uint64_t kSeed = 20261212;

}  // namespace

// (a)-(c) on the two shapes of the source robots, 10,000 cases: 4 cables and 3 DOF (A 3 x 4,
// Ennaiem's planar robot; also against the face enumeration) and 8 cables and 6 DOF (A 6 x 8),
// alternating; the matrix kinds of fillCase other than the square one, and one case in three for
// nearestTensions with a random reference.
TEST(TensionLibrary, PlanarFourCablesAndSpatialEightCables) {
  GlpkSession glpk;
  std::mt19937_64 rng(kSeed);
  static constexpr int kKinds[] = {0, 1, 3, 4};
  Stats planar, spatial;
  for (int k = 0; k < 10000; ++k) {
    const bool isPlanar = k % 2 == 0;
    Case c;
    fillCase(rng, isPlanar ? 3 : 6, isPlanar ? 4 : 8, kKinds[(k / 2) % 4], c);
    if ((k / 8) % 3 == 2) randomReference(rng, c);
    checkCase(c, isPlanar ? planar : spatial);
  }
  planar.print("3x4 (4 cables, 3 DOF)");
  spatial.print("6x8 (8 cables, 6 DOF)");
  expectShares(planar);
  expectShares(spatial);
  EXPECT_EQ(planar.enumerated, planar.cases - planar.borderline);
}

// (a)-(c) for minimumNormTensions on 6000 random problems: Gaussian (with column scales 0.1..10),
// n = m + 1, square, rank-deficient and not wrench-closed A, m = 2..6, n = max(3, m)..12.
TEST(TensionLibrary, RandomMinimumNorm) {
  GlpkSession glpk;
  std::mt19937_64 rng(kSeed);
  Stats st;
  for (int k = 0; k < 6000; ++k) checkCase(randomCase(rng, k % 5), st);
  st.print("random minimumNormTensions");
  expectShares(st);
}

// The same for nearestTensions with a random reference (within one range of the box, or its
// centre).
TEST(TensionLibrary, RandomNearest) {
  GlpkSession glpk;
  std::mt19937_64 rng(kSeed + 1);
  Stats st;
  for (int k = 0; k < 3000; ++k) {
    Case c = randomCase(rng, k % 5);
    randomReference(rng, c);
    checkCase(c, st);
  }
  st.print("random nearestTensions");
  expectShares(st);
}

// Every built-in robot and the spatial8 fixture at random poses (IK), with its own cable limits or
// random ones, for both solvers.
TEST(TensionLibrary, RobotsAtRandomPoses) {
  GlpkSession glpk;
  std::mt19937_64 rng(kSeed + 2);
  std::vector<std::string> names = builtinRobotNames();
  names.push_back(std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/spatial8.yaml");
  Stats minNorm, nearest;
  for (const auto& name : names) {
    const RobotModel robot = loadRobot(name);
    KinematicsData d(robot);
    for (int k = 0; k < 300; ++k) {
      Case c = robotCase(robot, d, rng, name);
      if (k % 2) {
        randomReference(rng, c);
        checkCase(c, nearest);
      } else {
        checkCase(c, minNorm);
      }
    }
  }
  minNorm.print("robots minimumNormTensions");
  nearest.print("robots nearestTensions");
  expectShares(minNorm);
  expectShares(nearest);
}
