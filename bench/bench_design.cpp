// Task-based design: one design along the 331-point figure-eight (Ennaiem (5)-(19)); issue 4
// asks for <= 50 us per evaluation.
#include <benchmark/benchmark.h>

#include "cablekit/control/exercises.hpp"
#include "cablekit/design/family.hpp"
#include "cablekit/design/task.hpp"

namespace {

using namespace cablekit;

const TaskEvaluator& evaluator() {
  static const TaskEvaluator ev(loadDesignFamily("ennaiem"),
                                taskSamples(loadTrajectory("ennaiem_figure8")), {});
  return ev;
}

Eigen::VectorXd paperDesign() {
  Eigen::VectorXd p(9);
  p << -0.375, -0.385, 0.375, -0.26, 0.375, 0.18, -0.375, 0.385, 0.1;
  return p;
}

// The hot loop alone: a built model along the 331 points (fast path).
void BM_TaskEvaluateModel(benchmark::State& st) {
  const TaskEvaluator& ev = evaluator();
  const RobotModel m = ev.family().model(paperDesign());
  for (auto _ : st) benchmark::DoNotOptimize(ev.evaluate(m).objective);
  st.counters["points"] = ev.samples().size();
}
BENCHMARK(BM_TaskEvaluateModel)->Unit(benchmark::kMicrosecond);

// What the optimiser pays per design: parameter vector -> RobotModel -> evaluation.
void BM_TaskEvaluateDesignVector(benchmark::State& st) {
  const TaskEvaluator& ev = evaluator();
  const Eigen::VectorXd p = paperDesign();
  for (auto _ : st) benchmark::DoNotOptimize(ev.evaluate(p).objective);
}
BENCHMARK(BM_TaskEvaluateDesignVector)->Unit(benchmark::kMicrosecond);

// The general path through the library calls (any robot), for comparison.
void BM_TaskEvaluateGeneral(benchmark::State& st) {
  const TaskEvaluator& ev = evaluator();
  const RobotModel m = ev.family().model(paperDesign());
  for (auto _ : st) benchmark::DoNotOptimize(ev.evaluateGeneral(m).objective);
}
BENCHMARK(BM_TaskEvaluateGeneral)->Unit(benchmark::kMicrosecond);

}  // namespace
