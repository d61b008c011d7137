// cablekit draw: a drawing of the robot at a pose (docs/cli.md), optionally with its cables
// coloured by the minimum-norm tensions that hold the platform's weight.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cablekit/cablekit.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "drawing.hpp"
#include "format.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

struct DrawArgs : RobotArgs {
  std::string pose, out;
  bool tensions = false;
};

/// The minimum-norm tensions within the cables' limits whose wrench balances the platform's
/// weight (effective gravity, table tilt included) at pose x with blocks s.
CableVector holdingTensions(const RobotModel& r, const Pose& x, const BlockVector& s) {
  KinematicsData d(r);
  if (const KinematicsStatus st = inverseKinematics(r, x, s, d); st != KinematicsStatus::Ok)
    throw Error(fmt::format("--tensions: robot '{}' at pose ({}): {}", r.name(), poseText(r, x),
                            toString(st)));
  Wrench g = Wrench::Zero(r.dof());
  gravityWrench(r, d.rotation, r.effectiveGravity(), g);
  const auto [lo, hi] = tensionLimits(r);
  MinimumNormResult mn;
  minimumNormTensions(d.A, Wrench(-g), lo, hi, TensionOptions{}, mn);
  if (!(mn.ok() && mn.f.allFinite()))
    throw Error(fmt::format(
        "--tensions: no tensions within the cables' limits hold robot '{}' at pose ({}) "
        "(min-norm: {}); draw it without --tensions",
        r.name(), poseText(r, x), toString(mn.status)));
  return mn.f;
}

int cmdDraw(const DrawArgs& a) {
  const RobotModel r = loadRobot(a.robot);
  RobotState s;
  s.pose = a.pose.empty() ? r.home() : readPose(r, a.pose, a.mm_deg, "--pose");
  warnIfOutsideBox(r, s.pose, a.mm_deg, "--pose");
  s.blocks = readBlocks(r, a.blocks);
  if (a.tensions) s.tensions = holdingTensions(r, s.pose, s.blocks);
  const std::string stem = a.out.empty() ? r.name() : a.out;
  std::string title = fmt::format("{} at {}", r.name(), poseText(r, s.pose));
  if (a.tensions) title += " (min-norm tensions holding the platform)";
  drawRobot(r, s, title, stem);
  const json files = {stem + ".png", stem + ".svg"};
  if (a.json) {
    printJson({{"robot", r.name()},
               {"pose", toJson(s.pose)},
               {"blocks", toJson(s.blocks)},
               {"method", a.tensions ? json("min-norm") : json(nullptr)},
               {"tensions", a.tensions ? toJson(s.tensions) : json(nullptr)},
               {"files", files}});
    return 0;
  }
  fmt::print("robot {} at {}\n", r.name(), poseText(r, s.pose));
  if (a.tensions)
    for (int i = 0; i < r.numCables(); ++i)
      fmt::print("  {:<8} {} N\n", r.cable(i).name, num(s.tensions[i], 4));
  fmt::print("wrote {}.png, {}.svg\n", stem, stem);
  return 0;
}

}  // namespace

void addDrawCommands(CLI::App& app, int& rc) {
  auto a = std::make_shared<DrawArgs>();
  auto* c = app.add_subcommand("draw", "draw the robot at a pose (PNG and SVG)");
  addRobotArgs(c, *a);
  c->add_option("--pose", a->pose, "pose (default: home)");
  c->add_flag("--tensions", a->tensions,
              "colour the cables by the min-norm tensions that hold the platform's weight");
  c->add_option("--out", a->out, "write STEM.png and STEM.svg (default: the robot's name)");
  c->callback([a, &rc] { rc = cmdDraw(*a); });
}

}  // namespace cablekit::cli
