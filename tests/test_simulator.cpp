// Simulator checked against physics: static equilibrium under gravity reproduces the tension
// distribution of the statics layer, slack cables carry no force (free fall), energy is conserved
// without dissipation and only decreases with it, motor limits hold.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/kinematics/elongation.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

/// A built-in robot or test fixture with the table tilted (planar) and gravity along -z if none.
RobotModel tilted(const std::string& robot, double tilt) {
  RobotSpec s = loadRobot(robot).spec();
  s.plane_tilt = tilt;
  if (s.gravity.isZero()) s.gravity = Vec3(0, 0, -9.81);
  return RobotModel(s);
}

const std::string kSpatial8 = std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/spatial8.yaml";

/// Motor PD about q_ref with feed-forward torques: each drum behaves as a stiff, damped position
/// servo (bandwidth wc, critically damped), as a joint-space controller would make it.
void holdMotors(const Simulator& sim, const CableVector& q_ref, const CableVector& tau_ff,
                double wc, CableVector& tau) {
  const RobotModel& r = sim.model();
  tau.resize(r.numCables());
  for (int i = 0; i < r.numCables(); ++i) {
    const double G = r.cable(i).winch.gear_ratio, I = sim.drumInertia(i);
    const double kp = I * wc * wc / (G * G), kd = 2 * I * wc / (G * G);
    tau[i] =
        tau_ff[i] + kp * (sim.state().motor_angle[i] - q_ref[i]) + kd * sim.state().motor_speed[i];
  }
}

}  // namespace

TEST(Simulator, OptionsAreValidated) {
  EXPECT_EQ(SimulatorOptions{}.validate(), "");
  SimulatorOptions o;
  o.time_step = 0;
  o.coulomb_friction = -1;
  const std::string e = o.validate();
  EXPECT_NE(e.find("time_step"), std::string::npos);
  EXPECT_NE(e.find("coulomb_friction"), std::string::npos);
  const RobotModel r = loadRobot("sophia3");
  EXPECT_THROW(Simulator(r, o), Error);
  Simulator sim(r);
  EXPECT_EQ(sim.step(CableVector::Zero(2), Wrench::Zero(2)), SimulatorStatus::WrongSize);
  CableVector nan = CableVector::Zero(3);
  nan[1] = std::nan("");
  EXPECT_EQ(sim.step(nan, Wrench::Zero(2)), SimulatorStatus::NonFinite);
  EXPECT_EQ(sim.state().time, 0.0);
  EXPECT_THROW(sim.reset(r.home(), CableVector::Constant(3, -1.0)), Error);
}

TEST(Simulator, ResetGivesTheRequestedTensions) {
  for (const std::string robot : {"sophia3", "ennaiem", "cube2", "cddr"}) {
    SCOPED_TRACE(robot);
    const RobotModel r = loadRobot(robot);
    Simulator sim(r);
    CableVector f(r.numCables());
    for (int i = 0; i < r.numCables(); ++i) f[i] = 3.0 + i;
    sim.reset(r.home(), f);
    CableVector got;
    sim.cableTensions(got);
    EXPECT_LT((got - f).norm(), 1e-9);
    EXPECT_LT((sim.outputs().tension - f).norm(), 1e-9);
    // The lengths follow the tension law l = l0 exp(f/EA) + L0 + f/k_spring (thesis 5.21, 5.27).
    for (int i = 0; i < r.numCables(); ++i) {
      const double l0 = sim.restLength(i, sim.state().motor_angle[i]);
      double k = 0;
      EXPECT_NEAR(sim.elasticTension(i, sim.outputs().length[i], l0, k), f[i], 1e-9);
      if (r.cable(i).ea > 0) {
        EXPECT_NEAR(totalLength(r.cable(i), l0, f[i]), sim.outputs().length[i], 1e-12);
      }
    }
  }
}

