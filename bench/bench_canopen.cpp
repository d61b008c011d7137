// One CANopen control cycle over the virtual bus for Sophia-3's four drives (docs/drives.md):
// the master's process, Cia402Drive updates, RPDOs and SYNC, two bus ticks, the simulated
// drives' SYNC handling and TPDOs. The drives' own work is inside the number.
#include <benchmark/benchmark.h>

#include "../tests/canopen_rig.hpp"
#include "cablekit/session/backend.hpp"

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

/// One control period of Sophia-3's CanopenBackend on canopen:virtual: read (master's process,
/// four drives' TPDOs decoded), write (targets encoded, RPDOs and SYNC), advance (two bus
/// ticks, the four simulated drives, and the plant: 20 physics steps of 0.1 ms).
void BM_CanopenBackendCycle_Sophia3(benchmark::State& state) {
  test::CanopenBackendRig rig;
  for (int c = 0; c < 50; ++c) rig.cycle();
  if (rig.backend->driveState(0) != Cia402State::OperationEnabled)
    state.SkipWithError("drives not enabled");
  for (auto _ : state) {
    rig.cycle();
    benchmark::DoNotOptimize(rig.sample.encoder_counts[0]);
  }
}

/// The same period on the simulated device alone (--backend sim): the plant's share of the
/// number above, so that the difference is the CANopen exchange.
void BM_SimulatedBackendCycle_Sophia3(benchmark::State& state) {
  test::CanopenBackendRig rig;  // its model and command
  SimulatedBackend sim(rig.model, simulatedDeviceOptions(rig.model, runtimeDefaults(rig.model)),
                       rig.model.home(), rig.start_tensions);
  SensorReadings r;
  DriveCommand c = rig.command;
  for (auto _ : state) {
    sim.read(r);
    if (c.block.size() == 0) c.block = r.block;
    c.watchdog = !c.watchdog;
    sim.write(c);
    sim.advance();
    benchmark::DoNotOptimize(r.encoder_counts[0]);
  }
}

}  // namespace

BENCHMARK(BM_CanopenCycle_FourDrives)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CanopenBackendCycle_Sophia3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SimulatedBackendCycle_Sophia3)->Unit(benchmark::kMicrosecond);
