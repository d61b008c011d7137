// The CUBE^2 serial board as a DriveBackend (serial_backend.hpp): termios set-up, the hello
// handshake, the command and status frames of firmware/common/cube2_protocol.hpp, the link's
// time-outs, reconnection and counters.
#include "cablekit/device/serial_backend.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"
#include "cube2_protocol.hpp"

namespace cablekit {

namespace proto = cube2::proto;

const char* toString(SerialLinkState s) {
  switch (s) {
    case SerialLinkState::Up:
      return "up";
    case SerialLinkState::Silent:
      return "silent";
    case SerialLinkState::Closed:
      return "closed";
    case SerialLinkState::Handshaking:
      return "handshaking";
  }
  return "?";
}

std::string SerialBackendOptions::validate() const {
  if (path.empty()) return "path: empty (a serial port such as /dev/ttyACM0)";
  if (!(std::isfinite(period) && period > 0)) return "period: must be > 0 (s)";
  if (!(std::isfinite(link_timeout) && link_timeout >= period))
    return "link_timeout: must be at least one period (s)";
  if (!(std::isfinite(handshake_timeout) && handshake_timeout > 0))
    return "handshake_timeout: must be > 0 (s)";
  if (!(std::isfinite(reopen_interval) && reopen_interval > 0))
    return "reopen_interval: must be > 0 (s)";
  if (const std::string e = motor.validate(); !e.empty()) return "motor: " + e;
  return {};
}

namespace {

double monotonic() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool baudConstant(int baud, speed_t& s) {
  switch (baud) {
    case 9600:
      s = B9600;
      return true;
    case 19200:
      s = B19200;
      return true;
    case 38400:
      s = B38400;
      return true;
    case 57600:
      s = B57600;
      return true;
    case 115200:
      s = B115200;
      return true;
    case 230400:
      s = B230400;
      return true;
    case 460800:
      s = B460800;
      return true;
    case 500000:
      s = B500000;
      return true;
    case 921600:
      s = B921600;
      return true;
    case 1000000:
      s = B1000000;
      return true;
    case 2000000:
      s = B2000000;
      return true;
    default:
      return false;
  }
}

}  // namespace

struct SerialBackend::Impl {
  const RobotModel& model;
  SerialBackendOptions opt;
  int n = 0;
  int fd = -1;
  SerialLinkState state = SerialLinkState::Closed;
  SerialLinkStats stats;
  SerialBoardInfo info;
  SerialBoardStatus board;
  proto::Receiver rx;
  proto::RxCounters base{};          // the counters of earlier connections
  std::uint64_t conn_in = 0;         // bytes received on this connection
  std::uint64_t out_since_step = 0;  // bytes written since the clock's last step
  bool last_bad = false;
  std::uint8_t tx_seq = 0;
  // Transmit bytes a full port buffer did not take (sent first next time). A command waiting
  // there whole is replaced by a newer one: the board gets the latest duties, never old ones.
  std::uint8_t pending[512];
  size_t pending_n = 0;
  long pending_cmd = -1;  // offset of the last whole command in pending, -1: none
  // The latest status, not yet handed to read().
  proto::Status st{};
  bool fresh = false, have_status = false, got_ack = false;
  int peer_version = -1;
  long cycles_since_status = 0, timeout_cycles = 20, reopen_cycles = 200, closed_cycles = 0;
  // Count unwrapping and time.
  std::int32_t last_raw[proto::kChannels] = {};
  long long count[proto::kChannels] = {};
  bool counts_valid = false;
  std::uint32_t last_board_us = 0;
  double board_time = 0.0;
  double time = 0.0, sample_time = 0.0;  // read()'s clock; the last fresh sample's board time
  bool have_sample = false;
  CableVector angle, speed, current, torque;
  // Enable handling.
  bool enable_wanted = false, reset_pending = false;
  std::uint8_t await_seq = 0, ack_before = 0;
  long reset_wait = 0;

  Impl(const RobotModel& m, const SerialBackendOptions& o) : model(m), opt(o) {}
  ~Impl() { closePort(); }

  void closePort() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }

