// One Session cycle (read -> controller -> limits -> write -> one 1 ms period of physics -> a
// record row) against the Runner's cycle with the same controller, on Sophia-3 following
// polygon_sophia3 with the joint and the tunnel controllers: the session's own cost is the
// difference.
#include <benchmark/benchmark.h>

#include "cablekit/control/controller.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/runner_backend.hpp"
#include "cablekit/session/session.hpp"
#include "cablekit/trajectory/exercises.hpp"

using namespace cablekit;

namespace {

struct Rig {
  RobotModel model = loadRobot("sophia3");
  DriveMap drives{model};
  Trajectory exercise = loadTrajectory("polygon_sophia3");
  std::unique_ptr<Controller> controller;
  Simulator sim{model, plantOptions(model)};
  explicit Rig(ControllerType type) {
    ControllerSpec spec;
    spec.type = type;
    controller = makeController(model, drives, spec);
    ControllerGoal g;
    if (type == ControllerType::Tunnel) {
      g.kind = ControllerGoal::Kind::Target;
      g.target = exercise.poses().col(2);
    } else {
      g.kind = ControllerGoal::Kind::Trajectory;
      g.trajectory = &exercise;
    }
    controller->setGoal(g, 0.0);
    const Pose x0 = exercise.poses().col(0);
    sim.reset(x0, controller->start(x0), model.homeBlocks());
  }
};

void sessionCycle(benchmark::State& s, ControllerType type) {
  Rig rig(type);
  RunnerBackend backend(rig.sim, RunOptions{});
  SessionOptions o;
  o.duration = 1e4;  // more cycles than the benchmark runs: the record is preallocated
  o.record = false;
  Session session(rig.model, rig.drives, backend, *rig.controller, o);
  for (auto _ : s) benchmark::DoNotOptimize(session.cycle());
}

void runnerCycle(benchmark::State& s, ControllerType type) {
  Rig rig(type);
  Runner runner(rig.sim);
  Controller& c = *rig.controller;
  for (auto _ : s)
    benchmark::DoNotOptimize(
        runner.cycle([&](const SensorReadings& in, DriveCommand& out) { c.update(in, out); }));
}

void BM_SessionCycle_Sophia3_Joint(benchmark::State& s) {
  sessionCycle(s, ControllerType::Joint);
}
void BM_RunnerCycle_Sophia3_Joint(benchmark::State& s) {
  runnerCycle(s, ControllerType::Joint);
}
void BM_SessionCycle_Sophia3_Tunnel(benchmark::State& s) {
  sessionCycle(s, ControllerType::Tunnel);
}
void BM_RunnerCycle_Sophia3_Tunnel(benchmark::State& s) {
  runnerCycle(s, ControllerType::Tunnel);
}

}  // namespace

BENCHMARK(BM_SessionCycle_Sophia3_Joint);
BENCHMARK(BM_RunnerCycle_Sophia3_Joint);
BENCHMARK(BM_SessionCycle_Sophia3_Tunnel);
BENCHMARK(BM_RunnerCycle_Sophia3_Tunnel);
