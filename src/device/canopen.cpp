// The CiA 301 master: frame encoding, the SDO client's queue, heartbeat consumer, SYNC producer,
// PDO exchange and EMCY consumer.
#include "cablekit/device/canopen.hpp"

#include <cstdio>

#include "cablekit/error.hpp"

namespace cablekit {
namespace {

void putLe(CanFrame& f, int at, std::uint32_t v, int bytes) noexcept {
  for (int i = 0; i < bytes; ++i) {
    f.data[static_cast<size_t>(at + i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

std::uint32_t getLe(const CanFrame& f, int at, int bytes) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    v |= static_cast<std::uint32_t>(f.data[static_cast<size_t>(at + i)]) << (8 * i);
  }
  return v;
}

std::string hex(unsigned v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

// SDO command bytes (CiA 301 7.2.4.3): client command specifier in bits 7..5.
constexpr std::uint8_t kCcsDownload = 0x20, kCcsUpload = 0x40, kAbort = 0x80;
constexpr std::uint8_t kScsDownloadResponse = 0x60, kScsUploadResponse = 0x40;
constexpr std::uint8_t kExpedited = 0x02, kSizeIndicated = 0x01;

}  // namespace

const char* toString(NmtState s) noexcept {
  switch (s) {
    case NmtState::BootUp:
      return "boot_up";
    case NmtState::Stopped:
      return "stopped";
    case NmtState::Operational:
      return "operational";
    case NmtState::PreOperational:
      return "pre_operational";
    case NmtState::Unknown:
      return "unknown";
  }
  return "unknown";
}

const char* toString(SdoAbort a) noexcept {
  switch (a) {
    case SdoAbort::None:
      return "no abort";
    case SdoAbort::ToggleBitNotAlternated:
      return "toggle bit not alternated";
    case SdoAbort::ProtocolTimedOut:
      return "SDO protocol timed out";
    case SdoAbort::CommandSpecifierInvalid:
      return "client/server command specifier not valid or unknown";
    case SdoAbort::OutOfMemory:
      return "out of memory";
    case SdoAbort::UnsupportedAccess:
      return "unsupported access to an object";
    case SdoAbort::WriteOnly:
      return "attempt to read a write only object";
    case SdoAbort::ReadOnly:
      return "attempt to write a read only object";
    case SdoAbort::ObjectDoesNotExist:
      return "object does not exist in the object dictionary";
    case SdoAbort::ObjectNotMappable:
      return "object cannot be mapped to the PDO";
    case SdoAbort::PdoLengthExceeded:
      return "the number and length of the objects to be mapped would exceed PDO length";
    case SdoAbort::ParameterIncompatible:
      return "general parameter incompatibility";
    case SdoAbort::DeviceIncompatible:
      return "general internal incompatibility in the device";
    case SdoAbort::HardwareError:
      return "access failed due to a hardware error";
    case SdoAbort::LengthMismatch:
      return "data type does not match, length of service parameter does not match";
    case SdoAbort::LengthTooHigh:
      return "data type does not match, length of service parameter too high";
    case SdoAbort::LengthTooLow:
      return "data type does not match, length of service parameter too low";
    case SdoAbort::SubindexDoesNotExist:
      return "sub-index does not exist";
    case SdoAbort::InvalidValue:
      return "invalid value for parameter";
    case SdoAbort::ValueTooHigh:
      return "value of parameter written too high";
    case SdoAbort::ValueTooLow:
      return "value of parameter written too low";
    case SdoAbort::GeneralError:
      return "general error";
    case SdoAbort::CannotTransfer:
      return "data cannot be transferred or stored to the application";
    case SdoAbort::CannotTransferLocalControl:
      return "data cannot be transferred or stored to the application because of local control";
    case SdoAbort::CannotTransferDeviceState:
      return "data cannot be transferred or stored to the application because of the present "
             "device state";
  }
  return "unknown abort code";
}

CanFrame nmtFrame(NmtCommand c, int node) noexcept {
  CanFrame f;
  f.id = cob::kNmt;
  f.dlc = 2;
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = static_cast<std::uint8_t>(node);
  return f;
}

CanFrame syncFrame() noexcept {
  CanFrame f;
  f.id = cob::kSync;
  return f;
}

CanFrame sdoDownloadFrame(int node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                          int size) noexcept {
  CanFrame f;
  f.id = cob::sdoRequest(node);
  f.dlc = 8;
  const int n = 4 - size;  // bytes of the 4 that hold no data
  f.data[0] = static_cast<std::uint8_t>(kCcsDownload | n << 2 | kExpedited | kSizeIndicated);
  putLe(f, 1, index, 2);
  f.data[3] = sub;
  putLe(f, 4, value, size);
  return f;
}

CanFrame sdoUploadFrame(int node, std::uint16_t index, std::uint8_t sub) noexcept {
  CanFrame f;
  f.id = cob::sdoRequest(node);
  f.dlc = 8;
  f.data[0] = kCcsUpload;
  putLe(f, 1, index, 2);
  f.data[3] = sub;
  return f;
}

CanFrame sdoAbortFrame(int node, std::uint16_t index, std::uint8_t sub, SdoAbort code) noexcept {
  CanFrame f;
  f.id = cob::sdoRequest(node);
  f.dlc = 8;
  f.data[0] = kAbort;
  putLe(f, 1, index, 2);
  f.data[3] = sub;
  putLe(f, 4, static_cast<std::uint32_t>(code), 4);
  return f;
}

int PdoMap::bytes() const noexcept {
  int bits = 0;
  for (const PdoEntry& e : entries) bits += e.bits;
  return (bits + 7) / 8;
}

std::string CanopenNodeConfig::validate() const {
  if (id < 1 || id > 127) return "node id " + std::to_string(id) + " is not in 1..127";
  const std::string who = "node " + std::to_string(id) + ": ";
  for (int dir = 0; dir < 2; ++dir) {
    const auto& maps = dir == 0 ? rpdos : tpdos;
    const char* kind = dir == 0 ? "RPDO" : "TPDO";
    std::array<bool, 5> seen{};
    for (const PdoMap& m : maps) {
      const std::string pdo = who + kind + std::to_string(m.number);
      if (m.number < 1 || m.number > 4) return pdo + ": the PDO number must be 1..4";
      if (seen[static_cast<size_t>(m.number)]) return pdo + " is configured twice";
      seen[static_cast<size_t>(m.number)] = true;
      if (m.entries.size() > 8) return pdo + ": more than 8 mapped objects";
      int bits = 0;
      for (const PdoEntry& e : m.entries) {
        if (e.bits != 8 && e.bits != 16 && e.bits != 32) {
          return pdo + ": object " + hex(e.index, 4) + ":" + hex(e.sub, 2) + " has " +
                 std::to_string(e.bits) + " bits (8, 16 or 32 expected)";
        }
        bits += e.bits;
      }
      if (bits > 64) return pdo + ": " + std::to_string(bits) + " bits mapped (at most 64)";
      if (m.transmission < 0x01 || m.transmission > 0xF0) {
        return pdo + ": transmission type " + hex(m.transmission, 2) +
               " is not synchronous cyclic (0x01..0xF0)";
      }
    }
  }
  return {};
}

std::string toString(const SdoFailure& f) {
  return "node " + std::to_string(f.node) + ": SDO " + (f.upload ? "upload " : "download ") +
         hex(f.index, 4) + ":" + hex(f.sub, 2).substr(2) + " aborted by the " +
         (f.by_server ? "server: " : "client: ") + toString(f.code) + " (" +
         hex(static_cast<unsigned>(f.code), 8) + ")";
}

CanopenMaster::CanopenMaster(CanTransport& bus, const CanopenMasterOptions& options)
    : bus_(bus), opt_(options) {
  if (opt_.sync_period <= 0 || opt_.sdo_timeout <= 0 || opt_.heartbeat_factor < 1.0) {
    throw Error(
        "CanopenMaster: sync_period and sdo_timeout must be positive and "
        "heartbeat_factor at least 1");
  }
  if (opt_.heartbeat_id < 1 || opt_.heartbeat_id > 127) {
    throw Error("CanopenMaster: heartbeat_id " + std::to_string(opt_.heartbeat_id) +
                " is not a node id 1..127");
  }
}

int CanopenMaster::addNode(const CanopenNodeConfig& config) {
  const std::string why = config.validate();
  if (!why.empty()) throw Error("CanopenMaster::addNode: " + why);
  if (n_nodes_ == kMaxNodes) {
    throw Error("CanopenMaster::addNode: node " + std::to_string(config.id) + ": at most " +
                std::to_string(kMaxNodes) + " nodes");
  }
  for (int s = 0; s < n_nodes_; ++s) {
    if (node_[static_cast<size_t>(s)].id == config.id) {
      throw Error("CanopenMaster::addNode: node id " + std::to_string(config.id) +
                  " is already on the bus");
    }
  }
  const int slot = n_nodes_++;
  cfg_[static_cast<size_t>(slot)] = config;
  Node& n = node_[static_cast<size_t>(slot)];
  n = Node{};
  n.id = config.id;
  n.consumer_time = static_cast<Micros>(config.heartbeat_ms * 1000.0 * opt_.heartbeat_factor);
  n.failure.node = config.id;
  return slot;
}

CanStatus CanopenMaster::nmt(NmtCommand c, int node) noexcept {
  return bus_.send(nmtFrame(c, node));
}

bool CanopenMaster::push(int slot, const Request& r) noexcept {
  if (slot < 0 || slot >= n_nodes_) return false;
  Node& n = node_[static_cast<size_t>(slot)];
  if (n.sdo == SdoQueueState::Failed || n.q_count == kQueue) return false;
  n.queue[static_cast<size_t>((n.q_head + n.q_count) % kQueue)] = r;
  ++n.q_count;
  n.sdo = SdoQueueState::Busy;
  return true;
}

bool CanopenMaster::sdoWrite(int slot, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                             int size) noexcept {
  if (size != 1 && size != 2 && size != 4) return false;
  return push(slot, Request{false, index, sub, value, size});
}

bool CanopenMaster::sdoRead(int slot, std::uint16_t index, std::uint8_t sub) noexcept {
  return push(slot, Request{true, index, sub, 0, 0});
}

bool CanopenMaster::queuePdoConfiguration(int slot) noexcept {
  if (slot < 0 || slot >= n_nodes_) return false;
  const CanopenNodeConfig& c = cfg_[static_cast<size_t>(slot)];
  constexpr std::uint32_t kInvalid = 0x80000000u;  // COB-ID bit 31: PDO does not exist
  bool ok = sdoWrite(slot, 0x1017, 0, c.heartbeat_ms, 2);
  if (c.master_consumer_ms > 0) {
    const auto master = static_cast<std::uint32_t>(opt_.heartbeat_id & 0x7F);
    ok = ok && sdoWrite(slot, 0x1016, 1, master << 16 | c.master_consumer_ms, 4);
  }
  for (int dir = 0; dir < 2; ++dir) {
    const auto& maps = dir == 0 ? c.rpdos : c.tpdos;
    const std::uint16_t comm = dir == 0 ? 0x1400 : 0x1800;
    const std::uint16_t map = dir == 0 ? 0x1600 : 0x1A00;
    for (int number = 1; number <= 4; ++number) {
      const std::uint16_t ci = static_cast<std::uint16_t>(comm + number - 1);
      const std::uint16_t mi = static_cast<std::uint16_t>(map + number - 1);
      const std::uint32_t id = dir == 0 ? cob::rpdo(number, c.id) : cob::tpdo(number, c.id);
      const PdoMap* m = nullptr;
      for (const PdoMap& x : maps) {
        if (x.number == number) m = &x;
      }
      ok = ok && sdoWrite(slot, ci, 1, kInvalid | id, 4);
      if (m == nullptr) continue;
      ok = ok && sdoWrite(slot, ci, 2, m->transmission, 1);
      ok = ok && sdoWrite(slot, mi, 0, 0, 1);
      for (size_t e = 0; e < m->entries.size(); ++e) {
        ok = ok &&
             sdoWrite(slot, mi, static_cast<std::uint8_t>(e + 1), m->entries[e].mappingValue(), 4);
      }
      ok = ok && sdoWrite(slot, mi, 0, static_cast<std::uint32_t>(m->entries.size()), 1);
      ok = ok && sdoWrite(slot, ci, 1, id, 4);
    }
  }
  return ok;
}

SdoQueueState CanopenMaster::sdoState(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].sdo;
}

const SdoFailure& CanopenMaster::sdoFailure(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].failure;
}

void CanopenMaster::clearSdo(int slot) noexcept {
  Node& n = node_[static_cast<size_t>(slot)];
  n.q_count = 0;
  n.in_flight = false;
  n.sdo = SdoQueueState::Idle;
  n.failure = SdoFailure{};
  n.failure.node = n.id;
}

std::uint32_t CanopenMaster::sdoValue(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].value;
}

int CanopenMaster::sdoSize(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].size;
}

