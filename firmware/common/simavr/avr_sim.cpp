// The simulated AVR (avr_sim.hpp).
#include "avr_sim.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

extern "C" {
#include <simavr/avr_ioport.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_irq.h>
}

namespace avrsim {

namespace {
void noSleep(avr_t*, avr_cycle_count_t) {}  // simulated time only: never wait for the wall clock
// simavr's messages (the loader's "Loaded ... .text") only above its warnings, on stderr.
void quietLogger(avr_t*, const int level, const char* format, va_list ap) {
  if (level <= LOG_WARNING) std::vfprintf(stderr, format, ap);
}
constexpr std::uint32_t kDataSpace = 0x800000;  // where avr-ld puts data space in the ELF
}  // namespace

AvrSim::AvrSim(const std::string& elf, const char* mcu, double hz) : hz_(hz) {
  avr_global_logger_set(quietLogger);
  elf_firmware_t f;
  std::memset(&f, 0, sizeof f);
  if (elf_read_firmware(elf.c_str(), &f) != 0)
    throw std::runtime_error("simavr: cannot read the firmware " + elf);
  // The symbols of data space, by name (the table itself stays simavr's).
  for (std::uint32_t i = 0; i < f.symbolcount; ++i)
    if (f.symbol[i]->addr >= kDataSpace)
      data_symbols_[f.symbol[i]->symbol] = static_cast<long>(f.symbol[i]->addr - kDataSpace);
  avr_ = avr_make_mcu_by_name(mcu);
  if (!avr_) {
    std::free(f.flash);
    std::free(f.eeprom);
    throw std::runtime_error(std::string("simavr: no ") + mcu + " core");
  }
  avr_init(avr_);
  avr_load_firmware(avr_, &f);
  // The loader copied the images into the core; the buffers elf_read_firmware allocated are ours.
  std::free(f.flash);
  std::free(f.eeprom);
  avr_->frequency = static_cast<std::uint32_t>(hz);
  avr_->sleep = noSleep;
  avr_->log = 0;
}

AvrSim::~AvrSim() {
  if (avr_) {
    avr_terminate(avr_);
    free(avr_);
  }
}

bool AvrSim::step() {
  state_ = avr_run(avr_);
  return !crashed();
}
void AvrSim::run(double us) {
  const avr_cycle_count_t end = avr_->cycle + static_cast<avr_cycle_count_t>(us * hz_ * 1e-6);
  while (avr_->cycle < end && step()) {
  }
}
std::uint64_t AvrSim::cycles() const {
  return avr_->cycle;
}
double AvrSim::time() const {
  return static_cast<double>(avr_->cycle) / hz_;
}
std::uint8_t AvrSim::reg8(std::uint16_t addr) const {
  return avr_->data[addr];
}
std::uint16_t AvrSim::reg16(std::uint16_t addr) const {
  return static_cast<std::uint16_t>(avr_->data[addr] | (avr_->data[addr + 1] << 8));
}
void AvrSim::setPin(char port, int bit, bool high) {
  // simavr's "external" value of the port (what an input reads whatever its pull-up), and the
  // pin's IRQ (the other value first: simavr drops a raise of the value an IRQ already has).
  const int k = port - 'A';
  if (k < 0 || k >= 16 || bit < 0 || bit > 7) return;
  // A pin already driven to this value is left alone: no glitch (a pin change), and no cycle
  // timer of simavr's external-interrupt polling (INT0/INT1 pins) registered again each time
  // (simavr 1.6 then runs out of them and slows to a crawl).
  const std::uint8_t m = static_cast<std::uint8_t>(1u << bit);
  if ((ext_mask_[k] & m) && ((ext_value_[k] & m) != 0) == high) return;
  ext_mask_[k] = static_cast<std::uint8_t>(ext_mask_[k] | m);
  ext_value_[k] = static_cast<std::uint8_t>(high ? ext_value_[k] | m : ext_value_[k] & ~m);
  avr_ioport_external_t e{};
  e.name = static_cast<unsigned>(port);
  e.mask = ext_mask_[k];
  e.value = ext_value_[k];
  avr_ioctl(avr_, AVR_IOCTL_IOPORT_SET_EXTERNAL(port), &e);
  avr_irq_t* irq = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ(port), bit);
  avr_raise_irq(irq, high ? 0 : 1);
  avr_raise_irq(irq, high ? 1 : 0);
}
long AvrSim::dataSymbol(const std::string& name) const {
  const auto it = data_symbols_.find(name);
  return it == data_symbols_.end() ? -1 : it->second;
}
bool AvrSim::crashed() const {
  return state_ == cpu_Done || state_ == cpu_Crashed;
}
int AvrSim::cpuState() const {
  return avr_->state;
}
unsigned AvrSim::pc() const {
  return avr_->pc;
}

}  // namespace avrsim
