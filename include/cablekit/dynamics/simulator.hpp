// Forward simulation of a cable robot: rigid platform (platform.hpp), unilateral elastic cables
// (logarithmic strain, thesis 5.20-5.21), winches with inertia and friction (kinematics/
// winch_map.hpp), motors with the torque and speed limits of the robot's winches, brakes, DC
// gear-motors driven by voltage through an H-bridge, moving pulley-blocks on position-mode axes,
// fixed-step semi-implicit Euler integration (default 10 kHz). Equations: docs/dynamics.md. step()
// is real-time: noexcept, allocation-free, returns a status and on failure leaves the state as it
// was.
#pragma once

#include <bitset>
#include <limits>
#include <string>
#include <vector>

#include "cablekit/dynamics/platform.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/kinematics/winch_map.hpp"
#include "cablekit/model/drive_io.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// A brushed DC gear-motor behind an H-bridge (CUBE^2: 12 V motors, 1:150 reducer, L298N bridge,
/// paper Sec. 5). The gear ratio is the winch's. Motor-side constants; the defaults are assumed
/// values for a 12 V, 37 mm gear-motor of that class (the paper gives none): stall current
/// 12 V / R = 5.5 A, no-load speed 12 V / k_e = 1050 rad/s at the motor (67 rpm after 1:150).
struct DcMotor {
  double supply_voltage = 12.0;  ///< Bridge supply V_s (V).
  /// Voltage lost across the bridge's switches while conducting (V): the armature sees
  /// d (V_s - drop) for PWM duty d. 0 for ideal switches (the L298N's bipolar stages drop 2-3 V).
  double bridge_drop = 0.0;
  double resistance = 2.2;            ///< Armature resistance R (ohm).
  double inductance = 0.0;            ///< Armature inductance L (H); 0: i = (v - k_e w) / R.
  double torque_constant = 0.0114;    ///< k_t (N m/A).
  double back_emf_constant = 0.0114;  ///< k_e (V s/rad); equals k_t in SI for an ideal motor.
  double gear_efficiency = 1.0;       ///< eta in (0, 1]: the drum receives eta G k_t i.
  /// Returns an empty string when valid, otherwise what is wrong.
  std::string validate() const;
};

/// The position-mode axis that moves each pulley-block along its guide (Sophia-3: a servomotor on a
/// ball screw, thesis 4.4, 4.11.3): the drive's position loop is a first-order lag toward the
/// set-point, s' = (s_cmd - s) / time_constant, within the block's max_speed and
/// max_acceleration (the robot's block data). The cable load on the block is taken by the screw
/// (its reaction is not simulated).
struct BlockServo {
  /// Closed-loop time constant of the position loop (s): 10 ms (assumed: a 16 Hz position
  /// bandwidth for a servo drive on a ball screw; the thesis gives none).
  double time_constant = 0.01;
  /// Returns an empty string when valid, otherwise what is wrong.
  std::string validate() const;
};

/// PWM duty that makes motor m deliver motor torque tau (N m, positive winds in) at motor speed
/// q_dot (rad/s, positive pays out) in steady current (L di/dt = 0): the inverse of the armature
/// law, d = (R tau / (eta k_t) - k_e q_dot) / (V_s - drop), clamped to [-1, 1]. Lets a torque
/// controller drive DriveMode::Voltage (docs/dynamics.md, "DC gear-motors"). Real-time.
double dutyForTorque(const DcMotor& m, double tau, double q_dot) noexcept;
/// Steady motor torque (N m) of PWM duty d at motor speed q_dot: eta k_t (d (V_s - drop) +
/// k_e q_dot) / R, the armature law dutyForTorque inverts (before its clamp). Real-time.
double torqueForDuty(const DcMotor& m, double d, double q_dot) noexcept;

