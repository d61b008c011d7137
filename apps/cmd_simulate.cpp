// cablekit simulate: an exercise followed by a controller on the simulated robot (issue 5,
// "Measures"; docs/simulate.md). Physics and control at their own rates (Runner), encoders sampled
// as the drives do, the patient's hand as a scripted wrench; prints Ennaiem Table 4 tracking
// errors, the largest tension and the real-time factor.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cablekit/control/drives.hpp"
#include "cablekit/control/exercises.hpp"
#include "cablekit/control/joint_pid.hpp"
#include "cablekit/control/trajectory.hpp"
#include "cablekit/dynamics/hand.hpp"
#include "cablekit/dynamics/measures.hpp"
#include "cablekit/dynamics/run.hpp"
#include "cablekit/dynamics/sensors.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"
#include "plot.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

struct SimulateArgs {
  RobotArgs robot;
  std::string exercise;
  std::string controller = "joint";
  double physics_rate = 10000.0;
  double control_rate = 1000.0;
  std::string hand = "none";
  double hand_start = 1.0;
  double hand_end = 2.0;
  double hand_force = 5.0;
  double duration = 0.0;
  double bandwidth = 25.0;
  double torque_limit = 10.0;
  std::string feed_forward = "dynamic";
  std::string out;
};

/// Everything recorded at the end of every control cycle.
struct Record {
  std::vector<double> t;
  std::vector<Pose> reference, simulated;
  std::vector<double> tension;  // cycles x cables, row-major
};

json statsJson(const ErrorStatistics& s) {
  return {{"count", s.count},
          {"mean_absolute", s.mean_absolute},
          {"rms", s.rms},
          {"standard_deviation", s.standard_deviation},
          {"max_absolute", s.max_absolute}};
}

HandOptions handOptions(const SimulateArgs& a, const RobotModel& model, const Pose& start) {
  HandOptions h;
  if (a.hand == "none") return h;
  if (!(std::isfinite(a.hand_start) && std::isfinite(a.hand_end) && a.hand_start >= 0 &&
        a.hand_end > a.hand_start))
    throw Error("--hand-start, --hand-end: need 0 <= start < end (s), finite");
  h.start_time = a.hand_start;
  h.end_time = a.hand_end;
  if (a.hand == "spring") {
    h.type = HandOptions::Type::SpringDamper;
    h.target = start;  // the hand pulls back toward where the exercise began
  } else if (a.hand == "push") {
    if (!std::isfinite(a.hand_force)) throw Error("--hand-force must be finite (N)");
    h.type = HandOptions::Type::Push;
    h.push = Wrench::Zero(model.dof());
    h.push[0] = a.hand_force;
  } else {
    h.type = HandOptions::Type::Hold;
  }
  const std::string why = h.validate(model);
  if (!why.empty()) throw Error("--hand " + a.hand + ": " + why);
  return h;
}

void writeCsv(const std::string& path, const RobotModel& model, const Record& rec) {
  std::ofstream out(path);
  if (!out) throw Error("--out: cannot write " + path);
  const auto names = poseCoordinateNames(model.motion());
  const int n = model.numCables();
  out << "t";
  for (const auto& c : names) out << ",ref_" << c;
  for (const auto& c : names) out << ",sim_" << c;
  for (int i = 0; i < n; ++i) out << ",tension_" << model.cable(i).name;
  out << "\n";
  for (size_t k = 0; k < rec.t.size(); ++k) {
    out << fmt::format("{:.9g}", rec.t[k]);
    for (int i = 0; i < rec.reference[k].size(); ++i)
      out << fmt::format(",{:.9g}", rec.reference[k][i]);
    for (int i = 0; i < rec.simulated[k].size(); ++i)
      out << fmt::format(",{:.9g}", rec.simulated[k][i]);
    for (int i = 0; i < n; ++i)
      out << fmt::format(",{:.9g}",
                         rec.tension[k * static_cast<size_t>(n) + static_cast<size_t>(i)]);
    out << "\n";
  }
  if (!out) throw Error("--out: writing " + path + " failed");
}

