// The session log's writer thread (docs/log.md "Writer").
#include "cablekit/log/writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "cablekit/error.hpp"

namespace cablekit {

SessionWriter::SessionWriter(SessionStore& store, long session, SessionWriterOptions options)
    : store_(store), session_(session), opt_(std::move(options)) {
  if (!(opt_.control_rate > 0) || !(opt_.sample_rate > 0) || !(opt_.commit_interval > 0) ||
      !(opt_.finish_retry >= 0))
    throw Error(fmt::format(
        "session writer: control_rate {} Hz, sample_rate {} Hz and commit_interval {} s must be "
        "> 0, finish_retry {} s >= 0",
        opt_.control_rate, opt_.sample_rate, opt_.commit_interval, opt_.finish_retry));
  every_ = std::max(1L, std::lround(opt_.control_rate / opt_.sample_rate));
  samples_ = std::make_unique<SpscQueue<LogSample, kSampleSlots>>();
  events_ = std::make_unique<SpscQueue<LogEvent, kEventSlots>>();
  batch_.reserve(kSampleSlots);
  event_batch_.reserve(kEventSlots);
  thread_ = std::thread([this] { run(); });
}

SessionWriter::~SessionWriter() {
  if (finished_) return;
  try {
    finish(SessionState::Interrupted);
  } catch (const Error&) {
    stop();  // the store failed: nothing more to save
  }
}

bool SessionWriter::sample(const LogSample& s) noexcept {
  offered_.fetch_add(1, std::memory_order_relaxed);
  if (phase_++ % every_ != 0) return true;
  pushed_.fetch_add(1, std::memory_order_relaxed);
  if (samples_->push(s)) return true;
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool SessionWriter::event(const LogEvent& e) noexcept {
  if (events_->push(e)) return true;
  events_lost_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool SessionWriter::drain() {
  // Events first: their queue never waits behind samples. A batch the store refused is still in
  // batch_ and event_batch_; what arrived since joins it, up to the queues' sizes.
  LogEvent e;
  while (event_batch_.size() < kEventSlots && events_->pop(e)) event_batch_.push_back(e);
  LogSample s;
  while (batch_.size() < kSampleSlots && samples_->pop(s)) batch_.push_back(s);
  if (batch_.empty() && event_batch_.empty()) return true;
  try {
    store_.append(session_, batch_, event_batch_);
  } catch (const Error& x) {  // the store rolled the transaction back: try it again later
    failed_commits_.fetch_add(1);
    std::lock_guard lock(wake_mutex_);
    last_error_ = x.what();
    return false;
  }
  if (!batch_.empty()) last_time_ = std::max(last_time_, batch_.back().time);
  if (!event_batch_.empty()) last_time_ = std::max(last_time_, event_batch_.back().time);
  written_.fetch_add(static_cast<long>(batch_.size()));
  events_written_.fetch_add(static_cast<long>(event_batch_.size()));
  commits_.fetch_add(1);
  batch_.clear();
  event_batch_.clear();
  if (opt_.on_commit) opt_.on_commit(written_.load(), events_written_.load());
  return true;
}

void SessionWriter::run() {
  const auto interval = std::chrono::duration<double>(opt_.commit_interval);
  try {
    for (;;) {
      {
        std::unique_lock lock(wake_mutex_);
        wake_.wait_for(lock, interval, [this] { return stop_.load(); });
      }
      if (!stop_.load()) {
        drain();
        continue;
      }
      // Stopping: commit what is queued, retrying a refusing store for finish_retry seconds.
      const auto give_up = std::chrono::steady_clock::now() +
                           std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(opt_.finish_retry));
      for (;;) {
        const bool ok = drain();
        if (ok && samples_->empty() && events_->empty()) return;
        if (ok) continue;
        if (std::chrono::steady_clock::now() >= give_up) {
          std::lock_guard lock(wake_mutex_);
          error_ = fmt::format(
              "{} (still failing after {} s; at least {} samples and {} events not written)",
              last_error_, opt_.finish_retry, batch_.size(), event_batch_.size());
          return;
        }
        std::this_thread::sleep_for(interval);
      }
    }
  } catch (const std::exception& x) {
    std::lock_guard lock(wake_mutex_);
    error_ = x.what();
  }
}

void SessionWriter::stop() {
  {
    std::lock_guard lock(wake_mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void SessionWriter::finish(SessionState status) {
  if (finished_) return;
  finished_ = true;
  stop();
  if (!error_.empty()) throw Error(fmt::format("session log: writing failed: {}", error_));
  const SessionWriterCounters c = counters();
  store_.addMeasure(session_, {"samples_written", static_cast<double>(c.written), "samples"});
  store_.addMeasure(session_, {"samples_dropped", static_cast<double>(c.dropped), "samples"});
  if (c.dropped > 0 || c.events_lost > 0) {
    LogEvent e;
    e.time = last_time_;  // at the end of what was written
    e.kind = LogEventKind::Info;
    e.set("log", fmt::format("{} of {} samples dropped (queue full){}", c.dropped, c.pushed,
                             c.events_lost ? fmt::format(", {} events lost", c.events_lost)
                                           : std::string()));
    store_.append(session_, {}, std::span<const LogEvent>(&e, 1));
  }
  store_.endSession(session_, status);
}

SessionWriterCounters SessionWriter::counters() const noexcept {
  SessionWriterCounters c;
  c.offered = offered_.load();
  c.pushed = pushed_.load();
  c.dropped = dropped_.load();
  c.written = written_.load();
  c.events = events_written_.load();
  c.events_lost = events_lost_.load();
  c.commits = commits_.load();
  c.failed_commits = failed_commits_.load();
  return c;
}

LogEvent toLogEvent(const RuntimeEvent& e, const char* commander) noexcept {
  LogEvent out;
  out.time = e.time;
  std::array<char, 160> text{};
  const char* source = "runtime";
  switch (e.kind) {
    case RuntimeEvent::Kind::Transition:
      out.kind = LogEventKind::StateChange;
      std::snprintf(text.data(), text.size(), "%s -> %s (%s)", toString(e.from), toString(e.to),
                    e.cause);
      break;
    case RuntimeEvent::Kind::Fault:
      out.kind = LogEventKind::Fault;
      if (e.fault.cable >= 0)
        std::snprintf(text.data(), text.size(), "%s (cable or drive %d): %.6g against %.6g",
                      toString(e.fault.kind), e.fault.cable + 1, e.fault.value, e.fault.threshold);
      else
        std::snprintf(text.data(), text.size(), "%s: %.6g against %.6g", toString(e.fault.kind),
                      e.fault.value, e.fault.threshold);
      break;
    case RuntimeEvent::Kind::Command:
      out.kind = LogEventKind::Command;
      source = commander;
      std::snprintf(text.data(), text.size(), "%s (id %d): %s%s%s", toString(e.command),
                    e.command_id, toString(e.outcome), *e.cause ? ": " : "", e.cause);
      break;
    case RuntimeEvent::Kind::Info:
      out.kind = LogEventKind::Info;
      if (e.task >= 0)
        std::snprintf(text.data(), text.size(), "%s (task %d)", e.cause, e.task + 1);
      else
        std::snprintf(text.data(), text.size(), "%s", e.cause);
      break;
  }
  out.set(source, text.data());
  return out;
}

LogSample toLogSample(const Runtime& rt) noexcept {
  const RuntimeRow& r = rt.row();
  LogSample s;
  s.time = r.time;
  s.state = static_cast<int>(r.state);
  s.pose = r.estimate;
  s.reference = rt.controller().reference();
  s.tension = r.measured;
  s.tension_cmd = r.commanded;
  s.force.resize(0);
  return s;
}

}  // namespace cablekit
