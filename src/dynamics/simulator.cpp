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
  if (!(max_motor_torque > 0)) e << "max_motor_torque must be > 0 (N m, may be infinite); ";
  if (!(max_motor_speed > 0)) e << "max_motor_speed must be > 0 (rad/s, may be infinite); ";
  if (!positiveFinite(drum_radius_if_unknown)) e << "drum_radius_if_unknown must be > 0 (m); ";
  if (!positiveFinite(winch_inertia_if_unknown))
    e << "winch_inertia_if_unknown must be > 0 (kg m^2); ";
  if (!(brake_holding_torque > 0))
    e << "brake_holding_torque must be > 0 (N m at the motor, may be infinite); ";
  if (const std::string m = dc_motor.validate(); !m.empty()) e << "dc_motor: " << m << "; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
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
    : model_(model), opt_(options), kin_(model) {
  if (const std::string err = opt_.validate(); !err.empty())
    throw Error("Simulator options for robot '" + model.name() + "': " + err);
  const int n = model.numCables();
  radius_.resize(n), inertia_.resize(n), l0_zero_.resize(n), spring_l0_.resize(n);
  winch_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Cable& c = model.cable(i);
    Winch w = c.winch;
    if (w.drum_radius == 0) w.drum_radius = opt_.drum_radius_if_unknown;
    if (w.inertia == 0) w.inertia = opt_.winch_inertia_if_unknown;
    if (!positiveFinite(w.drum_radius) || !positiveFinite(w.gear_ratio) ||
        !positiveFinite(w.inertia))
      throw Error("Simulator: cable '" + c.name + "' of robot '" + model.name() +
                  "' needs a drum radius, gear ratio and inertia > 0");
    winch_[static_cast<size_t>(i)] = w;
    radius_[i] = w.drum_radius;
    inertia_[i] = w.inertia;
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
  if (inverseKinematics(model, model.home(), kin_, kLengthsOnly) != KinematicsStatus::Ok)
    throw Error("Simulator: inverse kinematics fails at the home pose of '" + model.name() + "'");
  for (int i = 0; i < n; ++i) l0_zero_[i] = kin_.length[i] - spring_l0_[i];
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

double Simulator::restLength(int i, double q) const noexcept {
  return lengthFromMotorAngle(winch_[static_cast<size_t>(i)], q, l0_zero_[i]);
}

void Simulator::reset(const Pose& pose, const CableVector& f) {
  const int n = model_.numCables(), d = model_.dof();
  if (pose.size() != d || f.size() != n)
    throw Error("Simulator::reset: pose needs " + std::to_string(d) + " and tensions " +
                std::to_string(n) + " entries");
  if (!pose.allFinite() || !f.allFinite() || (f.array() < 0).any())
    throw Error("Simulator::reset: pose and tensions must be finite, tensions >= 0");
  KinematicsData kin(model_);
  if (inverseKinematics(model_, pose, kin, kLengthsOnly) != KinematicsStatus::Ok)
    throw Error("Simulator::reset: inverse kinematics fails at the given pose");
  states_[cur_].time = 0;
  states_[cur_].pose = pose;
  states_[cur_].twist.setZero(d);
  states_[cur_].motor_angle.resize(n);
  states_[cur_].motor_speed.setZero(n);
  states_[cur_].motor_current.setZero(n);
  for (int i = 0; i < n; ++i) {
    // Inverse of the linear law l = l0 (1 + f/EA) + L0 + f/k_spring.
    const Cable& c = model_.cable(i);
    const double ks = c.spring && c.spring->stiffness > 0 ? c.spring->stiffness : 0.0;
    const double l0 =
        (kin.length[i] - spring_l0_[i] - (ks > 0 ? f[i] / ks : 0.0)) / (1 + f[i] / effectiveEa(i));
    states_[cur_].motor_angle[i] = motorAngle(winch_[static_cast<size_t>(i)], l0, l0_zero_[i]);
  }
  if (!evaluate(states_[cur_], kin_, outs_[cur_]))
    throw Error("Simulator::reset: inverse kinematics fails at the given pose");
  outs_[cur_].motor_torque.setZero(n);
  outs_[cur_].armature_voltage.setZero(n);
  outs_[cur_].acceleration.setZero(d);
}

void Simulator::setState(const SimulatorState& s) {
  const int n = model_.numCables(), d = model_.dof();
  if (s.pose.size() != d || s.twist.size() != d || s.motor_angle.size() != n ||
      s.motor_speed.size() != n || (s.motor_current.size() != 0 && s.motor_current.size() != n))
    throw Error("Simulator::setState: pose and twist need " + std::to_string(d) +
                " entries, motor angles and speeds " + std::to_string(n) +
                ", motor currents none or " + std::to_string(n));
  if (!std::isfinite(s.time) || !s.pose.allFinite() || !s.twist.allFinite() ||
      !s.motor_angle.allFinite() || !s.motor_speed.allFinite() || !s.motor_current.allFinite())
    throw Error("Simulator::setState: the state must be finite");
  SimulatorOutputs out = outs_[cur_];
  if (!evaluate(s, kin_, out))
    throw Error("Simulator::setState: inverse kinematics fails at the given pose");
  states_[cur_] = s;
  if (states_[cur_].motor_current.size() == 0) states_[cur_].motor_current.setZero(n);
  outs_[cur_] = out;
}

bool Simulator::evaluate(const SimulatorState& s, KinematicsData& kin,
                         SimulatorOutputs& out) const noexcept {
  const int n = model_.numCables();
  out.tension.setZero(n), out.stretch.setZero(n), out.length.setZero(n);
  out.cable_wrench.setZero(model_.dof());
  if (inverseKinematics(model_, s.pose, kin, kStructure) != KinematicsStatus::Ok) return false;
  // Cable length rates l' = -A^T xi (u points from the platform to the frame).
  CableVector ldot(n);
  ldot.noalias() = -(kin.A.transpose() * s.twist);
  for (int i = 0; i < n; ++i) {
    const Winch& w = winch_[static_cast<size_t>(i)];
    const double l0 = restLength(i, s.motor_angle[i]);
    const double e = kin.length[i] - l0 - spring_l0_[i];
    out.length[i] = kin.length[i];
    out.stretch[i] = e;
    if (e > 0) {
      const double k = cableStiffness(i, l0);
      const double edot = ldot[i] - w.drum_radius * s.motor_speed[i] / w.gear_ratio;
      out.tension[i] = std::max(0.0, k * e + opt_.cable_damping_time * k * edot);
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
    const double drum_speed =
        states_[cur_].motor_speed[i] / winch_[static_cast<size_t>(i)].gear_ratio;
    E += 0.5 * inertia_[i] * drum_speed * drum_speed;
    if (o.stretch[i] > 0) {
      const double k = cableStiffness(i, restLength(i, states_[cur_].motor_angle[i]));
      E += 0.5 * k * o.stretch[i] * o.stretch[i];
    }
  }
  return E;
}

double Simulator::stiffestModeTimesStep() const {
  // Coordinates z = (twist displacement, drum surface displacements s_i = r_i theta_i); stretch
  // e = -A^T dx - s, so K = B^T diag(k) B with B = [-A^T, -I] and mass blockdiag(M, I_i / r_i^2).
  const int n = model_.numCables(), d = model_.dof();
  KinematicsData kin(model_);
  if (inverseKinematics(model_, states_[cur_].pose, kin, kStructure) != KinematicsStatus::Ok)
    throw Error("Simulator::stiffestModeTimesStep: inverse kinematics fails at the pose");
  DofMatrix M;
  platformMassMatrix(model_, kin, M);
  Eigen::MatrixXd mass = Eigen::MatrixXd::Zero(d + n, d + n), B(n, d + n);
  mass.topLeftCorner(d, d) = M;
  B.leftCols(d) = -kin.A.transpose();
  B.rightCols(n) = -Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd k(n);
  for (int i = 0; i < n; ++i) {
    mass(d + i, d + i) = inertia_[i] / (radius_[i] * radius_[i]);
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
  return advance(DriveMode::Torque, tau, std::bitset<kMaxCables>{}, w_external);
}

SimulatorStatus Simulator::step(const DriveCommand& command, const Wrench& w_external) noexcept {
  return advance(command.mode, command.value, command.brake, w_external);
}

SimulatorStatus Simulator::advance(DriveMode mode, const CableVector& value,
                                   const std::bitset<kMaxCables>& brake,
                                   const Wrench& w_external) noexcept {
  const int n = model_.numCables(), d = model_.dof();
  if (value.size() != n || w_external.size() != d) return SimulatorStatus::WrongSize;
  if (!value.allFinite() || !w_external.allFinite()) return SimulatorStatus::NonFinite;
  const SimulatorState& s0 = states_[cur_];
  SimulatorState& next = states_[1 - cur_];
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
    const Winch& w = winch_[static_cast<size_t>(i)];
    const double G = w.gear_ratio, I = inertia_[i], q0 = s0.motor_speed[i];
    const double drum_speed = q0 / G;
    double passive = w.drum_radius * out.tension[i] - opt_.viscous_friction * drum_speed;
    if (opt_.coulomb_friction > 0)
      passive -= opt_.coulomb_friction * std::tanh(drum_speed / opt_.coulomb_smoothing_speed);
    const double a0 = G * passive / I;  // motor acceleration from everything but motor and brake
    double q1 = 0.0, current = 0.0, v = 0.0;
    if (mode == DriveMode::Torque) {
      const double t = std::clamp(value[i], -opt_.max_motor_torque, opt_.max_motor_torque);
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
      const double dq = h * G * G * opt_.brake_holding_torque / I;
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
    next.motor_speed[i] = std::clamp(q1, -opt_.max_motor_speed, opt_.max_motor_speed);
  }

  // Semi-implicit Euler: velocities first, then positions with the new velocities.
  next.twist = s0.twist + h * out.acceleration;
  Pose xdot;
  const DynamicsStatus ps = poseRateFromTwist(model_.motion(), s0.pose, next.twist, xdot);
  if (ps == DynamicsStatus::Singular) return SimulatorStatus::Singular;
  if (ps != DynamicsStatus::Ok) return SimulatorStatus::NonFinite;
  next.pose = s0.pose + h * xdot;
  next.motor_angle = s0.motor_angle + h * next.motor_speed;
  next.time = s0.time + h;
  if (!next.pose.allFinite() || !next.twist.allFinite() || !next.motor_angle.allFinite() ||
      !next.motor_speed.allFinite() || !next.motor_current.allFinite())
    return SimulatorStatus::NonFinite;
  cur_ = 1 - cur_;
  return SimulatorStatus::Ok;
}

}  // namespace cablekit
