// cablekit simulate: an exercise followed by a controller on the simulated robot
// (docs/simulate.md): the command reads its options into the library's SimulationOptions, runs
// simulateExercise (session/simulation.hpp, which the Python module runs too), and prints the
// measures over the record (Ennaiem Table 4 tracking errors, ISO 9283 AP/RP and CUBE^2 eq. (12)) as
// text or JSON, the record as CSV, and plots.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "cablekit/control/wall_experiment.hpp"
#include "cablekit/dynamics/measures.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/measures.hpp"
#include "cablekit/session/session.hpp"
#include "cablekit/session/simulation.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "cablekit/trajectory/trajectory.hpp"
#include "cablekit_json/results.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "drawing.hpp"
#include "format.hpp"
#include "plot.hpp"

namespace cablekit::cli {
namespace {

/// Not given on the command line: the controller's own default.
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

/// Every option of `cablekit simulate`.
struct SimulateArgs {
  RobotArgs robot;
  std::string exercise;  ///< Empty: the controller's default exercise (tunnel, wall).
  std::string controller = "joint";
  double physics_rate = 10000.0;
  double control_rate = 1000.0;
  double duration = 0.0;
  int repeat = 1;
  double tilt_deg = kUnset;  ///< Table tilt replacing the robot file's (deg).
  /// The plant, whoever controls it: cable damping time (s) and viscous winch friction
  /// (N m s/rad); unset: plantOptions() (40 ms capped by the stiffest mode, 1e-4).
  double cable_damping = kUnset, friction = kUnset;
  std::string out;
  bool no_check = false;  ///< Run an exercise the robot cannot follow (docs/simulate.md).
  /// Verdict: position error beyond it means divergence (mm); unset: 50 mm, or the workspace box's
  /// diagonal for controllers that leave the hand free (tunnel, wall).
  double max_error_mm = kUnset;
  double max_angle_error = 30.0;  ///< Verdict: orientation error beyond it (deg).
  std::string animate;            ///< --animate STEM: STEM.gif of the run.
  // Hand.
  std::string hand;  ///< Empty: follow for wall, none otherwise.
  double hand_start = 1.0, hand_end = 2.0, hand_force = 5.0;
  double hand_stiffness = WallExperiment{}.hand_stiffness;  ///< follow (N/m), 5.7 subject.
  double hand_damping = WallExperiment{}.hand_damping;      ///< follow (N s/m).
  // Joint controller.
  double bandwidth = 25.0;
  double torque_limit = 10.0;
  std::string feed_forward = "dynamic";
  std::string drive = "torque";  ///< joint: torque, or voltage (DC gear-motors behind a bridge).
  double supply = 12.0;          ///< voltage: bridge supply (V).
  double bridge_drop = 2.0;      ///< voltage: drop across the bridge's switches (V), L298N.
  double current_limit = 2.0;    ///< voltage: current the PID's torque is limited to (A).
  int pwm_bits = 8;              ///< voltage: PWM resolution (bits; 0: continuous).
  // Force controllers.
  std::string scaling = "scale_about_base";
  std::string gravity_compensation = "on";
  double stiffness = 2000.0;      ///< Force controller: PD stiffness (N/m).
  double damping = kUnset;        ///< Force controller: PD damping (N s/m); unset: 0.
  double velocity_filter = 50.0;  ///< Cut-off of the velocity estimate (Hz).
  double tension_lag = kUnset;  ///< Lag of the tensions in the elongation compensation (s); unset:
                                ///< 0.03 for wall, 0 otherwise (docs/control.md).
  double f_min = kUnset, f_max = kUnset;  ///< Tension bounds (N); unset: robot's or 5.7's.
  // Tunnel.
  double wall_stiffness = kUnset;  ///< N/mm; unset: 1 (tunnel), 10 (wall).
  double tunnel_time = 4.0, delay1 = 2.0, delay2 = 1.0, radius_mm = 20.0;
  std::string start_mm, target_mm;
  // Wall.
  double wall_angle_deg = 120.0;
};

using nlohmann::json;

/// A figure's title naming the robot and the exercise, e.g. "ennaiem, ennaiem_figure8: cable
/// tensions".
std::string runTitle(const std::string& robot, const std::string& exercise,
                     const std::string& what) {
  return fmt::format("{}, {}: {}", robot, exercise, what);
}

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
  po.title = runTitle(model.name(), exercise, "reference and simulated path");
  pathPlot({ref, sim}, nt >= 3 ? 3 : 2,
           {names[0], names[std::min(nt - 1, 1)], names[std::min(nt - 1, 2)]}, stem + "_path", po);
  LinePlotOptions eo;
  eo.title = enhancedLiteral(runTitle(model.name(), exercise, "position tracking error"));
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
  to.title = runTitle(model.name(), exercise, "cable tensions");
  to.xlabel = "t [s]";
  to.ylabel = "tension [N]";
  linePlot(ts, stem + "_tensions", to);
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

/// The tunnel's plots: distance outside, field force, and the tunnels of the tasks over the path.
std::vector<std::string> tunnelPlots(const std::string& stem, const SimulationResult& r,
                                     const Record& rec) {
  const size_t m = r.extra_columns.size();  // task, virtual_time, outside, field_x, field_y
  LineSeries out{"outside the tunnel", {}, {}, "lines"}, F{"field force", {}, {}, "lines"};
  for (size_t k = 0; k < rec.t.size(); ++k) {
    out.x.push_back(rec.t[k]), out.y.push_back(rec.extra[k * m + 2] * 1e3);
    F.x.push_back(rec.t[k]), F.y.push_back(std::hypot(rec.extra[k * m + 3], rec.extra[k * m + 4]));
  }
  LinePlotOptions o;
  o.title = runTitle(r.robot, r.exercise, "distance outside the tunnel");
  o.xlabel = "t [s]";
  o.ylabel = "d [mm]";
  linePlot({out}, stem + "_tunnel", o);
  o.title = runTitle(r.robot, r.exercise, "tunnel force on the hand");
  o.ylabel = "|F| [N]";
  linePlot({F}, stem + "_force", o);
  // The tunnel of each task, as it starts where the end-effector is when the task begins: the
  // start and end circles of radius r and their common tangents; the targets; the path.
  const double radius = r.spec.tunnel.r, nan = std::nan("");
  PathSeries tube{fmt::format("tunnel (r = {} mm)", num(radius * 1e3)), {}, "dashed"};
  PathSeries goal{"targets", {}, "points"}, path{"end-effector (simulated)", {}, "lines"};
  for (const Pose& x : rec.simulated) path.p.push_back({x[0], x[1], 0});
  const auto& targets = r.tunnel_targets;
  int task = -1;
  for (size_t k = 0; k < rec.t.size(); ++k) {
    const int now = static_cast<int>(rec.extra[k * m]);
    if (now == task || now < 0 || now >= static_cast<int>(targets.size())) continue;
    task = now;
    const Vec2 a = task == 0 && r.tunnel_start ? *r.tunnel_start
                                               : Vec2(rec.simulated[k][0], rec.simulated[k][1]);
    const Vec2 b = targets[static_cast<size_t>(task)];
    goal.p.push_back({b.x(), b.y(), 0});
    for (const Vec2& c : {a, b}) {
      for (int i = 0; i <= 72; ++i) {
        const double phi = 2 * std::numbers::pi * i / 72;
        tube.p.push_back({c.x() + radius * std::cos(phi), c.y() + radius * std::sin(phi), 0});
      }
      tube.p.push_back({nan, nan, nan});
    }
    if ((b - a).norm() > 0) {
      const Vec2 u = (b - a).normalized(), n(-u.y(), u.x());
      for (double side : {-1.0, 1.0}) {
        const Vec2 p = a + side * radius * n, q = b + side * radius * n;
        tube.p.insert(tube.p.end(), {{p.x(), p.y(), 0}, {q.x(), q.y(), 0}, {nan, nan, nan}});
      }
    }
  }
  o.title = runTitle(r.robot, r.exercise, "path, tunnels and targets");
  pathPlot({tube, goal, path}, 2, {"x", "y", "z"}, stem + "_tunnel_path", o);
  return {stem + "_tunnel.png", stem + "_tunnel.svg",      stem + "_force.png",
          stem + "_force.svg",  stem + "_tunnel_path.png", stem + "_tunnel_path.svg"};
}

/// The wall's plots: the path with the boundary, the force's direction error, and the wall force
/// requested and applied.
std::vector<std::string> wallPlots(const std::string& stem, const SimulationResult& r,
                                   const Trajectory& exercise, const Record& rec) {
  PathSeries path{"reference path", {}, "dashed"}, sim{"end-effector (simulated)", {}, "lines"};
  PathSeries line{"wall boundary", {}, "lines"};
  LineSeries err{"angle(F) - angle(F_{id})", {}, {}, "lines"};
  LineSeries fid{"|F_{id}| (wall)", {}, {}, "dashed"}, fa{"|F| (applied)", {}, {}, "lines"};
  const size_t m = r.extra_columns.size();  // wall_depth, force_ideal_x, _y, force_x, _y, angle
  for (size_t k = 0; k < rec.t.size(); ++k) {
    // Below kWallMinForce the ideal force has no direction: a gap, not a zero error.
    const double ideal = std::hypot(rec.extra[k * m + 1], rec.extra[k * m + 2]);
    err.x.push_back(rec.t[k]),
        err.y.push_back(ideal > kWallMinForce ? rec.extra[k * m + 5] / kDeg : std::nan(""));
    fid.x.push_back(rec.t[k]), fid.y.push_back(ideal);
    fa.x.push_back(rec.t[k]),
        fa.y.push_back(std::hypot(rec.extra[k * m + 3], rec.extra[k * m + 4]));
  }
  for (int k = 0; k < exercise.size(); ++k)
    path.p.push_back({exercise.poses()(0, k), exercise.poses()(1, k), 0});
  for (const Pose& x : rec.simulated) sim.p.push_back({x[0], x[1], 0});
  const VirtualWall& wall = r.spec.wall;
  const Vec2 dir(std::cos(wall.angle), std::sin(wall.angle));
  for (double s : {-0.06, 0.06})
    line.p.push_back({wall.point.x() + s * dir.x(), wall.point.y() + s * dir.y(), 0});
  LinePlotOptions o;
  o.title = runTitle(r.robot, r.exercise,
                     fmt::format("path and virtual wall at {} deg", num(wall.angle / kDeg)));
  pathPlot({path, sim, line}, 2, {"x", "y", "z"}, stem + "_wall", o);
  o.title = enhancedLiteral(runTitle(r.robot, r.exercise, "direction error of the applied force"));
  o.xlabel = "t [s]";
  o.ylabel = "error [deg]";
  o.enhanced = true;
  linePlot({err}, stem + "_force_angle", o);
  o.title = enhancedLiteral(runTitle(r.robot, r.exercise, "wall force: requested and applied"));
  o.ylabel = "|F| [N]";
  linePlot({fid, fa}, stem + "_force", o);
  return {stem + "_wall.png",        stem + "_wall.svg",  stem + "_force_angle.png",
          stem + "_force_angle.svg", stem + "_force.png", stem + "_force.svg"};
}

/// A point option x,y in mm, in m.
Vec2 readPoint(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseList(text, option);
  if (v.size() != 2)
    throw Error(fmt::format("{} {}: needs x,y (mm), got {} numbers", option, text, v.size()));
  return {v[0] * 1e-3, v[1] * 1e-3};
}

/// The library's settings from the command line: SI units, errors spelled as options. The
/// options given in mm or deg are checked here, where their unit is the user's.
SimulationOptions simulationOptions(const SimulateArgs& a, const RobotModel& model) {
  SimulationOptions o;
  o.spelling = SettingSpelling::CommandLine;
  o.controller = a.controller;
  o.physics_rate = a.physics_rate, o.control_rate = a.control_rate;
  o.duration = a.duration, o.repeat = a.repeat;
  if (!std::isnan(a.tilt_deg)) {
    if (!(std::isfinite(a.tilt_deg) && std::abs(a.tilt_deg) <= 90))
      throw Error(fmt::format("--tilt {}: must be within [-90, 90] deg", a.tilt_deg));
    o.tilt = a.tilt_deg * kDeg;
  }
  o.cable_damping = a.cable_damping, o.friction = a.friction;
  o.check = !a.no_check;
  if (!std::isnan(a.max_error_mm)) {
    if (!(std::isfinite(a.max_error_mm) && a.max_error_mm > 0))
      throw Error(fmt::format("--max-error {}: must be > 0 (mm)", a.max_error_mm));
    o.max_error = a.max_error_mm * 1e-3;
  }
  if (!(std::isfinite(a.max_angle_error) && a.max_angle_error > 0))
    throw Error(fmt::format("--max-angle-error {}: must be > 0 (deg)", a.max_angle_error));
  o.max_angle_error = a.max_angle_error * kDeg;
  o.track_blocks = a.robot.blocks == "track";
  if (!o.track_blocks) o.blocks = readBlocks(model, a.robot.blocks);
  o.hand = a.hand;
  o.hand_start = a.hand_start, o.hand_end = a.hand_end, o.hand_force = a.hand_force;
  o.hand_stiffness = a.hand_stiffness, o.hand_damping = a.hand_damping;
  o.feed_forward = a.feed_forward, o.bandwidth = a.bandwidth, o.torque_limit = a.torque_limit;
  o.drive = a.drive, o.supply = a.supply, o.bridge_drop = a.bridge_drop;
  o.current_limit = a.current_limit, o.pwm_bits = a.pwm_bits;
  o.scaling = a.scaling;
  if (a.gravity_compensation != "on" && a.gravity_compensation != "off")
    throw Error(
        fmt::format("--gravity-compensation {}: must be on or off", a.gravity_compensation));
  o.gravity_compensation = a.gravity_compensation == "on";
  o.stiffness = a.stiffness, o.damping = a.damping, o.velocity_filter = a.velocity_filter;
  o.tension_lag = a.tension_lag, o.f_min = a.f_min, o.f_max = a.f_max;
  if (!std::isnan(a.wall_stiffness)) {
    if (!(std::isfinite(a.wall_stiffness) && a.wall_stiffness >= 0))
      throw Error(
          fmt::format("--wall-stiffness {}: must be finite and >= 0 (N/mm)", a.wall_stiffness));
    o.wall_stiffness = a.wall_stiffness * 1e3;
  }
  o.tunnel_time = a.tunnel_time, o.delay1 = a.delay1, o.delay2 = a.delay2;
  if (!(std::isfinite(a.radius_mm) && a.radius_mm > 0))
    throw Error(fmt::format("--radius {}: must be > 0 (mm)", a.radius_mm));
  o.radius = a.radius_mm * 1e-3;
  if (!a.start_mm.empty()) o.start = readPoint(a.start_mm, "--start");
  if (!a.target_mm.empty()) o.target = readPoint(a.target_mm, "--target");
  if (!std::isfinite(a.wall_angle_deg))
    throw Error(fmt::format("--wall-angle {}: must be finite (deg)", a.wall_angle_deg));
  o.wall_angle = a.wall_angle_deg * kDeg;
  return o;
}

int cmdSimulate(const SimulateArgs& a) {
  const RobotModel model = loadRobot(a.robot.robot);
  const std::string exName =
      a.exercise.empty() ? defaultSimulationExercise(a.controller) : a.exercise;
  if (exName.empty()) throw Error("--exercise: required for --controller " + a.controller);
  Trajectory traj;
  try {
    traj = loadSimulationExercise(exName);
  } catch (const Error& e) {
    throw Error(std::string("--exercise: ") + e.what());
  }
  const SimulationOptions o = simulationOptions(a, model);
  const SimulationResult r = simulateExercise(model, traj, exName, o);
  const SessionRecord& rec = r.record;
  const std::vector<std::string> isoLines = poseLines(model, r.pose_measures);

  std::vector<std::string> files;
  if (!a.out.empty() && rec.rows() > 0) {
    writeCsv(a.out + ".csv", rec);
    files.push_back(a.out + ".csv");
    const Record plot = plotData(rec);
    writePlots(a.out, model, exName, plot);
    for (const char* p : {"_path", "_errors", "_tensions"})
      for (const char* e : {".png", ".svg"}) files.push_back(a.out + p + e);
    std::vector<std::string> more;
    if (a.controller == "tunnel") more = tunnelPlots(a.out, r, plot);
    if (a.controller == "wall") more = wallPlots(a.out, r, traj, plot);
    files.insert(files.end(), more.begin(), more.end());
  }
  if (!a.animate.empty() && rec.rows() > 0) {
    animateRobot(model, recordAnimation(model, rec),
                 runTitle(r.robot, exName, a.controller + " controller"), a.animate);
    files.push_back(a.animate + ".gif");
  }

  if (a.robot.json) {
    json j = toJson(model, o, r);
    j["files"] = files;
    printJson(j);
    return r.ok ? 0 : 1;
  }
  const TrackingErrors& te = r.tracking;
  fmt::print(
      "simulate {} on exercise {}: {} controller, physics {} Hz, control {} Hz, hand {}, table "
      "tilt {} deg\n",
      r.robot, exName, a.controller, num(a.physics_rate), num(a.control_rate), r.hand,
      num(r.plane_tilt / kDeg));
  fmt::print("plant: cable damping time {} ms, viscous winch friction {} N m s/rad\n",
             num(r.cable_damping_time * 1e3, 4), num(r.viscous_friction));
  fmt::print("simulated {} s in {} s wall time: real-time factor {}\n", num(r.simulated_time),
             num(r.wall_time, 3), num(r.wall_time > 0 ? r.simulated_time / r.wall_time : 0.0, 3));
  if (r.status != SimulatorStatus::Ok) fmt::print("simulator stopped: {}\n", toString(r.status));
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
  fmt::print("max tension {} N (cable {}); min tension {} N\n", num(r.tension.max, 4),
             model.cable(r.tension.max_cable).name, num(r.tension.min, 4));
  if (r.block_angle.active)
    fmt::print("cables on moving blocks: largest angle from the guide's normal {} deg (3.24)\n",
               num(r.block_angle.max_angle / kDeg, 4));
  for (const auto& l : r.summary) fmt::print("{}\n", l);
  for (const auto& f : files) fmt::print("wrote {}\n", f);
  for (const RunFinding& f : r.verdict.notes) fmt::print("note: {}\n", findingText(model, f));
  for (const RunFinding& f : r.verdict.findings) fmt::print("FAILED: {}\n", findingText(model, f));
  if (r.status != SimulatorStatus::Ok)
    fmt::print("FAILED: the simulator stopped ({})\n", toString(r.status));
  if (!r.controller_ok) fmt::print("FAILED: the controller reported faults (above)\n");
  fmt::print("verdict: {}\n", r.ok ? "ok" : "FAILED");
  return r.ok ? 0 : 1;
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
  c->callback([a, &rc] { rc = cmdSimulate(*a); });
}

}  // namespace cablekit::cli
