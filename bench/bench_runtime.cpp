// Runtime benchmarks: one whole cycle of the device runtime (read, every fault rule, the state
// machine, the controller, the limits, write) for Sophia-3 in the force tunnel and CUBE^2 under
// joint control, calibrated and running an exercise, on the simulated device; manual timing around
// the cycle alone (the device's physics in between is not timed). Issue 10 target: <= 5 us.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <string>

#include "cablekit/device/runtime.hpp"
#include "cablekit/device/simulated_person.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "cablekit/trajectory/exercises.hpp"

using namespace cablekit;

namespace {

void send(Runtime& rt, DeviceEvent e, const Pose& target = {}) {
  HostCommand c;
  c.event = e;
  c.target = target;
  rt.command(c);
}

void runtimeCycle(benchmark::State& state, const char* robot, const char* exercise) {
  const RobotModel m = loadRobot(robot);
  const RuntimeOptions ro = runtimeDefaults(m);
  SimulatedBackendOptions so = simulatedDeviceOptions(m, ro);
  CableVector f;
  restTensions(m, m.home(), m.planeTilt(), m.device().limits.f_min, m.device().limits.f_max, f);
  SimulatedBackend sim(m, so, m.home(), f);
  Runtime rt(m, sim, ro);
  SimulatedPerson person(m);
  const Trajectory ex = loadTrajectory(exercise);
  std::string fault = "none";
  auto run = [&](double s) {
    for (long k = 0; k < std::lround(s / so.period); ++k) {
      rt.cycle();
      sim.advance();
      person.observe(rt.state(), rt.released(), sim);
      RuntimeEvent e;
      while (rt.nextEvent(e))
        if (e.kind == RuntimeEvent::Kind::Fault) fault = toString(e.fault.kind);
    }
  };
  run(0.01);
  send(rt, DeviceEvent::Enable);
  for (int k = 0; k < 60000 && rt.state() != DeviceState::WaitingForCalibrationOk &&
                  rt.state() != DeviceState::WaitingForCommands;
       ++k)
    run(so.period);
  if (rt.state() == DeviceState::WaitingForCalibrationOk) {
    run(3.0);
    send(rt, DeviceEvent::CalibrationOk);
    run(0.5);
    send(rt, DeviceEvent::Released);
    for (int k = 0; k < 10000 && rt.state() != DeviceState::WaitingForCommands; ++k) run(so.period);
  }
  auto startExercise = [&] {
    HostCommand c;
    c.event = DeviceEvent::StartTask;
    c.exercise = &ex;
    rt.command(c);
  };
  startExercise();
  run(so.period);
  if (rt.state() != DeviceState::TrajectoryControl) {
    state.SkipWithError((std::string("the runtime did not start the exercise: ") +
                         toString(rt.state()) + ", fault " + fault)
                            .c_str());
    return;
  }
  long controlled = 0, moving = 0, cycles = 0, fk_iterations = 0;
  const int nt = translationDof(m.motion());
  Pose last = sim.trueState()->pose;
  for (auto _ : state) {
    // Manual time: the cycle alone, read on the monotonic clock (vDSO, tens of ns), so neither the
    // simulated device's physics nor the harness's pause/resume (CPU-time syscalls) counts.
    const auto t0 = std::chrono::steady_clock::now();
    rt.cycle();
    state.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    fk_iterations += rt.estimateResult().iterations;
    sim.advance();
    RuntimeEvent e;
    while (rt.nextEvent(e))
      if (e.kind == RuntimeEvent::Kind::Fault) fault = toString(e.fault.kind);
    const Pose& x = sim.trueState()->pose;
    moving += (x.head(nt) - last.head(nt)).norm() > 1e-3 * so.period;  // faster than 1 mm/s
    last = x;
    const DeviceState st = rt.state();
    controlled += st == DeviceState::TrajectoryControl || st == DeviceState::TaskCompleted;
    // The exercise again once its last task is done (its tasks follow one another).
    if (st == DeviceState::TaskCompleted && rt.task() + 1 >= rt.tasks()) startExercise();
    ++cycles;
  }
  // Fractions of the timed cycles spent in the exercise (1: no fault stopped it) and with the
  // end-effector moving faster than 1 mm/s; mean Levenberg-Marquardt iterations of the estimate.
  state.counters["under_control"] = cycles ? static_cast<double>(controlled) / cycles : 0.0;
  state.counters["moving"] = cycles ? static_cast<double>(moving) / cycles : 0.0;
  state.counters["fk_iterations"] = cycles ? static_cast<double>(fk_iterations) / cycles : 0.0;
  state.SetLabel(std::string("end: ") + toString(rt.state()) + ", fault " + fault);
}

void BM_RuntimeCycle_Sophia3Tunnel(benchmark::State& s) {
  runtimeCycle(s, "sophia3", "polygon_sophia3");
}
void BM_RuntimeCycle_Cube2Joint(benchmark::State& s) {
  runtimeCycle(s, "cube2", "cube2_frontal_circle");
}
// A fixed 20000 cycles (40 s of Sophia-3, 20 s of CUBE^2) per run, in the robot's exercise
// (started again when it ends): the polygon in Sophia-3's force tunnel, the frontal circle of
// CUBE^2 under joint control.
BENCHMARK(BM_RuntimeCycle_Sophia3Tunnel)
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RuntimeCycle_Cube2Joint)
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