TEST(Simulator, StaticEquilibriumUnderGravityMatchesTensionDistribution) {
  // Rest lengths set for the minimum-norm tensions that hold the weight at home (statics layer),
  // motors held by stiff servos: started 2 mm away, the platform must settle at home with those
  // tensions. Sophia-3 on a 30 degree table (thesis 5.46) and a fully constrained 8-cable spatial
  // robot (CUBE^2 is not used: as an IRPM it keeps an undamped pendulum mode).
  struct Case {
    std::string robot;
    double tilt;
  };
  for (const Case& cs : {Case{"sophia3", 0.5236}, Case{kSpatial8, 0.0}}) {
    SCOPED_TRACE(cs.robot);
    const RobotModel r = tilted(cs.robot, cs.tilt);
    const int n = r.numCables(), d = r.dof();
    SimulatorOptions opt;
    opt.cable_damping_time = 2e-3;
    Simulator sim(r, opt);
    KinematicsData kin(r);
    ASSERT_EQ(inverseKinematics(r, r.home(), kin), KinematicsStatus::Ok);
    Wrench g;
    gravityWrench(r, kin.rotation, r.effectiveGravity(), g);
    CableVector lo(n), hi(n);
    for (int i = 0; i < n; ++i) lo[i] = r.cable(i).f_min, hi[i] = r.cable(i).f_max;
    MinimumNormResult td;
    minimumNormTensions(kin.A, -g, lo, hi, TensionOptions{}, td);
    ASSERT_TRUE(td.ok()) << toString(td.status);

    sim.reset(r.home(), td.f);
    const CableVector q_ref = sim.state().motor_angle;
    CableVector tau_ff(n);
    for (int i = 0; i < n; ++i)
      tau_ff[i] = sim.drumRadius(i) * td.f[i] / r.cable(i).winch.gear_ratio;
    SimulatorState s = sim.state();
    for (int k = 0; k < translationDof(r.motion()); ++k) s.pose[k] += (k == 0 ? 2e-3 : -1e-3);
    sim.setState(s);
    EXPECT_GT((sim.outputs().tension - td.f).norm(), 1.0);  // really displaced

    CableVector tau;
    for (int step = 0; step < 20000; ++step) {
      holdMotors(sim, q_ref, tau_ff, 300, tau);
      ASSERT_EQ(sim.step(tau, Wrench::Zero(d)), SimulatorStatus::Ok) << step;
    }
    EXPECT_LT((sim.state().pose - r.home()).norm(), 1e-7) << sim.state().pose.transpose();
    EXPECT_LT(sim.state().twist.norm(), 1e-5);
    EXPECT_LT((sim.outputs().tension - td.f).norm(), 1e-4 * (1 + td.f.norm()))
        << sim.outputs().tension.transpose() << "\n"
        << td.f.transpose();
  }
}

TEST(Simulator, SlackCablesCarryNoForce) {
  // Every cable paid out by 5 mm on a 20 degree table: the platform falls freely down the slope,
  // y = -g sin(delta) t^2 / 2 (to the O(h) error of the integrator), no tension, winches at rest.
  const double delta = 0.349;
  const RobotModel r = tilted("sophia3", delta);
  Simulator sim(r);
  sim.reset(r.home(), CableVector::Zero(3));
  SimulatorState s = sim.state();
  for (int i = 0; i < 3; ++i)
    s.motor_angle[i] += 5e-3 * r.cable(i).winch.gear_ratio / sim.drumRadius(i);
  sim.setState(s);
  const double h = sim.options().time_step, t_end = 0.03, a = 9.81 * std::sin(delta);
  for (int k = 0; k < static_cast<int>(std::lround(t_end / h)); ++k) {
    ASSERT_EQ(sim.step(CableVector::Zero(3), Wrench::Zero(2)), SimulatorStatus::Ok);
    ASSERT_EQ(sim.outputs().tension.norm(), 0.0) << "step " << k;
    ASSERT_TRUE((sim.outputs().stretch.array() < 0).all());
  }
  const double t = sim.state().time;
  EXPECT_NEAR(t, t_end, 1e-12);
  EXPECT_NEAR(sim.state().pose[0], r.home()[0], 1e-15);
  EXPECT_NEAR(sim.state().pose[1] - r.home()[1], -0.5 * a * t * t, a * h * t);
  EXPECT_NEAR(sim.state().twist[1], -a * t, 1e-12);
  EXPECT_EQ(sim.state().motor_speed.norm(), 0.0);

  // One cable slack among taut ones: the wrench is the taut cables' alone.
  sim.reset(r.home(), CableVector::Constant(3, 4.0));
  s = sim.state();
  s.motor_angle[1] += 5e-3 * r.cable(1).winch.gear_ratio / sim.drumRadius(1);
  sim.setState(s);
  ASSERT_EQ(sim.step(CableVector::Zero(3), Wrench::Zero(2)), SimulatorStatus::Ok);
  KinematicsData kin(r);
  ASSERT_EQ(inverseKinematics(r, r.home(), kin), KinematicsStatus::Ok);
  EXPECT_EQ(sim.outputs().tension[1], 0.0);
  const Wrench expected = 4.0 * (kin.A.col(0) + kin.A.col(2));
  EXPECT_LT((sim.outputs().cable_wrench - expected).norm(), 1e-9);
}

