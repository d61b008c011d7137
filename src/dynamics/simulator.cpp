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
  state_.time = 0;
  state_.pose = pose;
  state_.twist.setZero(d);
  state_.motor_angle.resize(n);
  state_.motor_speed.setZero(n);
  for (int i = 0; i < n; ++i) {
    // Inverse of the linear law l = l0 (1 + f/EA) + L0 + f/k_spring.
    const Cable& c = model_.cable(i);
    const double ks = c.spring && c.spring->stiffness > 0 ? c.spring->stiffness : 0.0;
    const double l0 =
        (kin.length[i] - spring_l0_[i] - (ks > 0 ? f[i] / ks : 0.0)) / (1 + f[i] / effectiveEa(i));
    state_.motor_angle[i] = motorAngle(winch_[static_cast<size_t>(i)], l0, l0_zero_[i]);
  }
  if (!evaluate(state_, kin_, out_))
    throw Error("Simulator::reset: inverse kinematics fails at the given pose");
  out_.motor_torque.setZero(n);
  out_.acceleration.setZero(d);
}

void Simulator::setState(const SimulatorState& s) {
  const int n = model_.numCables(), d = model_.dof();
  if (s.pose.size() != d || s.twist.size() != d || s.motor_angle.size() != n ||
      s.motor_speed.size() != n)
    throw Error("Simulator::setState: pose and twist need " + std::to_string(d) +
                " entries, motor angles and speeds " + std::to_string(n));
  if (!std::isfinite(s.time) || !s.pose.allFinite() || !s.twist.allFinite() ||
      !s.motor_angle.allFinite() || !s.motor_speed.allFinite())
    throw Error("Simulator::setState: the state must be finite");
  SimulatorOutputs out = out_;
  if (!evaluate(s, kin_, out))
    throw Error("Simulator::setState: inverse kinematics fails at the given pose");
  state_ = s;
  out_ = out;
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
  evaluate(state_, kin, o);
  f = o.tension;
}

double Simulator::energy() const {
  KinematicsData kin(model_);
  SimulatorOutputs o;
  evaluate(state_, kin, o);
  kin.rotation = rotationMatrix(model_.motion(), state_.pose);
  double E =
      kineticEnergy(model_, kin, state_.twist) + gravityPotential(model_, state_.pose, gravity_);
  for (int i = 0; i < model_.numCables(); ++i) {
    const double drum_speed = state_.motor_speed[i] / winch_[static_cast<size_t>(i)].gear_ratio;
    E += 0.5 * inertia_[i] * drum_speed * drum_speed;
    if (o.stretch[i] > 0) {
      const double k = cableStiffness(i, restLength(i, state_.motor_angle[i]));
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
  if (inverseKinematics(model_, state_.pose, kin, kStructure) != KinematicsStatus::Ok)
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
    k[i] = cableStiffness(i, restLength(i, state_.motor_angle[i]));
  }
  const Eigen::MatrixXd K = B.transpose() * k.asDiagonal() * B;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, mass,
                                                                     Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success)
    throw Error("Simulator::stiffestModeTimesStep: singular mass matrix");
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff())) * opt_.time_step;
}

SimulatorStatus Simulator::step(const CableVector& tau, const Wrench& w_external) noexcept {
  const int n = model_.numCables(), d = model_.dof();
  if (tau.size() != n || w_external.size() != d) return SimulatorStatus::WrongSize;
  if (!tau.allFinite() || !w_external.allFinite()) return SimulatorStatus::NonFinite;
  SimulatorOutputs out = out_;
  if (!evaluate(state_, kin_, out)) return SimulatorStatus::KinematicsFailed;
  const double h = opt_.time_step;

  // Platform: M a + c = A f + w_gravity + w_external (platform.hpp).
  const DynamicsStatus ds = forwardDynamics(model_, kin_, state_.twist, out.cable_wrench, gravity_,
                                            w_external, out.acceleration);
  if (ds == DynamicsStatus::Singular) return SimulatorStatus::Singular;
  if (ds != DynamicsStatus::Ok) return SimulatorStatus::NonFinite;

  // Winches, drum side (theta = q / G, positive pays out): thesis (2.18) with friction,
  // I theta'' = r f - G tau - b theta' - tau_c tanh(theta' / w_s).
  SimulatorState next = state_;
  for (int i = 0; i < n; ++i) {
    const Winch& w = winch_[static_cast<size_t>(i)];
    const double t = std::clamp(tau[i], -opt_.max_motor_torque, opt_.max_motor_torque);
    out.motor_torque[i] = t;
    const double drum_speed = state_.motor_speed[i] / w.gear_ratio;
    double drum_torque =
        w.drum_radius * out.tension[i] - w.gear_ratio * t - opt_.viscous_friction * drum_speed;
    if (opt_.coulomb_friction > 0)
      drum_torque -= opt_.coulomb_friction * std::tanh(drum_speed / opt_.coulomb_smoothing_speed);
    const double qdd = w.gear_ratio * drum_torque / inertia_[i];
    next.motor_speed[i] =
        std::clamp(state_.motor_speed[i] + h * qdd, -opt_.max_motor_speed, opt_.max_motor_speed);
  }

  // Semi-implicit Euler: velocities first, then positions with the new velocities.
  next.twist = state_.twist + h * out.acceleration;
  Pose xdot;
  const DynamicsStatus ps = poseRateFromTwist(model_.motion(), state_.pose, next.twist, xdot);
  if (ps == DynamicsStatus::Singular) return SimulatorStatus::Singular;
  if (ps != DynamicsStatus::Ok) return SimulatorStatus::NonFinite;
  next.pose = state_.pose + h * xdot;
  next.motor_angle = state_.motor_angle + h * next.motor_speed;
  next.time = state_.time + h;
  if (!next.pose.allFinite() || !next.twist.allFinite() || !next.motor_angle.allFinite() ||
      !next.motor_speed.allFinite())
    return SimulatorStatus::NonFinite;
  state_ = next;
  out_ = out;
  return SimulatorStatus::Ok;
}

}  // namespace cablekit
