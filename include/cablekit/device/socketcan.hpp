// SocketCAN (Linux's CAN sockets, PF_CAN / CAN_RAW) behind CanTransport, for a real bus such as
// can0. These machines have no CAN hardware and no kernel CAN: only the frame packing is tested
// here (docs/drives.md "What cannot be tested here").
#pragma once

#include <string>

#include "cablekit/device/can.hpp"

struct can_frame;

namespace cablekit {

/// Packs a frame into Linux's struct can_frame (standard 11-bit id, no RTR/ERR flags).
void toSocketCan(const CanFrame& f, can_frame& out) noexcept;
/// Unpacks a received can_frame; false (out untouched) for extended, remote or error frames and
/// DLCs above 8, which CANopen's 11-bit protocol does not use.
bool fromSocketCan(const can_frame& in, CanFrame& out) noexcept;

/// A raw CAN socket bound to one interface, non-blocking.
class SocketCanTransport final : public CanTransport {
 public:
  /// Opens and binds interface `name` (e.g. "can0"); throws cablekit::Error naming the interface
  /// and the system's reason when it cannot.
  explicit SocketCanTransport(const std::string& name);
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;
  CanStatus send(const CanFrame& f) noexcept override;
  CanStatus receive(CanFrame& f) noexcept override;
  /// Waits up to timeout for a frame (not for a control cycle: it blocks). Empty on time-out.
  CanStatus receive(CanFrame& f, Micros timeout) noexcept;

 private:
  int fd_ = -1;
  std::string name_;
};

}  // namespace cablekit
