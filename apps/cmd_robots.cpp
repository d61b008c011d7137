// cablekit robots, cablekit show.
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

int cmdRobots(bool asJson) {
  json list = json::array();
  for (const auto& n : builtinRobotNames()) {
    try {
      list.push_back(robotSummary(loadRobot(n)));
    } catch (const Error& e) {
      list.push_back({{"name", n}, {"error", e.what()}});
    }
  }
  if (asJson) {
    printJson(list);
    return 0;
  }
  fmt::print("{:<10} {:<6} {:>3} {:>6} {:<5}  {}\n", "name", "motion", "dof", "cables", "class",
             "description");
  for (const auto& r : list) {
    if (r.contains("error")) {
      fmt::print("{:<10} error: {}\n", r["name"].get<std::string>(), r["error"].get<std::string>());
      continue;
    }
    std::string desc = r["description"].get<std::string>();
    if (desc.size() > 72) desc = desc.substr(0, 69) + "...";
    fmt::print("{:<10} {:<6} {:>3} {:>6} {:<5}  {}\n", r["name"].get<std::string>(),
               r["motion_short"].get<std::string>(), r["dof"].get<int>(), r["cables"].get<int>(),
               r["class"].get<std::string>(), desc);
  }
  return 0;
}

int cmdShow(const std::string& robot, bool asJson) {
  const RobotModel r = loadRobot(robot);
  if (asJson) {
    printJson(robotJson(r));
    return 0;
  }
  fmt::print("robot {}: {}\n", r.name(), r.description());
  if (!r.source().empty()) fmt::print("source: {}\n", r.source());
  fmt::print("motion pattern {} ({}), {} DOF, pose coordinates ({})\n", fileName(r.motion()),
             shortName(r.motion()), r.dof(), fmt::join(poseCoordinateNames(r.motion()), ", "));
  fmt::print("{} cables ({}), {} moving blocks\n", r.numCables(), toString(r.actuationClass()),
             r.numBlocks());
  fmt::print("home: {}\n", poseText(r, r.home()));
  fmt::print("workspace box: [{}] .. [{}]\n", poseText(r, r.workspaceMin()),
             poseText(r, r.workspaceMax()));
  fmt::print("platform: mass {} kg; gravity [{}] m/s^2; table tilt {} deg\n",
             num(r.platform().mass),
             fmt::join(std::vector<double>(r.gravity().data(), r.gravity().data() + 3), ", "),
             num(r.planeTilt() / kDeg));
  fmt::print("\n{:<12} {:<13} {:>28} {:>9}  {:<22} {:>7} {:>7} {:>10}\n", "cable", "exit",
             "exit point [mm]", "r [mm]", "attachment [mm]", "fmin N", "fmax N", "EA N");
  for (const Cable& c : r.cables()) {
    const Vec3 e = c.exit.point * 1e3, a = c.attachment.point * 1e3;
    std::string ex = exitName(c.exit.type);
    if (c.exit.block >= 0) ex += "@" + r.blocks()[static_cast<size_t>(c.exit.block)].name;
    fmt::print("{:<12} {:<13} {:>28} {:>9}  {:<22} {:>7} {:>7} {:>10}\n", c.name, ex,
               fmt::format("({}, {}, {})", num(e.x(), 5), num(e.y(), 5), num(e.z(), 5)),
               c.exit.type == FrameExit::Type::Eyelet ? "-" : num(c.exit.radius * 1e3, 5),
               fmt::format("{}({}, {}, {})",
                           c.attachment.type == Attachment::Type::Circle ? "circle " : "",
                           num(a.x(), 4), num(a.y(), 4), num(a.z(), 4)),
               num(c.f_min, 4), num(c.f_max, 4), c.ea > 0 ? num(c.ea, 5) : "rigid");
  }
  for (const Block& b : r.blocks()) {
    fmt::print("block {}: {} guide, travel [{}, {}] {}, home {}\n", b.name,
               b.guide.type == Guide::Type::Line ? "line" : "arc", num(b.guide.min),
               num(b.guide.max), b.guide.type == Guide::Type::Line ? "m" : "rad", num(b.home));
  }
  return 0;
}
}  // namespace

}  // namespace cablekit::cli

namespace cablekit::cli {

void addRobotCommands(CLI::App& app, int& rc) {
  auto a = std::make_shared<RobotArgs>();
  auto* robots = app.add_subcommand("robots", "list the built-in robots");
  robots->add_flag("--json", a->json, "print a JSON list of objects with name");
  robots->callback([a, &rc] { rc = cmdRobots(a->json); });
  auto* show = app.add_subcommand("show", "describe a robot");
  addRobotArgs(show, *a, false);
  show->add_flag("--json", a->json, "print one JSON document");
  show->callback([a, &rc] { rc = cmdShow(a->robot, a->json); });
}

}  // namespace cablekit::cli
