// Runtime benchmarks: one whole cycle of the device runtime (read, every fault rule, the state
// machine, the controller, the limits, write) for Sophia-3 in the force tunnel and CUBE^2 under
// joint control, calibrated and running an exercise, on the simulated device; manual timing around
// the cycle alone (the device's physics in between is not timed). Issue 10 target: <= 5 us.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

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

/// A robot's simulated device with its runtime and person, calibrated (table point, autotuning or
/// known home) and ready for commands; cycles untimed.
struct DeviceRig {
  explicit DeviceRig(const char* robot)
      : m(loadRobot(robot)),
        ro(runtimeDefaults(m)),
        so(simulatedDeviceOptions(m, ro)),
        sim(m, so, m.home(), restAtHome(m)),
        rt(m, sim, ro),
        person(m) {}
  static CableVector restAtHome(const RobotModel& m) {
    CableVector f;
    restTensions(m, m.home(), m.planeTilt(), m.device().limits.f_min, m.device().limits.f_max, f);
    return f;
  }
  /// Runs s seconds of cycles (at least one), noting the last fault.
  void run(double s) {
    for (long k = 0; k < std::max(1L, std::lround(s / so.period)); ++k) {
      rt.cycle();
      sim.advance();
      person.observe(rt, sim);
      RuntimeEvent e;
      while (rt.nextEvent(e))
        if (e.kind == RuntimeEvent::Kind::Fault) fault = toString(e.fault.kind);
    }
  }
  /// From switching on to waiting for commands, by the device's calibration.
  void calibrate() {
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
      for (int k = 0; k < 10000 && rt.state() != DeviceState::WaitingForCommands; ++k)
        run(so.period);
    }
  }
  /// Starts a whole exercise.
  void startExercise(const Trajectory& ex) {
    HostCommand c;
    c.event = DeviceEvent::StartTask;
    c.exercise = &ex;
    rt.command(c);
  }
  const RobotModel m;
  const RuntimeOptions ro;
  const SimulatedBackendOptions so;
  SimulatedBackend sim;
  Runtime rt;
  SimulatedPerson person;
  std::string fault = "none";
};

void runtimeCycle(benchmark::State& state, const char* robot, const char* exercise) {
  DeviceRig r(robot);
  const Trajectory ex = loadTrajectory(exercise);
  r.calibrate();
  const RobotModel& m = r.m;
  const SimulatedBackendOptions& so = r.so;
  SimulatedBackend& sim = r.sim;
  Runtime& rt = r.rt;
  std::string& fault = r.fault;
  r.startExercise(ex);
  r.run(so.period);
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
    if (st == DeviceState::TaskCompleted && rt.task() + 1 >= rt.tasks()) r.startExercise(ex);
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

// The pose estimate alone on what CUBE^2's encoders read in its frontal circle (recorded through
// the runtime, untimed): plain Levenberg-Marquardt with the runtime's tolerances (the baseline)
// and with the prior at the last estimate the runtime uses (ForwardOptions::prior_weight); the
// ratio of the two is the prior's gain, measured in one run.
struct Cube2Lengths {
  std::vector<CableVector> lengths;
  Pose start;
  double quantum = 0.0, prior = 0.0;
};

const Cube2Lengths& cube2Lengths() {
  static const Cube2Lengths rec = [] {
    Cube2Lengths c;
    DeviceRig r("cube2");
    const Trajectory ex = loadTrajectory("cube2_frontal_circle");
    r.calibrate();
    r.startExercise(ex);
    r.run(r.so.period);
    const RobotModel& m = r.m;
    const SimulatedBackend& sim = r.sim;
    const DriveMap d(m);
    c.start = sim.trueState()->pose;
    const Winch& w = d.winch(0);
    const double count = 2 * std::numbers::pi / w.counts_per_turn;
    for (int k = 0; k < 5000; ++k) {
      r.run(r.so.period);
      CableVector l(m.numCables());  // the true motor angles as the encoders count them
      for (int i = 0; i < m.numCables(); ++i)
        l[i] = d.restLength(i, std::round(sim.trueState()->motor_angle[i] / count) * count);
      c.lengths.push_back(l);
    }
    c.quantum = d.restLengthRate(0, d.motorAngleFromCounts(0, 1));  // one count of cable
    c.prior = c.quantum / std::sqrt(12.0) / (m.device().limits.max_speed * r.so.period);
    return c;
  }();
  return rec;
}

void poseEstimateCube2(benchmark::State& state, bool prior) {
  const RobotModel m = loadRobot("cube2");
  const Cube2Lengths& c = cube2Lengths();
  ForwardOptions o;
  o.residual_tolerance = 0.5 * c.quantum;
  o.step_tolerance = prior ? 0.01 * c.quantum : 1e-10;
  o.accept_residual = m.device().faults.fk_residual;
  o.estimate_condition = !prior;
  o.prior_weight = prior ? c.prior : 0.0;
  ForwardWorkspace ws(m);
  ForwardResult res;
  Pose x = c.start;
  size_t k = 0;
  long iterations = 0, samples = 0;
  for (auto _ : state) {
    if (k == c.lengths.size()) k = 0, x = c.start;
    forwardKinematics(m, c.lengths[k++], x, o, ws, res);
    x = res.pose;
    iterations += res.iterations;
    ++samples;
  }
  state.counters["fk_iterations"] = samples ? static_cast<double>(iterations) / samples : 0.0;
}
void BM_PoseEstimateCube2_Plain(benchmark::State& s) {
  poseEstimateCube2(s, false);
}
void BM_PoseEstimateCube2_Prior(benchmark::State& s) {
  poseEstimateCube2(s, true);
}
BENCHMARK(BM_PoseEstimateCube2_Plain)->Iterations(5000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PoseEstimateCube2_Prior)->Iterations(5000)->Unit(benchmark::kMicrosecond);

}  // namespace
