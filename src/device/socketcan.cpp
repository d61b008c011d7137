// SocketCAN: a CAN_RAW socket, non-blocking reads and writes of struct can_frame.
#include "cablekit/device/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cablekit/error.hpp"

namespace cablekit {

void toSocketCan(const CanFrame& f, can_frame& out) noexcept {
  std::memset(&out, 0, sizeof out);
  out.can_id = static_cast<canid_t>(f.id & CAN_SFF_MASK);
  out.len = f.dlc <= CAN_MAX_DLEN ? f.dlc : CAN_MAX_DLEN;
  for (int i = 0; i < out.len; ++i) out.data[i] = f.data[static_cast<size_t>(i)];
}

bool fromSocketCan(const can_frame& in, CanFrame& out) noexcept {
  if ((in.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) return false;
  if (in.len > CAN_MAX_DLEN) return false;
  out = CanFrame{};
  out.id = static_cast<std::uint16_t>(in.can_id & CAN_SFF_MASK);
  out.dlc = in.len;
  for (int i = 0; i < in.len; ++i) out.data[static_cast<size_t>(i)] = in.data[i];
  return true;
}

SocketCanTransport::SocketCanTransport(const std::string& name) : name_(name) {
  if (name.empty() || name.size() >= IFNAMSIZ) {
    throw Error("SocketCAN: interface name '" + name + "' must have 1 to " +
                std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    throw Error("SocketCAN: cannot open a CAN_RAW socket for '" + name +
                "': " + std::strerror(errno) + " (is the kernel's can-raw module loaded?)");
  }
  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("SocketCAN: no interface '" + name + "': " + std::strerror(e));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("SocketCAN: cannot bind to '" + name + "': " + std::strerror(e));
  }
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

CanStatus SocketCanTransport::send(const CanFrame& f) noexcept {
  if (!f.valid()) return CanStatus::Invalid;
  can_frame raw;
  toSocketCan(f, raw);
  const ssize_t n = ::write(fd_, &raw, sizeof raw);
  if (n == static_cast<ssize_t>(sizeof raw)) return CanStatus::Ok;
  if (errno == EAGAIN || errno == ENOBUFS) return CanStatus::Full;
  if (errno == ENETDOWN) return CanStatus::BusOff;
  return CanStatus::IoError;
}

CanStatus SocketCanTransport::receive(CanFrame& f) noexcept {
  for (;;) {
    can_frame raw;
    const ssize_t n = ::recv(fd_, &raw, sizeof raw, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return CanStatus::Empty;
      if (errno == ENETDOWN) return CanStatus::BusOff;
      return CanStatus::IoError;
    }
    if (n != static_cast<ssize_t>(sizeof raw)) return CanStatus::IoError;
    if (fromSocketCan(raw, f)) return CanStatus::Ok;  // other frames are skipped
  }
}

CanStatus SocketCanTransport::receive(CanFrame& f, Micros timeout) noexcept {
  const CanStatus s = receive(f);
  if (s != CanStatus::Empty) return s;
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>((timeout + 999) / 1000);
  if (::poll(&p, 1, ms) <= 0) return CanStatus::Empty;
  return receive(f);
}

}  // namespace cablekit
