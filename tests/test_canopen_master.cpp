// The CiA 301/402 master against frames written here from the standards: a test port on the
// virtual bus sees what the master sends and plays the node's replies byte by byte.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cablekit/device/canopen.hpp"
#include "cablekit/device/cia402.hpp"
#include "cablekit/error.hpp"
#include "canopen_frames.hpp"

using namespace cablekit;
using cablekit::testing_frames::frame;

namespace {

/// A master on a bus with one test port that stands for the nodes.
struct Rig {
  VirtualCanBus bus;
  VirtualCanPort& master_port = bus.attach();
  VirtualCanPort& node = bus.attach();
  CanopenMaster master;
  Micros now = 0;
  explicit Rig(CanopenMasterOptions o = {}) : master(master_port, o) {}
  /// Every frame the master sent that reached the test port.
  std::vector<CanFrame> sent() {
    bus.tick();
    std::vector<CanFrame> out;
    CanFrame f;
    while (node.receive(f) == CanStatus::Ok) out.push_back(f);
    return out;
  }
  void reply(const CanFrame& f) {
    node.send(f);
    bus.tick();
  }
};

CanopenNodeConfig plainNode(int id, std::uint16_t heartbeat_ms = 0) {
  CanopenNodeConfig c;
  c.id = id;
  c.heartbeat_ms = heartbeat_ms;
  return c;
}

}  // namespace

