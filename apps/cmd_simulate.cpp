// cablekit simulate: an exercise followed by a controller on the simulated robot (issue 5, "The
// virtual device", "Measures"; docs/simulate.md), a client of the library's Session: the command
// builds the plant (RunnerBackend), the controller and the hand from its options, runs the
// session, and prints the library's measures over the session record (Ennaiem Table 4 tracking
// errors, ISO 9283 AP/RP and CUBE^2 eq. (12) at the exercise's rest points) as text or JSON, the
// record as CSV, and plots. Each controller (joint, force, tunnel, wall) is a SimController of
// simulate_controllers.cpp.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cablekit/control/drives.hpp"
#include "cablekit/dynamics/hand.hpp"
#include "cablekit/dynamics/measures.hpp"
#include "cablekit/dynamics/run.hpp"
#include "cablekit/dynamics/sensors.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/measures.hpp"
#include "cablekit/session/runner_backend.hpp"
#include "cablekit/session/session.hpp"
#include "cablekit/statics/exercise_check.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "cablekit/trajectory/trajectory.hpp"
#include "cablekit_json/results.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "drawing.hpp"
#include "format.hpp"
#include "plot.hpp"
#include "simulate.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

/// The session record's columns the plots draw.
struct Record {
  std::vector<double> t;
  std::vector<Pose> reference, simulated;
  std::vector<double> tension;  // cycles x cables, row-major
  std::vector<double> extra;    // cycles x extra columns, row-major
};

