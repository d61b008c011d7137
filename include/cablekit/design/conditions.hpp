// Task conditions: constraints and objective terms on the analysis layer's pose indices, along the
// task's trajectory or over a workspace region (issue 4; docs/task-design.md, "Task conditions").
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"
#include "cablekit/workspace/grid.hpp"

namespace cablekit {

/// One condition on a named pose index (workspace/pose_indices.hpp).
struct TaskCondition {
  /// Where the index is taken.
  enum class Domain {
    Trajectory,  ///< At the task's trajectory poses (the evaluator's samples).
    Region,      ///< Over the grid `region` (rectangle, box or circle, optional sweep).
  };
  /// How the values reduce to the condition's value.
  enum class Reduction {
    Min,      ///< Smallest value; NaN if the index is undefined at some pose.
    Mean,     ///< Mean; NaN if the index is undefined at some pose.
    Max,      ///< Largest defined value; NaN if undefined everywhere.
    Measure,  ///< Region: regionMeasure above `threshold` (m^2 or m^3); trajectory: the fraction
              ///< of poses where the index is defined and >= `threshold`.
  };
  /// Constraint on the value.
  enum class Bound {
    None,     ///< No constraint (objective term only).
    AtLeast,  ///< value >= limit.
    AtMost,   ///< value <= limit.
  };
  /// Objective term added to F (19).
  enum class Goal {
    None,      ///< No term.
    Minimise,  ///< + weight * value.
    Maximise,  ///< - weight * value.
  };

  std::string index;  ///< Pose index name ("iF", "dexterity", ...).
  Domain domain = Domain::Trajectory;
  GridSpec region;  ///< Domain::Region: the grid (its base pose: the robot's home when empty).
  Reduction reduction = Reduction::Min;
  /// Reduction::Measure: where the index >= threshold counts (-inf: where it is defined).
  double threshold = -std::numeric_limits<double>::infinity();
  Bound bound = Bound::None;
  double limit = 0.0;  ///< Bound's value (the index's unit, or m^2, m^3, fraction for Measure).
  Goal goal = Goal::None;
  double weight = 0.0;  ///< Goal's weight (>= 0).
  Wrench wrench;        ///< Wrench for feasible, tension, capacity (empty: zero).
  Wrench box;           ///< Box half-widths for capacity (empty: zero).

  /// Empty when valid for the motion pattern's robots, otherwise what is wrong.
  std::string validate(MotionPattern motion) const;
  /// The condition in the grammar of parseTaskCondition for robots of the motion pattern.
  std::string text(MotionPattern motion) const;
};

/// "min", "mean", "max", "measure".
const char* toString(TaskCondition::Reduction r);

/// Parses a condition of the grammar of docs/task-design.md, e.g. "iF >= 5 along trajectory",
/// "maximise 0.1 dexterity mean along trajectory", "closure measure >= 0.1 over
/// rect:-0.2,0.2,-0.2,0.2 points:21 sweep:theta,-30,30,7". Angles of sweeps in deg, else SI.
/// Throws cablekit::Error naming the bad token.
TaskCondition parseTaskCondition(const std::string& text, MotionPattern motion);

/// Value of one condition for one design, as TaskEvaluation reports it.
struct ConditionResult {
  double value = 0.0;     ///< The reduced index (NaN when undefined).
  bool satisfied = true;  ///< The bound holds (true without a bound).
  bool binding = false;   ///< Violated, or within 1 % of the limit's scale of it (active).
  double penalty = 0.0;   ///< psi-type penalty of a violated bound (docs/task-design.md).
  double term = 0.0;      ///< Objective term: +- weight * value (0 when undefined).
};

/// Values of the condition's index at a list of poses (blocks placed by trackingBlocks, as on
/// grids), NaN where inverse kinematics fails or the index is undefined.
std::vector<double> conditionValues(const RobotModel& model, const TaskCondition& c,
                                    const std::vector<Pose>& poses);
/// The reduced value of the condition for a model (trajectory poses for Domain::Trajectory, the
/// region's grid on one thread for Domain::Region).
double conditionValue(const RobotModel& model, const TaskCondition& c,
                      const std::vector<Pose>& trajectory);
/// Penalty, binding and objective term of a condition value; psi the penalty of (15)-(17),
/// graded: psi (1 + min(1, shortfall / scale)) with scale = |limit| (1 when the limit is 0),
/// flat: psi; an undefined value with a bound costs 2 psi (or psi flat); with only a goal, psi.
ConditionResult conditionResult(const TaskCondition& c, double value, double psi, bool graded);

}  // namespace cablekit