TEST(CanopenMaster, NmtSyncAndSdoRequestFramesAreTheStandardsBytes) {
  // CiA 301: NMT on COB-ID 0x000, [command specifier, node id].
  EXPECT_EQ(nmtFrame(NmtCommand::Start, 10), frame(0x000, {0x01, 0x0A}));
  EXPECT_EQ(nmtFrame(NmtCommand::Stop, 10), frame(0x000, {0x02, 0x0A}));
  EXPECT_EQ(nmtFrame(NmtCommand::EnterPreOperational, 0), frame(0x000, {0x80, 0x00}));
  EXPECT_EQ(nmtFrame(NmtCommand::ResetNode, 40), frame(0x000, {0x81, 0x28}));
  EXPECT_EQ(nmtFrame(NmtCommand::ResetCommunication, 127), frame(0x000, {0x82, 0x7F}));
  EXPECT_EQ(syncFrame(), frame(0x080, {}));
  // Expedited downloads: 0x2F one byte, 0x2B two, 0x27 three, 0x23 four.
  EXPECT_EQ(sdoDownloadFrame(10, 0x6060, 0, 10, 1),
            frame(0x60A, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00}));
  EXPECT_EQ(sdoDownloadFrame(20, 0x1017, 0, 100, 2),
            frame(0x614, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0x00, 0x00}));
  EXPECT_EQ(sdoDownloadFrame(30, 0x1600, 1, 0x60400010, 4),
            frame(0x61E, {0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}));
  EXPECT_EQ(sdoDownloadFrame(1, 0x2000, 3, 0x00ABCDEF, 3),
            frame(0x601, {0x27, 0x00, 0x20, 0x03, 0xEF, 0xCD, 0xAB, 0x00}));
  EXPECT_EQ(sdoUploadFrame(10, 0x6041, 0),
            frame(0x60A, {0x40, 0x41, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(sdoAbortFrame(10, 0x6060, 0, SdoAbort::ProtocolTimedOut),
            frame(0x60A, {0x80, 0x60, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05}));
  // The predefined connection set.
  EXPECT_EQ(cob::emcy(10), 0x08A);
  EXPECT_EQ(cob::tpdo(1, 10), 0x18A);
  EXPECT_EQ(cob::rpdo(1, 10), 0x20A);
  EXPECT_EQ(cob::tpdo(4, 10), 0x48A);
  EXPECT_EQ(cob::rpdo(4, 10), 0x50A);
  EXPECT_EQ(cob::sdoResponse(10), 0x58A);
  EXPECT_EQ(cob::heartbeat(10), 0x70A);
}

TEST(CanopenMaster, AbortCodesHaveCia301ValuesAndNames) {
  struct Row {
    SdoAbort code;
    std::uint32_t value;
    const char* words;
  };
  const Row rows[] = {
      {SdoAbort::ToggleBitNotAlternated, 0x05030000, "toggle bit"},
      {SdoAbort::ProtocolTimedOut, 0x05040000, "timed out"},
      {SdoAbort::CommandSpecifierInvalid, 0x05040001, "command specifier"},
      {SdoAbort::OutOfMemory, 0x05040005, "memory"},
      {SdoAbort::UnsupportedAccess, 0x06010000, "unsupported access"},
      {SdoAbort::WriteOnly, 0x06010001, "write only"},
      {SdoAbort::ReadOnly, 0x06010002, "read only"},
      {SdoAbort::ObjectDoesNotExist, 0x06020000, "does not exist"},
      {SdoAbort::ObjectNotMappable, 0x06040041, "cannot be mapped"},
      {SdoAbort::PdoLengthExceeded, 0x06040042, "exceed PDO length"},
      {SdoAbort::ParameterIncompatible, 0x06040043, "parameter incompatibility"},
      {SdoAbort::DeviceIncompatible, 0x06040047, "internal incompatibility"},
      {SdoAbort::HardwareError, 0x06060000, "hardware error"},
      {SdoAbort::LengthMismatch, 0x06070010, "does not match"},
      {SdoAbort::LengthTooHigh, 0x06070012, "too high"},
      {SdoAbort::LengthTooLow, 0x06070013, "too low"},
      {SdoAbort::SubindexDoesNotExist, 0x06090011, "sub-index"},
      {SdoAbort::InvalidValue, 0x06090030, "invalid value"},
      {SdoAbort::ValueTooHigh, 0x06090031, "written too high"},
      {SdoAbort::ValueTooLow, 0x06090032, "written too low"},
      {SdoAbort::GeneralError, 0x08000000, "general error"},
      {SdoAbort::CannotTransfer, 0x08000020, "cannot be transferred"},
      {SdoAbort::CannotTransferLocalControl, 0x08000021, "local control"},
      {SdoAbort::CannotTransferDeviceState, 0x08000022, "present device state"},
  };
  for (const Row& r : rows) {
    EXPECT_EQ(static_cast<std::uint32_t>(r.code), r.value);
    EXPECT_NE(std::string(toString(r.code)).find(r.words), std::string::npos) << r.words;
  }
}

TEST(CanopenMaster, SdoDownloadWaitsForTheConfirmationThenTheNext) {
  Rig r;
  const int s = r.master.addNode(plainNode(10));
  ASSERT_TRUE(r.master.sdoWrite(s, 0x6060, 0, 10, 1));
  ASSERT_TRUE(r.master.sdoWrite(s, 0x607C, 0, 0xFFFFFF9C, 4));  // -100
  r.master.process(r.now);
  auto out = r.sent();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], frame(0x60A, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00}));
  r.master.process(r.now += 100);
  EXPECT_TRUE(r.sent().empty());  // one transfer at a time
  EXPECT_EQ(r.master.sdoState(s), SdoQueueState::Busy);
  r.reply(frame(0x58A, {0x60, 0x60, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  r.master.process(r.now += 100);
  out = r.sent();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], frame(0x60A, {0x23, 0x7C, 0x60, 0x00, 0x9C, 0xFF, 0xFF, 0xFF}));
  r.reply(frame(0x58A, {0x60, 0x7C, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  r.master.process(r.now += 100);
  EXPECT_EQ(r.master.sdoState(s), SdoQueueState::Idle);
  EXPECT_FALSE(r.master.sdoWrite(s, 0x6060, 0, 10, 3)) << "three bytes is not a CiA size here";
}

TEST(CanopenMaster, SdoUploadDecodesEveryExpeditedSize) {
  struct Row {
    std::uint8_t command;
    std::uint32_t value;
    int size;
  };
  // Command byte 0x4F/0x4B/0x47/0x43: expedited with 1/2/3/4 bytes; 0x42: size not indicated.
  const Row rows[] = {{0x4F, 0x0A, 1},
                      {0x4B, 0x0237, 2},
                      {0x47, 0x563412, 3},
                      {0x43, 0x78563412, 4},
                      {0x42, 0x78563412, 4}};
  for (const Row& row : rows) {
    Rig r;
    const int s = r.master.addNode(plainNode(10));
    ASSERT_TRUE(r.master.sdoRead(s, 0x6041, 0));
    r.master.process(r.now);
    auto out = r.sent();
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0], frame(0x60A, {0x40, 0x41, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
    // Bytes past the size are garbage the client must ignore.
    r.reply(frame(0x58A, {row.command, 0x41, 0x60, 0x00, 0x12, 0x34, 0x56, 0x78}));
    if (row.size == 1) {
      r.reply(frame(0x58A, {0x4F, 0x41, 0x60, 0x00, 0x0A, 0xEE, 0xEE, 0xEE}));
    }
    r.master.process(r.now += 100);
    EXPECT_EQ(r.master.sdoState(s), SdoQueueState::Idle) << int(row.command);
    if (row.size == 1) {
      EXPECT_EQ(r.master.sdoValue(s), 0x12u);  // the first reply completed it
    } else if (row.size == 2) {
      EXPECT_EQ(r.master.sdoValue(s), 0x3412u);
    } else if (row.size == 3) {
      EXPECT_EQ(r.master.sdoValue(s), 0x563412u);
    } else {
      EXPECT_EQ(r.master.sdoValue(s), 0x78563412u);
    }
    EXPECT_EQ(r.master.sdoSize(s), row.size);
  }
}

TEST(CanopenMaster, SdoAbortByTheServerStopsTheQueueAndNamesNodeObjectAndCode) {
  Rig r;
  const int s = r.master.addNode(plainNode(10));
  r.master.sdoWrite(s, 0x6060, 0, 1, 1);
  r.master.sdoWrite(s, 0x6098, 0, 17, 1);
  r.master.process(r.now);
  r.sent();
  // An abort about another object is not this transfer's.
  r.reply(frame(0x58A, {0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06}));
  r.master.process(r.now += 100);
  EXPECT_EQ(r.master.sdoState(s), SdoQueueState::Busy);
  r.reply(frame(0x58A, {0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06}));
  r.master.process(r.now += 100);
  ASSERT_EQ(r.master.sdoState(s), SdoQueueState::Failed);
  const SdoFailure& f = r.master.sdoFailure(s);
  EXPECT_EQ(f.code, SdoAbort::InvalidValue);
  EXPECT_TRUE(f.by_server);
  EXPECT_EQ(toString(f),
            "node 10: SDO download 0x6060:00 aborted by the server: invalid value for parameter "
            "(0x06090030)");
  EXPECT_TRUE(r.sent().empty()) << "the rest of the queue is dropped";
  EXPECT_FALSE(r.master.sdoWrite(s, 0x6060, 0, 10, 1)) << "until the failure is cleared";
  r.master.clearSdo(s);
  EXPECT_TRUE(r.master.sdoWrite(s, 0x6060, 0, 10, 1));
}

TEST(CanopenMaster, SdoTimeOutAbortsWith05040000AndAnUnsupportedReplyWith05040001) {
  CanopenMasterOptions o;
  o.sdo_timeout = 20000;
  Rig r(o);
  const int s = r.master.addNode(plainNode(10));
  r.master.sdoWrite(s, 0x6060, 0, 10, 1);
  r.master.process(r.now);
  r.sent();
  r.master.process(r.now = 20000);
  EXPECT_EQ(r.master.sdoState(s), SdoQueueState::Busy) << "not before the time-out has passed";
  r.master.process(r.now = 20001);
  ASSERT_EQ(r.master.sdoState(s), SdoQueueState::Failed);
  EXPECT_EQ(r.master.sdoFailure(s).code, SdoAbort::ProtocolTimedOut);
  EXPECT_FALSE(r.master.sdoFailure(s).by_server);
  auto out = r.sent();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], frame(0x60A, {0x80, 0x60, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05}));

  // A segmented upload (0x41: not expedited, size indicated) is not supported by the client.
  r.master.clearSdo(s);
  r.master.sdoRead(s, 0x1008, 0);
  r.master.process(r.now += 100);
  r.sent();
  r.reply(frame(0x58A, {0x41, 0x08, 0x10, 0x00, 0x20, 0x00, 0x00, 0x00}));
  r.master.process(r.now += 100);
  ASSERT_EQ(r.master.sdoState(s), SdoQueueState::Failed);
  EXPECT_EQ(r.master.sdoFailure(s).code, SdoAbort::CommandSpecifierInvalid);
  out = r.sent();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], frame(0x60A, {0x80, 0x08, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05}));
}

