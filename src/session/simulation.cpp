// One simulated exercise run (session/simulation.hpp): the set-up every controller shares, the
// four controllers with what each adds to the Session (task sequencing, the record's reference
// and extra columns, its report), the run and the measures.
#include "cablekit/session/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>

#include "cablekit/control/controllers.hpp"
#include "cablekit/control/drives.hpp"
#include "cablekit/control/ellipse.hpp"
#include "cablekit/control/force_control.hpp"
#include "cablekit/control/force_field.hpp"
#include "cablekit/control/joint_pid.hpp"
#include "cablekit/dynamics/hand.hpp"
#include "cablekit/dynamics/platform.hpp"
#include "cablekit/dynamics/run.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/session/runner_backend.hpp"
#include "cablekit/session/session.hpp"
#include "cablekit/statics/exercise_check.hpp"
#include "cablekit/trajectory/exercises.hpp"

namespace cablekit {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
const std::array<std::string_view, 4> kControllers = {"joint", "force", "tunnel", "wall"};

/// %g with `p` significant digits, for the report's lines.
std::string g(double v, int p = 6) {
  return fmt::format("{:.{}g}", v, p);
}

/// What every controller shares.
struct SimSetup {
  const SimulationOptions& o;
  const RobotModel& model;
  const Trajectory& exercise;  ///< The reference (one cycle).
  std::string exercise_name;
  const DriveMap& drives;
  Simulator& sim;
  BlockVector blocks;         ///< Fixed blocks, or the start of the tracking ones.
  bool track_blocks = false;  ///< The blocks follow the end-effector (3.24).
  double dt = 1e-3;           ///< Control period (s).
  double tilt = 0;            ///< The simulated table tilt (rad).
  double cycle_time = 0;      ///< Duration of one exercise cycle (s).
  /// The exercise's time at simulated time t, wrapped into one cycle when repeated.
  double exerciseTime(double t) const noexcept {
    if (o.repeat > 1 && cycle_time > 0) t -= cycle_time * std::floor(t / cycle_time);
    return exercise.startTime() + t;
  }
};

/// A controller's figures and lines.
struct Report {
  std::vector<ReportEntry> figures;
  std::vector<std::string> lines;
  void add(std::string key, ReportValue v) { figures.push_back({std::move(key), std::move(v)}); }
};

/// A controller of a simulated run: built from the set-up (throws naming the setting); the
/// Session calls beforeUpdate() and its library controller at the control rate and observe()
/// after each cycle, none of which allocates.
class SimController {
 public:
  virtual ~SimController() = default;
  /// Tensions the run starts with at the start pose (the simulator is reset at rest with them).
  virtual CableVector initialTensions(const Pose& start) = 0;
  /// The library controller the Session updates.
  virtual Controller& controller() = 0;
  /// Before each update: the next task's goal (tunnel). Real-time.
  virtual void beforeUpdate(const SensorReadings& in) noexcept { (void)in; }
  /// After each cycle: the reference pose at the simulator's time, and statistics. Real-time.
  virtual void observe(const Simulator& sim, double t_exercise, Pose& reference) noexcept = 0;
  /// Names of the extra record columns and their values for the last observed cycle.
  virtual std::vector<std::string> extraColumns() const { return {}; }
  virtual void extraValues(std::vector<double>& row) const { (void)row; }
  /// Controller-specific figures and settings; `ok` false: the controller reported faults.
  virtual void report(Report& r, bool& ok) const = 0;
  /// False for controllers that leave the hand free about the reference (tunnel, wall).
  virtual bool tracksReference() const { return true; }
  /// The highest tensions the controller works to (the verdict's f_max); empty: the cables'.
  virtual CableVector tensionLimits() const { return {}; }
  /// Simulated time when the duration is 0, for `repeat` cycles of an exercise of duration T.
  virtual double defaultDuration(double T, int repeat) const { return T * repeat; }
  /// True when the controller schedules the ISO 9283 poses itself (events()).
  virtual bool schedulesMeasures() const { return false; }
  const std::vector<PoseVisit>& events() const { return events_; }
  /// tunnel: its targets and start point.
  virtual void tunnelTargets(SimulationResult& r) const { (void)r; }

 protected:
  std::vector<PoseVisit> events_;
};

/// Lag of the tensions in the pose estimate of the force controllers: the setting, or 0.03 s for
/// the stiff 5.7 wall (loop gain k L / EA ~ 2.5 on Sophia-3) and none for the soft tunnel and the
/// undamped PD, which are better without the lag's phase (docs/control.md).
double tensionLag(const SimSetup& s) {
  const double lag = s.o.tension_lag;
  if (std::isnan(lag)) return s.o.controller == "wall" ? 0.03 : 0.0;
  if (!(std::isfinite(lag) && lag >= 0))
    throw Error(fmt::format("{} {}: must be >= 0 (s)", s.o.name("tension_lag"), lag));
  return lag;
}

/// The spec every controller starts from: the set-up's period, blocks and plant data.
ControllerSpec baseSpec(const SimSetup& s, ControllerType type) {
  ControllerSpec c;
  c.type = type;
  c.period = s.dt;
  c.track_blocks = s.track_blocks;
  c.blocks = s.blocks;
  c.winch_inertia_if_unknown = s.sim.options().winch_inertia_if_unknown;
  c.dc_motor = s.sim.options().dc_motor;
  return c;
}

/// The moving blocks' figure and line.
void blockReport(const SimSetup& s, const ControllerCounters& c, Report& r) {
  r.add("blocks", std::string(s.track_blocks ? "track" : "fixed"));
  if (!s.track_blocks) return;
  r.lines.push_back(fmt::format(
      "moving blocks: tracking the end-effector (3.24); set-points at a guide end in {} cycles",
      c.block_at_limit));
}

/// The goal of following the exercise from the start of the run (wrapped when repeated).
ControllerGoal exerciseGoal(const SimSetup& s) {
  ControllerGoal goal;
  goal.kind = ControllerGoal::Kind::Trajectory;
  goal.trajectory = &s.exercise;
  goal.start = 0.0;
  goal.cycle_time = s.o.repeat > 1 ? s.cycle_time : 0.0;
  return goal;
}

/// "; controller faults N (first: ...)" of the report's last line.
std::string faultText(const ControllerCounters& c) {
  return fmt::format("controller faults {}{}", c.faults,
                     c.faults > 0 ? fmt::format(" (first: {})", c.first_fault) : "");
}

// ---------------------------------------------------------------------------------------------
// Joint-space position control.

class JointSim final : public SimController {
 public:
  explicit JointSim(const SimSetup& s) : s_(s), ctl_(s.model, s.drives, spec(s)) {
    ctl_.setGoal(exerciseGoal(s), 0.0);
  }