  void syncCounters() noexcept {
    const proto::RxCounters& c = rx.counters();
    stats.frames = base.frames + c.frames;
    stats.bad_cobs = base.bad_cobs + c.bad_cobs;
    stats.bad_length = base.bad_length + c.bad_length + base.short_frames + c.short_frames;
    stats.bad_crc = base.bad_crc + c.bad_crc;
    stats.wrong_version = base.wrong_version + c.wrong_version;
    stats.overflow = base.overflow + c.overflow;
    stats.errors = base.errors + c.errors;
    stats.lost = base.lost + c.lost;
  }

  /// Where opening the port failed.
  enum class OpenFailure { None, Open, NotSerial, Baud, Configure };
  /// What failed, in words (the constructor's error; read() retries without allocating).
  std::string describe(OpenFailure f, int err) const {
    switch (f) {
      case OpenFailure::Open:
        return fmt::format("cannot open it: {}", std::strerror(err));
      case OpenFailure::NotSerial:
        return fmt::format("not a serial port: {}", std::strerror(err));
      case OpenFailure::Baud:
        return fmt::format("{} baud is not a speed termios offers", opt.baud);
      case OpenFailure::Configure:
        return fmt::format("cannot configure it: {}", std::strerror(err));
      case OpenFailure::None:
        break;
    }
    return {};
  }
  /// Opens and configures the port; what failed (and its errno in err). Never allocates.
  OpenFailure openPort(int& err) noexcept {
    err = 0;
    const int f = ::open(opt.path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (f < 0) {
      err = errno;
      return OpenFailure::Open;
    }
    const auto fail = [&](OpenFailure what) {
      err = errno;
      ::close(f);
      return what;
    };
    termios t{};
    if (tcgetattr(f, &t) != 0) return fail(OpenFailure::NotSerial);
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
    // VMIN 1 with O_NONBLOCK: a read with nothing waiting fails with EAGAIN, and 0 bytes means
    // end of file (with VMIN 0 it would mean "nothing yet").
    t.c_cc[VMIN] = 1;
    t.c_cc[VTIME] = 0;
    speed_t sp{};
    if (!baudConstant(opt.baud, sp)) return fail(OpenFailure::Baud);
    cfsetispeed(&t, sp);
    cfsetospeed(&t, sp);
    if (tcsetattr(f, TCSANOW, &t) != 0) return fail(OpenFailure::Configure);
    fd = f;
    const proto::RxCounters& c = rx.counters();
    base.frames += c.frames, base.errors += c.errors, base.overflow += c.overflow;
    base.bad_cobs += c.bad_cobs, base.short_frames += c.short_frames;
    base.bad_length += c.bad_length, base.bad_crc += c.bad_crc;
    base.wrong_version += c.wrong_version, base.lost += c.lost;
    rx = proto::Receiver();
    conn_in = 0;
    out_since_step = 0;
    last_bad = false;
    pending_n = 0;
    pending_cmd = -1;
    got_ack = false;
    peer_version = -1;
    fresh = false;
    have_status = false;
    reset_pending = false;
    return OpenFailure::None;
  }

  void lose(SerialLinkState s) noexcept {
    if (state == SerialLinkState::Up) ++stats.links_lost;
    state = s;
    if (s == SerialLinkState::Closed) {
      closePort();
      closed_cycles = 0;
    }
  }

  /// Writes what waits; true when nothing is left.
  bool flushPending() noexcept {
    if (pending_n == 0) return true;
    const ssize_t m = ::write(fd, pending, pending_n);
    if (m < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) lose(SerialLinkState::Closed);
      return false;
    }
    out_since_step += static_cast<std::uint64_t>(m);
    stats.bytes_out += static_cast<std::uint64_t>(m);
    std::memmove(pending, pending + m, pending_n - static_cast<size_t>(m));
    pending_n -= static_cast<size_t>(m);
    if (pending_cmd >= 0) pending_cmd = pending_cmd >= m ? pending_cmd - m : -1;  // in flight
    return pending_n == 0;
  }

