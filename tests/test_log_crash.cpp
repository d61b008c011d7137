// Crash safety of the session log (docs/log.md "Durability"): a child process runs a session at
// 1 kHz and reports through a pipe what each commit made durable; the parent kills it with
// SIGKILL mid-session, reopens the file and finds every committed row, the session interrupted.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "cablekit/log/writer.hpp"
#include "test_log_support.hpp"

namespace cablekit {
namespace {

using test::LogScratch;
using test::numberedSample;

/// What the child reports: its session, then after each commit the rows committed so far.
struct Report {
  long session = 0, samples = 0, events = 0;
};

bool writeAll(int fd, const Report& r) {
  return ::write(fd, &r, sizeof r) == static_cast<ssize_t>(sizeof r);
}

/// The child: a session at 1 kHz (every sample kept, an event every 100 cycles) for up to 20 s.
[[noreturn]] void child(const std::string& db, int fd) {
  try {
    SqliteStore store(db);
    Report r;
    r.session = store.beginSession(0, "sophia3");
    if (!writeAll(fd, r)) ::_exit(2);
    SessionWriterOptions o;
    o.sample_rate = o.control_rate = 1000;
    o.on_commit = [&](long samples, long events) {
      r.samples = samples;
      r.events = events;
      if (!writeAll(fd, r)) ::_exit(3);
    };
    SessionWriter w(store, r.session, o);
    auto next = std::chrono::steady_clock::now();
    for (long k = 0; k < 20000; ++k) {
      w.sample(numberedSample(k));
      if (k % 100 == 0) {
        LogEvent e;
        e.time = 1e-3 * static_cast<double>(k);
        e.set("runtime", "tick");
        w.event(e);
      }
      next += std::chrono::microseconds(1000);
      std::this_thread::sleep_until(next);
    }
    w.finish(SessionState::Completed);
  } catch (...) {
    ::_exit(4);
  }
  ::_exit(0);
}

TEST(LogCrash, KillNineKeepsEveryCommittedRow) {
  LogScratch dir("log_crash");
  const std::string db = dir.file("log.db");
  { SqliteStore create(db); }  // the schema exists before the child starts
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    child(db, fds[1]);
  }
  ::close(fds[1]);
  Report last, r;
  int commits = -1;  // the first report is the session alone
  // Kill it after 15 commits (about 0.75 s into the session), in the middle of its work.
  while (commits < 15 && ::read(fds[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r))
    last = r, ++commits;
  ASSERT_EQ(commits, 15) << "the child stopped reporting";
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  // Reports written before the kill are committed too: read them all.
  while (::read(fds[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r)) last = r, ++commits;
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;

  SqliteStore store(db, StoreOpen::Existing);
  EXPECT_EQ(store.interruptedOnOpen(), std::vector<long>{last.session});
  const auto info = store.session(last.session);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->status, SessionState::Interrupted);
  const auto samples = store.samples(last.session);
  long ticks = 0;
  for (const LogEvent& e : store.events(last.session)) ticks += e.message() == "tick";
  EXPECT_GE(static_cast<long>(samples.size()), last.samples);
  EXPECT_GE(ticks, last.events);
  EXPECT_GT(last.samples, 0);
  // Every committed sample is there and intact: sample k is numberedSample(k).
  for (long k = 0; k < static_cast<long>(samples.size()); ++k) {
    const LogSample want = numberedSample(k);
    ASSERT_EQ(samples[static_cast<size_t>(k)].tension, want.tension) << k;
    ASSERT_EQ(samples[static_cast<size_t>(k)].pose, want.pose) << k;
  }
  std::printf("kill -9 after %d commits: committed %ld samples, %ld events; found %zu, %ld\n",
              commits, last.samples, last.events, samples.size(), ticks);
  // Opening again finds nothing more to mark.
  SqliteStore again(db, StoreOpen::Existing);
  EXPECT_TRUE(again.interruptedOnOpen().empty());
}

}  // namespace
}  // namespace cablekit
