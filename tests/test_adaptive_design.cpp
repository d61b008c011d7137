// Adaptive designs of thesis ch. 3: closed forms against their derivations and the thesis' numbers,
// and every design's required disc checked with the workspace module's numeric iF.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "cablekit/design/adaptive.hpp"
#include "cablekit/indices/indices.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

constexpr double kPi = std::numbers::pi;

/// iF at one position of a design, blocks placed by adaptiveBlocks.
double forceAt(const AdaptiveDesign& d, const RobotModel& m, double x, double y) {
  KinematicsData k(m);
  Pose p(2);
  p << x, y;
  if (inverseKinematics(m, p, adaptiveBlocks(d.type, m, p), k) != KinematicsStatus::Ok)
    return std::nan("");
  auto ws = std::make_unique<WrenchSetWorkspace>();
  CableVector lo = CableVector::Zero(3), hi = CableVector::Constant(3, d.f_max);
  EXPECT_EQ(availableWrenchSet(k.A, lo, hi, *ws), WrenchSetStatus::Ok);
  return isotropicForce(*ws, 2);
}

/// Grid over the disc of radius `radius` about the origin, odd point count so that the points
/// (0, +-radius) and (+-radius, 0) are grid points.
GridSpec disc(double radius, int points = 201) {
  GridSpec g;
  g.shape = RegionShape::Circle;
  g.radius = radius;
  g.points = {points, points, 1};
  return g;
}

