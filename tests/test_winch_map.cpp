// The one winch map (include/cablekit/kinematics/winch_map.hpp): the robot's winches completed
// once, the conversions against hand-computed numbers of the built-in robots, and the simulator,
// the sensors and the controllers' DriveMap reading the same map.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cablekit/control/drives.hpp"
#include "cablekit/dynamics/sensors.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/kinematics/winch_map.hpp"
#include "cablekit/model/load.hpp"

namespace cablekit {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(WinchMap, ConvertsSophia3sLowerWinch) {
  // Lower winch (thesis 4.4.2, 4.6.2): drum r = 23 mm, worm gear G = 7, 4 x 2048 counts per motor
  // turn, series spring of free length 22.1 mm.
  const RobotModel m = loadRobot("sophia3");
  const WinchMap w(m);
  ASSERT_EQ(w.size(), 3);
  KinematicsData k(m);
  ASSERT_EQ(inverseKinematics(m, m.home(), k, kLengthsOnly), KinematicsStatus::Ok);
  EXPECT_EQ(w.restLengthAtZero()[0], k.length[0]);
  EXPECT_NEAR(w.restLengthAtZero()[2], k.length[2] - 0.0221, 1e-15);  // minus the spring (5.27)
  const double l0 = w.restLengthAtZero()[2];
  // 23 mm of cable paid out turn the drum 1 rad and the motor 7 rad.
  EXPECT_NEAR(w.motorAngle(2, l0 + 0.023), 7.0, 1e-12);
  EXPECT_NEAR(w.restLength(2, 7.0), l0 + 0.023, 1e-15);
  EXPECT_EQ(w.encoderCounts(2, 2 * kPi), 8192);
  EXPECT_EQ(w.encoderCounts(2, 7.0), 9127);  // 7 / (2 pi) * 8192 = 9126.58
  EXPECT_NEAR(w.motorAngleFromCounts(2, 4096), kPi, 1e-15);
  // tau = r f / G: 94 N need 0.3089 N m; the SA01A's 0.955 N m hold 290.65 N.
  EXPECT_NEAR(w.torque(2, 94.0), 0.30885714285714283, 1e-15);
  EXPECT_NEAR(w.tension(2, 0.955), 290.65217391304344, 1e-10);
  // q' = G l0' / r: 0.1 m/s of rest length is 30.43 rad/s at the motor, and back.
  EXPECT_NEAR(w.motorSpeed(2, 0.1), 30.434782608695656, 1e-12);
  EXPECT_NEAR(w.restLengthRate(2, w.motorSpeed(2, 0.1)), 0.1, 1e-15);
  // The motor limits of the file come through (Table 4.4, SA01A).
  EXPECT_EQ(w.winch(2).max_torque, 0.955);
  EXPECT_NEAR(w.winch(2).max_speed, 5000 * 2 * kPi / 60, 1e-12);
  EXPECT_EQ(w.firstUnknownDrum(), -1);
  EXPECT_EQ(w.firstUnknownInertia(), -1);
}

TEST(WinchMap, DefaultsCompleteWhatTheFileLeavesUnknown) {
  RobotSpec s = loadRobot("cube2").spec();
  for (Cable& c : s.cables)
    c.winch.drum_radius = 0, c.winch.inertia = 0, c.winch.counts_per_turn = 0;
  s.cables[0].winch.drum_radius = 0.02;  // known: kept
  const RobotModel m(s);
  const WinchMap none(m);
  EXPECT_EQ(none.firstUnknownDrum(), 1);
  EXPECT_EQ(none.firstUnknownInertia(), 0);
  EXPECT_TRUE(std::isnan(none.motorAngle(1, 0.3)));
  EXPECT_TRUE(std::isnan(none.restLength(1, 1.0)));
  EXPECT_EQ(none.encoderCounts(1, 1.0), 0);  // counts unknown
  const WinchMap filled(m, WinchDefaults{0.015, 5e-3, 64});
  EXPECT_EQ(filled.firstUnknownDrum(), -1);
  EXPECT_EQ(filled.firstUnknownInertia(), -1);
  EXPECT_EQ(filled.winch(0).drum_radius, 0.02);
  EXPECT_EQ(filled.winch(1).drum_radius, 0.015);
  EXPECT_EQ(filled.winch(1).inertia, 5e-3);
  EXPECT_EQ(filled.winch(1).counts_per_turn, 64);
  EXPECT_EQ(filled.winch(1).gear_ratio, 150.0);
  // One count of a 64-count encoder behind 1:150 is 15 mm * 2 pi / (64 * 150) = 9.8 um of cable.
  EXPECT_NEAR(
      filled.restLength(1, filled.motorAngleFromCounts(1, 1)) - filled.restLengthAtZero()[1],
      9.817477042468103e-06, 1e-15);
  EXPECT_THROW(WinchMap(m, WinchDefaults{-1.0, 0.0, 0}), Error);
  EXPECT_THROW(WinchMap(m, WinchDefaults{0.0, std::nan(""), 0}), Error);
  EXPECT_THROW(WinchMap(m, WinchDefaults{0.0, 0.0, -3}), Error);
  // DriveMap is the map that refuses an unknown drum, naming the key to set.
  try {
    const DriveMap d(m);
    ADD_FAILURE() << "a robot without drum radius was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cable 'c2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("winch.drum_radius_mm"), std::string::npos) << e.what();
  }
}

TEST(WinchMap, SimulatorSensorsAndDriveMapReadTheSameMap) {
  for (const char* name : {"sophia3", "cube2", "ennaiem"}) {
    SCOPED_TRACE(name);
    const RobotModel m = loadRobot(name);
    const SimulatorOptions so;
    const WinchMap w(m, WinchDefaults{so.drum_radius_if_unknown, so.winch_inertia_if_unknown, 0});
    Simulator sim(m, so);
    const DriveMap d(m);
    Sensors sen(m);
    SimulatorState st = sim.state();
    for (int i = 0; i < m.numCables(); ++i) {
      EXPECT_EQ(sim.drumRadius(i), w.winch(i).drum_radius);
      EXPECT_EQ(sim.drumInertia(i), w.winch(i).inertia);
      EXPECT_EQ(sim.winches().winch(i).max_torque, m.cable(i).winch.max_torque);
      EXPECT_EQ(d.restLengthAtZero()[i], w.restLengthAtZero()[i]);
      EXPECT_EQ(sim.restLength(i, 0.37), d.restLength(i, 0.37));
      EXPECT_EQ(sen.countsPerTurn(i), m.cable(i).winch.counts_per_turn);
      st.motor_angle[i] += 0.5 + 0.1 * i;  // paid out: slack, nothing moves
    }
    sim.setState(st);
    SensorReadings r;
    sen.sample(sim, r);
    for (int i = 0; i < m.numCables(); ++i) {
      const long long counts = w.encoderCounts(i, st.motor_angle[i]);
      EXPECT_GT(counts, 0);
      EXPECT_EQ(r.encoder_counts[i], counts);
      EXPECT_EQ(r.motor_angle[i], w.motorAngleFromCounts(i, counts));
    }
  }
}

}  // namespace
}  // namespace cablekit