void writePlots(const std::string& stem, const RobotModel& model, const Record& rec) {
  const MotionPattern m = model.motion();
  const auto names = poseCoordinateNames(m);
  const int nt = translationDof(m);
  // Path: the first two translation coordinates (x-y).
  LineSeries ref{"reference", {}, {}, "dashed"}, sim{"simulated", {}, {}, "lines"};
  LineSeries err{"position error", {}, {}, "lines"};
  for (size_t k = 0; k < rec.t.size(); ++k) {
    ref.x.push_back(rec.reference[k][0] * 1e3);
    ref.y.push_back(rec.reference[k][nt > 1 ? 1 : 0] * 1e3);
    sim.x.push_back(rec.simulated[k][0] * 1e3);
    sim.y.push_back(rec.simulated[k][nt > 1 ? 1 : 0] * 1e3);
    err.x.push_back(rec.t[k]);
    err.y.push_back((rec.reference[k].head(nt) - rec.simulated[k].head(nt)).norm() * 1e3);
  }
  LinePlotOptions po;
  po.title = "reference and simulated path";
  po.xlabel = names[0] + " (mm)";
  po.ylabel = names[nt > 1 ? 1 : 0] + " (mm)";
  linePlot({ref, sim}, stem + "_path", po);
  LinePlotOptions eo;
  eo.title = "position tracking error";
  eo.xlabel = "t (s)";
  eo.ylabel = "|p_ref - p_sim| (mm)";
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
  to.title = "cable tensions";
  to.xlabel = "t (s)";
  to.ylabel = "tension (N)";
  linePlot(ts, stem + "_tensions", to);
}

