// The controllers of cablekit simulate (docs/simulate.md): joint (feed-forward + PID per motor),
// force (operational PD in torque mode), tunnel (elliptical force tunnel, thesis 5.6.4) and wall
// (virtual wall, thesis 5.7). Each builds its library objects from the shared set-up, runs one
// control cycle without allocating, and reports its own figures.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/control/controllers.hpp"
#include "cablekit/control/ellipse.hpp"
#include "cablekit/control/force_control.hpp"
#include "cablekit/control/force_field.hpp"
#include "cablekit/control/joint_pid.hpp"
#include "cablekit/control/pose_estimator.hpp"
#include "cablekit/control/wall_experiment.hpp"
#include "cablekit/dynamics/hand.hpp"
#include "cablekit/dynamics/platform.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/error.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "cablekit_json/results.hpp"
#include "format.hpp"
#include "plot.hpp"
#include "simulate.hpp"

namespace cablekit::cli {

std::string defaultExercise(const std::string& controller) {
  if (controller == "tunnel") return "polygon_sophia3";
  if (controller == "wall") return "wall_5_7";
  return "";
}

std::string runTitle(const RobotModel& model, const std::string& exercise,
                     const std::string& what) {
  return fmt::format("{}, {}: {}", model.name(), exercise, what);
}

Trajectory builtinControllerExercise(const std::string& name) {
  if (name == "wall_5_7") return WallExperiment{}.path();
  return {};
}

namespace {

/// Lag of the tensions in the pose estimate of the force controllers: --tension-lag, or 0.03 s for
/// the stiff 5.7 wall (loop gain k L / EA ~ 2.5 on Sophia-3) and none for the soft tunnel and the
/// undamped PD, which are better without the lag's phase (docs/control.md).
double tensionLag(const SimSetup& s) {
  const double lag = s.args.tension_lag;
  if (std::isnan(lag)) return s.args.controller == "wall" ? 0.03 : 0.0;
  if (!(std::isfinite(lag) && lag >= 0))
    throw Error(fmt::format("--tension-lag {}: must be >= 0 (s)", lag));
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

/// The moving blocks' lines of the report (their counter's JSON is toJson(spec, counters)).
void blockReport(const SimSetup& s, const ControllerCounters& c, Report& r) {
  r.json["blocks"] = s.track_blocks ? "track" : "fixed";
  if (!s.track_blocks) return;
  r.lines.push_back(fmt::format(
      "moving blocks: tracking the end-effector (3.24); set-points at a guide end in {} cycles",
      c.block_at_limit));
}

/// The goal of following the exercise from the start of the run (wrapped with --repeat).
ControllerGoal exerciseGoal(const SimSetup& s) {
  ControllerGoal g;
  g.kind = ControllerGoal::Kind::Trajectory;
  g.trajectory = &s.exercise;
  g.start = 0.0;
  g.cycle_time = s.args.repeat > 1 ? s.cycle_time : 0.0;
  return g;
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
      throw Error(fmt::format("--exercise {}: {}", s_.exercise_name, e.what()));
    }
  }
  Controller& controller() override { return ctl_; }
  void observe(const Simulator&, double t, Pose& reference) noexcept override {
    s_.exercise.evaluate(t, now_, obs_hint_);
    reference = now_.pose;
    if (ctl_.command().at_floor > 0) ++floor_cycles_;
  }
  void report(Report& r, bool& ok) const override {
    const SimulateArgs& a = s_.args;
    const ControllerCounters& c = ctl_.counters();
    r.json["tension_floor_cycles"] = floor_cycles_;
    r.json["feed_forward"] = a.feed_forward;
    r.json["bandwidth"] = a.bandwidth;
    r.json.update(toJson(ctl_.spec(), c));
    r.json["drive"] = a.drive;
    r.lines.push_back(
        fmt::format("joint controller: {} feed-forward, bandwidth {} rad/s, {} drives",
                    a.feed_forward, num(a.bandwidth), a.drive));
    if (a.drive == "voltage") {
      r.json["peak_duty"] = ctl_.peakDuty();
      r.lines.push_back(fmt::format(
          "voltage drives: supply {} V, bridge drop {} V, {} A, PWM {} bits; largest duty {}",
          num(a.supply), num(a.bridge_drop), num(a.current_limit), a.pwm_bits,
          num(ctl_.peakDuty(), 3)));
    }
    blockReport(s_, c, r);
    r.lines.push_back(fmt::format(
        "saturated control cycles {}; at the tension floor {}; controller faults {}{}", c.saturated,
        floor_cycles_, c.faults, c.faults > 0 ? fmt::format(" (first: {})", c.first_fault) : ""));
    ok = c.faults == 0;
  }

