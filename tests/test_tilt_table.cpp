// Sophia-3's tilt drive firmware (firmware/tilt_drive/tilt_core.hpp) on the simulated table
// (firmware/tilt_drive/sim/sim_table.hpp), its angle read by the simulated device's
// potentiometer (SimulatedBackend::setTableTilt, dynamics/sensors.hpp): a 0 -> 30 -> 0 deg move
// against the trapezoid and the table's closed-form response, the 60 deg limit, a stuck switch,
// both switches at once; and the table's angle as the runtime reads it for the gravity
// compensation (thesis 5.46).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "../firmware/tilt_drive/sim/sim_table.hpp"
#include "../firmware/tilt_drive/tilt_core.hpp"
#include "cablekit/control/force_control.hpp"
#include "cablekit/device/runtime.hpp"
#include "cablekit/model/load.hpp"
#include "runtime_rig.hpp"

namespace {

using namespace tilt;

/// The firmware on the simulated table, and Sophia-3's simulated device whose potentiometer
/// reads the table: two firmware cycles (2 kHz) per control period (1 ms).
struct TiltRig {
  cablekit::RobotModel model = cablekit::loadRobot("sophia3");
  cablekit::SensorOptions sensors;  ///< the potentiometer's model
  std::unique_ptr<cablekit::SimulatedBackend> device;
  TiltCore core;
  SimTiltHardware hw;
  cablekit::SensorReadings r;
  std::vector<std::uint16_t> ctrl_a;  ///< CTRL_A at every firmware cycle
  long cycles = 0;

  TiltRig() {
    const cablekit::RuntimeOptions o = cablekit::runtimeDefaults(model);
    const cablekit::SimulatedBackendOptions d = cablekit::simulatedDeviceOptions(model, o);
    sensors = d.sensors;
    const cablekit::Pose x = model.home();
    device = std::make_unique<cablekit::SimulatedBackend>(model, d, x,
                                                          cablekit::test::restTensions(model, x));
    // Powered up with the selector released (a held one would move nothing): the drive's
    // first cycle, before the tests' periods.
    runTiltCycle(core, hw);
    read();
  }
  void read() {
    device->setTableTilt(hw.table.angle());
    device->read(r);
  }
  /// One control period.
  void period() {
    for (int i = 0; i < 2; ++i, ++cycles) {
      hw.cycle(core);
      ctrl_a.push_back(hw.a);
    }
    read();
  }
  double potentiometer() const { return r.table_tilt; }
  /// One code of the potentiometer (rad).
  double step() const {
    return sensors.potentiometer_full_scale / static_cast<double>(1L << sensors.potentiometer_bits);
  }
  /// Mean of n potentiometer readings (its noise averaged), the table at rest.
  double meanPotentiometer(int n) {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      read();
      s += r.table_tilt;
    }
    return s / n;
  }
  /// Periods until the drive is in stand-by, at most `limit`.
  void untilStandBy(int limit) {
    for (int k = 0; k < limit && !(core.state() == kStandBy && hw.table.speed() == 0); ++k)
      period();
  }
};

/// The table's travel after the selector is released at full duty (angle q): the linear
/// response of the motor's first-order lag to the 1 s ramp down, until the speed is zero,
/// K ((1 - c + tau)^2 / 2 - tau^2) with K = w_0 / (1 + beta), c = G cos q / T_s,
/// tau = J / (T_s / w_0 + b), beta = b w_0 / T_s.
double stopTravel(const TableParams& p, double q) {
  const double beta = p.viscous * p.no_load_speed / p.stall_torque;
  const double k = p.no_load_speed / (1 + beta);
  const double c = p.gravity_torque * std::cos(q) / p.stall_torque;
  const double tau = p.inertia / (p.stall_torque / p.no_load_speed + p.viscous);
  return k * ((1 - c + tau) * (1 - c + tau) / 2 - tau * tau);
}

