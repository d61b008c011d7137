// cablekit exercise list | show | sample as a user runs them: JSON against the library and the
// seeds' numbers, CSV and plots written, errors naming the file, line and column.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "cablekit/trajectory/exercises.hpp"
#include "cli_run.hpp"
#include "support.hpp"

using nlohmann::json;
using namespace cablekit;

namespace {

using CliResult = test::CliRun;
CliResult cli(const std::string& args, bool mergeStderr = true) {
  return test::run(args, mergeStderr);
}
json cliJson(const std::string& args) {
  return test::runJson(args);
}

/// A fresh scratch directory under the system temporary directory.
std::string scratch(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("cablekit_cli_exercise_" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

constexpr double kDegree = std::numbers::pi / 180;

}  // namespace

TEST(CliExercise, ListJsonNamesEveryBuiltin) {
  const json j = cliJson("exercise list --json");
  ASSERT_TRUE(j.is_array());
  std::vector<std::string> names;
  for (const auto& e : j) {
    names.push_back(e.at("name").get<std::string>());
    EXPECT_FALSE(e.contains("error")) << e.dump();
  }
  EXPECT_EQ(names, builtinExerciseNames());
  for (const auto& e : j)
    if (e["name"] == "ennaiem_figure8") {
      EXPECT_EQ(e["knots"].get<int>(), 331);  // Ennaiem Fig. 4
      EXPECT_EQ(e["motion"], "planar_rigid");
      EXPECT_EQ(e["robot"], "ennaiem");
      EXPECT_DOUBLE_EQ(e["duration"].get<double>(), 15.0);
    }
  const CliResult text = cli("exercise list");
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("polygon_sophia3"), std::string::npos);
}

TEST(CliExercise, ShowFigureEightAgainstThePaper) {
  const json j = cliJson("exercise show ennaiem_figure8 --json --rate 1000");
  EXPECT_EQ(j["knots"].get<int>(), 331);
  const json& s = j["summary"];
  // Ennaiem Fig. 10: Phi from -13 to 24 deg.
  EXPECT_NEAR(s["min"]["theta"].get<double>(), -13 * kDegree, 1e-5 * kDegree);
  EXPECT_NEAR(s["max"]["theta"].get<double>(), 24 * kDegree, 1e-5 * kDegree);
  // Minimum-jerk arclength over 15 s: peak speed 1.875 L / T.
  EXPECT_NEAR(s["peak_speed"].get<double>(), 1.875 * s["path_length"].get<double>() / 15, 1e-6);
  // Checked on its robot by default.
  EXPECT_EQ(j["check"]["robot"], "ennaiem");
  EXPECT_TRUE(j["check"]["ok"].get<bool>());
  EXPECT_EQ(j["check"]["tensions"]["min"].size(), 4u);
  // Text: the same facts for people.
  const CliResult t = cli("exercise show cube2_shoulder_flexion");
  EXPECT_EQ(t.status, 0) << t.out;
  EXPECT_NE(t.out.find("check on robot cube2"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("x = 70 mm"), std::string::npos) << t.out;
  const json n = cliJson("exercise show polygon_sophia3 --json --no-check");
  EXPECT_FALSE(n.contains("check"));
  EXPECT_NEAR(n["summary"]["path_length"].get<double>(), 0.8, 1e-12);  // 8 moves of 100 mm
}

TEST(CliExercise, SampleWritesCsvAndPlot) {
  const std::string dir = scratch("sample");
  const CliResult r = cli("exercise sample polygon_sophia3 --rate 10 --out " + dir + "/p --plot");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* ext : {".csv", ".png", ".svg"})
    EXPECT_GT(std::filesystem::file_size(dir + "/p" + ext), 100u) << ext;
  // 26.2 s at 10 Hz: 263 samples at k / 10 s, the library's trajectory at those times.
  const Trajectory back = loadTrajectoryFile(dir + "/p.csv");
  const Trajectory tr = loadTrajectory("polygon_sophia3");
  ASSERT_EQ(back.size(), 263);
  EXPECT_EQ(back.info().name, "polygon_sophia3");
  TrajectoryState st;
  for (int k = 0; k < back.size(); ++k) {
    EXPECT_NEAR(back.times()[static_cast<size_t>(k)], k / 10.0, 1e-12);
    tr.evaluate(back.times()[static_cast<size_t>(k)], st);
    EXPECT_LT((back.poses().col(k) - Eigen::VectorXd(st.pose)).norm(), 1e-15) << k;
    EXPECT_LT((back.velocities().col(k) - Eigen::VectorXd(st.velocity)).norm(), 1e-15) << k;
  }
  // Without --out the CSV goes to standard output, in SI columns with --si.
  const CliResult o = cli("exercise sample cube2_elbow_flexion --rate 4 --si", false);
  ASSERT_EQ(o.status, 0);
  EXPECT_NE(o.out.find("\nt,x,y,z,roll,pitch,yaw,x_dot"), std::string::npos);
  EXPECT_EQ(loadTrajectoryCsv(o.out, "stdout").size(), 67);  // 16.5 s at 4 Hz
}

TEST(CliExercise, SampleJsonEquidistantPoints) {
  // 331 points equidistant in arclength from the figure-eight: equal steps along the path.
  const json j = cliJson("exercise sample ennaiem_figure8 --points 331 --json");
  ASSERT_EQ(j["samples"].get<int>(), 331);
  const json& q = j["poses"];
  ASSERT_EQ(q.size(), 331u);
  const double L = summarize(loadTrajectory("ennaiem_figure8")).path_length;
  for (size_t i = 0; i + 1 < q.size(); ++i) {
    const double dx = q[i + 1][0].get<double>() - q[i][0].get<double>();
    const double dy = q[i + 1][1].get<double>() - q[i][1].get<double>();
    EXPECT_NEAR(std::hypot(dx, dy), L / 330, 2e-6) << i;
  }
  EXPECT_EQ(j["t"].size(), 331u);
  EXPECT_EQ(j["accelerations"][0].size(), 3u);
}

TEST(CliExercise, ErrorsNameTheFileLineAndColumn) {
  const std::string dir = scratch("errors");
  {
    std::ofstream f(dir + "/bad.yaml");
    f << "motion: planar_point\nstart: [0, 0]\npath:\n  - {to: [0.1, 0], duration: 1, "
         "time_law: minjerk}\n";
  }
  const CliResult bad = cli("exercise show " + dir + "/bad.yaml");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find(dir + "/bad.yaml:4:43: key 'path[0].time_law': unknown time law"),
            std::string::npos)
      << bad.out;
  const CliResult unknown = cli("exercise show figure8");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.out.find("unknown exercise 'figure8'"), std::string::npos) << unknown.out;
  const CliResult mismatch = cli("exercise show polygon_sophia3 --robot ennaiem");
  EXPECT_EQ(mismatch.status, 2);
  EXPECT_NE(mismatch.out.find("has motion pattern 2T but robot 'ennaiem' is 1R2T"),
            std::string::npos)
      << mismatch.out;
  const CliResult plot = cli("exercise sample polygon_sophia3 --plot");
  EXPECT_EQ(plot.status, 2);
  EXPECT_NE(plot.out.find("--plot needs --out"), std::string::npos) << plot.out;
  EXPECT_NE(cli("exercise sample polygon_sophia3 --rate 0").out.find("--rate"), std::string::npos);
  EXPECT_NE(cli("exercise").status, 0);
}
