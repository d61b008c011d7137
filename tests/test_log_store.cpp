// The SQLite session log (docs/log.md): round trips, the BLOB layout read byte by byte, the
// version-1 migration, and the files it must refuse.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "cablekit/error.hpp"
#include "cablekit/log/store.hpp"
#include "test_log_support.hpp"

namespace cablekit {
namespace {

using test::LogScratch;
using test::numberedSample;

/// Runs SQL on a raw connection (the tests' own, independent of SqliteStore).
void rawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  EXPECT_EQ(rc, SQLITE_OK) << (err ? err : "") << "\n" << sql;
  sqlite3_free(err);
  sqlite3_close(db);
}

/// The first column of the first row of a query, as text.
std::string rawQuery(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) == SQLITE_OK &&
      sqlite3_step(s) == SQLITE_ROW) {
    if (sqlite3_column_type(s, 0) == SQLITE_BLOB) {
      const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(s, 0));
      out.assign(reinterpret_cast<const char*>(p), static_cast<size_t>(sqlite3_column_bytes(s, 0)));
    } else if (const auto* t = sqlite3_column_text(s, 0)) {
      out = reinterpret_cast<const char*>(t);
    }
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

/// The message of the Error that opening `path` throws ("" when it opens).
std::string openError(const std::string& path, StoreOpen mode = StoreOpen::Existing) {
  try {
    SqliteStore s(path, mode);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(LogStore, RoundTripsEveryTable) {
  LogScratch dir("log_roundtrip");
  const std::string db = dir.file("log.db");
  long session = 0;
  {
    SqliteStore store(db);
    EXPECT_EQ(store.openedVersion(), 0);
    const long ann = store.addPatient("Ann");
    EXPECT_THROW(store.addPatient("Ann"), Error);
    Prescription p;
    p.patient = ann;
    p.exercise = "polygon_sophia3";
    p.controller = "tunnel";
    p.mode = "assist-as-needed";
    p.assist_level = 0.4;
    p.workspace = "x 0.1..0.5 m";
    p.repetitions = 5;
    p.duration = 120;
    const long pid = store.addPrescription(p);
    Prescription bad = p;
    bad.patient = 99;
    EXPECT_THROW(store.addPrescription(bad), Error);
    session = store.beginSession(pid, "sophia3");
    std::vector<LogSample> samples;
    for (long k = 0; k < 50; ++k) samples.push_back(numberedSample(k));
    LogEvent e;
    e.time = 0.25;
    e.kind = LogEventKind::Command;
    e.set("therapist", "enable");
    store.append(session, samples, std::span<const LogEvent>(&e, 1));
    store.addMeasure(session, {"movement_time", 2.5, "s"});
    store.endSession(session, SessionState::Completed);
  }
  SqliteStore store(db, StoreOpen::Existing);
  EXPECT_EQ(store.openedVersion(), SqliteStore::kSchemaVersion);
  const auto info = store.session(session);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->patient_name, "Ann");
  EXPECT_EQ(info->robot, "sophia3");
  EXPECT_EQ(info->status, SessionState::Completed);
  EXPECT_FALSE(info->ended.empty());
  EXPECT_EQ(info->samples, 50);
  const Prescription p = store.prescription(info->prescription);
  EXPECT_EQ(p.exercise, "polygon_sophia3");
  EXPECT_DOUBLE_EQ(p.assist_level, 0.4);
  EXPECT_EQ(p.repetitions, 5);
  EXPECT_DOUBLE_EQ(p.sample_rate, 100.0);  // the default
  const auto samples = store.samples(session);
  ASSERT_EQ(samples.size(), 50u);
  for (long k = 0; k < 50; ++k) {
    const LogSample want = numberedSample(k);
    const LogSample& got = samples[static_cast<size_t>(k)];
    EXPECT_EQ(got.time, want.time);
    EXPECT_EQ(got.state, want.state);
    EXPECT_EQ(got.pose, want.pose);
    EXPECT_EQ(got.reference, want.reference);
    EXPECT_EQ(got.tension, want.tension);
    EXPECT_EQ(got.tension_cmd, want.tension_cmd);
    EXPECT_EQ(got.force.size(), 0);
  }
  const auto events = store.events(session);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].sourceText(), "therapist");
  EXPECT_EQ(events[0].message(), "enable");
  const auto m = store.measures(session);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].name, "movement_time");
  EXPECT_EQ(m[0].unit, "s");
  EXPECT_FALSE(store.session(session + 1));
}

TEST(LogStore, BlobsAreLittleEndianDoubles) {
  LogScratch dir("log_blob");
  const std::string db = dir.file("log.db");
  {
    SqliteStore store(db);
    const long s = store.beginSession(0, "cube2");
    LogSample x;
    x.tension = CableVector(3);
    x.tension << 1.0, -2.5, 1e-300;
    store.append(s, std::span<const LogSample>(&x, 1), {});
  }
  const std::string blob = rawQuery(db, "SELECT tension FROM samples");
  ASSERT_EQ(blob.size(), 24u);
  // IEEE 754 binary64, least significant byte first, built from the bytes by hand.
  const double want[3] = {1.0, -2.5, 1e-300};
  for (int k = 0; k < 3; ++k) {
    std::uint64_t bits = 0;
    for (int b = 7; b >= 0; --b)
      bits = (bits << 8) | static_cast<unsigned char>(blob[static_cast<size_t>(8 * k + b)]);
    EXPECT_EQ(std::bit_cast<double>(bits), want[k]) << k;
  }
  EXPECT_EQ(static_cast<unsigned char>(blob[7]), 0x3fu);  // 1.0 = 0x3ff0000000000000
  EXPECT_EQ(static_cast<unsigned char>(blob[6]), 0xf0u);
  EXPECT_EQ(rawQuery(db, "PRAGMA journal_mode"), "wal");
}

