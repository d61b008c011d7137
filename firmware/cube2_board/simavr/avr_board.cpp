// CUBE^2's board firmware in simavr (avr_board.hpp).
#include "avr_board.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

extern "C" {
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_irq.h>
}

namespace cube2 {

namespace {
// The firmware's PWM outputs in its order (avr/main.cpp): OCR1A, 1B, 1C, 3A, 3B, 3C, 4A, ...
const std::uint16_t kOcrAddr[12] = {0x88, 0x8A, 0x8C, 0x98,  0x9A,  0x9C,
                                    0xA8, 0xAA, 0xAC, 0x128, 0x12A, 0x12C};
const double kCpu = 16e6;
}  // namespace

AvrBoard::AvrBoard(const std::string& elf) : sim_(elf, "atmega2560", kCpu) {
  avr_t* avr = sim_.core();
  // UART0 to our own pty: neither simavr's stdio echo nor its poll-sleep.
  std::uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~(AVR_UART_FLAG_POLL_SLEEP | AVR_UART_FLAG_STDIO);
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          onUartOutput, this);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), onXon,
                          this);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), onXoff,
                          this);
  char name[256] = {};
  if (openpty(&master_, &slave_, name, nullptr, nullptr) != 0)
    throw std::runtime_error(std::string("simavr board: openpty: ") + std::strerror(errno));
  termios t{};
  tcgetattr(slave_, &t);
  cfmakeraw(&t);
  tcsetattr(slave_, TCSANOW, &t);
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  pty_ = name;
  // The outside world on the pins: the e-stop circuit closed (PC0 low), no limit tripped
  // (PC1..PC6 high), the encoders at rest (A and B high, as their pull-ups leave them).
  setPin('C', 0, false);
  for (int b = 0; b < 8; ++b) setPin('K', b, true);
  for (int b = 0; b < 4; ++b) setPin('B', b, true);
  for (int b = 1; b <= 6; ++b) setPin('C', b, true);
}

AvrBoard::~AvrBoard() {
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
}

void AvrBoard::onUartOutput(avr_irq_t*, std::uint32_t value, void* self) {
  auto* b = static_cast<AvrBoard*>(self);
  b->to_host_.push_back(static_cast<std::uint8_t>(value));
  ++b->sent_;
}
void AvrBoard::onXon(avr_irq_t*, std::uint32_t, void* self) {
  static_cast<AvrBoard*>(self)->xon_ = true;
}
void AvrBoard::onXoff(avr_irq_t*, std::uint32_t, void* self) {
  static_cast<AvrBoard*>(self)->xon_ = false;
}

void AvrBoard::pump() {
  // Host -> AVR: what the pty has, into the UART while its FIFO takes it.
  std::uint8_t buf[256];
  for (;;) {
    const ssize_t m = ::read(master_, buf, sizeof buf);
    if (m <= 0) break;
    to_avr_.insert(to_avr_.end(), buf, buf + m);
  }
  avr_irq_t* in = avr_io_getirq(sim_.core(), AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  while (xon_ && !to_avr_.empty()) {
    avr_raise_irq(in, to_avr_.front());
    to_avr_.pop_front();
    ++received_;
  }
  // AVR -> host.
  while (!to_host_.empty()) {
    std::uint8_t out[256];
    size_t k = 0;
    while (k < sizeof out && !to_host_.empty()) out[k++] = to_host_.front(), to_host_.pop_front();
    const ssize_t m = ::write(master_, out, k);
    if (m < static_cast<ssize_t>(k)) {  // the pty is full: keep the rest for later
      for (size_t i = k; i > static_cast<size_t>(m < 0 ? 0 : m); --i)
        to_host_.push_front(out[i - 1]);
      break;
    }
  }
}

void AvrBoard::run(double us) {
  const std::uint64_t end = sim_.cycles() + static_cast<std::uint64_t>(us * kCpu * 1e-6);
  std::uint64_t next_pump = sim_.cycles();
  while (sim_.cycles() < end) {
    if (sim_.cycles() >= next_pump) {
      pump();
      next_pump = sim_.cycles() + 160;  // every 10 us: a byte time at 1 Mbaud
    }
    if (!sim_.step()) break;
  }
  pump();
}

void AvrBoard::runUntilReceived(std::uint64_t bytes, double max_us) {
  const std::uint64_t target = received_ + bytes;
  const double t_end = time() + max_us * 1e-6;
  while (received_ + to_avr_.size() < target && time() < t_end) run(10);
  // ... and until the UART has taken them all.
  while (!to_avr_.empty() && time() < t_end) run(10);
}

std::uint16_t AvrBoard::ocr(int k) const {
  return k >= 0 && k < 12 ? reg16(kOcrAddr[k]) : 0;
}

}  // namespace cube2
