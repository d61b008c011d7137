// CUBE^2's runtime over either backend for the serial tests: the simulated device directly
// (`--backend sim`) or the simulated serial board on a pseudo-terminal in front of the same
// simulated device (`--backend serial:sim`), with the script steps of `cablekit run` and the
// tracking error of the exercises (the controller's reference against the true pose).
#pragma once

#include <cmath>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "cablekit/device/runtime.hpp"
#include "cablekit/device/serial_backend.hpp"
#include "cablekit/device/serial_sim_board.hpp"
#include "cablekit/device/simulated_person.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "runtime_rig.hpp"

namespace cablekit::test {

struct SerialRig : RigLoop {
  RobotModel model;
  RuntimeOptions options;
  SimulatedBackendOptions device;
  std::unique_ptr<SimulatedBackend> plant;
  std::unique_ptr<SimulatedSerialBoard> board;  // serial only
  std::unique_ptr<SerialBackend> serial;        // serial only
  DriveBackend* drive = nullptr;
  std::unique_ptr<Runtime> runtime;
  std::unique_ptr<SimulatedPerson> person;
  std::deque<Trajectory> exercises;
  // Tracking during trajectory control: sum of squares, samples, largest (m).
  double sq = 0.0, worst = 0.0;
  long samples = 0;
  double max_duty_sent = 0.0;  ///< Largest |duty| a write carried while not inhibited.

  /// CUBE^2 (or `robot`) from `start` (mm, deg; empty: home) with encoder zeros from `seed`.
  explicit SerialRig(bool over_serial, std::uint64_t seed = 1,
                     std::vector<double> start_mm_deg = {20, -15, 10, 0, 0, 0},
                     const std::string& robot = "cube2")
      : model(loadRobot(robot)) {
    options = runtimeDefaults(model);
    device = simulatedDeviceOptions(model, options);
    device.seed = seed;
    Pose x = model.home();
    for (int i = 0; i < model.dof() && i < static_cast<int>(start_mm_deg.size()); ++i)
      x[i] = start_mm_deg[static_cast<size_t>(i)] * (i < 3 ? 1e-3 : M_PI / 180);
    CableVector f;
    restTensions(model, x, model.planeTilt(), model.device().limits.f_min,
                 model.device().limits.f_max, f);
    plant = std::make_unique<SimulatedBackend>(model, device, x, f);
    drive = plant.get();
    if (over_serial) {
      board = std::make_unique<SimulatedSerialBoard>(model, *plant);
      SerialBackendOptions so;
      so.path = board->path();
      so.period = device.period;
      so.motor = options.controller.dc_motor;
      so.clock = board.get();
      serial = std::make_unique<SerialBackend>(model, so);
      drive = serial.get();
    }
    runtime = std::make_unique<Runtime>(model, *drive, options);
    person = std::make_unique<SimulatedPerson>(model);
  }
  Parts parts() override { return {&model, runtime.get(), drive, plant.get(), person.get()}; }
  /// The tracking error during trajectory control.
  void measure() override {
    if (runtime->state() == DeviceState::TrajectoryControl && drive->trueState()) {
      const Pose& t = drive->trueState()->pose;
      const Pose& r = runtime->controller().reference();
      const double d = (t.head(3) - r.head(3)).norm();
      sq += d * d;
      worst = std::max(worst, d);
      ++samples;
    }
  }
  /// `cablekit run`'s "wait until exercise_done".
  bool exerciseDone() const {
    const Runtime& rt = *runtime;
    return rt.task() < 0 ||
           (rt.state() != DeviceState::TrajectoryControl &&
            rt.state() != DeviceState::TaskCompleted) ||
           (rt.state() == DeviceState::TaskCompleted && rt.task() + 1 >= rt.tasks());
  }
  bool exercise(const std::string& name, double timeout = 120.0) {
    exercises.push_back(loadTrajectory(name));
    send(DeviceEvent::StartTask, {}, &exercises.back());
    const long n = std::lround(timeout / device.period);
    for (long k = 0; k < n && !exerciseDone(); ++k) run(1);
    return exerciseDone();
  }
  /// data/therapies/cube2_session.jsonl, step by step.
  bool session() {
    run(1);
    send(DeviceEvent::Enable);
    if (!until(DeviceState::WaitingForCommands, 40)) return false;
    for (const char* e : {"cube2_shoulder_flexion", "cube2_elbow_flexion",
                          "cube2_horizontal_abduction", "cube2_frontal_circle"})
      if (!exercise(e)) return false;
    send(DeviceEvent::EndTherapy);
    wait(0.5);
    run(10);
    return true;
  }
  double rms() const { return samples ? std::sqrt(sq / samples) : 0.0; }
};

}  // namespace cablekit::test
