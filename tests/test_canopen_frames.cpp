// CAN frames, the virtual bus and its faults, and SocketCAN's frame packing. The SocketCAN
// transport itself cannot be tested here: no CAN hardware, no kernel CAN (docs/drives.md).
#include <gtest/gtest.h>
#include <linux/can.h>

#include <string>

#include "cablekit/device/socketcan.hpp"
#include "cablekit/error.hpp"
#include "canopen_frames.hpp"

using namespace cablekit;
using cablekit::testing_frames::frame;

TEST(CanopenFrames, ValidityEqualityAndText) {
  EXPECT_TRUE(frame(0x7FF, {}).valid());
  CanFrame big = frame(0x800, {});
  EXPECT_FALSE(big.valid());
  CanFrame long_dlc = frame(0x100, {});
  long_dlc.dlc = 9;
  EXPECT_FALSE(long_dlc.valid());
  // Bytes beyond the DLC do not count.
  CanFrame a = frame(0x60A, {0x2F, 0x60});
  CanFrame b = a;
  b.data[5] = 0x99;
  EXPECT_EQ(a, b);
  b.data[1] = 0x61;
  EXPECT_FALSE(a == b);
  EXPECT_EQ(toString(frame(0x60A, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00})),
            "0x60A: 2F 60 60 00 0A 00 00 00");
  EXPECT_EQ(toString(frame(0x080, {})), "0x080: (no data)");
  EXPECT_STREQ(toString(CanStatus::BusOff), "bus_off");
}

TEST(CanopenFrames, VirtualBusDeliversToEveryOtherPortAfterOneTickInOrder) {
  VirtualCanBus bus;
  VirtualCanPort& a = bus.attach();
  VirtualCanPort& b = bus.attach();
  VirtualCanPort& c = bus.attach();
  ASSERT_EQ(a.send(frame(0x181, {1})), CanStatus::Ok);
  ASSERT_EQ(a.send(frame(0x182, {2})), CanStatus::Ok);
  CanFrame got;
  EXPECT_EQ(b.receive(got), CanStatus::Empty);  // not before the tick ends
  bus.tick();
  for (VirtualCanPort* p : {&b, &c}) {
    ASSERT_EQ(p->receive(got), CanStatus::Ok);
    EXPECT_EQ(got, frame(0x181, {1}));
    ASSERT_EQ(p->receive(got), CanStatus::Ok);
    EXPECT_EQ(got, frame(0x182, {2}));
    EXPECT_EQ(p->receive(got), CanStatus::Empty);
  }
  EXPECT_EQ(a.receive(got), CanStatus::Empty);  // no echo to the sender
  CanFrame bad = frame(0x100, {});
  bad.dlc = 9;
  EXPECT_EQ(a.send(bad), CanStatus::Invalid);
  EXPECT_EQ(bus.sent(), 2);
}

