// The named pose indices of `cablekit workspace` and of task conditions: closure, feasibility,
// tensions, capacity, angle, condition number, dexterity, inertial isotropy, power, iF, iM, iI,
// stiffness (thesis ch. 2; Ennaiem (9), (12); docs/analysis.md, docs/cli.md).
#pragma once

#include <string>
#include <vector>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"
#include "cablekit/workspace/grid.hpp"

namespace cablekit {

/// What the tension-dependent indices use: bounds, a wrench to exert and a box about it.
struct PoseIndexSettings {
  CableVector f_min, f_max;  ///< Tension bounds per cable (N).
  Wrench wrench;             ///< Wrench the cables exert (feasible, tension, capacity).
  Wrench box;                ///< Half-widths of the required wrench box (capacity).
};
/// The model's tension bounds, a zero wrench and a zero box.
PoseIndexSettings poseIndexSettings(const RobotModel& model);

/// A named pose index: one channel, NaN where undefined.
struct PoseIndex {
  std::string name;   ///< e.g. "iF".
  std::string label;  ///< What it is, with its unit and source.
  PoseFunction f;     ///< Value at a pose from its kinematics (one channel).
};

/// Names of the pose indices in their documented order.
const std::vector<std::string>& poseIndexNames();
/// Every pose index with these settings (the settings are copied into the functions).
std::vector<PoseIndex> poseIndices(const PoseIndexSettings& settings);
/// Empty when name is a pose index, otherwise the error naming the closest valid name.
std::string unknownPoseIndex(const std::string& name);
/// The pose index called name; throws cablekit::Error naming the closest valid name.
PoseIndex poseIndex(const std::string& name, const PoseIndexSettings& settings);

}  // namespace cablekit