AdaptiveDesign design(AdaptiveDesignType t, double k, double f_max = 0) {
  AdaptiveRequirement q;
  q.k = k;
  q.f_max = f_max;
  return adaptiveDesign(t, q);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Closed forms

TEST(AdaptiveDesign, TraditionalRadiusRatioInvertsTheCriticalForce) {
  // (3.8) is the root of (3.7) = k; the thesis' own form (1/2 - 1/k) + sqrt(1/k^2 - 3/4) agrees
  // with the cancellation-free one.
  for (double k : {1e-6, 0.05, 0.25, 0.4645, 0.5, 0.75, 0.99, 1.0}) {
    const double rho = traditionalRadiusRatio(k);
    EXPECT_NEAR(traditionalCriticalForceRatio(rho), k, 1e-12) << k;
    if (k > 1e-3) {
      EXPECT_NEAR(rho, (0.5 - 1 / k) + std::sqrt(1 / (k * k) - 0.75), 1e-12) << k;
    }
    EXPECT_NEAR(traditionalAreaRatio(k), kPi * rho * rho / (3 * std::sqrt(3.0) / 4), 1e-15);
  }
  EXPECT_DOUBLE_EQ(traditionalRadiusRatio(0), 0.5);  // R_min = 2 r_REQ (3.2.1)
  EXPECT_NEAR(traditionalRadiusRatio(1), 0, 1e-15);
  EXPECT_THROW(traditionalRadiusRatio(1.1), Error);
  EXPECT_THROW(traditionalCriticalForceRatio(0.6), Error);
  EXPECT_NEAR(forceRatio(50, maxTensionForRatio(50, 0.3)), 0.3, 1e-15);
  EXPECT_NEAR(maxIsotropicForce(2.0), std::sqrt(3.0), 1e-15);  // (3.6)
}

TEST(AdaptiveDesign, SemiAdaptiveFormsAgreeWithTrigonometryAndTheDerivation) {
  for (double k : {0.1, 0.25, 0.4645, 0.5, 0.8, 0.95}) {
    const SemiAdaptiveRatios s = semiAdaptiveRatios(k);
    const double chi = s.chi_req;
    // (3.14a) sin chi_REQ = k sqrt 3 / 2 (printed "k sqrt(3/2)"), chi in [2 pi/3, pi].
    EXPECT_NEAR(std::sin(chi), k * std::sqrt(3.0) / 2, 1e-14);
    EXPECT_GE(chi, 2 * kPi / 3);
    // (3.23) against the trigonometric functions of chi_REQ.
    EXPECT_NEAR(std::tan(chi), -3 * k / std::sqrt(12 - 9 * k * k), 1e-12);
    EXPECT_NEAR(1 / std::cos(chi), -2 / std::sqrt(4 - 3 * k * k), 1e-12);
    EXPECT_NEAR(1 / std::tan(chi / 2), s.cot_half_chi, 1e-12);
    EXPECT_NEAR(s.cot_half_chi, (2 - std::sqrt(4 - 3 * k * k)) / (k * std::sqrt(3.0)), 1e-12);
    // (3.21a) with direct trigonometry, and the tangency condition derived in
    // docs/adaptive-design.md: alpha = -(1 + 2 cos chi) / (1 + sin chi).
    const double sec = 1 / std::cos(chi);
    EXPECT_NEAR(s.alpha, (2 + sec) * (std::tan(chi) - sec), 1e-12);
    EXPECT_NEAR(s.alpha, -(1 + 2 * std::cos(chi)) / (1 + std::sin(chi)), 1e-12);
    EXPECT_NEAR(s.h_over_l, s.cot_half_chi / 2 + s.alpha, 1e-15);  // (3.22)
    EXPECT_NEAR(s.centre[1], -(s.cot_half_chi + s.alpha), 1e-15);  // (3.21c)
  }
  // Limits: k -> 0 (f_max -> infinity) gives r/L = H/L = 1; k = 1 leaves no room (alpha = 0).
  EXPECT_NEAR(semiAdaptiveRatios(0).alpha, 1, 1e-15);
  EXPECT_NEAR(semiAdaptiveRatios(0).h_over_l, 1, 1e-15);
  EXPECT_NEAR(semiAdaptiveRatios(1).alpha, 0, 1e-15);
}

TEST(AdaptiveDesign, DiagramsOfFigures33And34) {
  const auto rows = adaptiveDesignDiagram(101);
  ASSERT_EQ(rows.size(), 101u);
  EXPECT_EQ(rows.front().k, 0);
  EXPECT_EQ(rows.back().k, 1);
  for (size_t j = 1; j < rows.size(); ++j) {
    // Both designs shrink monotonically with k (3.2.1: "monotonically decreasing function").
    EXPECT_LT(rows[j].traditional_r_over_R, rows[j - 1].traditional_r_over_R);
    EXPECT_LT(rows[j].semi_r_over_L, rows[j - 1].semi_r_over_L);
    EXPECT_LT(rows[j].traditional_area_ratio, rows[j - 1].traditional_area_ratio);
    // 3.2.4: the semi-adaptive design exploits the total area better "for each value of k".
    if (rows[j].k < 1) {
      EXPECT_GT(rows[j].semi_area_ratio, rows[j].traditional_area_ratio);
    }
  }
  // Fig. 3.4 end points: the traditional design at best pi/(3 sqrt 3) (r = R/2, k -> 0).
  EXPECT_NEAR(rows.front().traditional_area_ratio, kPi / (3 * std::sqrt(3.0)), 1e-12);
  EXPECT_NEAR(rows.front().semi_area_ratio, kPi / 4, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The thesis' numbers

TEST(AdaptiveDesign, DesignExampleOf324) {
  // r_REQ = 300 mm, F_REQ = 50 N. Thesis: traditional (k = 0.25) R ~ 741 mm, f_max ~ 231 N;
  // triangular R ~ 424 mm, circular R = 300 mm, both f_max ~ 58 N; semi-adaptive L ~ 506 mm,
  // H ~ 353 mm, f_max ~ 124 N.
  const AdaptiveDesign t = design(AdaptiveDesignType::Traditional, 0.25);
  EXPECT_NEAR(t.R, 0.741, 0.0005);
  EXPECT_NEAR(t.f_max, 231, 0.5);
  const AdaptiveDesign tr = design(AdaptiveDesignType::Triangular, 0.25);  // k ignored
  EXPECT_NEAR(tr.R, 0.424, 0.0005);
  EXPECT_NEAR(tr.f_max, 58, 0.5);
  EXPECT_EQ(tr.k, 1.0);
  const AdaptiveDesign c = design(AdaptiveDesignType::Circular, 0);
  EXPECT_NEAR(c.R, 0.300, 1e-15);
  EXPECT_NEAR(c.f_max, 58, 0.5);
  // The thesis prints "for k = 0.5" but its three numbers belong to k = 0.4645, the value of
  // Fig. 3.6(b): k = 0.5 gives L = 535.5 mm, H = 361.0 mm, f_max = 115.5 N.
  const AdaptiveDesign s = design(AdaptiveDesignType::SemiAdaptive, 0.4645);
  EXPECT_NEAR(s.L, 0.506, 0.0005);
  EXPECT_NEAR(s.H, 0.353, 0.0005);
  EXPECT_NEAR(s.f_max, 124, 0.5);
  const AdaptiveDesign s5 = design(AdaptiveDesignType::SemiAdaptive, 0.5);
  EXPECT_GT(std::abs(s5.L - 0.506), 0.025);
  EXPECT_NEAR(forceRatio(50, 124), 0.4645, 0.0015);  // the k that f_max = 124 N implies
  // Fixing f_max fixes k for every type; too weak a motor is rejected with the needed value.
  AdaptiveRequirement q;
  q.f_max = 100;
  EXPECT_NEAR(adaptiveDesign(AdaptiveDesignType::Traditional, q).k, 2 * 50 / (std::sqrt(3.0) * 100),
              1e-15);
  q.f_max = 50;
  try {
    adaptiveDesign(AdaptiveDesignType::Circular, q);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("57.73"), std::string::npos) << e.what();
  }
  EXPECT_THROW(design(AdaptiveDesignType::SemiAdaptive, 0), Error);
}

TEST(AdaptiveDesign, QuotedRatiosOf324And323) {
  // Triangular: r_REQ/R_opt = 1/sqrt 2 and A_us/A_tot = 2 pi / 9, from the model's geometry: the
  // farthest guide end and the area of the theoretical workspace (hull of the guides).
  const AdaptiveDesign t = design(AdaptiveDesignType::Triangular, 0);
  const RobotModel m = adaptiveDesignModel(t);
  const auto hull = theoreticalWorkspace(m);
  double far = 0;
  for (const Vec2& p : hull) far = std::max(far, p.norm());
  EXPECT_NEAR(t.r_req / far, 1 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(kPi * t.r_req * t.r_req / polygonArea(hull), 2 * kPi / 9, 1e-12);
  EXPECT_NEAR(t.area_ratio, 2 * kPi / 9, 1e-15);
  EXPECT_NEAR(kTriangularAreaRatio, 2 * kPi / 9, 1e-15);
  EXPECT_NEAR(kTriangularRadiusRatio, 1 / std::sqrt(2.0), 1e-15);
  // Semi-adaptive, k ~ 0.4645: (A_us/A_tot)_opt ~ 0.5 (3.2.3).
  EXPECT_NEAR(semiAdaptiveRatios(0.4645).area_ratio, 0.5, 0.005);
}

TEST(AdaptiveDesign, TheoreticalWorkspaceAreaOfEveryModel) {
  // A_tot of each design from its model: the hull's area, and a count of grid cells inside it.
  for (AdaptiveDesignType type : kAdaptiveDesignTypes) {
    const AdaptiveDesign d = design(type, 0.4);
    const RobotModel m = adaptiveDesignModel(d);
    const auto hull = theoreticalWorkspace(m);
    const double rel = type == AdaptiveDesignType::Circular ? 5e-6 : 1e-12;  // sampled arc
    EXPECT_NEAR(polygonArea(hull) / d.area_total, 1, rel) << toString(type);
    double lo = 1e9, hi = -1e9;
    for (const Vec2& p : hull) lo = std::min({lo, p.x(), p.y()}), hi = std::max({hi, p.x(), p.y()});
    const int n = 300;
    const double h = (hi - lo) / n;
    int inside = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        inside += insideConvexPolygon(hull, Vec2(lo + (i + 0.5) * h, lo + (j + 0.5) * h));
    EXPECT_NEAR(inside * h * h / d.area_total, 1, 0.01) << toString(type);
    EXPECT_NEAR(kPi * d.r_req * d.r_req / d.area_total, d.area_ratio, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Numeric iF over the required disc (the workspace module), blocks tracking the end-effector

TEST(AdaptiveDesign, TraditionalAndSemiAdaptiveMeetFreqExactlyOnTheirDisc) {
  // The minimum of iF over the disc is F_REQ: every grid point lies in the disc, so the grid
  // minimum is >= F_REQ, and the critical point (0, r_REQ) (the lowest point of the chi_2 arc for
  // the semi-adaptive design, a side midpoint direction for the triangle) is a grid point, so it
  // equals F_REQ to round-off (1e-9 relative). Then the critical points at 1 -+ 1 % of r_REQ lie
  // above and below F_REQ: the disc is the largest, which checks each closed form independently.
  for (AdaptiveDesignType type :
       {AdaptiveDesignType::Traditional, AdaptiveDesignType::SemiAdaptive})
    for (double k : {0.25, 0.4645, 0.7}) {
      SCOPED_TRACE(std::string(toString(type)) + " k = " + std::to_string(k));
      const AdaptiveDesign d = design(type, k);
      const RobotModel m = adaptiveDesignModel(d);
      const double r = d.r_req;
      const GridResult g = adaptiveForceGrid(d, m, disc(r), GridOptions{2, {}});
      const RegionStatistics st = statistics(g, 0);
      EXPECT_GT(st.count, 31000);
      EXPECT_NEAR(st.min, d.f_req, 1e-9 * d.f_req);
      EXPECT_NEAR(statistics(g, 1).min, k, 1e-9);  // the iF/iF,max channel is k
      // Critical directions: the triangle's three side midpoints (90, 210, 330 deg); for the
      // semi-adaptive design the top (3.19) and the tangent points to the lines sin chi_3,1 =
      // sin chi_REQ (3.16), at (+-cos chi, -sin chi) from the centre.
      std::vector<Vec2> dirs;
      if (type == AdaptiveDesignType::Traditional) {
        for (double a : {90.0, 210.0, 330.0})
          dirs.emplace_back(std::cos(a * kPi / 180), std::sin(a * kPi / 180));
      } else {
        const double chi = d.chi_req;
        dirs = {Vec2(0, 1), Vec2(std::cos(chi), -std::sin(chi)),
                Vec2(-std::cos(chi), -std::sin(chi))};
      }
      for (const Vec2& u : dirs) {
        EXPECT_NEAR(forceAt(d, m, r * u.x(), r * u.y()), d.f_req, 1e-9 * d.f_req);
        EXPECT_GT(forceAt(d, m, 0.99 * r * u.x(), 0.99 * r * u.y()), d.f_req * (1 + 1e-4));
        EXPECT_LT(forceAt(d, m, 1.01 * r * u.x(), 1.01 * r * u.y()), d.f_req * (1 - 1e-4));
      }
      // A slightly larger disc (above the guide, for the semi-adaptive design) fails.
      const GridResult big = adaptiveForceGrid(d, m, disc(1.02 * r, 101), GridOptions{2, {}});
      double worst = 1e300;
      for (int i = 0; i < big.spec.size(); ++i)
        if (std::isfinite(big.at(i)) && big.spec.pose(m, i)[1] > -r)
          worst = std::min(worst, big.at(i));
      EXPECT_LT(worst, d.f_req * (1 - 1e-3));
    }
}

TEST(AdaptiveDesign, FullyAdaptiveDesignsKeepTheOptimumOnTheWholeDisc) {
  // i_F = i_F,max everywhere in the disc (3.2.2), = F_REQ with f_max,OPT; an oversized motor just
  // scales it. Beyond the disc the design fails (the guides end there).
  for (AdaptiveDesignType type : {AdaptiveDesignType::Triangular, AdaptiveDesignType::Circular})
    for (double f_max : {0.0, 90.0}) {
      SCOPED_TRACE(std::string(toString(type)) + " f_max = " + std::to_string(f_max));
      const AdaptiveDesign d = design(type, 0, f_max);
      const RobotModel m = adaptiveDesignModel(d);
      const GridResult g = adaptiveForceGrid(d, m, disc(d.r_req), GridOptions{2, {}});
      const RegionStatistics st = statistics(g, 0);
      EXPECT_GT(st.count, 31000);  // only points on the guides themselves are lost
      EXPECT_NEAR(st.min, d.i_f_max, 1e-9 * d.i_f_max);
      EXPECT_NEAR(st.max, d.i_f_max, 1e-9 * d.i_f_max);
      if (f_max == 0) {
        EXPECT_NEAR(st.min, d.f_req, 1e-9 * d.f_req);
      }
      const GridResult big = adaptiveForceGrid(d, m, disc(1.02 * d.r_req, 101), GridOptions{2, {}});
      EXPECT_LT(statistics(big, 0).min, d.f_req * (1 - 1e-3));
    }
}

TEST(AdaptiveDesign, BlocksFollowThePlanningRules) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const AdaptiveDesign c = design(AdaptiveDesignType::Circular, 0);
  const AdaptiveDesign t = design(AdaptiveDesignType::Triangular, 0);
  const AdaptiveDesign s = design(AdaptiveDesignType::SemiAdaptive, 0.4645);
  const RobotModel mc = adaptiveDesignModel(c), mt = adaptiveDesignModel(t),
                   ms = adaptiveDesignModel(s);
  KinematicsData kc(mc), kt(mt), ks(ms);
  for (int trial = 0; trial < 300; ++trial) {
    Pose p(2);
    do p << u(rng) * c.r_req, u(rng) * c.r_req;
    while (p.norm() > 0.98 * c.r_req);
    // (3.11): exits on the circle, cable 1 radial (outward), cables at 120 deg to each other.
    ASSERT_EQ(inverseKinematics(mc, p, adaptiveBlocks(c.type, mc, p), kc), KinematicsStatus::Ok);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(kc.exit_point.col(i).norm(), c.R, 1e-12);
      EXPECT_NEAR(kc.unit_vectors.col(i).dot(kc.unit_vectors.col((i + 1) % 3)), -0.5, 1e-9);
    }
    if (p.norm() > 1e-3) {
      EXPECT_NEAR(kc.unit_vectors.col(0).head<2>().dot(p.normalized()), 1, 1e-9);
    }
    // (3.10): each cable orthogonal to its straight guide.
    ASSERT_EQ(inverseKinematics(mt, p, adaptiveBlocks(t.type, mt, p), kt), KinematicsStatus::Ok);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(kt.unit_vectors.col(i).dot(mt.blocks()[static_cast<size_t>(i)].guide.direction),
                  0, 1e-12);
    // (3.24a): the lower cable stays vertical while x is within the guide.
    ASSERT_EQ(inverseKinematics(ms, p, adaptiveBlocks(s.type, ms, p), ks), KinematicsStatus::Ok);
    EXPECT_NEAR(ks.unit_vectors(0, 0), 0, 1e-12);
  }
  // At the centre, the circular design keeps its home configuration.
  const Pose o = Pose::Zero(2);
  EXPECT_TRUE(adaptiveBlocks(c.type, mc, o).isApprox(mc.homeBlocks(), 1e-12));
}

TEST(AdaptiveDesign, ModelsMatchTheDesignGeometry) {
  const AdaptiveDesign t = design(AdaptiveDesignType::Traditional, 0.25);
  const RobotModel mt = adaptiveDesignModel(t);
  ASSERT_EQ(mt.numCables(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mt.cable(i).exit.point.norm(), t.R, 1e-12);
    EXPECT_EQ(mt.cable(i).f_min, 0);
    EXPECT_NEAR(mt.cable(i).f_max, t.f_max, 1e-9);
  }
  // Same as the built-in 'triangle' robot, which is this design example.
  const RobotModel tri = loadRobot("triangle");
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(mt.cable(i).exit.point.isApprox(tri.cable(i).exit.point, 1e-12)) << i;
  const AdaptiveDesign s = design(AdaptiveDesignType::SemiAdaptive, 0.4645);
  const RobotModel ms = adaptiveDesignModel(s);
  ASSERT_EQ(ms.numBlocks(), 1);
  EXPECT_NEAR((ms.cable(1).exit.point - ms.cable(2).exit.point).norm(), 2 * s.L, 1e-12);
  const double guide_y = ms.blocks()[0].guide.origin.y();
  EXPECT_NEAR(ms.cable(1).exit.point.y() - guide_y, 2 * s.H, 1e-12);
  EXPECT_NEAR(guide_y, -s.r_req, 1e-15);  // the guide is tangent to the disc
  EXPECT_NEAR(ms.blocks()[0].guide.max - ms.blocks()[0].guide.min, s.guide_length, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// 3-DOF square design (3.3, Fig. 3.8)

TEST(AdaptiveDesign, SquareDexterityMatchesAClosedFormOnTheAxis) {
  // At (x, 0) with c_i = +-r alternating (Feriba-3 wrap), L_A = sqrt 2 r: A_bar A_bar^T =
  // [2(a^2/l1^2 + b^2/l2^2), 0, 0; 0, 2 L^2 (1/l1^2 + 1/l2^2), sqrt 2 L (1/l1 - 1/l2); .., 2]
  // with a = L - x, b = L + x, l1^2 = a^2 + L^2, l2^2 = b^2 + L^2 (docs/adaptive-design.md).
  for (double r : {0.01, 0.03}) {
    const double L = 0.4;
    const RobotModel m = squareDexterityModel(L, r);
    KinematicsData k(m);
    DexterityOptions o;
    o.characteristic_length = std::sqrt(2.0) * r;
    for (double x : {0.0, 0.1, 0.2, 0.35})
      for (double th : {0.0, 0.7}) {
        Pose p(3);
        p << x, 0, th;
        ASSERT_EQ(inverseKinematics(m, p, k), KinematicsStatus::Ok);
        double v;
        ASSERT_EQ(dexterity(m, k, o, v), IndexStatus::Ok);
        const double a = L - x, b = L + x, l1 = std::hypot(a, L), l2 = std::hypot(b, L);
        Eigen::Matrix3d M;
        M << 2 * (a * a / (l1 * l1) + b * b / (l2 * l2)), 0, 0, 0,
            2 * L * L * (1 / (l1 * l1) + 1 / (l2 * l2)), std::sqrt(2.0) * L * (1 / l1 - 1 / l2), 0,
            std::sqrt(2.0) * L * (1 / l1 - 1 / l2), 2;
        const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues();
        EXPECT_NEAR(v, std::sqrt(ev[0] / ev[2]), 1e-12) << x << " " << th << " " << r;
      }
  }
}

TEST(AdaptiveDesign, SquareDexterityArcMinimumIsTheDiscMinimum) {
  // The symmetric arc 0 <= phi <= pi/4 carries the disc's minimum: compare with a full grid over
  // the disc (another L and r, and theta = 0.4: the index depends on r/L only). The grid minimum
  // is >= the true one, and <= it plus |grad| h (h = 2 rho L / 100, |grad| < 1/L).
  const double L = 0.25, r = 0.02;
  const RobotModel m = squareDexterityModel(L, r);
  for (double rho : {0.3, 0.465, 0.8, 1.0}) {
    GridSpec g = disc(rho * L, 101);
    g.base = Pose::Zero(3);
    g.base[2] = 0.4;
    const GridResult res = evaluateGrid(
        m, g, {"dexterity"},
        [r](const RobotModel& mm, const Pose&, const KinematicsData& k, double* out) {
          DexterityOptions o;
          o.characteristic_length = std::sqrt(2.0) * r;
          if (dexterity(mm, k, o, out[0]) != IndexStatus::Ok) out[0] = std::nan("");
        },
        GridOptions{2, {}});
    const RegionStatistics st = statistics(res);
    const double arc = squareDesignMinDexterity(rho);
    EXPECT_GE(st.min, arc - 1e-9) << rho;
    EXPECT_LE(st.min - arc, 2 * rho / 100) << rho;
    EXPECT_NEAR(st.max, 1.0, 1e-3) << rho;  // isotropic at the centre
  }
  EXPECT_NEAR(squareDesignMinDexterity(0), 1.0, 1e-12);
}

TEST(AdaptiveDesign, Fig38BendIsTheMinimumMovingFromTheAxisToTheDiagonal) {
  // Fig. 3.8(a) bends near kappa^-1 = 0.69-0.72. Cross-check: a fine search over the whole circle
  // of radius rho L (the index decreases away from the centre, so the disc's minimum is on it)
  // finds the library's value, and the minimiser leaves the axis (phi = 0) near rho = 0.755 and
  // reaches the diagonal (phi = pi/4) near rho = 0.857: the bend is real, and a smooth one.
  const double r = 0.05;
  const RobotModel m = squareDexterityModel(1.0, r);
  KinematicsData kd(m);
  auto at = [&](double phi, double rho) {
    Pose p(3);
    p << rho * std::cos(phi), rho * std::sin(phi), 0.0;
    double v = std::nan("");
    DexterityOptions o;
    o.characteristic_length = std::sqrt(2.0) * r;
    if (inverseKinematics(m, p, kd, kStructure) != KinematicsStatus::Ok ||
        dexterity(m, kd, o, v) != IndexStatus::Ok)
      ADD_FAILURE() << phi << " " << rho;
    return v;
  };
  for (double rho : {0.70, 0.76, 0.80, 0.83, 0.85, 0.86, 0.90}) {
    double best = 2.0, where = 0.0;
    const int n = 5760;  // 1/16 deg over the full circle
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * kPi * j / n, v = at(phi, rho);
      if (v < best) best = v, where = std::abs(std::remainder(phi, kPi / 2));
    }
    const double lib = squareDesignMinDexterity(rho);
    EXPECT_LE(lib, best + 1e-12) << rho;
    EXPECT_NEAR(lib, best, 1e-6) << rho;  // the grid's step costs < 1e-6 near a minimum
    if (rho <= 0.75) {
      EXPECT_LT(where, 1e-9) << rho;
    } else if (rho >= 0.86) {
      EXPECT_NEAR(where, kPi / 4, 1e-3) << rho;
    } else {
      EXPECT_GT(where, 0.01) << rho;
      EXPECT_LT(where, kPi / 4 - 0.01) << rho;
    }
  }
  // No corner: one-sided slopes agree along the bend (they differ by 40 % across it).
  const double h = 1e-4;
  for (double rho = 0.70; rho <= 0.95; rho += 0.005) {
    const double a = squareDesignMinDexterity(rho - h), b = squareDesignMinDexterity(rho),
                 c = squareDesignMinDexterity(rho + h);
    EXPECT_NEAR((b - a) / h, (c - b) / h, 0.01 * std::abs(c - b) / h + 2e-3) << rho;
  }
  EXPECT_NEAR(squareDesignMinDexterity(0.75), 0.719174, 1e-6);
  EXPECT_NEAR(squareDesignMinDexterity(0.86), 0.691573, 1e-6);
}

TEST(AdaptiveDesign, SquareDexterityNumbersOf333) {
  // Thesis 3.3.3: kappa_REQ^-1 = 0.8 -> (r_REQ/L)_opt ~ 0.465, (A_us/A_tot)_opt ~ 0.170; at 0.9
  // the ratio is "approximately halved" and the area ratio "approximately reduced to one quarter".
  const double r8 = squareDesignRadiusRatio(0.8), r9 = squareDesignRadiusRatio(0.9);
  EXPECT_NEAR(r8, 0.465, 0.0015);
  EXPECT_NEAR(squareDesignAreaRatio(r8), 0.170, 0.0015);
  EXPECT_NEAR(r9 / r8, 0.5, 0.1);
  EXPECT_NEAR(squareDesignAreaRatio(r9) / squareDesignAreaRatio(r8), 0.25, 0.06);
  // The bisection's answer is the design limit.
  EXPECT_NEAR(squareDesignMinDexterity(r8), 0.8, 1e-8);
  EXPECT_LT(squareDesignMinDexterity(r8 * 1.001), 0.8);
  // Fig. 3.8(a) is decreasing and lower bounded at r_REQ = L.
  const auto rows = squareDexterityDiagram(21);
  for (size_t j = 1; j < rows.size(); ++j) EXPECT_LT(rows[j].kappa_min, rows[j - 1].kappa_min);
  EXPECT_NEAR(rows.back().kappa_min, squareDesignMinDexterity(1.0), 1e-15);
  EXPECT_THROW(squareDesignRadiusRatio(0.5), Error);
  EXPECT_NEAR(kSquareAdaptiveAreaRatio, kPi / 4, 1e-15);  // 3.3.2, Fig. 3.9(a)
}
