// cablekit autotune: CUBE^2's autotuning to home (Sec. 6, Fig. 15a) on the simulated device with
// the camera in the loop (docs/vision.md, "Autotuning"): from one start pose, from the six critical
// poses for the repeatability experiment (Sec. 7, eq. (12), Table 6, beside ISO 9283), or from
// random start poses in the workspace.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "cablekit/control/force_control.hpp"
#include "cablekit/device/runtime.hpp"
#include "cablekit/device/vision.hpp"
#include "cablekit/device/vision_pose_source.hpp"
#include "cablekit/dynamics/measures.hpp"
#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

struct AutotuneArgs {
  std::string robot, backend = "sim", from, pose_source = "vision", camera = "cube2_webcam";
  bool mm_deg = false, json = false;
  int repeatability = 0, random = 0, max_iterations = 5;
  double tolerance_mm = 2.0, noise = 2.0, blur = 0.5, light = 1.0, encoder_offset = 0.5;
  unsigned seed = 1;
};

/// One autotuning from a start pose.
struct Outcome {
  Pose start;
  bool done = false;        ///< The runtime reached waiting for commands.
  bool ok = false;          ///< Done within the tolerance and the iterations.
  std::string cause;        ///< The transition that ended autotuning.
  int iterations = 0;       ///< Locate-move iterations.
  double time = 0.0;        ///< From enable to the end of autotuning (s).
  double home_error = 0.0;  ///< True distance from home at the end (m).
  Pose attained;            ///< True pose at the end.
  long frames = 0, found = 0;
};

/// Autotunes the simulated device from `start` (encoder zeros and the camera's noise from seed).
Outcome autotuneFrom(const RobotModel& model, const Pose& start, unsigned seed,
                     const AutotuneArgs& a) {
  Outcome o;
  o.start = start;
  const RuntimeOptions ro = runtimeDefaults(model);
  SimulatedBackendOptions so = simulatedDeviceOptions(model, ro);
  so.seed = seed;
  so.encoder_offset_turns = a.encoder_offset;
  VisionPoseSourceOptions vo;
  vo.camera = a.camera;
  vo.render.noise = a.noise;
  vo.render.blur = a.blur;
  vo.render.light = a.light;
  vo.render.seed = 1000003ull * seed;
  std::unique_ptr<VisionPoseSource> vision;
  if (a.pose_source == "vision") {
    vision = std::make_unique<VisionPoseSource>(model, vo);
    so.pose_source = PoseSourceKind::Vision;
    so.vision = vision.get();
  }
  CableVector f;
  if (!restTensions(model, start, model.planeTilt(), model.device().limits.f_min,
                    model.device().limits.f_max, f))
    throw Error(fmt::format("--from {}: no tensions within the device's bounds hold it at rest",
                            poseText(model, start)));
  SimulatedBackend backend(model, so, start, f);
  Runtime rt(model, backend, ro);
  auto step = [&] {
    rt.cycle();
    backend.advance();
  };
  step();
  HostCommand enable;
  enable.event = DeviceEvent::Enable;
  rt.command(enable);
  step();
  const double t0 = rt.row().time;
  const long limit = std::lround((model.device().calibration.autotune_timeout + 2.0) / so.period);
  for (long k = 0; k < limit && rt.state() == DeviceState::Autotuning; ++k) step();
  o.time = rt.row().time - t0;
  RuntimeEvent e;
  while (rt.nextEvent(e))
    if (e.kind == RuntimeEvent::Kind::Transition && e.from == DeviceState::Autotuning)
      o.cause = e.cause;
  o.done = rt.state() == DeviceState::WaitingForCommands;
  if (o.done)  // the hold at home after the encoders' reset, as the exercises start from it
    for (long k = 0; k < std::lround(0.3 / so.period); ++k) step();
  o.iterations = rt.autotuneIterations();
  o.attained = backend.trueState()->pose;
  const int nt = translationDof(model.motion());
  o.home_error = (o.attained.head(nt) - model.home().head(nt)).norm();
  o.ok = o.done && o.iterations <= a.max_iterations && o.home_error <= a.tolerance_mm * 1e-3;
  if (vision) o.frames = vision->frames(), o.found = vision->found();
  return o;
}

/// The six critical poses (Sec. 7): the workspace box's limits along +-X, +-Y, +-Z, the rest of
/// the pose at home.
std::vector<Pose> criticalPoses(const RobotModel& model) {
  const Pose& lo = model.device().limits.workspace_min;  // the robot's box unless the device's
  const Pose& hi = model.device().limits.workspace_max;
  std::vector<Pose> out;
  for (int i = 0; i < 3; ++i)
    for (const Pose* b : {&hi, &lo}) {
      Pose x = model.home();
      x[i] = (*b)[i];
      out.push_back(x);
    }
  return out;
}