TEST(CanopenMaster, PdoConfigurationFollowsCia301sOrder) {
  Rig r;
  CanopenNodeConfig c = plainNode(10, 50);
  c.rpdos.push_back(PdoMap{1, 0x01, {PdoEntry{0x6040, 0, 16}}});
  c.tpdos.push_back(PdoMap{2, 0x02, {PdoEntry{0x6041, 0, 16}, PdoEntry{0x6064, 0, 32}}});
  const int s = r.master.addNode(c);
  ASSERT_TRUE(r.master.queuePdoConfiguration(s));
  // Written from CiA 301: heartbeat, then per PDO: COB-ID with bit 31 (not valid), transmission
  // type, mapping count 0, the entries, the count, COB-ID without bit 31.
  const std::vector<CanFrame> expected = {
      frame(0x60A, {0x2B, 0x17, 0x10, 0x00, 0x32, 0x00, 0x00, 0x00}),  // 0x1017 = 50 ms
      frame(0x60A, {0x23, 0x00, 0x14, 0x01, 0x0A, 0x02, 0x00, 0x80}),  // RPDO1 off
      frame(0x60A, {0x2F, 0x00, 0x14, 0x02, 0x01, 0x00, 0x00, 0x00}),  // every SYNC
      frame(0x60A, {0x2F, 0x00, 0x16, 0x00, 0x00, 0x00, 0x00, 0x00}),
      frame(0x60A, {0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}),  // 0x6040:00, 16 bits
      frame(0x60A, {0x2F, 0x00, 0x16, 0x00, 0x01, 0x00, 0x00, 0x00}),
      frame(0x60A, {0x23, 0x00, 0x14, 0x01, 0x0A, 0x02, 0x00, 0x00}),  // RPDO1 on 0x20A
      frame(0x60A, {0x23, 0x01, 0x14, 0x01, 0x0A, 0x03, 0x00, 0x80}),  // RPDO2 off
      frame(0x60A, {0x23, 0x02, 0x14, 0x01, 0x0A, 0x04, 0x00, 0x80}),  // RPDO3 off
      frame(0x60A, {0x23, 0x03, 0x14, 0x01, 0x0A, 0x05, 0x00, 0x80}),  // RPDO4 off
      frame(0x60A, {0x23, 0x00, 0x18, 0x01, 0x8A, 0x01, 0x00, 0x80}),  // TPDO1 off
      frame(0x60A, {0x23, 0x01, 0x18, 0x01, 0x8A, 0x02, 0x00, 0x80}),  // TPDO2 off
      frame(0x60A, {0x2F, 0x01, 0x18, 0x02, 0x02, 0x00, 0x00, 0x00}),  // every 2nd SYNC
      frame(0x60A, {0x2F, 0x01, 0x1A, 0x00, 0x00, 0x00, 0x00, 0x00}),
      frame(0x60A, {0x23, 0x01, 0x1A, 0x01, 0x10, 0x00, 0x41, 0x60}),  // 0x6041:00, 16
      frame(0x60A, {0x23, 0x01, 0x1A, 0x02, 0x20, 0x00, 0x64, 0x60}),  // 0x6064:00, 32
      frame(0x60A, {0x2F, 0x01, 0x1A, 0x00, 0x02, 0x00, 0x00, 0x00}),
      frame(0x60A, {0x23, 0x01, 0x18, 0x01, 0x8A, 0x02, 0x00, 0x00}),  // TPDO2 on 0x28A
      frame(0x60A, {0x23, 0x02, 0x18, 0x01, 0x8A, 0x03, 0x00, 0x80}),  // TPDO3 off
      frame(0x60A, {0x23, 0x03, 0x18, 0x01, 0x8A, 0x04, 0x00, 0x80}),  // TPDO4 off
  };
  for (size_t k = 0; k < expected.size(); ++k) {
    r.master.process(r.now += 100);
    auto out = r.sent();
    ASSERT_EQ(out.size(), 1u) << "request " << k;
    EXPECT_EQ(out[0], expected[k]) << "request " << k << ": " << toString(out[0]);
    CanFrame ok = frame(0x58A, {0x60, out[0].data[1], out[0].data[2], out[0].data[3], 0, 0, 0, 0});
    r.reply(ok);
  }
  r.master.process(r.now += 100);
  EXPECT_EQ(r.master.sdoState(s), SdoQueueState::Idle);
  EXPECT_TRUE(r.sent().empty());
}

