// The session log (docs/log.md): the real-time side's cost per sample, the store's sustained
// write rate, and a 1 kHz producer's samples written per second and dropped.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "cablekit/log/writer.hpp"

namespace cablekit {
namespace {

namespace fs = std::filesystem;

/// A fresh log file, removed (with its WAL) at the end.
struct BenchDb {
  std::string path;
  explicit BenchDb(const char* name)
      : path((fs::temp_directory_path() / fmt::format("{}{}.db", name, getpid())).string()) {
    clean();
  }
  ~BenchDb() { clean(); }
  void clean() const {
    for (const char* s : {"", "-wal", "-shm"}) fs::remove(path + s);
  }
};

/// A Sophia-3-sized sample (2 coordinates, 4 cables).
LogSample sample(long k) {
  LogSample s;
  s.time = 1e-3 * static_cast<double>(k);
  s.pose = Pose::Constant(2, 0.3);
  s.reference = Pose::Constant(2, 0.31);
  s.tension = CableVector::Constant(4, 20.0);
  s.tension_cmd = CableVector::Constant(4, 21.0);
  return s;
}

// The real-time side: one sample() call, every sample kept, a writer draining behind.
void BM_LogSamplePush(benchmark::State& state) {
  BenchDb db("cablekit_bench_log_push");
  SqliteStore store(db.path);
  const long session = store.beginSession(0, "sophia3");
  SessionWriterOptions o;
  o.sample_rate = o.control_rate;
  SessionWriter w(store, session, o);
  const LogSample s = sample(1);
  for (auto _ : state) benchmark::DoNotOptimize(w.sample(s));
  w.finish(SessionState::Completed);
  const SessionWriterCounters c = w.counters();
  state.counters["dropped_share"] = c.pushed ? static_cast<double>(c.dropped) / c.pushed : 0.0;
}
BENCHMARK(BM_LogSamplePush);

// The store alone: one transaction of `batch` samples (the writer's batch at 1 kHz and 50 ms).
void BM_LogAppendBatch(benchmark::State& state) {
  BenchDb db("cablekit_bench_log_append");
  SqliteStore store(db.path);
  const long session = store.beginSession(0, "sophia3");
  std::vector<LogSample> batch;
  for (long k = 0; k < state.range(0); ++k) batch.push_back(sample(k));
  for (auto _ : state) store.append(session, batch, {});
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_LogAppendBatch)->Arg(1)->Arg(50)->Arg(1000)->Unit(benchmark::kMillisecond);

// A producer paced at 1 kHz for 2 s with every cycle kept: samples written per second, dropped.
void BM_LogFullRate1kHz(benchmark::State& state) {
  for (auto _ : state) {
    BenchDb db("cablekit_bench_log_rate");
    SqliteStore store(db.path);
    const long session = store.beginSession(0, "sophia3");
    SessionWriterOptions o;
    o.sample_rate = o.control_rate = 1000;
    SessionWriter w(store, session, o);
    const auto t0 = std::chrono::steady_clock::now();
    auto next = t0;
    for (long k = 0; k < 2000; ++k) {
      w.sample(sample(k));
      next += std::chrono::microseconds(1000);
      std::this_thread::sleep_until(next);
    }
    w.finish(SessionState::Completed);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const SessionWriterCounters c = w.counters();
    state.counters["written_per_s"] = static_cast<double>(c.written) / wall;
    state.counters["dropped"] = static_cast<double>(c.dropped);
    state.counters["commits"] = static_cast<double>(c.commits);
  }
}
BENCHMARK(BM_LogFullRate1kHz)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace cablekit