TEST(CanopenFrames, VirtualBusInjectsLossDelayCorruptionBusOffAndASilentNode) {
  VirtualCanBus bus;
  VirtualCanPort& a = bus.attach();
  VirtualCanPort& b = bus.attach();
  CanFrame got;
  // Loss: the next two frames, then every frame of one COB-ID.
  bus.faults().drop_next = 2;
  for (std::uint8_t k = 0; k < 4; ++k) a.send(frame(0x200, {k}));
  bus.tick();
  ASSERT_EQ(b.receive(got), CanStatus::Ok);
  EXPECT_EQ(got.data[0], 2);
  ASSERT_EQ(b.receive(got), CanStatus::Ok);
  EXPECT_EQ(got.data[0], 3);
  EXPECT_EQ(bus.lost(), 2);
  bus.faults().drop_id = 0x701;
  a.send(frame(0x701, {0x05}));
  a.send(frame(0x181, {0x27}));
  bus.tick();
  ASSERT_EQ(b.receive(got), CanStatus::Ok);
  EXPECT_EQ(got.id, 0x181);
  EXPECT_EQ(b.receive(got), CanStatus::Empty);
  bus.faults().drop_id = -1;
  // Delay: three ticks more.
  bus.faults().extra_delay_ticks = 3;
  a.send(frame(0x080, {}));
  for (int k = 0; k < 3; ++k) {
    bus.tick();
    EXPECT_EQ(b.receive(got), CanStatus::Empty);
  }
  bus.tick();
  EXPECT_EQ(b.receive(got), CanStatus::Ok);
  bus.faults().extra_delay_ticks = 0;
  // Corruption: bit 0 of byte 0 flipped and the DLC cut to 2.
  bus.faults().corrupt_id = 0x181;
  bus.faults().corrupt_dlc = 2;
  a.send(frame(0x181, {0x27, 0x02, 0x00, 0x00}));
  bus.tick();
  ASSERT_EQ(b.receive(got), CanStatus::Ok);
  EXPECT_EQ(got, frame(0x181, {0x26, 0x02}));
  bus.faults().corrupt_id = -1;
  // Bus-off: neither sends nor receives; recovered, it works again.
  b.setBusOff(true);
  EXPECT_EQ(b.send(frame(0x181, {})), CanStatus::BusOff);
  a.send(frame(0x182, {}));
  bus.tick();
  EXPECT_EQ(b.receive(got), CanStatus::BusOff);
  b.setBusOff(false);
  EXPECT_EQ(b.receive(got), CanStatus::Empty);  // what came while bus-off is gone
  // Silent node: it hears, nobody hears it.
  a.setSilent(true);
  b.send(frame(0x181, {}));
  a.send(frame(0x182, {}));
  bus.tick();
  EXPECT_EQ(a.receive(got), CanStatus::Ok);
  EXPECT_EQ(b.receive(got), CanStatus::Empty);
}

TEST(CanopenFrames, VirtualBusCountsReceiveOverrunsAndRefusesAPortTooMany) {
  VirtualCanBus bus;
  VirtualCanPort& a = bus.attach();
  VirtualCanPort& b = bus.attach();
  for (int k = 0; k < 300; ++k) {
    a.send(frame(0x181, {}));
    if (k % 100 == 99) bus.tick();
  }
  bus.tick();
  EXPECT_EQ(b.pending(), 256);
  EXPECT_EQ(b.overruns(), 300 - 256);
  for (int k = 2; k < VirtualCanBus::kMaxPorts; ++k) bus.attach();
  EXPECT_THROW(bus.attach(), Error);
}

// SocketCAN: only the packing into Linux's struct can_frame can be tested on this machine.
TEST(CanopenFrames, SocketCanPacksStandardFramesIntoCanFrame) {
  can_frame raw;
  toSocketCan(frame(0x60A, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00}), raw);
  EXPECT_EQ(raw.can_id, 0x60Au);  // no EFF, RTR or ERR flag
  EXPECT_EQ(raw.len, 8);
  const std::uint8_t expected[8] = {0x2F, 0x60, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(raw.data[i], expected[i]) << "byte " << i;
  toSocketCan(frame(0x080, {}), raw);
  EXPECT_EQ(raw.can_id, 0x080u);
  EXPECT_EQ(raw.len, 0);
  EXPECT_EQ(raw.data[0], 0);

  CanFrame back;
  can_frame in{};
  in.can_id = 0x18A;
  in.len = 3;
  in.data[0] = 0x27;
  in.data[1] = 0x06;
  in.data[2] = 0xFF;
  ASSERT_TRUE(fromSocketCan(in, back));
  EXPECT_EQ(back, frame(0x18A, {0x27, 0x06, 0xFF}));
  for (canid_t flag : {CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG}) {
    can_frame odd = in;
    odd.can_id |= flag;
    EXPECT_FALSE(fromSocketCan(odd, back)) << "flag " << flag;
  }
  can_frame too_long = in;
  too_long.len = 9;
  EXPECT_FALSE(fromSocketCan(too_long, back));
}

TEST(CanopenFrames, SocketCanNamesTheInterfaceItCannotOpen) {
  try {
    SocketCanTransport t("nosuchcan7");
    FAIL() << "opened an interface that does not exist";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'nosuchcan7'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SocketCanTransport(std::string(40, 'x')), Error);
}
