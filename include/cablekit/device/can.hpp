// CAN frames and the transports that carry them (docs/drives.md): one interface for an
// in-process virtual bus with injectable faults and for SocketCAN (socketcan.hpp). send() and
// receive() are non-blocking and never allocate, so a control cycle may call them.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace cablekit {

/// Time on a CAN network: microseconds (the unit of CiA 301's SYNC period, object 0x1006).
using Micros = std::int64_t;

/// One classical CAN data frame: 11-bit identifier (CANopen's COB-ID), 0 to 8 data bytes.
struct CanFrame {
  std::uint16_t id = 0;  ///< COB-ID, 0..0x7FF.
  std::uint8_t dlc = 0;  ///< Data length code, 0..8.
  std::array<std::uint8_t, 8> data{};
  /// True when id fits 11 bits and dlc is 0..8.
  bool valid() const noexcept { return id <= 0x7FF && dlc <= 8; }
};

/// Frames equal in id, dlc and their first dlc bytes.
bool operator==(const CanFrame& a, const CanFrame& b) noexcept;

/// The frame as "0x60A: 2F 60 60 00 0A 00 00 00" (messages and test output).
std::string toString(const CanFrame& f);

/// Outcome of a transport call.
enum class CanStatus {
  Ok,       ///< Sent, or a frame was received.
  Empty,    ///< Nothing to receive now.
  Full,     ///< The transmit queue is full: the frame was not sent.
  BusOff,   ///< The controller is bus-off (or the interface is down): nothing is sent or read.
  Invalid,  ///< The frame is not a valid classical 11-bit frame.
  IoError,  ///< The operating system refused (SocketCAN).
};

/// The name of a status ("bus_off").
const char* toString(CanStatus s) noexcept;

/// A CAN controller seen by the protocol layer.
class CanTransport {
 public:
  virtual ~CanTransport() = default;
  /// Queues one frame for transmission. Real-time.
  virtual CanStatus send(const CanFrame& f) noexcept = 0;
  /// Takes the next received frame if there is one (Empty otherwise). Real-time.
  virtual CanStatus receive(CanFrame& f) noexcept = 0;
};

/// Faults the virtual bus can inject (all off by default).
struct VirtualBusFaults {
  int drop_next = 0;    ///< Lose the next this many frames put on the bus.
  int drop_id = -1;     ///< Lose every frame of this COB-ID (-1: none).
  int corrupt_id = -1;  ///< Flip corrupt_mask in data[0] of every frame of this COB-ID.
  std::uint8_t corrupt_mask = 0x01;
  int corrupt_dlc = -1;       ///< And/or set that frame's DLC to this (-1: keep it).
  int extra_delay_ticks = 0;  ///< Deliver every frame this many ticks later than normal.
};

class VirtualCanBus;

/// One node's controller on a VirtualCanBus.
class VirtualCanPort final : public CanTransport {
 public:
  CanStatus send(const CanFrame& f) noexcept override;
  CanStatus receive(CanFrame& f) noexcept override;
  /// Bus-off: the controller neither sends nor receives until recovered.
  void setBusOff(bool off) noexcept { bus_off_ = off; }
  bool busOff() const noexcept { return bus_off_; }
  /// Silent node: the controller receives but every frame it sends is lost.
  void setSilent(bool silent) noexcept { silent_ = silent; }
  /// Frames dropped because the receive queue was full.
  long overruns() const noexcept { return overruns_; }
  /// Frames waiting to be received.
  int pending() const noexcept { return count_; }

 private:
  friend class VirtualCanBus;
  static constexpr int kQueue = 256;
  void deliver(const CanFrame& f) noexcept;
  VirtualCanBus* bus_ = nullptr;
  int index_ = 0;
  std::array<CanFrame, kQueue> rx_{};
  int head_ = 0, count_ = 0;
  long overruns_ = 0;
  bool bus_off_ = false, silent_ = false;
};

/// An in-process CAN bus in discrete ticks: a frame sent during tick k reaches every other port
/// at the end of tick k + delay (1 + faults.extra_delay_ticks). No arbitration or bit timing is
/// modelled; the order of frames is the order they were sent.
class VirtualCanBus {
 public:
  static constexpr int kMaxPorts = 16;
  VirtualCanBus() = default;
  VirtualCanBus(const VirtualCanBus&) = delete;
  VirtualCanBus& operator=(const VirtualCanBus&) = delete;
  /// A new port (offline); throws cablekit::Error beyond kMaxPorts.
  VirtualCanPort& attach();
  /// Ends the current tick: delivers the frames that are due. Real-time.
  void tick() noexcept;
  /// Ticks elapsed.
  long ticks() const noexcept { return ticks_; }
  /// The faults in effect (change them at any time).
  VirtualBusFaults& faults() noexcept { return faults_; }
  /// Frames put on the bus, and those of them lost (faults, a silent sender).
  long sent() const noexcept { return sent_; }
  long lost() const noexcept { return lost_; }

 private:
  friend class VirtualCanPort;
  static constexpr int kInFlight = 1024;
  struct InFlight {
    CanFrame frame;
    long due = 0;
    int from = 0;
  };
  CanStatus put(const VirtualCanPort& from, const CanFrame& f) noexcept;
  std::array<VirtualCanPort, kMaxPorts> ports_{};
  int n_ports_ = 0;
  std::array<InFlight, kInFlight> flight_{};
  int head_ = 0, count_ = 0;
  long ticks_ = 0, sent_ = 0, lost_ = 0;
  VirtualBusFaults faults_;
};

}  // namespace cablekit
