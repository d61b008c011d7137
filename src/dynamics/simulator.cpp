// Fixed-step simulation of platform, cables and winches (docs/dynamics.md, "Simulator").
#include "cablekit/dynamics/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cablekit/error.hpp"
#include "cablekit/indices/indices.hpp"
#include "cablekit/kinematics/elongation.hpp"

namespace cablekit {

namespace {

bool positiveFinite(double v) {
  return std::isfinite(v) && v > 0;
}

/// The options, checked first (throws cablekit::Error naming the robot).
const SimulatorOptions& checked(const SimulatorOptions& o, const RobotModel& model) {
  if (const std::string err = o.validate(); !err.empty())
    throw Error("Simulator options for robot '" + model.name() + "': " + err);
  return o;
}

}  // namespace

std::string SimulatorOptions::validate() const {
  std::ostringstream e;
  if (!positiveFinite(time_step)) e << "time_step must be finite and > 0 (s); ";
  if (!positiveFinite(rigid_cable_ea)) e << "rigid_cable_ea must be finite and > 0 (N); ";
  if (!(std::isfinite(cable_damping_time) && cable_damping_time >= 0))
    e << "cable_damping_time must be finite and >= 0 (s); ";
  if (!(std::isfinite(viscous_friction) && viscous_friction >= 0))
    e << "viscous_friction must be finite and >= 0 (N m s/rad); ";
  if (!(std::isfinite(coulomb_friction) && coulomb_friction >= 0))
    e << "coulomb_friction must be finite and >= 0 (N m); ";
  if (!positiveFinite(coulomb_smoothing_speed))
    e << "coulomb_smoothing_speed must be finite and > 0 (rad/s); ";
  if (!positiveFinite(drum_radius_if_unknown)) e << "drum_radius_if_unknown must be > 0 (m); ";
  if (!positiveFinite(winch_inertia_if_unknown))
    e << "winch_inertia_if_unknown must be > 0 (kg m^2); ";
  if (const std::string m = dc_motor.validate(); !m.empty()) e << "dc_motor: " << m << "; ";
  if (const std::string m = block_servo.validate(); !m.empty()) e << "block_servo: " << m << "; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

std::string BlockServo::validate() const {
  if (!(std::isfinite(time_constant) && time_constant >= 0))
    return "time_constant must be finite and >= 0 (s)";
  return {};
}

std::string DcMotor::validate() const {
  std::ostringstream e;
  if (!positiveFinite(supply_voltage)) e << "supply_voltage must be finite and > 0 (V); ";
  if (!(std::isfinite(bridge_drop) && bridge_drop >= 0 && bridge_drop < supply_voltage))
    e << "bridge_drop must be finite, >= 0 and below supply_voltage (V); ";
  if (!positiveFinite(resistance)) e << "resistance must be finite and > 0 (ohm); ";
  if (!(std::isfinite(inductance) && inductance >= 0))
    e << "inductance must be finite and >= 0 (H); ";
  if (!positiveFinite(torque_constant)) e << "torque_constant must be finite and > 0 (N m/A); ";
  if (!positiveFinite(back_emf_constant))
    e << "back_emf_constant must be finite and > 0 (V s/rad); ";
  if (!(gear_efficiency > 0 && gear_efficiency <= 1)) e << "gear_efficiency must be in (0, 1]; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

double dutyForTorque(const DcMotor& m, double tau, double q_dot) noexcept {
  const double v =
      m.resistance * tau / (m.gear_efficiency * m.torque_constant) - m.back_emf_constant * q_dot;
  const double d = v / (m.supply_voltage - m.bridge_drop);
  return std::isfinite(d) ? std::clamp(d, -1.0, 1.0) : 0.0;
}

double torqueForDuty(const DcMotor& m, double d, double q_dot) noexcept {
  return m.gear_efficiency * m.torque_constant *
         (d * (m.supply_voltage - m.bridge_drop) + m.back_emf_constant * q_dot) / m.resistance;
}

const char* toString(SimulatorStatus s) {
  switch (s) {
    case SimulatorStatus::Ok:
      return "ok";
    case SimulatorStatus::WrongSize:
      return "wrong size";
    case SimulatorStatus::NonFinite:
      return "non-finite input or state";
    case SimulatorStatus::KinematicsFailed:
      return "inverse kinematics failed";
    case SimulatorStatus::Singular:
      return "singular";
  }
  return "unknown";
}

Simulator::Simulator(const RobotModel& model, SimulatorOptions options)
    : model_(model),
      opt_(checked(options, model)),
      kin_(model),
      winches_(model,
               WinchDefaults{opt_.drum_radius_if_unknown, opt_.winch_inertia_if_unknown, 0}) {
  const int n = model.numCables();
  spring_l0_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Cable& c = model.cable(i);
    const Winch& w = winches_.winch(i);
    if (!positiveFinite(w.drum_radius) || !positiveFinite(w.gear_ratio) ||
        !positiveFinite(w.inertia))
      throw Error("Simulator: cable '" + c.name + "' of robot '" + model.name() +
                  "' needs a drum radius, gear ratio and inertia > 0");
    spring_l0_[i] = c.spring ? c.spring->free_length : 0.0;
  }
  gravity_ = model.effectiveGravity();
  // L_fit = h R / (exp(h R / L) - 1): implicit Euler with it decays the current by exactly
  // exp(-h R / L) per step; 0 for L = 0 (and where exp overflows).
  const DcMotor& dc = opt_.dc_motor;
  if (dc.inductance > 0) {
    const double x = opt_.time_step * dc.resistance / dc.inductance;
    inductance_fit_ = x < 700 ? opt_.time_step * dc.resistance / std::expm1(x) : 0.0;
  }
  block_rates_ = model.numBlocks() > 0 && opt_.cable_damping_time > 0;
  reset(model.home(), CableVector::Zero(n));
}

double Simulator::effectiveEa(int i) const noexcept {
  const Cable& c = model_.cable(i);
  if (c.ea > 0) return c.ea;
  return c.spring ? std::numeric_limits<double>::infinity() : opt_.rigid_cable_ea;
}

double Simulator::cableStiffness(int i, double l0) const noexcept {
  const Cable& c = model_.cable(i);
  double compliance = std::max(l0, 0.0) / effectiveEa(i);
  if (c.spring && c.spring->stiffness > 0) compliance += 1.0 / c.spring->stiffness;
  return compliance > 0 ? 1.0 / compliance : opt_.rigid_cable_ea / 1e-3;
}

namespace {

/// ln(1 + x) for x >= 0: for the strains of cables (x <= 0.1) by 2 atanh(z), z = x / (2 + x)
/// <= 0.048, to z^11 (the first term left out is below 1e-17 of the sum), else std::log1p.
inline double log1pSmall(double x) noexcept {
  if (!(x <= 0.1)) return std::log1p(x);
  const double z = x / (2.0 + x), z2 = z * z;
  return 2.0 * z *
         (1.0 + z2 * (1.0 / 3 + z2 * (1.0 / 5 + z2 * (1.0 / 7 + z2 * (1.0 / 9 + z2 / 11)))));
}

}  // namespace

double Simulator::elasticTension(int i, double l, double l0, double& k) const noexcept {
  const Cable& c = model_.cable(i);
  const double e = l - l0 - spring_l0_[i];
  k = 0.0;
  if (!(e > 0)) return 0.0;
  const double ea = effectiveEa(i);
  const double ks = c.spring && c.spring->stiffness > 0 ? c.spring->stiffness : 0.0;
  const double soft = ks > 0 ? 1.0 / ks : 0.0;  // spring compliance
  if (!(l0 > 0)) {
    k = cableStiffness(i, l0);
    return k * e;  // degenerate rest length: the linear law
  }
  if (!std::isfinite(ea)) {  // a rigid cable in series with a spring
    k = ks > 0 ? ks : cableStiffness(i, l0);
    return ks * e;
  }
  const double target = l - spring_l0_[i];
  if (ks == 0) {
    // (5.20): f = EA ln(l/l0); dl/df = l0 exp(f/EA) / EA = l / EA, so k = EA / l (no exp).
    k = ea / target;
    return ea * log1pSmall(e / l0);
  }
  // g(f) = l0 exp(f/EA) + f/k_s - (l - L0) is increasing and convex, and g >= 0 at the
  // small-strain root e / (l0/EA + 1/k_s): Newton from there falls monotonically onto the root.
  // The compliance dl/df = l0 exp(f/EA) / EA + 1/k_s is taken at the last iterate (its error is
  // below the convergence tolerance).
  double f = e / (l0 / ea + soft), stretched = l0;
  for (int it = 0; it < 20; ++it) {
    stretched = l0 * std::exp(f / ea);
    const double g = stretched + f * soft - target;
    const double df = g / (stretched / ea + soft);
    f -= df;
    // Quadratic convergence from a start within the strain squared: 2-3 iterations; a relative
    // 1e-15 may never be met at round-off, 1e-13 N per N is far below any tension resolution.
    if (std::abs(df) <= 1e-13 * (std::abs(f) + 1.0)) break;
  }
  f = std::max(f, 0.0);
  k = 1.0 / (stretched / ea + soft);
  return f;
}

void Simulator::reset(const Pose& pose, const CableVector& f) {
  reset(pose, f, model_.homeBlocks());
}

void Simulator::reset(const Pose& pose, const CableVector& f, const BlockVector& blocks) {
  const int n = model_.numCables(), d = model_.dof(), nb = model_.numBlocks();
  if (pose.size() != d || f.size() != n || blocks.size() != nb)
    throw Error("Simulator::reset: pose needs " + std::to_string(d) + ", tensions " +
                std::to_string(n) + " and blocks " + std::to_string(nb) + " entries");
  if (!pose.allFinite() || !f.allFinite() || (f.array() < 0).any() || !blocks.allFinite())
    throw Error("Simulator::reset: pose, tensions and blocks must be finite, tensions >= 0");
  BlockVector s = blocks;
  for (int k = 0; k < nb; ++k) {
    const Guide& g = model_.blocks()[static_cast<size_t>(k)].guide;
    s[k] = std::clamp(s[k], g.min, g.max);
  }
  KinematicsData kin(model_);
  if (inverseKinematics(model_, pose, s, kin, kLengthsOnly) != KinematicsStatus::Ok)
    throw Error("Simulator::reset: inverse kinematics fails at the given pose");
  states_[cur_].time = 0;
  states_[cur_].pose = pose;
  states_[cur_].twist.setZero(d);
  states_[cur_].motor_angle.resize(n);
  states_[cur_].motor_speed.setZero(n);
  states_[cur_].motor_current.setZero(n);
  states_[cur_].block = s;
  states_[cur_].block_speed.setZero(nb);
  states_[cur_].block_setpoint = s;
  for (int i = 0; i < n; ++i) {
    // Inverse of the tension law l = l0 exp(f/EA) + L0 + f/k_spring (thesis 5.28).
    const Cable& c = model_.cable(i);
    const double ks = c.spring && c.spring->stiffness > 0 ? c.spring->stiffness : 0.0;
    const double l0 = (kin.length[i] - spring_l0_[i] - (ks > 0 ? f[i] / ks : 0.0)) *
                      std::exp(-f[i] / effectiveEa(i));
    states_[cur_].motor_angle[i] = winches_.motorAngle(i, l0);
  }
  if (!evaluate(states_[cur_], kin_, outs_[cur_]))
    throw Error("Simulator::reset: inverse kinematics fails at the given pose");
  outs_[cur_].motor_torque.setZero(n);
  outs_[cur_].armature_voltage.setZero(n);
  outs_[cur_].acceleration.setZero(d);
}

void Simulator::setState(const SimulatorState& state) {
  const int n = model_.numCables(), d = model_.dof(), nb = model_.numBlocks();
  auto sized = [](const BlockVector& v, int m) { return v.size() == 0 || v.size() == m; };
  if (state.pose.size() != d || state.twist.size() != d || state.motor_angle.size() != n ||
      state.motor_speed.size() != n || !sized(state.motor_current, n) || !sized(state.block, nb) ||
      !sized(state.block_speed, nb) || !sized(state.block_setpoint, nb))
    throw Error("Simulator::setState: pose and twist need " + std::to_string(d) +
                " entries, motor angles and speeds " + std::to_string(n) +
                ", motor currents none or " + std::to_string(n) +
                ", block coordinates, speeds and set-points none or " + std::to_string(nb));
  if (!std::isfinite(state.time) || !state.pose.allFinite() || !state.twist.allFinite() ||
      !state.motor_angle.allFinite() || !state.motor_speed.allFinite() ||
      !state.motor_current.allFinite() || !state.block.allFinite() ||
      !state.block_speed.allFinite() || !state.block_setpoint.allFinite())
    throw Error("Simulator::setState: the state must be finite");
  SimulatorState s = state;
  if (s.motor_current.size() == 0) s.motor_current.setZero(n);
  if (s.block.size() == 0) s.block = model_.homeBlocks();
  if (s.block_speed.size() == 0) s.block_speed.setZero(nb);
  if (s.block_setpoint.size() == 0) s.block_setpoint = s.block;
  SimulatorOutputs out = outs_[cur_];
  if (!evaluate(s, kin_, out))
    throw Error("Simulator::setState: inverse kinematics fails at the given pose");
  states_[cur_] = s;
  outs_[cur_] = out;
}

bool Simulator::evaluate(const SimulatorState& s, KinematicsData& kin,
                         SimulatorOutputs& out) const noexcept {
  const int n = model_.numCables();
  out.tension.setZero(n), out.stretch.setZero(n), out.length.setZero(n), out.stiffness.setZero(n);
  out.cable_wrench.setZero(model_.dof());
  // The block Jacobian only for moving blocks (the damping's block term below).
  const bool moving = block_rates_ && s.block_speed.size() > 0 && !s.block_speed.isZero(0.0);
  if (inverseKinematics(model_, s.pose, s.block, kin, moving ? kAll : kStructure) !=
      KinematicsStatus::Ok)
    return false;
  // Cable length rates l' = -A^T xi + (dl/ds) s' (u points from the platform to the frame); only
  // the damping uses them.
  CableVector ldot(n);
  ldot.noalias() = -(kin.A.transpose() * s.twist);
  if (moving) ldot.noalias() += kin.Jb * s.block_speed;
  for (int i = 0; i < n; ++i) {
    const double l0 = restLength(i, s.motor_angle[i]);
    const double e = kin.length[i] - l0 - spring_l0_[i];
    out.length[i] = kin.length[i];
    out.stretch[i] = e;
    if (e > 0 && !broken_[static_cast<size_t>(i)]) {
      double k = 0.0;
      const double f = elasticTension(i, kin.length[i], l0, k);
      const double edot = ldot[i] - winches_.restLengthRate(i, s.motor_speed[i]);
      out.stiffness[i] = k;
      out.tension[i] = std::max(0.0, f + opt_.cable_damping_time * k * edot);
    }
  }
  out.cable_wrench.noalias() = kin.A * out.tension;  // F = A f (thesis 2.1)
  return true;
}

void Simulator::cableTensions(CableVector& f) const {
  KinematicsData kin(model_);
  SimulatorOutputs o;
  evaluate(states_[cur_], kin, o);
  f = o.tension;
}

double Simulator::energy() const {
  KinematicsData kin(model_);
  SimulatorOutputs o;
  evaluate(states_[cur_], kin, o);
  kin.rotation = rotationMatrix(model_.motion(), states_[cur_].pose);
  double E = kineticEnergy(model_, kin, states_[cur_].twist) +
             gravityPotential(model_, states_[cur_].pose, gravity_);
  for (int i = 0; i < model_.numCables(); ++i) {
    const Winch& w = winches_.winch(i);
    const double drum_speed = states_[cur_].motor_speed[i] / w.gear_ratio;
    E += 0.5 * w.inertia * drum_speed * drum_speed;
    if (o.stretch[i] > 0) {
      // Strain energy of the law l = l0 exp(f/EA) + L0 + f/k_s: the integral of f dl, i.e.
      // EA (l_c ln(l_c/l0) - l_c + l0) for the cable part l_c = l0 exp(f/EA), f^2/(2 k_s) for the
      // spring.
      const Cable& c = model_.cable(i);
      const double l0 = restLength(i, states_[cur_].motor_angle[i]);
      double k = 0.0;
      const double f = elasticTension(i, o.length[i], l0, k);
      const double ea = effectiveEa(i);
      if (std::isfinite(ea)) {
        const double x = f / ea;  // ln(l_c/l0); l_c (x - 1) + l0 = l0 (e^x (x - 1) + 1)
        E += ea * l0 * (std::expm1(x) * (x - 1) + x);
      }
      if (c.spring && c.spring->stiffness > 0) E += 0.5 * f * f / c.spring->stiffness;
    }
  }
  return E;
}

double Simulator::stiffestModeTimesStep() const {
  // Coordinates z = (twist displacement, drum surface displacements s_i = r_i theta_i); stretch
  // e = -A^T dx - s, so K = B^T diag(k) B with B = [-A^T, -I] and mass blockdiag(M, I_i / r_i^2).
  const int n = model_.numCables(), d = model_.dof();
  KinematicsData kin(model_);
  if (inverseKinematics(model_, states_[cur_].pose, states_[cur_].block, kin, kStructure) !=
      KinematicsStatus::Ok)
    throw Error("Simulator::stiffestModeTimesStep: inverse kinematics fails at the pose");
  DofMatrix M;
  platformMassMatrix(model_, kin, M);
  Eigen::MatrixXd mass = Eigen::MatrixXd::Zero(d + n, d + n), B(n, d + n);
  mass.topLeftCorner(d, d) = M;
  B.leftCols(d) = -kin.A.transpose();
  B.rightCols(n) = -Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd k(n);
  for (int i = 0; i < n; ++i) {
    const Winch& w = winches_.winch(i);
    mass(d + i, d + i) = w.inertia / (w.drum_radius * w.drum_radius);
    k[i] = cableStiffness(i, restLength(i, states_[cur_].motor_angle[i]));
  }
  const Eigen::MatrixXd K = B.transpose() * k.asDiagonal() * B;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, mass,
                                                                     Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success)
    throw Error("Simulator::stiffestModeTimesStep: singular mass matrix");
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff())) * opt_.time_step;
}

