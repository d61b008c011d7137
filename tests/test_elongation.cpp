// Cable elongation and series springs (thesis 5.20-5.22, 5.27-5.28) and the motor maps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

#include "support.hpp"

using namespace cablekit;

TEST(Elongation, LogarithmicStrainLaw) {
  // Thesis 5.6.2: E = 7000 MPa, A = 0.28 mm^2, so EA = 1960 N; under 5 N a 1 m cable stretches by
  // e^(5/1960) - 1 = 2.5544 mm, against 2.5510 mm for the small-strain law.
  const double ea = 7000e6 * 0.28e-6;
  EXPECT_NEAR(ea, 1960.0, 1e-9);
  EXPECT_NEAR(stretchedLength(1.0, 5.0, ea) - 1.0, 2.5543e-3, 1e-7);
  EXPECT_NEAR(stretchedLengthLinear(1.0, 5.0, ea) - 1.0, 5.0 / 1960.0, 1e-15);
  // sigma = E ln(l / l0) with sigma = f / A  (5.20)
  const double l = stretchedLength(0.7, 30.0, ea);
  EXPECT_NEAR(7000e6 * std::log(l / 0.7), 30.0 / 0.28e-6, 1e-3);
  EXPECT_NEAR(unstretchedLength(l, 30.0, ea), 0.7, 1e-15);
  EXPECT_DOUBLE_EQ(stretchedLength(0.7, 30.0, 0.0), 0.7);  // inextensible
}

TEST(Elongation, LinearAndLogarithmicLawsDifferAsTheSophia3FileSays) {
  // data/robots/sophia3.yaml: at 94 N (f_max) the linear law stretches 1.17 mm per metre less,
  // 2.4 % of the stretch; at 100 N 1.32 mm per metre. The series e^x - 1 - x = x^2/2 + x^3/6 + ...
  // is the independent check of the library's two laws.
  const double ea = 1960.0;
  for (const auto& [f, mm_per_m, share] : {std::tuple{94.0, 1.17, 0.024}, {100.0, 1.32, 0.026}}) {
    const double x = f / ea;
    const double d = stretchedLength(1.0, f, ea) - stretchedLengthLinear(1.0, f, ea);
    EXPECT_NEAR(d, x * x / 2 + x * x * x / 6 + x * x * x * x / 24, 1e-8) << f;
    EXPECT_NEAR(d * 1e3, mm_per_m, 0.005) << f;
    EXPECT_NEAR(d / x, share, 0.0005) << f;
  }
}

TEST(Elongation, SeriesSpringRoundTrip) {
  Cable c;
  c.ea = 1960;
  c.spring = SeriesSpring{1500.0, 0.08};
  for (double f : {0.0, 5.0, 20.0, 80.0}) {
    const double l0 = 0.43;
    const double total = totalLength(c, l0, f);
    EXPECT_NEAR(total, l0 * std::exp(f / 1960.0) + 0.08 + f / 1500.0, 1e-15);  // (5.27)
    EXPECT_NEAR(cableRestLength(c, total, f), l0, 1e-15);                      // (5.28)
  }
}

TEST(Elongation, MotorAngleAndEncoder) {
  Winch w;
  w.drum_radius = 0.02;
  w.gear_ratio = 150;
  w.counts_per_turn = 1024;
  const double q = motorAngle(w, 0.52, 0.50);
  EXPECT_NEAR(q, 150 * 0.02 / 0.02, 1e-12);
  EXPECT_NEAR(lengthFromMotorAngle(w, q, 0.50), 0.52, 1e-15);
  const long long counts = encoderCounts(w, q);
  EXPECT_EQ(counts, std::llround(150.0 / (2 * std::numbers::pi) * 1024));
  EXPECT_NEAR(motorAngleFromCounts(w, counts), q, 2 * std::numbers::pi / 1024);
  Winch none;
  EXPECT_TRUE(std::isnan(motorAngle(none, 1, 0)));
}
