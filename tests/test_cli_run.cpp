// `cablekit run` as a user runs it (issue 10, "The command"): the shipped therapies of Sophia-3,
// CUBE^2 and Ennaiem from switching on to the end of therapy in JSON lines, an injected fault
// detected and the device stopped, the record written with --out, and bad input named with its
// line and answered with exit status 2.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

using cablekit::test::CliRun;
using cablekit::test::run;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kTherapies = std::string(CABLEKIT_TEST_DATA_DIR) + "/../data/therapies/";

/// The JSON lines of a run that must exit with `status`.
std::vector<json> jsonLines(const std::string& args, int status = 0) {
  const CliRun r = run(args + " --json", false);
  EXPECT_EQ(r.status, status) << args << "\n" << r.out;
  std::vector<json> v;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) v.push_back(json::parse(line));
  return v;
}

/// The states the transitions went through, in order.
std::vector<std::string> states(const std::vector<json>& lines) {
  std::vector<std::string> s;
  for (const json& j : lines)
    if (j.contains("from")) s.push_back(j["state"].get<std::string>());
  return s;
}

int infos(const std::vector<json>& lines, const std::string& text) {
  int k = 0;
  for (const json& j : lines) k += j.contains("info") && j["info"] == text;
  return k;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

/// A script of these lines in a temporary file (its name carries the process id).
fs::path writeScript(const std::string& name, const std::vector<std::string>& lines) {
  const fs::path p = fs::temp_directory_path() /
                     ("cablekit_cli_run_" + name + "_" + std::to_string(getpid()) + ".jsonl");
  std::ofstream f(p);
  for (const std::string& l : lines) f << l << "\n";
  return p;
}

}  // namespace

TEST(CliRun, Sophia3TherapyFromSwitchingOnToTheEndOfTherapy) {
  const auto lines = jsonLines("run sophia3 --script " + kTherapies + "sophia3_polygon.jsonl");
  ASSERT_FALSE(lines.empty());
  const json& s = lines.back()["summary"];
  EXPECT_EQ(s["state"], "waiting_for_commands");
  EXPECT_TRUE(s["ok"].get<bool>());
  EXPECT_TRUE(s["faults"].empty());
  EXPECT_TRUE(s["detected"].empty());
  EXPECT_LT(s["estimate_error"].get<double>(), 5e-4);
  EXPECT_LE(s["max_commanded_tension"].get<double>(), 94.0 + 1e-9);
  const auto path = states(lines);
  for (const char* st :
       {"waiting_for_enable", "waiting_for_calibration", "homing", "waiting_for_calibration_ok",
        "waiting_for_release", "waiting_for_commands", "trajectory_control", "task_completed"})
    EXPECT_TRUE(contains(path, st)) << st;
  EXPECT_EQ(infos(lines, "target reached"), 8);  // the polygon's eight tasks in the tunnel
}

TEST(CliRun, Cube2AutotunesFromAnUnknownStartAndRunsAnExercise) {
  // The shipped session runs all four exercises (75 s simulated); one keeps the test short.
  const fs::path script = writeScript(
      "cube2",
      {R"({"cmd":"enable"})", R"({"cmd":"wait","until":"waiting_for_commands","timeout":40})",
       R"({"cmd":"exercise","name":"cube2_elbow_flexion"})",
       R"({"cmd":"wait","until":"exercise_done","timeout":60})", R"({"cmd":"end_therapy"})"});
  const auto lines =
      jsonLines("run cube2 --script " + script.string() + " --start 20,-15,10,0,0,0");
  fs::remove(script);
  ASSERT_FALSE(lines.empty());
  const json& s = lines.back()["summary"];
  EXPECT_EQ(s["state"], "waiting_for_commands");
  EXPECT_TRUE(s["ok"].get<bool>());
  EXPECT_TRUE(s["faults"].empty());
  EXPECT_LT(s["estimate_error"].get<double>(), 5e-4);
  EXPECT_LE(s["max_commanded_tension"].get<double>(), 10.42 + 1e-9);
  const auto path = states(lines);
  ASSERT_GE(path.size(), 3u);
  EXPECT_EQ(path[1], "autotuning");
  EXPECT_EQ(path[2], "waiting_for_commands");
  EXPECT_TRUE(contains(path, "task_completed"));
  EXPECT_GE(infos(lines, "target reached"), 1);  // the exercise's end, back at home
}

TEST(CliRun, EnnaiemFigureEightTherapy) {
  const auto lines = jsonLines("run ennaiem --script " + kTherapies + "ennaiem_figure8.jsonl");
  ASSERT_FALSE(lines.empty());
  const json& s = lines.back()["summary"];
  EXPECT_EQ(s["state"], "waiting_for_commands");
  EXPECT_TRUE(s["ok"].get<bool>());
  EXPECT_LT(s["estimate_error"].get<double>(), 5e-4);
}

