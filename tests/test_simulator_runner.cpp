// Sensors and the multi-rate runner: encoder quantisation within half a count, the table
// potentiometer's quantisation and seeded noise on Sophia-3's tilted table, the control rate and
// zero-order hold of commands (with and without a one-period delay), and a joint-space PD on
// CUBE^2's voltage-driven gear-motors holding the platform at home.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/dynamics/run.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

/// Sophia-3 with its table tilted (rad), gravity along -z.
RobotModel tiltedSophia(double tilt) {
  RobotSpec s = loadRobot("sophia3").spec();
  s.plane_tilt = tilt;
  if (s.gravity.isZero()) s.gravity = Vec3(0, 0, -9.81);
  return RobotModel(s);
}

}  // namespace

TEST(SimulatorRunner, EncoderQuantisationErrorIsAtMostHalfACount) {
  // Motors under a PD on the encoder readings following references that sweep 0.5 rad; every
  // sample's angle is within pi / counts of the true angle, and the error does come close to half
  // a count (rounding, not truncation).
  const RobotModel r = loadRobot("sophia3");  // 10000 and 8192 counts per turn
  Simulator sim(r);
  sim.reset(r.home(), CableVector::Constant(3, 10.0));
  const CableVector q0 = sim.state().motor_angle;
  Runner run(sim);
  std::vector<double> worst(3, 0.0);
  int k = 0;
  const RunResult res = run.run(0.5, [&](const SensorReadings& in, DriveCommand& out) {
    for (int i = 0; i < 3; ++i) {
      const double counts = run.sensors().countsPerTurn(i);
      const double err = std::abs(in.motor_angle[i] - sim.state().motor_angle[i]);
      worst[static_cast<size_t>(i)] =
          std::max(worst[static_cast<size_t>(i)], err * counts / (2 * std::numbers::pi));
      // Counts are the rounded angle.
      EXPECT_EQ(in.encoder_counts[i],
                std::llround(sim.state().motor_angle[i] * counts / (2 * std::numbers::pi)));
      const double G = r.cable(i).winch.gear_ratio, I = sim.drumInertia(i), wc = 100;
      const double q_ref = q0[i] + 0.5 * std::sin(2e-3 * k + i);
      out.value[i] = 10.0 * sim.drumRadius(i) / G +
                     I * wc * wc / (G * G) * (in.motor_angle[i] - q_ref) +
                     2 * I * wc / (G * G) * in.motor_speed[i];
    }
    ++k;
  });
  ASSERT_TRUE(res.ok()) << toString(res.status);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(worst[static_cast<size_t>(i)], 0.5 + 1e-9);
    EXPECT_GT(worst[static_cast<size_t>(i)], 0.4);
  }
  EXPECT_EQ(run.sensors().countsPerTurn(0), 10000);
  EXPECT_EQ(run.sensors().countsPerTurn(2), 8192);
}