  /// Sends one frame whole, or keeps it for later, or drops it whole when there is no room.
  void sendFrame(std::uint8_t type, const std::uint8_t* body, std::uint8_t len) noexcept {
    if (fd < 0) return;
    std::uint8_t w[proto::kMaxWire];
    const size_t k = proto::encodeFrame(type, tx_seq, body, len, w);
    if (!flushPending()) {
      if (fd < 0) return;
      if (type == proto::kCommand && pending_cmd >= 0 &&
          static_cast<size_t>(pending_cmd) + k == pending_n) {
        std::memcpy(pending + pending_cmd, w, k);  // the newest duties replace the waiting ones
        ++stats.tx_replaced;
        ++tx_seq;
        return;
      }
      if (pending_n + k > sizeof pending) {
        ++stats.tx_dropped;
        return;
      }
      pending_cmd = type == proto::kCommand ? static_cast<long>(pending_n) : -1;
      std::memcpy(pending + pending_n, w, k);
      pending_n += k;
      ++tx_seq;
      return;
    }
    ++tx_seq;
    const ssize_t m = ::write(fd, w, k);
    if (m < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
        std::memcpy(pending, w, k);
        pending_n = k;
        pending_cmd = type == proto::kCommand ? 0 : -1;
        return;
      }
      lose(SerialLinkState::Closed);
      return;
    }
    out_since_step += static_cast<std::uint64_t>(m);
    stats.bytes_out += static_cast<std::uint64_t>(m);
    if (static_cast<size_t>(m) < k) {
      pending_n = k - static_cast<size_t>(m);
      std::memcpy(pending, w + m, pending_n);
    }
  }

  void onFrame() noexcept {
    const std::uint8_t* b = rx.body();
    const std::uint8_t len = rx.bodyLength();
    if (rx.type() == proto::kHelloAck) {
      proto::HelloAck h{};
      if (!proto::unpackHelloAck(b, len, h)) return;
      info.protocol = h.protocol;
      info.fw_major = h.fw_major;
      info.fw_minor = h.fw_minor;
      info.channels = h.channels;
      info.pwm_top = h.pwm_top;
      info.tick_us = h.tick_us;
      info.host_timeout_ms = h.host_timeout_ms;
      info.current_limit_ma = h.current_limit_ma;
      got_ack = true;
      return;
    }
    if (rx.type() == proto::kHeartbeat) {
      // The board is there but not streaming: it restarted (a watchdog or brown-out reset with
      // the port kept open). Say hello again; its first status then starts a new connection.
      if (state == SerialLinkState::Up || state == SerialLinkState::Silent) {
        lose(SerialLinkState::Handshaking);
        got_ack = false;
        have_status = false;
        ++stats.board_restarts;
        sendFrame(proto::kHello, nullptr, 0);
      }
      return;
    }
    if (rx.type() != proto::kStatus) return;
    proto::Status s{};
    if (!proto::unpackStatus(b, len, s)) return;
    st = s;
    fresh = true;
    ++stats.statuses;
    cycles_since_status = 0;
    if (!have_status) {  // a new connection: time and counts continue from where they were
      have_status = true;
      last_board_us = s.time_us;
      // The runtime's clock went on through the gap (read()): the board's time continues from it.
      board_time = std::max(board_time, time);
      if (!counts_valid)
        for (int i = 0; i < proto::kChannels; ++i) count[i] = s.counts[i];
      // A board that kept running counted through the gap: its counts continue. One that
      // restarted (power-on flag) counts from zero: the host's counts go on from where they were.
      if (!counts_valid || (s.faults & proto::kFaultPowerOn))
        for (int i = 0; i < proto::kChannels; ++i) last_raw[i] = s.counts[i];
      counts_valid = true;
      have_sample = false;  // no speed across the gap
    }
    board_time += 1e-6 * static_cast<double>(static_cast<std::uint32_t>(s.time_us - last_board_us));
    last_board_us = s.time_us;
    for (int i = 0; i < proto::kChannels; ++i) {
      count[i] += static_cast<std::int32_t>(static_cast<std::uint32_t>(s.counts[i]) -
                                            static_cast<std::uint32_t>(last_raw[i]));
      last_raw[i] = s.counts[i];
    }
    board.state = s.state;
    board.faults = s.faults;
    board.inputs = s.inputs;
    board.overcurrent = s.overcurrent;
    board.time = board_time;
    stats.board_rx_errors = s.rx_errors;
    // The board has taken the reset and the command after it (its acknowledgement moved on to
    // or past that command: statuses in flight before it do not count).
    if (reset_pending && s.ack_seq != ack_before &&
        static_cast<std::int8_t>(s.ack_seq - await_seq) >= 0)
      reset_pending = false;
    if ((state == SerialLinkState::Handshaking && got_ack) || state == SerialLinkState::Silent) {
      ++stats.reconnects;
      state = SerialLinkState::Up;
    }
  }

  /// Reads every waiting byte; false when the port failed (then closed).
  bool drain() noexcept {
    if (fd < 0) return false;
    std::uint8_t buf[512];
    for (;;) {
      const ssize_t m = ::read(fd, buf, sizeof buf);
      if (m > 0) {
        conn_in += static_cast<std::uint64_t>(m);
        stats.bytes_in += static_cast<std::uint64_t>(m);
        for (ssize_t i = 0; i < m; ++i) {
          const proto::RxResult r = rx.push(buf[i]);
          if (r == proto::kRxNone) continue;
          if (r == proto::kRxFrame) {
            if (last_bad) ++stats.resyncs;
            last_bad = false;
            onFrame();
          } else {
            last_bad = true;
            if (r == proto::kRxWrongVersion) peer_version = rx.version();
          }
        }
        continue;
      }
      if (m < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      if (m < 0 && errno == EINTR) continue;
      // End of file or an error (EIO: a pty's far end closed, a USB port unplugged).
      syncCounters();
      lose(SerialLinkState::Closed);
      return false;
    }
    syncCounters();
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) {
      lose(SerialLinkState::Closed);
      return false;
    }
    return true;
  }

  /// The clock's step: the board takes what the host wrote since the last one (and lets a period
  /// pass), the host reads all the board wrote meanwhile.
  void step(bool pass_period) noexcept {
    const std::uint64_t sent = fd >= 0 ? out_since_step : 0;
    out_since_step = 0;
    const std::uint64_t got = opt.clock->step(sent, pass_period);
    if (fd >= 0) readUntil(conn_in + got, 1.0);
  }
  /// Reads until `bytes` have arrived on this connection or `seconds` (wall) passed.
  void readUntil(std::uint64_t bytes, double seconds) noexcept {
    const double end = monotonic() + seconds;
    if (!drain()) return;
    while (fd >= 0 && conn_in < bytes) {
      const double left = end - monotonic();
      if (left <= 0) break;
      pollfd p{fd, POLLIN, 0};
      const int r = ::poll(&p, 1, std::max(1, static_cast<int>(left * 1e3)));
      if (r < 0 && errno != EINTR) break;
      if (!drain()) break;
    }
  }

  /// A board fault the host did not ask for, while it wants the drives: the drives are lost.
  bool boardFault() const noexcept {
    if (!enable_wanted || reset_pending || !have_status) return false;
    const std::uint16_t f = board.faults & proto::kInhibitingFaults;
    if (f == 0) return false;
    // The e-stop input is the emergency button: read() reports it as such.
    return (f & ~proto::kFaultEstopInput) != 0;
  }
};