/// M start poses uniform in the workspace box's translations at the home orientation (CUBE^2
/// cannot rest tilted: its cables hold no orientation but home's at rest), seeded; poses that no
/// tensions within the device's bounds hold at rest (a platform cannot be left there) are drawn
/// again and counted in `redrawn`.
std::vector<Pose> randomPoses(const RobotModel& model, int m, unsigned seed, int& redrawn) {
  const Pose& lo = model.device().limits.workspace_min;  // the robot's box unless the device's
  const Pose& hi = model.device().limits.workspace_max;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pose> out;
  redrawn = 0;
  while (static_cast<int>(out.size()) < m) {
    Pose x = model.home();
    for (int i = 0; i < translationDof(model.motion()); ++i)
      x[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
    CableVector f;
    if (restTensions(model, x, model.planeTilt(), model.device().limits.f_min,
                     model.device().limits.f_max, f))
      out.push_back(x);
    else if (++redrawn > 100 * m)
      throw Error("--random: too few poses of the workspace box can be held at rest");
  }
  return out;
}

json outcomeJson(const RobotModel& model, const Outcome& o) {
  return {{"start", poseJson(model, o.start)},
          {"ok", o.ok},
          {"done", o.done},
          {"cause", o.cause},
          {"iterations", o.iterations},
          {"home_error_mm", o.home_error * 1e3},
          {"time_s", o.time},
          {"frames", o.frames},
          {"frames_found", o.found},
          {"attained", poseJson(model, o.attained)}};
}

std::string verdict(const Outcome& o, const AutotuneArgs& a) {
  if (o.ok) return "ok";
  if (!o.done) return fmt::format("FAILED: autotuning stopped ({})", o.cause);
  if (o.iterations > a.max_iterations)
    return fmt::format("FAILED: {} locate-move iterations, more than {}", o.iterations,
                       a.max_iterations);
  return fmt::format("FAILED: {:.3f} mm from home, more than {} mm", o.home_error * 1e3,
                     a.tolerance_mm);
}

/// Median and maximum of values.
std::pair<double, double> medianMax(std::vector<double> v) {
  const Distribution d = distribution(std::move(v));
  return {d.median, d.max};
}

/// The summary of many autotunings: successes, the distributions of iterations, error and time.
json summaryJson(const std::vector<Outcome>& runs) {
  std::vector<double> it, err, time;
  int ok = 0;
  for (const Outcome& o : runs) {
    ok += o.ok;
    it.push_back(o.iterations);
    err.push_back(o.home_error * 1e3);
    time.push_back(o.time);
  }
  const auto [itMed, itMax] = medianMax(it);
  const auto [eMed, eMax] = medianMax(err);
  const auto [tMed, tMax] = medianMax(time);
  return {{"runs", runs.size()},
          {"ok", ok},
          {"iterations", {{"median", itMed}, {"max", itMax}}},
          {"home_error_mm", {{"median", eMed}, {"max", eMax}}},
          {"time_s", {{"median", tMed}, {"max", tMax}}}};
}

void printSummary(const json& s, const char* what) {
  fmt::print(
      "{}: {} of {} ok; iterations median {}, max {}; home error median {:.3f} mm, max {:.3f} mm; "
      "time median {:.2f} s, max {:.2f} s\n",
      what, s["ok"].get<int>(), s["runs"].get<size_t>(), s["iterations"]["median"].get<double>(),
      s["iterations"]["max"].get<double>(), s["home_error_mm"]["median"].get<double>(),
      s["home_error_mm"]["max"].get<double>(), s["time_s"]["median"].get<double>(),
      s["time_s"]["max"].get<double>());
}

/// The frame's height (the cable exits' extent along z): Table 6's normalisation.
double frameHeight(const RobotModel& model) {
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < model.numCables(); ++i) {
    lo = std::min(lo, model.cable(i).exit.point.z());
    hi = std::max(hi, model.cable(i).exit.point.z());
  }
  return hi - lo;
}