void CanopenMaster::sendNext(Node& n, Micros now) noexcept {
  if (n.in_flight || n.q_count == 0 || n.sdo == SdoQueueState::Failed) return;
  const Request& r = n.queue[static_cast<size_t>(n.q_head)];
  const CanFrame f = r.upload ? sdoUploadFrame(n.id, r.index, r.sub)
                              : sdoDownloadFrame(n.id, r.index, r.sub, r.value, r.size);
  if (bus_.send(f) != CanStatus::Ok) return;  // tried again next process()
  n.in_flight = true;
  n.sent_at = now;
}

void CanopenMaster::fail(Node& n, SdoAbort code, bool by_server, Micros /*now*/) noexcept {
  const Request& r = n.queue[static_cast<size_t>(n.q_head)];
  n.failure = SdoFailure{n.id, r.upload, r.index, r.sub, code, by_server};
  if (!by_server) bus_.send(sdoAbortFrame(n.id, r.index, r.sub, code));
  n.in_flight = false;
  n.q_count = 0;
  n.sdo = SdoQueueState::Failed;
}

void CanopenMaster::onSdo(Node& n, const CanFrame& f, Micros now) noexcept {
  if (!n.in_flight) return;  // a late or unsolicited reply
  const Request& r = n.queue[static_cast<size_t>(n.q_head)];
  if (f.dlc != 8) {
    fail(n, SdoAbort::CommandSpecifierInvalid, false, now);
    return;
  }
  const std::uint8_t cmd = f.data[0];
  const auto index = static_cast<std::uint16_t>(getLe(f, 1, 2));
  const std::uint8_t sub = f.data[3];
  if (cmd == kAbort) {
    if (index != r.index || sub != r.sub) return;  // not about this transfer
    n.failure =
        SdoFailure{n.id, r.upload, r.index, r.sub, static_cast<SdoAbort>(getLe(f, 4, 4)), true};
    n.in_flight = false;
    n.q_count = 0;
    n.sdo = SdoQueueState::Failed;
    return;
  }
  if (index != r.index || sub != r.sub) {
    fail(n, SdoAbort::GeneralError, false, now);
    return;
  }
  if (!r.upload) {
    if (cmd != kScsDownloadResponse) {
      fail(n, SdoAbort::CommandSpecifierInvalid, false, now);
      return;
    }
  } else {
    if ((cmd & 0xE0) != kScsUploadResponse || (cmd & kExpedited) == 0) {
      // Segmented uploads are not supported by this client.
      fail(n, SdoAbort::CommandSpecifierInvalid, false, now);
      return;
    }
    const int size = (cmd & kSizeIndicated) != 0 ? 4 - ((cmd >> 2) & 0x3) : 4;
    n.value = getLe(f, 4, size);
    n.size = size;
  }
  n.in_flight = false;
  n.q_head = (n.q_head + 1) % kQueue;
  --n.q_count;
  if (n.q_count == 0) n.sdo = SdoQueueState::Idle;
}

