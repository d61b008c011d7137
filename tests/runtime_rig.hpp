// A simulated device with its runtime for the tests: cycles, commands, waiting for states, the
// record and the events (what `cablekit run` does, without the script).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "cablekit/device/runtime.hpp"
#include "cablekit/device/simulated_person.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/statics/tension_distribution.hpp"

namespace cablekit::test {

/// Tensions that hold pose x at rest within the device's bounds.
inline CableVector restTensions(const RobotModel& m, const Pose& x) {
  CableVector f;
  cablekit::restTensions(m, x, m.planeTilt(), m.device().limits.f_min, m.device().limits.f_max, f);
  return f;
}

/// The loop every rig runs: a runtime on its drive with the simulated person acting on the
/// plant, the runtime's events collected, host commands sent, states waited for. A rig says where
/// its parts are now in `parts` (a test may replace its runtime or backend) and may measure every
/// cycle in `measure`.
struct RigLoop {
  /// What the loop drives.
  struct Parts {
    const RobotModel* model;
    Runtime* runtime;
    DriveBackend* drive;
    SimulatedBackend* plant;
    SimulatedPerson* person;
  };
  virtual ~RigLoop() = default;
  std::vector<RuntimeEvent> events;
  int next_id = 1;

  /// n control cycles.
  void run(long n) {
    const Parts p = parts();
    for (long k = 0; k < n; ++k) {
      p.runtime->cycle();
      p.drive->advance();
      p.person->observe(*p.runtime, *p.plant);
      RuntimeEvent e;
      while (p.runtime->nextEvent(e)) events.push_back(e);
      measure();
    }
  }
  /// Runs for t seconds.
  void wait(double t) { run(std::lround(t / parts().drive->period())); }
  /// Runs until the state is s (true) or timeout seconds pass (false).
  bool until(DeviceState s, double timeout) {
    const Parts p = parts();
    const long n = std::lround(timeout / p.drive->period());
    for (long k = 0; k < n && p.runtime->state() != s; ++k) run(1);
    return p.runtime->state() == s;
  }
  /// Sends a host command and runs the cycle that applies it.
  void send(DeviceEvent e, const Pose& target = {}, const Trajectory* exercise = nullptr) {
    HostCommand c;
    c.event = e;
    c.target = target;
    c.exercise = exercise;
    c.id = next_id++;
    parts().runtime->command(c);
    run(1);
  }
  /// Enable and the whole calibration of the device's kind (the therapies' scripts); true when
  /// calibrated.
  bool calibrate() {
    run(1);
    send(DeviceEvent::Enable);
    const CalibrationKind k = parts().model->device().calibration.kind;
    if (k == CalibrationKind::Autotune) return until(DeviceState::WaitingForCommands, 40.0);
    if (!until(DeviceState::WaitingForCalibrationOk, 60.0)) return false;
    wait(3.0);
    send(DeviceEvent::CalibrationOk);
    if (k == CalibrationKind::TablePoint) {
      wait(0.5);
      send(DeviceEvent::Released);
    }
    return until(DeviceState::WaitingForCommands, 10.0);
  }
  /// The events of one kind.
  std::vector<RuntimeEvent> of(RuntimeEvent::Kind kind) const {
    std::vector<RuntimeEvent> v;
    for (const auto& e : events)
      if (e.kind == kind) v.push_back(e);
    return v;
  }
  /// The fault events.
  std::vector<RuntimeEvent> faults() const { return of(RuntimeEvent::Kind::Fault); }
  /// Distance of the pose estimate from the truth (translations, m).
  double estimateError() {
    const Parts p = parts();
    const int nt = translationDof(p.model->motion());
    return (p.runtime->estimate().head(nt) - p.plant->trueState()->pose.head(nt)).norm();
  }

 protected:
  /// Where the rig's parts are now.
  virtual Parts parts() = 0;
  /// Called after every cycle, once its events are in.
  virtual void measure() {}
};

/// Distance of a planar device's true end-effector from the present task's straight path (from
/// the previous task's target, or home, to its own: the tunnel's axis) in trajectory control.
struct TaskPathDistance {
  std::vector<Pose> targets;  ///< The exercise's rest points (its tasks' targets).
  double sum2 = 0.0, worst = 0.0;
  long tracked = 0;
  /// One cycle of the runtime with the end-effector truly at `truth`.
  void add(const RobotModel& model, const Runtime& rt, const Pose& truth) {
    const int task = rt.task();
    if (rt.state() != DeviceState::TrajectoryControl || task < 0 ||
        task >= static_cast<int>(targets.size()))
      return;
    const Vec2 x = truth.head(2);
    const Vec2 a = task == 0 ? Vec2(model.home().head(2)) : targets[task - 1].head(2);
    const Vec2 b = targets[task].head(2);
    const double u = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    const double e = (x - (a + u * (b - a))).norm();
    sum2 += e * e;
    worst = std::max(worst, e);
    ++tracked;
  }
  double rms() const { return tracked ? std::sqrt(sum2 / tracked) : 0.0; }
};

struct RuntimeRig : RigLoop {
  RobotModel model;
  RuntimeOptions options;
  SimulatedBackendOptions device;
  std::unique_ptr<SimulatedBackend> backend;
  std::unique_ptr<Runtime> runtime;
  std::unique_ptr<SimulatedPerson> person;
  std::vector<RuntimeRow> rows;

  /// The robot's device with encoder zeros from `seed`, starting at rest at `start` (empty: home).
  explicit RuntimeRig(const std::string& robot, std::uint64_t seed = 1, Pose start = {},
                      const std::vector<FaultInjection>& faults = {})
      : model(loadRobot(robot)) {
    options = runtimeDefaults(model);
    device = simulatedDeviceOptions(model, options);
    device.seed = seed;
    if (start.size() == 0) start = model.home();
    backend = std::make_unique<SimulatedBackend>(model, device, start, restTensions(model, start));
    for (const auto& f : faults) backend->inject(f);
    runtime = std::make_unique<Runtime>(model, *backend, options);
    person = std::make_unique<SimulatedPerson>(model);
  }

 protected:
  Parts parts() override {
    return {&model, runtime.get(), backend.get(), backend.get(), person.get()};
  }
  void measure() override { rows.push_back(runtime->row()); }
};

}  // namespace cablekit::test
