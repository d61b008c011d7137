// Helpers shared by the commands of the cablekit tool: poses, blocks and robots as text/JSON.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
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
  for (int k = 0; k < m; ++k)
    p[k] =
        v[static_cast<size_t>(k)] * (mmDeg ? (k < translationDof(r.motion()) ? 1e-3 : kDeg) : 1.0);
  return p;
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
  }
  j["block_list"] = bs;
  return j;
}

void printJson(const json& j) {
  std::cout << j.dump(2) << "\n";
}

/// Tension limits of every cable.
std::pair<CableVector, CableVector> tensionLimits(const RobotModel& r) {
  CableVector lo(r.numCables()), hi(r.numCables());
  for (int i = 0; i < r.numCables(); ++i) lo[i] = r.cable(i).f_min, hi[i] = r.cable(i).f_max;
  return {lo, hi};
}

}  // namespace cablekit::cli

namespace cablekit::cli {

void addRobotArgs(CLI::App* c, RobotArgs& a, bool common) {
  c->add_option("ROBOT", a.robot, "built-in robot name or path to a .yaml file")->required();
  if (!common) return;
  c->add_flag("--json", a.json, "print one JSON document (keys in docs/cli.md)");
  c->add_flag("--mm-deg", a.mm_deg, "read poses and lengths in mm and deg instead of m and rad");
  c->add_option("--blocks", a.blocks, "moving-block coordinates, comma separated (default: home)");
}

}  // namespace cablekit::cli
