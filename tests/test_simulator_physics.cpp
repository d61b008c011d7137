// Simulator extensions checked against closed forms: a point mass between two and four spring
// cables oscillates at sqrt(k_eff / m); the H-bridge DC gear-motor reaches the DC motor's no-load
// speed, stall torque and armature current rise; the brake holds below and slips above its
// holding torque; the hand's spring-damper settles where the spring balance says, its push gives
// the pulse's impulse and its hold stops the platform where it was.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/dynamics/hand.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

/// A planar point mass m at the origin held by spring cables from eyelets at (-a, 0), (a, 0)
/// (two cables) or (+-a, +-a) (four); springs of stiffness k, free length 0, no gravity.
RobotModel springRobot(int cables, double a, double k, double m, double gear = 1.0,
                       double inertia = 1e-4) {
  RobotSpec s;
  s.name = cables == 2 ? "springs2" : "springs4";
  s.motion = MotionPattern::PlanarPoint;
  s.platform.mass = m;
  s.home = Pose::Zero(2);
  s.workspace_min = Pose::Constant(2, -a / 2);
  s.workspace_max = Pose::Constant(2, a / 2);
  std::vector<Vec3> exits;
  if (cables == 2)
    exits = {Vec3(-a, 0, 0), Vec3(a, 0, 0)};
  else
    exits = {Vec3(-a, -a, 0), Vec3(a, -a, 0), Vec3(a, a, 0), Vec3(-a, a, 0)};
  for (size_t i = 0; i < exits.size(); ++i) {
    Cable c;
    c.name = "c";  // c1, c2, ... (appended: GCC 12 warns falsely on "c" + std::string)
    c.name.push_back(static_cast<char>('1' + i));
    c.exit.point = exits[i];
    c.f_max = 1e4;
    c.spring = SeriesSpring{k, 0.0};
    c.winch = Winch{0.01, gear, 0, inertia};
    s.cables.push_back(c);
  }
  return RobotModel(s);
}

/// The robot with every motor's brake holding tau_b (N m at the motor).
RobotModel withBrakeTorque(const RobotModel& r, double tau_b) {
  RobotSpec s = r.spec();
  for (Cable& c : s.cables) c.winch.brake_torque = tau_b;
  return RobotModel(s);
}

/// Period of x(t) from its upward zero crossings (linear interpolation), averaged over all.
double periodFromZeroCrossings(const std::vector<double>& t, const std::vector<double>& x) {
  std::vector<double> up;
  for (size_t j = 1; j < x.size(); ++j)
    if (x[j - 1] < 0 && x[j] >= 0)
      up.push_back(t[j - 1] + (t[j] - t[j - 1]) * -x[j - 1] / (x[j] - x[j - 1]));
  if (up.size() < 2) return std::nan("");
  return (up.back() - up.front()) / static_cast<double>(up.size() - 1);
}

DriveCommand allBraked(int n) {
  DriveCommand c;
  c.value.setZero(n);
  for (int i = 0; i < n; ++i) c.brake.set(static_cast<size_t>(i));
  return c;
}

}  // namespace

TEST(SimulatorPhysics, PointMassBetweenSpringsOscillatesAtTheAnalyticFrequency) {
  // Motors braked, so every cable is a fixed linear spring. Two collinear springs: the force is
  // exactly -2 k x while both are taut, omega^2 = 2 k / m. Four springs at the corners of a square
  // with pretension f and length l: omega_x^2 = (2 k + 2 f / l) / m to first order (each cable
  // adds k u u^T + f / l (I - u u^T), u_x^2 = 1/2), the geometric term included.
  const double k = 2000, m = 0.5, a = 0.3, f = 30.0;
  struct Case {
    int cables;
    double omega;
  };
  const double l4 = a * std::sqrt(2.0);
  for (const Case& cs :
       {Case{2, std::sqrt(2 * k / m)}, Case{4, std::sqrt((2 * k + 2 * f / l4) / m)}}) {
    SCOPED_TRACE(cs.cables);
    const RobotModel r = springRobot(cs.cables, a, k, m);
    Simulator sim(r);
    sim.reset(r.home(), CableVector::Constant(cs.cables, f));
    SimulatorState s = sim.state();
    s.pose[0] = 1e-4;
    sim.setState(s);
    const DriveCommand brakes = allBraked(cs.cables);
    std::vector<double> t, x;
    const CableVector q0 = sim.state().motor_angle;
    for (int j = 0; j < 20000; ++j) {
      ASSERT_EQ(sim.step(brakes, Wrench::Zero(2)), SimulatorStatus::Ok);
      t.push_back(sim.state().time), x.push_back(sim.state().pose[0]);
      ASSERT_TRUE((sim.outputs().tension.array() > 0).all());
    }
    EXPECT_EQ((sim.state().motor_angle - q0).norm(), 0.0);  // brakes held every motor
    const double T = periodFromZeroCrossings(t, x), T_exact = 2 * std::numbers::pi / cs.omega;
    EXPECT_NEAR(T / T_exact, 1.0, 1e-5) << T << " vs " << T_exact;
    // The geometric stiffness matters: without it the four-spring period is off by far more.
    if (cs.cables == 4) {
      EXPECT_GT(std::abs(T / (2 * std::numbers::pi / std::sqrt(2 * k / m)) - 1), 1e-3);
    }
  }
}