void CanopenMaster::onTpdo(int slot, int m, const CanFrame& f) noexcept {
  Node& n = node_[static_cast<size_t>(slot)];
  const PdoMap& map = cfg_[static_cast<size_t>(slot)].tpdos[static_cast<size_t>(m)];
  if (f.dlc != map.bytes()) {
    ++n.pdo_errors;
    return;
  }
  int at = 0;
  for (size_t e = 0; e < map.entries.size(); ++e) {
    const int bytes = map.entries[e].bits / 8;
    n.tx[static_cast<size_t>(m)][e] = getLe(f, at, bytes);
    at += bytes;
  }
  n.fresh |= 1u << m;
}

void CanopenMaster::process(Micros now) noexcept {
  if (!started_) {
    started_ = true;
    next_sync_ = next_hb_ = now;
    for (int s = 0; s < n_nodes_; ++s) node_[static_cast<size_t>(s)].last_heartbeat = now;
  }
  if (opt_.heartbeat_ms > 0 && now >= next_hb_) {  // the master's own heartbeat: operational
    CanFrame h;
    h.id = cob::heartbeat(opt_.heartbeat_id);
    h.dlc = 1;
    h.data[0] = static_cast<std::uint8_t>(NmtState::Operational);
    if (bus_.send(h) == CanStatus::Ok) ++hb_sent_;
    next_hb_ += static_cast<Micros>(opt_.heartbeat_ms) * 1000;
    if (next_hb_ <= now) next_hb_ = now + static_cast<Micros>(opt_.heartbeat_ms) * 1000;
  }
  CanFrame f;
  CanStatus st;
  while ((st = bus_.receive(f)) == CanStatus::Ok) {
    const int fn = f.id & 0x780;  // function code
    const int id = f.id & 0x07F;
    int slot = -1;
    for (int s = 0; s < n_nodes_; ++s) {
      if (node_[static_cast<size_t>(s)].id == id) slot = s;
    }
    if (slot < 0) continue;
    Node& n = node_[static_cast<size_t>(slot)];
    if (fn == 0x700) {
      if (f.dlc < 1) continue;
      n.state = static_cast<NmtState>(f.data[0] & 0x7F);
      n.last_heartbeat = now;
      n.lost = false;
      if (n.state == NmtState::BootUp) ++n.boot_ups;
    } else if (fn == 0x580) {
      onSdo(n, f, now);
    } else if (fn == 0x080) {
      if (e_count_ == kEmcyQueue) {
        ++emcy_overruns_;
        continue;
      }
      EmcyMessage& m = emcy_[static_cast<size_t>((e_head_ + e_count_) % kEmcyQueue)];
      m = EmcyMessage{};
      m.node = id;
      m.code = static_cast<std::uint16_t>(f.dlc >= 2 ? getLe(f, 0, 2) : 0);
      m.error_register = f.dlc >= 3 ? f.data[2] : 0;
      for (int i = 3; i < f.dlc && i < 8; ++i)
        m.data[static_cast<size_t>(i - 3)] = f.data[static_cast<size_t>(i)];
      m.time = now;
      ++e_count_;
    } else {
      const auto& tp = cfg_[static_cast<size_t>(slot)].tpdos;
      for (size_t m = 0; m < tp.size(); ++m) {
        if (f.id == cob::tpdo(tp[m].number, id)) onTpdo(slot, static_cast<int>(m), f);
      }
    }
  }
  rx_status_ = st;
  for (int s = 0; s < n_nodes_; ++s) {
    Node& n = node_[static_cast<size_t>(s)];
    if (n.in_flight && now - n.sent_at > opt_.sdo_timeout) {
      fail(n, SdoAbort::ProtocolTimedOut, false, now);
    }
    sendNext(n, now);
    if (n.consumer_time > 0 && !n.lost && now - n.last_heartbeat > n.consumer_time) {
      n.lost = true;
      n.lost_at = now;
    }
  }
}