/// Eq. (12) per axis, Table 6's normalisation and ISO 9283 AP and RP at home, over the runs that
/// reached home (a stopped run's pose is not an attempt at home); null with fewer than two.
json repeatabilityJson(const RobotModel& model, const std::vector<Outcome>& runs) {
  std::vector<Pose> att;
  for (const Outcome& o : runs)
    if (o.done) att.push_back(o.attained);
  if (att.size() < 2) return nullptr;
  const AxisRepeatability ax = axisRepeatability(model.motion(), att);
  const Iso9283Result iso = iso9283(model.motion(), model.home(), att);
  const double H = frameHeight(model);
  json axes = json::array();
  const char* names[3] = {"x", "y", "z"};
  double rss = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double pct = 100.0 * ax.repeatability[i] / H;
    rss += pct * pct;
    axes.push_back({{"axis", names[i]},
                    {"L_mm", ax.mean_deviation[i] * 1e3},
                    {"S_mm", ax.deviation_sd[i] * 1e3},
                    {"R_mm", ax.repeatability[i] * 1e3},
                    {"R_percent_of_height", pct}});
  }
  return {{"attained", att.size()},
          {"left_out", runs.size() - att.size()},
          {"height_mm", H * 1e3},
          {"eq12", axes},
          {"R_percent_rss", std::sqrt(rss)},
          {"iso9283",
           {{"AP_mm", iso.accuracy * 1e3},
            {"AP_axes_mm",
             {iso.accuracy_axes[0] * 1e3, iso.accuracy_axes[1] * 1e3, iso.accuracy_axes[2] * 1e3}},
            {"l_mm", iso.mean_distance * 1e3},
            {"S_l_mm", iso.distance_deviation * 1e3},
            {"RP_mm", iso.repeatability * 1e3}}}};
}

void printRepeatability(const json& r) {
  fmt::print(
      "repeatability at home over {} autotunings (eq. (12) per axis, Table 6's "
      "normalisation on the frame's height {:.0f} mm):\n",
      r["attained"].get<size_t>(), r["height_mm"].get<double>());
  if (r["left_out"].get<size_t>() > 0)
    fmt::print("  ({} autotunings that stopped before home left out)\n",
               r["left_out"].get<size_t>());
  fmt::print("  axis   L (mm)   S (mm)   R = L + 3S (mm)   R (% of height)   paper (Table 6)\n");
  const char* paper[3] = {"L 5.80  S 2.26  R +-1.83 %", "L 10.9  S 6.81  R +-4.03 %",
                          "L 10.16 S 8.62  R +-4.80 %"};
  for (size_t i = 0; i < 3; ++i) {
    const json& a = r["eq12"][i];
    fmt::print("  {}    {:8.4f} {:8.4f} {:12.4f}      {:12.4f}        {}\n",
               a["axis"].get<std::string>(), a["L_mm"].get<double>(), a["S_mm"].get<double>(),
               a["R_mm"].get<double>(), a["R_percent_of_height"].get<double>(), paper[i]);
  }
  fmt::print("  root sum of squares of the three: {:.4f} % (paper: 6.53 %)\n",
             r["R_percent_rss"].get<double>());
  const json& iso = r["iso9283"];
  fmt::print(
      "ISO 9283 at home: AP_P = {:.4f} mm (AP_x {:.4f}, AP_y {:.4f}, AP_z {:.4f}), "
      "l = {:.4f} mm, S_l = {:.4f} mm, RP_l = l + 3 S_l = {:.4f} mm\n",
      iso["AP_mm"].get<double>(), iso["AP_axes_mm"][0].get<double>(),
      iso["AP_axes_mm"][1].get<double>(), iso["AP_axes_mm"][2].get<double>(),
      iso["l_mm"].get<double>(), iso["S_l_mm"].get<double>(), iso["RP_mm"].get<double>());
}

