// The four controllers of controller.hpp (docs/control.md "Controllers"): each builds its library
// objects from the spec once, then runs one cycle without allocating.
#include "cablekit/control/controllers.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cablekit/dynamics/hand.hpp"
#include "cablekit/error.hpp"

namespace cablekit {

const char* toString(ControllerType t) {
  switch (t) {
    case ControllerType::Joint:
      return "joint";
    case ControllerType::Force:
      return "force";
    case ControllerType::Tunnel:
      return "tunnel";
    case ControllerType::Wall:
      return "wall";
  }
  return "?";
}

std::optional<ControllerType> parseControllerType(const std::string& s) {
  for (ControllerType t :
       {ControllerType::Joint, ControllerType::Force, ControllerType::Tunnel, ControllerType::Wall})
    if (s == toString(t)) return t;
  return std::nullopt;
}

const char* toString(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::Ok:
      return "ok";
    case ControllerStatus::Saturated:
      return "saturated";
    case ControllerStatus::StalePose:
      return "stale_pose";
    case ControllerStatus::Fault:
      return "fault";
  }
  return "?";
}

std::string ControllerSpec::validate(const RobotModel& model) const {
  const int n = model.numCables();
  auto bad = [](double v) { return !std::isfinite(v); };
  if (bad(period) || period <= 0) return fmt::format("period {}: must be > 0 (s)", period);
  if (type == ControllerType::Joint) {
    if (bad(bandwidth) || bandwidth <= 0)
      return fmt::format("bandwidth {}: must be > 0 (rad/s)", bandwidth);
    if (!(torque_limit > 0)) return fmt::format("torque_limit {}: must be > 0 (N m)", torque_limit);
    if (drive == DriveMode::Voltage) {
      if (const std::string e = dc_motor.validate(); !e.empty()) return "dc_motor: " + e;
      if (bad(current_limit) || current_limit <= 0)
        return fmt::format("current_limit {}: must be > 0 (A)", current_limit);
      if (pwm_bits < 0 || pwm_bits > 16)
        return fmt::format("pwm_bits {}: must be in [0, 16] (0: continuous)", pwm_bits);
    }
    if (bad(winch_inertia_if_unknown) || winch_inertia_if_unknown <= 0)
      return "winch_inertia_if_unknown: must be > 0 (kg m^2)";
    return {};
  }
  if (drive != DriveMode::Torque)
    return fmt::format("drive: the {} controller needs torque drives", toString(type));
  if ((type == ControllerType::Tunnel || type == ControllerType::Wall) &&
      model.motion() != MotionPattern::PlanarPoint)
    return fmt::format(
        "type {}: robot {} moves as {}; the force tunnel and the wall are planar fields for a "
        "point end-effector driven by torque-mode drives (planar_point, Sophia-3)",
        toString(type), model.name(), fileName(model.motion()));
  if (const std::string e = force.validate(n); !e.empty()) return "force: " + e;
  if (type == ControllerType::Force) {
    if (bad(stiffness) || stiffness < 0)
      return fmt::format("stiffness {}: must be finite and >= 0 (N/m)", stiffness);
    if (bad(damping) || damping < 0)
      return fmt::format("damping {}: must be finite and >= 0 (N s/m)", damping);
    if (bad(velocity_filter) || velocity_filter <= 0)
      return fmt::format("velocity_filter {}: must be > 0 (Hz)", velocity_filter);
  }
  if (type == ControllerType::Tunnel)
    if (const std::string e = tunnel.validate(); !e.empty()) return "tunnel: " + e;
  if (type == ControllerType::Wall)
    if (const std::string e = wall.validate(); !e.empty()) return "wall: " + e;
  if (blocks.size() != 0 && blocks.size() != model.numBlocks())
    return fmt::format("blocks: {} values for {} blocks", blocks.size(), model.numBlocks());
  return {};
}

double goalTime(const ControllerGoal& g, double now) noexcept {
  double t = now - g.start;
  if (g.cycle_time > 0) t -= g.cycle_time * std::floor(t / g.cycle_time);
  return (g.trajectory ? g.trajectory->startTime() : 0.0) + t;
}