CanStatus CanopenMaster::sync(Micros now) noexcept {
  if (!started_ || now < next_sync_) return CanStatus::Ok;
  next_sync_ += opt_.sync_period;
  if (next_sync_ <= now) next_sync_ = now + opt_.sync_period;  // overrun: skip, do not burst
  CanStatus first = CanStatus::Ok;
  for (int s = 0; s < n_nodes_; ++s) {
    Node& n = node_[static_cast<size_t>(s)];
    n.fresh = 0;
    if (n.state != NmtState::Operational) continue;
    const auto& rp = cfg_[static_cast<size_t>(s)].rpdos;
    for (size_t m = 0; m < rp.size(); ++m) {
      CanFrame f;
      f.id = cob::rpdo(rp[m].number, n.id);
      f.dlc = static_cast<std::uint8_t>(rp[m].bytes());
      int at = 0;
      for (size_t e = 0; e < rp[m].entries.size(); ++e) {
        const int bytes = rp[m].entries[e].bits / 8;
        putLe(f, at, n.rx[m][e], bytes);
        at += bytes;
      }
      const CanStatus st = bus_.send(f);
      if (first == CanStatus::Ok) first = st;
    }
  }
  const CanStatus st = bus_.send(syncFrame());
  return first == CanStatus::Ok ? st : first;
}

NmtState CanopenMaster::nmtState(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].state;
}
bool CanopenMaster::lost(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].lost;
}
Micros CanopenMaster::lostAt(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].lost_at;
}
int CanopenMaster::bootUps(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].boot_ups;
}
void CanopenMaster::setRpdo(int slot, int m, int e, std::uint32_t raw) noexcept {
  node_[static_cast<size_t>(slot)].rx[static_cast<size_t>(m)][static_cast<size_t>(e)] = raw;
}
std::uint32_t CanopenMaster::tpdo(int slot, int m, int e) const noexcept {
  return node_[static_cast<size_t>(slot)].tx[static_cast<size_t>(m)][static_cast<size_t>(e)];
}
std::uint32_t CanopenMaster::fresh(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].fresh;
}
long CanopenMaster::pdoLengthErrors(int slot) const noexcept {
  return node_[static_cast<size_t>(slot)].pdo_errors;
}

bool CanopenMaster::popEmergency(EmcyMessage& m) noexcept {
  if (e_count_ == 0) return false;
  m = emcy_[static_cast<size_t>(e_head_)];
  e_head_ = (e_head_ + 1) % kEmcyQueue;
  --e_count_;
  return true;
}

}  // namespace cablekit
