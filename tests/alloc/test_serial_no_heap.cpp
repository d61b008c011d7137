// SerialBackend's read() and write() and the runtime's cycle over the CUBE^2 serial board never
// touch the heap: the simulated board on a pseudo-terminal, CUBE^2 held at home under the joint
// controller. The board's step (advance(): the simulation's lockstep) is left out of the count
// only where it runs the simulated device; the host's side is counted whole. This executable
// replaces malloc, calloc and realloc with counting ones (counting_malloc.hpp).
#include <gtest/gtest.h>

#include "../serial_rig.hpp"
#include "counting_malloc.hpp"

using namespace cablekit;

TEST(SerialNoHeap, ReadWriteAndTheRuntimeCycleOverTheBoard) {
  test::SerialRig rig(true, 1, {0, 0, 0, 0, 0, 0});
  rig.run(1);
  rig.send(DeviceEvent::Enable);
  ASSERT_TRUE(rig.until(DeviceState::WaitingForCommands, 40));
  rig.run(200);
  long host = 0;
  for (int k = 0; k < 2000; ++k) {
    const long before = g_mallocs.load();
    rig.runtime->cycle();  // read(), the fault checks, the controller, write()
    host += g_mallocs.load() - before;
    rig.drive->advance();
  }
  EXPECT_EQ(host, 0);
  EXPECT_EQ(rig.runtime->state(), DeviceState::WaitingForCommands);
  EXPECT_EQ(rig.serial->linkState(), SerialLinkState::Up);
  // The backend alone, every kind of frame it writes (enable edges send a reset too).
  SensorReadings r;
  DriveCommand c;
  c.mode = DriveMode::Voltage;
  c.value.setZero(rig.model.numCables());
  long direct = 0;
  for (int k = 0; k < 500; ++k) {
    c.inhibit = (k / 50) % 2 == 1;
    c.value.setConstant(0.01 * (k % 7));
    const long before = g_mallocs.load();
    rig.serial->read(r);
    rig.serial->write(c);
    direct += g_mallocs.load() - before;
    rig.serial->advance();
  }
  EXPECT_EQ(direct, 0);
  // The port unplugged and plugged again: read() reopens it (and says hello) without the heap.
  // The re-plug itself is the board's side (a new pseudo-terminal) and is not counted.
  rig.board->unplug();
  long lost = 0;
  for (int k = 0; k < 450; ++k) {
    const long before = g_mallocs.load();
    rig.runtime->cycle();
    lost += g_mallocs.load() - before;
    rig.drive->advance();
  }
  rig.board->replug();
  for (int k = 0; k < 450; ++k) {
    const long before = g_mallocs.load();
    rig.runtime->cycle();
    lost += g_mallocs.load() - before;
    rig.drive->advance();
  }
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(rig.serial->linkState(), SerialLinkState::Up);
  EXPECT_GE(rig.serial->stats().reconnects, 1u);
}