bool limitTensions(const DriveMap& drives, const DcMotor& dc, const CableVector& f_min,
                   const CableVector& f_max, const CableVector& speed, DriveCommand& cmd,
                   CableVector& sent) noexcept {
  const int n = static_cast<int>(cmd.value.size());
  sent.resize(n);  // no allocation once sized
  bool changed = false;
  for (int i = 0; i < n; ++i) {
    const double w = speed.size() == n ? speed[i] : 0.0;
    const double tau =
        cmd.mode == DriveMode::Voltage ? torqueForDuty(dc, cmd.value[i], w) : cmd.value[i];
    const double f = drives.tension(i, tau);
    const double c = std::clamp(f, f_min[i], f_max[i]);
    sent[i] = c;
    if (c == f) continue;
    const double t = drives.torque(i, c);
    cmd.value[i] = cmd.mode == DriveMode::Voltage ? dutyForTorque(dc, t, w) : t;
    changed = true;
  }
  return changed;
}

CableVector Controller::start(const Pose& x) {
  CableVector f;
  if (!warmStart(x, f))
    throw Error(
        fmt::format("{} controller: no set-points at the start pose", toString(spec_.type)));
  return f;
}

// ---------------------------------------------------------------------------------------------

GoalReference::GoalReference(int dof, double target_speed)
    : from_(Pose::Zero(dof)), to_(Pose::Zero(dof)), speed_(target_speed) {
  goal_.hold = Pose::Zero(dof);
}

void GoalReference::set(const ControllerGoal& goal, double now, const Pose& current) noexcept {
  goal_ = goal;
  hint_ = 0;
  t0_ = now;
  if (goal.kind == ControllerGoal::Kind::Hold && goal.hold.size() != current.size())
    goal_.hold = current;
  if (goal.kind == ControllerGoal::Kind::Target) {
    from_ = goal.origin.size() == current.size() ? goal.origin : current;
    to_ = goal.target.size() == current.size() ? goal.target : current;
    // Minimum-jerk segment: peak speed 15/8 d / T.
    const double d = (to_ - from_).norm();
    duration_ = std::max(0.5, 1.875 * d / speed_);
  }
}

void GoalReference::evaluate(double t, TrajectoryState& out) noexcept {
  const int m = static_cast<int>(goal_.hold.size());
  switch (goal_.kind) {
    case ControllerGoal::Kind::Trajectory:
      if (goal_.trajectory) {
        goal_.trajectory->evaluate(goalTime(goal_, t), out, hint_);
        return;
      }
      [[fallthrough]];
    case ControllerGoal::Kind::Hold:
      out.pose = goal_.hold;
      out.velocity.setZero(m);
      out.acceleration.setZero(m);
      return;
    case ControllerGoal::Kind::Target: {
      const double s = std::clamp((t - t0_) / duration_, 0.0, 1.0);
      const double s3 = s * s * s;
      const double p = s3 * (10 - 15 * s + 6 * s * s);  // 10 s^3 - 15 s^4 + 6 s^5
      const double v = 30 * s * s * (1 - s) * (1 - s);  // dp/ds
      const double a = 60 * s * (1 - s) * (1 - 2 * s);  // d2p/ds2
      const Pose d = to_ - from_;
      out.pose = from_ + p * d;
      out.velocity = (v / duration_) * d;
      out.acceleration = (a / (duration_ * duration_)) * d;
      return;
    }
  }
}

// ---------------------------------------------------------------------------------------------

namespace {
BlockTrackingOptions trackingOptions(const ControllerSpec& s) {
  BlockTrackingOptions o;
  o.max_speed = s.block_max_speed;
  return o;
}
}  // namespace

BlockAxes::BlockAxes(const RobotModel& model, const ControllerSpec& spec)
    : track_(spec.track_blocks),
      tracker_(model, trackingOptions(spec)),
      blocks_(spec.blocks.size() == model.numBlocks() ? spec.blocks : model.homeBlocks()) {
  tracker_.reset(blocks_);
}

void BlockAxes::reset(const BlockVector& s) noexcept {
  if (s.size() != blocks_.size() || !s.allFinite()) return;
  blocks_ = s;
  tracker_.reset(s);
}

const BlockVector& BlockAxes::cycle(const SensorReadings& in, const Pose& x, double dt,
                                    DriveCommand& out, long& at_limit) noexcept {
  if (!track_) return blocks_;
  blocks_ = in.block;
  if (tracker_.cycle(x, dt, out.block) == BlockStatus::AtLimit) ++at_limit;
  return blocks_;
}