TEST(SimulatorPhysics, DcMotorReachesNoLoadSpeedOfTheClosedForm) {
  // A slack cable (the motor pays out), drum viscous friction b: in steady state
  // eta G k_t i = b theta' (drum), i = (v - k_e w) / R with w the winding speed at the motor, so
  // w = v eta k_t G^2 / (eta k_t k_e G^2 + b R) and i = b w / (eta k_t G^2). With and without L.
  const double G = 150;
  for (const double L : {0.0, 1e-3}) {
    SCOPED_TRACE(L);
    const RobotModel r = springRobot(2, 0.3, 1000, 1.0, G, 1e-3);
    SimulatorOptions o;
    o.viscous_friction = 0.05;
    o.dc_motor.inductance = L;
    o.dc_motor.gear_efficiency = 0.7;
    o.dc_motor.bridge_drop = 1.5;
    Simulator sim(r, o);
    const DcMotor& dc = o.dc_motor;
    DriveCommand c;
    c.mode = DriveMode::Voltage;
    c.value = CableVector::Constant(2, -0.6);  // negative duty pays out: the cables go slack
    for (int j = 0; j < 2000; ++j) ASSERT_EQ(sim.step(c, Wrench::Zero(2)), SimulatorStatus::Ok);
    ASSERT_EQ(sim.outputs().tension.norm(), 0.0);
    const double v = -0.6 * (dc.supply_voltage - dc.bridge_drop);
    const double eta = dc.gear_efficiency, kt = dc.torque_constant, ke = dc.back_emf_constant;
    const double w =
        v * eta * kt * G * G / (eta * kt * ke * G * G + o.viscous_friction * dc.resistance);
    // winding speed w = -q'
    EXPECT_NEAR(-sim.state().motor_speed[0] / w, 1.0, 1e-9);
    EXPECT_NEAR(sim.state().motor_current[0], o.viscous_friction * w / (eta * kt * G * G), 1e-9);
    EXPECT_NEAR(sim.outputs().armature_voltage[0], v, 1e-12);
  }
}

TEST(SimulatorPhysics, DcMotorStallTorqueHoldsTheClosedFormTension) {
  // Motor 1 driven at duty d, motor 2 braked: the platform moves until the cable of motor 1 is
  // still, where the drum torque balances r f = eta G k_t v / R (stall) and i = v / R. (G = 30:
  // the back-EMF damping G^2 eta k_t k_e / R against the cables' stiffness sets a creep time of
  // 0.15 s; at 150 it would be 4 s.)
  const double G = 30, d = 0.2;
  const RobotModel r = springRobot(2, 0.3, 5000, 1.0, G, 1e-3);
  SimulatorOptions o;
  o.cable_damping_time = 5e-3;
  o.dc_motor.gear_efficiency = 0.7;
  o.dc_motor.bridge_drop = 2.0;
  o.dc_motor.inductance = 1e-3;
  Simulator sim(r, o);
  sim.reset(r.home(), CableVector::Constant(2, 5.0));
  DriveCommand c;
  c.mode = DriveMode::Voltage;
  c.value = CableVector::Zero(2);
  c.value[0] = d;
  c.brake.set(1);
  for (int j = 0; j < 30000; ++j) ASSERT_EQ(sim.step(c, Wrench::Zero(2)), SimulatorStatus::Ok);
  const DcMotor& dc = o.dc_motor;
  const double v = d * (dc.supply_voltage - dc.bridge_drop);
  const double f_stall = dc.gear_efficiency * G * dc.torque_constant * v / (dc.resistance * 0.01);
  EXPECT_NEAR(sim.outputs().tension[0] / f_stall, 1.0, 1e-6) << sim.outputs().tension.transpose();
  EXPECT_NEAR(sim.outputs().tension[1] / f_stall, 1.0, 1e-6);  // platform in equilibrium
  EXPECT_NEAR(sim.state().motor_current[0], v / dc.resistance, 1e-6);
  EXPECT_NEAR(sim.outputs().motor_torque[0], dc.torque_constant * v / dc.resistance, 1e-8);
  EXPECT_LT(std::abs(sim.state().motor_speed[0]), 1e-6);
  // It got there by winding in: the platform moved toward eyelet 1.
  EXPECT_LT(sim.state().pose[0], -1e-3);
}