SerialBackend::SerialBackend(const RobotModel& model, const SerialBackendOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {
  Impl& m = *impl_;
  if (const std::string e = options.validate(); !e.empty()) throw Error("serial backend: " + e);
  m.n = model.numCables();
  if (m.n > proto::kChannels)
    throw Error(fmt::format("serial backend: robot {} has {} motors; the board drives at most {}",
                            model.name(), m.n, proto::kChannels));
  if (model.numBlocks() > 0)
    throw Error(
        fmt::format("serial backend: robot {} has moving blocks; the board drives DC "
                    "motors only",
                    model.name()));
  for (int i = 0; i < m.n; ++i) {
    const int cpt = model.cable(i).winch.counts_per_turn;
    if (cpt <= 0)
      throw Error(fmt::format("serial backend: cable {} has no encoder counts_per_turn",
                              model.cable(i).name));
  }
  m.timeout_cycles = std::max(1L, std::lround(options.link_timeout / options.period));
  m.reopen_cycles = std::max(1L, std::lround(options.reopen_interval / options.period));
  m.angle.setZero(m.n), m.speed.setZero(m.n), m.current.setZero(m.n), m.torque.setZero(m.n);
  int err = 0;
  if (const Impl::OpenFailure f = m.openPort(err); f != Impl::OpenFailure::None)
    throw Error(fmt::format("serial port {}: {}", options.path, m.describe(f, err)));
  m.state = SerialLinkState::Handshaking;
  // Hello until the board answers (and its first status arrives).
  const double end = monotonic() + options.handshake_timeout;
  double next_hello = 0.0;
  while (!(m.got_ack && m.have_status)) {
    const double now = monotonic();
    if (now > end) break;
    if (now >= next_hello) {
      m.sendFrame(proto::kHello, nullptr, 0);
      next_hello = now + 0.1;
    }
    if (options.clock)
      m.step(false);
    else
      m.readUntil(m.conn_in + 1, 0.02);
    if (m.fd < 0) break;
  }
  if (m.peer_version >= 0 && !m.got_ack)
    throw Error(fmt::format("serial port {}: the board speaks protocol version {}, this host {}",
                            options.path, m.peer_version, proto::kProtocolVersion));
  if (!(m.got_ack && m.have_status))
    throw Error(fmt::format(
        "serial port {}: no answer from a CUBE^2 board within {} s ({} bytes received; is the "
        "firmware flashed, the line at {} baud?)",
        options.path, options.handshake_timeout, m.stats.bytes_in, options.baud));
  if (m.info.protocol != proto::kProtocolVersion)
    throw Error(fmt::format("serial port {}: the board speaks protocol version {}, this host {}",
                            options.path, m.info.protocol, proto::kProtocolVersion));
  if (m.info.channels < m.n || m.info.pwm_top <= 0)
    throw Error(fmt::format("serial port {}: the board has {} channels, robot {} needs {}",
                            options.path, m.info.channels, model.name(), m.n));
  // The board's status comes every tick: freshness, drive_lost and link_timeout count in host
  // periods, so the two must be one (to 1 %), and its silence stop must leave a few periods.
  const double period_us = options.period * 1e6;
  if (std::abs(m.info.tick_us - period_us) > 0.01 * period_us)
    throw Error(
        fmt::format("serial port {}: the board ticks every {} us, the control period is "
                    "{} us (--control-rate): they must be one",
                    options.path, m.info.tick_us, period_us));
  if (m.info.host_timeout_ms * 1e-3 < 3 * options.period)
    throw Error(
        fmt::format("serial port {}: the board stops after {} ms without the host, less "
                    "than three control periods ({} ms)",
                    options.path, m.info.host_timeout_ms, 3e3 * options.period));
  m.state = SerialLinkState::Up;
  m.stats.reconnects = 0;  // the handshake is the first connection, not a reconnection
}

SerialBackend::~SerialBackend() {
  if (impl_ && impl_->fd >= 0) {  // leave the board stopped
    impl_->sendFrame(proto::kEstop, nullptr, 0);
    if (impl_->opt.clock) impl_->step(false);
  }
}

double SerialBackend::period() const noexcept {
  return impl_->opt.period;
}

BackendStatus SerialBackend::read(SensorReadings& r) noexcept {
  Impl& m = *impl_;
  const int n = m.n;
  // The port: reopened every reopen_interval while closed.
  if (m.state == SerialLinkState::Closed) {
    if (++m.closed_cycles >= m.reopen_cycles) {
      m.closed_cycles = 0;
      int err = 0;
      if (m.openPort(err) == Impl::OpenFailure::None) {
        m.state = SerialLinkState::Handshaking;
        m.sendFrame(proto::kHello, nullptr, 0);
      }
    }
  } else {
    m.drain();
  }
  if (m.state == SerialLinkState::Handshaking && m.fd >= 0 && !m.got_ack &&
      ++m.closed_cycles >= m.reopen_cycles) {
    m.closed_cycles = 0;
    m.sendFrame(proto::kHello, nullptr, 0);  // said again until answered
  }
  if (!m.fresh && ++m.cycles_since_status >= m.timeout_cycles && m.state == SerialLinkState::Up)
    m.lose(SerialLinkState::Silent);

  r.encoder_counts.resize(n);
  r.motor_angle.resize(n);
  r.motor_speed.resize(n);
  r.motor_current.resize(n);
  r.motor_torque.resize(n);
  r.block.resize(0);
  r.fresh.reset();
  if (m.fresh) {
    m.fresh = false;
    const double t = m.board.time;
    const double dt = t - m.sample_time;
    for (int i = 0; i < n; ++i) {
      const double a = motorAngleFromCounts(m.model.cable(i).winch, m.count[i]);
      m.speed[i] = m.have_sample && dt > 0 ? (a - m.angle[i]) / dt : 0.0;
      m.angle[i] = a;
      m.current[i] = 1e-3 * m.st.current_ma[i];
      m.torque[i] = m.opt.motor.torque_constant * m.current[i];
      r.fresh.set(static_cast<size_t>(i));
    }
    m.have_sample = true;
    m.sample_time = t;
    m.time = std::max(t, m.time);
  } else {
    m.time += m.opt.period;  // the runtime's clock goes on while no sample comes
  }
  for (int i = 0; i < n; ++i) r.encoder_counts[i] = m.count[i];
  r.motor_angle = m.angle;
  r.motor_speed = m.speed;
  r.motor_current = m.current;
  r.motor_torque = m.torque;
  r.time = m.time;
  r.emergency_button = (m.board.inputs & proto::kInputEstopOpen) != 0;
  // Limit inputs 1..6 are the device's limit switches 1..6 (those it has).
  const auto& limits = m.model.device().sensors.limits;
  r.limit = 0;
  for (size_t k = 0; k < limits.size() && k < 6; ++k)
    if ((m.board.inputs >> (k + 1)) & 1u) r.limit |= 1u << k;
  r.proximity = 0;
  r.table_tilt = 0.0;
  r.potentiometer_code = 0;
  if (m.opt.clock)
    m.opt.clock->hostSensors(r);
  else
    r.pose_valid = false;
  if (m.reset_pending && ++m.reset_wait > m.timeout_cycles) m.reset_pending = false;
  if (m.state != SerialLinkState::Up) return BackendStatus::Failed;
  if (m.boardFault()) {
    ++m.stats.board_faults;
    return BackendStatus::Failed;
  }
  return BackendStatus::Ok;
}

BackendStatus SerialBackend::write(const DriveCommand& c) noexcept {
  Impl& m = *impl_;
  const int n = m.n;
  if (m.fd < 0) return BackendStatus::Failed;
  const bool enable = !c.inhibit && c.value.size() == n;
  if (enable && !m.enable_wanted) {
    // The drives are (re)enabled: clear the board's latched faults first. Until the board has
    // acted on both, its earlier statuses do not count as faults.
    const std::uint8_t flags = proto::kResetFaults;
    m.sendFrame(proto::kReset, &flags, proto::kResetBody);
    m.reset_pending = true;
    m.reset_wait = 0;
    m.ack_before = m.st.ack_seq;
    m.await_seq = m.tx_seq;  // the command below
  }
  m.enable_wanted = enable;
  proto::Command cmd{};
  cmd.flags = enable ? proto::kCmdEnable : 0;
  for (int i = 0; i < proto::kChannels; ++i) {
    double d = 0.0;
    if (enable && i < n) {
      d = c.mode == DriveMode::Voltage
              ? c.value[i]
              : dutyForTorque(m.opt.motor, c.value[i], i < m.speed.size() ? m.speed[i] : 0.0);
      d = std::isfinite(d) ? std::clamp(d, -1.0, 1.0) : 0.0;
    }
    cmd.duty[i] = static_cast<std::int16_t>(std::lround(d * proto::kDutyFull));
  }
  std::uint8_t body[proto::kMaxBody];
  m.sendFrame(proto::kCommand, body, proto::packCommand(cmd, body));
  return m.fd >= 0 ? BackendStatus::Ok : BackendStatus::Failed;
}

BackendStatus SerialBackend::advance() noexcept {
  Impl& m = *impl_;
  if (!m.opt.clock) return BackendStatus::Ok;
  m.step(true);
  return m.opt.clock->plantFailed() ? BackendStatus::Failed : BackendStatus::Ok;
}

const SimulatorState* SerialBackend::trueState() const noexcept {
  return impl_->opt.clock ? impl_->opt.clock->trueState() : nullptr;
}
const SimulatorOutputs* SerialBackend::trueOutputs() const noexcept {
  return impl_->opt.clock ? impl_->opt.clock->trueOutputs() : nullptr;
}

void SerialBackend::emergencyStop() noexcept {
  impl_->sendFrame(proto::kEstop, nullptr, 0);
}
SerialLinkState SerialBackend::linkState() const noexcept {
  return impl_->state;
}
const SerialLinkStats& SerialBackend::stats() const noexcept {
  return impl_->stats;
}
const SerialBoardInfo& SerialBackend::board() const noexcept {
  return impl_->info;
}
const SerialBoardStatus& SerialBackend::boardStatus() const noexcept {
  return impl_->board;
}
const std::string& SerialBackend::path() const noexcept {
  return impl_->opt.path;
}

}  // namespace cablekit