 private:
  static ControllerSpec spec(const SimSetup& s) {
    const SimulateArgs& a = s.args;
    if (!(std::isfinite(a.bandwidth) && a.bandwidth > 0))
      throw Error(fmt::format("--bandwidth {}: must be > 0 (rad/s)", a.bandwidth));
    if (!(a.torque_limit > 0))
      throw Error(fmt::format("--torque-limit {}: must be > 0 (N m)", a.torque_limit));
    ControllerSpec c = baseSpec(s, ControllerType::Joint);
    c.feed_forward = a.feed_forward == "none"     ? FeedForward::None
                     : a.feed_forward == "static" ? FeedForward::Static
                                                  : FeedForward::Dynamic;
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

SaturationMode parseScaling(const std::string& s) {
  for (SaturationMode m : {SaturationMode::None, SaturationMode::Clamp, SaturationMode::Scale,
                           SaturationMode::ScaleAboutBase})
    if (s == toString(m)) return m;
  throw Error(fmt::format("--scaling {}: unknown mode (none, clamp, scale, scale_about_base)", s));
}

bool parseOnOff(const std::string& s, const std::string& option) {
  if (s == "on") return true;
  if (s == "off") return false;
  throw Error(fmt::format("{} {}: must be on or off", option, s));
}

/// The force controllers' spec: tension distribution options from the command line (checked and
/// named by option), the pose estimator's tension lag, the blocks.
ControllerSpec forceSpec(const SimSetup& s, ControllerType type, ForceControlOptions o) {
  const SimulateArgs& a = s.args;
  if (s.model.motion() != MotionPattern::PlanarPoint && type != ControllerType::Force)
    throw Error(fmt::format(
        "--controller {}: robot {} moves as {}; the force tunnel and the wall are planar "
        "fields for a point end-effector driven by torque-mode drives (planar_point, "
        "Sophia-3)",
        a.controller, s.model.name(), fileName(s.model.motion())));
  o.saturation = parseScaling(a.scaling);
  o.gravity_compensation = parseOnOff(a.gravity_compensation, "--gravity-compensation");
  const int n = s.model.numCables();
  if (!std::isnan(a.f_min)) {
    if (!(std::isfinite(a.f_min) && a.f_min >= 0))
      throw Error(fmt::format("--f-min {}: must be finite and >= 0 (N)", a.f_min));
    o.f_min = CableVector::Constant(n, a.f_min);
  }
  if (!std::isnan(a.f_max)) {
    const double lo = o.f_min.size() ? o.f_min.maxCoeff() : 0.0;
    if (!(std::isfinite(a.f_max) && a.f_max > lo))
      throw Error(fmt::format("--f-max {}: must be finite and > f_min (N)", a.f_max));
    o.f_max = CableVector::Constant(n, a.f_max);
  }
  for (int i = 0; i < n; ++i) {
    const double lo = o.f_min.size() ? o.f_min[i] : s.model.cable(i).f_min;
    const double hi = o.f_max.size() ? o.f_max[i] : s.model.cable(i).f_max;
    if (!(hi > lo))
      throw Error(fmt::format("--f-min, --f-max: cable {} needs f_max > f_min, got [{}, {}] N",
                              s.model.cable(i).name, lo, hi));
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
  /// The library controller.
  virtual ForceControllerBase& base() = 0;
  virtual const ForceControllerBase& base() const = 0;
  /// The force the cables exert on the hand as the hand feels it: A f plus the in-plane weight
  /// (thesis (5.46): F_w = F + F_par), at the simulator's state.
  Vec2 appliedForce(const Simulator& sim) const {
    Wrench g;
    gravityCompensation(s_.model, sim.state().pose, s_.tilt, g);
    const Wrench& A = sim.outputs().cable_wrench;
    return {A[0] - g[0], A[1] - g[1]};
  }
  CableVector tensionLimits() const override { return base().distribution().fMax(); }
  void forceReport(Report& r, bool& ok) const {
    const ForceController& fc = base().distribution();
    const ForceControlOptions& o = fc.options();
    const ControllerCounters& c = base().counters();
    blockReport(s_, c, r);
    r.json["scaling"] = toString(o.saturation);
    r.json["gravity_compensation"] = o.gravity_compensation;
    r.json["f_min"] = fc.fMin().minCoeff();
    r.json["f_max"] = fc.fMax().maxCoeff();
    r.json.update(toJson(base().spec(), c));
    r.lines.push_back(
        fmt::format("tension distribution: scaling {}, gravity compensation {}, f in [{}, {}] N",
                    toString(o.saturation), o.gravity_compensation ? "on" : "off",
                    num(fc.fMin().minCoeff()), num(fc.fMax().maxCoeff())));
    r.lines.push_back(fmt::format(
        "saturated control cycles {} (scaled {}, clamped {}, above f_max {}); stale poses {}; "
        "controller faults {}{}",
        c.saturated, c.scaled, c.clamped, c.exceeded, c.stale_pose, c.faults,
        c.faults > 0 ? fmt::format(" (first: {})", c.first_fault) : ""));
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
    r.json["stiffness"] = c.stiffness;
    r.json["damping"] = c.damping;
    r.lines.push_back(fmt::format("force controller: PD toward the reference, {} N/m, {} N s/m",
                                  num(c.stiffness), num(c.damping)));
    forceReport(r, ok);
  }

 protected:
  ForceControllerBase& base() override { return ctl_; }
  const ForceControllerBase& base() const override { return ctl_; }

 private:
  static ControllerSpec spec(const SimSetup& s) {
    const SimulateArgs& a = s.args;
    ControllerSpec c = forceSpec(s, ControllerType::Force, {});
    if (!(std::isfinite(a.stiffness) && a.stiffness >= 0))
      throw Error(fmt::format("--stiffness {}: must be finite and >= 0 (N/m)", a.stiffness));
    // Default no damping term: the velocity comes from the motor angles, across the cable springs
    // from the platform (non-collocated), and a D term destabilises the cable-drum mode (measured:
    // 20 N s/m on Sophia-3 diverges); the cables' and winches' own damping dissipates.
    const double kd = std::isnan(a.damping) ? 0.0 : a.damping;
    if (!(std::isfinite(kd) && kd >= 0))
      throw Error(fmt::format("--damping {}: must be finite and >= 0 (N s/m)", a.damping));
    if (!(std::isfinite(a.velocity_filter) && a.velocity_filter > 0))
      throw Error(fmt::format("--velocity-filter {}: must be > 0 (Hz)", a.velocity_filter));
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

Vec2 readPoint(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseList(text, option);
  if (v.size() != 2)
    throw Error(fmt::format("{} {}: needs x,y (mm), got {} numbers", option, text, v.size()));
  return {v[0] * 1e-3, v[1] * 1e-3};
}

/// The tunnel's stiffness, or the wall's, from --wall-stiffness (N/mm) or the default (N/m).
double wallStiffness(const SimulateArgs& a, double fallback) {
  if (std::isnan(a.wall_stiffness)) return fallback;
  if (!(std::isfinite(a.wall_stiffness) && a.wall_stiffness >= 0))
    throw Error(
        fmt::format("--wall-stiffness {}: must be finite and >= 0 (N/mm)", a.wall_stiffness));
  return a.wall_stiffness * 1e3;
}

class TunnelSim final : public ForceSim {
 public:
  bool tracksReference() const override { return false; }
  explicit TunnelSim(const SimSetup& s) : ForceSim(s), ctl_(s.model, s.drives, spec(s)) {
    const SimulateArgs& a = s.args;
    if (!a.start_mm.empty()) start_ = readPoint(a.start_mm, "--start"), has_start_ = true;
    if (!a.target_mm.empty()) {
      targets_.push_back(readPoint(a.target_mm, "--target"));
    } else {
      // The exercise's rest points after its start (polygon_sophia3: the vertices, then home).
      for (const Pose& p : restTargets(s.exercise)) targets_.push_back({p[0], p[1]});
      if (targets_.empty())
        throw Error(fmt::format("--exercise {}: has no rest point to reach; give --target",
                                s.exercise_name));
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
    const auto done = static_cast<int>(task_end_distance_.size());
    r.json["tunnel"] = {{"wall_stiffness", p.wall_stiffness},
                        {"time", p.time},
                        {"delay1", p.delay1},
                        {"delay2", p.delay2},
                        {"r", p.r},
                        {"tasks", targets_.size()},
                        {"tasks_completed", done},
                        {"max_outside", max_outside_},
                        {"final_outside", outside_},
                        {"final_target_distance",
                         (last_p_ - targets_[static_cast<size_t>(std::max(task_, 0))]).norm()},
                        {"time_outside", time_outside_},
                        {"max_field_force", max_force_},
                        {"max_target_distance", maxEnd},
                        {"mean_target_distance", done ? sumEnd / done : 0.0},
                        {"task_end_distances", task_end_distance_}};
    r.lines.push_back(fmt::format(
        "tunnel: wall {} N/mm, time {} s, delay1 {} s, delay2 {} s, r {} mm; {} of {} tasks "
        "completed",
        num(p.wall_stiffness * 1e-3), num(p.time), num(p.delay1), num(p.delay2), num(p.r * 1e3),
        done, targets_.size()));
    r.lines.push_back(fmt::format(
        "outside the tunnel: max {} mm, {} s in all; largest field force {} N; distance to the "
        "target at the task's end: max {} mm, mean {} mm",
        num(max_outside_ * 1e3, 4), num(time_outside_, 4), num(max_force_, 4), num(maxEnd * 1e3, 4),
        num(done ? sumEnd / done * 1e3 : 0.0, 4)));
    forceReport(r, ok);
  }
  std::vector<std::string> plots(const std::string& stem, const std::vector<double>& t,
                                 const std::vector<Pose>& simulated,
                                 const std::vector<double>& extra) const override {
    LineSeries out{"outside the tunnel", {}, {}, "lines"}, F{"field force", {}, {}, "lines"};
    for (size_t k = 0; k < t.size(); ++k) {
      out.x.push_back(t[k]), out.y.push_back(extra[k * 5 + 2] * 1e3);
      F.x.push_back(t[k]), F.y.push_back(std::hypot(extra[k * 5 + 3], extra[k * 5 + 4]));
    }
    LinePlotOptions o;
    o.title = runTitle(s_.model, s_.exercise_name, "distance outside the tunnel");
    o.xlabel = "t [s]";
    o.ylabel = "d [mm]";
    linePlot({out}, stem + "_tunnel", o);
    o.title = runTitle(s_.model, s_.exercise_name, "tunnel force on the hand");
    o.ylabel = "|F| [N]";
    linePlot({F}, stem + "_force", o);
    // The tunnel of each task, as it starts where the end-effector is when the task begins: the
    // start and end circles of radius r and their common tangents; the targets; the path.
    const double r = ctl_.tunnel().parameters().r, nan = std::nan("");
    PathSeries tube{fmt::format("tunnel (r = {} mm)", num(r * 1e3)), {}, "dashed"};
    PathSeries goal{"targets", {}, "points"}, path{"end-effector (simulated)", {}, "lines"};
    for (const Pose& x : simulated) path.p.push_back({x[0], x[1], 0});
    int task = -1;
    for (size_t k = 0; k < t.size(); ++k) {
      const int now = static_cast<int>(extra[k * 5]);
      if (now == task || now < 0 || now >= static_cast<int>(targets_.size())) continue;
      task = now;
      const Vec2 a = task == 0 && has_start_ ? start_ : Vec2(simulated[k][0], simulated[k][1]);
      const Vec2 b = targets_[static_cast<size_t>(task)];
      goal.p.push_back({b.x(), b.y(), 0});
      for (const Vec2& c : {a, b}) {
        for (int i = 0; i <= 72; ++i) {
          const double phi = 2 * std::numbers::pi * i / 72;
          tube.p.push_back({c.x() + r * std::cos(phi), c.y() + r * std::sin(phi), 0});
        }
        tube.p.push_back({nan, nan, nan});
      }
      if ((b - a).norm() > 0) {
        const Vec2 u = (b - a).normalized(), n(-u.y(), u.x());
        for (double side : {-1.0, 1.0}) {
          const Vec2 p = a + side * r * n, q = b + side * r * n;
          tube.p.insert(tube.p.end(), {{p.x(), p.y(), 0}, {q.x(), q.y(), 0}, {nan, nan, nan}});
        }
      }
    }
    o.title = runTitle(s_.model, s_.exercise_name, "path, tunnels and targets");
    pathPlot({tube, goal, path}, 2, {"x", "y", "z"}, stem + "_tunnel_path", o);
    return {stem + "_tunnel.png", stem + "_tunnel.svg",      stem + "_force.png",
            stem + "_force.svg",  stem + "_tunnel_path.png", stem + "_tunnel_path.svg"};
  }

 protected:
  ForceControllerBase& base() override { return ctl_; }
  const ForceControllerBase& base() const override { return ctl_; }

 private:
  /// The goal of reaching target q, from --start when given.
  ControllerGoal targetGoal(const Vec2& q, bool fromStart) const noexcept {
    ControllerGoal g;
    g.kind = ControllerGoal::Kind::Target;
    g.target.resize(2);
    g.target << q.x(), q.y();
    if (fromStart) {
      g.origin.resize(2);
      g.origin << start_.x(), start_.y();
    }
    return g;
  }
  static ControllerSpec spec(const SimSetup& s) {
    ControllerSpec c = forceSpec(s, ControllerType::Tunnel, {});
    c.tunnel = parameters(s.args);
    return c;
  }
  static ForceTunnelParameters parameters(const SimulateArgs& a) {
    ForceTunnelParameters p;
    p.wall_stiffness = wallStiffness(a, p.wall_stiffness);
    p.time = a.tunnel_time, p.delay1 = a.delay1, p.delay2 = a.delay2, p.r = a.radius_mm * 1e-3;
    if (!(std::isfinite(p.time) && p.time > 0))
      throw Error(fmt::format("--time {}: must be > 0 (s)", a.tunnel_time));
    if (!(std::isfinite(p.delay1) && p.delay1 > 0 && p.delay1 <= p.time))
      throw Error(fmt::format("--delay1 {}: must satisfy 0 < delay1 <= --time {} (s)", a.delay1,
                              a.tunnel_time));
    if (!(std::isfinite(p.delay2) && p.delay2 >= 0 && p.delay2 < p.time))
      throw Error(fmt::format("--delay2 {}: must satisfy 0 <= delay2 < --time {} (s)", a.delay2,
                              a.tunnel_time));
    if (!(std::isfinite(p.r) && p.r > 0))
      throw Error(fmt::format("--radius {}: must be > 0 (mm)", a.radius_mm));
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

WallExperiment wallExperiment(const SimulateArgs& a) {
  WallExperiment ex;
  ex.wall.stiffness = wallStiffness(a, ex.wall.stiffness);
  if (!std::isfinite(a.wall_angle_deg))
    throw Error(fmt::format("--wall-angle {}: must be finite (deg)", a.wall_angle_deg));
  ex.wall.angle = a.wall_angle_deg * kDeg;
  return ex;
}

class WallSim final : public ForceSim {
 public:
  bool tracksReference() const override { return false; }
  explicit WallSim(const SimSetup& s)
      : ForceSim(s),
        ex_(wallExperiment(s.args)),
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
    angle_ = F.norm() > kMinForce ? angleBetween(F, applied_) : 0.0;
    if (depth_ > 0) {
      sum_angle2_ += F.norm() > kMinForce ? angle_ * angle_ : 0.0;
      n_angle_ += F.norm() > kMinForce ? 1 : 0;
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
    r.json["wall"] = {{"stiffness", k},
                      {"angle", ex_.wall.angle},
                      {"max_depth", stats_.maxDepth()},
                      {"final_depth", depth_},
                      {"rendered_stiffness", stats_.renderedStiffness()},
                      {"max_ideal_tension", stats_.maxIdealTension()},
                      {"compared_cycles", stats_.wallSamples()},
                      {"saturated_compared_cycles", stats_.saturatedSamples()},
                      {"angle_error_rms", rms},
                      {"saturated_mean_angle_error", stats_.saturatedMeanAngleError()},
                      {"saturated_max_angle_error", stats_.saturatedMaxAngleError()},
                      {"unsaturated_max_angle_error", stats_.unsaturatedMaxAngleError()},
                      {"saturated_force_ratio", stats_.saturatedMeanRatio()}};
    r.lines.push_back(fmt::format(
        "wall: k {} N/mm, boundary at {} deg; deepest {} mm, at the end {} mm, rendered stiffness "
        "at the deepest {} N/mm",
        num(k * 1e-3), num(ex_.wall.angle / kDeg), num(stats_.maxDepth() * 1e3, 4),
        num(depth_ * 1e3, 4), num(stats_.renderedStiffness() * 1e-3, 4)));
    r.lines.push_back(fmt::format(
        "force direction error (|F_id| > {} N, {} cycles): RMS {} deg; saturated ({} cycles): "
        "mean {} deg, max {} deg, |F|/|F_id| {}; unsaturated max {} deg; largest ideal tension "
        "{} N",
        num(kMinForce), stats_.wallSamples(), num(rms / kDeg, 4), stats_.saturatedSamples(),
        num(stats_.saturatedMeanAngleError() / kDeg, 4),
        num(stats_.saturatedMaxAngleError() / kDeg, 4), num(stats_.saturatedMeanRatio(), 4),
        num(stats_.unsaturatedMaxAngleError() / kDeg, 4), num(stats_.maxIdealTension(), 4)));
    forceReport(r, ok);
  }
  std::vector<std::string> plots(const std::string& stem, const std::vector<double>& t,
                                 const std::vector<Pose>& simulated,
                                 const std::vector<double>& extra) const override {
    // Path with the wall's boundary line, over the span of the path.
    PathSeries path{"reference path", {}, "dashed"}, sim{"end-effector (simulated)", {}, "lines"};
    PathSeries line{"wall boundary", {}, "lines"};
    LineSeries err{"angle(F) - angle(F_{id})", {}, {}, "lines"};
    LineSeries fid{"|F_{id}| (wall)", {}, {}, "dashed"}, fa{"|F| (applied)", {}, {}, "lines"};
    const size_t m = 8;
    for (size_t k = 0; k < t.size(); ++k) {
      // Below kMinForce the ideal force has no direction: a gap, not a zero error.
      const double ideal = std::hypot(extra[k * m + 1], extra[k * m + 2]);
      err.x.push_back(t[k]),
          err.y.push_back(ideal > kMinForce ? extra[k * m + 5] / kDeg : std::nan(""));
      fid.x.push_back(t[k]), fid.y.push_back(ideal);
      fa.x.push_back(t[k]), fa.y.push_back(std::hypot(extra[k * m + 3], extra[k * m + 4]));
    }
    for (int k = 0; k < s_.exercise.size(); ++k)
      path.p.push_back({s_.exercise.poses()(0, k), s_.exercise.poses()(1, k), 0});
    for (const Pose& x : simulated) sim.p.push_back({x[0], x[1], 0});
    const Vec2 dir(std::cos(ex_.wall.angle), std::sin(ex_.wall.angle));
    for (double s : {-0.06, 0.06})
      line.p.push_back({ex_.wall.point.x() + s * dir.x(), ex_.wall.point.y() + s * dir.y(), 0});
    LinePlotOptions o;
    o.title = runTitle(s_.model, s_.exercise_name,
                       fmt::format("path and virtual wall at {} deg", num(ex_.wall.angle / kDeg)));
    pathPlot({path, sim, line}, 2, {"x", "y", "z"}, stem + "_wall", o);
    o.title = enhancedLiteral(
        runTitle(s_.model, s_.exercise_name, "direction error of the applied force"));
    o.xlabel = "t [s]";
    o.ylabel = "error [deg]";
    o.enhanced = true;
    linePlot({err}, stem + "_force_angle", o);
    o.title =
        enhancedLiteral(runTitle(s_.model, s_.exercise_name, "wall force: requested and applied"));
    o.ylabel = "|F| [N]";
    linePlot({fid, fa}, stem + "_force", o);
    return {stem + "_wall.png",        stem + "_wall.svg",  stem + "_force_angle.png",
            stem + "_force_angle.svg", stem + "_force.png", stem + "_force.svg"};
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
  static constexpr double kMinForce = 20.0;  // N: smaller wall forces have no reliable direction
  WallExperiment ex_;
  WallController ctl_;
  WallStatistics stats_;
  TrajectoryState now_;
  int hint_ = 0, n_angle_ = 0;
  Vec2 applied_ = Vec2::Zero();
  double depth_ = 0, angle_ = 0, sum_angle2_ = 0;
};

}  // namespace

std::unique_ptr<SimController> makeController(const SimSetup& s) {
  const std::string& c = s.args.controller;
  if (c == "joint") return std::make_unique<JointSim>(s);
  if (c == "force") return std::make_unique<ForcePdSim>(s);
  if (c == "tunnel") return std::make_unique<TunnelSim>(s);
  if (c == "wall") return std::make_unique<WallSim>(s);
  throw Error("--controller " + c + ": unknown (joint, force, tunnel, wall)");
}

}  // namespace cablekit::cli
