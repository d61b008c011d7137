// Sophia-3's four drives (nodes 10, 20, 30, 40, thesis 5.2) on the virtual bus with the CANopen
// master, for the no-allocation test and the benchmark of the cyclic exchange (docs/drives.md).
#pragma once

#include <array>
#include <vector>

#include "cablekit/device/canopen.hpp"
#include "cablekit/device/canopen_slave.hpp"
#include "cablekit/device/cia402.hpp"

namespace cablekit::test {

/// Master, bus and four simulated drives: two in cyclic torque, one in cyclic position, the
/// fourth in `fourth` (the screw). Not copyable: the drives refer to the master and the motors.
struct FourDriveRig {
  explicit FourDriveRig(Cia402Mode fourth)
      : master(bus.attach(), CanopenMasterOptions{}), motors(4, IdealSlaveMotor(-5000, 5000, 0)) {
    const std::array<Cia402Mode, 4> modes = {Cia402Mode::CyclicSynchronousTorque,
                                             Cia402Mode::CyclicSynchronousTorque,
                                             Cia402Mode::CyclicSynchronousPosition, fourth};
    slaves.reserve(4);
    drives.reserve(4);
    for (int k = 0; k < 4; ++k) {
      const auto m = modes[static_cast<size_t>(k)];
      slaves.emplace_back(bus.attach(), SimulatedDriveOptions{10 * (k + 1)},
                          motors[static_cast<size_t>(k)]);
      drives.emplace_back(master, master.addNode(cia402NodeConfig(10 * (k + 1), m, 20)));
      slaves.back().powerOn(0);
      queueCia402Setup(master, k, m);
    }
  }
  FourDriveRig(const FourDriveRig&) = delete;
  FourDriveRig& operator=(const FourDriveRig&) = delete;

  /// One 1 ms cycle: the master's process, the drives' updates, SYNC, the bus, the drives' SYNC.
  void cycle() {
    master.process(now);
    for (auto& d : drives) d.update();
    master.sync(now);
    bus.tick();
    for (auto& s : slaves) s.step(now);
    bus.tick();
    now += 1000;
  }
  /// Start-up (100 cycles of SDO set-up), NMT start, enable every drive (20 cycles); true when
  /// all are operation enabled.
  bool enable() {
    for (int c = 0; c < 100; ++c) cycle();
    master.nmt(NmtCommand::Start, 0);
    for (auto& d : drives) d.request(Cia402State::OperationEnabled);
    for (int c = 0; c < 20; ++c) cycle();
    for (auto& d : drives)
      if (d.state() != Cia402State::OperationEnabled) return false;
    return true;
  }

  VirtualCanBus bus;
  CanopenMaster master;
  std::vector<IdealSlaveMotor> motors;
  std::vector<SimulatedCia402Drive> slaves;
  std::vector<Cia402Drive> drives;
  Micros now = 0;
};

}  // namespace cablekit::test
