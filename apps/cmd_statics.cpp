// cablekit tensions, indices.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cablekit/cablekit.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

int cmdTensions(const std::string& robot, const std::string& poseText_, const std::string& blocks,
                const std::string& wrenchText, const std::string& method, bool mmDeg, bool asJson) {
  const RobotModel r = loadRobot(robot);
  const Pose x = poseText_.empty() ? r.home() : readPose(r, poseText_, mmDeg, "--pose");
  warnIfOutsideBox(r, x, mmDeg, "--pose");
  const BlockVector s = blocks.empty() ? trackingBlocks(r, x) : readBlocks(r, blocks);
  KinematicsData d(r);
  if (const KinematicsStatus st = inverseKinematics(r, x, s, d); st != KinematicsStatus::Ok)
    throw Error(fmt::format("tensions: robot '{}' at pose ({}): {}", r.name(), poseText(r, x),
                            toString(st)));
  Wrench w = Wrench::Zero(r.dof());
  if (!wrenchText.empty()) {
    const auto v = parseList(wrenchText, "--wrench");
    if (static_cast<int>(v.size()) != r.dof())
      throw Error(fmt::format("--wrench: robot '{}' needs {} wrench components, got {}", r.name(),
                              r.dof(), v.size()));
    for (int k = 0; k < r.dof(); ++k) w[k] = v[static_cast<size_t>(k)];
  }
  const auto [lo, hi] = tensionLimits(r);
  TensionResult res;
  if (method == "min-norm" || method == "nearest") {
    MinimumNormResult mn;
    if (method == "min-norm")
      minimumNormTensions(d.A, w, lo, hi, TensionOptions{}, mn);
    else
      nearestTensions(d.A, w, lo, hi, CableVector(0.5 * (lo + hi)), TensionOptions{}, mn);
    res = mn;
  } else if (method == "crpm") {
    crpmClosedFormTensions(d.A, w, lo, hi, res);
  } else if (method == "pott") {
    pottClosedFormTensions(d.A, w, lo, hi, res);
  } else if (method == "pott-improved") {
    improvedPottClosedFormTensions(d.A, w, lo, hi, res);
  } else if (method == "null-space") {
    NullSpaceResult ns;
    nullSpaceTensions(d.A, w, lo, hi, LambdaChoice::Centre, ns);
    res = ns;
  } else {
    throw Error(
        "--method: expected min-norm, nearest, crpm, pott, pott-improved or null-space, got '" +
        method + "'");
  }
  // Tensions only when the method found them: a failed solve's f is a placeholder, not an answer.
  const bool found = res.ok() && res.f.allFinite() && std::isfinite(res.residual);
  if (asJson) {
    printJson({{"robot", r.name()},
               {"pose", toJson(x)},
               {"wrench", toJson(w)},
               {"method", method},
               {"status", toString(res.status)},
               {"tensions", found ? toJson(res.f) : json(nullptr)},
               {"residual", std::isfinite(res.residual) ? json(res.residual) : json(nullptr)},
               {"f_min", toJson(lo)},
               {"f_max", toJson(hi)}});
    return found ? 0 : 3;
  }
  fmt::print("robot {} at {}; cables exert wrench [{}]\n", r.name(), poseText(r, x),
             fmt::join(std::vector<double>(w.data(), w.data() + w.size()), ", "));
  if (!found) {
    fmt::print("method {}: {}; no tensions found (limits {} N)\n", method, toString(res.status),
               [&] {
                 std::vector<std::string> l;
                 for (int i = 0; i < r.numCables(); ++i)
                   l.push_back(fmt::format("{}..{}", num(lo[i]), num(hi[i])));
                 return fmt::format("{}", fmt::join(l, ", "));
               }());
    return 3;
  }
  fmt::print("method {}: {}\n", method, toString(res.status));
  for (int i = 0; i < r.numCables(); ++i)
    fmt::print("  {:<12} {:>10} N   [{}, {}]\n", r.cable(i).name, num(res.f[i], 6), num(lo[i]),
               num(hi[i]));
  fmt::print("residual |A f - w| = {}\n", num(res.residual, 3));
  return 0;
}

