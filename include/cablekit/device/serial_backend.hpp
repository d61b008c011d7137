// CUBE^2's drives over its serial board (docs/drives.md "Serial board (CUBE²)"): a DriveBackend
// that speaks the board protocol (firmware/common/cube2_protocol.hpp) over a POSIX serial port
// (termios, raw, non-blocking). write() sends the duties of the six PWM channels, read() takes
// the board's latest status (encoder counts, currents, the e-stop input, faults); neither blocks
// nor allocates, also while reopening a lost port. A board that falls silent, a port that reports
// an error, end of file or hang-up, or a board fault the host did not ask for make read() fail (the
// runtime's drive_lost) within the bounds stated in the docs; a garbled stream is resynchronised
// and counted.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/model/drive_io.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/session/backend.hpp"

namespace cablekit {

/// Simulations only: a board whose time passes when the host lets it (the simulated board behind
/// a pseudo-terminal, device/serial_sim_board.hpp). SerialBackend::advance() calls it, so that a
/// run in simulated time exchanges exactly one command and one status per control period.
class SerialBoardClock {
 public:
  virtual ~SerialBoardClock() = default;
  /// The board takes the `host_bytes` bytes the host has written since the last step (waiting
  /// for them to cross the port) and answers them; with `pass_period` one control period then
  /// passes on the board. Returns the bytes the board wrote meanwhile (the host reads them all).
  virtual std::uint64_t step(std::uint64_t host_bytes, bool pass_period) noexcept = 0;
  /// Sensors the PC has besides the board (CUBE^2's camera): sets r.pose_valid and
  /// r.external_pose once per new frame.
  virtual void hostSensors(SensorReadings& r) noexcept { r.pose_valid = false; }
  /// True once the simulated device behind the board failed (its physics went non-finite).
  virtual bool plantFailed() const noexcept { return false; }
  /// The simulated device's true state behind the board; nullptr without one.
  virtual const SimulatorState* trueState() const noexcept { return nullptr; }
  /// Its true tensions and wrenches; nullptr without one.
  virtual const SimulatorOutputs* trueOutputs() const noexcept { return nullptr; }
};

/// Settings of a SerialBackend.
struct SerialBackendOptions {
  std::string path;      ///< The port: /dev/ttyACM0, a pseudo-terminal, a symbolic link to one.
  int baud = 1000000;    ///< Line speed (the board's firmware: 1,000,000).
  double period = 1e-3;  ///< Control period (s), the board's tick.
  /// No status for this long (counted in read() calls of one period): the link is lost (s).
  double link_timeout = 0.02;
  double handshake_timeout = 2.0;  ///< The constructor waits this long for the board (s, wall).
  double reopen_interval = 0.2;    ///< A closed port is reopened this often (s, in read() calls).
  DcMotor motor;                   ///< k_t for the torques k_t i; torque commands into duties.
  SerialBoardClock* clock = nullptr;  ///< Simulations: the board's time (lockstep).
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Where the link is.
enum class SerialLinkState {
  Up,           ///< Statuses arrive.
  Silent,       ///< The port is open but no status came within link_timeout.
  Closed,       ///< The port failed (error, end of file, hang-up): reopened every reopen_interval.
  Handshaking,  ///< Reopened: hello sent, waiting for the board's answer.
};
/// Name of a link state: "up", "silent", "closed", "handshaking".
const char* toString(SerialLinkState s);

/// Counters of the link, host side.
struct SerialLinkStats {
  std::uint64_t bytes_in = 0, bytes_out = 0;
  std::uint64_t frames = 0;    ///< Valid frames received.
  std::uint64_t statuses = 0;  ///< Of which statuses.
  std::uint64_t errors = 0;    ///< Frames dropped: the sum of the five below.
  std::uint64_t bad_cobs = 0, bad_length = 0, bad_crc = 0, wrong_version = 0, overflow = 0;
  std::uint64_t lost = 0;            ///< Frames missing by their sequence numbers.
  std::uint64_t resyncs = 0;         ///< Valid frames right after dropped ones: stream found again.
  std::uint64_t tx_dropped = 0;      ///< Frames not sent (the port's buffer was full).
  std::uint64_t tx_replaced = 0;     ///< Waiting commands a newer one replaced (buffer full).
  std::uint64_t board_restarts = 0;  ///< Heartbeats while streaming: the board restarted.
  std::uint64_t links_lost = 0;      ///< Times the link went from up to silent or closed.
  std::uint64_t reconnects = 0;      ///< Times it came back up.
  std::uint64_t board_faults = 0;    ///< Cycles failed for a board fault the host did not ask for.
  int board_rx_errors = 0;           ///< The board's own count of dropped frames (mod 256).
};

/// What the board said in its hello answer.
struct SerialBoardInfo {
  int protocol = 0, fw_major = 0, fw_minor = 0, channels = 0;
  int pwm_top = 0, tick_us = 0, host_timeout_ms = 0, current_limit_ma = 0;
};

/// The board's last status, decoded.
struct SerialBoardStatus {
  int state = 0;                 ///< 1 safe, 2 ready, 3 running (cube2_protocol.hpp).
  std::uint16_t faults = 0;      ///< Latched fault bits.
  std::uint8_t inputs = 0;       ///< Bit 0 e-stop open, bits 1..6 limit inputs.
  std::uint8_t overcurrent = 0;  ///< Bit i: channel i tripped its current limit.
  double time = 0.0;             ///< Board time of the sample (s, continued across reconnections).
};

/// The drives of a robot of at most six DC motors behind the CUBE^2 board.
class SerialBackend final : public DriveBackend {
 public:
  /// Opens and configures the port and waits for the board's hello answer (with a clock: lets
  /// the board answer); throws cablekit::Error naming the path and what failed. The robot needs
  /// at most six motors with encoders (counts_per_turn) and no blocks.
  SerialBackend(const RobotModel& model, const SerialBackendOptions& options);
  ~SerialBackend() override;
  SerialBackend(const SerialBackend&) = delete;
  SerialBackend& operator=(const SerialBackend&) = delete;

  double period() const noexcept override;
  BackendStatus read(SensorReadings& r) noexcept override;
  BackendStatus write(const DriveCommand& c) noexcept override;
  /// With a clock: the board's period passes and its answer is read. Otherwise nothing (time
  /// passes anyway).
  BackendStatus advance() noexcept override;
  /// With a clock: the simulated device's true state; otherwise nullptr.
  const SimulatorState* trueState() const noexcept override;
  /// With a clock: its true tensions and wrenches; otherwise nullptr.
  const SimulatorOutputs* trueOutputs() const noexcept override;

  /// Latches an emergency stop on the board (cleared by the reset the next enable sends).
  void emergencyStop() noexcept;
  /// Where the link is now.
  SerialLinkState linkState() const noexcept;
  /// The link's counters since construction.
  const SerialLinkStats& stats() const noexcept;
  /// What the board said in its last hello answer.
  const SerialBoardInfo& board() const noexcept;
  /// The board's last status.
  const SerialBoardStatus& boardStatus() const noexcept;
  /// The port's path.
  const std::string& path() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cablekit
