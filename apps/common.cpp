// Helpers shared by the commands of the cablekit tool: poses, blocks and robots as text/JSON.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include <iostream>
#include "cablekit/cablekit.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "format.hpp"

namespace cablekit::cli {

using nlohmann::json;

const char* exitName(FrameExit::Type t) {
  switch (t) {
    case FrameExit::Type::Eyelet:
      return "eyelet";
    case FrameExit::Type::Pulley:
      return "pulley";
    case FrameExit::Type::SwivelPulley:
      return "swivel_pulley";
  }
  return "?";
}

/// Reads a pose option in SI or mm/deg.
Pose readPose(const RobotModel& r, const std::string& text, bool mmDeg, const std::string& option) {
  const auto v = parseList(text, option);
  const int m = r.dof();
  if (static_cast<int>(v.size()) != m) {
    throw Error(fmt::format(
        "{}: robot '{}' has motion pattern {} with {} coordinates ({}{}), got {} numbers", option,
        r.name(), shortName(r.motion()), m, fmt::join(poseCoordinateNames(r.motion()), ", "),
        mmDeg ? " in mm and deg" : " in m and rad", v.size()));
  }
  Pose p(m);
  // mm are divided by 1000 (not multiplied by 1e-3): 50 mm is then exactly the double 0.05.
  for (int k = 0; k < m; ++k) {
    const double x = v[static_cast<size_t>(k)];
    p[k] = !mmDeg ? x : k < translationDof(r.motion()) ? x / 1000 : x * kDeg;
  }
  return p;
}

void warnIfOutsideBox(const RobotModel& r, const Pose& x, bool mmDeg, const std::string& option) {
  const auto names = poseCoordinateNames(r.motion());
  std::vector<std::string> out;
  bool scaledInside = true;  // would the numbers be inside the box read as mm and deg?
  for (int k = 0; k < r.dof(); ++k) {
    const bool rot = k >= translationDof(r.motion());
    const double lo = r.workspaceMin()[k], hi = r.workspaceMax()[k];
    const double f = rot ? 1 / kDeg : (mmDeg ? 1e3 : 1.0);
    const char* u = rot ? "deg" : (mmDeg ? "mm" : "m");
    if (x[k] < lo || x[k] > hi)
      out.push_back(fmt::format("{} = {} {} is outside [{}, {}] {}", names[static_cast<size_t>(k)],
                                num(x[k] * f), u, num(lo * f), num(hi * f), u));
    const double y = rot ? x[k] * kDeg : x[k] * 1e-3;
    if (y < lo || y > hi) scaledInside = false;
  }
  if (out.empty()) return;
  std::cerr << fmt::format(
      "cablekit: warning: {}: the pose lies outside robot '{}''s workspace box ({}); poses are "
      "read in {}{}\n",
      option, r.name(), fmt::join(out, "; "), mmDeg ? "mm and deg" : "m and rad",
      !mmDeg && scaledInside ? " (typed in mm and deg? add --mm-deg)" : "");
}

BlockVector readBlocks(const RobotModel& r, const std::string& text) {
  if (text.empty()) return r.homeBlocks();
  const auto v = parseList(text, "--blocks");
  if (static_cast<int>(v.size()) != r.numBlocks())
    throw Error(fmt::format("--blocks: robot '{}' has {} moving blocks, got {} numbers", r.name(),
                            r.numBlocks(), v.size()));
  BlockVector b = BlockVector::Zero(r.numBlocks());
  for (int k = 0; k < r.numBlocks(); ++k) {
    b[k] = v[static_cast<size_t>(k)];
    const Guide& g = r.blocks()[static_cast<size_t>(k)].guide;
    if (b[k] < g.min || b[k] > g.max)
      throw Error(fmt::format("--blocks: block '{}' coordinate {} is outside its travel [{}, {}]",
                              r.blocks()[static_cast<size_t>(k)].name, b[k], g.min, g.max));
  }
  return b;
}

/// Reads a wrench option (empty: zero).
Wrench readWrench(const RobotModel& r, const std::string& text, const std::string& option) {
  Wrench w = Wrench::Zero(r.dof());
  if (text.empty()) return w;
  const auto v = parseList(text, option);
  if (static_cast<int>(v.size()) != r.dof())
    throw Error(fmt::format("{}: robot '{}' needs {} wrench components, got {}", option, r.name(),
                            r.dof(), v.size()));
  for (int k = 0; k < r.dof(); ++k) w[k] = v[static_cast<size_t>(k)];
  return w;
}

/// Reads --sweep NAME,lo,hi,n (angles in deg, lengths in m or mm with --mm-deg).
Sweep readSweep(const RobotModel& r, const std::string& text, bool mmDeg,
                const std::string& reduce) {
  Sweep s;
  if (reduce == "worst")
    s.reduction = SweepReduction::Worst;
  else if (reduce == "best")
    s.reduction = SweepReduction::Best;
  else if (reduce == "mean")
    s.reduction = SweepReduction::Mean;
  else
    throw Error("--reduce: expected worst, best or mean, got '" + reduce + "'");
  if (text.empty()) return s;
  const auto comma = text.find(',');
  const std::string name = text.substr(0, comma);
  const auto names = poseCoordinateNames(r.motion());
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw Error(fmt::format("--sweep: '{}' is not a pose coordinate of '{}' ({})", name, r.name(),
                            fmt::join(names, ", ")));
  const int axis = static_cast<int>(it - names.begin());
  const auto v = comma == std::string::npos ? std::vector<double>{}
                                            : parseList(text.substr(comma + 1), "--sweep");
  if (v.size() != 3 || v[2] < 1 || v[2] > kMaxSweepSamples || v[2] != std::floor(v[2]))
    throw Error(
        fmt::format("--sweep: expected {},lo,hi,samples (samples a whole number in [1, {}])", name,
                    kMaxSweepSamples));
  const bool rot = axis >= translationDof(r.motion());
  const double unit = rot ? kDeg : (mmDeg ? 1e-3 : 1.0);
  const char* unitName = rot ? "deg" : (mmDeg ? "mm" : "m");
  if (v[0] > v[1])
    throw Error(fmt::format(
        "--sweep {}: the range runs from lo = {} {} to hi = {} {}; give lo <= hi "
        "(e.g. {},{},{},{})",
        name, num(v[0]), unitName, num(v[1]), unitName, name, num(v[1]), num(v[0]), num(v[2])));
  s.axes = {axis, -1, -1};
  s.lo = {v[0] * unit, 0, 0};
  s.hi = {v[1] * unit, 0, 0};
  s.points = {static_cast<int>(v[2]), 1, 1};
  return s;
}

json poseJson(const RobotModel& r, const Pose& p) {
  json j = json::object();
  const auto names = poseCoordinateNames(r.motion());
  for (int k = 0; k < r.dof(); ++k) j[names[static_cast<size_t>(k)]] = p[k];
  return j;
}

std::string poseText(const RobotModel& r, const Pose& p) {
  std::string s;
  const auto names = poseCoordinateNames(r.motion());
  for (int k = 0; k < r.dof(); ++k) {
    const bool rot = k >= translationDof(r.motion());
    s += fmt::format("{}{} = {} {}", k ? ", " : "", names[static_cast<size_t>(k)],
                     num(rot ? p[k] / kDeg : p[k] * 1e3, 8), rot ? "deg" : "mm");
  }
  return s;
}

json robotSummary(const RobotModel& r) {
  return {{"name", r.name()},
          {"description", r.description()},
          {"motion", fileName(r.motion())},
          {"motion_short", shortName(r.motion())},
          {"dof", r.dof()},
          {"cables", r.numCables()},
          {"blocks", r.numBlocks()},
          {"class", toString(r.actuationClass())}};
}

json robotJson(const RobotModel& r) {
  json j = robotSummary(r);
  j["source"] = r.source();
  j["pose_coordinates"] = poseCoordinateNames(r.motion());
  j["home"] = toJson(r.home());
  j["workspace"] = {{"min", toJson(r.workspaceMin())}, {"max", toJson(r.workspaceMax())}};
  j["gravity"] = toJson(r.gravity());
  j["plane_tilt"] = r.planeTilt();
  j["platform"] = {{"mass", r.platform().mass},
                   {"com", toJson(r.platform().com)},
                   {"inertia", toJson(r.platform().inertia)}};
  json cs = json::array();
  for (const Cable& c : r.cables()) {
    json e = {{"type", exitName(c.exit.type)}, {"point", toJson(c.exit.point)}};
    if (c.exit.type != FrameExit::Type::Eyelet)
      e["radius"] = c.exit.radius, e["axis"] = toJson(c.exit.axis);
    if (c.exit.type == FrameExit::Type::Pulley) e["reference"] = toJson(c.exit.reference);
    if (c.exit.block >= 0) e["block"] = r.blocks()[static_cast<size_t>(c.exit.block)].name;
    json a = {{"type", c.attachment.type == Attachment::Type::Point ? "point" : "circle"},
              {"point", toJson(c.attachment.point)}};
    if (c.attachment.type == Attachment::Type::Circle)
      a["radius"] = c.attachment.radius, a["sense"] = c.attachment.ccw ? "ccw" : "cw",
      a["reference"] = c.attachment.reference;
    json cj = {{"name", c.name},   {"exit", e},        {"attachment", a},
               {"f_min", c.f_min}, {"f_max", c.f_max}, {"ea", c.ea}};
    if (c.spring)
      cj["spring"] = {{"stiffness", c.spring->stiffness}, {"free_length", c.spring->free_length}};
    cj["winch"] = {{"drum_radius", c.winch.drum_radius},
                   {"gear_ratio", c.winch.gear_ratio},
                   {"counts_per_turn", c.winch.counts_per_turn},
                   {"inertia", c.winch.inertia}};
    // Motor limits only where the robot has them (absent: unlimited, as in the robot file).
    if (std::isfinite(c.winch.max_torque)) cj["winch"]["max_torque"] = c.winch.max_torque;
    if (std::isfinite(c.winch.max_speed)) cj["winch"]["max_speed"] = c.winch.max_speed;
    if (std::isfinite(c.winch.brake_torque)) cj["winch"]["brake_torque"] = c.winch.brake_torque;
    cs.push_back(cj);
  }
  j["cable_list"] = cs;
  json bs = json::array();
  for (const Block& b : r.blocks()) {
    bs.push_back({{"name", b.name},
                  {"guide", b.guide.type == Guide::Type::Line ? "line" : "arc"},
                  {"origin", toJson(b.guide.origin)},
                  {"direction", toJson(b.guide.direction)},
                  {"min", b.guide.min},
                  {"max", b.guide.max},
                  {"home", b.home}});
    if (std::isfinite(b.max_speed)) bs.back()["max_speed"] = b.max_speed;
    if (std::isfinite(b.max_acceleration)) bs.back()["max_acceleration"] = b.max_acceleration;
  }
  j["block_list"] = bs;
  return j;
}

namespace {

/// j with every -0.0 written as 0 (a sign of zero is noise to a reader of JSON).
json withoutNegativeZero(const json& j) {
  if (j.is_number_float()) return j.get<double>() == 0 ? json(0.0) : j;
  if (!j.is_structured()) return j;
  json out = j;
  for (auto it = out.begin(); it != out.end(); ++it) *it = withoutNegativeZero(*it);
  return out;
}

}  // namespace

void printJson(const json& j) {
  std::cout << withoutNegativeZero(j).dump(2) << "\n";
}

void printJsonLine(const json& j) {
  std::cout << withoutNegativeZero(j).dump() << "\n";
}

/// Tension limits of every cable.
std::pair<CableVector, CableVector> tensionLimits(const RobotModel& r) {
  CableVector lo(r.numCables()), hi(r.numCables());
  for (int i = 0; i < r.numCables(); ++i) lo[i] = r.cable(i).f_min, hi[i] = r.cable(i).f_max;
  return {lo, hi};
}

}  // namespace cablekit::cli

namespace cablekit::cli {

void addRobotArgs(CLI::App* c, RobotArgs& a, bool common, BlocksDefault blocks) {
  c->add_option("ROBOT", a.robot, "built-in robot name or path to a .yaml file")->required();
  if (!common) return;
  c->add_flag("--json", a.json, "print one JSON document (keys in docs/cli.md)");
  c->add_flag("--mm-deg", a.mm_deg, "read poses and lengths in mm and deg instead of m and rad");
  c->add_option("--blocks", a.blocks,
                blocks == BlocksDefault::Home
                    ? "moving-block coordinates, comma separated (default: home)"
                    : "moving-block coordinates, comma separated (default: where they track the "
                      "end-effector, thesis 3.24)");
}

}  // namespace cablekit::cli
