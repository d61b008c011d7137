// The session log's writer (docs/log.md "Writer"): the real-time thread hands samples and events
// to bounded lock-free queues (session/spsc_queue.hpp) and never waits; a writer thread drains
// them into the store in batched transactions. A full sample queue drops the sample (counted);
// events have a queue of their own, drained first, so samples never take their room.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cablekit/device/runtime.hpp"
#include "cablekit/log/store.hpp"
#include "cablekit/session/spsc_queue.hpp"

namespace cablekit {

/// Options of a SessionWriter.
struct SessionWriterOptions {
  double control_rate = 1000.0;   ///< Rate of the calls to sample() (Hz).
  double sample_rate = 100.0;     ///< Rate of the samples kept (Hz); every round(control/sample)th.
  double commit_interval = 0.05;  ///< Time between the writer's transactions (s).
  /// How long finish() goes on retrying a store that fails before it gives up (s). During the
  /// session a failed batch is kept and retried at every interval, however long the store fails.
  double finish_retry = 5.0;
  /// Called on the writer thread after each commit with the samples and events committed so far.
  std::function<void(long samples, long events)> on_commit;
};

/// What a writer counted (totals since it started).
struct SessionWriterCounters {
  long offered = 0;      ///< sample() calls.
  long pushed = 0;       ///< Samples kept by the decimation and handed to the queue.
  long dropped = 0;      ///< Of those, dropped because the queue was full.
  long written = 0;      ///< Samples committed.
  long events = 0;       ///< Events committed.
  long events_lost = 0;  ///< Events whose queue was full (0 unless the store stalls for seconds).
  long commits = 0;      ///< Transactions.
  long failed_commits = 0;  ///< Transactions the store refused (busy, I/O, a full disk); retried.
};

/// Samples and events of one session on their way to a store; starts its thread on construction.
/// sample() is called from one thread (the control loop), event() from one thread (it may be
/// another); each queue has one producer. A batch the store refuses is kept and committed again
/// (the store's transaction is all or nothing), so a store that recovers loses nothing.
class SessionWriter {
 public:
  static constexpr std::size_t kSampleSlots = 8192;  ///< Sample queue (8 s at 1 kHz).
  static constexpr std::size_t kEventSlots = 4096;   ///< Event queue.

  /// The store must outlive the writer; the session must have begun. Throws cablekit::Error on
  /// invalid rates.
  SessionWriter(SessionStore& store, long session, SessionWriterOptions options = {});
  /// Finishes as interrupted when finish() was not called.
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  /// Offers one control cycle's sample; kept every round(control_rate / sample_rate) calls.
  /// False when kept but dropped (queue full). Real-time: never blocks nor allocates.
  bool sample(const LogSample& s) noexcept;
  /// Queues an event; false only when the event queue is full (counted). Real-time.
  bool event(const LogEvent& e) noexcept;
  /// Stops the thread after committing everything queued, adds the measures samples_written and
  /// samples_dropped (and an event when samples were dropped) and ends the session with `status`.
  /// Throws cablekit::Error naming the store's last failure and what was not written when the
  /// store still fails after finish_retry seconds.
  void finish(SessionState status);
  /// A snapshot of the counters.
  SessionWriterCounters counters() const noexcept;
  long session() const noexcept { return session_; }

 private:
  void run();
  bool drain();  // false when the store refused the batch (kept for the next try)
  void stop();

  SessionStore& store_;
  long session_;
  SessionWriterOptions opt_;
  long every_ = 1, phase_ = 0;
  std::unique_ptr<SpscQueue<LogSample, kSampleSlots>> samples_;
  std::unique_ptr<SpscQueue<LogEvent, kEventSlots>> events_;
  std::vector<LogSample> batch_;
  std::vector<LogEvent> event_batch_;
  std::atomic<long> offered_{0}, pushed_{0}, dropped_{0}, written_{0}, events_written_{0},
      events_lost_{0}, commits_{0}, failed_commits_{0};
  std::atomic<bool> stop_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::thread thread_;
  bool finished_ = false;
  std::string error_;       // the writer thread's failure, rethrown by finish()
  std::string last_error_;  // the store's last refusal (under wake_mutex_)
  double last_time_ = 0;    // the newest time committed (writer thread; read after the join)
};

/// The log event of a runtime event (transitions and faults from "runtime", commands' outcomes
/// from `commander`). Real-time.
LogEvent toLogEvent(const RuntimeEvent& e, const char* commander = "script") noexcept;
/// The log sample of the runtime's last cycle. Real-time.
LogSample toLogSample(const Runtime& rt) noexcept;

}  // namespace cablekit
