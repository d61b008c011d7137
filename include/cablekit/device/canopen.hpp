// CANopen master, CiA 301 (docs/drives.md): NMT, heartbeat consumer, SYNC producer, expedited
// SDO client with abort codes and time-outs, PDO mapping over SDO at start-up, EMCY consumer.
// Nothing blocks: the caller passes the time (bus time, Micros) to process() and sync(), which
// are real-time (no allocation, no exceptions) once the nodes are added.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "cablekit/device/can.hpp"

namespace cablekit {

/// COB-IDs of CiA 301's predefined connection set (node ids 1..127).
namespace cob {
constexpr std::uint16_t kNmt = 0x000;   ///< NMT node control.
constexpr std::uint16_t kSync = 0x080;  ///< SYNC.
constexpr std::uint16_t emcy(int node) {
  return static_cast<std::uint16_t>(0x080 + node);
}
/// TPDO n (1..4) of a node: what the node transmits.
constexpr std::uint16_t tpdo(int n, int node) {
  return static_cast<std::uint16_t>(0x180 + 0x100 * (n - 1) + node);
}
/// RPDO n (1..4) of a node: what the node receives.
constexpr std::uint16_t rpdo(int n, int node) {
  return static_cast<std::uint16_t>(0x200 + 0x100 * (n - 1) + node);
}
constexpr std::uint16_t sdoResponse(int node) {
  return static_cast<std::uint16_t>(0x580 + node);
}
constexpr std::uint16_t sdoRequest(int node) {
  return static_cast<std::uint16_t>(0x600 + node);
}
constexpr std::uint16_t heartbeat(int node) {
  return static_cast<std::uint16_t>(0x700 + node);
}
}  // namespace cob

/// NMT node control commands (CiA 301 7.2.8.3.1), the first byte of COB-ID 0x000.
enum class NmtCommand : std::uint8_t {
  Start = 0x01,
  Stop = 0x02,
  EnterPreOperational = 0x80,
  ResetNode = 0x81,
  ResetCommunication = 0x82,
};

/// NMT states as a heartbeat reports them (CiA 301 7.2.8.3.2.1).
enum class NmtState : std::uint8_t {
  BootUp = 0x00,
  Stopped = 0x04,
  Operational = 0x05,
  PreOperational = 0x7F,
  Unknown = 0xFF,  ///< Not heard from (not a CiA 301 value).
};

/// "operational", "pre_operational", ...
const char* toString(NmtState s) noexcept;

/// SDO abort codes (CiA 301 7.2.4.3.17).
enum class SdoAbort : std::uint32_t {
  None = 0,
  ToggleBitNotAlternated = 0x05030000,
  ProtocolTimedOut = 0x05040000,
  CommandSpecifierInvalid = 0x05040001,
  OutOfMemory = 0x05040005,
  UnsupportedAccess = 0x06010000,
  WriteOnly = 0x06010001,  ///< Attempt to read a write-only object.
  ReadOnly = 0x06010002,   ///< Attempt to write a read-only object.
  ObjectDoesNotExist = 0x06020000,
  ObjectNotMappable = 0x06040041,
  PdoLengthExceeded = 0x06040042,
  ParameterIncompatible = 0x06040043,
  DeviceIncompatible = 0x06040047,
  HardwareError = 0x06060000,
  LengthMismatch = 0x06070010,
  LengthTooHigh = 0x06070012,
  LengthTooLow = 0x06070013,
  SubindexDoesNotExist = 0x06090011,
  InvalidValue = 0x06090030,
  ValueTooHigh = 0x06090031,
  ValueTooLow = 0x06090032,
  GeneralError = 0x08000000,
  CannotTransfer = 0x08000020,
  CannotTransferLocalControl = 0x08000021,
  CannotTransferDeviceState = 0x08000022,
};

/// The abort code's name in CiA 301's words ("object does not exist in the object dictionary").
const char* toString(SdoAbort a) noexcept;

/// The NMT frame: 0x000, [command, node] (node 0: all nodes).
CanFrame nmtFrame(NmtCommand c, int node) noexcept;
/// The SYNC frame: 0x080 with no data.
CanFrame syncFrame() noexcept;
/// Expedited SDO download request (CiA 301 7.2.4.3.3): 0x600+node, command 0x23/0x27/0x2B/0x2F
/// for 4/3/2/1 bytes, index (little-endian), subindex, value (little-endian).
CanFrame sdoDownloadFrame(int node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                          int size) noexcept;
/// SDO upload request: 0x600+node, 0x40, index, subindex.
CanFrame sdoUploadFrame(int node, std::uint16_t index, std::uint8_t sub) noexcept;
/// SDO abort transfer (CiA 301 7.2.4.3.17): 0x600+node, 0x80, index, subindex, code.
CanFrame sdoAbortFrame(int node, std::uint16_t index, std::uint8_t sub, SdoAbort code) noexcept;

/// One object mapped into a PDO (mapping parameter 0x1600/0x1A00 entry: index, sub, bits).
struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t bits = 0;  ///< 8, 16 or 32.
  /// The mapping parameter's 32-bit value: index << 16 | sub << 8 | bits.
  std::uint32_t mappingValue() const noexcept {
    return static_cast<std::uint32_t>(index) << 16 | static_cast<std::uint32_t>(sub) << 8 | bits;
  }
};

