// CUBE^2's serial board (docs/drives.md "Serial board (CUBE²)"): one control cycle of the
// protocol for six channels - the host encodes a command, the board decodes it, encodes its
// status, the host decodes that (the codec alone, no port) -; the firmware core's cycle on the
// host (a command frame in, a tick with its status out, on the simulated hardware layer); and a
// whole SerialBackend cycle over a pseudo-terminal to the simulated board (read, write, and the
// lockstep advance, which includes the simulated device's physics).
#include <benchmark/benchmark.h>

#include "../tests/serial_rig.hpp"
#include "board_core.hpp"
#include "cube2_protocol.hpp"
#include "sim_hardware.hpp"

using namespace cube2;

namespace {

void BM_SerialProtocolCycle_SixChannels(benchmark::State& state) {
  proto::Receiver board_rx, host_rx;
  proto::Command c{};
  proto::Status s{};
  std::uint8_t body[proto::kMaxBody], wire[proto::kMaxWire];
  std::uint8_t seq = 0;
  std::int32_t k = 0;
  for (auto _ : state) {
    // Host: the command.
    c.flags = proto::kCmdEnable;
    for (int i = 0; i < 6; ++i) c.duty[i] = static_cast<std::int16_t>((k * (i + 3)) % 30000);
    size_t n = proto::encodeFrame(proto::kCommand, seq, body, proto::packCommand(c, body), wire);
    // Board: decode it, answer with a status.
    proto::Command got{};
    for (size_t i = 0; i < n; ++i)
      if (board_rx.push(wire[i]) == proto::kRxFrame)
        proto::unpackCommand(board_rx.body(), board_rx.bodyLength(), got);
    s.time_us = static_cast<std::uint32_t>(k) * 1000u;
    s.ack_seq = seq;
    for (int i = 0; i < 6; ++i) s.counts[i] = k * (i + 1), s.current_ma[i] = got.duty[i] >> 4;
    n = proto::encodeFrame(proto::kStatus, seq, body, proto::packStatus(s, body), wire);
    // Host: decode the status.
    proto::Status back{};
    for (size_t i = 0; i < n; ++i)
      if (host_rx.push(wire[i]) == proto::kRxFrame)
        proto::unpackStatus(host_rx.body(), host_rx.bodyLength(), back);
    benchmark::DoNotOptimize(back);
    ++seq, ++k;
  }
  if (host_rx.counters().frames != board_rx.counters().frames) state.SkipWithError("frames lost");
}

void BM_FirmwareCoreCycle_Host(benchmark::State& state) {
  BoardCore core;
  SimHardware hw;
  core.boot(defaultBoardConfig(), 0, false);
  std::uint8_t body[proto::kMaxBody], wire[proto::kMaxWire];
  auto host = [&](std::uint8_t type, std::uint8_t seq, std::uint8_t n) {
    const size_t k = proto::encodeFrame(type, seq, body, n, wire);
    for (size_t i = 0; i < k; ++i) hw.pushRx(wire[i]);
  };
  host(proto::kHello, 0, 0);
  body[0] = proto::kResetFaults;
  host(proto::kReset, 1, 1);
  pollBoard(core, hw);
  std::uint8_t b;
  while (core.txPop(b)) {
  }
  proto::Command c{};
  c.flags = proto::kCmdEnable;
  std::uint32_t now = 0;
  std::uint8_t seq = 2;
  for (auto _ : state) {
    for (int i = 0; i < 6; ++i) c.duty[i] = static_cast<std::int16_t>((now / 7 + i * 999) % 30000);
    host(proto::kCommand, seq++, proto::packCommand(c, body));
    now += 1000;
    hw.setTime(now);
    for (int i = 0; i < 6; ++i) hw.moveEncoder(static_cast<std::uint8_t>(i), now / 250 + i);
    pollBoard(core, hw);  // the command, the tick, the status
    while (core.txPop(b)) benchmark::DoNotOptimize(b);
  }
  if (core.state() != proto::kStateRunning) state.SkipWithError("the board is not running");
}

void BM_SerialBackendCycle_Cube2OverPty(benchmark::State& state) {
  cablekit::test::SerialRig rig(true, 1, {0, 0, 0, 0, 0, 0});
  rig.run(1);
  rig.send(cablekit::DeviceEvent::Enable);
  if (!rig.until(cablekit::DeviceState::WaitingForCommands, 40))
    state.SkipWithError("autotuning did not finish");
  cablekit::SensorReadings r;
  cablekit::DriveCommand c;
  c.mode = cablekit::DriveMode::Voltage;
  c.value.setConstant(rig.model.numCables(), 0.0);
  rig.serial->read(r);
  for (auto _ : state) {
    rig.serial->write(c);
    rig.serial->advance();
    rig.serial->read(r);
    benchmark::DoNotOptimize(r.encoder_counts[0]);
  }
}

}  // namespace

BENCHMARK(BM_SerialProtocolCycle_SixChannels)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FirmwareCoreCycle_Host)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SerialBackendCycle_Cube2OverPty)->Unit(benchmark::kMicrosecond);