TEST(SimulatorPhysics, ArmatureCurrentRisesWithTheElectricalTimeConstant) {
  // Braked motor, step of voltage: L i' = v - R i with q' = 0, so i = v / R (1 - exp(-t R / L)).
  const RobotModel r = springRobot(2, 0.3, 1000, 1.0, 150, 1e-3);
  SimulatorOptions o;
  o.dc_motor.inductance = 2e-3;
  Simulator sim(r, o);
  DriveCommand c = allBraked(2);
  c.mode = DriveMode::Voltage;
  c.value = CableVector::Constant(2, 0.5);
  const double v = 0.5 * o.dc_motor.supply_voltage, R = o.dc_motor.resistance, L = 2e-3;
  for (int j = 1; j <= 30; ++j) {
    ASSERT_EQ(sim.step(c, Wrench::Zero(2)), SimulatorStatus::Ok);
    const double t = sim.state().time;
    EXPECT_NEAR(sim.state().motor_current[0], v / R * (1 - std::exp(-t * R / L)), 1e-12) << j;
  }
  EXPECT_EQ(sim.state().motor_speed.norm(), 0.0);
}

TEST(SimulatorPhysics, BrakeHoldsBelowItsTorqueAndSlipsAbove) {
  // Pretension f on both cables, direct drive (G = 1): the load on each motor is r f = 0.2 N m.
  const double f = 20.0;
  for (const double tau_b : {0.3, 0.1}) {
    SCOPED_TRACE(tau_b);
    const RobotModel r = withBrakeTorque(springRobot(2, 0.3, 2000, 1.0), tau_b);
    Simulator sim(r);
    sim.reset(r.home(), CableVector::Constant(2, f));
    const CableVector q0 = sim.state().motor_angle;
    const DriveCommand brakes = allBraked(2);
    for (int j = 0; j < 1000; ++j)
      ASSERT_EQ(sim.step(brakes, Wrench::Zero(2)), SimulatorStatus::Ok);
    if (tau_b > 0.01 * f) {
      EXPECT_EQ((sim.state().motor_angle - q0).norm(), 0.0);
      EXPECT_NEAR(sim.outputs().tension[0], f, 1e-12);
    } else {
      // Slipping: the cables pay out until the tension falls to tau_b / r.
      EXPECT_GT(sim.state().motor_angle[0] - q0[0], 1e-3);
      EXPECT_LT(sim.outputs().tension[0], f);
    }
  }
  // A free drum spinning at q0' decelerates at G^2 tau_b / I and stays stopped.
  const double G = 5, I = 1e-3, tau_b = 0.02, w0 = 10;
  const RobotModel r = withBrakeTorque(springRobot(2, 0.3, 2000, 1.0, G, I), tau_b);
  const SimulatorOptions o;
  Simulator sim(r, o);
  SimulatorState s = sim.state();
  s.motor_angle = CableVector::Constant(2, 1.0);  // paid out: slack
  s.motor_speed = CableVector::Constant(2, w0);
  sim.setState(s);
  const double t_stop = w0 * I / (G * G * tau_b);  // 0.02 s
  const DriveCommand brakes = allBraked(2);
  const int half = static_cast<int>(std::lround(0.5 * t_stop / o.time_step));
  for (int j = 0; j < half; ++j) ASSERT_EQ(sim.step(brakes, Wrench::Zero(2)), SimulatorStatus::Ok);
  EXPECT_NEAR(sim.state().motor_speed[0], w0 / 2, 1e-9);
  for (int j = 0; j < 3 * half; ++j)
    ASSERT_EQ(sim.step(brakes, Wrench::Zero(2)), SimulatorStatus::Ok);
  EXPECT_EQ(sim.state().motor_speed[0], 0.0);
  EXPECT_NEAR(sim.state().motor_angle[0], 1.0 + 0.5 * w0 * t_stop, 1e-2 * w0 * t_stop);
}