int cmdIndices(const std::string& robot, const std::string& poseText_, const std::string& blocks,
               bool mmDeg, bool asJson) {
  const RobotModel r = loadRobot(robot);
  const Pose x = poseText_.empty() ? r.home() : readPose(r, poseText_, mmDeg, "--pose");
  warnIfOutsideBox(r, x, mmDeg, "--pose");
  const BlockVector s = blocks.empty() ? trackingBlocks(r, x) : readBlocks(r, blocks);
  KinematicsData d(r);
  if (const KinematicsStatus st = inverseKinematics(r, x, s, d); st != KinematicsStatus::Ok)
    throw Error(fmt::format("indices: robot '{}' at pose ({}): {}", r.name(), poseText(r, x),
                            toString(st)));
  json j = {{"robot", r.name()}, {"pose", toJson(x)}};
  // Each index: compute first, then record the value or why there is none.
  auto put = [&](const char* key, auto&& compute) {
    double v = 0;
    const IndexStatus st = compute(v);
    j[key] = st == IndexStatus::Ok ? json(v) : json(nullptr);
    if (st != IndexStatus::Ok) j[std::string(key) + "_status"] = toString(st);
  };
  put("dexterity", [&](double& v) { return dexterity(r, d, DexterityOptions{}, v); });
  put("inertial", [&](double& v) { return inertialIsotropy(r, d, InertiaOptions{}, v); });
  put("stiffness", [&](double& v) { return stiffnessRatio(r, d, StiffnessOptions{}, v); });
  j["characteristic_length"] = characteristicLength(r, d);
  j["wrench_closure"] = wrenchClosure(d.A).closed();
  {  // thesis 2.3 with the model's tension bounds, and (2.7)
    const auto [lo, hi] = tensionLimits(r);
    WrenchSetWorkspace ws;
    ManipulabilityIndices mi;
    const bool ok =
        availableWrenchSet(d.A, lo, hi, ws) == WrenchSetStatus::Ok &&
        manipulabilityIndices(ws, forceDimensions(r.motion()), mi) == WrenchSetStatus::Ok;
    const bool moments = forceDimensions(r.motion()) < r.dof();
    j["iF"] = ok ? json(mi.force) : json(nullptr);
    j["iM"] = ok && moments ? json(mi.moment) : json(nullptr);
    j["iI"] = ok && std::isfinite(mi.coupling) ? json(mi.coupling) : json(nullptr);
    PowerDissipation pd;
    j["P"] = powerDissipation(r, d, PowerOptions{}, pd) == PowerStatus::Ok ? json(pd.ratio)
                                                                           : json(nullptr);
  }
  if (asJson) {
    printJson(j);
    return 0;
  }
  fmt::print("robot {} at {}\n", r.name(), poseText(r, x));
  for (const char* k : {"dexterity", "inertial", "stiffness"}) {
    if (j[k].is_null())
      fmt::print("  {:<22} n/a ({})\n", k, j[std::string(k) + "_status"].get<std::string>());
    else
      fmt::print("  {:<22} {}\n", k, num(j[k].get<double>()));
  }
  fmt::print("  {:<22} {} mm\n", "characteristic length",
             num(j["characteristic_length"].get<double>() * 1e3));
  fmt::print("  {:<22} {}\n", "wrench closure", j["wrench_closure"].get<bool>() ? "yes" : "no");
  const char* units[] = {"N", "N m", "", ""};
  int u = 0;
  for (const char* k : {"iF", "iM", "iI", "P"}) {
    const std::string label = std::string(k) + (u == 3 ? " (P/P_min)" : "");
    if (j[k].is_null())
      fmt::print("  {:<22} n/a\n", label);
    else
      fmt::print("  {:<22} {} {}\n", label, num(j[k].get<double>()), units[u]);
    ++u;
  }
  return 0;
}
}  // namespace

}  // namespace cablekit::cli

namespace cablekit::cli {

void addStaticsCommands(CLI::App& app, int& rc) {
  struct Args : RobotArgs {
    std::string pose, wrench, method = "min-norm";
  };
  auto a = std::make_shared<Args>();
  auto* tensions = app.add_subcommand("tensions", "cable tensions that exert a wrench at a pose");
  addRobotArgs(tensions, *a, true, BlocksDefault::Tracking);
  tensions->add_option("--pose", a->pose, "pose (default: home)");
  tensions->add_option("--wrench", a->wrench,
                       "wrench the cables exert, in the pattern's wrench coordinates (default 0)");
  tensions->add_option("--method", a->method,
                       "min-norm, nearest, crpm, pott, pott-improved or null-space");
  tensions->callback([a, &rc] {
    rc = cmdTensions(a->robot, a->pose, a->blocks, a->wrench, a->method, a->mm_deg, a->json);
  });
  auto* indices = app.add_subcommand("indices", "performance indices at a pose");
  addRobotArgs(indices, *a, true, BlocksDefault::Tracking);
  indices->add_option("--pose", a->pose, "pose (default: home)");
  indices->callback(
      [a, &rc] { rc = cmdIndices(a->robot, a->pose, a->blocks, a->mm_deg, a->json); });
}

}  // namespace cablekit::cli