/// One PDO of a node: which of the four, its transmission type and its mapped objects.
struct PdoMap {
  int number = 1;                    ///< 1..4.
  std::uint8_t transmission = 0x01;  ///< 0x01..0xF0: every n-th SYNC (CiA 301 7.2.2.2).
  std::vector<PdoEntry> entries;     ///< At most 8, at most 64 bits in all.
  /// Payload bytes.
  int bytes() const noexcept;
};

/// A node the master manages.
struct CanopenNodeConfig {
  int id = 1;                      ///< 1..127.
  std::uint16_t heartbeat_ms = 0;  ///< The node's producer time (0x1017) set at start-up; 0: off.
  /// The node's consumer time (ms) of the master's heartbeat (0x1016:01 = master id << 16 | ms)
  /// set at start-up, so that a silent master stops the node (CiA 402 0x6007); 0: not set.
  std::uint16_t master_consumer_ms = 0;
  std::vector<PdoMap> rpdos;  ///< Master to node (0x1400/0x1600); the others are disabled.
  std::vector<PdoMap> tpdos;  ///< Node to master (0x1800/0x1A00); the others are disabled.
  /// Empty when valid, otherwise what is wrong (ids, numbers, lengths).
  std::string validate() const;
};

/// Settings of the master.
struct CanopenMasterOptions {
  Micros sync_period = 1000;   ///< SYNC producer period (us): the control period.
  Micros sdo_timeout = 20000;  ///< A server that does not answer in this time is aborted (us).
  /// Consumer heartbeat time as a multiple of the producer time: a node silent this long is lost;
  /// with a check every cycle, detection comes within 3 producer periods of its last heartbeat
  /// as long as this is at most 3 - (cycle / producer period).
  double heartbeat_factor = 2.0;
  int heartbeat_id = 1;            ///< The master's own node id for its heartbeat (0x700 + id).
  std::uint16_t heartbeat_ms = 0;  ///< The master's producer heartbeat time (ms); 0: none.
};

/// Why an SDO transfer failed.
struct SdoFailure {
  int node = 0;
  bool upload = false;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  SdoAbort code = SdoAbort::None;
  bool by_server = false;  ///< The server aborted (otherwise the client: time-out, bad reply).
};

/// "node 10: SDO download 0x6060:00 aborted by the server: invalid value for parameter
/// (0x06090030)".
std::string toString(const SdoFailure& f);

/// An emergency message received (CiA 301 7.2.7).
struct EmcyMessage {
  int node = 0;
  std::uint16_t code = 0;           ///< Emergency error code (0x0000: error reset).
  std::uint8_t error_register = 0;  ///< Object 0x1001.
  std::array<std::uint8_t, 5> data{};
  Micros time = 0;
};

/// State of a node's SDO queue.
enum class SdoQueueState { Idle, Busy, Failed };

/// The CiA 301 master of one bus.
class CanopenMaster {
 public:
  static constexpr int kMaxNodes = 8, kQueue = 64, kEmcyQueue = 32;
  CanopenMaster(CanTransport& bus, const CanopenMasterOptions& options);
  /// Adds a node (offline); its slot. Throws cablekit::Error naming what is wrong.
  int addNode(const CanopenNodeConfig& config);
  int nodes() const noexcept { return n_nodes_; }
  const CanopenNodeConfig& config(int slot) const { return cfg_[static_cast<size_t>(slot)]; }

  /// Sends an NMT command to a node id (0: all).
  CanStatus nmt(NmtCommand c, int node) noexcept;

