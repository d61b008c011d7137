// The simulated device (backend.hpp): the simulator behind the drive interface, with what a real
// device adds to it (encoder zeros unknown at power-up, switches, buttons, a camera, a person at
// the handle) and the injected faults of docs/safety.md.
#include "cablekit/session/backend.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cablekit/control/force_control.hpp"
#include "cablekit/dynamics/platform.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"

namespace cablekit {

const char* toString(FaultKind k) {
  switch (k) {
    case FaultKind::EncoderDisconnected:
      return "encoder_disconnected";
    case FaultKind::DriveLost:
      return "drive_lost";
    case FaultKind::CableBroken:
      return "cable_broken";
    case FaultKind::CableSlack:
      return "cable_slack";
    case FaultKind::ProximitySwitch:
      return "proximity_switch";
    case FaultKind::LimitSwitch:
      return "limit_switch";
    case FaultKind::Watchdog:
      return "watchdog";
    case FaultKind::OverSpeed:
      return "over_speed";
    case FaultKind::WorkspaceExit:
      return "workspace_exit";
    case FaultKind::OverForce:
      return "over_force";
    case FaultKind::EmergencyButton:
      return "emergency_button";
  }
  return "?";
}

std::optional<FaultKind> parseFaultKind(const std::string& s) {
  for (int k = 0; k < kFaultKinds; ++k)
    if (s == toString(static_cast<FaultKind>(k))) return static_cast<FaultKind>(k);
  return std::nullopt;
}

bool isPerCable(FaultKind k) {
  return k == FaultKind::EncoderDisconnected || k == FaultKind::DriveLost ||
         k == FaultKind::CableBroken || k == FaultKind::CableSlack || k == FaultKind::OverForce;
}

std::string SimulatedBackendOptions::validate(const RobotModel& model) const {
  if (const std::string e = simulator.validate(); !e.empty()) return "simulator: " + e;
  if (const std::string e = sensors.validate(); !e.empty()) return "sensors: " + e;
  const double h = simulator.time_step;
  if (!(std::isfinite(period) && period >= h))
    return fmt::format("period {}: must be at least the physics step {} s", period, h);
  const double k = period / h;
  if (std::abs(k - std::round(k)) > 1e-9 * k)
    return fmt::format("period {}: must be a whole number of physics steps of {} s", period, h);
  if (!(std::isfinite(encoder_offset_turns) && encoder_offset_turns >= 0))
    return "encoder_offset_turns: must be >= 0";
  if (!(std::isfinite(pose_source_rate) && pose_source_rate > 0))
    return "pose_source_rate: must be > 0 (Hz)";
  if (pose_source == PoseSourceKind::Vision && vision == nullptr)
    return "pose_source vision: needs the source (SimulatedBackendOptions::vision)";
  if (!(hand_stiffness >= 0 && hand_damping >= 0 && std::isfinite(hand_stiffness) &&
        std::isfinite(hand_damping)))
    return "hand_stiffness, hand_damping: must be finite and >= 0";
  if (!(std::isfinite(torque_noise) && torque_noise >= 0)) return "torque_noise: must be >= 0";
  if (!(stall_time > 0 && push_force > 0 && exit_overshoot > 0))
    return "stall_time, push_force, exit_overshoot: must be > 0";
  (void)model;
  return {};
}

SimulatedBackend::SimulatedBackend(const RobotModel& model, const SimulatedBackendOptions& options,
                                   const Pose& x, const CableVector& f, const BlockVector& s)
    : model_(model),
      tilt_(model.planeTilt()),
      opt_(options),
      dev_(model.device()),
      sim_(model, options.simulator),
      sensors_(model, options.sensors),
      rng_(options.seed) {
  if (const std::string e = opt_.validate(model); !e.empty())
    throw Error("simulated backend: " + e);
  const int n = model.numCables(), nb = model.numBlocks();
  sim_.reset(x, f, s.size() == nb ? s : model.homeBlocks());
  steps_ = static_cast<int>(std::lround(opt_.period / opt_.simulator.time_step));
  frame_every_ =
      std::max(1, static_cast<int>(std::lround(1.0 / (opt_.pose_source_rate * opt_.period))));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  enc_offset_.setZero(n);
  for (int i = 0; i < n; ++i) {
    const Winch& w = model.cable(i).winch;
    double q = opt_.encoder_offset_turns * u(rng_) * 2 * std::numbers::pi;
    if (w.counts_per_turn > 0) {  // a whole number of counts
      const double count = 2 * std::numbers::pi / w.counts_per_turn;
      q = std::round(q / count) * count;
    }
    enc_offset_[i] = q;
  }
  block_offset_.setZero(nb);
  for (int k = 0; k < nb; ++k) {
    const Guide& g = model.blocks()[static_cast<size_t>(k)].guide;
    block_offset_[k] = opt_.encoder_offset_turns > 0 ? 0.5 * (g.max - g.min) * u(rng_) : 0.0;
  }
  zero_.setZero(n);
  frozen_angle_.setZero(n);
  frozen_counts_.setZero(n);
  applied_.mode = DriveMode::Torque;
  applied_.value = zero_;
  applied_.inhibit = true;
  for (int i = 0; i < n && i < static_cast<int>(dev_.brakes.size()); ++i)
    applied_.brake[static_cast<size_t>(i)] = dev_.brakes[static_cast<size_t>(i)];
  block_cmd_ = sim_.state().block;
  hand_from_ = hand_to_ = exit_target_ = x;
  pending_.reserve(16);
  sensors_.sample(sim_, last_);
}

void SimulatedBackend::inject(const FaultInjection& f) {
  if (isPerCable(f.kind) && (f.cable < 0 || f.cable >= model_.numCables()))
    throw Error(fmt::format("inject {}: cable {} of {} does not exist", toString(f.kind),
                            f.cable + 1, model_.numCables()));
  if (f.kind == FaultKind::ProximitySwitch &&
      (f.cable < 0 || f.cable >= static_cast<int>(dev_.sensors.proximity.size())))
    throw Error(fmt::format("inject proximity_switch: robot {} has no proximity switch {}",
                            model_.name(), f.cable + 1));
  if (f.kind == FaultKind::LimitSwitch &&
      (f.cable < 0 || f.cable >= static_cast<int>(dev_.sensors.limits.size())))
    throw Error(fmt::format("inject limit_switch: robot {} has no limit switch {}", model_.name(),
                            f.cable + 1));
  if (!(std::isfinite(f.time) && f.time >= 0))
    throw Error(fmt::format("inject {}: time {} must be >= 0 (s)", toString(f.kind), f.time));
  pending_.push_back(f);
  std::stable_sort(
      pending_.begin(), pending_.end(),
      [](const FaultInjection& a, const FaultInjection& b) { return a.time < b.time; });
}

void SimulatedBackend::setTableTilt(double tilt) noexcept {
  tilt_ = tilt;
  sensors_.setTableTilt(tilt);
  sim_.setGravity(tiltedGravity(model_, tilt));  // thesis (5.46)
}

bool SimulatedBackend::injected(FaultKind kind) const noexcept {
  return (active_ >> static_cast<int>(kind)) & 1u;
}

void SimulatedBackend::repair(FaultKind kind) {
  if (!injected(kind)) return;  // nothing of that kind to repair
  active_ &= ~(1u << static_cast<int>(kind));
  if (kind == FaultKind::CableBroken) {
    // Restrung: the technician puts the end-effector back at home (on a robot without brakes it
    // has sagged and tilted on the remaining cables while the drives were off), mends the cut
    // cable and re-tensions every cable on its drum to tensions that hold it at rest there, each
    // at least the calibration's hold tension; the encoders' zeros are lost with it, as
    // calibration expects after a restore.
    SimulatorState st = sim_.state();
    st.pose = model_.home();
    st.twist.setZero();
    KinematicsData k(model_);
    if (inverseKinematics(model_, st.pose, st.block, k, kLengthsOnly) != KinematicsStatus::Ok)
      return;  // cannot happen for a valid robot: its home is inside the workspace
    const DeviceLimits& L = dev_.limits;
    CableVector lo = L.f_min, f;
    for (int i = 0; i < model_.numCables(); ++i)
      lo[i] =
          std::clamp(dev_.calibration.hold_tension, L.f_min[i], 0.5 * (L.f_min[i] + L.f_max[i]));
    if (!restTensions(model_, st.pose, tilt_, lo, L.f_max, f, st.block) &&
        !restTensions(model_, st.pose, tilt_, L.f_min, L.f_max, f, st.block))
      f = lo;
    for (int i = 0; i < model_.numCables(); ++i) {
      sim_.setCableBroken(i, false);
      Winch w = model_.cable(i).winch;
      w.drum_radius = sim_.drumRadius(i);
      const double l0 = cableRestLength(model_.cable(i), k.length[i], f[i]);
      st.motor_angle[i] = motorAngle(w, l0, sim_.restLength(i, 0.0));
      st.motor_speed[i] = 0.0;
    }
    sim_.setState(st);
    sensors_.reset();  // the drums were turned by hand: no speed from the jump in the counts
  }
  if (kind == FaultKind::OverSpeed) push_until_ = -1.0;
  if (kind == FaultKind::EmergencyButton) button_ = false;
}

void SimulatedBackend::holdAt(const Pose& x, double move_time) noexcept {
  hand_from_ = sim_.state().pose;
  hand_to_ = x;
  hand_t0_ = sim_.state().time;
  hand_move_ = std::max(move_time, 1e-3);
  holding_ = true;
}

void SimulatedBackend::release() noexcept {
  holding_ = false;
}

void SimulatedBackend::applyInjections(double t) noexcept {
  while (!pending_.empty() && pending_.front().time <= t + 1e-12) {
    const FaultInjection f = pending_.front();
    pending_.erase(pending_.begin());  // capacity kept: no allocation
    const int k = static_cast<int>(f.kind);
    active_ |= 1u << k;
    fault_cable_[k] = f.cable;
    switch (f.kind) {
      case FaultKind::EncoderDisconnected:
        frozen_counts_ = last_.encoder_counts;
        frozen_angle_ = last_.motor_angle;
        break;
      case FaultKind::CableBroken:
        sim_.setCableBroken(f.cable, true);
        break;
      case FaultKind::Watchdog:
        stall_pending_ = true;
        break;
      case FaultKind::OverSpeed:
        push_until_ = t + 0.05;
        break;
      case FaultKind::WorkspaceExit: {
        exit_target_ = sim_.state().pose;
        const Pose& hi = dev_.limits.workspace_max;
        if (hi.size() == exit_target_.size()) exit_target_[0] = hi[0] + opt_.exit_overshoot;
        break;
      }
      default:
        break;
    }
  }
}

BackendStatus SimulatedBackend::read(SensorReadings& r) noexcept {
  const SimulatorState& st = sim_.state();
  applyInjections(st.time);
  sensors_.sample(sim_, r);
  const int n = model_.numCables();
  for (int i = 0; i < n; ++i) {
    const Winch& w = model_.cable(i).winch;
    r.motor_angle[i] += enc_offset_[i];
    if (w.counts_per_turn > 0)
      r.encoder_counts[i] +=
          std::llround(enc_offset_[i] * w.counts_per_turn / (2 * std::numbers::pi));
  }
  r.motor_torque = sim_.outputs().motor_torque;
  if (r.motor_torque.size() != n) r.motor_torque = zero_;
  r.block = st.block;
  if (r.block.size() == block_offset_.size()) r.block -= block_offset_;
  r.fresh.set();
  if (injected(FaultKind::EncoderDisconnected)) {
    const int c = fault_cable_[static_cast<int>(FaultKind::EncoderDisconnected)];
    r.encoder_counts[c] = frozen_counts_[c];
    r.motor_angle[c] = frozen_angle_[c];
    r.motor_speed[c] = 0.0;
  }
  if (injected(FaultKind::CableSlack))
    r.motor_torque[fault_cable_[static_cast<int>(FaultKind::CableSlack)]] = 0.0;
  if (injected(FaultKind::DriveLost)) {  // the drive's sample is stale
    const int c = fault_cable_[static_cast<int>(FaultKind::DriveLost)];
    r.fresh.reset(static_cast<size_t>(c));
    r.encoder_counts[c] = last_.encoder_counts[c];
    r.motor_angle[c] = last_.motor_angle[c];
    r.motor_speed[c] = last_.motor_speed[c];
    r.motor_torque[c] = last_.motor_torque[c];
  }
  // Switches from the true block coordinates.
  r.proximity = 0;
  for (size_t k = 0; k < dev_.sensors.proximity.size(); ++k) {
    const ProximitySwitch& p = dev_.sensors.proximity[k];
    if (std::abs(st.block[p.block] - p.position) <= 0.5 * p.width) r.proximity |= 1u << k;
  }
  if (injected(FaultKind::ProximitySwitch))
    r.proximity &= ~(1u << fault_cable_[static_cast<int>(FaultKind::ProximitySwitch)]);
  r.limit = 0;
  for (size_t k = 0; k < dev_.sensors.limits.size(); ++k) {
    const LimitSwitch& l = dev_.sensors.limits[k];
    const double s = st.block[l.block];
    if (l.upper ? s >= l.position : s <= l.position) r.limit |= 1u << k;
  }
  if (injected(FaultKind::LimitSwitch))
    r.limit |= 1u << fault_cable_[static_cast<int>(FaultKind::LimitSwitch)];
  r.emergency_button = button_ || injected(FaultKind::EmergencyButton);
  r.pose_valid = false;
  if (dev_.sensors.pose_source && ++frame_count_ >= frame_every_) {
    frame_count_ = 0;
    if (opt_.pose_source == PoseSourceKind::Vision) {
      r.pose_valid = opt_.vision->measure(st, r.external_pose);
      last_ = r;
      return BackendStatus::Ok;
    }
    r.pose_valid = true;
    r.external_pose = st.pose;
    const int nt = translationDof(model_.motion());
    for (int i = 0; i < r.external_pose.size(); ++i)
      r.external_pose[i] +=
          (i < nt ? dev_.calibration.pose_noise : 10 * dev_.calibration.pose_noise) * noise_(rng_);
  }
  last_ = r;
  return BackendStatus::Ok;
}

BackendStatus SimulatedBackend::write(const DriveCommand& c) noexcept {
  const int n = model_.numCables();
  watchdog_misses_ = c.watchdog == last_watchdog_ ? watchdog_misses_ + 1 : 0;
  last_watchdog_ = c.watchdog;
  applied_.mode = c.mode;
  applied_.inhibit = c.inhibit;
  applied_.brake = c.brake;
  if (c.value.size() == n && !c.inhibit)
    applied_.value = c.value;
  else
    applied_.value = zero_;
  if (c.inhibit)  // the safety circuit de-energises the brakes: they engage
    for (int i = 0; i < n && i < static_cast<int>(dev_.brakes.size()); ++i)
      if (dev_.brakes[static_cast<size_t>(i)]) applied_.brake.set(static_cast<size_t>(i));
  if (c.block.size() == block_offset_.size() && c.block.size() > 0)
    block_cmd_ = c.block + block_offset_;
  applied_.block = block_cmd_;
  if (!c.inhibit && c.mode == DriveMode::Torque && opt_.torque_noise > 0)
    for (int i = 0; i < n; ++i) applied_.value[i] += opt_.torque_noise * noise_(rng_);
  if (!c.inhibit && injected(FaultKind::CableSlack))  // the drive delivers no torque
    applied_.value[fault_cable_[static_cast<int>(FaultKind::CableSlack)]] = 0.0;
  if (!c.inhibit && injected(FaultKind::OverForce)) {  // the drive runs away at its peak
    const int i = fault_cable_[static_cast<int>(FaultKind::OverForce)];
    const Winch& w = model_.cable(i).winch;
    const double r = sim_.drumRadius(i);
    applied_.value[i] = c.mode == DriveMode::Voltage
                            ? 1.0
                            : 3.0 * model_.device().limits.f_max[i] * r / w.gear_ratio;
  }
  return BackendStatus::Ok;
}

void SimulatedBackend::handWrench(const SimulatorState& s, Wrench& w) noexcept {
  w.setZero(model_.dof());
  const int nt = translationDof(model_.motion());
  if (holding_) {
    const double u = std::clamp((s.time - hand_t0_) / hand_move_, 0.0, 1.0);
    const double p = u * u * u * (10 - 15 * u + 6 * u * u);
    for (int i = 0; i < w.size(); ++i) {
      const double target = hand_from_[i] + p * (hand_to_[i] - hand_from_[i]);
      const double k = i < nt ? opt_.hand_stiffness : 0.002 * opt_.hand_stiffness;
      const double d = i < nt ? opt_.hand_damping : 0.002 * opt_.hand_damping;
      w[i] = k * (target - s.pose[i]) - d * s.twist[i];
    }
  }
  if (!holding_ && grip_damping_ > 0)
    for (int i = 0; i < nt; ++i) w[i] -= grip_damping_ * s.twist[i];
  if (s.time < push_until_) w[0] += opt_.push_force;
  if (injected(FaultKind::WorkspaceExit)) {  // a slow pull out of the box, at most 20 N
    Vec3 e = Vec3::Zero();
    for (int i = 0; i < nt; ++i) e[i] = exit_target_[i] - s.pose[i];
    const double F = std::min(20.0, opt_.hand_stiffness * e.norm());
    for (int i = 0; i < nt; ++i)
      w[i] += (e.norm() > 0 ? F * e[i] / e.norm() : 0.0) - 100.0 * s.twist[i];
  }
}

BackendStatus SimulatedBackend::advance() noexcept {
  int steps = steps_;
  if (stall_pending_) {  // the loop stalls: the drives hold the last command meanwhile
    steps += static_cast<int>(std::lround(opt_.stall_time / opt_.simulator.time_step));
    stall_pending_ = false;
  }
  Wrench w;
  for (int k = 0; k < steps; ++k) {
    handWrench(sim_.state(), w);
    if (sim_.step(applied_, w) != SimulatorStatus::Ok) return BackendStatus::Failed;
  }
  return BackendStatus::Ok;
}

}  // namespace cablekit
