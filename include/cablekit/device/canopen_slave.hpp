// A simulated CiA 402 drive on a CAN transport (docs/drives.md "The simulated drive"): object
// dictionary, SDO server (expedited), NMT slave, heartbeat producer, EMCY producer, synchronous
// PDOs and the power drive state machine, written from CiA 301/402's tables and independently
// of the master (canopen.hpp, cia402.hpp): its source decodes every frame itself, so tests of
// one against the other cannot hide a shared mistake. Its motor is a hook (SlaveMotor).
#pragma once

#include <array>
#include <cstdint>

#include "cablekit/device/can.hpp"

namespace cablekit {

/// What the drive asks of its motor in one drive cycle.
struct SlaveMotorDemand {
  bool enabled = false;       ///< Power stage on (operation enabled, or stopping).
  std::int8_t mode = 0;       ///< Mode of operation in effect (0x6061).
  std::int16_t torque = 0;    ///< Per mille of rated torque (cyclic synchronous torque).
  std::int32_t position = 0;  ///< Position set-point (increments; CSP and interpolated position).
  std::int32_t velocity = 0;  ///< Velocity set-point (increments/s; homing's searches, stops).
  bool use_velocity = false;  ///< Follow velocity instead of position or torque (homing, stop).
};

/// What the motor reports after a drive cycle.
struct SlaveMotorFeedback {
  std::int32_t position = 0;  ///< Increments (the drive adds its homing offset).
  std::int32_t velocity = 0;  ///< Increments/s.
  std::int16_t torque = 0;    ///< Per mille of rated torque.
  bool negative_limit = false, positive_limit = false;  ///< Limit (proximity) switch inputs.
  bool home_switch = false;                             ///< Home switch input (0x60FD bit 2).
  /// Manufacturer-specific digital inputs: bits 16..31 of 0x60FD (the lower bits are ignored).
  std::uint32_t inputs = 0;
};

/// The motor behind a simulated drive: the hook a DriveBackend fills with the simulator's motor.
class SlaveMotor {
 public:
  virtual ~SlaveMotor() = default;
  /// One drive cycle of dt seconds. Real-time.
  virtual void cycle(const SlaveMotorDemand& d, double dt, SlaveMotorFeedback& f) noexcept = 0;
};

/// An ideal motor: the position follows set-points exactly, the velocity integrates, the torque
/// is the command; limit switches at fixed positions (homing tests).
class IdealSlaveMotor final : public SlaveMotor {
 public:
  IdealSlaveMotor(std::int32_t negative_limit, std::int32_t positive_limit, std::int32_t start)
      : neg_(negative_limit), pos_(positive_limit), x_(start) {}
  void cycle(const SlaveMotorDemand& d, double dt, SlaveMotorFeedback& f) noexcept override;
  /// The true position (increments) whatever the drive's offset.
  double position() const noexcept { return x_; }

 private:
  std::int32_t neg_, pos_;
  double x_;
  std::int16_t torque_ = 0;
};

/// Settings of a simulated drive.
struct SimulatedDriveOptions {
  int node = 1;  ///< Node id 1..127.
  /// Modes it accepts in 0x6060 (bit m-1 for mode m, as 0x6502): homing, interpolated position,
  /// cyclic synchronous position and torque.
  std::uint32_t supported_modes = 1u << 5 | 1u << 6 | 1u << 7 | 1u << 9;
};

/// One simulated CiA 402 slave.
class SimulatedCia402Drive {
 public:
  /// Offline; the drive is off until powerOn(). Throws cablekit::Error on a bad node id.
  SimulatedCia402Drive(CanTransport& port, const SimulatedDriveOptions& options, SlaveMotor& motor);
  /// Power-up: initialisation, the boot-up message, pre-operational. Real-time.
  void powerOn(Micros now) noexcept;
  /// Power lost: the drive neither reads nor sends until powerOn().
  void powerOff() noexcept { powered_ = false; }
  /// Reads every received frame and answers it, produces the heartbeat, runs the drive cycle.
  /// Real-time.
  void step(Micros now) noexcept;
  /// A fault inside the drive (over-current, encoder...): EMCY with this error code, then fault
  /// reaction and fault; cleared when `present` is false and a fault reset comes.
  void setFault(std::uint16_t error_code, bool present) noexcept;