  CableVector initialTensions(const Pose& start) override {
    try {
      return ctl_.start(start);
    } catch (const Error& e) {
      throw Error(fmt::format("{} {}: {}", s_.o.name("exercise"), s_.exercise_name, e.what()));
    }
  }
  Controller& controller() override { return ctl_; }
  void observe(const Simulator&, double t, Pose& reference) noexcept override {
    s_.exercise.evaluate(t, now_, obs_hint_);
    reference = now_.pose;
    if (ctl_.command().at_floor > 0) ++floor_cycles_;
  }
  void report(Report& r, bool& ok) const override {
    const SimulationOptions& a = s_.o;
    const ControllerCounters& c = ctl_.counters();
    r.add("tension_floor_cycles", floor_cycles_);
    r.add("feed_forward", a.feed_forward);
    r.add("bandwidth", a.bandwidth);
    r.add("drive", a.drive);
    r.lines.push_back(
        fmt::format("joint controller: {} feed-forward, bandwidth {} rad/s, {} drives",
                    a.feed_forward, g(a.bandwidth), a.drive));
    if (a.drive == "voltage") {
      r.add("peak_duty", ctl_.peakDuty());
      r.lines.push_back(fmt::format(
          "voltage drives: supply {} V, bridge drop {} V, {} A, PWM {} bits; largest duty {}",
          g(a.supply), g(a.bridge_drop), g(a.current_limit), a.pwm_bits, g(ctl_.peakDuty(), 3)));
    }
    blockReport(s_, c, r);
    r.lines.push_back(fmt::format("saturated control cycles {}; at the tension floor {}; {}",
                                  c.saturated, floor_cycles_, faultText(c)));
    ok = c.faults == 0;
  }

 private:
  static ControllerSpec spec(const SimSetup& s) {
    const SimulationOptions& a = s.o;
    if (!(std::isfinite(a.bandwidth) && a.bandwidth > 0))
      throw Error(fmt::format("{} {}: must be > 0 (rad/s)", a.name("bandwidth"), a.bandwidth));
    if (!(a.torque_limit > 0))
      throw Error(fmt::format("{} {}: must be > 0 (N m)", a.name("torque_limit"), a.torque_limit));
    ControllerSpec c = baseSpec(s, ControllerType::Joint);
    if (a.feed_forward == "none")
      c.feed_forward = FeedForward::None;
    else if (a.feed_forward == "static")
      c.feed_forward = FeedForward::Static;
    else if (a.feed_forward == "dynamic")
      c.feed_forward = FeedForward::Dynamic;
    else
      throw Error(fmt::format("{} {}: unknown (none, static, dynamic)", a.name("feed_forward"),
                              a.feed_forward));
    c.bandwidth = a.bandwidth;
    c.torque_limit = a.torque_limit;
    c.drive = a.drive == "voltage" ? DriveMode::Voltage : DriveMode::Torque;
    c.current_limit = a.current_limit;
    c.pwm_bits = a.pwm_bits;
    return c;
  }

  const SimSetup& s_;
  JointController ctl_;
  TrajectoryState now_;
  int obs_hint_ = 0;
  long floor_cycles_ = 0;  ///< Cycles with a motor raised to its tension floor.
};

// ---------------------------------------------------------------------------------------------
// Torque-mode force control: shared by force, tunnel and wall.

SaturationMode parseScaling(const SimulationOptions& a) {
  for (SaturationMode m : {SaturationMode::None, SaturationMode::Clamp, SaturationMode::Scale,
                           SaturationMode::ScaleAboutBase})
    if (a.scaling == toString(m)) return m;
  throw Error(fmt::format("{} {}: unknown mode (none, clamp, scale, scale_about_base)",
                          a.name("scaling"), a.scaling));
}

/// The force controllers' spec: tension distribution options (checked and named by setting),
/// the pose estimator's tension lag, the blocks.
ControllerSpec forceSpec(const SimSetup& s, ControllerType type, ForceControlOptions o) {
  const SimulationOptions& a = s.o;
  if (s.model.motion() != MotionPattern::PlanarPoint && type != ControllerType::Force)
    throw Error(fmt::format(
        "{} {}: robot {} moves as {}; the force tunnel and the wall are planar fields for a "
        "point end-effector driven by torque-mode drives (planar_point, Sophia-3)",
        a.name("controller"), a.controller, s.model.name(), fileName(s.model.motion())));
  o.saturation = parseScaling(a);
  o.gravity_compensation = a.gravity_compensation;
  const int n = s.model.numCables();
  if (!std::isnan(a.f_min)) {
    if (!(std::isfinite(a.f_min) && a.f_min >= 0))
      throw Error(fmt::format("{} {}: must be finite and >= 0 (N)", a.name("f_min"), a.f_min));
    o.f_min = CableVector::Constant(n, a.f_min);
  }
  if (!std::isnan(a.f_max)) {
    const double lo = o.f_min.size() ? o.f_min.maxCoeff() : 0.0;
    if (!(std::isfinite(a.f_max) && a.f_max > lo))
      throw Error(fmt::format("{} {}: must be finite and > f_min (N)", a.name("f_max"), a.f_max));
    o.f_max = CableVector::Constant(n, a.f_max);
  }
  for (int i = 0; i < n; ++i) {
    const double lo = o.f_min.size() ? o.f_min[i] : s.model.cable(i).f_min;
    const double hi = o.f_max.size() ? o.f_max[i] : s.model.cable(i).f_max;
    if (!(hi > lo))
      throw Error(fmt::format("{}, {}: cable {} needs f_max > f_min, got [{}, {}] N",
                              a.name("f_min"), a.name("f_max"), s.model.cable(i).name, lo, hi));
  }
  ControllerSpec c = baseSpec(s, type);
  c.force = o;
  c.estimator.tension_time_constant = tensionLag(s);
  return c;
}

/// Pose from the encoders, operational force -> tensions (with saturation and gravity
/// compensation) -> torques, through one of the library's force controllers.
class ForceSim : public SimController {
 public:
  CableVector initialTensions(const Pose& start) override { return base().start(start); }
  Controller& controller() override { return base(); }

