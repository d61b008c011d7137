// A simulated device with its runtime for the tests: cycles, commands, waiting for states, the
// record and the events (what `cablekit run` does, without the script).
#pragma once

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

struct RuntimeRig {
  RobotModel model;
  RuntimeOptions options;
  SimulatedBackendOptions device;
  std::unique_ptr<SimulatedBackend> backend;
  std::unique_ptr<Runtime> runtime;
  std::unique_ptr<SimulatedPerson> person;
  std::vector<RuntimeEvent> events;
  std::vector<RuntimeRow> rows;
  std::vector<DriveCommand> commands;
  int next_id = 1;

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
  /// n control cycles.
  void run(long n) {
    for (long k = 0; k < n; ++k) {
      runtime->cycle();
      backend->advance();
      rows.push_back(runtime->row());
      person->observe(*runtime, *backend);
      RuntimeEvent e;
      while (runtime->nextEvent(e)) events.push_back(e);
    }
  }
  /// Runs for t seconds.
  void wait(double t) { run(std::lround(t / device.period)); }
  /// Runs until the state is s (true) or timeout seconds pass (false).
  bool until(DeviceState s, double timeout) {
    const long n = std::lround(timeout / device.period);
    for (long k = 0; k < n && runtime->state() != s; ++k) run(1);
    return runtime->state() == s;
  }
  /// Sends a host command and runs the cycle that applies it.
  void send(DeviceEvent e, const Pose& target = {}, const Trajectory* exercise = nullptr) {
    HostCommand c;
    c.event = e;
    c.target = target;
    c.exercise = exercise;
    c.id = next_id++;
    runtime->command(c);
    run(1);
  }
  /// Enable and the whole calibration of the device's kind; true when calibrated.
  bool calibrate() {
    run(1);
    send(DeviceEvent::Enable);
    const CalibrationKind k = model.device().calibration.kind;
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
  /// Distance of the pose estimate from the truth (translations, m).
  double estimateError() const {
    const int nt = translationDof(model.motion());
    return (runtime->estimate().head(nt) - backend->trueState()->pose.head(nt)).norm();
  }
};

}  // namespace cablekit::test
