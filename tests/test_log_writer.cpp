// The session log's writer (docs/log.md "Writer"): at the full control rate the counts add up
// (written + dropped == pushed) and every event is kept; a stalled store drops samples, never
// events; the prescription's rate keeps every n-th sample.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "cablekit/error.hpp"
#include "cablekit/log/writer.hpp"
#include "test_log_support.hpp"

namespace cablekit {
namespace {

using test::LogScratch;
using test::numberedSample;

/// A store whose appends take `delay` (a disk that stalls) and refuse the first `refusals`
/// (a full disk, a lock held elsewhere: the store's error, nothing written), forwarding to another.
class SlowStore final : public SessionStore {
 public:
  SlowStore(SessionStore& s, std::chrono::milliseconds delay, long refusals = 0)
      : s_(s), delay_(delay), refusals_(refusals) {}
  long addPatient(const std::string& n) override { return s_.addPatient(n); }
  std::optional<Patient> findPatient(const std::string& n) override { return s_.findPatient(n); }
  std::vector<Patient> patients() override { return s_.patients(); }
  long addPrescription(const Prescription& p) override { return s_.addPrescription(p); }
  Prescription prescription(long id) override { return s_.prescription(id); }
  std::vector<Prescription> prescriptions(long p) override { return s_.prescriptions(p); }
  long beginSession(long p, const std::string& r) override { return s_.beginSession(p, r); }
  void endSession(long s, SessionState st) override { s_.endSession(s, st); }
  void append(long s, std::span<const LogSample> x, std::span<const LogEvent> e) override {
    std::this_thread::sleep_for(delay_);
    if (refused_ < refusals_) {
      ++refused_;
      throw Error("log.db: database or disk is full");
    }
    s_.append(s, x, e);
  }
  void addMeasure(long s, const LogMeasure& m) override { s_.addMeasure(s, m); }
  std::vector<SessionInfo> sessions() override { return s_.sessions(); }
  std::optional<SessionInfo> session(long id) override { return s_.session(id); }
  std::vector<LogEvent> events(long s) override { return s_.events(s); }
  std::vector<LogMeasure> measures(long s) override { return s_.measures(s); }
  std::vector<LogSample> samples(long s) override { return s_.samples(s); }