 protected:
  explicit ForceSim(const SimSetup& s) : s_(s) {}
  virtual ForceControllerBase& base() = 0;
  virtual const ForceControllerBase& base() const = 0;
  /// The force the cables exert on the hand as the hand feels it: A f plus the in-plane weight
  /// (thesis (5.46): F_w = F + F_par), at the simulator's state.
  Vec2 appliedForce(const Simulator& sim) const {
    Wrench gc;
    gravityCompensation(s_.model, sim.state().pose, s_.tilt, gc);
    const Wrench& A = sim.outputs().cable_wrench;
    return {A[0] - gc[0], A[1] - gc[1]};
  }
  CableVector tensionLimits() const override { return base().distribution().fMax(); }
  void forceReport(Report& r, bool& ok) const {
    const ForceController& fc = base().distribution();
    const ForceControlOptions& o = fc.options();
    const ControllerCounters& c = base().counters();
    blockReport(s_, c, r);
    r.add("scaling", std::string(toString(o.saturation)));
    r.add("gravity_compensation", o.gravity_compensation);
    r.add("f_min", fc.fMin().minCoeff());
    r.add("f_max", fc.fMax().maxCoeff());
    r.lines.push_back(
        fmt::format("tension distribution: scaling {}, gravity compensation {}, f in [{}, {}] N",
                    toString(o.saturation), o.gravity_compensation ? "on" : "off",
                    g(fc.fMin().minCoeff()), g(fc.fMax().maxCoeff())));
    r.lines.push_back(fmt::format(
        "saturated control cycles {} (scaled {}, clamped {}, above f_max {}); stale poses {}; {}",
        c.saturated, c.scaled, c.clamped, c.exceeded, c.stale_pose, faultText(c)));
    ok = c.faults == 0;
  }

  const SimSetup& s_;
};

// ---------------------------------------------------------------------------------------------
// Operational PD toward the exercise's reference.

class ForcePdSim final : public ForceSim {
 public:
  explicit ForcePdSim(const SimSetup& s) : ForceSim(s), ctl_(s.model, s.drives, spec(s)) {
    ctl_.setGoal(exerciseGoal(s), 0.0);
  }
  void observe(const Simulator&, double t, Pose& reference) noexcept override {
    s_.exercise.evaluate(t, now_, obs_hint_);
    reference = now_.pose;
  }
  std::vector<std::string> extraColumns() const override {
    std::vector<std::string> c;
    for (int i = 0; i < ctl_.force().size(); ++i) c.push_back(fmt::format("force_cmd_{}", i));
    c.push_back("scale");
    return c;
  }
  void extraValues(std::vector<double>& row) const override {
    for (int i = 0; i < ctl_.force().size(); ++i) row.push_back(ctl_.force()[i]);
    row.push_back(ctl_.command().scale);
  }
  void report(Report& r, bool& ok) const override {
    const ControllerSpec& c = ctl_.spec();
    r.add("stiffness", c.stiffness);
    r.add("damping", c.damping);
    r.lines.push_back(fmt::format("force controller: PD toward the reference, {} N/m, {} N s/m",
                                  g(c.stiffness), g(c.damping)));
    forceReport(r, ok);
  }

 protected:
  ForceControllerBase& base() override { return ctl_; }
  const ForceControllerBase& base() const override { return ctl_; }

