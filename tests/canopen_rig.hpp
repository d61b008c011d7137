// Sophia-3's four drives (nodes 10, 20, 30, 40, thesis 5.2) on the virtual bus with the CANopen
// master, for the no-allocation test and the benchmark of the cyclic exchange (docs/drives.md).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "cablekit/device/canopen.hpp"
#include "cablekit/device/canopen_backend.hpp"
#include "cablekit/device/canopen_slave.hpp"
#include "cablekit/device/cia402.hpp"
#include "cablekit/device/runtime.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/statics/tension_distribution.hpp"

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

/// A robot's CanopenBackend on the virtual bus (canopen:virtual), started, with a command that
/// enables every drive holding 5 N in each cable and the blocks at home.
struct CanopenBackendRig {
  explicit CanopenBackendRig(const std::string& robot = "sophia3") : model(loadRobot(robot)) {
    CanopenBackendOptions co;
    co.plant = simulatedDeviceOptions(model, runtimeDefaults(model));
    restTensions(model, model.home(), model.planeTilt(), model.device().limits.f_min,
                 model.device().limits.f_max, start_tensions);
    backend = std::make_unique<CanopenBackend>(model, co, model.home(), start_tensions);
    backend->start();
    const int n = model.numCables();
    command.mode = DriveMode::Torque;
    command.value.resize(n);
    for (int i = 0; i < n; ++i)
      command.value[i] = 5.0 * model.cable(i).winch.drum_radius / model.cable(i).winch.gear_ratio;
    command.inhibit = false;
  }
  /// One control period: read, write, advance (bus, drives, plant).
  void cycle() {
    backend->read(sample);
    if (command.block.size() == 0 && sample.block.size() > 0) command.block = sample.block;
    command.watchdog = !command.watchdog;
    backend->write(command);
    backend->advance();
  }

  RobotModel model;
  CableVector start_tensions;  ///< The plant at rest at home with these.
  std::unique_ptr<CanopenBackend> backend;
  DriveCommand command;
  SensorReadings sample;
};

}  // namespace cablekit::test