SimulatorStatus Simulator::step(const CableVector& tau, const Wrench& w_external) noexcept {
  return advance(DriveMode::Torque, tau, std::bitset<kMaxCables>{}, no_blocks_, w_external);
}

SimulatorStatus Simulator::step(const DriveCommand& command, const Wrench& w_external) noexcept {
  return advance(command.mode, command.value, command.brake, command.block, w_external);
}

void Simulator::advanceBlocks(const SimulatorState& s0, SimulatorState& next) const noexcept {
  // Position loop: a rate-limited first order (BlockServo), then s += h v (semi-implicit, like the
  // platform); the guide's ends stop the block.
  const double h = opt_.time_step, T = std::max(opt_.block_servo.time_constant, h);
  for (int k = 0; k < model_.numBlocks(); ++k) {
    const Block& b = model_.blocks()[static_cast<size_t>(k)];
    const Guide& g = b.guide;
    const double v0 = s0.block_speed[k];
    // Wanted speed for the error e: the first-order |e|/T while that decelerates by at most a_max
    // (|e| <= a_max T^2), else the constant-deceleration curve sqrt(2 a_max |e| - a_max^2 T^2)
    // that joins it there; within the speed limit.
    const double e = next.block_setpoint[k] - s0.block[k], a = b.max_acceleration;
    const double ae = std::abs(e);
    const double curve = ae <= a * T * T ? ae / T : std::sqrt(2.0 * a * ae - a * a * T * T);
    const double wanted = std::copysign(std::min(curve, b.max_speed), e);
    const double dv = a * h;
    double v1 = std::clamp(wanted, v0 - dv, v0 + dv);
    double s1 = s0.block[k] + h * v1;
    if (s1 <= g.min || s1 >= g.max) s1 = std::clamp(s1, g.min, g.max), v1 = 0.0;
    next.block[k] = s1;
    next.block_speed[k] = v1;
  }
}