// ---------------------------------------------------------------------------------------------

JointControlOptions JointController::options(const RobotModel& model, const DriveMap& drives,
                                             const ControllerSpec& s) {
  JointControlOptions jo;
  jo.feed_forward = s.feed_forward;
  // Gains from the bandwidth: each motor's drum inertia seen from the motor, I / G^2.
  for (int i = 0; i < model.numCables(); ++i) {
    const double G = drives.winch(i).gear_ratio;
    const double I0 = model.cable(i).winch.inertia > 0 ? model.cable(i).winch.inertia
                                                       : s.winch_inertia_if_unknown;
    const double I = I0 / (G * G);
    PidGains g;
    g.kp = I * s.bandwidth * s.bandwidth;
    g.kd = 2 * I * s.bandwidth;
    g.ki = g.kp * s.bandwidth / 10;
    g.output_limit = s.torque_limit;
    if (s.drive == DriveMode::Voltage)  // the torque of the current limit
      g.output_limit = std::min(g.output_limit, s.dc_motor.gear_efficiency *
                                                    s.dc_motor.torque_constant * s.current_limit);
    // The tension floor: never less torque than f_min's, so a cable the PID would pay out slack
    // stays taut (stiff cables and whole encoder counts leave it slack otherwise: CUBE^2).
    if (const double f_min = model.cable(i).f_min; f_min > 0)
      g.output_floor = std::min(drives.torque(i, f_min), 0.5 * g.output_limit);
    jo.motor_gains.push_back(g);
  }
  return jo;
}

JointController::JointController(const RobotModel& model, const DriveMap& drives,
                                 const ControllerSpec& spec)
    : Controller(spec),
      model_(model),
      ctl_(model, drives, options(model, drives, spec)),
      axes_(model, spec),
      goal_(model.dof()) {
  ref_.pose = model.home();
}

bool JointController::warmStart(const Pose& x, CableVector& f) noexcept {
  if (goal_.goal().kind == ControllerGoal::Kind::Trajectory) {
    goal_.evaluate(goal_.goal().start, ref_);
  } else {
    ControllerGoal hold;
    hold.hold = x;
    goal_.set(hold, 0.0, x);
    goal_.evaluate(0.0, ref_);
  }
  ctl_.reset();
  const JointControlStatus st = ctl_.setPoints(ref_, axes_.blocks(), model_.planeTilt(), jc_);
  f = jc_.f_ff;
  return st == JointControlStatus::Ok || st == JointControlStatus::Saturated;
}

void JointController::setGoal(const ControllerGoal& goal, double now) noexcept {
  goal_.set(goal, now, ref_.pose);
}

ControllerStatus JointController::update(const SensorReadings& in, DriveCommand& out) noexcept {
  ++counters_.cycles;
  goal_.evaluate(in.time, ref_);
  const double dt = spec_.period;
  const BlockVector& blocks = axes_.cycle(in, ref_.pose, dt, out, counters_.block_at_limit);
  // The table's tilt as its potentiometer reads it, where the device has one (5.46).
  const double tilt = model_.device().sensors.potentiometer ? in.table_tilt : model_.planeTilt();
  const JointControlStatus st =
      ctl_.cycle(ref_, blocks, tilt, in.motor_angle, in.motor_speed, dt, jc_);
  if (in.motor_angle.size() == jc_.q_ref.size()) error_ = in.motor_angle - jc_.q_ref;
  ControllerStatus status = ControllerStatus::Ok;
  if (st == JointControlStatus::Saturated) {
    ++counters_.saturated;
    status = ControllerStatus::Saturated;
  } else if (st != JointControlStatus::Ok) {
    if (counters_.faults++ == 0) counters_.first_fault = toString(st);
    status = ControllerStatus::Fault;
  }
  if (spec_.drive == DriveMode::Torque) {
    out.mode = DriveMode::Torque;
    out.value = jc_.torque;
    return status;
  }
  // DC gear-motors: the duty that gives the commanded torque at the measured speed, quantised.
  out.mode = DriveMode::Voltage;
  const double levels = spec_.pwm_bits > 0 ? std::ldexp(1.0, spec_.pwm_bits) - 1 : 0.0;
  out.value.resize(jc_.torque.size());
  for (Eigen::Index i = 0; i < jc_.torque.size(); ++i) {
    const double d = dutyForTorque(spec_.dc_motor, jc_.torque[i], in.motor_speed[i]);
    out.value[i] = levels > 0 ? std::round(d * levels) / levels : d;
    peak_duty_ = std::max(peak_duty_, std::abs(out.value[i]));
  }
  return status;
}