TEST(TiltTable, MoveTo30DegAndBackFollowsTheTrapezoid) {
  TiltRig rig;
  const TableParams& p = rig.hw.table.params();
  ASSERT_TRUE(rig.hw.table.limitLow());
  // Up until the potentiometer is the stop travel short of 30 deg.
  const double target = 30 * kDeg, travel = stopTravel(p, 31.5 * kDeg);
  rig.hw.up = true;
  while (rig.potentiometer() < target - travel && rig.cycles < 2 * 20000) rig.period();
  const double released_at = rig.hw.table.angle();
  // The duty's ramp: one count a cycle, full duty (2000) after 1 s, exactly.
  const int full = rig.core.config().duty_full;
  const int per_second = 1000000 / rig.core.config().tick_us;
  ASSERT_GT(static_cast<int>(rig.ctrl_a.size()), per_second);
  for (int k = 1; k <= per_second; ++k) {
    ASSERT_EQ(rig.ctrl_a[k - 1] * per_second, k * full) << "cycle " << k;
  }
  // At full duty, the speed of the motor's line against gravity: w_0 (1 - c) / (1 + beta).
  const double beta = p.viscous * p.no_load_speed / p.stall_torque;
  const double c = p.gravity_torque * std::cos(released_at) / p.stall_torque;
  EXPECT_NEAR(rig.hw.table.speed(), p.no_load_speed * (1 - c) / (1 + beta), 0.05 * kDeg);
  rig.hw.up = false;
  const long released = rig.cycles;
  rig.untilStandBy(5000);
  // The ramp down, one count a cycle.
  for (int k = 1; k <= per_second; ++k) {
    ASSERT_EQ(rig.ctrl_a[released + k - 1] * per_second, (per_second - k) * full) << k;
  }
  const double reached = rig.hw.table.angle();
  EXPECT_NEAR(reached - released_at, stopTravel(p, 0.5 * (reached + released_at)), 0.05 * kDeg);
  EXPECT_NEAR(reached, target, 0.3 * kDeg);
  // The potentiometer's reading: the true angle within its noise and a code.
  EXPECT_NEAR(rig.meanPotentiometer(200), reached, rig.step());
  // Down until the 0 deg switch stops the table.
  rig.hw.down = true;
  for (int k = 0; k < 20000 && !rig.hw.table.limitLow(); ++k) rig.period();
  rig.period();  // the drive reads the switch at its next cycle
  EXPECT_EQ(rig.core.state(), kStandBy);
  rig.untilStandBy(1000);
  EXPECT_EQ(rig.hw.a + rig.hw.b, 0);
  EXPECT_LE(rig.hw.table.angle(), 0.0);
  EXPECT_GE(rig.hw.table.angle(), p.stop_low);
  EXPECT_NEAR(rig.meanPotentiometer(200), rig.hw.table.angle(), rig.step());
  EXPECT_EQ(rig.core.fault(), kFaultNone);
}

TEST(TiltTable, StopsAtThe60DegLimitAndLeavesItDownwards) {
  TiltRig rig;
  const TableParams& p = rig.hw.table.params();
  rig.hw.up = true;
  for (int k = 0; k < 15000 && !rig.hw.table.limitHigh(); ++k) rig.period();
  ASSERT_TRUE(rig.hw.table.limitHigh());
  const double v = rig.hw.table.speed();
  rig.period();                           // the drive reads the switch at its next cycle
  EXPECT_EQ(rig.core.state(), kStandBy);  // zeroed at the dead point, not ramped
  EXPECT_EQ(rig.hw.a, 0);
  for (int k = 0; k < 3000; ++k) rig.period();  // up still held: ignored
  EXPECT_EQ(rig.core.duty(), 0);
  // The coast after the duty's step to zero is shorter than the speed times the motor's lag.
  const double tau = p.inertia / (p.stall_torque / p.no_load_speed + p.viscous);
  EXPECT_GE(rig.hw.table.angle(), p.limit_high);
  EXPECT_LE(rig.hw.table.angle(), p.limit_high + v * (tau + 1e-3));  // + the cycle before it
  EXPECT_NEAR(rig.meanPotentiometer(200), rig.hw.table.angle(), rig.step());
  // Down: the switch releases within the check's 2 s, no emergency.
  rig.hw.up = false;
  rig.hw.down = true;
  for (int k = 0; k < 3000; ++k) rig.period();
  EXPECT_FALSE(rig.hw.table.limitHigh());
  EXPECT_EQ(rig.core.state(), kDownConstant);
  EXPECT_LT(rig.hw.table.angle(), p.limit_high - p.hysteresis);
}

