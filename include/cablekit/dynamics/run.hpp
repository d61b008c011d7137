// Multi-rate simulation loop: physics at the simulator's rate (default 10 kHz), a control callback
// at the control rate (default 1 kHz) that sees sampled sensors and writes a drive command, which
// the drives hold until the next one (zero-order hold), and the patient's hand as the external
// wrench at every physics step. Equations and timing: docs/dynamics.md "Runner". cycle() and run()
// allocate nothing themselves (the callbacks must not either, for a real-time loop).
#pragma once

#include <cmath>
#include <string>

#include "cablekit/dynamics/hand.hpp"
#include "cablekit/dynamics/sensors.hpp"
#include "cablekit/dynamics/simulator.hpp"

namespace cablekit {

/// Timing of the loop; defaults listed here.
struct RunOptions {
  double control_period = 1e-3;  ///< Control period (s): 1 kHz; a whole multiple of the step.
  /// Each command takes effect one control period after the sample it was computed from (a drive
  /// bus that writes at the next sync, as CANopen/EtherCAT cycles do); false: at once.
  bool delay_one_period = false;
  /// Empty when valid for physics step h, otherwise what is wrong.
  std::string validate(double h) const;
};

/// How a run ended.
struct RunResult {
  SimulatorStatus status = SimulatorStatus::Ok;  ///< First failing step's status, else Ok.
  long physics_steps = 0;                        ///< Steps taken.
  long control_cycles = 0;                       ///< Control callbacks made.
  bool ok() const { return status == SimulatorStatus::Ok; }
};

/// Couples a Simulator with sensors, a scripted hand and a controller; one per simulator.
class Runner {
 public:
  /// Checks the options (throws cablekit::Error); the simulator must outlive the runner.
  Runner(Simulator& sim, RunOptions run = {}, SensorOptions sensors = {}, HandOptions hand = {});

  /// One control period: samples the sensors, calls control(readings, command) (void, command
  /// sized and kept from the previous call; the first is torque mode, zeros, brakes released,
  /// no block set-points: the blocks hold; write command.block to move them),
  /// then steps the physics control_period / h times holding the command.
  template <class Control>
  SimulatorStatus cycle(Control&& control) noexcept {
    return cycle(control, [](const SimulatorState&, Wrench&) {});
  }
  /// cycle() with extra(state, w) adding to the hand's wrench w at every physics step (e.g. a
  /// subject whose target moves along the exercise); real-time if extra is.
  template <class Control, class Extra>
  SimulatorStatus cycle(Control&& control, Extra&& extra) noexcept;
  /// Runs round(duration / control_period) cycles, calling observe(*this) after each; stops at
  /// the first failing step.
  template <class Control, class Observe>
  RunResult run(double duration, Control&& control, Observe&& observe) noexcept {
    return run(duration, control, observe, [](const SimulatorState&, Wrench&) {});
  }
  /// run() with the extra wrench of cycle(control, extra).
  template <class Control, class Observe, class Extra>
  RunResult run(double duration, Control&& control, Observe&& observe, Extra&& extra) noexcept;
  /// run() without an observer.
  template <class Control>
  RunResult run(double duration, Control&& control) noexcept {
    return run(duration, control, [](const Runner&) {});
  }

  /// cycle() in parts, for a caller that owns the control step (a drive backend): samples the
  /// sensors into readings(). Real-time.
  const SensorReadings& sample() noexcept {
    sensors_.sample(sim_, readings_);
    return readings_;
  }
  /// The command the drives hold from now on (delay_one_period: from the next period). Real-time.
  void command(const DriveCommand& c) noexcept {
    command_ = c;
    if (!opt_.delay_one_period) applied_ = command_;
  }
  /// Steps the physics one control period holding the applied command, adding extra(state, w)
  /// to the hand's wrench w at every step. Real-time if extra is.
  template <class Extra>
  SimulatorStatus advance(Extra&& extra) noexcept {
    const SimulatorStatus s = hold(extra);
    if (opt_.delay_one_period) applied_ = command_;
    return s;
  }

  /// Physics steps per control period.
  int stepsPerCycle() const noexcept { return steps_per_cycle_; }
  /// Physics steps taken since construction.
  long physicsSteps() const noexcept { return steps_taken_; }
  /// The last sample given to the controller.
  const SensorReadings& readings() const noexcept { return readings_; }
  /// The command the drives applied during the last period.
  const DriveCommand& appliedCommand() const noexcept { return applied_; }
  /// The hand's wrench at the last physics step.
  const Wrench& handWrench() const noexcept { return w_hand_; }
  /// The simulator, sensors and hand.
  const Simulator& simulator() const noexcept { return sim_; }
  Sensors& sensors() noexcept { return sensors_; }
  Hand& hand() noexcept { return hand_; }

 private:
  /// Steps the physics one control period with applied_ (the hand wrench plus extra at every
  /// step); counts the steps taken.
  template <class Extra>
  SimulatorStatus hold(Extra&& extra) noexcept;

  Simulator& sim_;
  RunOptions opt_;
  Sensors sensors_;
  Hand hand_;
  int steps_per_cycle_ = 1;
  SensorReadings readings_;
  DriveCommand command_, applied_;
  Wrench w_hand_;
  long steps_taken_ = 0;
};

template <class Extra>
SimulatorStatus Runner::hold(Extra&& extra) noexcept {
  for (int k = 0; k < steps_per_cycle_; ++k) {
    const SimulatorState& s = sim_.state();
    hand_.wrench(s.time, s.pose, s.twist, w_hand_);
    extra(s, w_hand_);
    const SimulatorStatus st = sim_.step(applied_, w_hand_);
    if (st != SimulatorStatus::Ok) return st;
    ++steps_taken_;
  }
  return SimulatorStatus::Ok;
}

template <class Control, class Extra>
SimulatorStatus Runner::cycle(Control&& control, Extra&& extra) noexcept {
  sensors_.sample(sim_, readings_);
  control(static_cast<const SensorReadings&>(readings_), command_);
  if (!opt_.delay_one_period) applied_ = command_;
  return advance(extra);
}

template <class Control, class Observe, class Extra>
RunResult Runner::run(double duration, Control&& control, Observe&& observe,
                      Extra&& extra) noexcept {
  RunResult r;
  const long cycles =
      std::isfinite(duration) && duration > 0 ? std::lround(duration / opt_.control_period) : 0;
  const long steps0 = steps_taken_;
  for (long k = 0; k < cycles; ++k) {
    r.status = cycle(control, extra);
    ++r.control_cycles;
    r.physics_steps = steps_taken_ - steps0;
    if (r.status != SimulatorStatus::Ok) break;
    observe(static_cast<const Runner&>(*this));
  }
  return r;
}

}  // namespace cablekit