 private:
  static ControllerSpec spec(const SimSetup& s) {
    const SimulationOptions& a = s.o;
    ControllerSpec c = forceSpec(s, ControllerType::Force, {});
    if (!(std::isfinite(a.stiffness) && a.stiffness >= 0))
      throw Error(
          fmt::format("{} {}: must be finite and >= 0 (N/m)", a.name("stiffness"), a.stiffness));
    // Default no damping term: the velocity comes from the motor angles, across the cable springs
    // from the platform (non-collocated), and a D term destabilises the cable-drum mode (measured:
    // 20 N s/m on Sophia-3 diverges); the cables' and winches' own damping dissipates.
    const double kd = std::isnan(a.damping) ? 0.0 : a.damping;
    if (!(std::isfinite(kd) && kd >= 0))
      throw Error(
          fmt::format("{} {}: must be finite and >= 0 (N s/m)", a.name("damping"), a.damping));
    if (!(std::isfinite(a.velocity_filter) && a.velocity_filter > 0))
      throw Error(
          fmt::format("{} {}: must be > 0 (Hz)", a.name("velocity_filter"), a.velocity_filter));
    c.stiffness = a.stiffness;
    c.damping = kd;
    c.velocity_filter = a.velocity_filter;
    return c;
  }
  ForcePdController ctl_;
  TrajectoryState now_;
  int obs_hint_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Elliptical force tunnel along the exercise's targets (thesis 5.6.4).

/// The tunnel's stiffness, or the wall's, from the setting (N/m) or the default.
double wallStiffness(const SimulationOptions& a, double fallback) {
  if (std::isnan(a.wall_stiffness)) return fallback;
  if (!(std::isfinite(a.wall_stiffness) && a.wall_stiffness >= 0))
    throw Error(fmt::format("{} {}: must be finite and >= 0 (N/m)", a.name("wall_stiffness"),
                            a.wall_stiffness));
  return a.wall_stiffness;
}

class TunnelSim final : public ForceSim {
 public:
  bool tracksReference() const override { return false; }
  explicit TunnelSim(const SimSetup& s) : ForceSim(s), ctl_(s.model, s.drives, spec(s)) {
    const SimulationOptions& a = s.o;
    if (a.start) start_ = *a.start, has_start_ = true;
    if (a.target) {
      targets_.push_back(*a.target);
    } else {
      // The exercise's rest points after its start (polygon_sophia3: the vertices, then home).
      for (const Pose& p : restTargets(s.exercise)) targets_.push_back({p[0], p[1]});
      if (targets_.empty())
        throw Error(fmt::format("{} {}: has no rest point to reach; give {}", a.name("exercise"),
                                s.exercise_name, a.name("target")));
    }
    per_cycle_ = static_cast<int>(targets_.size());
    const std::vector<Vec2> one = targets_;
    for (int c = 1; c < a.repeat; ++c) targets_.insert(targets_.end(), one.begin(), one.end());
    task_end_distance_.reserve(targets_.size());
    events_.reserve(targets_.size());
  }
  double defaultDuration(double, int) const override {
    return static_cast<double>(targets_.size()) * ctl_.tunnel().parameters().time + 0.5;
  }
  bool schedulesMeasures() const override { return true; }
  void beforeUpdate(const SensorReadings& in) noexcept override {
    // One task after the other, each ended by the tunnel's virtual time (5.6.4); the next starts
    // where the end-effector is.
    if (task_ < 0) {
      task_ = 0;
      ctl_.setGoal(targetGoal(targets_[0], has_start_), in.time);
    } else if (ctl_.tunnel().virtualTime() >= ctl_.tunnel().parameters().time && !finished_) {
      ended_ = task_;  // reported by observe()
      if (task_ + 1 < static_cast<int>(targets_.size())) {
        ++task_;
        ctl_.setGoal(targetGoal(targets_[static_cast<size_t>(task_)], false), in.time);
      } else {
        finished_ = true;
      }
    }
  }
  void observe(const Simulator& sim, double, Pose& reference) noexcept override {
    const Vec2 p(sim.state().pose[0], sim.state().pose[1]);
    if (ended_ >= 0) {  // the pose at the sample that ended the task: the previous row
      Pose target(2);
      const Vec2& q = targets_[static_cast<size_t>(ended_)];
      target << q.x(), q.y();
      if (rows_ > 0) events_.push_back({ended_ % per_cycle_ + 1, rows_ - 1, target});
      task_end_distance_.push_back((last_p_ - q).norm());
      ended_ = -1;
    }
    // Reference: the nearest point of the task's straight segment (deviation from the path).
    const Vec2& from = ctl_.taskStart();
    const Vec2 t = targets_[static_cast<size_t>(std::max(task_, 0))], d = t - from;
    const double u =
        d.squaredNorm() > 0 ? std::clamp((p - from).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    const Vec2 c = from + u * d;
    reference.resize(2);
    reference << c.x(), c.y();
    const EllipseFoot f = nearestPointOnEllipse(ctl_.tunnel().ellipse(), p);
    outside_ = f.inside ? 0.0 : f.distance;
    max_outside_ = std::max(max_outside_, outside_);
    if (outside_ > 0) time_outside_ += s_.dt;
    max_force_ = std::max(max_force_, ctl_.field().force.norm());
    last_p_ = p;
    ++rows_;
  }
  std::vector<std::string> extraColumns() const override {
    return {"task", "virtual_time", "outside", "field_x", "field_y"};
  }
  void extraValues(std::vector<double>& row) const override {
    const FieldOutput& f = ctl_.field();
    row.insert(row.end(), {static_cast<double>(task_), ctl_.tunnel().virtualTime(), outside_,
                           f.force.x(), f.force.y()});
  }
  void report(Report& r, bool& ok) const override {
    const ForceTunnelParameters& p = ctl_.tunnel().parameters();
    double maxEnd = 0, sumEnd = 0;
    for (double d : task_end_distance_) maxEnd = std::max(maxEnd, d), sumEnd += d;
    const auto done = static_cast<long>(task_end_distance_.size());
    const double meanEnd = done ? sumEnd / static_cast<double>(done) : 0.0;
    r.add("tunnel.wall_stiffness", p.wall_stiffness);
    r.add("tunnel.time", p.time);
    r.add("tunnel.delay1", p.delay1);
    r.add("tunnel.delay2", p.delay2);
    r.add("tunnel.r", p.r);
    r.add("tunnel.tasks", static_cast<long>(targets_.size()));
    r.add("tunnel.tasks_completed", done);
    r.add("tunnel.max_outside", max_outside_);
    r.add("tunnel.final_outside", outside_);
    r.add("tunnel.final_target_distance",
          (last_p_ - targets_[static_cast<size_t>(std::max(task_, 0))]).norm());
    r.add("tunnel.time_outside", time_outside_);
    r.add("tunnel.max_field_force", max_force_);
    r.add("tunnel.max_target_distance", maxEnd);
    r.add("tunnel.mean_target_distance", meanEnd);
    r.add("tunnel.task_end_distances", task_end_distance_);
    r.lines.push_back(fmt::format(
        "tunnel: wall {} N/mm, time {} s, delay1 {} s, delay2 {} s, r {} mm; {} of {} tasks "
        "completed",
        g(p.wall_stiffness * 1e-3), g(p.time), g(p.delay1), g(p.delay2), g(p.r * 1e3), done,
        targets_.size()));
    r.lines.push_back(fmt::format(
        "outside the tunnel: max {} mm, {} s in all; largest field force {} N; distance to the "
        "target at the task's end: max {} mm, mean {} mm",
        g(max_outside_ * 1e3, 4), g(time_outside_, 4), g(max_force_, 4), g(maxEnd * 1e3, 4),
        g(meanEnd * 1e3, 4)));
    forceReport(r, ok);
  }
  void tunnelTargets(SimulationResult& r) const override {
    r.tunnel_targets = targets_;
    if (has_start_) r.tunnel_start = start_;
  }

 protected:
  ForceControllerBase& base() override { return ctl_; }
  const ForceControllerBase& base() const override { return ctl_; }

 private:
  /// The goal of reaching target q, from the start point when given.
  ControllerGoal targetGoal(const Vec2& q, bool fromStart) const noexcept {
    ControllerGoal goal;
    goal.kind = ControllerGoal::Kind::Target;
    goal.target.resize(2);
    goal.target << q.x(), q.y();
    if (fromStart) {
      goal.origin.resize(2);
      goal.origin << start_.x(), start_.y();
    }
    return goal;
  }
  static ControllerSpec spec(const SimSetup& s) {
    ControllerSpec c = forceSpec(s, ControllerType::Tunnel, {});
    c.tunnel = parameters(s.o);
    return c;
  }
  static ForceTunnelParameters parameters(const SimulationOptions& a) {
    ForceTunnelParameters p;
    p.wall_stiffness = wallStiffness(a, p.wall_stiffness);
    p.time = a.tunnel_time, p.delay1 = a.delay1, p.delay2 = a.delay2, p.r = a.radius;
    if (!(std::isfinite(p.time) && p.time > 0))
      throw Error(fmt::format("{} {}: must be > 0 (s)", a.name("tunnel_time"), a.tunnel_time));
    if (!(std::isfinite(p.delay1) && p.delay1 > 0 && p.delay1 <= p.time))
      throw Error(fmt::format("{} {}: must satisfy 0 < delay1 <= {} {} (s)", a.name("delay1"),
                              a.delay1, a.name("tunnel_time"), a.tunnel_time));
    if (!(std::isfinite(p.delay2) && p.delay2 >= 0 && p.delay2 < p.time))
      throw Error(fmt::format("{} {}: must satisfy 0 <= delay2 < {} {} (s)", a.name("delay2"),
                              a.delay2, a.name("tunnel_time"), a.tunnel_time));
    if (!(std::isfinite(p.r) && p.r > 0))
      throw Error(fmt::format("{} {}: must be > 0 (m)", a.name("radius"), a.radius));
    return p;
  }

  TunnelController ctl_;
  std::vector<Vec2> targets_;
  Vec2 start_ = Vec2::Zero(), last_p_ = Vec2::Zero();
  bool has_start_ = false, finished_ = false;
  int task_ = -1, ended_ = -1, per_cycle_ = 1;
  long rows_ = 0;
  double outside_ = 0, max_outside_ = 0, time_outside_ = 0, max_force_ = 0;
  std::vector<double> task_end_distance_;
};

// ---------------------------------------------------------------------------------------------
// Straight virtual wall (thesis 5.7).

WallExperiment wallExperiment(const SimulationOptions& a) {
  WallExperiment ex;
  ex.wall.stiffness = wallStiffness(a, ex.wall.stiffness);
  if (!std::isfinite(a.wall_angle))
    throw Error(fmt::format("{} {}: must be finite (rad)", a.name("wall_angle"), a.wall_angle));
  ex.wall.angle = a.wall_angle;
  return ex;
}

class WallSim final : public ForceSim {
 public:
  bool tracksReference() const override { return false; }
  explicit WallSim(const SimSetup& s)
      : ForceSim(s),
        ex_(wallExperiment(s.o)),
        ctl_(s.model, s.drives, spec(s, ex_)),
        stats_(ctl_.distribution().fMax().maxCoeff()) {}
  void observe(const Simulator& sim, double t, Pose& reference) noexcept override {
    s_.exercise.evaluate(t, now_, hint_);
    reference = now_.pose;
    const Vec2 p(sim.state().pose[0], sim.state().pose[1]);
    FieldOutput truth;
    ex_.wall.evaluate(p, Vec2::Zero(), truth);
    depth_ = truth.distance;
    applied_ = appliedForce(sim);
    const Vec2& F = ctl_.field().force;
    stats_.add({F, applied_, depth_, ctl_.command().f_ideal.maxCoeff()});
    angle_ = F.norm() > kWallMinForce ? angleBetween(F, applied_) : 0.0;
    if (depth_ > 0) {
      sum_angle2_ += F.norm() > kWallMinForce ? angle_ * angle_ : 0.0;
      n_angle_ += F.norm() > kWallMinForce ? 1 : 0;
    }
  }
  std::vector<std::string> extraColumns() const override {
    return {"wall_depth", "force_ideal_x", "force_ideal_y",     "force_x",
            "force_y",    "angle_error",   "ideal_max_tension", "scale"};
  }
  void extraValues(std::vector<double>& row) const override {
    const Vec2& F = ctl_.field().force;
    const ForceCommand& c = ctl_.command();
    row.insert(row.end(), {depth_, F.x(), F.y(), applied_.x(), applied_.y(), angle_,
                           c.f_ideal.maxCoeff(), c.scale});
  }
  void report(Report& r, bool& ok) const override {
    const double k = ex_.wall.stiffness;
    const double rms = n_angle_ ? std::sqrt(sum_angle2_ / n_angle_) : 0.0;
    r.add("wall.stiffness", k);
    r.add("wall.angle", ex_.wall.angle);
    r.add("wall.max_depth", stats_.maxDepth());
    r.add("wall.final_depth", depth_);
    r.add("wall.rendered_stiffness", stats_.renderedStiffness());
    r.add("wall.max_ideal_tension", stats_.maxIdealTension());
    r.add("wall.compared_cycles", static_cast<long>(stats_.wallSamples()));
    r.add("wall.saturated_compared_cycles", static_cast<long>(stats_.saturatedSamples()));
    r.add("wall.angle_error_rms", rms);
    r.add("wall.saturated_mean_angle_error", stats_.saturatedMeanAngleError());
    r.add("wall.saturated_max_angle_error", stats_.saturatedMaxAngleError());
    r.add("wall.unsaturated_max_angle_error", stats_.unsaturatedMaxAngleError());
    r.add("wall.saturated_force_ratio", stats_.saturatedMeanRatio());
    r.lines.push_back(fmt::format(
        "wall: k {} N/mm, boundary at {} deg; deepest {} mm, at the end {} mm, rendered stiffness "
        "at the deepest {} N/mm",
        g(k * 1e-3), g(ex_.wall.angle / kDegree), g(stats_.maxDepth() * 1e3, 4), g(depth_ * 1e3, 4),
        g(stats_.renderedStiffness() * 1e-3, 4)));
    r.lines.push_back(fmt::format(
        "force direction error (|F_id| > {} N, {} cycles): RMS {} deg; saturated ({} cycles): "
        "mean {} deg, max {} deg, |F|/|F_id| {}; unsaturated max {} deg; largest ideal tension "
        "{} N",
        g(kWallMinForce), stats_.wallSamples(), g(rms / kDegree, 4), stats_.saturatedSamples(),
        g(stats_.saturatedMeanAngleError() / kDegree, 4),
        g(stats_.saturatedMaxAngleError() / kDegree, 4), g(stats_.saturatedMeanRatio(), 4),
        g(stats_.unsaturatedMaxAngleError() / kDegree, 4), g(stats_.maxIdealTension(), 4)));
    forceReport(r, ok);
  }

