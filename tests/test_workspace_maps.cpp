// Orientation sweeps, region measures, the symmetry of the comparison maps (thesis 2.5) and the
// force index with f_min > 0 of thesis ch. 4, each against an independent computation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "support.hpp"

using namespace cablekit;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Channel 0: length of cable 0; channel 1: theta, undefined above 0.1 rad.
void lengthAndTheta(const RobotModel&, const Pose& x, const KinematicsData& k, double* out) {
  out[0] = k.length[0];
  out[1] = x[2] > 0.1 + 1e-12 ? kNaN : x[2];
}

}  // namespace

// Worst, best and mean over a theta sweep equal the same reductions done by hand, NaN rules
// included (worst and mean: undefined if any swept pose is; best: defined if any is).
TEST(WorkspaceSweep, ReductionsMatchDirectLoops) {
  const RobotModel r = loadRobot("ennaiem");
  for (SweepReduction red : {SweepReduction::Worst, SweepReduction::Best, SweepReduction::Mean}) {
    GridSpec g;
    g.lo = {-0.02, -0.04, 0};
    g.hi = {0.04, 0.03, 0};
    g.points = {5, 4, 1};
    g.sweep.axes = {2, -1, -1};
    g.sweep.lo = {-0.2, 0, 0};
    g.sweep.hi = {0.2, 0, 0};
    g.sweep.points = {5, 1, 1};
    g.sweep.reduction = red;
    const GridResult res = evaluateGrid(r, g, {"l0", "theta"}, lengthAndTheta, GridOptions{2, {}});
    KinematicsData d(r);
    for (int i = 0; i < g.size(); ++i) {
      Pose x = g.pose(r, i);
      double lmin = 1e300, lmax = -1e300, lsum = 0, tmax = -1e300;
      bool undefined = false;
      for (int s = 0; s < 5; ++s) {
        x[2] = -0.2 + 0.1 * s;
        ASSERT_EQ(inverseKinematics(r, x, d), KinematicsStatus::Ok);
        lmin = std::min(lmin, d.length[0]), lmax = std::max(lmax, d.length[0]);
        lsum += d.length[0];
        if (x[2] > 0.1 + 1e-12)
          undefined = true;
        else
          tmax = std::max(tmax, x[2]);
      }
      ASSERT_TRUE(undefined);  // theta = 0.2 is swept, so channel 1 is partly undefined
      if (red == SweepReduction::Worst) {
        EXPECT_DOUBLE_EQ(res.at(i, 0), lmin);
        EXPECT_TRUE(std::isnan(res.at(i, 1)));
      } else if (red == SweepReduction::Best) {
        EXPECT_DOUBLE_EQ(res.at(i, 0), lmax);
        EXPECT_NEAR(res.at(i, 1), 0.1, 1e-15);
        EXPECT_NEAR(tmax, 0.1, 1e-15);
      } else {
        EXPECT_NEAR(res.at(i, 0), lsum / 5, 1e-15);
        EXPECT_TRUE(std::isnan(res.at(i, 1)));
      }
    }
  }
}

TEST(WorkspaceSweep, InvalidSweepsAreRejectedWithTheReason) {
  const RobotModel r = loadRobot("ennaiem");
  GridSpec g;
  g.lo = {-0.02, -0.02, 0};
  g.hi = {0.02, 0.02, 0};
  g.points = {5, 5, 1};
  g.sweep.axes = {1, -1, -1};  // y is a grid axis
  EXPECT_NE(g.validate(r).find("also a grid axis"), std::string::npos) << g.validate(r);
  g.sweep.axes = {3, -1, -1};
  EXPECT_NE(g.validate(r).find("not a pose coordinate"), std::string::npos) << g.validate(r);
  g.sweep.axes = {2, -1, -1};
  g.sweep.lo = {0.3, 0, 0};
  g.sweep.hi = {-0.3, 0, 0};
  EXPECT_NE(g.validate(r).find("lo <= hi"), std::string::npos) << g.validate(r);
  g.sweep.hi = {0.4, 0, 0};
  EXPECT_EQ(g.validate(r), "");
}