TEST(SimulatorPhysics, HandSpringDamperSettlesAtTheSpringBalance) {
  // Two collinear cable springs (2 k along x, motors braked) against the hand's spring K toward
  // x_t: x = K x_t / (K + 2 k); along y the cables' geometric stiffness 2 f / a against K.
  const double k = 1000, K = 300, a = 0.3, f = 20;
  const RobotModel r = springRobot(2, a, k, 1.0);
  Simulator sim(r);
  sim.reset(r.home(), CableVector::Constant(2, f));
  HandOptions ho;
  ho.type = HandOptions::Type::SpringDamper;
  ho.target = Pose(2);
  ho.target << 0.05, 0.0;
  ho.stiffness = Pose::Constant(2, K);
  ho.damping = Pose::Constant(2, 20.0);
  Hand hand(r, ho);
  const DriveCommand brakes = allBraked(2);
  Wrench w;
  for (int j = 0; j < 40000; ++j) {
    hand.wrench(sim.state().time, sim.state().pose, sim.state().twist, w);
    ASSERT_EQ(sim.step(brakes, w), SimulatorStatus::Ok);
  }
  EXPECT_NEAR(sim.state().pose[0], K * 0.05 / (K + 2 * k), 1e-9);
  EXPECT_NEAR(sim.state().pose[1], 0.0, 1e-12);
  EXPECT_LT(sim.state().twist.norm(), 1e-8);
  // The hand's wrench at rest is the spring's K (x_t - x), balanced by the cables.
  EXPECT_NEAR(w[0], K * (0.05 - sim.state().pose[0]), 1e-6);
  EXPECT_NEAR((sim.outputs().cable_wrench + w).norm(), 0.0, 1e-6);
}

TEST(SimulatorPhysics, HandPushGivesTheImpulseOfItsPulseAndHoldStops) {
  // Slack cables, no gravity: a half-sine push of peak F over T gives momentum 2 F T / pi.
  const double m = 0.8, F = 10, T = 0.1;
  const RobotModel r = springRobot(2, 0.3, 1000, m);
  Simulator sim(r);
  SimulatorState s = sim.state();
  s.motor_angle = CableVector::Constant(2, 50.0);  // 0.5 m paid out
  sim.setState(s);
  HandOptions ho;
  ho.type = HandOptions::Type::Push;
  ho.start_time = 0.02, ho.end_time = 0.02 + T;
  ho.push = Wrench(2);
  ho.push << F, -0.5 * F;
  Hand push(r, ho);
  Wrench w;
  const CableVector zero = CableVector::Zero(2);
  while (sim.state().time < 0.15) {
    push.wrench(sim.state().time, sim.state().pose, sim.state().twist, w);
    ASSERT_EQ(sim.step(zero, w), SimulatorStatus::Ok);
  }
  EXPECT_NEAR(sim.state().twist[0] * m / (2 * F * T / std::numbers::pi), 1.0, 1e-5);
  EXPECT_NEAR(sim.state().twist[1] * m / (-F * T / std::numbers::pi), 1.0, 1e-5);
  EXPECT_EQ(w.norm(), 0.0);  // the pulse is over

  // Hold from t = 0.2 s: the platform, still coasting, is stopped where it was at 0.2 s.
  HandOptions hold;
  hold.type = HandOptions::Type::Hold;
  hold.start_time = 0.2;
  hold.damping = Pose::Constant(2, 60.0);  // near critical for 2000 N/m on 0.8 kg
  Hand hand(r, hold);
  Pose at_start;
  while (sim.state().time < 1.2) {
    if (at_start.size() == 0 && sim.state().time >= 0.2) at_start = sim.state().pose;
    hand.wrench(sim.state().time, sim.state().pose, sim.state().twist, w);
    ASSERT_EQ(sim.step(zero, w), SimulatorStatus::Ok);
  }
  ASSERT_EQ(sim.outputs().tension.norm(), 0.0);
  EXPECT_LT((sim.state().pose - at_start).norm(), 1e-6);
  EXPECT_LT(sim.state().twist.norm(), 1e-5);
}