 protected:
  ForceControllerBase& base() override { return ctl_; }
  const ForceControllerBase& base() const override { return ctl_; }

 private:
  static ControllerSpec spec(const SimSetup& s, const WallExperiment& ex) {
    ControllerSpec c =
        forceSpec(s, ControllerType::Wall,
                  ex.forceOptions(SaturationMode::ScaleAboutBase, s.model.numCables()));
    c.wall = ex.wall;
    return c;
  }
  WallExperiment ex_;
  WallController ctl_;
  WallStatistics stats_;
  TrajectoryState now_;
  int hint_ = 0, n_angle_ = 0;
  Vec2 applied_ = Vec2::Zero();
  double depth_ = 0, angle_ = 0, sum_angle2_ = 0;
};

/// The controller named in the options (checked by checkCommon).
std::unique_ptr<SimController> makeSimController(const SimSetup& s) {
  const std::string& c = s.o.controller;
  if (c == "joint") return std::make_unique<JointSim>(s);
  if (c == "force") return std::make_unique<ForcePdSim>(s);
  if (c == "tunnel") return std::make_unique<TunnelSim>(s);
  return std::make_unique<WallSim>(s);
}

/// What a SimController adds to the session's cycles: the tunnel's task sequence, the record's
/// reference at the simulator's time and the controller's extra columns.
class SimHooks final : public SessionHooks {
 public:
  SimHooks(SimController& c, const SimSetup& s) : ctl_(c), s_(s) {
    row_.reserve(c.extraColumns().size());
  }
  void beforeUpdate(const SensorReadings& in, Controller&) noexcept override {
    ctl_.beforeUpdate(in);
  }
  void observe(const Session&, Pose& reference, std::span<double> extra) noexcept override {
    ctl_.observe(s_.sim, s_.exerciseTime(s_.sim.state().time), reference);
    row_.clear();
    ctl_.extraValues(row_);  // within the reserved capacity
    std::copy_n(row_.begin(), std::min(row_.size(), extra.size()), extra.begin());
  }