// The trapezoidal measure is exact for the whole rectangle and box, within a cell for a half-plane
// and within a percent of pi R^2 for a circle.
TEST(WorkspaceMeasure, RectanglesBoxesHalfPlanesAndCircles) {
  const RobotModel r = loadRobot("ennaiem");
  auto xOnly = [](const RobotModel&, const Pose& x, const KinematicsData&, double* o) {
    o[0] = x[0];
  };
  GridSpec g;
  g.lo = {-0.01, -0.05, 0};
  g.hi = {0.03, 0.05, 0};
  g.points = {41, 21, 1};
  const GridResult res = evaluateGrid(r, g, {"x"}, xOnly);
  EXPECT_NEAR(regionMeasure(res, 0, -1e9), 0.04 * 0.1, 1e-15);
  EXPECT_EQ(regionMeasure(res, 0, 1.0), 0.0);
  const double half = regionMeasure(res, 0, 0.0);  // x >= 0: 0.03 x 0.1, within one column
  EXPECT_NEAR(half, 0.03 * 0.1, 0.001 * 0.1 + 1e-15);
  EXPECT_THROW(regionMeasure(res, 1, 0.0), Error);

  GridSpec c = g;
  c.shape = RegionShape::Circle;
  c.centre = {0.01, 0.0};
  c.radius = 0.04;
  c.points = {401, 401, 1};
  const GridResult circ = evaluateGrid(r, c, {"x"}, xOnly);
  EXPECT_NEAR(regionMeasure(circ, 0, -1e9), std::numbers::pi * 0.04 * 0.04,
              0.01 * std::numbers::pi * 0.04 * 0.04);

  const RobotModel s = loadRobot(std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/spatial8.yaml");
  GridSpec b;
  b.shape = RegionShape::Box;
  b.lo = {-0.1, -0.05, -0.02};
  b.hi = {0.1, 0.05, 0.04};
  b.points = {11, 7, 5};
  const GridResult box = evaluateGrid(s, b, {"x"}, xOnly);
  EXPECT_NEAR(regionMeasure(box, 0, -1e9), 0.2 * 0.1 * 0.06, 1e-15);
}

// The CDDR and CDHD layouts are symmetric about both axes, so every index of thesis 2.5 maps
// (x, y, theta) to (-x, y, -theta) and (x, -y, -theta): the maps of Figs 2.6-2.11 at +-30 deg are
// mirror images, a check on the whole index chain at a non-zero orientation.
TEST(ComparisonMaps, MirrorSymmetryOfCddrAndCdhdAtThirtyDegrees) {
  constexpr int n = 41;
  const double t = 30 * std::numbers::pi / 180;
  for (const char* name : {"cddr", "cdhd"}) {
    const RobotModel r = loadRobot(name);
    const PlanarComparisonSetup s = planarComparisonSetup(r);
    ASSERT_NEAR(s.centre[0], 0, 1e-12);
    ASSERT_NEAR(s.centre[1], 0, 1e-12);
    const GridResult p = planarComparisonGrid(r, s, n, t, false);
    const GridResult q = planarComparisonGrid(r, s, n, -t, false);
    int compared = 0, boundary = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (int c = 0; c < 6; ++c) {
          const double a = p.at(j * n + i, c);
          for (const double b : {q.at(j * n + (n - 1 - i), c), q.at((n - 1 - j) * n + i, c)}) {
            if (std::isfinite(a) != std::isfinite(b)) {
              ++boundary;  // a pose on the workspace boundary, decided by rounding
              continue;
            }
            if (!std::isfinite(a)) continue;
            EXPECT_NEAR(a, b, 1e-7 * std::max(1.0, std::abs(a)))
                << name << " index " << c << " at " << i << "," << j;
            ++compared;
          }
        }
    EXPECT_GT(compared, 2 * 6 * n * n / 3) << name;  // most of the square is defined
    EXPECT_LT(boundary, 2 * 6 * n) << name;
  }
}

// Thesis ch. 4: iF with f_min = 5 N, f_max = 87 N (Fig. 4.1b) equals, at random poses, the
// distance of the origin to the hull of the 2^m corner forces; for Sophia-4 the structure matrix
// is rebuilt here from the eyelets, for Sophia-3 (tracking lower block, Fig. 4.2b) it is the
// library's.
TEST(ChapterFour, ForceIndexWithPositiveMinimumMatchesBruteForce) {
  std::mt19937_64 rng(20261212);
  for (const char* name : {"sophia4", "sophia3"}) {
    const RobotModel r = loadRobot(name);
    KinematicsData k(r);
    WrenchSetWorkspace ws;
    const CableVector lo = CableVector::Constant(r.numCables(), 5.0);
    const CableVector hi = CableVector::Constant(r.numCables(), 87.0);
    int positive = 0;
    for (int t = 0; t < 300; ++t) {
      const Pose x = test::randomPose(r, rng, 1.3);
      ASSERT_EQ(inverseKinematics(r, x, trackingBlocks(r, x), k), KinematicsStatus::Ok);
      Eigen::MatrixXd A = k.A;
      if (std::string(name) == "sophia4")
        for (int i = 0; i < r.numCables(); ++i)
          A.col(i) = (r.cable(i).exit.point.head<2>() - Eigen::Vector2d(x[0], x[1])).normalized();
      const double want = test::bruteForceIsotropicForce(A, 5.0, 87.0);
      ManipulabilityIndices mi;
      ASSERT_EQ(availableWrenchSet(k.A, lo, hi, ws), WrenchSetStatus::Ok);
      ASSERT_EQ(manipulabilityIndices(ws, 2, mi), WrenchSetStatus::Ok);
      EXPECT_NEAR(mi.force, want, 1e-9 * 87) << name << " at " << x.transpose();
      positive += want > 1.0;
    }
    EXPECT_GT(positive, 200) << name;  // most poses are inside the statics workspace
  }
}

// The claims of thesis 4.1 about Figs 4.1(b) and 4.2(b), f_min = 5 N, f_max = 87 N for both:
// Sophia-3's useful region (iF >= 50 N) is slightly smaller than Sophia-4's, and near the lower
// base (the guide) its force is much better: the alignment of Sophia-4's lower cables is gone.
TEST(ChapterFour, UsefulRegionsOfSophia4AndSophia3) {
  auto iF = [](const RobotModel& m, const Pose&, const KinematicsData& k, double* o) {
    thread_local WrenchSetWorkspace ws;
    const CableVector lo = CableVector::Constant(m.numCables(), 5.0);
    const CableVector hi = CableVector::Constant(m.numCables(), 87.0);
    ManipulabilityIndices mi;
    o[0] = availableWrenchSet(k.A, lo, hi, ws) == WrenchSetStatus::Ok &&
                   manipulabilityIndices(ws, 2, mi) == WrenchSetStatus::Ok
               ? mi.force
               : kNaN;
  };
  // Each trapezium's bounding box; y measured from the centroid origin of each robot's file: the
  // lower base is 345.16 mm (Sophia-4) and 287.63 mm (Sophia-3) below it.
  struct Case {
    const char* name;
    double lower, upper;
  };
  double useful[2], lowMin[2];
  int idx = 0;
  for (const Case& c : {Case{"sophia4", -0.34516, 0.25484}, Case{"sophia3", -0.28763, 0.21237}}) {
    const RobotModel r = loadRobot(c.name);
    GridSpec g;
    g.lo = {-0.45, c.lower, 0};
    g.hi = {0.45, c.upper, 0};
    g.points = {181, 121, 1};
    useful[idx] = regionMeasure(evaluateGrid(r, g, {"iF"}, iF), 0, 50.0);
    GridSpec band = g;  // 20-60 mm above the lower base, |x| <= 150 mm
    band.lo = {-0.15, c.lower + 0.02, 0};
    band.hi = {0.15, c.lower + 0.06, 0};
    band.points = {31, 5, 1};
    lowMin[idx] = statistics(evaluateGrid(r, band, {"iF"}, iF)).min;
    ++idx;
  }
  EXPECT_LT(useful[1], useful[0]);
  EXPECT_GT(useful[1], 0.7 * useful[0]);
  EXPECT_GT(lowMin[1], 1.5 * lowMin[0]);
}
