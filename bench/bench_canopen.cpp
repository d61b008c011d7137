// One CANopen control cycle over the virtual bus for Sophia-3's four drives (docs/drives.md):
// the master's process, Cia402Drive updates, RPDOs and SYNC, two bus ticks, the simulated
// drives' SYNC handling and TPDOs. The drives' own work is inside the number.
#include <benchmark/benchmark.h>

#include <vector>

#include "cablekit/device/canopen.hpp"
#include "cablekit/device/canopen_slave.hpp"
#include "cablekit/device/cia402.hpp"

using namespace cablekit;

namespace {

void BM_CanopenCycle_FourDrives(benchmark::State& state) {
  VirtualCanBus bus;
  CanopenMaster master(bus.attach(), CanopenMasterOptions{});
  std::vector<IdealSlaveMotor> motors(4, IdealSlaveMotor(-5000, 5000, 0));
  std::vector<SimulatedCia402Drive> slaves;
  std::vector<Cia402Drive> drives;
  slaves.reserve(4);
  drives.reserve(4);
  const Cia402Mode modes[4] = {
      Cia402Mode::CyclicSynchronousTorque, Cia402Mode::CyclicSynchronousTorque,
      Cia402Mode::CyclicSynchronousPosition, Cia402Mode::CyclicSynchronousPosition};
  for (int k = 0; k < 4; ++k) {
    slaves.emplace_back(bus.attach(), SimulatedDriveOptions{10 * (k + 1)},
                        motors[static_cast<size_t>(k)]);
    drives.emplace_back(master, master.addNode(cia402NodeConfig(10 * (k + 1), modes[k], 20)));
    slaves.back().powerOn(0);
    queueCia402Setup(master, k, modes[k]);
  }
  Micros now = 0;
  auto cycle = [&] {
    master.process(now);
    for (auto& d : drives) d.update();
    master.sync(now);
    bus.tick();
    for (auto& s : slaves) s.step(now);
    bus.tick();
    now += 1000;
  };
  for (int c = 0; c < 100; ++c) cycle();
  master.nmt(NmtCommand::Start, 0);
  for (auto& d : drives) d.request(Cia402State::OperationEnabled);
  for (int c = 0; c < 20; ++c) cycle();
  for (auto& d : drives) {
    if (d.state() != Cia402State::OperationEnabled) state.SkipWithError("drives not enabled");
  }
  std::int32_t k = 0;
  for (auto _ : state) {
    drives[0].setTargets(static_cast<std::int16_t>(k % 300), 0);
    drives[2].setTargets(0, ++k);
    cycle();
    benchmark::DoNotOptimize(drives[2].positionActual());
  }
}

}  // namespace

BENCHMARK(BM_CanopenCycle_FourDrives)->Unit(benchmark::kMicrosecond);