TEST(Simulator, EnergyIsConservedWithoutLossesAndDecaysWithThem) {
  // Pretensioned cables released with the motors unpowered: platform, winches and cables exchange
  // energy, cables go slack and taut again. Without losses the total energy stays within the
  // integrator's oscillation, which shrinks with h; with friction and damping it never rises
  // above the start and falls. Each cable is a rigid line in series with a 4 kN/m spring: a
  // stiffness that does not depend on the paid-out length, so 1/2 k e^2 is exactly the potential
  // (with k = EA / l0 the strain energy of cable wound on the drum, O(f / EA), is not counted).
  for (const std::string& robot : {std::string("ennaiem"), kSpatial8}) {
    SCOPED_TRACE(robot);
    RobotSpec spec = tilted(robot, 0.0).spec();
    for (Cable& c : spec.cables) c.ea = 0, c.spring = SeriesSpring{4e3, 0.0};
    const RobotModel r(spec);
    const int n = r.numCables(), d = r.dof();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    CableVector f(n);
    for (int i = 0; i < n; ++i) f[i] = 5 + 10 * u(rng);
    double drift[2] = {0, 0};
    for (int pass = 0; pass < 2; ++pass) {
      SimulatorOptions opt;
      opt.time_step = pass == 0 ? 1e-4 : 5e-5;
      Simulator sim(r, opt);
      sim.reset(r.home(), f);
      const double E0 = sim.energy();
      const int steps = static_cast<int>(std::lround(0.2 / opt.time_step));
      for (int k = 0; k < steps; ++k) {
        ASSERT_EQ(sim.step(CableVector::Zero(n), Wrench::Zero(d)), SimulatorStatus::Ok);
        if (k % 10 == 0) drift[pass] = std::max(drift[pass], std::abs(sim.energy() - E0));
      }
      EXPECT_LT(drift[pass], 0.02 * E0);
      EXPECT_GT((sim.state().pose - r.home()).norm(), 1e-3);  // it moved
    }
    // First order: the energy error halves with h (measured 1.99 and 2.00).
    EXPECT_GT(drift[0] / drift[1], 1.7);
    EXPECT_LT(drift[0] / drift[1], 2.3);

    // Each loss alone: cable damping, viscous and Coulomb winch friction.
    for (int loss = 0; loss < 3; ++loss) {
      SCOPED_TRACE("loss " + std::to_string(loss));
      SimulatorOptions lossy;
      if (loss == 0) lossy.cable_damping_time = 1e-3;
      if (loss == 1) lossy.viscous_friction = 2e-4;
      if (loss == 2) lossy.coulomb_friction = 2e-3;
      Simulator sim(r, lossy);
      sim.reset(r.home(), f);
      const double E0 = sim.energy();
      double E = E0, worst_rise = 0;
      for (int k = 0; k < 5000; ++k) {
        ASSERT_EQ(sim.step(CableVector::Zero(n), Wrench::Zero(d)), SimulatorStatus::Ok);
        if (k % 10 == 0) {
          const double e = sim.energy();
          worst_rise = std::max(worst_rise, e - E0);
          E = e;
        }
      }
      EXPECT_LT(worst_rise, 0.01 * E0);
      EXPECT_LT(E, E0 - 0.2 * std::abs(E0));
    }
  }
}

