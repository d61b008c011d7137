// One CANopen control cycle over the virtual bus for Sophia-3's four drives (docs/drives.md):
// the master's process, Cia402Drive updates, RPDOs and SYNC, two bus ticks, the simulated
// drives' SYNC handling and TPDOs. The drives' own work is inside the number.
#include <benchmark/benchmark.h>

#include "../tests/canopen_rig.hpp"

using namespace cablekit;

namespace {

void BM_CanopenCycle_FourDrives(benchmark::State& state) {
  test::FourDriveRig rig(Cia402Mode::CyclicSynchronousPosition);
  if (!rig.enable()) state.SkipWithError("drives not enabled");
  auto& drives = rig.drives;
  std::int32_t k = 0;
  for (auto _ : state) {
    drives[0].setTargets(static_cast<std::int16_t>(k % 300), 0);
    drives[2].setTargets(0, ++k);
    rig.cycle();
    benchmark::DoNotOptimize(drives[2].positionActual());
  }
}

}  // namespace

BENCHMARK(BM_CanopenCycle_FourDrives)->Unit(benchmark::kMicrosecond);