int cmdSimulate(const SimulateArgs& a) {
  const RobotModel model = loadRobot(a.robot.robot);
  Trajectory traj;
  try {
    traj = loadTrajectory(a.exercise);
  } catch (const Error& e) {
    throw Error(std::string("--exercise: ") + e.what());
  }
  if (traj.motion() != model.motion())
    throw Error(fmt::format("--exercise {}: a {} trajectory, but robot {} moves as {}", a.exercise,
                            fileName(traj.motion()), model.name(), fileName(model.motion())));
  if (!(std::isfinite(a.physics_rate) && a.physics_rate > 0))
    throw Error("--physics-rate must be > 0 (Hz)");
  if (!(std::isfinite(a.control_rate) && a.control_rate > 0 && a.control_rate <= a.physics_rate))
    throw Error("--control-rate must be > 0 and at most --physics-rate (Hz)");
  if (!(std::isfinite(a.duration) && a.duration >= 0))
    throw Error("--duration must be >= 0 (s; 0: the whole exercise)");
  if (!(std::isfinite(a.bandwidth) && a.bandwidth > 0))
    throw Error("--bandwidth must be > 0 (rad/s)");
  if (!(a.torque_limit > 0)) throw Error("--torque-limit must be > 0 (N m)");
  const double duration = a.duration > 0 ? a.duration : traj.duration();

  std::unique_ptr<DriveMap> drives;
  try {
    drives = std::make_unique<DriveMap>(model);
  } catch (const Error& e) {
    throw Error(fmt::format("robot {} has no usable winch data for the simulator: {}", model.name(),
                            e.what()));
  }
  SimulatorOptions so;
  so.time_step = 1.0 / a.physics_rate;
  so.cable_damping_time = 1e-3;
  Simulator sim(model, so);

  // Gains from the bandwidth: each motor's drum inertia seen from the motor, I / G^2.
  JointControlOptions jo;
  jo.feed_forward = a.feed_forward == "none"     ? FeedForward::None
                    : a.feed_forward == "static" ? FeedForward::Static
                                                 : FeedForward::Dynamic;
  const int n = model.numCables();
  for (int i = 0; i < n; ++i) {
    const double G = drives->winch(i).gear_ratio, I = sim.drumInertia(i) / (G * G);
    PidGains g;
    g.kp = I * a.bandwidth * a.bandwidth;
    g.kd = 2 * I * a.bandwidth;
    g.ki = g.kp * a.bandwidth / 10;
    g.output_limit = a.torque_limit;
    jo.motor_gains.push_back(g);
  }
  JointPositionController ctl(model, *drives, jo);

  const BlockVector blocks = readBlocks(model, a.robot.blocks);
  const double tilt = model.planeTilt();
  TrajectoryState ref;
  traj.evaluate(traj.startTime(), ref);
  JointCommand jc;
  const JointControlStatus st0 = ctl.setPoints(ref, blocks, tilt, jc);
  if (st0 != JointControlStatus::Ok && st0 != JointControlStatus::Saturated)
    throw Error(fmt::format("--exercise {}: no set-points at its start pose ({})", a.exercise,
                            toString(st0)));
  sim.reset(ref.pose, jc.f_ff);

  RunOptions ro;
  ro.control_period = 1.0 / a.control_rate;
  const std::string bad = ro.validate(so.time_step);
  if (!bad.empty())
    throw Error(
        "--control-rate, --physics-rate: the control period must be a whole number of "
        "physics steps (" +
        bad + ")");
  Runner runner(sim, ro, SensorOptions{}, handOptions(a, model, ref.pose));

  Record rec;
  const auto cycles = static_cast<size_t>(std::lround(duration * a.control_rate));
  rec.t.reserve(cycles), rec.reference.reserve(cycles), rec.simulated.reserve(cycles);
  rec.tension.reserve(cycles * static_cast<size_t>(n));
  int hint = 0, saturated = 0, faults = 0;
  JointControlStatus firstFault = JointControlStatus::Ok;
  const double dt = ro.control_period, t0 = traj.startTime();
  TrajectoryState now;
  const auto wall0 = std::chrono::steady_clock::now();
  const RunResult res = runner.run(
      duration,
      [&](const SensorReadings& in, DriveCommand& out) {
        traj.evaluate(t0 + in.time, ref, hint);
        const JointControlStatus st =
            ctl.cycle(ref, blocks, tilt, in.motor_angle, in.motor_speed, dt, jc);
        if (st == JointControlStatus::Saturated) ++saturated;
        if (st != JointControlStatus::Ok && st != JointControlStatus::Saturated) {
          if (faults++ == 0) firstFault = st;
        }
        out.mode = DriveMode::Torque;
        out.value = jc.torque;
      },
      [&](const Runner& r) {
        const SimulatorState& s = r.simulator().state();
        traj.evaluate(t0 + s.time, now, hint);
        rec.t.push_back(s.time);
        rec.reference.push_back(now.pose);
        rec.simulated.push_back(s.pose);
        const CableVector& f = r.simulator().outputs().tension;
        for (int i = 0; i < n; ++i) rec.tension.push_back(f[i]);
      });
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double simulated = sim.state().time;
  const double rtf = wall > 0 ? simulated / wall : 0.0;

  double fmax = 0, fmin = rec.tension.empty() ? 0.0 : rec.tension.front();
  int imax = 0;
  for (size_t k = 0; k < rec.tension.size(); ++k) {
    if (rec.tension[k] > fmax)
      fmax = rec.tension[k], imax = static_cast<int>(k % static_cast<size_t>(n));
    fmin = std::min(fmin, rec.tension[k]);
  }
  TrackingErrors te;
  if (!rec.t.empty()) te = trackingErrors(model.motion(), rec.reference, rec.simulated);

  std::vector<std::string> files;
  if (!a.out.empty() && !rec.t.empty()) {
    writeCsv(a.out + ".csv", model, rec);
    files.push_back(a.out + ".csv");
    writePlots(a.out, model, rec);
    for (const char* p : {"_path", "_errors", "_tensions"})
      for (const char* e : {".png", ".svg"}) files.push_back(a.out + p + e);
  }
  const bool ok = res.ok() && faults == 0;

  if (a.robot.json) {
    json j = {{"robot", model.name()},
              {"exercise", a.exercise},
              {"controller", a.controller},
              {"feed_forward", a.feed_forward},
              {"bandwidth", a.bandwidth},
              {"physics_rate", a.physics_rate},
              {"control_rate", a.control_rate},
              {"hand", a.hand},
              {"duration", duration},
              {"simulated_time", simulated},
              {"wall_time", wall},
              {"real_time_factor", rtf},
              {"status", toString(res.status)},
              {"ok", ok},
              {"physics_steps", res.physics_steps},
              {"control_cycles", res.control_cycles},
              {"saturated_cycles", saturated},
              {"controller_faults", faults},
              {"tracking",
               {{"position", statsJson(te.position)}, {"orientation", statsJson(te.orientation)}}},
              {"max_tension", fmax},
              {"max_tension_cable", model.cable(imax).name},
              {"min_tension", fmin},
              {"files", files}};
    if (faults > 0) j["first_controller_fault"] = toString(firstFault);
    printJson(j);
    return ok ? 0 : 1;
  }
  fmt::print(
      "simulate {} on exercise {}: {} controller ({} feed-forward, {} rad/s), physics {} Hz, "
      "control {} Hz, hand {}\n",
      model.name(), a.exercise, a.controller, a.feed_forward, num(a.bandwidth), num(a.physics_rate),
      num(a.control_rate), a.hand);
  fmt::print("simulated {} s in {} s wall time: real-time factor {}\n", num(simulated),
             num(wall, 3), num(rtf, 3));
  if (!res.ok()) fmt::print("simulator stopped: {}\n", toString(res.status));
  fmt::print("tracking error        mean abs        RMS         SD        max\n");
  fmt::print("  position (mm)   {:>10} {:>10} {:>10} {:>10}\n",
             num(te.position.mean_absolute * 1e3, 4), num(te.position.rms * 1e3, 4),
             num(te.position.standard_deviation * 1e3, 4), num(te.position.max_absolute * 1e3, 4));
  if (te.orientation.count > 0)
    fmt::print("  orientation (deg) {:>8} {:>10} {:>10} {:>10}\n",
               num(te.orientation.mean_absolute / kDeg, 4), num(te.orientation.rms / kDeg, 4),
               num(te.orientation.standard_deviation / kDeg, 4),
               num(te.orientation.max_absolute / kDeg, 4));
  fmt::print("max tension {} N (cable {}); min tension {} N\n", num(fmax, 4),
             model.cable(imax).name, num(fmin, 4));
  fmt::print("saturated control cycles {}; controller faults {}{}\n", saturated, faults,
             faults > 0 ? fmt::format(" (first: {})", toString(firstFault)) : "");
  for (const auto& f : files) fmt::print("wrote {}\n", f);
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
                "moving-block coordinates, comma separated (default: home)");
  c->add_option("--exercise", a->exercise, "built-in exercise name or exercise file")->required();
  c->add_option("--controller", a->controller, "controller: joint (feed-forward + PID per motor)")
      ->check(CLI::IsMember({"joint"}))
      ->capture_default_str();
  c->add_option("--feed-forward", a->feed_forward, "joint controller feed-forward")
      ->check(CLI::IsMember({"none", "static", "dynamic"}))
      ->capture_default_str();
  c->add_option("--bandwidth", a->bandwidth, "joint PID bandwidth (rad/s)")->capture_default_str();
  c->add_option("--torque-limit", a->torque_limit, "motor torque limit of the PID (N m)")
      ->capture_default_str();
  c->add_option("--physics-rate", a->physics_rate, "physics rate (Hz)")->capture_default_str();
  c->add_option("--control-rate", a->control_rate, "control rate (Hz)")->capture_default_str();
  c->add_option("--hand", a->hand, "patient's hand: none, spring, push, hold")
      ->check(CLI::IsMember({"none", "spring", "push", "hold"}))
      ->capture_default_str();
  c->add_option("--hand-start", a->hand_start, "hand acts from this time (s)")
      ->capture_default_str();
  c->add_option("--hand-end", a->hand_end, "hand acts until this time (s)")->capture_default_str();
  c->add_option("--hand-force", a->hand_force, "peak push along the first axis (N)")
      ->capture_default_str();
  c->add_option("--duration", a->duration, "simulated time (s; 0: the whole exercise)")
      ->capture_default_str();
  c->add_option("--out", a->out, "write STEM.csv and STEM_{path,errors,tensions}.{png,svg}");
  c->callback([a, &rc] { rc = cmdSimulate(*a); });
}

}  // namespace cablekit::cli