/// Settings of a Simulator; the same for every cable. Defaults are the ones listed here. The motor
/// limits (torque, speed, brake) and the block axes' limits come from the robot (Winch, Block).
struct SimulatorOptions {
  double time_step = 1e-4;  ///< Physics step h (s): 10 kHz.
  /// EA (N) for cables the model calls inextensible (no EA, no spring): 2e4 N, a stiff cable
  /// (the stiffest cable and lightest drum set omega h, which should stay well below 1).
  double rigid_cable_ea = 2e4;
  /// Stiffness-proportional cable damping (s): axial damping coefficient = this times k_i.
  double cable_damping_time = 0.0;
  double viscous_friction = 0.0;  ///< Viscous winch friction at the drum (N m s/rad).
  double coulomb_friction = 0.0;  ///< Coulomb winch friction at the drum (N m).
  /// Drum speed (rad/s) over which Coulomb friction rises smoothly: tau_c tanh(w / this).
  double coulomb_smoothing_speed = 1e-2;
  double drum_radius_if_unknown = 0.01;    ///< Used where the model's drum radius is 0 (m).
  double winch_inertia_if_unknown = 1e-4;  ///< Used where the model's inertia is 0 (kg m^2).
  DcMotor dc_motor;                        ///< The motors of DriveMode::Voltage.
  BlockServo block_servo;  ///< The position loop of the moving pulley-blocks' axes (every block).
  /// Returns an empty string when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Outcome of a simulator step.
enum class SimulatorStatus {
  Ok,                ///< Step taken.
  WrongSize,         ///< An input has the wrong size.
  NonFinite,         ///< An input is NaN or infinite, or the state became so (step refused).
  KinematicsFailed,  ///< inverseKinematics failed at the current pose.
  Singular,          ///< Singular mass matrix or pose-rate map (pitch at +-pi/2).
};
/// Readable name of a status.
const char* toString(SimulatorStatus s);

/// The simulated state; motor angles follow motorAngle() (positive pays cable out).
struct SimulatorState {
  double time = 0.0;        ///< s.
  Pose pose;                ///< Platform pose coordinates.
  Twist twist;              ///< Platform twist (platform.hpp).
  CableVector motor_angle;  ///< Motor angle q_i (rad), 0 when the cable is unstretched at home.
  CableVector motor_speed;  ///< q_i' (rad/s).
  /// Armature currents i_i (A) of DriveMode::Voltage, positive winding in; empty means zero.
  CableVector motor_current;
  BlockVector block;        ///< Block coordinates s_k (m or rad); empty in setState: home.
  BlockVector block_speed;  ///< s_k' (m/s or rad/s); empty in setState: zero.
  /// Set-points the block axes hold (the last commanded); empty in setState: block.
  BlockVector block_setpoint;
};

/// What the last step computed at the start of the step (the forces that moved the state).
struct SimulatorOutputs {
  CableVector tension;  ///< f_i = max(0, k_i e_i + c_i e_i') for e_i > 0, else 0 (N).
  CableVector stretch;  ///< e_i = l_i - l0_i - L0_i (m); negative when slack.
  /// Small-signal axial stiffness dl/df inverted, 1/k = l0 e^{f/EA}/EA + 1/k_spring (N/m), 0 slack.
  CableVector stiffness;
  CableVector length;  ///< Geometric length l_i from inverseKinematics (m).
  /// Motor torque (N m): the commanded one after the torque limit, or k_t i in voltage mode.
  CableVector motor_torque;
  CableVector armature_voltage;  ///< d (V_s - drop) in voltage mode, 0 in torque mode (V).
  Wrench cable_wrench;           ///< A f on the platform.
  Twist acceleration;            ///< Platform twist rate.
};

/// A cable robot simulator; one per thread (holds its scratch data). The model must outlive it.
class Simulator {
 public:
  /// Checks options and the winches (throws cablekit::Error naming what is wrong); state at home.
  /// The winch map completes the model's winches with drum_radius_if_unknown and
  /// winch_inertia_if_unknown.
  explicit Simulator(const RobotModel& model, SimulatorOptions options = {});

  /// Platform at rest at pose, motors at rest with the rest lengths that give tensions f
  /// (inverse of the tension law, thesis 5.28), blocks at home; throws cablekit::Error on bad
  /// input.
  void reset(const Pose& pose, const CableVector& f);
  /// Same with the blocks at rest at coordinates s (set-points s, clipped to the guides).
  void reset(const Pose& pose, const CableVector& f, const BlockVector& s);
  /// Replaces the whole state (sizes and finiteness checked; throws cablekit::Error).
  void setState(const SimulatorState& s);
  /// Advances one step h with motor torques tau (N m, positive winds cable in and so pulls, as
  /// thesis (2.18)) and an external wrench on the platform (pattern coordinates).
  SimulatorStatus step(const CableVector& tau, const Wrench& w_external) noexcept;
  /// Advances one step h with a drive command (torques or PWM duties, brakes) and an external
  /// wrench; step(tau, w) is this with DriveMode::Torque and every brake released.
  SimulatorStatus step(const DriveCommand& command, const Wrench& w_external) noexcept;