TEST(CanopenMaster, NodeConfigurationsAreValidated) {
  CanopenNodeConfig c = plainNode(0);
  EXPECT_NE(c.validate().find("node id 0"), std::string::npos);
  c = plainNode(10);
  c.tpdos.push_back(
      PdoMap{1, 0x01, {PdoEntry{0x6064, 0, 32}, PdoEntry{0x6064, 0, 32}, PdoEntry{0x6041, 0, 16}}});
  EXPECT_NE(c.validate().find("80 bits"), std::string::npos) << c.validate();
  c = plainNode(10);
  c.rpdos.push_back(PdoMap{5, 0x01, {}});
  EXPECT_NE(c.validate().find("RPDO5"), std::string::npos) << c.validate();
  c = plainNode(10);
  c.rpdos.push_back(PdoMap{1, 0xFE, {}});
  EXPECT_NE(c.validate().find("transmission type 0xFE"), std::string::npos) << c.validate();
  Rig r;
  r.master.addNode(plainNode(10));
  EXPECT_THROW(r.master.addNode(plainNode(10)), Error);
}

TEST(CanopenMaster, HeartbeatConsumerDetectsALostNodeWithinThreePeriods) {
  // Producer 100 ms, checked every 1 ms: lost after 2 periods of silence, never later than 3.
  for (Micros silent_from : {250'000, 299'000, 300'500, 333'333}) {
    Rig r;
    const int s = r.master.addNode(plainNode(10, 100));
    Micros last = 0;
    for (Micros t = 0; t <= 1'000'000; t += 1000) {
      if (t % 100'000 == 0 && t < silent_from) {
        r.reply(frame(0x70A, {0x05}));
        last = t;
      }
      r.master.process(t);
      if (r.master.lost(s)) break;
    }
    ASSERT_TRUE(r.master.lost(s));
    EXPECT_GT(r.master.lostAt(s), last + 200'000);
    EXPECT_LE(r.master.lostAt(s), last + 201'000);
    EXPECT_LE(r.master.lostAt(s), silent_from + 300'000);
    EXPECT_EQ(r.master.nmtState(s), NmtState::Operational);
    // A heartbeat again: found.
    r.reply(frame(0x70A, {0x7F}));
    r.master.process(r.master.lostAt(s) + 1000);
    EXPECT_FALSE(r.master.lost(s));
    EXPECT_EQ(r.master.nmtState(s), NmtState::PreOperational);
  }
  // A node never heard from is lost after its consumer time too; boot-ups are counted.
  Rig r;
  const int s = r.master.addNode(plainNode(10, 100));
  r.master.process(0);
  r.master.process(200'001);
  EXPECT_TRUE(r.master.lost(s));
  r.reply(frame(0x70A, {0x00}));
  r.master.process(200'002);
  EXPECT_EQ(r.master.bootUps(s), 1);
  EXPECT_EQ(r.master.nmtState(s), NmtState::BootUp);
}

TEST(CanopenMaster, SyncSendsRpdosOfOperationalNodesThenSyncAtTheControlRate) {
  CanopenMasterOptions o;
  o.sync_period = 1000;
  Rig r(o);
  const int s = r.master.addNode(cia402NodeConfig(10, Cia402Mode::CyclicSynchronousTorque, 100));
  Cia402Drive d(r.master, s);
  d.setTargets(-100, 0x12345678);
  r.master.process(0);
  EXPECT_EQ(r.master.sync(0), CanStatus::Ok);
  auto out = r.sent();
  ASSERT_EQ(out.size(), 1u) << "a pre-operational node gets no PDO";
  EXPECT_EQ(out[0], frame(0x080, {}));
  r.master.sync(500);
  EXPECT_TRUE(r.sent().empty()) << "not due";
  r.reply(frame(0x70A, {0x05}));
  r.master.process(1000);
  // The drive says operation enabled (0x0027) with torque 0x0064 at position 0x00000200.
  r.reply(frame(0x18A, {0x37, 0x02, 0x64, 0x00, 0x00, 0x02, 0x00, 0x00}));
  r.reply(frame(0x28A, {0x10, 0x00, 0x00, 0x00, 0x0A}));
  r.master.process(1000);
  EXPECT_EQ(r.master.fresh(s), 0x3u);
  d.request(Cia402State::OperationEnabled);
  d.update();
  EXPECT_EQ(d.state(), Cia402State::OperationEnabled);
  EXPECT_EQ(d.torqueActual(), 100);
  EXPECT_EQ(d.positionActual(), 0x200);
  EXPECT_EQ(d.velocityActual(), 16);
  EXPECT_EQ(d.modeDisplay(), 10);
  EXPECT_TRUE(d.fresh());
  r.master.sync(1000);
  out = r.sent();
  ASSERT_EQ(out.size(), 2u);
  // RPDO1 0x20A: controlword 0x000F, target torque -100 = 0xFF9C, target position.
  EXPECT_EQ(out[0], frame(0x20A, {0x0F, 0x00, 0x9C, 0xFF, 0x78, 0x56, 0x34, 0x12}));
  EXPECT_EQ(out[1], frame(0x080, {}));
  EXPECT_EQ(r.master.fresh(s), 0u) << "a SYNC makes the old samples stale";
  // A TPDO of the wrong length is counted and not used.
  r.reply(frame(0x18A, {0x08, 0x02}));
  r.master.process(1500);
  EXPECT_EQ(r.master.pdoLengthErrors(s), 1);
  EXPECT_EQ(r.master.fresh(s), 0u);
  // An overrun skips SYNCs rather than bursting them.
  r.master.sync(5200);
  EXPECT_EQ(r.sent().size(), 2u);
  r.master.sync(5300);
  EXPECT_TRUE(r.sent().empty());
}

TEST(CanopenMaster, EmergenciesAreQueuedWithTheirCodeAndRegister) {
  Rig r;
  r.master.addNode(plainNode(10));
  r.reply(frame(0x08A, {0x10, 0x23, 0x01, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE}));
  r.reply(frame(0x08A, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
  r.reply(frame(0x08B, {0x10, 0x23, 0x01, 0, 0, 0, 0, 0}));  // node 11 is not managed
  r.master.process(7000);
  EmcyMessage m;
  ASSERT_TRUE(r.master.popEmergency(m));
  EXPECT_EQ(m.node, 10);
  EXPECT_EQ(m.code, 0x2310);
  EXPECT_EQ(m.error_register, 0x01);
  EXPECT_EQ(m.data[0], 0xAA);
  EXPECT_EQ(m.data[4], 0xEE);
  EXPECT_EQ(m.time, 7000);
  ASSERT_TRUE(r.master.popEmergency(m));
  EXPECT_EQ(m.code, 0x0000);  // error reset
  EXPECT_FALSE(r.master.popEmergency(m));
}

TEST(CanopenMaster, Cia402StatuswordDecodesByTheStandardsMasks) {
  // CiA 402: state = (statusword & mask) == value.
  struct Row {
    std::uint16_t mask, value;
    Cia402State state;
  };
  const Row rows[] = {
      {0x004F, 0x0000, Cia402State::NotReadyToSwitchOn},
      {0x004F, 0x0040, Cia402State::SwitchOnDisabled},
      {0x006F, 0x0021, Cia402State::ReadyToSwitchOn},
      {0x006F, 0x0023, Cia402State::SwitchedOn},
      {0x006F, 0x0027, Cia402State::OperationEnabled},
      {0x006F, 0x0007, Cia402State::QuickStopActive},
      {0x004F, 0x000F, Cia402State::FaultReactionActive},
      {0x004F, 0x0008, Cia402State::Fault},
  };
  for (std::uint32_t sw = 0; sw <= 0xFFFF; ++sw) {
    Cia402State expected = Cia402State::Unknown;
    for (const Row& r : rows) {
      if ((sw & r.mask) == r.value) expected = r.state;
    }
    ASSERT_EQ(cia402State(static_cast<std::uint16_t>(sw)), expected) << std::hex << sw;
  }
  EXPECT_EQ(cia402State(0x0237), Cia402State::OperationEnabled);  // remote, voltage enabled
  EXPECT_STREQ(toString(Cia402State::QuickStopActive), "quick_stop_active");
}

TEST(CanopenMaster, Cia402ControlwordTakesOneTransitionTowardTheTarget) {
  using S = Cia402State;
  struct Row {
    S from, to;
    std::uint16_t previous, cw;
  };
  // CiA 402 device control commands: shutdown 0x06, switch on 0x07, enable operation 0x0F,
  // disable voltage 0x00, quick stop 0x02, fault reset 0x80 (its rising edge).
  const Row rows[] = {
      {S::SwitchOnDisabled, S::OperationEnabled, 0, 0x0006},
      {S::ReadyToSwitchOn, S::OperationEnabled, 0, 0x0007},
      {S::SwitchedOn, S::OperationEnabled, 0, 0x000F},
      {S::OperationEnabled, S::OperationEnabled, 0, 0x000F},
      {S::OperationEnabled, S::SwitchedOn, 0, 0x0007},
      {S::OperationEnabled, S::ReadyToSwitchOn, 0, 0x0006},
      {S::OperationEnabled, S::SwitchOnDisabled, 0, 0x0000},
      {S::OperationEnabled, S::QuickStopActive, 0, 0x0002},
      {S::SwitchedOn, S::QuickStopActive, 0, 0x0000},
      {S::QuickStopActive, S::OperationEnabled, 0, 0x0000},
      {S::QuickStopActive, S::QuickStopActive, 0, 0x0002},
      {S::Fault, S::OperationEnabled, 0x0000, 0x0080},
      {S::Fault, S::OperationEnabled, 0x0080, 0x0000},
      {S::FaultReactionActive, S::OperationEnabled, 0, 0x0000},
      {S::NotReadyToSwitchOn, S::OperationEnabled, 0, 0x0000},
      {S::Unknown, S::OperationEnabled, 0, 0x0000},
  };
  for (const Row& r : rows) {
    EXPECT_EQ(cia402Controlword(r.from, r.to, r.previous), r.cw)
        << toString(r.from) << " -> " << toString(r.to);
  }
}