// A version-1 file as the first schema wrote it (docs/log.md), built here by hand.
const char* kVersion1 =
    "PRAGMA application_id=1128418375;"
    "CREATE TABLE patients(id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,"
    " created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')));"
    "CREATE TABLE prescriptions(id INTEGER PRIMARY KEY, patient INTEGER NOT NULL,"
    " exercise TEXT NOT NULL, controller TEXT NOT NULL, mode TEXT NOT NULL DEFAULT '',"
    " assist_level REAL NOT NULL DEFAULT 0, workspace TEXT NOT NULL DEFAULT '',"
    " repetitions INTEGER NOT NULL DEFAULT 1, duration REAL NOT NULL DEFAULT 0,"
    " sample_rate REAL NOT NULL DEFAULT 100);"
    "CREATE TABLE sessions(id INTEGER PRIMARY KEY, prescription INTEGER, robot TEXT NOT NULL,"
    " started TEXT NOT NULL, ended TEXT, status TEXT NOT NULL);"
    "CREATE TABLE events(id INTEGER PRIMARY KEY, session INTEGER NOT NULL, t REAL NOT NULL,"
    " kind TEXT NOT NULL, source TEXT NOT NULL, text TEXT NOT NULL);"
    "CREATE TABLE measures(session INTEGER NOT NULL, name TEXT NOT NULL, value REAL NOT NULL,"
    " unit TEXT NOT NULL, PRIMARY KEY(session, name));"
    "CREATE TABLE samples(session INTEGER NOT NULL, seq INTEGER NOT NULL, t REAL NOT NULL,"
    " state INTEGER NOT NULL, pose BLOB NOT NULL, reference BLOB NOT NULL, tension BLOB NOT NULL,"
    " tension_cmd BLOB NOT NULL, force BLOB NOT NULL, PRIMARY KEY(session, seq)) WITHOUT ROWID;"
    "INSERT INTO patients(name) VALUES('Bob');"
    "INSERT INTO prescriptions(patient, exercise, controller) VALUES(1, 'figure8', 'joint');"
    "INSERT INTO sessions(prescription, robot, started, ended, status)"
    " VALUES(1, 'cube2', '2026-01-01T10:00:00Z', '2026-01-01T10:05:00Z', 'completed');"
    "INSERT INTO sessions(prescription, robot, started, status)"
    " VALUES(1, 'cube2', '2026-01-02T10:00:00Z', 'running');"
    "INSERT INTO events(session, t, kind, source, text) VALUES(1, 0.5, 'command', 'script',"
    " 'enable');"
    "PRAGMA user_version=1;";

TEST(LogStore, MigratesAVersion1File) {
  static_assert(0x43424c47 == 1128418375);
  LogScratch dir("log_v1");
  const std::string db = dir.file("v1.db");
  rawExec(db, kVersion1);
  ASSERT_EQ(rawQuery(db, "PRAGMA user_version"), "1");
  {
    SqliteStore store(db, StoreOpen::Existing);
    EXPECT_EQ(store.openedVersion(), 1);
    const auto all = store.sessions();
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].status, SessionState::Completed);
    EXPECT_EQ(all[0].patient_name, "Bob");
    EXPECT_EQ(all[0].events, 1);
    // The running session of a version-1 file has no owner: interrupted.
    EXPECT_EQ(all[1].status, SessionState::Interrupted);
    EXPECT_EQ(store.interruptedOnOpen(), std::vector<long>{2});
    // The migrated file takes new sessions with their owner.
    const long s = store.beginSession(1, "cube2");
    EXPECT_EQ(s, 3);
  }
  EXPECT_EQ(rawQuery(db, "PRAGMA user_version"), std::to_string(SqliteStore::kSchemaVersion));
  EXPECT_EQ(rawQuery(db, "SELECT pid FROM sessions WHERE id=3"), std::to_string(::getpid()));
  EXPECT_EQ(rawQuery(db, "SELECT COUNT(*) FROM sessions WHERE pid IS NULL"), "2");
}

TEST(LogStore, RefusesWhatIsNotItsLog) {
  LogScratch dir("log_refuse");
  // Missing, with Existing.
  const std::string missing = dir.file("missing.db");
  EXPECT_NE(openError(missing).find("missing.db: no such session log"), std::string::npos)
      << openError(missing);
  EXPECT_FALSE(std::filesystem::exists(missing));
  // A text file.
  const std::string text = dir.file("notes.db");
  std::ofstream(text) << "these are not the droids you are looking for, at all, not at all\n";
  EXPECT_NE(openError(text).find("notes.db: not a cablekit session log (not an SQLite database)"),
            std::string::npos)
      << openError(text);
  // Another program's SQLite database.
  const std::string other = dir.file("other.db");
  rawExec(other, "CREATE TABLE t(x); INSERT INTO t VALUES(1);");
  EXPECT_NE(openError(other).find("other.db: not a cablekit session log (an SQLite database with "
                                  "application_id 0"),
            std::string::npos)
      << openError(other);
  // A newer schema.
  const std::string newer = dir.file("newer.db");
  { SqliteStore s(newer); }
  rawExec(newer, "PRAGMA user_version=99;");
  EXPECT_NE(openError(newer).find("newer.db: schema version 99 is newer than this build's (2)"),
            std::string::npos)
      << openError(newer);
  // A directory.
  EXPECT_NE(openError(dir.dir.string()).find("is a directory"), std::string::npos);
}

}  // namespace
}  // namespace cablekit
