// Helpers shared by the commands of the cablekit tool: poses, blocks and robots as text and JSON.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <utility>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"
#include "cablekit/workspace/grid.hpp"

namespace cablekit::cli {

/// Radians per degree.
inline constexpr double kDeg = std::numbers::pi / 180.0;

/// File-format name of a frame exit type.
const char* exitName(FrameExit::Type t);
/// Reads a pose option in SI or mm/deg; throws naming the option and the expected coordinates.
Pose readPose(const RobotModel& r, const std::string& text, bool mmDeg, const std::string& option);
/// Warns on stderr when x lies outside the robot's workspace box (suggesting --mm-deg when the
/// numbers fit the box as mm and deg).
void warnIfOutsideBox(const RobotModel& r, const Pose& x, bool mmDeg, const std::string& option);
/// Reads --blocks (empty: the home blocks); throws when a value is outside its guide's travel.
BlockVector readBlocks(const RobotModel& r, const std::string& text);
/// Most orientation samples --sweep accepts.
inline constexpr int kMaxSweepSamples = 100000;
/// Reads a wrench option (empty: zero); throws naming the option on a wrong count.
Wrench readWrench(const RobotModel& r, const std::string& text, const std::string& option);
/// Reads --sweep NAME,lo,hi,n (angles in deg, lengths in m or mm with --mm-deg) and --reduce.
Sweep readSweep(const RobotModel& r, const std::string& text, bool mmDeg,
                const std::string& reduce);
/// A pose as a JSON object keyed by the pattern's coordinate names.
nlohmann::json poseJson(const RobotModel& r, const Pose& p);
/// A pose as "x = 1 mm, theta = 2 deg".
std::string poseText(const RobotModel& r, const Pose& p);
/// Name, motion, DOF, cables, blocks and class of a robot.
nlohmann::json robotSummary(const RobotModel& r);
/// Everything the robot file says, as JSON.
nlohmann::json robotJson(const RobotModel& r);
/// Prints a JSON document, indented, on stdout.
void printJson(const nlohmann::json& j);
/// Prints j on one line (JSON lines), without -0.0.
void printJsonLine(const nlohmann::json& j);
/// Tension limits (f_min, f_max) of every cable.
std::pair<CableVector, CableVector> tensionLimits(const RobotModel& r);

/// Options most robot commands share.
struct RobotArgs {
  std::string robot;    ///< Built-in name or .yaml path.
  bool json = false;    ///< --json.
  bool mm_deg = false;  ///< --mm-deg.
  std::string blocks;   ///< --blocks.
};
/// Where moving blocks are when --blocks is not given: home, or tracking the end-effector
/// (trackingBlocks, thesis 3.24).
enum class BlocksDefault { Home, Tracking };
/// Adds ROBOT (required) and, with `common`, --json, --mm-deg and --blocks (its help naming the
/// default).
void addRobotArgs(CLI::App* c, RobotArgs& a, bool common = true,
                  BlocksDefault blocks = BlocksDefault::Home);

}  // namespace cablekit::cli