TEST(SimulatorRunner, PotentiometerReadsTheTableTilt) {
  // Without noise: the nearest 12-bit code of the tilt over 340 deg. With noise: mean and
  // standard deviation of the readings match the tilt and sqrt(sigma^2 + step^2 / 12); the same
  // seed repeats the sequence, another seed does not.
  const double tilt = 0.5236;
  const RobotModel r = tiltedSophia(tilt);
  Simulator sim(r);
  SensorOptions quiet;
  quiet.potentiometer_noise = 0;
  Sensors exact(r, quiet);
  SensorReadings in;
  exact.sample(sim, in);
  const double step = 340.0 * std::numbers::pi / 180.0 / 4096;
  EXPECT_NEAR(exact.potentiometerStep(), step, 1e-15);
  EXPECT_EQ(in.potentiometer_code, std::lround(tilt / step));
  EXPECT_LE(std::abs(in.table_tilt - tilt), step / 2);

  SensorOptions noisy;
  noisy.potentiometer_noise = 3 * step;
  Sensors a(r, noisy), b(r, noisy);
  noisy.seed = 2;
  Sensors c(r, noisy);
  const int n = 20000;
  double sum = 0, sum2 = 0;
  int same_b = 0, same_c = 0;
  SensorReadings ra, rb, rc;
  for (int j = 0; j < n; ++j) {
    a.sample(sim, ra), b.sample(sim, rb), c.sample(sim, rc);
    sum += ra.table_tilt, sum2 += ra.table_tilt * ra.table_tilt;
    same_b += ra.table_tilt == rb.table_tilt;
    same_c += ra.table_tilt == rc.table_tilt;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  const double sd_expected = std::sqrt(9 * step * step + step * step / 12);
  EXPECT_NEAR(mean, tilt, 4 * sd_expected / std::sqrt(n));
  EXPECT_NEAR(sd / sd_expected, 1.0, 0.03);
  EXPECT_EQ(same_b, n);
  EXPECT_LT(same_c, n / 2);
  // reset() restarts the sequence.
  a.reset();
  b.reset();
  a.sample(sim, ra), b.sample(sim, rb);
  EXPECT_EQ(ra.table_tilt, rb.table_tilt);
}

TEST(SimulatorRunner, CommandsAreHeldForOneControlPeriod) {
  // A free drum (slack cable, no friction) integrates the torque exactly: after a staircase of
  // torques tau_k held for T each, q' = -sum tau_k T G^2 / I. With the one-period delay the first
  // period applies zero and the last command is never applied. Samples come at k T.
  const RobotModel r = loadRobot("sophia3");
  for (const bool delay : {false, true}) {
    SCOPED_TRACE(delay);
    Simulator sim(r);
    SimulatorState s = sim.state();
    s.motor_angle = CableVector::Constant(3, 30.0);  // every cable slack
    sim.setState(s);
    RunOptions ro;
    ro.delay_one_period = delay;
    Runner run(sim, ro);
    EXPECT_EQ(run.stepsPerCycle(), 10);
    std::vector<double> tau, sample_times;
    const RunResult res = run.run(0.05, [&](const SensorReadings& in, DriveCommand& out) {
      sample_times.push_back(in.time);
      const double t = 1e-3 * (1 + static_cast<double>(tau.size() % 7));
      tau.push_back(t);
      out.value.setConstant(t);
    });
    ASSERT_TRUE(res.ok());
    EXPECT_EQ(res.control_cycles, 50);
    EXPECT_EQ(res.physics_steps, 500);
    EXPECT_NEAR(sim.state().time, 0.05, 1e-12);
    ASSERT_EQ(sample_times.size(), 50u);
    for (size_t k = 0; k < sample_times.size(); ++k) EXPECT_NEAR(sample_times[k], 1e-3 * k, 1e-12);
    double applied = 0;
    for (size_t k = 0; k + (delay ? 1 : 0) < tau.size(); ++k) applied += tau[k];
    for (int i = 0; i < 3; ++i) {
      const double G = r.cable(i).winch.gear_ratio, I = sim.drumInertia(i);
      EXPECT_NEAR(sim.state().motor_speed[i], -applied * 1e-3 * G * G / I,
                  1e-9 * applied * G * G / I)
          << i;
    }
    EXPECT_EQ(run.appliedCommand().value[0], tau.back());
  }
}

TEST(SimulatorRunner, ControlPeriodMustBeAWholeNumberOfSteps) {
  const RobotModel r = loadRobot("ennaiem");
  Simulator sim(r);
  RunOptions ro;
  ro.control_period = 1.55e-4;
  EXPECT_NE(ro.validate(1e-4), "");
  EXPECT_THROW(Runner(sim, ro), Error);
  ro.control_period = 5e-4;
  EXPECT_EQ(ro.validate(1e-4), "");
  EXPECT_EQ(Runner(sim, ro).stepsPerCycle(), 5);
}

TEST(SimulatorRunner, VoltageDrivenCube2HoldsHomeUnderAnArmLoad) {
  // CUBE^2's six 12 V gear-motors (1:150) behind H-bridges, a joint-space PD on the encoder
  // readings at 1 kHz writing PWM duties, and the patient's hand pulling toward a point 2 cm
  // below home with 300 N/m: the platform stays within 1 mm of home, every cable taut, and the
  // cables balance weight and hand.
  const RobotModel r = loadRobot("cube2");
  const int n = r.numCables();
  SimulatorOptions so;
  so.winch_inertia_if_unknown = 5e-3;  // rotor 2.2e-7 kg m^2 reflected through 150^2, plus drum
  so.cable_damping_time = 1e-3;
  Simulator sim(r, so);
  KinematicsData kin(r);
  ASSERT_EQ(inverseKinematics(r, r.home(), kin), KinematicsStatus::Ok);
  sim.reset(r.home(), CableVector::Constant(n, 4.0));
  const CableVector q_ref = sim.state().motor_angle;
  SensorOptions sen;
  sen.counts_per_turn_if_unknown = 64;  // a 16-line quadrature encoder on the motor shaft
  HandOptions hand;
  hand.type = HandOptions::Type::SpringDamper;
  hand.target = r.home();
  hand.target[2] -= 0.02;
  Runner run(sim, RunOptions{}, sen, hand);
  double worst = 0;
  const RunResult res = run.run(
      1.0,
      [&](const SensorReadings& in, DriveCommand& out) {
        // Duty: the one that holds 4 N at stall, f r R / (G k_t V_s), plus 0.002 per rad of error
        // (the back-EMF damps the motors).
        out.mode = DriveMode::Voltage;
        const DcMotor& dc = so.dc_motor;
        for (int i = 0; i < n; ++i)
          out.value[i] = 4.0 * sim.drumRadius(i) * dc.resistance /
                             (150 * dc.torque_constant * dc.supply_voltage) +
                         0.002 * (in.motor_angle[i] - q_ref[i]);
      },
      [&](const Runner& rr) {
        worst = std::max(worst, (rr.simulator().state().pose.head(3) - r.home().head(3)).norm());
      });
  ASSERT_TRUE(res.ok()) << toString(res.status);
  EXPECT_LT(worst, 1e-3);  // 0.26 mm measured
  EXPECT_TRUE((sim.outputs().tension.array() > 0).all()) << sim.outputs().tension.transpose();
  // At rest the cables carry the weight and the hand's pull: (A f)_z + w_hand,z = m g.
  EXPECT_NEAR(sim.outputs().cable_wrench[2] + run.handWrench()[2], 0.2 * 9.81, 1e-3);
  EXPECT_LT(run.handWrench()[2], -5.0);
  EXPECT_LT(run.handWrench().head(3).norm(), 300 * 0.02 + 1e-9);
}