TEST(CliRun, AnInjectedFaultIsDetectedAndStopsTheDeviceWithItsBrakes) {
  // Detected and stopped as it must be, yet the therapy did not end: not ok, exit status 1.
  const auto lines = jsonLines("run sophia3 --script " + kTherapies +
                                   "sophia3_polygon.jsonl --inject cable_slack@30:upper_left",
                               1);
  ASSERT_FALSE(lines.empty());
  const json& s = lines.back()["summary"];
  EXPECT_EQ(s["state"], "emergency");
  EXPECT_FALSE(s["ok"].get<bool>());
  EXPECT_TRUE(s["ended_in_emergency"].get<bool>());
  EXPECT_TRUE(s["injected_detected"].get<bool>());
  EXPECT_TRUE(s["brakes_engaged"].get<bool>());
  ASSERT_EQ(s["faults"].size(), 1u);
  const json& f = s["faults"][0];
  EXPECT_EQ(f["fault"], "cable_slack");
  EXPECT_EQ(f["cable"], "upper_left");
  EXPECT_EQ(f["injected_cycle"], 15000);  // 30 s at 500 Hz
  // The tension filter's fall to f_min / 2, the slack time and a cycle (docs/safety.md).
  const long delay = f["detected_cycle"].get<long>() - f["injected_cycle"].get<long>();
  EXPECT_GE(delay, 0);
  EXPECT_LE(delay, 20);
  bool fault = false, stopped = false;
  for (const json& j : lines) {
    fault =
        fault || (j.contains("fault") && j["fault"] == "cable_slack" && j["cable"] == "upper_left");
    stopped =
        stopped || (j.contains("from") && j["state"] == "emergency" && j["cause"] == "cable_slack");
  }
  EXPECT_TRUE(fault);
  EXPECT_TRUE(stopped);
}

TEST(CliRun, OutWritesTheRecordOfEveryCycle) {
  const fs::path stem =
      fs::temp_directory_path() / ("cablekit_cli_run_out_" + std::to_string(getpid()));
  const auto lines = jsonLines("run ennaiem --script " + kTherapies +
                               "ennaiem_figure8.jsonl --out " + stem.string());
  ASSERT_FALSE(lines.empty());
  std::ifstream in(stem.string() + ".csv");
  ASSERT_TRUE(in) << stem;
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,state,est_x,est_y", 0), 0u) << header;
  long rows = 0;
  for (std::string line; std::getline(in, line);) rows += !line.empty();
  EXPECT_EQ(rows, lines.back()["summary"]["cycles"].get<long>());
  fs::remove(stem.string() + ".csv");
}

TEST(CliRun, BadInputIsNamedAndExitsWithTwo) {
  const fs::path script = writeScript("bad", {R"({"cmd":"enable"})", R"({"cmd":"fly"})"});
  CliRun r = run("run sophia3 --script " + script.string());
  fs::remove(script);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(script.string() + ":2: unknown command 'fly'"), std::string::npos) << r.out;
  r = run("run sophia3 --inject cable_slack@1:c9");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("'c9' is neither a cable name nor a 1-based number (cables: upper_right"),
            std::string::npos)
      << r.out;
  r = run("run sophia3 --inject bogus@1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("unknown fault 'bogus'"), std::string::npos) << r.out;
}

// The restore path through the command: a cable cut in CUBE^2's exercise, repaired (restrung with
// the end-effector back at home), reset, start, autotuned again; only the injected fault is seen.
TEST(CliRun, Cube2CutCableIsRestoredByAutotuningAgain) {
  const fs::path script = writeScript(
      "cut",
      {R"({"cmd":"enable"})", R"({"cmd":"wait","until":"waiting_for_commands","timeout":40})",
       R"({"cmd":"exercise","name":"cube2_frontal_circle"})",
       R"({"cmd":"wait","until":"emergency","timeout":60})", R"({"cmd":"wait","s":0.5})",
       R"({"cmd":"repair"})", R"({"cmd":"reset"})", R"({"cmd":"start"})",
       R"({"cmd":"wait","until":"waiting_for_commands","timeout":40})"});
  const auto lines = jsonLines("run cube2 --script " + script.string() +
                               " --start 20,-15,10,0,0,0 --inject cable_broken@6:c1");
  fs::remove(script);
  ASSERT_FALSE(lines.empty());
  const json& s = lines.back()["summary"];
  EXPECT_EQ(s["state"], "waiting_for_commands");
  EXPECT_TRUE(s["ok"].get<bool>());  // the injected fault detected, no other
  ASSERT_EQ(s["faults"].size(), 1u);
  EXPECT_FALSE(s["faults"][0]["detected_cycle"].is_null());
  EXPECT_LT(s["estimate_error"].get<double>(), 5e-4);
  const auto path = states(lines);
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path[path.size() - 2], "autotuning");
  EXPECT_EQ(path.back(), "waiting_for_commands");
}