 private:
  SessionStore& s_;
  std::chrono::milliseconds delay_;
  long refusals_, refused_ = 0;
};

/// The numbered events the producers queue: "event k".
LogEvent numberedEvent(long k) {
  LogEvent e;
  e.time = 1e-3 * static_cast<double>(k);
  e.kind = LogEventKind::StateChange;
  e.set("runtime", fmt::format("event {}", k));
  return e;
}

/// The measure of that name (NaN when absent).
double measure(SessionStore& s, long session, const std::string& name) {
  for (const LogMeasure& m : s.measures(session))
    if (m.name == name) return m.value;
  return std::nan("");
}

/// Checks that the session holds exactly events 0, every, 2 every, ... < n (source runtime).
void expectNumberedEvents(SessionStore& s, long session, long n, long every) {
  long k = 0;
  for (const LogEvent& e : s.events(session)) {
    if (e.sourceText() != "runtime") continue;
    EXPECT_EQ(e.message(), fmt::format("event {}", k)) << "event " << k;
    k += every;
  }
  EXPECT_EQ(k, n) << "events kept up to";
}

TEST(LogWriter, FullControlRateCountsAddUp) {
  LogScratch dir("log_writer_rate");
  SqliteStore store(dir.file("log.db"));
  const long session = store.beginSession(0, "sophia3");
  SessionWriterOptions o;
  o.control_rate = 1000;
  o.sample_rate = 1000;  // the full control rate
  SessionWriter w(store, session, o);
  const long cycles = 2000;  // 2 s at 1 kHz, paced by the clock as the control loop is
  std::thread producer([&] {
    auto next = std::chrono::steady_clock::now();
    for (long k = 0; k < cycles; ++k) {
      w.sample(numberedSample(k));
      if (k % 100 == 0) w.event(numberedEvent(k));
      next += std::chrono::microseconds(1000);
      std::this_thread::sleep_until(next);
    }
  });
  producer.join();
  w.finish(SessionState::Completed);
  const SessionWriterCounters c = w.counters();
  EXPECT_EQ(c.offered, cycles);
  EXPECT_EQ(c.pushed, cycles);
  EXPECT_EQ(c.written + c.dropped, c.pushed);
  EXPECT_EQ(c.events_lost, 0);
  const auto rows = store.samples(session);
  EXPECT_EQ(static_cast<long>(rows.size()), c.written);
  for (size_t k = 1; k < rows.size(); ++k) ASSERT_GT(rows[k].time, rows[k - 1].time) << k;
  expectNumberedEvents(store, session, cycles, 100);
  EXPECT_EQ(measure(store, session, "samples_written"), static_cast<double>(c.written));
  EXPECT_EQ(measure(store, session, "samples_dropped"), static_cast<double>(c.dropped));
  EXPECT_EQ(store.session(session)->status, SessionState::Completed);
  std::printf("1 kHz for 2 s: %ld pushed, %ld written, %ld dropped, %ld commits\n", c.pushed,
              c.written, c.dropped, c.commits);
}

TEST(LogWriter, StalledStoreDropsSamplesNeverEvents) {
  LogScratch dir("log_writer_stall");
  SqliteStore disk(dir.file("log.db"));
  SlowStore store(disk, std::chrono::milliseconds(300));
  const long session = store.beginSession(0, "cube2");
  SessionWriter w(store, session);
  const long n = 30 * static_cast<long>(SessionWriter::kSampleSlots);  // 3 times the queue kept
  long refused = 0;
  for (long k = 0; k < n; ++k) {  // far faster than the store takes them
    if (!w.sample(numberedSample(k))) ++refused;
    if (k % 500 == 0) {
      EXPECT_TRUE(w.event(numberedEvent(k)));
    }
  }
  w.finish(SessionState::Completed);
  const SessionWriterCounters c = w.counters();
  EXPECT_EQ(c.pushed, n / 10);  // the default 100 Hz of 1 kHz
  EXPECT_GT(c.dropped, 0);
  EXPECT_EQ(c.dropped, refused);
  EXPECT_EQ(c.written + c.dropped, c.pushed);
  EXPECT_EQ(static_cast<long>(disk.samples(session).size()), c.written);
  expectNumberedEvents(disk, session, (n + 499) / 500 * 500, 500);
  EXPECT_EQ(measure(disk, session, "samples_dropped"), static_cast<double>(c.dropped));
  bool reported = false;
  double last = 0;  // the newest time written before the note
  for (const LogSample& x : disk.samples(session)) last = std::max(last, x.time);
  for (const LogEvent& e : disk.events(session)) {
    if (e.sourceText() != "log") {
      last = std::max(last, e.time);
      continue;
    }
    const bool note = e.message().find(fmt::format("{} of {} samples dropped", c.dropped,
                                                   c.pushed)) != std::string_view::npos;
    reported |= note;
    if (note) {
      EXPECT_EQ(e.time, last) << "the note is dated at the end of what was written";
    }
  }
  EXPECT_TRUE(reported);
}

TEST(LogWriter, ARefusedBatchIsCommittedWhenTheStoreRecovers) {
  LogScratch dir("log_writer_refused");
  SqliteStore disk(dir.file("log.db"));
  SlowStore store(disk, std::chrono::milliseconds(0), 6);  // six refusals, then it takes them
  const long session = store.beginSession(0, "cube2");
  SessionWriterOptions o;
  o.sample_rate = 1000;  // every sample
  o.commit_interval = 0.01;
  SessionWriter w(store, session, o);
  const long n = 3000;
  for (long k = 0; k < n; ++k) {
    w.sample(numberedSample(k));
    if (k % 100 == 0) w.event(numberedEvent(k));
    if (k % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // over refusals
  }
  w.finish(SessionState::Completed);
  const SessionWriterCounters c = w.counters();
  EXPECT_EQ(c.failed_commits, 6);
  EXPECT_EQ(c.dropped, 0);
  EXPECT_EQ(c.written, n);
  const auto rows = disk.samples(session);
  ASSERT_EQ(static_cast<long>(rows.size()), n);  // each once, in order
  for (long k = 0; k < n; ++k) ASSERT_EQ(rows[k].time, numberedSample(k).time) << k;
  expectNumberedEvents(disk, session, n, 100);
  EXPECT_EQ(disk.session(session)->status, SessionState::Completed);
}

TEST(LogWriter, AStoreThatKeepsRefusingFailsTheFinishWithItsReason) {
  LogScratch dir("log_writer_refusing");
  SqliteStore disk(dir.file("log.db"));
  SlowStore store(disk, std::chrono::milliseconds(0), 1L << 40);
  const long session = store.beginSession(0, "cube2");
  SessionWriterOptions o;
  o.commit_interval = 0.01;
  o.finish_retry = 0.2;
  SessionWriter w(store, session, o);
  for (long k = 0; k < 500; ++k) w.sample(numberedSample(k));
  w.event(numberedEvent(0));
  try {
    w.finish(SessionState::Completed);
    ADD_FAILURE() << "finish() returned on a store that refuses every batch";
  } catch (const Error& x) {
    const std::string m = x.what();
    EXPECT_NE(m.find("database or disk is full"), std::string::npos) << m;
    EXPECT_NE(m.find("still failing after 0.2 s"), std::string::npos) << m;
    EXPECT_NE(m.find("50 samples and 1 events not written"), std::string::npos) << m;
  }
  EXPECT_GE(w.counters().failed_commits, 2);
  EXPECT_EQ(w.counters().written, 0);
  o.finish_retry = -1;
  EXPECT_THROW(SessionWriter(store, session, o), Error);
}

TEST(LogWriter, KeepsThePrescriptionsRate) {
  LogScratch dir("log_writer_decimate");
  SqliteStore store(dir.file("log.db"));
  const long session = store.beginSession(0, "cube2");
  SessionWriterOptions o;
  o.control_rate = 1000;
  o.sample_rate = 100;
  SessionWriter w(store, session, o);
  for (long k = 0; k < 1000; ++k) w.sample(numberedSample(k));
  w.finish(SessionState::Completed);
  const auto rows = store.samples(session);
  ASSERT_EQ(rows.size(), 100u);
  for (size_t j = 0; j < rows.size(); ++j)
    EXPECT_EQ(rows[j].time, numberedSample(static_cast<long>(10 * j)).time) << j;
  o.sample_rate = 0;
  EXPECT_THROW(SessionWriter(store, session, o), Error);
}

TEST(LogWriter, UnfinishedWriterEndsInterrupted) {
  LogScratch dir("log_writer_unfinished");
  SqliteStore store(dir.file("log.db"));
  const long session = store.beginSession(0, "cube2");
  {
    SessionWriter w(store, session);
    w.event(numberedEvent(0));
  }
  EXPECT_EQ(store.session(session)->status, SessionState::Interrupted);
  EXPECT_EQ(store.events(session).size(), 1u);
}

}  // namespace
}  // namespace cablekit