TEST(TiltTable, StuckLimitSwitchIsAnEmergencyAfterTheReleaseTime) {
  TiltRig rig;
  rig.hw.table.stickLow(true);
  rig.hw.up = true;
  const long release = rig.core.config().release_ticks;
  long emergency_at = -1;
  for (int k = 0; k < 3000 && emergency_at < 0; ++k) {
    rig.period();
    if (rig.core.state() == kEmergency) emergency_at = rig.cycles;
  }
  // Driven away from the first cycle on: emergency at the cycle after the release time, so
  // within the control period that holds it.
  ASSERT_GT(emergency_at, 0);
  EXPECT_GE(emergency_at, release + 1);
  EXPECT_LE(emergency_at, release + 2);
  EXPECT_EQ(rig.core.fault(), kFaultLimitStuck);
  EXPECT_EQ(rig.hw.a + rig.hw.b, 0);
  // The table had left the switch's zone: the switch, not the table, is stuck.
  EXPECT_GT(rig.potentiometer(), rig.hw.table.params().hysteresis);
  const double at = rig.hw.table.angle();
  for (int k = 0; k < 2000; ++k) rig.period();
  EXPECT_NEAR(rig.hw.table.angle(), at, 1 * kDeg);  // coasts to a stop, then self-locked
  EXPECT_EQ(rig.core.state(), kEmergency);
}

TEST(TiltTable, BothLimitSwitchesAtOnceIsAnEmergency) {
  TiltRig rig;
  rig.hw.up = true;
  for (int k = 0; k < 3000; ++k) rig.period();  // moving up at 30 % of the way
  ASSERT_EQ(rig.core.state(), kUpConstant);
  rig.hw.table.stickLow(true);  // a cut wire of a normally-closed switch reads pressed
  rig.hw.table.stickHigh(true);
  rig.period();
  EXPECT_EQ(rig.core.state(), kEmergency);
  EXPECT_EQ(rig.core.fault(), kFaultBothLimits);
  EXPECT_EQ(rig.hw.a + rig.hw.b, 0);
  rig.hw.table.stickLow(false);  // the switches mended: still emergency until the reset
  rig.hw.table.stickHigh(false);
  for (int k = 0; k < 100; ++k) rig.period();
  EXPECT_EQ(rig.core.state(), kEmergency);
  rig.core.boot(defaultTiltConfig());  // the reset switch, up still held: no motion
  rig.period();
  EXPECT_EQ(rig.core.state(), kStandBy);
  rig.hw.up = false;  // released once, then up again
  rig.period();
  rig.hw.up = true;
  rig.period();
  EXPECT_EQ(rig.core.state(), kUpIncreasing);
}

TEST(TiltRuntime, PotentiometerFollowsTheMovingTableAndItsCompensationIsMgSinTilt) {
  // The potentiometer's angle follows the table the firmware moves (the plant's own gravity keeps
  // the robot file's tilt: no runtime runs here), and the gravity
  // compensation of that angle is the weight's component along the tilted plane (5.46):
  // m g sin(tilt) for Sophia-3's point mass.
  TiltRig rig;
  const double m = rig.model.platform().mass, g = 9.81;
  const double step = rig.step(), noise = rig.sensors.potentiometer_noise;
  rig.hw.up = true;
  double worst = 0;
  int samples = 0;
  for (int k = 0; k < 6000; ++k) {
    rig.period();
    const double q = rig.hw.table.angle();
    worst = std::max(worst, std::abs(rig.potentiometer() - q));
    cablekit::Wrench w;
    cablekit::gravityCompensation(rig.model, rig.model.home(), rig.potentiometer(), w);
    ASSERT_NEAR(w.norm(), m * g * std::abs(std::sin(rig.potentiometer())), 1e-9);
    ++samples;
  }
  EXPECT_GT(rig.hw.table.angle(), 20 * kDeg);
  EXPECT_LT(worst, step / 2 + 5 * noise);  // the code's half step and five sigmas of noise
  EXPECT_EQ(samples, 6000);
}

}  // namespace
