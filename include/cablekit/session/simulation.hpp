// One simulated exercise run, as `cablekit simulate` and the Python module's `simulate` make it
// (docs/simulate.md): the plant (plantOptions on a RunnerBackend, the scripted or following hand),
// one of the four controllers (joint PID, operational PD, the force tunnel of thesis 5.6.4, the
// virtual wall of 5.7) with its task sequencing, the Session, and the measures and verdict over
// its record. Offline: builds throw cablekit::Error naming the setting; the run itself does not
// allocate per cycle.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "cablekit/control/controller.hpp"
#include "cablekit/control/wall_experiment.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/session/measures.hpp"
#include "cablekit/session/record.hpp"
#include "cablekit/trajectory/trajectory.hpp"

namespace cablekit {

/// How error messages spell a setting: as a command-line option (`--hand-start`) or as the
/// field / keyword argument (`hand_start`).
enum class SettingSpelling { Keyword, CommandLine };

/// Every setting of a simulated run; SI units; NaN means unset (the controller's default).
struct SimulationOptions {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  std::string controller = "joint";  ///< joint, force, tunnel or wall.
  double physics_rate = 10000.0;     ///< Hz.
  double control_rate = 1000.0;      ///< Hz; physics_rate / control_rate must be whole.
  double duration = 0.0;             ///< Simulated time (s); 0: the controller's default.
  int repeat = 1;                    ///< Cycles of a closed exercise (ISO 9283 needs >= 2).
  double tilt = kUnset;              ///< Table tilt replacing the robot's (rad; planar only).
  double cable_damping = kUnset;     ///< Cable damping time (s); unset: plantOptions().
  double friction = kUnset;          ///< Viscous winch friction (N m s/rad); unset: 1e-4.
  bool check = true;                 ///< Refuse an exercise the robot cannot follow.
  /// Verdict bound on the position error (m); unset: 0.05, or the workspace box's diagonal for
  /// controllers that leave the hand free (tunnel, wall).
  double max_error = kUnset;
  double max_angle_error = 0.5235987755982988;  ///< Verdict bound on the angle error (rad).
  BlockVector blocks;                           ///< Fixed blocks; empty: home.
  bool track_blocks = false;  ///< The blocks follow the end-effector (thesis 3.24).
  // The patient's hand.
  std::string hand;  ///< none, spring, push, hold, follow; empty: follow for wall, else none.
  double hand_start = 1.0, hand_end = 2.0;  ///< When spring, push and hold act (s).
  double hand_force = 5.0;                  ///< push: peak force along the first axis (N).
  double hand_stiffness = WallExperiment{}.hand_stiffness;  ///< follow: N/m (5.7 subject).
  double hand_damping = WallExperiment{}.hand_damping;      ///< follow: N s/m.
  // Joint controller.
  std::string feed_forward = "dynamic";  ///< none, static, dynamic.
  double bandwidth = 25.0;               ///< PID bandwidth (rad/s).
  double torque_limit = 10.0;            ///< PID torque limit (N m).
  std::string drive = "torque";          ///< torque, or voltage (DC motors behind a bridge).
  double supply = 12.0;                  ///< voltage: bridge supply (V).
  double bridge_drop = 2.0;              ///< voltage: drop across the bridge (V), L298N.
  double current_limit = 2.0;            ///< voltage: current limit of the torque (A).
  int pwm_bits = 8;                      ///< voltage: PWM resolution (0: continuous).
  // Force controllers (force, tunnel, wall).
  std::string scaling = "scale_about_base";  ///< none, clamp, scale, scale_about_base.
  bool gravity_compensation = true;          ///< Cables hold the in-plane weight (5.46).
  double stiffness = 2000.0;                 ///< force: PD stiffness (N/m).
  double damping = kUnset;                   ///< force: PD damping (N s/m); unset: 0.
  double velocity_filter = 50.0;             ///< force: velocity estimate cut-off (Hz).
  double tension_lag = kUnset;  ///< Tension lag in the pose estimate (s); unset: 0.03 wall, 0.
  double f_min = kUnset, f_max = kUnset;  ///< Tension bounds (N); unset: the robot's, 5.7's.
  // Tunnel (thesis 5.6.4) and wall (5.7).
  double wall_stiffness = kUnset;  ///< N/m; unset: 1000 (tunnel), 10000 (wall).
  double tunnel_time = 4.0, delay1 = 2.0, delay2 = 1.0;  ///< tunnel: s.
  double radius = 0.02;        ///< tunnel: radius r of the start and end circles (m).
  std::optional<Vec2> start;   ///< tunnel: start point (m); unset: the end-effector.
  std::optional<Vec2> target;  ///< tunnel: one target (m); unset: the rest points in turn.
  double wall_angle = 120.0 * 0.017453292519943295;     ///< wall: boundary's polar angle (rad).
  SettingSpelling spelling = SettingSpelling::Keyword;  ///< How errors name the settings.
  /// The name of setting `key` (a field above) as `spelling` writes it.
  std::string name(std::string_view key) const;
};

/// One figure of a controller's report: a number, a count, a flag, a text or a list.
using ReportValue = std::variant<double, long, bool, std::string, std::vector<double>>;
/// A named figure; a dotted key ("tunnel.time") belongs to a group.
struct ReportEntry {
  std::string key;
  ReportValue value;
};

/// Wall forces smaller than this (N) have no reliable direction: the wall's angle errors skip them.
inline constexpr double kWallMinForce = 20.0;

/// What a simulated run gives.
struct SimulationResult {
  std::string robot, exercise, controller, hand;
  double plane_tilt = 0.0;                       ///< rad.
  double cable_damping_time = 0.0;               ///< s, as simulated.
  double viscous_friction = 0.0;                 ///< N m s/rad, as simulated.
  double duration = 0.0;                         ///< Planned simulated time (s).
  double simulated_time = 0.0, wall_time = 0.0;  ///< s.
  long physics_steps = 0, control_cycles = 0;
  SimulatorStatus status = SimulatorStatus::Ok;
  SessionRecord record;  ///< t, reference, simulated, tension, ..., extra (extra_columns).
  std::vector<std::string> extra_columns;  ///< The controller's columns of `extra`.
  TrackingErrors tracking;                 ///< Ennaiem Table 4.
  TensionExtrema tension;
  BlockGuideAngle block_angle;             ///< thesis 3.24.
  std::vector<PoseMeasure> pose_measures;  ///< ISO 9283, CUBE^2 eq. (12).
  RunVerdict verdict;
  ControllerSpec spec;  ///< The controller as built.
  ControllerCounters counters;
  bool controller_ok = true;         ///< No controller fault.
  std::vector<ReportEntry> figures;  ///< The controller's own figures.
  std::vector<std::string> summary;  ///< The controller's report in words, one line each.
  /// tunnel: the targets in order and the start point when one was given (m).
  std::vector<Vec2> tunnel_targets;
  std::optional<Vec2> tunnel_start;
  bool ok = false;  ///< Simulator ok, no controller fault, verdict ok.
};

/// The default exercise of a controller (tunnel: polygon_sophia3; wall: wall_5_7); empty for
/// joint and force, which need one.
std::string defaultSimulationExercise(const std::string& controller);
/// An exercise by name or file, including the wall's 5.7 path (wall_5_7); throws naming it.
Trajectory loadSimulationExercise(const std::string& name);

/// Runs `exercise` (named `name` in the report) with the options on the robot; throws
/// cablekit::Error naming the setting that is wrong, before anything runs.
SimulationResult simulateExercise(const RobotModel& robot, const Trajectory& exercise,
                                  const std::string& name, const SimulationOptions& options);

}  // namespace cablekit
