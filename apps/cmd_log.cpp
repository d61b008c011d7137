// cablekit log: the session log's sessions, one session's events and measures, its samples as
// CSV (docs/log.md).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cablekit/error.hpp"
#include "cablekit/log/store.hpp"
#include "cablekit_json/results.hpp"
#include "commands.hpp"

namespace cablekit::cli {
namespace {

using nlohmann::json;

struct LogArgs {
  std::string db;
  std::string session;
  bool json = false;
  bool csv = false;
  std::string out;
};

/// The session named on the command line; throws naming the file and what is there.
SessionInfo findSession(SqliteStore& store, const std::string& text) {
  long id = 0;
  try {
    size_t used = 0;
    id = std::stol(text, &used);
    if (used != text.size() || id <= 0) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw Error(fmt::format("session '{}': expected a session number (cablekit log list --db {})",
                            text, store.path()));
  }
  const auto s = store.session(id);
  if (!s) {
    const auto all = store.sessions();
    throw Error(fmt::format("{}: no session {} ({})", store.path(), id,
                            all.empty()
                                ? std::string("the log holds no session")
                                : fmt::format("sessions {} to {}", all.front().id, all.back().id)));
  }
  return *s;
}

int cmdList(const LogArgs& a) {
  SqliteStore store(a.db, StoreOpen::Existing);
  const auto all = store.sessions();
  if (a.json) {
    json j = json::array();
    for (const SessionInfo& s : all) j.push_back(toJson(s));
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("{:>4}  {:<24}  {:<11}  {:<16}  {:<10}  {:>8}  {:>6}\n", "id", "started", "status",
             "patient", "robot", "samples", "events");
  for (const SessionInfo& s : all)
    fmt::print("{:>4}  {:<24}  {:<11}  {:<16}  {:<10}  {:>8}  {:>6}\n", s.id, s.started,
               toString(s.status), s.patient_name.empty() ? "-" : s.patient_name, s.robot,
               s.samples, s.events);
  if (all.empty()) fmt::print("(no sessions in {})\n", a.db);
  return 0;
}

int cmdShow(const LogArgs& a) {
  SqliteStore store(a.db, StoreOpen::Existing);
  const SessionInfo s = findSession(store, a.session);
  const auto events = store.events(s.id);
  const auto measures = store.measures(s.id);
  std::optional<Prescription> p;
  if (s.prescription) p = store.prescription(s.prescription);
  if (a.json) {
    json j = toJson(s);
    if (p) j["prescription"] = toJson(*p);
    json ev = json::array();
    for (const LogEvent& e : events) ev.push_back(toJson(e));
    j["events"] = ev;
    j["measures"] = measuresJson(measures);
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("session {}: {} on {}, {} (started {}{})\n", s.id,
             s.patient_name.empty() ? "no patient" : s.patient_name, s.robot, toString(s.status),
             s.started, s.ended.empty() ? "" : ", ended " + s.ended);
  if (p)
    fmt::print(
        "prescription {}: {} with the {} controller, mode {}, assist {:.2f}, {} repetitions, "
        "samples at {:g} Hz\n",
        p->id, p->exercise, p->controller, p->mode.empty() ? "-" : p->mode, p->assist_level,
        p->repetitions, p->sample_rate);
  fmt::print("{} samples, {} events\n", s.samples, events.size());
  for (const LogEvent& e : events)
    fmt::print("t={:>9.3f} s  {:<12}  {:<9}  {}\n", e.time, toString(e.kind), e.sourceText(),
               e.message());
  for (const LogMeasure& m : measures) fmt::print("{} = {:.6g} {}\n", m.name, m.value, m.unit);
  return 0;
}

/// CSV columns of a vector: name_1 ... name_n.
void header(std::string& line, const char* name, long n) {
  for (long i = 1; i <= n; ++i) line += fmt::format(",{}_{}", name, i);
}
template <class V>
void values(std::string& line, const V& v, long n) {
  for (long i = 0; i < n; ++i) line += i < v.size() ? fmt::format(",{:.9g}", v[i]) : ",";
}

int cmdExport(const LogArgs& a) {
  if (!a.csv) throw Error("log export: give the format: --csv (the only one so far)");
  SqliteStore store(a.db, StoreOpen::Existing);
  const SessionInfo s = findSession(store, a.session);
  const auto samples = store.samples(s.id);
  // Widths: the widest of the session's samples (a vector may be empty in some rows).
  long np = 0, nr = 0, nf = 0, nc = 0, nw = 0;
  for (const LogSample& x : samples) {
    np = std::max<long>(np, x.pose.size());
    nr = std::max<long>(nr, x.reference.size());
    nf = std::max<long>(nf, x.tension.size());
    nc = std::max<long>(nc, x.tension_cmd.size());
    nw = std::max<long>(nw, x.force.size());
  }
  std::ofstream file;
  std::ostream* out = &std::cout;
  if (!a.out.empty()) {
    file.open(a.out);
    if (!file) throw Error(fmt::format("--out {}: cannot write the file", a.out));
    out = &file;
  }
  std::string line = "t,state";
  header(line, "pose", np);
  header(line, "reference", nr);
  header(line, "tension", nf);
  header(line, "tension_cmd", nc);
  header(line, "force", nw);
  *out << line << '\n';
  for (const LogSample& x : samples) {
    line = fmt::format("{:.9g},{}", x.time, x.state);
    values(line, x.pose, np);
    values(line, x.reference, nr);
    values(line, x.tension, nf);
    values(line, x.tension_cmd, nc);
    values(line, x.force, nw);
    *out << line << '\n';
  }
  out->flush();
  if (!*out) throw Error(fmt::format("--out {}: writing failed", a.out.empty() ? "-" : a.out));
  if (!a.out.empty())
    std::cerr << fmt::format("wrote {} samples of session {} to {}\n", samples.size(), s.id, a.out);
  return 0;
}

}  // namespace

void addLogCommands(CLI::App& app, int& rc) {
  auto a = std::make_shared<LogArgs>();
  CLI::App* log =
      app.add_subcommand("log", "the session log: sessions, events, samples (docs/log.md)");
  log->require_subcommand(1);
  auto db = [&](CLI::App* c) {
    c->add_option("--db", a->db, "the session log (SQLite file)")->required();
  };
  CLI::App* list = log->add_subcommand("list", "the sessions of a log");
  db(list);
  list->add_flag("--json", a->json, "a JSON list of sessions");
  list->callback([a, &rc] { rc = cmdList(*a); });
  CLI::App* show = log->add_subcommand("show", "one session: prescription, events, measures");
  show->add_option("session", a->session, "session number (log list)")->required();
  db(show);
  show->add_flag("--json", a->json, "one JSON object");
  show->callback([a, &rc] { rc = cmdShow(*a); });
  CLI::App* exp = log->add_subcommand("export", "one session's samples");
  exp->add_option("session", a->session, "session number (log list)")->required();
  db(exp);
  exp->add_flag("--csv", a->csv, "as CSV: t, state, then each vector's columns");
  exp->add_option("--out", a->out, "write to this file (default: standard output)");
  exp->callback([a, &rc] { rc = cmdExport(*a); });
}

}  // namespace cablekit::cli