  /// Current state.
  const SimulatorState& state() const { return states_[cur_]; }
  /// Forces of the last step (after reset or setState: at the new state).
  const SimulatorOutputs& outputs() const { return outs_[cur_]; }
  /// Total mechanical energy: platform kinetic + gravity potential + winch kinetic + cable
  /// elastic (1/2 k e^2 on taut cables) (J); for tests and logs, not real-time. Exactly the
  /// conserved energy when k does not depend on the paid-out length (springs, no EA); with
  /// k = EA / l0 it omits the strain energy wound onto the drums, O(f / EA) of the elastic part.
  double energy() const;
  /// omega_max h at the current pose: omega_max^2 the largest generalised eigenvalue of the
  /// linearised platform + drums system with every cable taut (stable while < 2; offline).
  double stiffestModeTimesStep() const;
  /// Cuts cable i (broken: no tension from the next step on) or mends it. Real-time.
  void setCableBroken(int i, bool broken) noexcept {
    if (i >= 0 && i < kMaxCables) broken_[static_cast<size_t>(i)] = broken;
  }
  /// Gravity in the frame from the next step on (m/s^2): a table the tilt drive moves,
  /// tiltedGravity (thesis 5.46). Real-time.
  void setGravity(const Vec3& g) noexcept { gravity_ = g; }
  /// Gravity in the frame that the steps use (the model's effectiveGravity until set).
  const Vec3& gravity() const noexcept { return gravity_; }
  /// True when cable i is cut.
  bool cableBroken(int i) const noexcept {
    return i >= 0 && i < kMaxCables && broken_[static_cast<size_t>(i)];
  }
  /// Tensions of the cables at the current state (the law of outputs().tension).
  void cableTensions(CableVector& f) const;

  /// Axial stiffness k_i (N/m) of cable i for unstretched length l0 at zero tension:
  /// 1/k = l0/EA + 1/k_spring (under tension f the cable term is l0 e^{f/EA}/EA).
  double cableStiffness(int i, double l0) const noexcept;
  /// Elastic tension of cable i (N) at total geometric length l and rest length l0: the root f of
  /// l = l0 e^{f/EA} + L0 + f/k_spring (thesis 5.21, 5.27), 0 when slack; k gets dl/df inverted.
  double elasticTension(int i, double l, double l0, double& k) const noexcept;
  /// Unstretched cable length at motor angle q of cable i (motorAngle's inverse).
  double restLength(int i, double q) const noexcept { return winches_.restLength(i, q); }
  /// Drum radius used for cable i (the model's, or the fallback of the options) (m).
  double drumRadius(int i) const noexcept { return winches_.winch(i).drum_radius; }
  /// Drum-side inertia used for cable i (kg m^2).
  double drumInertia(int i) const noexcept { return winches_.winch(i).inertia; }
  /// The simulated winches: the model's, completed with the options' fallbacks.
  const WinchMap& winches() const { return winches_; }
  /// The options the simulator was built with.
  const SimulatorOptions& options() const { return opt_; }
  /// The simulated robot.
  const RobotModel& model() const { return model_; }

 private:
  /// Tensions, stretches and lengths at a state (kin filled); false when kinematics failed.
  bool evaluate(const SimulatorState& s, KinematicsData& kin, SimulatorOutputs& out) const noexcept;
  /// EA used for cable i: the model's, infinite for a rigid cable with a spring, else the option.
  double effectiveEa(int i) const noexcept;
  /// The step of both step() overloads; block set-points of size 0 hold the last ones.
  SimulatorStatus advance(DriveMode mode, const CableVector& value,
                          const std::bitset<kMaxCables>& brake, const BlockVector& block,
                          const Wrench& w_external) noexcept;
  /// Moves the block axes one step toward their set-points (BlockServo); into next.
  void advanceBlocks(const SimulatorState& s0, SimulatorState& next) const noexcept;

  const RobotModel& model_;
  SimulatorOptions opt_;
  // Double-buffered: a step writes the other slot and flips cur_ only on success, which leaves
  // the state unchanged on failure without copying it.
  SimulatorState states_[2];
  SimulatorOutputs outs_[2];
  int cur_ = 0;
  KinematicsData kin_;
  WinchMap winches_;  // the model's winches with the fallbacks of the options
  CableVector spring_l0_;
  BlockVector no_blocks_;     // size 0: "hold the set-points"
  bool block_rates_ = false;  // cable damping with blocks: the length rate needs dl/ds
  Vec3 gravity_;
  double inductance_fit_ = 0.0;
  std::bitset<kMaxCables> broken_;  // cut cables (fault injection)  // exponentially fitted
                                    // armature inductance (H), see advance()
};

}  // namespace cablekit