 private:
  SimController& ctl_;
  const SimSetup& s_;
  std::vector<double> row_;
};

/// The scripted hand (none, spring, push, hold; follow is a FollowingHand).
HandOptions handOptions(const SimulationOptions& a, const std::string& hand,
                        const RobotModel& model, const Pose& start) {
  HandOptions h;
  if (hand == "none" || hand == "follow") return h;
  if (!(std::isfinite(a.hand_start) && std::isfinite(a.hand_end) && a.hand_start >= 0 &&
        a.hand_end > a.hand_start))
    throw Error(fmt::format("{} {}, {} {}: need 0 <= start < end (s), finite", a.name("hand_start"),
                            a.hand_start, a.name("hand_end"), a.hand_end));
  h.start_time = a.hand_start;
  h.end_time = a.hand_end;
  if (hand == "spring") {
    h.type = HandOptions::Type::SpringDamper;
    h.target = start;  // the hand pulls back toward where the exercise began
  } else if (hand == "push") {
    if (!std::isfinite(a.hand_force))
      throw Error(fmt::format("{} {}: must be finite (N)", a.name("hand_force"), a.hand_force));
    h.type = HandOptions::Type::Push;
    h.push = Wrench::Zero(model.dof());
    h.push[0] = a.hand_force;
  } else {
    h.type = HandOptions::Type::Hold;
  }
  const std::string why = h.validate(model);
  if (!why.empty()) throw Error(fmt::format("{} {}: {}", a.name("hand"), hand, why));
  return h;
}

/// The robot with the table tilt of the options when given.
RobotModel tiltedRobot(const RobotModel& model, const SimulationOptions& a) {
  RobotSpec s = model.spec();
  if (!(std::isfinite(a.tilt) && std::abs(a.tilt) <= std::numbers::pi / 2))
    throw Error(fmt::format("{} {}: must be within [-pi/2, pi/2] (rad)", a.name("tilt"), a.tilt));
  if (!isPlanar(model.motion()))
    throw Error(fmt::format("{} {}: robot {} is not planar (no table to tilt)", a.name("tilt"),
                            a.tilt, model.name()));
  s.plane_tilt = a.tilt;
  return RobotModel(std::move(s));
}

/// Checks the settings every controller shares, before anything is built.
void checkCommon(const RobotModel& model, const Trajectory& traj, const std::string& name,
                 const SimulationOptions& a, const std::string& hand) {
  if (traj.motion() != model.motion())
    throw Error(fmt::format("{} {}: a {} trajectory, but robot {} moves as {}", a.name("exercise"),
                            name, fileName(traj.motion()), model.name(), fileName(model.motion())));
  const auto& known = kControllers;
  if (std::find(known.begin(), known.end(), a.controller) == known.end())
    throw Error(fmt::format("{} {}: unknown (joint, force, tunnel, wall)", a.name("controller"),
                            a.controller));
  if (!std::isnan(a.max_error) && !(std::isfinite(a.max_error) && a.max_error > 0))
    throw Error(fmt::format("{} {}: must be > 0 (m)", a.name("max_error"), a.max_error));
  if (!(std::isfinite(a.max_angle_error) && a.max_angle_error > 0))
    throw Error(
        fmt::format("{} {}: must be > 0 (rad)", a.name("max_angle_error"), a.max_angle_error));
  if (a.check) {  // at once, not after a run of faults (docs/simulate.md "Verdicts")
    const ExerciseCheck chk = checkExercise(model, traj);
    if (!chk.ok())
      throw Error(
          fmt::format("{} {}: robot {} cannot follow it: it {} ({} runs it anyway)",
                      a.name("exercise"), name, model.name(), chk.failure(),
                      a.spelling == SettingSpelling::CommandLine ? "--no-check" : "check=False"));
  }
  if (!(std::isfinite(a.physics_rate) && a.physics_rate > 0))
    throw Error(fmt::format("{} {}: must be > 0 (Hz)", a.name("physics_rate"), a.physics_rate));
  if (!(std::isfinite(a.control_rate) && a.control_rate > 0 && a.control_rate <= a.physics_rate))
    throw Error(fmt::format("{} {}: must be > 0 and at most {} (Hz)", a.name("control_rate"),
                            a.control_rate, a.name("physics_rate")));
  if (!(std::isfinite(a.duration) && a.duration >= 0))
    throw Error(fmt::format("{} {}: must be >= 0 (s; 0: the whole exercise)", a.name("duration"),
                            a.duration));
  if (a.repeat < 1) throw Error(fmt::format("{} {}: must be >= 1", a.name("repeat"), a.repeat));
  if (a.repeat > 1) {
    const int nt = translationDof(model.motion());
    const double gap =
        (traj.poses().col(0).head(nt) - traj.poses().col(traj.size() - 1).head(nt)).norm();
    if (gap > 1e-3)
      throw Error(fmt::format(
          "{} {}: exercise {} ends {} mm from its start; repeating needs a closed exercise",
          a.name("repeat"), a.repeat, name, g(gap * 1e3, 4)));
  }
  const bool known_hand =
      hand == "none" || hand == "spring" || hand == "push" || hand == "hold" || hand == "follow";
  if (!known_hand)
    throw Error(
        fmt::format("{} {}: unknown (none, spring, push, hold, follow)", a.name("hand"), hand));
  if (hand == "follow" && !(std::isfinite(a.hand_stiffness) && a.hand_stiffness >= 0 &&
                            std::isfinite(a.hand_damping) && a.hand_damping >= 0))
    throw Error(fmt::format("{} {}, {} {}: must be finite and >= 0", a.name("hand_stiffness"),
                            a.hand_stiffness, a.name("hand_damping"), a.hand_damping));
  if (a.drive != "torque" && a.drive != "voltage")
    throw Error(fmt::format("{} {}: unknown (torque, voltage)", a.name("drive"), a.drive));
  if (a.track_blocks && model.numBlocks() == 0)
    throw Error(
        fmt::format("{}: robot {} has no moving blocks", a.name("track_blocks"), model.name()));
  if (!a.track_blocks && a.blocks.size() && a.blocks.size() != model.numBlocks())
    throw Error(fmt::format("{}: robot {} has {} moving blocks, got {} numbers", a.name("blocks"),
                            model.name(), model.numBlocks(), a.blocks.size()));
}

/// The plant: plantOptions with the physics rate, the voltage drives, the damping settings.
SimulatorOptions plant(const RobotModel& model, const SimulationOptions& a) {
  SimulatorOptions so;
  so.time_step = 1.0 / a.physics_rate;
  if (a.drive == "voltage") {
    if (a.controller != "joint")
      throw Error(fmt::format("{} voltage: only for {} joint (got {})", a.name("drive"),
                              a.name("controller"), a.controller));
    so.dc_motor.supply_voltage = a.supply;
    so.dc_motor.bridge_drop = a.bridge_drop;
    if (const std::string bad = so.dc_motor.validate(); !bad.empty())
      throw Error(fmt::format("{}, {}: {}", a.name("supply"), a.name("bridge_drop"), bad));
    if (!(a.current_limit > 0 && std::isfinite(a.current_limit)))
      throw Error(fmt::format("{} {}: must be > 0 (A)", a.name("current_limit"), a.current_limit));
    if (a.pwm_bits < 0 || a.pwm_bits > 16)
      throw Error(
          fmt::format("{} {}: must be in [0, 16] (0: continuous)", a.name("pwm_bits"), a.pwm_bits));
  }
  // One plant whoever controls it (plantOptions: the closed-loop experiments' 40 ms of cable
  // damping where the physics step allows it, a viscous winch friction of 1e-4).
  so = plantOptions(model, so);
  if (!std::isnan(a.cable_damping)) {
    if (!(std::isfinite(a.cable_damping) && a.cable_damping >= 0))
      throw Error(fmt::format("{} {}: must be finite and >= 0 (s)", a.name("cable_damping"),
                              a.cable_damping));
    so.cable_damping_time = a.cable_damping;
  }
  if (!std::isnan(a.friction)) {
    if (!(std::isfinite(a.friction) && a.friction >= 0))
      throw Error(fmt::format("{} {}: must be finite and >= 0 (N m s/rad)", a.name("friction"),
                              a.friction));
    so.viscous_friction = a.friction;
  }
  return so;
}

SimulationResult run(const RobotModel& model, const Trajectory& traj, const std::string& name,
                     const SimulationOptions& a) {
  const std::string hand = !a.hand.empty() ? a.hand : a.controller == "wall" ? "follow" : "none";
  checkCommon(model, traj, name, a, hand);
  std::unique_ptr<DriveMap> drives;
  try {
    drives = std::make_unique<DriveMap>(model);
  } catch (const Error& e) {
    throw Error(fmt::format("robot {} has no usable winch data for the simulator: {}", model.name(),
                            e.what()));
  }
  const SimulatorOptions so = plant(model, a);
  Simulator sim(model, so);
  RunOptions ro;
  ro.control_period = 1.0 / a.control_rate;
  if (const std::string bad = ro.validate(so.time_step); !bad.empty())
    throw Error(
        fmt::format("{}, {}: the control period must be a whole number of physics steps ({})",
                    a.name("control_rate"), a.name("physics_rate"), bad));

  TrajectoryState ref;
  traj.evaluate(traj.startTime(), ref);
  const double T = traj.duration();
  SimSetup setup{a,
                 model,
                 traj,
                 name,
                 *drives,
                 sim,
                 a.track_blocks    ? trackingBlocks(model, ref.pose)
                 : a.blocks.size() ? a.blocks
                                   : model.homeBlocks(),
                 a.track_blocks,
                 ro.control_period,
                 model.planeTilt(),
                 T};
  std::unique_ptr<SimController> ctl = makeSimController(setup);
  sim.reset(ref.pose, ctl->initialTensions(ref.pose), setup.blocks);
  const double duration = a.duration > 0 ? a.duration : ctl->defaultDuration(T, a.repeat);

  // The plant (RunnerBackend: sample, hold the command for the period, the scripted hand at every
  // physics step; `follow` adds the subject's spring-damper toward the exercise's moving pose)
  // and the Session: read, the controller, write, advance, record. No tension clamp: the
  // controllers' own saturation is what the runs study (scaling none exceeds f_max on purpose).
  FollowingHand subject(traj, a.hand_stiffness, a.hand_damping, a.repeat > 1 ? T : 0.0);
  RunnerBackend backend(sim, ro, SensorOptions{}, handOptions(a, hand, model, ref.pose),
                        hand == "follow" ? &subject : nullptr);
  SessionOptions session_options;
  session_options.duration = duration;
  session_options.limits = TensionLimitMode::None;
  session_options.extra_columns = ctl->extraColumns();
  SimHooks hooks(*ctl, setup);
  Session session(model, *drives, backend, ctl->controller(), session_options, &hooks);
  const auto wall0 = std::chrono::steady_clock::now();
  session.run();

  SimulationResult r;
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.robot = model.name();
  r.exercise = name;
  r.controller = a.controller;
  r.hand = hand;
  r.plane_tilt = model.planeTilt();
  r.cable_damping_time = so.cable_damping_time;
  r.viscous_friction = so.viscous_friction;
  r.duration = duration;
  r.simulated_time = sim.state().time;
  r.physics_steps = backend.runner().physicsSteps();
  r.control_cycles = session.counters().cycles;
  r.status = backend.status();
  r.record = session.record();
  r.extra_columns = ctl->extraColumns();
  // The measures over the record (session/measures.hpp).
  r.tracking = trackingErrors(model.motion(), r.record);
  r.tension = tensionExtrema(r.record);
  r.block_angle = blockGuideAngle(model, r.record);
  // ISO 9283 poses: the controller's, or the exercise's rest points at every cycle.
  std::vector<PoseVisit> events = ctl->events();
  if (!ctl->schedulesMeasures())
    for (const PoseVisit& v : restPointVisits(traj, a.repeat, ro.control_period, r.record.rows()))
      events.push_back(v);
  r.pose_measures = poseMeasures(model.motion(), r.record, events);
  Report rep;
  ctl->report(rep, r.controller_ok);
  r.figures = std::move(rep.figures);
  r.summary = std::move(rep.lines);
  r.spec = ctl->controller().spec();
  r.counters = ctl->controller().counters();
  ctl->tunnelTargets(r);
  RunLimits limits;
  const int ntr = translationDof(model.motion());
  limits.max_position_error =
      !std::isnan(a.max_error) ? a.max_error
      : ctl->tracksReference()
          ? 0.05
          : (model.workspaceMax().head(ntr) - model.workspaceMin().head(ntr)).norm();
  limits.max_orientation_error = a.max_angle_error;
  limits.f_max = ctl->tensionLimits();
  r.verdict = judgeRun(model, r.record, limits);
  r.ok = r.status == SimulatorStatus::Ok && r.controller_ok && r.verdict.ok();
  return r;
}

}  // namespace

std::string SimulationOptions::name(std::string_view key) const {
  if (spelling == SettingSpelling::Keyword) return std::string(key);
  if (key == "tunnel_time") return "--time";
  if (key == "track_blocks") return "--blocks track";
  if (key == "check") return "--no-check";
  std::string s = "--";
  for (char c : key) s += c == '_' ? '-' : c;
  return s;
}

std::string defaultSimulationExercise(const std::string& controller) {
  if (controller == "tunnel") return "polygon_sophia3";
  if (controller == "wall") return "wall_5_7";
  return "";
}

Trajectory loadSimulationExercise(const std::string& name) {
  if (name == "wall_5_7") return WallExperiment{}.path();
  return loadTrajectory(name);
}

SimulationResult simulateExercise(const RobotModel& robot, const Trajectory& exercise,
                                  const std::string& name, const SimulationOptions& options) {
  if (std::isnan(options.tilt)) return run(robot, exercise, name, options);
  const RobotModel tilted = tiltedRobot(robot, options);
  return run(tilted, exercise, name, options);
}

}  // namespace cablekit
