// cablekit simulate, shared pieces (docs/simulate.md): the options, the set-up every controller
// shares (robot, exercise, drives, simulator), and what each controller of
// simulate_controllers.cpp adds to the library's Session that cmd_simulate.cpp runs: its library
// Controller, task sequencing, the record's reference and extra columns, its report and plots.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cablekit/control/controller.hpp"
#include "cablekit/control/drives.hpp"
#include "cablekit/control/wall_experiment.hpp"
#include "cablekit/dynamics/run.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/session/measures.hpp"
#include "cablekit/trajectory/trajectory.hpp"
#include "common.hpp"

namespace cablekit::cli {

/// Not given on the command line: the controller's own default.
inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

/// Every option of `cablekit simulate`.
struct SimulateArgs {
  RobotArgs robot;
  std::string exercise;  ///< Empty: the controller's default exercise (tunnel, wall).
  std::string controller = "joint";
  double physics_rate = 10000.0;
  double control_rate = 1000.0;
  double duration = 0.0;
  int repeat = 1;
  double tilt_deg = kUnset;  ///< Table tilt replacing the robot file's (deg).
  /// The plant, whoever controls it: cable damping time (s) and viscous winch friction
  /// (N m s/rad); unset: plantOptions() (40 ms capped by the stiffest mode, 1e-4).
  double cable_damping = kUnset, friction = kUnset;
  std::string out;
  bool no_check = false;  ///< Run an exercise the robot cannot follow (docs/simulate.md).
  /// Verdict: position error beyond it means divergence (mm); unset: 50 mm, or the workspace box's
  /// diagonal for controllers that leave the hand free (tunnel, wall).
  double max_error_mm = kUnset;
  double max_angle_error = 30.0;  ///< Verdict: orientation error beyond it (deg).
  std::string animate;            ///< --animate STEM: STEM.gif of the run.
  // Hand.
  std::string hand;  ///< Empty: follow for wall, none otherwise.
  double hand_start = 1.0, hand_end = 2.0, hand_force = 5.0;
  double hand_stiffness = WallExperiment{}.hand_stiffness;  ///< follow (N/m), 5.7 subject.
  double hand_damping = WallExperiment{}.hand_damping;      ///< follow (N s/m).
  // Joint controller.
  double bandwidth = 25.0;
  double torque_limit = 10.0;
  std::string feed_forward = "dynamic";
  std::string drive = "torque";  ///< joint: torque, or voltage (DC gear-motors behind a bridge).
  double supply = 12.0;          ///< voltage: bridge supply (V).
  double bridge_drop = 2.0;      ///< voltage: drop across the bridge's switches (V), L298N.
  double current_limit = 2.0;    ///< voltage: current the PID's torque is limited to (A).
  int pwm_bits = 8;              ///< voltage: PWM resolution (bits; 0: continuous).
  // Force controllers.
  std::string scaling = "scale_about_base";
  std::string gravity_compensation = "on";
  double stiffness = 2000.0;      ///< Force controller: PD stiffness (N/m).
  double damping = kUnset;        ///< Force controller: PD damping (N s/m); unset: 0.
  double velocity_filter = 50.0;  ///< Cut-off of the velocity estimate (Hz).
  double tension_lag = kUnset;  ///< Lag of the tensions in the elongation compensation (s); unset:
                                ///< 0.03 for wall, 0 otherwise (docs/control.md).
  double f_min = kUnset, f_max = kUnset;  ///< Tension bounds (N); unset: robot's or 5.7's.
  // Tunnel.
  double wall_stiffness = kUnset;  ///< N/mm; unset: 1 (tunnel), 10 (wall).
  double tunnel_time = 4.0, delay1 = 2.0, delay2 = 1.0, radius_mm = 20.0;
  std::string start_mm, target_mm;
  // Wall.
  double wall_angle_deg = 120.0;
};

/// What every controller shares; built once by cmd_simulate.cpp.
struct SimSetup {
  const SimulateArgs& args;
  const RobotModel& model;
  const Trajectory& exercise;  ///< The reference (one cycle).
  std::string exercise_name;
  const DriveMap& drives;
  Simulator& sim;
  BlockVector blocks;         ///< Fixed blocks, or the start of the tracking ones (track_blocks).
  bool track_blocks = false;  ///< --blocks track: the blocks follow the end-effector (3.24).
  double dt = 1e-3;           ///< Control period (s).
  double tilt = 0;            ///< The simulated table tilt (rad).
  double cycle_time = 0;      ///< Duration of one exercise cycle (s).
  /// The exercise's time at simulated time t: t from its start, wrapped into one cycle with
  /// --repeat.
  double exerciseTime(double t) const noexcept {
    if (args.repeat > 1 && cycle_time > 0) t -= cycle_time * std::floor(t / cycle_time);
    return exercise.startTime() + t;
  }
};

/// One text line and one JSON entry per figure a controller reports.
struct Report {
  nlohmann::json json = nlohmann::json::object();
  std::vector<std::string> lines;
};

/// A controller of `cablekit simulate`: built from the set-up (throws cablekit::Error naming the
/// option); the Session calls beforeUpdate() and its library controller at the control rate and
/// observe() after each cycle, none of which allocates.
class SimController {
 public:
  virtual ~SimController() = default;
  /// Tensions the run starts with at the start pose (the simulator is reset at rest with them).
  virtual CableVector initialTensions(const Pose& start) = 0;
  /// The library controller the Session updates.
  virtual Controller& controller() = 0;
  /// Before each update: the next task's goal (tunnel). Real-time.
  virtual void beforeUpdate(const SensorReadings& in) noexcept { (void)in; }
  /// After each cycle: the reference pose at the simulator's time (for the record), and any
  /// per-controller statistics from the simulator's state. Real-time.
  virtual void observe(const Simulator& sim, double t_exercise, Pose& reference) noexcept = 0;
  /// Names of the extra CSV columns and their values for the last observed cycle.
  virtual std::vector<std::string> extraColumns() const { return {}; }
  virtual void extraValues(std::vector<double>& row) const { (void)row; }
  /// Controller-specific figures and settings; `ok` false makes the exit status 1.
  virtual void report(Report& r, bool& ok) const = 0;
  /// Extra plots from the simulated poses and the recorded extra columns (stem_*.{png,svg});
  /// returns the files.
  virtual std::vector<std::string> plots(const std::string& stem, const std::vector<double>& t,
                                         const std::vector<Pose>& simulated,
                                         const std::vector<double>& extra) const {
    (void)stem, (void)t, (void)simulated, (void)extra;
    return {};
  }
  /// False for controllers that leave the hand free about the reference (tunnel, wall): their
  /// position error does not measure divergence.
  virtual bool tracksReference() const { return true; }
  /// The highest tensions the controller works to (N per cable; the verdict's f_max); empty: the
  /// cables' f_max.
  virtual CableVector tensionLimits() const { return {}; }
  /// Simulated time when --duration is 0, for `repeat` cycles of an exercise of duration T.
  virtual double defaultDuration(double T, int repeat) const { return T * repeat; }
  /// True when the controller schedules the ISO 9283 poses itself (events()); otherwise they are
  /// the exercise's rest points at every cycle.
  virtual bool schedulesMeasures() const { return false; }
  /// The poses the controller scheduled for ISO 9283.
  const std::vector<PoseVisit>& events() const { return events_; }

 protected:
  std::vector<PoseVisit> events_;
};

/// A figure's title naming the robot and the exercise, e.g. "ennaiem, ennaiem_figure8: cable
/// tensions".
std::string runTitle(const RobotModel& model, const std::string& exercise, const std::string& what);

/// Default exercise of a controller when --exercise is not given (empty: --exercise required).
std::string defaultExercise(const std::string& controller);

/// The controller named by --controller.
std::unique_ptr<SimController> makeController(const SimSetup& s);
/// The trajectory of a controller's default exercise that is not a file (the wall's 5.7 path);
/// empty when the name is an ordinary exercise.
Trajectory builtinControllerExercise(const std::string& name);

}  // namespace cablekit::cli
