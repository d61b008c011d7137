// The device description of a robot (the `device:` section of its YAML, docs/robot-format.md):
// the sensors, brakes, safety limits, fault thresholds and calibration/homing steps the runtime
// needs to run the robot with a patient (thesis 4.9-4.11, 5.3.2, 5.4, 5.6.3; CUBE^2 Sec. 5-6).
// Immutable data, part of RobotSpec; SI units.
#pragma once

#include <string>
#include <vector>

#include "cablekit/types.hpp"

namespace cablekit {

/// An inductive proximity switch beside a block's guide (thesis 4.11.3): on while the block is
/// within half its width of the position.
struct ProximitySwitch {
  std::string name;       ///< Unique name.
  int block = 0;          ///< Index of the block whose trolley it senses.
  double position = 0.0;  ///< Block coordinate at the switch's centre (m or rad).
  double width = 0.004;   ///< Length of the sensed zone (m or rad): on within +-width/2.
};

/// A limit switch at a dead point of a block's travel (thesis 4.11.3): on beyond the position.
struct LimitSwitch {
  std::string name;       ///< Unique name.
  int block = 0;          ///< Index of the block.
  double position = 0.0;  ///< Block coordinate where it trips (m or rad).
  bool upper = true;      ///< True: trips at s >= position; false: at s <= position.
};

/// What the device senses besides the motor encoders.
struct DeviceSensors {
  std::vector<ProximitySwitch> proximity;  ///< Proximity switches (homing, trolley checks).
  std::vector<LimitSwitch> limits;         ///< Limit switches at the dead points.
  bool potentiometer = false;              ///< Table-tilt potentiometer (thesis 4.11.4).
  int emergency_buttons = 1;               ///< Emergency buttons on the safety circuit (>= 1).
  bool pose_source = false;                ///< An external pose measurement (CUBE^2's camera).
};

/// Limits the runtime enforces last, whatever a controller asks (SAFETY.md "Limits last").
struct DeviceLimits {
  /// Tension bounds sent to the drives (N), per cable; empty: the cables' f_min / f_max.
  CableVector f_min, f_max;
  double max_speed = 0.5;  ///< End-effector translational speed limit (m/s).
  /// Box the end-effector must stay in (pose coordinates); empty: the robot's workspace box.
  Pose workspace_min, workspace_max;
  double max_interaction_force = 80.0;  ///< Force between device and limb (N): SAFETY.md.
  double max_motor_speed = 400.0;       ///< Motor speed limit (rad/s).
};

/// Thresholds of the fault rules (docs/safety.md lists each rule and its observability delay).
struct FaultThresholds {
  /// Torque-mode encoders: a window of this many cycles with zero variance means disconnected
  /// (thesis 5.4.1.3); 0: the rule is off (stiff cables or self-locking gears keep a motor still).
  int encoder_window = 50;
  /// Position-mode axes: following error window (m of cable or of block travel, CiA 402 0x6065)
  /// held for this time (s, 0x6066).
  double following_error = 0.005;
  double following_error_time = 0.02;
  int drive_lost_cycles = 3;  ///< No fresh reading for this many cycles: drive lost.
  double slack_time = 0.005;  ///< Tension below f_min / 2 for this long (s): cable slack.
  /// The tension rules (slack, over-force) low-pass the tensions from the drives' torques over
  /// this time constant (s; torque ripple, current noise); 0: as read.
  double tension_filter = 0.01;
  /// Forward-kinematics residual (m) above which the cable set is inconsistent: cable broken.
  double fk_residual = 0.003;
  /// A motor turning faster than this while its cable should be taut: running free (rad/s at the
  /// A drum turning faster than this (rad/s; the motor's speed over the gear ratio) in torque
  /// mode: it runs free, its cable is broken.
  double free_run_speed = 200.0;
  /// A silent proximity switch is a fault once the trolley is this far inside its zone (m).
  double proximity_margin = 0.002;
  /// How far outside the workspace box the estimated pose may be before it is a fault: the
  /// controller's tracking error along an exercise that touches the box (m; rad for angles).
  double workspace_margin = 0.002;
  double workspace_margin_angle = 0.035;
  /// A control cycle later than this fraction of the period past its deadline: watchdog.
  double watchdog_overrun = 0.5;
};

/// How the device finds its encoders' zero after power-up.
enum class CalibrationKind {
  KnownHome,   ///< The end-effector is at home at power-up: the encoders are zeroed there.
  TablePoint,  ///< Sophia-3: screw homing, then the two-step calibration of thesis 5.6.3.
  Autotune,    ///< CUBE^2: an external pose source drives a PID to home, encoders reset there.
};
/// Name used in files: "known_home", "table_point", "autotune".
const char* fileName(CalibrationKind k);

/// Calibration and homing steps with their parameters.
struct CalibrationSpec {
  CalibrationKind kind = CalibrationKind::KnownHome;
  // TablePoint (thesis 5.3.2, 5.6.3).
  int homing_block = 0;               ///< Block homed on its proximity switch.
  int homing_switch = 0;              ///< Index into DeviceSensors::proximity.
  double homing_coarse_speed = 0.05;  ///< Search speed toward the switch (m/s).
  double homing_fine_speed = 0.005;   ///< Speed of the fine search off the switch (m/s).
  double home_offset = 0.0;        ///< Block coordinate assigned at the switch's edge (m or rad).
  double hold_tension = 5.0;       ///< Tension the torque-mode motors hold meanwhile (N).
  Pose reference_point;            ///< Table point of the first step (5.23).
  double calibration_block = 0.0;  ///< Homing block's coordinate in the first step (m or rad).
  double second_step_tension = 20.0;  ///< Tension raised to after release (N), (5.26).
  double tension_ramp_time = 1.0;     ///< Time to raise it (s).
  // Autotune (CUBE^2 Sec. 6).
  double home_tolerance = 0.0005;  ///< Pose source within this distance of home: done (m).
  double autotune_timeout = 30.0;  ///< Give up after this long (s).
  double pose_noise = 0.0002;      ///< Standard deviation of the simulated pose source (m).
};

struct RobotSpec;

/// Everything the runtime knows about a device beyond its kinematics.
struct DeviceSpec {
  DeviceSensors sensors;
  /// Motors with a brake (entry i: cable i's motor); engaged when the drives are inhibited. Empty:
  /// a brake on every motor.
  std::vector<bool> brakes;
  DeviceLimits limits;
  FaultThresholds faults;
  CalibrationSpec calibration;
  double control_rate = 1000.0;  ///< Control loop rate (Hz).
};

/// spec's device (or the default one) with every default filled in: tension limits from the
/// cables, the workspace box from the robot's, a brake on every motor; throws cablekit::Error
/// naming the key that is wrong (device.limits.f_max, ...).
DeviceSpec completedDevice(const RobotSpec& spec);

}  // namespace cablekit
