// The simulated robot of `cablekit simulate` behind the drive interface: the simulator stepped by
// a Runner (dynamics/run.hpp) with ideal sensors, the scripted hand and an optional extra wrench
// at every physics step, and none of a device's extras (encoder offsets, torque ripple, switches,
// faults: SimulatedBackend has them). read(), write() and advance() are real-time.
#pragma once

#include "cablekit/dynamics/run.hpp"
#include "cablekit/session/backend.hpp"
#include "cablekit/trajectory/trajectory.hpp"

namespace cablekit {

/// A wrench added to the hand's at every physics step.
class ExtraWrench {
 public:
  virtual ~ExtraWrench() = default;
  /// Adds to w at state s. Real-time.
  virtual void add(const SimulatorState& s, Wrench& w) noexcept = 0;
};

/// A subject moving the end-effector along a trajectory: on the translations
/// w += K (x_ref(t) - x) - D v, with t wrapped into one cycle of `cycle_time` when > 0.
class FollowingHand final : public ExtraWrench {
 public:
  /// The trajectory must outlive the hand; K in N/m, D in N s/m.
  FollowingHand(const Trajectory& path, double stiffness, double damping, double cycle_time = 0);
  void add(const SimulatorState& s, Wrench& w) noexcept override;

 private:
  const Trajectory& path_;
  double k_, d_, cycle_;
  int nt_;
  TrajectoryState ref_;
  int hint_ = 0;
};

/// The simulated robot's plant, the same whoever controls it: `base` (time step, motors) with a
/// viscous winch friction of 1e-4 N m s/rad and a cable damping time of 40 ms (the closed-loop
/// experiments' plant, tests/test_control_wall_experiment.cpp), less where the stiffest
/// cable-drum mode at home would make the damping term unstable at that step
/// (tau omega^2 h < 1/2), as the simulated device of device/runtime.hpp has it. Offline.
SimulatorOptions plantOptions(const RobotModel& model, SimulatorOptions base = {});

/// The Runner's simulated robot as a DriveBackend.
class RunnerBackend final : public DriveBackend {
 public:
  /// The simulator (reset by the caller where the run starts) and extra must outlive the
  /// backend; throws cablekit::Error when the run options do not fit the simulator.
  RunnerBackend(Simulator& sim, const RunOptions& run, const SensorOptions& sensors = {},
                HandOptions hand = {}, ExtraWrench* extra = nullptr);

  double period() const noexcept override { return period_; }
  BackendStatus read(SensorReadings& r) noexcept override;
  BackendStatus write(const DriveCommand& c) noexcept override;
  BackendStatus advance() noexcept override;
  const SimulatorState* trueState() const noexcept override { return &sim_.state(); }
  const SimulatorOutputs* trueOutputs() const noexcept override { return &sim_.outputs(); }

  /// The first failing physics step's status, else Ok.
  SimulatorStatus status() const noexcept { return status_; }
  /// The runner (its physics step count, hand and sensors).
  const Runner& runner() const noexcept { return runner_; }
  const Simulator& simulator() const noexcept { return sim_; }

 private:
  Simulator& sim_;
  Runner runner_;
  ExtraWrench* extra_;
  double period_;
  SimulatorStatus status_ = SimulatorStatus::Ok;
};

}  // namespace cablekit