// ---------------------------------------------------------------------------------------------

namespace {
PoseEstimatorOptions estimatorOptions(const ControllerSpec& s) {
  PoseEstimatorOptions o = s.estimator;
  o.period = s.period;
  return o;
}
ControllerSpec checked(const RobotModel& model, const ControllerSpec& s) {
  if (const std::string e = s.validate(model); !e.empty()) throw Error("controller: " + e);
  return s;
}
}  // namespace

ForceControllerBase::ForceControllerBase(const RobotModel& model, const DriveMap& drives,
                                         const ControllerSpec& spec)
    : Controller(checked(model, spec)),
      model_(model),
      force_(model, drives, spec.force),
      estimator_(model, drives, estimatorOptions(spec)),
      axes_(model, spec),
      x_(model.home()) {}

bool ForceControllerBase::warmStart(const Pose& x, CableVector& f) noexcept {
  x_ = x;
  estimator_.reset(x);
  const ForceControlStatus st =
      force_.cycle(x, axes_.blocks(), Wrench::Zero(model_.dof()), model_.planeTilt(), cmd_);
  f = cmd_.f;
  return st != ForceControlStatus::KinematicsFailed && st != ForceControlStatus::WrongSize &&
         st != ForceControlStatus::NonFinite;
}

bool ForceControllerBase::estimate(const SensorReadings& in, DriveCommand& out) noexcept {
  const BlockVector& s = axes_.cycle(in, x_, spec_.period, out, counters_.block_at_limit);
  if (in.estimate_valid && in.estimate.size() == x_.size()) {  // the host's estimate (runtime)
    x_ = in.estimate;
    return true;
  }
  if (estimator_.estimate(in.motor_angle, cmd_.f, s, x_) == ForwardStatus::Converged) return true;
  ++counters_.stale_pose;
  return false;
}

ControllerStatus ForceControllerBase::command(const Wrench& F, const SensorReadings& in,
                                              DriveCommand& out) noexcept {
  const ForceControlStatus st = force_.cycle(x_, axes_.blocks(), F, in.table_tilt, cmd_);
  ControllerStatus status = ControllerStatus::Saturated;
  switch (st) {
    case ForceControlStatus::Ok:
      status = ControllerStatus::Ok;
      break;
    case ForceControlStatus::Scaled:
      ++counters_.scaled;
      break;
    case ForceControlStatus::Clamped:
      ++counters_.clamped;
      break;
    case ForceControlStatus::Exceeded:
      ++counters_.exceeded;
      break;
    default:
      if (counters_.faults++ == 0) counters_.first_fault = toString(st);
      status = ControllerStatus::Fault;
  }
  counters_.saturated = counters_.scaled + counters_.clamped + counters_.exceeded;
  out.mode = DriveMode::Torque;
  out.value = cmd_.torque;
  return status;
}

// ---------------------------------------------------------------------------------------------

ForcePdController::ForcePdController(const RobotModel& model, const DriveMap& drives,
                                     const ControllerSpec& spec)
    : ForceControllerBase(model, drives, spec), goal_(model.dof()) {
  const double wc = 2 * std::numbers::pi * spec.velocity_filter;
  alpha_ = spec.period * wc / (1 + spec.period * wc);
  v_ = Pose::Zero(model.dof());
  last_ = model.home();
  e_ = Twist::Zero(model.dof());
  F_ = Wrench::Zero(model.dof());
  ref_.pose = model.home();
}

bool ForcePdController::warmStart(const Pose& x, CableVector& f) noexcept {
  last_ = x;
  v_.setZero();
  if (goal_.goal().kind != ControllerGoal::Kind::Trajectory) {
    ControllerGoal hold;
    hold.hold = x;
    goal_.set(hold, 0.0, x);
  }
  return ForceControllerBase::warmStart(x, f);
}

void ForcePdController::setGoal(const ControllerGoal& goal, double now) noexcept {
  goal_.set(goal, now, x_);
}