  /// Its NMT state as its heartbeat would send it (0x00, 0x04, 0x05, 0x7F).
  std::uint8_t nmtState() const noexcept { return nmt_; }
  /// Statusword 0x6041 now.
  std::uint16_t statusword() const noexcept;
  /// An object's value (raw bits, zero-extended); false when it does not exist.
  bool read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value) const noexcept;
  /// SYNCs received, TPDOs sent.
  long syncs() const noexcept { return syncs_; }
  /// The master's heartbeat was lost (consumer 0x1016:01 timed out) since the last power-on.
  bool masterLost() const noexcept { return master_lost_; }

 private:
  enum class St : std::uint8_t {
    NotReady,
    SwitchOnDisabled,
    Ready,
    SwitchedOn,
    OpEnabled,
    QuickStop,
    FaultReaction,
    Fault
  };
  struct Entry {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t size;    // bytes
    std::uint8_t access;  // 1 read, 2 write, 3 both
    bool mappable;
    bool communication;  // 0x1000..0x1FFF: reset by reset communication
    std::uint32_t initial;
    std::uint32_t value;
  };
  static constexpr int kEntries = 160;
  void addEntry(std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint8_t access,
                bool mappable, std::uint32_t initial) noexcept;
  Entry* find(std::uint16_t index, std::uint8_t sub) noexcept;
  const Entry* find(std::uint16_t index, std::uint8_t sub) const noexcept;
  std::uint32_t get(std::uint16_t index, std::uint8_t sub) const noexcept;
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t v) noexcept;
  void resetObjects(bool communication_only) noexcept;
  void bootUp(Micros now) noexcept;
  void onNmt(const CanFrame& f, Micros now) noexcept;
  void onSdo(const CanFrame& f) noexcept;
  std::uint32_t checkWrite(Entry& e, std::uint32_t v) noexcept;  // 0 or an abort code
  void onRpdo(int n, const CanFrame& f) noexcept;
  void onSync(Micros now) noexcept;
  void sendTpdos() noexcept;
  void driveCycle(Micros now) noexcept;
  void evaluate() noexcept;
  void enterFault(std::uint16_t code) noexcept;
  void sendEmcy(std::uint16_t code) noexcept;
  void checkMaster(Micros now) noexcept;
  bool pdoValid(std::uint16_t comm_index) const noexcept;

  CanTransport& port_;
  SimulatedDriveOptions opt_;
  SlaveMotor& motor_;
  std::array<Entry, kEntries> od_{};
  int n_entries_ = 0;
  bool powered_ = false;
  std::uint8_t nmt_ = 0x00;
  Micros next_heartbeat_ = 0, last_cycle_ = 0;
  bool hb_restart_ = false;
  // Consumer heartbeat of the master (0x1016:01): armed by the first heartbeat heard.
  bool master_armed_ = false, master_lost_ = false;
  Micros master_seen_ = 0;
  St st_ = St::NotReady;
  std::uint16_t last_cw_ = 0;
  bool fault_present_ = false;
  std::uint16_t fault_code_ = 0;
  // Synchronous RPDOs received, applied at the next SYNC.
  std::array<CanFrame, 4> rpdo_{};
  std::array<bool, 4> rpdo_new_{};
  std::array<int, 4> sync_count_{};
  long syncs_ = 0;
  // Homing.
  int homing_phase_ = 0;     // 0 idle, 1 searching the switch, 2 leaving it, 3 attained, 4 error
  std::int32_t offset_ = 0;  // added to the motor's position
  SlaveMotorFeedback fb_;
};

}  // namespace cablekit
