// Sophia-3's table tilt drive firmware (firmware/tilt_drive/tilt_core.hpp) on the host: one
// cycle of the core through its hardware layer (sample, the table's cell, ramp, release check,
// blink code, outputs), the selector moving up, stopping and down so every phase is run; and
// the same with the simulated table's physics (firmware/tilt_drive/sim/sim_table.hpp).
#include <benchmark/benchmark.h>

#include "../firmware/tilt_drive/sim/sim_table.hpp"
#include "../firmware/tilt_drive/tilt_core.hpp"

namespace {

using namespace tilt;

/// The selector at cycle k: up for 3 s, middle for 1.5 s, down for 3 s, middle for 1.5 s.
void selector(SimTiltHardware& hw, long k) {
  const long t = k % 18000;
  hw.up = t < 6000;
  hw.down = t >= 9000 && t < 15000;
}

void BM_TiltCoreCycle_Host(benchmark::State& state) {
  TiltCore core;
  SimTiltHardware hw(TableParams(), 30 * kDeg);  // away from the switches
  long k = 0;
  for (auto _ : state) {
    selector(hw, k++);
    runTiltCycle(core, hw);
    benchmark::DoNotOptimize(hw.a);
  }
  if (core.state() == kEmergency) state.SkipWithError("the drive went to emergency");
}

void BM_TiltCycleWithSimulatedTable(benchmark::State& state) {
  TiltCore core;
  SimTiltHardware hw(TableParams(), 30 * kDeg);
  long k = 0;
  for (auto _ : state) {
    selector(hw, k++);
    hw.cycle(core);
    benchmark::DoNotOptimize(hw.table.angle());
  }
  if (core.state() == kEmergency) state.SkipWithError("the drive went to emergency");
}

}  // namespace

BENCHMARK(BM_TiltCoreCycle_Host)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_TiltCycleWithSimulatedTable)->Unit(benchmark::kNanosecond);