  /// Queues an expedited download (size 1, 2 or 4 bytes); false when the queue is full or failed.
  bool sdoWrite(int slot, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                int size) noexcept;
  /// Queues an expedited upload; its value in sdoValue() once the queue is idle.
  bool sdoRead(int slot, std::uint16_t index, std::uint8_t sub) noexcept;
  /// Queues the start-up configuration: heartbeat time 0x1017, then every RPDO and TPDO
  /// disabled, mapped and enabled in CiA 301's order (COB-ID valid bit set, transmission type,
  /// mapping count 0, entries, count, COB-ID valid bit clear); unused PDOs disabled.
  bool queuePdoConfiguration(int slot) noexcept;
  SdoQueueState sdoState(int slot) const noexcept;
  /// The failure that stopped the queue (SdoQueueState::Failed).
  const SdoFailure& sdoFailure(int slot) const noexcept;
  /// Forgets a failure and the rest of the queue.
  void clearSdo(int slot) noexcept;
  /// Value and size of the last completed upload.
  std::uint32_t sdoValue(int slot) const noexcept;
  int sdoSize(int slot) const noexcept;

  /// Reads every received frame and dispatches it, checks SDO and heartbeat time-outs.
  void process(Micros now) noexcept;
  /// When a SYNC is due: sends the RPDOs of operational nodes, then SYNC. Returns the first
  /// transport error (Ok when nothing was due).
  CanStatus sync(Micros now) noexcept;

  /// NMT state as last heard (heartbeat or boot-up).
  NmtState nmtState(int slot) const noexcept;
  /// The node's heartbeat stopped for longer than its consumer time (latched until a heartbeat).
  bool lost(int slot) const noexcept;
  /// Time the loss was detected.
  Micros lostAt(int slot) const noexcept;
  /// Boot-up messages received (a node that reset lost its configuration).
  int bootUps(int slot) const noexcept;

  /// Raw value of entry e of RPDO map m (index in config().rpdos) to send.
  void setRpdo(int slot, int m, int e, std::uint32_t raw) noexcept;
  /// Raw value of entry e of TPDO map m as last received (zero-extended).
  std::uint32_t tpdo(int slot, int m, int e) const noexcept;
  /// Bit m: TPDO map m received since the last SYNC was sent.
  std::uint32_t fresh(int slot) const noexcept;
  /// TPDOs received with a length that does not match their mapping (not used).
  long pdoLengthErrors(int slot) const noexcept;

  /// The last receive status of process() other than Ok and Empty (BusOff, IoError), or Empty
  /// when the last process() met none.
  CanStatus receiveStatus() const noexcept { return rx_status_; }
  /// Heartbeats the master has produced (CanopenMasterOptions::heartbeat_ms).
  long heartbeatsSent() const noexcept { return hb_sent_; }

  /// Takes the oldest emergency message; false when there is none.
  bool popEmergency(EmcyMessage& m) noexcept;
  /// Emergencies dropped because the queue was full.
  long emergencyOverruns() const noexcept { return emcy_overruns_; }

 private:
  struct Request {
    bool upload = false;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint32_t value = 0;
    int size = 0;
  };
  struct Node {
    int id = 0;
    Micros consumer_time = 0;  // 0: not monitored
    NmtState state = NmtState::Unknown;
    Micros last_heartbeat = 0;
    bool lost = false;
    Micros lost_at = 0;
    int boot_ups = 0;
    std::array<Request, kQueue> queue{};
    int q_head = 0, q_count = 0;
    bool in_flight = false;
    Micros sent_at = 0;
    SdoQueueState sdo = SdoQueueState::Idle;
    SdoFailure failure;
    std::uint32_t value = 0;
    int size = 0;
    std::array<std::array<std::uint32_t, 8>, 4> rx{}, tx{};  // rpdo values, tpdo values
    std::uint32_t fresh = 0;
    long pdo_errors = 0;
  };
  bool push(int slot, const Request& r) noexcept;
  void sendNext(Node& n, Micros now) noexcept;
  void fail(Node& n, SdoAbort code, bool by_server, Micros now) noexcept;
  void onSdo(Node& n, const CanFrame& f, Micros now) noexcept;
  void onTpdo(int slot, int m, const CanFrame& f) noexcept;

  CanTransport& bus_;
  CanopenMasterOptions opt_;
  std::array<CanopenNodeConfig, kMaxNodes> cfg_;
  std::array<Node, kMaxNodes> node_;
  int n_nodes_ = 0;
  Micros next_sync_ = 0, next_hb_ = 0;
  bool started_ = false;
  CanStatus rx_status_ = CanStatus::Empty;
  long hb_sent_ = 0;
  std::array<EmcyMessage, kEmcyQueue> emcy_{};
  int e_head_ = 0, e_count_ = 0;
  long emcy_overruns_ = 0;
};

}  // namespace cablekit
