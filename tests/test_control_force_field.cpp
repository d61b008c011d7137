// Elliptical force tunnel (thesis 5.6.4) and straight virtual wall (5.7) against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cablekit/control/force_field.hpp"
#include "cablekit/error.hpp"

using namespace cablekit;

namespace {

ForceTunnelParameters params() {
  ForceTunnelParameters p;
  p.wall_stiffness = 500;
  p.time = 4.0;
  p.delay1 = 2.0;
  p.delay2 = 1.0;
  p.r = 0.02;
  p.early_reach_distortion = 3.0;
  p.reach_radius = 0.01;
  return p;
}

}  // namespace

TEST(ControlForceTunnel, ParametersAreValidated) {
  EXPECT_NO_THROW(EllipticalForceTunnel{params()});
  ForceTunnelParameters p = params();
  p.delay1 = 5.0;  // after `time`
  try {
    EllipticalForceTunnel t(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("delay1"), std::string::npos) << e.what();
  }
  p = params();
  p.delay2 = 4.0;
  EXPECT_THROW(EllipticalForceTunnel{p}, Error);
  p = params();
  p.r = 0;
  EXPECT_THROW(EllipticalForceTunnel{p}, Error);
}

TEST(ControlForceTunnel, FociFollowTheVirtualTimePlan) {
  EllipticalForceTunnel t(params());
  const Vec2 s(0.0, 0.0), g(0.1, 0.05);
  t.startTask(s, g);
  Vec2 pi, pf;
  t.foci(0.0, pi, pf);  // a circle at the start
  EXPECT_TRUE(pi.isApprox(s) && pf.isApprox(s));
  t.foci(0.5, pi, pf);  // (5.32a): P_f = s + v_Pf et, v_Pf = (g - s) / delay1
  EXPECT_NEAR((pf - (s + (g - s) * 0.5 / 2.0)).norm(), 0, 1e-15);
  EXPECT_NEAR((pi - s).norm(), 0, 1e-15);
  t.foci(2.5, pi, pf);  // (5.32b): v_Pi = (g - s) / (time - delay2)
  EXPECT_NEAR((pf - g).norm(), 0, 1e-15);
  EXPECT_NEAR((pi - (s + (g - s) * 1.5 / 3.0)).norm(), 0, 1e-15);
  t.foci(6.0, pi, pf);  // after `time` both at the target (P_i held there)
  EXPECT_NEAR((pi - g).norm() + (pf - g).norm(), 0, 1e-15);
}

TEST(ControlForceTunnel, ForceIsElasticOutsideAndZeroInside) {
  EllipticalForceTunnel t(params());
  t.startTask(Vec2(0, 0), Vec2(0.1, 0));
  FieldOutput out;
  EXPECT_EQ(t.update(0.0, Vec2(0.01, 0.005), out), FieldStatus::Free);
  EXPECT_EQ(out.force.norm(), 0.0);
  // Outside the start circle (r = 20 mm) by 10 mm: 500 N/m * 0.01 m = 5 N toward the centre.
  EXPECT_EQ(t.update(0.0, Vec2(0.0, 0.03), out), FieldStatus::Wall);
  EXPECT_NEAR(out.distance, 0.01, 1e-15);
  EXPECT_NEAR((out.force - Vec2(0, -5.0)).norm(), 0, 1e-12);
  // A hand left at the start feels a push toward the goal once P_i has moved past it by > r.
  for (int k = 0; k < 3000; ++k) t.update(1e-3, Vec2(0, 0), out);  // et = 3 s
  Vec2 pi, pf;
  t.foci(t.virtualTime(), pi, pf);
  EXPECT_NEAR(pi.x(), 0.1 * 2.0 / 3.0, 1e-9);  // 66.7 mm: the rear vertex at 46.7 mm
  EXPECT_NEAR(out.distance, pi.x() - 0.02, 1e-9);
  EXPECT_GT(out.force.x(), 0);
  EXPECT_NEAR(out.force.y(), 0, 1e-12);
}

TEST(ControlForceTunnel, EarlyReachSpeedsUpTheVirtualTime) {
  EllipticalForceTunnel t(params());
  t.startTask(Vec2(0, 0), Vec2(0.1, 0));
  FieldOutput out;
  int k = 0;
  // The hand jumps to the target at once: M = 3 from the first cycle, so et = time after 4/3 s.
  for (; k < 10000 && t.update(1e-3, Vec2(0.1, 0), out) != FieldStatus::Completed; ++k) {
  }
  EXPECT_NEAR(k * 1e-3, 4.0 / 3.0, 2e-3);
  EXPECT_DOUBLE_EQ(t.timeDistortion(), 3.0);
  // Without reaching the target, the virtual time is the real one.
  t.startTask(Vec2(0, 0), Vec2(0.1, 0));
  for (k = 0; k < 10000 && t.update(1e-3, Vec2(0.05, 0), out) != FieldStatus::Completed; ++k) {
  }
  EXPECT_NEAR(k * 1e-3, 4.0, 2e-3);
  // Changing M integrates: the foci do not jump.
  t.startTask(Vec2(0, 0), Vec2(0.1, 0));
  for (k = 0; k < 1500; ++k) t.update(1e-3, Vec2(0.05, 0), out);
  Vec2 a, b, c, d;
  t.foci(t.virtualTime(), a, b);
  t.setTimeDistortion(5.0);
  t.update(1e-3, Vec2(0.05, 0), out);
  t.foci(t.virtualTime(), c, d);
  EXPECT_LT((c - a).norm(), 0.1 * 5e-3 / 3.0 + 1e-12);
  FieldOutput o2;
  EXPECT_EQ(t.update(std::nan(""), Vec2(0, 0), o2), FieldStatus::NonFinite);
  EXPECT_EQ(o2.force.norm(), 0.0);
}

TEST(ControlVirtualWall, ReproducesTheLineOfSection57) {
  VirtualWall w;  // defaults: line at 2 pi / 3 through the origin, 10 N/mm, solid on the left
  EXPECT_TRUE(w.validate().empty());
  EXPECT_NEAR(std::atan2(w.outwardNormal().y(), w.outwardNormal().x()), std::numbers::pi / 6,
              1e-15);
  FieldOutput out;
  // x1 = (-15, 0) mm is inside by 15 cos(30 deg) = 12.99 mm: 129.9 N along phi = pi / 6.
  EXPECT_EQ(w.evaluate(Vec2(-0.015, 0), Vec2::Zero(), out), FieldStatus::Wall);
  EXPECT_NEAR(out.distance, 0.015 * std::cos(std::numbers::pi / 6), 1e-15);
  EXPECT_NEAR(out.force.norm(), 1e4 * 0.015 * std::cos(std::numbers::pi / 6), 1e-9);
  EXPECT_NEAR(std::atan2(out.force.y(), out.force.x()), std::numbers::pi / 6, 1e-12);
  // x2 = (85, 0) mm is free.
  EXPECT_EQ(w.evaluate(Vec2(0.085, 0), Vec2::Zero(), out), FieldStatus::Free);
  EXPECT_EQ(out.force.norm(), 0.0);
  // Damping adds only while inside and never pulls the hand in.
  w.damping = 100;
  w.evaluate(Vec2(-0.001, 0), Vec2(1.0, 0), out);
  EXPECT_GE(out.force.dot(w.outwardNormal()), 0.0);
}