Record plotData(const SessionRecord& r) {
  Record p;
  const RecordChannel &t = *r.channel("t"), &ref = *r.channel("reference"),
                      &sim = *r.channel("simulated"), &f = *r.channel("tension"),
                      &extra = *r.channel("extra");
  for (long k = 0; k < r.rows(); ++k) {
    p.t.push_back(r.at(k, t, 0));
    p.reference.push_back(r.pose(k, ref));
    p.simulated.push_back(r.pose(k, sim));
    for (int i = 0; i < f.width(); ++i) p.tension.push_back(r.at(k, f, i));
    for (int i = 0; i < extra.width(); ++i) p.extra.push_back(r.at(k, extra, i));
  }
  return p;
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

/// The scripted hand of --hand (none, spring, push, hold; follow is added by the loop).
HandOptions handOptions(const SimulateArgs& a, const std::string& hand, const RobotModel& model,
                        const Pose& start) {
  HandOptions h;
  if (hand == "none" || hand == "follow") return h;
  if (!(std::isfinite(a.hand_start) && std::isfinite(a.hand_end) && a.hand_start >= 0 &&
        a.hand_end > a.hand_start))
    throw Error(fmt::format("--hand-start {}, --hand-end {}: need 0 <= start < end (s), finite",
                            a.hand_start, a.hand_end));
  h.start_time = a.hand_start;
  h.end_time = a.hand_end;
  if (hand == "spring") {
    h.type = HandOptions::Type::SpringDamper;
    h.target = start;  // the hand pulls back toward where the exercise began
  } else if (hand == "push") {
    if (!std::isfinite(a.hand_force))
      throw Error(fmt::format("--hand-force {}: must be finite (N)", a.hand_force));
    h.type = HandOptions::Type::Push;
    h.push = Wrench::Zero(model.dof());
    h.push[0] = a.hand_force;
  } else {
    h.type = HandOptions::Type::Hold;
  }
  const std::string why = h.validate(model);
  if (!why.empty()) throw Error("--hand " + hand + ": " + why);
  return h;
}

void writeCsv(const std::string& path, const SessionRecord& rec) {
  std::ofstream out(path);
  if (!out) throw Error("--out: cannot write " + path);
  try {
    rec.writeCsv(out, {"t", "reference", "simulated", "tension", "extra"});
  } catch (const Error&) {
    throw Error("--out: writing " + path + " failed");
  }
}

void writePlots(const std::string& stem, const RobotModel& model, const std::string& exercise,
                const Record& rec) {
  const MotionPattern m = model.motion();
  const auto names = poseCoordinateNames(m);
  const int nt = translationDof(m);
  // Path: x-y for a planar robot, the three projections for a spatial one.
  PathSeries ref{"reference", {}, "dashed"}, sim{"simulated", {}, "lines"};
  LineSeries err{"position error", {}, {}, "lines"};
  auto point = [&](const Pose& x) {
    std::array<double, 3> p{0, 0, 0};
    for (int c = 0; c < std::min(nt, 3); ++c) p[static_cast<size_t>(c)] = x[c];
    return p;
  };
  for (size_t k = 0; k < rec.t.size(); ++k) {
    ref.p.push_back(point(rec.reference[k]));
    sim.p.push_back(point(rec.simulated[k]));
    err.x.push_back(rec.t[k]);
    err.y.push_back((rec.reference[k].head(nt) - rec.simulated[k].head(nt)).norm() * 1e3);
  }
  LinePlotOptions po;
  po.title = runTitle(model, exercise, "reference and simulated path");
  pathPlot({ref, sim}, nt >= 3 ? 3 : 2,
           {names[0], names[std::min(nt - 1, 1)], names[std::min(nt - 1, 2)]}, stem + "_path", po);
  LinePlotOptions eo;
  eo.title = enhancedLiteral(runTitle(model, exercise, "position tracking error"));
  eo.xlabel = "t [s]";
  eo.ylabel = "|p_{ref} - p_{sim}| [mm]";
  eo.enhanced = true;
  linePlot({err}, stem + "_errors", eo);
  const int n = model.numCables();
  std::vector<LineSeries> ts;
  for (int i = 0; i < n; ++i) {
    LineSeries s{model.cable(i).name, rec.t, {}, "lines"};
    for (size_t k = 0; k < rec.t.size(); ++k)
      s.y.push_back(rec.tension[k * static_cast<size_t>(n) + static_cast<size_t>(i)]);
    ts.push_back(std::move(s));
  }
  LinePlotOptions to;
  to.title = runTitle(model, exercise, "cable tensions");
  to.xlabel = "t [s]";
  to.ylabel = "tension [N]";
  linePlot(ts, stem + "_tensions", to);
}

/// The robot, with the table tilt of --tilt when given.
RobotModel simulatedRobot(const SimulateArgs& a) {
  RobotModel model = loadRobot(a.robot.robot);
  if (std::isnan(a.tilt_deg)) return model;
  if (!(std::isfinite(a.tilt_deg) && std::abs(a.tilt_deg) <= 90))
    throw Error(fmt::format("--tilt {}: must be within [-90, 90] deg", a.tilt_deg));
  if (!isPlanar(model.motion()))
    throw Error(fmt::format("--tilt {}: robot {} is not planar (no table to tilt)", a.tilt_deg,
                            model.name()));
  RobotSpec s = model.spec();
  s.plane_tilt = a.tilt_deg * kDeg;
  return RobotModel(std::move(s));
}

/// The text lines of the ISO 9283 and CUBE^2 eq. (12) measures.
std::vector<std::string> poseLines(const RobotModel& model, const std::vector<PoseMeasure>& pm) {
  std::vector<std::string> lines;
  const MotionPattern m = model.motion();
  for (const PoseMeasure& p : pm) {
    std::string perAxis;  // CUBE^2 eq. (12) per translation axis
    for (int k = 0; k < std::min(translationDof(m), 3); ++k)
      perAxis += fmt::format(" {:>10}", num(p.axes.repeatability[k] * 1e3, 4));
    lines.push_back(fmt::format(
        "  P{} {:<28} {:>3} {:>10} {:>10}{}", p.id, poseText(model, p.commanded), p.iso.count,
        num(p.iso.accuracy * 1e3, 4), num(p.iso.repeatability * 1e3, 4), perAxis));
  }
  return lines;
}

/// What went wrong, in words with the time of its first occurrence.
std::string findingText(const RobotModel& model, const RunFinding& f) {
  const auto names = poseCoordinateNames(model.motion());
  const std::string from =
      fmt::format("from t = {:.3f} s, {} of the control cycles", f.first_time, f.rows);
  switch (f.kind) {
    case RunFindingKind::NonFinite:
      return "the simulated state is not finite " + from;
    case RunFindingKind::PositionDiverged:
      return fmt::format("diverged: position error above the --max-error bound {}, up to {} mm",
                         from, num(f.worst * 1e3, 4));
    case RunFindingKind::OrientationDiverged:
      return fmt::format(
          "diverged: orientation error above the --max-angle-error bound {}, up to {} deg", from,
          num(f.worst / kDeg, 4));
    case RunFindingKind::OutsideWorkspace:
      return fmt::format(
          "left the workspace box ({} first) {}, by up to {} {}",
          names[static_cast<size_t>(f.index)], from,
          num(f.worst * (f.index < translationDof(model.motion()) ? 1e3 : 1 / kDeg), 4),
          f.index < translationDof(model.motion()) ? "mm" : "deg");
    case RunFindingKind::SlackCable:
      return fmt::format("slack cable (tension 0 N; {} first) {}, {} ms at the longest",
                         model.cable(f.index).name, from, num(f.longest * 1e3, 3));
    case RunFindingKind::AboveMaxTension:
      return fmt::format("tension above f_max ({} first) {}, up to {} N", model.cable(f.index).name,
                         from, num(f.worst, 4));
  }
  return "unknown";
}

json verdictJson(const RobotModel& model, const RunVerdict& v) {
  const auto names = poseCoordinateNames(model.motion());
  auto list = [&](const std::vector<RunFinding>& fs) {
    json out = json::array();
    for (const RunFinding& f : fs) {
      // The record's t is a sum of periods: to the microsecond, not 17 digits of its rounding.
      json j = {{"kind", toString(f.kind)},
                {"first_time", std::round(f.first_time * 1e6) / 1e6},
                {"cycles", f.rows},
                {"longest", std::round(f.longest * 1e6) / 1e6},
                {"worst", f.worst}};
      if (f.kind == RunFindingKind::SlackCable || f.kind == RunFindingKind::AboveMaxTension)
        j["cable"] = model.cable(f.index).name;
      if (f.kind == RunFindingKind::OutsideWorkspace)
        j["coordinate"] = names[static_cast<size_t>(f.index)];
      out.push_back(j);
    }
    return out;
  };
  return {{"ok", v.ok()}, {"findings", list(v.findings)}, {"notes", list(v.notes)}};
}

int cmdSimulate(const SimulateArgs& a, bool handGiven) {
  const RobotModel model = simulatedRobot(a);
  const std::string exName = a.exercise.empty() ? defaultExercise(a.controller) : a.exercise;
  if (exName.empty()) throw Error("--exercise: required for --controller " + a.controller);
  Trajectory traj = builtinControllerExercise(exName);
  if (traj.empty()) {
    try {
      traj = loadTrajectory(exName);
    } catch (const Error& e) {
      throw Error(std::string("--exercise: ") + e.what());
    }
  }
  if (traj.motion() != model.motion())
    throw Error(fmt::format("--exercise {}: a {} trajectory, but robot {} moves as {}", exName,
                            fileName(traj.motion()), model.name(), fileName(model.motion())));
  if (!std::isnan(a.max_error_mm) && !(std::isfinite(a.max_error_mm) && a.max_error_mm > 0))
    throw Error(fmt::format("--max-error {}: must be > 0 (mm)", a.max_error_mm));
  if (!(std::isfinite(a.max_angle_error) && a.max_angle_error > 0))
    throw Error(fmt::format("--max-angle-error {}: must be > 0 (deg)", a.max_angle_error));
  if (!a.no_check) {  // at once, not after a run of faults (docs/simulate.md "Verdicts")
    const ExerciseCheck chk = checkExercise(model, traj);
    if (!chk.ok())
      throw Error(
          fmt::format("--exercise {}: robot {} cannot follow it: it {} (--no-check runs it "
                      "anyway)",
                      exName, model.name(), chk.failure()));
  }
  if (!(std::isfinite(a.physics_rate) && a.physics_rate > 0))
    throw Error(fmt::format("--physics-rate {}: must be > 0 (Hz)", a.physics_rate));
  if (!(std::isfinite(a.control_rate) && a.control_rate > 0 && a.control_rate <= a.physics_rate))
    throw Error(fmt::format("--control-rate {}: must be > 0 and at most --physics-rate (Hz)",
                            a.control_rate));
  if (!(std::isfinite(a.duration) && a.duration >= 0))
    throw Error(fmt::format("--duration {}: must be >= 0 (s; 0: the whole exercise)", a.duration));
  if (a.repeat < 1) throw Error(fmt::format("--repeat {}: must be >= 1", a.repeat));
  const double T = traj.duration();
  if (a.repeat > 1) {
    const int nt = translationDof(model.motion());
    const double gap =
        (traj.poses().col(0).head(nt) - traj.poses().col(traj.size() - 1).head(nt)).norm();
    if (gap > 1e-3)
      throw Error(fmt::format(
          "--repeat {}: exercise {} ends {} mm from its start; repeating needs a closed exercise",
          a.repeat, exName, num(gap * 1e3, 4)));
  }
  const std::string hand = handGiven ? a.hand : (a.controller == "wall" ? "follow" : "none");
  if (hand == "follow" && !(std::isfinite(a.hand_stiffness) && a.hand_stiffness >= 0 &&
                            std::isfinite(a.hand_damping) && a.hand_damping >= 0))
    throw Error(fmt::format("--hand-stiffness {}, --hand-damping {}: must be finite and >= 0",
                            a.hand_stiffness, a.hand_damping));

  std::unique_ptr<DriveMap> drives;
  try {
    drives = std::make_unique<DriveMap>(model);
  } catch (const Error& e) {
    throw Error(fmt::format("robot {} has no usable winch data for the simulator: {}", model.name(),
                            e.what()));
  }
  SimulatorOptions so;
  so.time_step = 1.0 / a.physics_rate;
  if (a.drive == "voltage") {
    if (a.controller != "joint")
      throw Error(
          fmt::format("--drive voltage: only for --controller joint (got {})", a.controller));
    so.dc_motor.supply_voltage = a.supply;
    so.dc_motor.bridge_drop = a.bridge_drop;
    if (const std::string bad = so.dc_motor.validate(); !bad.empty())
      throw Error("--supply, --bridge-drop: " + bad);
    if (!(a.current_limit > 0 && std::isfinite(a.current_limit)))
      throw Error(fmt::format("--current-limit {}: must be > 0 (A)", a.current_limit));
    if (a.pwm_bits < 0 || a.pwm_bits > 16)
      throw Error(fmt::format("--pwm-bits {}: must be in [0, 16] (0: continuous)", a.pwm_bits));
  }
  // One plant whoever controls it (runner_backend.hpp plantOptions: the closed-loop experiments'
  // 40 ms of cable damping where the physics step allows it, a viscous winch friction of 1e-4),
  // or --cable-damping and --friction.
  so = plantOptions(model, so);
  if (!std::isnan(a.cable_damping)) {
    if (!(std::isfinite(a.cable_damping) && a.cable_damping >= 0))
      throw Error(fmt::format("--cable-damping {}: must be finite and >= 0 (s)", a.cable_damping));
    so.cable_damping_time = a.cable_damping;
  }
  if (!std::isnan(a.friction)) {
    if (!(std::isfinite(a.friction) && a.friction >= 0))
      throw Error(fmt::format("--friction {}: must be finite and >= 0 (N m s/rad)", a.friction));
    so.viscous_friction = a.friction;
  }
  Simulator sim(model, so);
  RunOptions ro;
  ro.control_period = 1.0 / a.control_rate;
  if (const std::string bad = ro.validate(so.time_step); !bad.empty())
    throw Error(
        "--control-rate, --physics-rate: the control period must be a whole number of "
        "physics steps (" +
        bad + ")");

  const bool track = a.robot.blocks == "track";
  if (track && model.numBlocks() == 0)
    throw Error(fmt::format("--blocks track: robot {} has no moving blocks", model.name()));
  TrajectoryState ref;
  traj.evaluate(traj.startTime(), ref);
  SimSetup setup{a,
                 model,
                 traj,
                 exName,
                 *drives,
                 sim,
                 track ? trackingBlocks(model, ref.pose) : readBlocks(model, a.robot.blocks),
                 track,
                 ro.control_period,
                 model.planeTilt(),
                 T};
  std::unique_ptr<SimController> ctl = makeController(setup);
  sim.reset(ref.pose, ctl->initialTensions(ref.pose), setup.blocks);
  const double duration = a.duration > 0 ? a.duration : ctl->defaultDuration(T, a.repeat);

  // The plant (RunnerBackend: sample, hold the command for the period, the scripted hand at every
  // physics step; `follow` adds the subject's spring-damper toward the exercise's moving pose)
  // and the Session: read, the controller, write, advance, record. No tension clamp: the
  // controllers' own saturation is what the runs study (--scaling none exceeds f_max on purpose).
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
  const SimulatorStatus status = backend.status();
  const long physicsSteps = backend.runner().physicsSteps(),
             controlCycles = session.counters().cycles;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double simulated = sim.state().time;
  const double rtf = wall > 0 ? simulated / wall : 0.0;

  // The measures over the record (session/measures.hpp).
  const SessionRecord& rec = session.record();
  const TensionExtrema tension = tensionExtrema(rec);
  const TrackingErrors te = trackingErrors(model.motion(), rec);
  const BlockGuideAngle blockAngle = blockGuideAngle(model, rec);
  // ISO 9283 poses: the controller's, or the exercise's rest points at every cycle.
  std::vector<PoseVisit> events = ctl->events();
  if (!ctl->schedulesMeasures())
    for (const PoseVisit& v : restPointVisits(traj, a.repeat, ro.control_period, rec.rows()))
      events.push_back(v);
  const std::vector<PoseMeasure> measures = poseMeasures(model.motion(), rec, events);
  const std::vector<std::string> isoLines = poseLines(model, measures);

  Report rep;
  bool ctlOk = true;
  ctl->report(rep, ctlOk);

  std::vector<std::string> files;
  if (!a.out.empty() && rec.rows() > 0) {
    writeCsv(a.out + ".csv", rec);
    files.push_back(a.out + ".csv");
    const Record plot = plotData(rec);
    writePlots(a.out, model, exName, plot);
    for (const char* p : {"_path", "_errors", "_tensions"})
      for (const char* e : {".png", ".svg"}) files.push_back(a.out + p + e);
    for (const auto& f : ctl->plots(a.out, plot.t, plot.simulated, plot.extra)) files.push_back(f);
  }
  if (!a.animate.empty() && rec.rows() > 0) {
    animateRobot(model, recordAnimation(model, rec),
                 runTitle(model, exName, a.controller + " controller"), a.animate);
    files.push_back(a.animate + ".gif");
  }
  RunLimits limits;
  const int ntr = translationDof(model.motion());
  limits.max_position_error =
      !std::isnan(a.max_error_mm) ? a.max_error_mm * 1e-3
      : ctl->tracksReference()
          ? 0.05
          : (model.workspaceMax().head(ntr) - model.workspaceMin().head(ntr)).norm();
  limits.max_orientation_error = a.max_angle_error * kDeg;
  limits.f_max = ctl->tensionLimits();
  const RunVerdict verdict = judgeRun(model, rec, limits);
  const bool ok = status == SimulatorStatus::Ok && ctlOk && verdict.ok();

  if (a.robot.json) {
    json j = {{"robot", model.name()},
              {"exercise", exName},
              {"controller", a.controller},
              {"physics_rate", a.physics_rate},
              {"control_rate", a.control_rate},
              {"hand", hand},
              {"plane_tilt", model.planeTilt()},
              {"cable_damping_time", so.cable_damping_time},
              {"viscous_friction", so.viscous_friction},
              {"repeat", a.repeat},
              {"duration", duration},
              {"simulated_time", simulated},
              {"wall_time", wall},
              {"real_time_factor", rtf},
              {"status", toString(status)},
              {"ok", ok},
              {"verdict", verdictJson(model, verdict)},
              {"physics_steps", physicsSteps},
              {"control_cycles", controlCycles},
              {"tracking", toJson(te)},
              {"pose_measures", toJson(model.motion(), measures)},
              {"files", files}};
    j.update(toJson(model, tension));
    if (blockAngle.active) j["block_cable_max_angle_deg"] = blockAngle.max_angle / kDeg;
    j.update(rep.json);
    printJson(j);
    return ok ? 0 : 1;
  }
  fmt::print(
      "simulate {} on exercise {}: {} controller, physics {} Hz, control {} Hz, hand {}, table "
      "tilt {} deg\n",
      model.name(), exName, a.controller, num(a.physics_rate), num(a.control_rate), hand,
      num(model.planeTilt() / kDeg));
  fmt::print("plant: cable damping time {} ms, viscous winch friction {} N m s/rad\n",
             num(so.cable_damping_time * 1e3, 4), num(so.viscous_friction));
  fmt::print("simulated {} s in {} s wall time: real-time factor {}\n", num(simulated),
             num(wall, 3), num(rtf, 3));
  if (status != SimulatorStatus::Ok) fmt::print("simulator stopped: {}\n", toString(status));
  fmt::print("tracking error        mean abs        RMS         SD        max\n");
  fmt::print("  position (mm)   {:>10} {:>10} {:>10} {:>10}\n",
             num(te.position.mean_absolute * 1e3, 4), num(te.position.rms * 1e3, 4),
             num(te.position.standard_deviation * 1e3, 4), num(te.position.max_absolute * 1e3, 4));
  if (te.orientation.count > 0)
    fmt::print("  orientation (deg) {:>8} {:>10} {:>10} {:>10}\n",
               num(te.orientation.mean_absolute / kDeg, 4), num(te.orientation.rms / kDeg, 4),
               num(te.orientation.standard_deviation / kDeg, 4),
               num(te.orientation.max_absolute / kDeg, 4));
  if (!isoLines.empty()) {
    const int nt = std::min(translationDof(model.motion()), 3);
    fmt::print("ISO 9283 (mm)   commanded                      n         AP         RP{}{}{}\n",
               nt > 0 ? "   CUBE2 Rx" : "", nt > 1 ? "   CUBE2 Ry" : "",
               nt > 2 ? "   CUBE2 Rz" : "");
    for (const auto& l : isoLines) fmt::print("{}\n", l);
  } else if (a.repeat < 2) {
    fmt::print("ISO 9283 AP/RP: run --repeat N (N >= 2) cycles to measure them\n");
  }
  fmt::print("max tension {} N (cable {}); min tension {} N\n", num(tension.max, 4),
             model.cable(tension.max_cable).name, num(tension.min, 4));
  if (blockAngle.active)
    fmt::print("cables on moving blocks: largest angle from the guide's normal {} deg (3.24)\n",
               num(blockAngle.max_angle / kDeg, 4));
  for (const auto& l : rep.lines) fmt::print("{}\n", l);
  for (const auto& f : files) fmt::print("wrote {}\n", f);
  for (const RunFinding& f : verdict.notes) fmt::print("note: {}\n", findingText(model, f));
  for (const RunFinding& f : verdict.findings) fmt::print("FAILED: {}\n", findingText(model, f));
  if (status != SimulatorStatus::Ok)
    fmt::print("FAILED: the simulator stopped ({})\n", toString(status));
  if (!ctlOk) fmt::print("FAILED: the controller reported faults (above)\n");
  fmt::print("verdict: {}\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}

}  // namespace

void addSimulateCommands(CLI::App& app, int& rc) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* c = app.add_subcommand(
      "simulate", "follow an exercise with a controller on the simulated robot (docs/simulate.md)");
  addRobotArgs(c, a->robot, false);
  c->add_flag("--json", a->robot.json, "print one JSON document (keys in docs/simulate.md)");
  c->add_option("--blocks", a->robot.blocks,
                "moving-block coordinates, comma separated (default: home), or 'track': the "
                "blocks follow the end-effector in position mode (thesis 3.24)");
  c->add_option("--exercise", a->exercise,
                "built-in exercise name or exercise file (default: polygon_sophia3 for tunnel, "
                "the 5.7 path wall_5_7 for wall)");
  c->add_option("--controller", a->controller,
                "joint (feed-forward + PID per motor), force (operational PD in torque mode), "
                "tunnel (elliptical force tunnel), wall (virtual wall of thesis 5.7)")
      ->check(CLI::IsMember({"joint", "force", "tunnel", "wall"}))
      ->capture_default_str();
  c->add_option("--physics-rate", a->physics_rate, "physics rate (Hz)")->capture_default_str();
  c->add_option("--control-rate", a->control_rate, "control rate (Hz)")->capture_default_str();
  c->add_option("--duration", a->duration, "simulated time (s; 0: the whole exercise)")
      ->capture_default_str();
  c->add_option("--repeat", a->repeat, "cycles of the exercise (ISO 9283 needs >= 2)")
      ->capture_default_str();
  c->add_option("--tilt", a->tilt_deg, "table tilt replacing the robot file's (deg)");
  c->add_option("--cable-damping", a->cable_damping,
                "cable damping time (s; default 0.04 where the physics step allows it)");
  c->add_option("--friction", a->friction, "viscous winch friction (N m s/rad; default 1e-4)");
  c->add_option("--out", a->out, "write STEM.csv and STEM_{path,errors,tensions,...}.{png,svg}");
  c->add_flag("--no-check", a->no_check,
              "run an exercise the robot cannot follow (outside the box, no IK or tensions)");
  c->add_option("--max-error", a->max_error_mm,
                "verdict: a position error above it means the run diverged (mm; default 50, for "
                "tunnel and wall the workspace box's diagonal)");
  c->add_option("--max-angle-error", a->max_angle_error,
                "verdict: an orientation error above it means the run diverged (deg)")
      ->capture_default_str();
  c->add_option("--animate", a->animate,
                "write STEM.gif: the robot moving through the run (real time, at most 25 fps)");
  // Hand.
  c->add_option("--hand", a->hand,
                "patient's hand: none, spring, push, hold, follow (default: follow for wall, "
                "none otherwise)")
      ->check(CLI::IsMember({"none", "spring", "push", "hold", "follow"}));
  c->add_option("--hand-start", a->hand_start, "hand acts from this time (s)")
      ->capture_default_str();
  c->add_option("--hand-end", a->hand_end, "hand acts until this time (s)")->capture_default_str();
  c->add_option("--hand-force", a->hand_force, "peak push along the first axis (N)")
      ->capture_default_str();
  c->add_option("--hand-stiffness", a->hand_stiffness, "follow: stiffness toward the path (N/m)")
      ->capture_default_str();
  c->add_option("--hand-damping", a->hand_damping, "follow: damping (N s/m)")
      ->capture_default_str();
  // Joint controller.
  c->add_option("--feed-forward", a->feed_forward, "joint controller feed-forward")
      ->check(CLI::IsMember({"none", "static", "dynamic"}))
      ->capture_default_str();
  c->add_option("--bandwidth", a->bandwidth, "joint PID bandwidth (rad/s)")->capture_default_str();
  c->add_option("--torque-limit", a->torque_limit, "motor torque limit of the PID (N m)")
      ->capture_default_str();
  c->add_option("--drive", a->drive,
                "joint: torque (ideal torque drives) or voltage (DC gear-motors behind an "
                "H-bridge, PWM duty from the torque command: CUBE2)")
      ->check(CLI::IsMember({"torque", "voltage"}))
      ->capture_default_str();
  c->add_option("--supply", a->supply, "voltage: bridge supply (V)")->capture_default_str();
  c->add_option("--bridge-drop", a->bridge_drop, "voltage: drop across the bridge (V)")
      ->capture_default_str();
  c->add_option("--current-limit", a->current_limit, "voltage: motor current limit (A)")
      ->capture_default_str();
  c->add_option("--pwm-bits", a->pwm_bits, "voltage: PWM resolution (bits, 0: continuous)")
      ->capture_default_str();
  // Force controllers (force, tunnel, wall).
  c->add_option("--scaling", a->scaling,
                "tensions above f_max: none, clamp, scale (thesis 5.6.5), scale_about_base")
      ->capture_default_str();
  c->add_option("--gravity-compensation", a->gravity_compensation,
                "on|off: cables hold the in-plane weight (thesis 5.46)")
      ->capture_default_str();
  c->add_option("--f-min", a->f_min, "lowest tension (N; default: robot's, 5 for wall)");
  c->add_option("--f-max", a->f_max, "highest tension (N; default: robot's, 100 for wall)");
  c->add_option("--stiffness", a->stiffness, "force: PD stiffness toward the reference (N/m)")
      ->capture_default_str();
  c->add_option("--damping", a->damping, "force: PD damping (N s/m; default 0)");
  c->add_option("--tension-lag", a->tension_lag,
                "force, tunnel, wall: lag of the commanded tensions that stretch the cable "
                "lengths in the pose estimate (s; default 0.03 for wall, 0 otherwise)");
  c->add_option("--velocity-filter", a->velocity_filter,
                "force: cut-off of the velocity estimate (Hz)")
      ->capture_default_str();
  c->add_option("--wall-stiffness", a->wall_stiffness,
                "tunnel and wall: wall stiffness (N/mm; default 1 for tunnel, 10 for wall)");
  c->add_option("--time", a->tunnel_time, "tunnel: virtual time of a task (s)")
      ->capture_default_str();
  c->add_option("--delay1", a->delay1, "tunnel: when the front focus reaches the target (s)")
      ->capture_default_str();
  c->add_option("--delay2", a->delay2, "tunnel: when the back focus starts (s)")
      ->capture_default_str();
  c->add_option("--radius", a->radius_mm, "tunnel: radius r of the start and end circles (mm)")
      ->capture_default_str();
  c->add_option("--start", a->start_mm, "tunnel: start point x,y (mm; default: the end-effector)");
  c->add_option("--target", a->target_mm,
                "tunnel: one target x,y (mm; default: the exercise's rest points in turn)");
  c->add_option("--wall-angle", a->wall_angle_deg, "wall: polar angle of the boundary (deg)")
      ->capture_default_str();
  c->callback([a, c, &rc] { rc = cmdSimulate(*a, c->count("--hand") > 0); });
}

}  // namespace cablekit::cli
