// The virtual CAN bus: fixed-size queues, no allocation after attach().
#include "cablekit/device/can.hpp"

#include <cstdio>

#include "cablekit/error.hpp"

namespace cablekit {

bool operator==(const CanFrame& a, const CanFrame& b) noexcept {
  if (a.id != b.id || a.dlc != b.dlc) return false;
  for (int i = 0; i < a.dlc && i < 8; ++i) {
    if (a.data[static_cast<size_t>(i)] != b.data[static_cast<size_t>(i)]) return false;
  }
  return true;
}

std::string toString(const CanFrame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "0x%03X:", static_cast<unsigned>(f.id));
  for (int i = 0; i < f.dlc && i < 8; ++i) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n), " %02X",
                       static_cast<unsigned>(f.data[static_cast<size_t>(i)]));
  }
  if (f.dlc == 0) std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n), " (no data)");
  return buf;
}

const char* toString(CanStatus s) noexcept {
  switch (s) {
    case CanStatus::Ok:
      return "ok";
    case CanStatus::Empty:
      return "empty";
    case CanStatus::Full:
      return "full";
    case CanStatus::BusOff:
      return "bus_off";
    case CanStatus::Invalid:
      return "invalid";
    case CanStatus::IoError:
      return "io_error";
  }
  return "unknown";
}

CanStatus VirtualCanPort::send(const CanFrame& f) noexcept {
  if (!f.valid()) return CanStatus::Invalid;
  if (bus_off_) return CanStatus::BusOff;
  return bus_->put(*this, f);
}

CanStatus VirtualCanPort::receive(CanFrame& f) noexcept {
  if (bus_off_) return CanStatus::BusOff;
  if (count_ == 0) return CanStatus::Empty;
  f = rx_[static_cast<size_t>(head_)];
  head_ = (head_ + 1) % kQueue;
  --count_;
  return CanStatus::Ok;
}

void VirtualCanPort::deliver(const CanFrame& f) noexcept {
  if (bus_off_) return;
  if (count_ == kQueue) {
    ++overruns_;
    return;
  }
  rx_[static_cast<size_t>((head_ + count_) % kQueue)] = f;
  ++count_;
}

VirtualCanPort& VirtualCanBus::attach() {
  if (n_ports_ == kMaxPorts) {
    throw Error("VirtualCanBus::attach: the bus already has its " + std::to_string(kMaxPorts) +
                " ports");
  }
  VirtualCanPort& p = ports_[static_cast<size_t>(n_ports_)];
  p.bus_ = this;
  p.index_ = n_ports_++;
  return p;
}

CanStatus VirtualCanBus::put(const VirtualCanPort& from, const CanFrame& f) noexcept {
  if (count_ == kInFlight) return CanStatus::Full;
  ++sent_;
  bool drop = from.silent_ || faults_.drop_id == f.id;
  if (!drop && faults_.drop_next > 0) {
    --faults_.drop_next;
    drop = true;
  }
  if (drop) {
    ++lost_;
    return CanStatus::Ok;  // the sender cannot tell: CAN has no end-to-end acknowledgement
  }
  InFlight& slot = flight_[static_cast<size_t>((head_ + count_) % kInFlight)];
  slot.frame = f;
  if (faults_.corrupt_id == f.id) {
    slot.frame.data[0] ^= faults_.corrupt_mask;
    if (faults_.corrupt_dlc >= 0 && faults_.corrupt_dlc <= 8) {
      slot.frame.dlc = static_cast<std::uint8_t>(faults_.corrupt_dlc);
    }
  }
  slot.due = ticks_ + 1 + faults_.extra_delay_ticks;
  slot.from = from.index_;
  ++count_;
  return CanStatus::Ok;
}

void VirtualCanBus::tick() noexcept {
  ++ticks_;
  // In order: a frame delayed holds back the ones sent after it, as on a real bus.
  while (count_ > 0 && flight_[static_cast<size_t>(head_)].due <= ticks_) {
    const InFlight& m = flight_[static_cast<size_t>(head_)];
    for (int p = 0; p < n_ports_; ++p) {
      if (p != m.from) ports_[static_cast<size_t>(p)].deliver(m.frame);
    }
    head_ = (head_ + 1) % kInFlight;
    --count_;
  }
}

}  // namespace cablekit