ControllerStatus ForcePdController::update(const SensorReadings& in, DriveCommand& out) noexcept {
  ++counters_.cycles;
  const bool fresh = estimate(in, out);
  // Velocity: backward difference of the estimated pose, first-order low-pass.
  const double dt = spec_.period;
  for (int i = 0; i < v_.size(); ++i) v_[i] += alpha_ * ((x_[i] - last_[i]) / dt - v_[i]);
  last_ = x_;
  goal_.evaluate(in.time, ref_);
  poseError(model_.motion(), ref_.pose, x_, e_);
  const int nt = translationDof(model_.motion());
  for (int i = 0; i < F_.size(); ++i) {
    const double scale = i < nt ? 1.0 : kRotational;  // N m/rad per N/m
    F_[i] = scale * (spec_.stiffness * e_[i] + spec_.damping * (ref_.velocity[i] - v_[i]));
  }
  const ControllerStatus st = command(F_, in, out);
  return st == ControllerStatus::Ok && !fresh ? ControllerStatus::StalePose : st;
}

// ---------------------------------------------------------------------------------------------

TunnelController::TunnelController(const RobotModel& model, const DriveMap& drives,
                                   const ControllerSpec& spec)
    : ForceControllerBase(model, drives, spec), tunnel_(spec.tunnel), ref_(model.home()) {
  field_.force.setZero();
}

void TunnelController::setGoal(const ControllerGoal& goal, double now) noexcept {
  (void)now;
  if (goal.kind != ControllerGoal::Kind::Target || goal.target.size() < 2) {
    active_ = pending_ = false;
    return;
  }
  to_ = Vec2(goal.target[0], goal.target[1]);
  has_origin_ = goal.origin.size() >= 2;
  if (has_origin_) from_ = Vec2(goal.origin[0], goal.origin[1]);
  pending_ = true;
}

ControllerStatus TunnelController::update(const SensorReadings& in, DriveCommand& out) noexcept {
  ++counters_.cycles;
  const bool fresh = estimate(in, out);
  const Vec2 p(x_[0], x_[1]);
  if (pending_) {
    if (!has_origin_) from_ = p;  // the task starts where the end-effector is (5.19)
    tunnel_.startTask(from_, to_);
    active_ = true;
    pending_ = false;
  }
  if (active_) {
    tunnel_.update(spec_.period, p, field_);
    Vec2 pi, pf;
    tunnel_.foci(tunnel_.virtualTime(), pi, pf);
    ref_[0] = pf.x(), ref_[1] = pf.y();
  } else {
    field_ = FieldOutput{};
    field_.force.setZero();
    ref_ = x_;
  }
  const ControllerStatus st = command(planarForceWrench(model_.motion(), field_.force), in, out);
  return st == ControllerStatus::Ok && !fresh ? ControllerStatus::StalePose : st;
}

// ---------------------------------------------------------------------------------------------

WallController::WallController(const RobotModel& model, const DriveMap& drives,
                               const ControllerSpec& spec)
    : ForceControllerBase(model, drives, spec) {
  field_.force.setZero();
}

void WallController::setGoal(const ControllerGoal&, double) noexcept {}

ControllerStatus WallController::update(const SensorReadings& in, DriveCommand& out) noexcept {
  ++counters_.cycles;
  const bool fresh = estimate(in, out);
  spec_.wall.evaluate(Vec2(x_[0], x_[1]), Vec2::Zero(), field_);
  const ControllerStatus st = command(planarForceWrench(model_.motion(), field_.force), in, out);
  return st == ControllerStatus::Ok && !fresh ? ControllerStatus::StalePose : st;
}

// ---------------------------------------------------------------------------------------------

std::unique_ptr<Controller> makeController(const RobotModel& model, const DriveMap& drives,
                                           const ControllerSpec& spec) {
  if (const std::string e = spec.validate(model); !e.empty()) throw Error("controller: " + e);
  switch (spec.type) {
    case ControllerType::Joint:
      return std::make_unique<JointController>(model, drives, spec);
    case ControllerType::Force:
      return std::make_unique<ForcePdController>(model, drives, spec);
    case ControllerType::Tunnel:
      return std::make_unique<TunnelController>(model, drives, spec);
    case ControllerType::Wall:
      return std::make_unique<WallController>(model, drives, spec);
  }
  throw Error("controller: unknown type");
}

}  // namespace cablekit