TEST(Simulator, MotorTorqueAndSpeedLimitsHold) {
  // The limits are the robot's winch data (winch.max_torque, winch.max_speed).
  RobotSpec spec = loadRobot("sophia3").spec();
  for (Cable& c : spec.cables) c.winch.max_torque = 0.05, c.winch.max_speed = 20;
  if (spec.device) spec.device->limits.max_motor_speed = 20;  // not above the motors' own
  const RobotModel r(spec);
  Simulator sim(r);
  sim.reset(r.home(), CableVector::Zero(3));
  SimulatorState s = sim.state();
  for (int i = 0; i < 3; ++i) s.motor_angle[i] += 2.0;  // plenty of slack: free drums
  sim.setState(s);
  const CableVector tau = CableVector::Constant(3, -10.0);  // pays out, beyond the limit
  ASSERT_EQ(sim.step(tau, Wrench::Zero(2)), SimulatorStatus::Ok);
  EXPECT_EQ(sim.outputs().motor_torque, CableVector::Constant(3, -0.05));
  // Free drum under the limited torque: q' = G^2 tau_max h / I after one step.
  for (int i = 0; i < 3; ++i) {
    const double G = r.cable(i).winch.gear_ratio;
    EXPECT_NEAR(sim.state().motor_speed[i], G * G * 0.05 * 1e-4 / sim.drumInertia(i), 1e-12);
  }
  for (int k = 0; k < 2000; ++k) ASSERT_EQ(sim.step(tau, Wrench::Zero(2)), SimulatorStatus::Ok);
  EXPECT_EQ(sim.state().motor_speed, CableVector::Constant(3, 20.0));
}

TEST(Simulator, Sophia3sMotorsStopAtTheirDataSheetTorques) {
  // The file's winch data (thesis Table 4.4): SC05D 6.44 N m on the upper motors, SA01A 0.955 N m
  // on the lower one; a 10 N m command is clamped to them.
  const RobotModel r = loadRobot("sophia3");
  Simulator sim(r);
  sim.reset(r.home(), CableVector::Constant(3, 20.0));
  ASSERT_EQ(sim.step(CableVector::Constant(3, 10.0), Wrench::Zero(2)), SimulatorStatus::Ok);
  EXPECT_EQ(sim.outputs().motor_torque[0], 6.44);
  EXPECT_EQ(sim.outputs().motor_torque[1], 6.44);
  EXPECT_EQ(sim.outputs().motor_torque[2], 0.955);
  ASSERT_EQ(sim.step(CableVector::Constant(3, -0.5), Wrench::Zero(2)), SimulatorStatus::Ok);
  EXPECT_EQ(sim.outputs().motor_torque, CableVector::Constant(3, -0.5));  // within: as commanded
}

TEST(Simulator, StiffestModeEstimate) {
  // A single drum on a fixed platform has omega^2 = k r^2 / I; a stiff robot's value scales with
  // h; the defaults keep the built-in robots well inside the stability limit omega h < 2.
  for (const std::string robot : {"sophia3", "ennaiem", "cube2", "cddr", "cube", "cdhd"}) {
    SCOPED_TRACE(robot);
    const RobotModel r = loadRobot(robot);
    Simulator sim(r);
    const double wh = sim.stiffestModeTimesStep();
    EXPECT_GT(wh, 0.0);
    EXPECT_LT(wh, 0.2);  // measured 0.017 (Sophia-3) to 0.112 (Ennaiem)
    SimulatorOptions o;
    o.time_step = 2e-4;
    EXPECT_NEAR(Simulator(r, o).stiffestModeTimesStep(), 2 * wh, 1e-9 * wh);
  }
  // A point mass much heavier than the drum: the fastest mode is the drum's, sqrt(k r^2 / I).
  RobotSpec s = loadRobot("sophia3").spec();
  s.platform.mass = 1e6;
  const RobotModel heavy(s);
  Simulator sim(heavy);
  double w_drum = 0;
  for (int i = 0; i < 3; ++i) {
    const double k = sim.cableStiffness(i, sim.restLength(i, sim.state().motor_angle[i]));
    w_drum =
        std::max(w_drum, std::sqrt(k * sim.drumRadius(i) * sim.drumRadius(i) / sim.drumInertia(i)));
  }
  EXPECT_NEAR(sim.stiffestModeTimesStep(), w_drum * 1e-4, 1e-4 * w_drum * 1e-4);
}