int cmdAutotune(const AutotuneArgs& a) {
  const RobotModel model = loadRobot(a.robot);
  if (model.device().calibration.kind != CalibrationKind::Autotune)
    throw Error(fmt::format("robot {}: its calibration is {}, not autotune", model.name(),
                            fileName(model.device().calibration.kind)));
  if (a.backend != "sim")
    throw Error(
        fmt::format("--backend {}: autotune runs on the simulated device (sim) only", a.backend));
  if (a.pose_source != "vision" && a.pose_source != "noisy")
    throw Error(fmt::format("--pose-source {}: expected vision or noisy", a.pose_source));
  if (a.repeatability < 0 || a.random < 0) throw Error("--repeatability, --random: must be >= 0");
  if (!a.from.empty() && (a.repeatability > 0 || a.random > 0))
    throw Error("--from: not with --repeatability or --random (they choose the start poses)");
  if (a.repeatability == 1)
    throw Error("--repeatability 1: ISO 9283 needs at least 2 cycles per pose");

  std::vector<Outcome> runs;
  json out;
  bool ok = true;
  if (a.repeatability > 0 || a.random > 0) {
    std::vector<Pose> starts;
    for (const Pose& x : criticalPoses(model))
      for (int k = 0; k < a.repeatability; ++k) starts.push_back(x);
    int redrawn = 0;
    const std::vector<Pose> rnd = randomPoses(model, a.random, a.seed, redrawn);
    starts.insert(starts.end(), rnd.begin(), rnd.end());
    unsigned seed = a.seed;
    for (const Pose& x : starts) {
      runs.push_back(autotuneFrom(model, x, seed++, a));
      const Outcome& o = runs.back();
      ok = ok && o.ok;
      if (!a.json)
        fmt::print("from {}: {} iteration(s), {:.3f} mm from home, {:.2f} s: {}\n",
                   poseText(model, x), o.iterations, o.home_error * 1e3, o.time, verdict(o, a));
    }
    const size_t nCrit = static_cast<size_t>(6 * a.repeatability);
    const std::vector<Outcome> crit(runs.begin(), runs.begin() + static_cast<long>(nCrit));
    const std::vector<Outcome> rand(runs.begin() + static_cast<long>(nCrit), runs.end());
    out["runs"] = json::array();
    for (const Outcome& o : runs) out["runs"].push_back(outcomeJson(model, o));
    if (!crit.empty()) {
      out["critical"] = summaryJson(crit);
      out["repeatability"] = repeatabilityJson(model, crit);
    }
    if (!rand.empty()) {
      out["random"] = summaryJson(rand);
      out["random"]["redrawn"] = redrawn;
    }
    out["all"] = summaryJson(runs);
    if (!a.json) {
      if (!crit.empty()) {
        printSummary(out["critical"], "six critical poses");
        if (out["repeatability"].is_null())
          fmt::print("repeatability: fewer than two autotunings reached home, none computed\n");
        else
          printRepeatability(out["repeatability"]);
      }
      if (!rand.empty())
        printSummary(
            out["random"],
            fmt::format("{} random poses ({} drawn again: not holdable at rest)", a.random, redrawn)
                .c_str());
    }
  } else {
    const Pose start = a.from.empty() ? model.home() : readPose(model, a.from, a.mm_deg, "--from");
    warnIfOutsideBox(model, start, a.mm_deg, "--from");
    runs.push_back(autotuneFrom(model, start, a.seed, a));
    const Outcome& o = runs.back();
    ok = o.ok;
    out = outcomeJson(model, o);
    if (!a.json) {
      fmt::print("autotuning {} from {} ({} pose source)\n", model.name(), poseText(model, start),
                 a.pose_source);
      fmt::print("locate-move iterations: {}\n", o.iterations);
      fmt::print("final home error: {:.3f} mm (true position)\n", o.home_error * 1e3);
      fmt::print("time: {:.2f} s (simulated)\n", o.time);
      if (o.frames > 0)
        fmt::print("camera frames: {} rendered, {} with a pose\n", o.frames, o.found);
    }
  }
  out["verdict"] = ok ? "ok" : "FAILED";
  if (a.json) {
    printJson(out);
  } else if (runs.size() == 1) {
    fmt::print("verdict: {}\n", verdict(runs.front(), a));
  } else {
    fmt::print("verdict: {}\n", ok ? "ok (every run within the tolerance and the iterations)"
                                   : "FAILED (a run above did not reach home as required)");
  }
  return ok ? 0 : 1;
}

}  // namespace

void addAutotuneCommands(CLI::App& app, int& rc) {
  auto a = std::make_shared<AutotuneArgs>();
  CLI::App* c = app.add_subcommand(
      "autotune",
      "CUBE^2's autotuning to home with the camera in the loop; repeatability (docs/vision.md)");
  c->add_option("robot", a->robot, "built-in robot name or robot .yaml file (calibration autotune)")
      ->required();
  c->add_option("--backend", a->backend, "drives: sim (the simulated device)")
      ->capture_default_str();
  c->add_option("--from", a->from, "start pose (m, rad; mm, deg with --mm-deg; default home)");
  c->add_flag("--mm-deg", a->mm_deg, "--from in mm and degrees");
  c->add_option("--pose-source", a->pose_source,
                "vision (rendered frames through the camera, the marker pipeline) or noisy (the "
                "true pose plus the device's pose_noise)")
      ->capture_default_str();
  c->add_option("--camera", a->camera, "camera of the vision pose source")->capture_default_str();
  c->add_option("--repeatability", a->repeatability,
                "N autotunings from each of the six critical poses: eq. (12), Table 6, ISO 9283");
  c->add_option("--random", a->random, "M autotunings from random start poses in the workspace");
  c->add_option("--seed", a->seed, "seed of the first run (encoder zeros, noise, random poses)")
      ->capture_default_str();
  c->add_option("--noise", a->noise, "camera noise (grey levels)")->capture_default_str();
  c->add_option("--blur", a->blur, "camera defocus (px)")->capture_default_str();
  c->add_option("--light", a->light, "light gain")->capture_default_str();
  c->add_option("--encoder-offset", a->encoder_offset,
                "power-up encoder zero offsets within +- this many turns")
      ->capture_default_str();
  c->add_option("--tolerance-mm", a->tolerance_mm, "a run is ok within this of home (mm)")
      ->capture_default_str();
  c->add_option("--max-iterations", a->max_iterations, "a run is ok within this many iterations")
      ->capture_default_str();
  c->add_flag("--json", a->json, "JSON");
  c->callback([a, &rc] { rc = cmdAutotune(*a); });
}

}  // namespace cablekit::cli