TEST(SimulatorPhysics, OptionsOfMotorsBrakesAndHandAreValidated) {
  SimulatorOptions o;
  o.dc_motor.resistance = 0;
  o.dc_motor.gear_efficiency = 1.5;
  const std::string e = o.validate();
  EXPECT_NE(e.find("dc_motor: resistance"), std::string::npos) << e;
  EXPECT_NE(e.find("gear_efficiency"), std::string::npos) << e;
  const RobotModel r = springRobot(2, 0.3, 1000, 1.0);
  // The brake's holding torque is the robot's winch data, checked with the model.
  try {
    (void)withBrakeTorque(r, 0.0);
    ADD_FAILURE() << "a brake torque of 0 was accepted";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("brake_torque must be > 0"), std::string::npos)
        << err.what();
  }
  HandOptions h;
  h.type = HandOptions::Type::Push;
  h.push = Wrench::Zero(3);
  const std::string he = h.validate(r);
  EXPECT_NE(he.find("finite end_time"), std::string::npos) << he;
  EXPECT_NE(he.find("push needs 2"), std::string::npos) << he;
  EXPECT_THROW(Hand(r, h), Error);
  // Old states without currents are accepted; wrong-size currents are not.
  Simulator sim(r);
  SimulatorState s = sim.state();
  s.motor_current.resize(0);
  EXPECT_NO_THROW(sim.setState(s));
  EXPECT_EQ(sim.state().motor_current.size(), 2);
  s.motor_current.setZero(3);
  EXPECT_THROW(sim.setState(s), Error);
}

TEST(SimulatorPhysics, PoseErrorIsTheRotationVector) {
  // 3R3T: target = R_z(0.3) R, the error is 0.3 about z whatever R; 1R2T wraps at pi.
  Pose x(6), t(6);
  x << 0.1, 0.2, 0.3, 0.2, -0.1, 0.4;
  const Mat3 Rt = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix() *
                  rotationMatrix(MotionPattern::SpatialRigid, x);
  const Vec3 ypr = Rt.eulerAngles(2, 1, 0);
  t << 0.0, 0.0, 0.0, ypr[2], ypr[1], ypr[0];
  Twist e;
  poseError(MotionPattern::SpatialRigid, t, x, e);
  ASSERT_EQ(e.size(), 6);
  EXPECT_NEAR((e.tail(3) - Vec3(0, 0, 0.3)).norm(), 0.0, 1e-12) << e.transpose();
  EXPECT_NEAR((e.head(3) + x.head(3)).norm(), 0.0, 1e-15);
  Pose a(3), b(3);
  a << 0, 0, std::numbers::pi - 0.1;
  b << 0, 0, -std::numbers::pi + 0.1;
  poseError(MotionPattern::PlanarRigid, a, b, e);
  EXPECT_NEAR(e[2], -0.2, 1e-12);
}

TEST(SimulatorPhysics, FailedStepLeavesStateAndOutputsUnchanged) {
  // CUBE^2 at pitch pi/2: the pose-rate map is singular, detected after the step has computed the
  // new velocities; state and outputs must be those before the step, and a good step afterwards
  // must work from them.
  const RobotModel r = loadRobot("cube2");
  Simulator sim(r);
  sim.reset(r.home(), CableVector::Constant(6, 3.0));
  SimulatorState s = sim.state();
  s.pose[4] = std::numbers::pi / 2;
  s.twist[3] = 0.1;
  sim.setState(s);
  const SimulatorState before = sim.state();
  const CableVector f_before = sim.outputs().tension;
  DriveCommand c;
  c.mode = DriveMode::Voltage;
  c.value = CableVector::Constant(6, 0.5);
  ASSERT_EQ(sim.step(c, Wrench::Zero(6)), SimulatorStatus::Singular);
  EXPECT_EQ(sim.state().time, before.time);
  EXPECT_EQ(sim.state().pose, before.pose);
  EXPECT_EQ(sim.state().twist, before.twist);
  EXPECT_EQ(sim.state().motor_speed, before.motor_speed);
  EXPECT_EQ(sim.state().motor_current, before.motor_current);
  EXPECT_EQ(sim.outputs().tension, f_before);
  sim.setState(sim.state());  // still usable
  SimulatorState ok = sim.state();
  ok.pose[4] = 0.0;
  sim.setState(ok);
  EXPECT_EQ(sim.step(c, Wrench::Zero(6)), SimulatorStatus::Ok);
  EXPECT_GT(sim.state().motor_current.norm(), 0.0);
}