SimulatorStatus Simulator::advance(DriveMode mode, const CableVector& value,
                                   const std::bitset<kMaxCables>& brake, const BlockVector& block,
                                   const Wrench& w_external) noexcept {
  const int n = model_.numCables(), d = model_.dof(), nb = model_.numBlocks();
  if (value.size() != n || w_external.size() != d || (block.size() != 0 && block.size() != nb))
    return SimulatorStatus::WrongSize;
  if (!value.allFinite() || !w_external.allFinite() || !block.allFinite())
    return SimulatorStatus::NonFinite;
  const SimulatorState& s0 = states_[cur_];
  SimulatorState& next = states_[1 - cur_];
  next.block_setpoint = s0.block_setpoint;
  for (int k = 0; k < block.size(); ++k) {
    const Guide& g = model_.blocks()[static_cast<size_t>(k)].guide;
    next.block_setpoint[k] = std::clamp(block[k], g.min, g.max);
  }
  SimulatorOutputs& out = outs_[1 - cur_];
  if (!evaluate(s0, kin_, out)) return SimulatorStatus::KinematicsFailed;
  out.motor_torque.resize(n), out.armature_voltage.resize(n);
  next.motor_speed.resize(n), next.motor_current.resize(n);
  const double h = opt_.time_step;

  // Platform: M a + c = A f + w_gravity + w_external (platform.hpp).
  const DynamicsStatus ds = forwardDynamics(model_, kin_, s0.twist, out.cable_wrench, gravity_,
                                            w_external, out.acceleration);
  if (ds == DynamicsStatus::Singular) return SimulatorStatus::Singular;
  if (ds != DynamicsStatus::Ok) return SimulatorStatus::NonFinite;

  // Winches, drum side (theta = q / G, positive pays out): thesis (2.18) with friction,
  // I theta'' = r f - G tau - b theta' - tau_c tanh(theta' / w_s) - brake.
  const DcMotor& dc = opt_.dc_motor;
  for (int i = 0; i < n; ++i) {
    const Winch& w = winches_.winch(i);
    const double G = w.gear_ratio, I = w.inertia, q0 = s0.motor_speed[i];
    const double drum_speed = q0 / G;
    double passive = w.drum_radius * out.tension[i] - opt_.viscous_friction * drum_speed;
    if (opt_.coulomb_friction > 0)
      passive -= opt_.coulomb_friction * std::tanh(drum_speed / opt_.coulomb_smoothing_speed);
    const double a0 = G * passive / I;  // motor acceleration from everything but motor and brake
    double q1 = 0.0, current = 0.0, v = 0.0;
    if (mode == DriveMode::Torque) {
      const double t = std::clamp(value[i], -w.max_torque, w.max_torque);
      out.motor_torque[i] = t;
      q1 = q0 + h * (a0 - G * G * t / I);
    } else {
      // Averaged H-bridge: v = d (V_s - drop). Armature L i' = v - R i + k_e q' (q' < 0 winds in)
      // and q'' = a0 - beta i with beta = eta G^2 k_t / I, both implicit in (i, q'); L replaced by
      // its exponentially fitted value so that the current is exact when q' is constant.
      v = std::clamp(value[i], -1.0, 1.0) * (dc.supply_voltage - dc.bridge_drop);
      const double beta = dc.gear_efficiency * G * G * dc.torque_constant / I;
      const double i0 = s0.motor_current[i];
      current = (inductance_fit_ * i0 + h * (v + dc.back_emf_constant * (q0 + h * a0))) /
                (inductance_fit_ + h * dc.resistance + h * h * dc.back_emf_constant * beta);
      q1 = q0 + h * (a0 - beta * current);
    }
    if (brake[static_cast<size_t>(i)]) {
      // Stick-slip brake: it stops the motor when its holding torque can within the step, else it
      // slips and takes G^2 tau_b h / I of motor speed.
      const double dq = h * G * G * w.brake_torque / I;
      if (std::abs(q1) <= dq) {
        q1 = 0.0;
        if (mode == DriveMode::Voltage) {
          const double i0 = s0.motor_current[i];
          current = (inductance_fit_ * i0 + h * v) / (inductance_fit_ + h * dc.resistance);
        }
      } else {
        q1 -= std::copysign(dq, q1);
      }
    }
    if (mode == DriveMode::Voltage) out.motor_torque[i] = dc.torque_constant * current;
    out.armature_voltage[i] = v;
    next.motor_current[i] = current;
    next.motor_speed[i] = std::clamp(q1, -w.max_speed, w.max_speed);
  }

  // Semi-implicit Euler: velocities first, then positions with the new velocities.
  next.twist = s0.twist + h * out.acceleration;
  Pose xdot;
  const DynamicsStatus ps = poseRateFromTwist(model_.motion(), s0.pose, next.twist, xdot);
  if (ps == DynamicsStatus::Singular) return SimulatorStatus::Singular;
  if (ps != DynamicsStatus::Ok) return SimulatorStatus::NonFinite;
  next.pose = s0.pose + h * xdot;
  next.motor_angle = s0.motor_angle + h * next.motor_speed;
  next.block.resize(nb), next.block_speed.resize(nb);
  advanceBlocks(s0, next);
  next.time = s0.time + h;
  if (!next.pose.allFinite() || !next.twist.allFinite() || !next.motor_angle.allFinite() ||
      !next.motor_speed.allFinite() || !next.motor_current.allFinite() || !next.block.allFinite())
    return SimulatorStatus::NonFinite;
  cur_ = 1 - cur_;
  return SimulatorStatus::Ok;
}

}  // namespace cablekit
