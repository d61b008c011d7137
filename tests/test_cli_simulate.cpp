// cablekit simulate (docs/simulate.md): Ennaiem's figure-eight under the joint controller on the
// simulated robot, its files, and the errors of bad input.
#include <gtest/gtest.h>

#include <unistd.h>
#include <fstream>
#include <sstream>

#include <filesystem>
#include <string>

#include "cli_run.hpp"

using cablekit::test::run;
using cablekit::test::runJson;

TEST(CliSimulate, FigureEightTracksWithinAMillimetreAndWritesItsFiles) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("cablekit_cli_simulate-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string stem = (dir / "fig8").string();
  // The first 3 s of the 15 s figure-eight keeps the test short.
  const auto j =
      runJson("simulate ennaiem --exercise ennaiem_figure8 --duration 3 --json --out " + stem);
  EXPECT_EQ(j["robot"], "ennaiem");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_EQ(j["control_cycles"].get<long>(), 3000);
  EXPECT_EQ(j["physics_steps"].get<long>(), 30000);
  EXPECT_NEAR(j["simulated_time"].get<double>(), 3.0, 1e-9);
  // The library's closed loop (test_control_joint.cpp, exact motor angles) stays below 0.37 mm
  // with feed-forward; here the encoders quantise the angles (4096 counts, 57 um of cable each).
  const auto& p = j["tracking"]["position"];
  EXPECT_GT(p["count"].get<int>(), 0);
  EXPECT_LT(p["rms"].get<double>(), 1e-3);
  EXPECT_LT(p["max_absolute"].get<double>(), 2e-3);
  EXPECT_LE(p["mean_absolute"].get<double>(), p["rms"].get<double>());
  EXPECT_GT(j["tracking"]["orientation"]["count"].get<int>(), 0);
  EXPECT_LT(j["tracking"]["orientation"]["rms"].get<double>(), 0.5 * 3.14159265 / 180);
  EXPECT_GT(j["max_tension"].get<double>(), 0.0);
  EXPECT_GT(j["real_time_factor"].get<double>(), 0.0);
  for (const char* f : {".csv", "_path.png", "_path.svg", "_errors.png", "_errors.svg",
                        "_tensions.png", "_tensions.svg"})
    EXPECT_TRUE(fs::exists(stem + f)) << stem + f;
  fs::remove_all(dir);
}

TEST(CliSimulate, TextReportNamesTheMeasures) {
  const auto r = run("simulate ennaiem --exercise ennaiem_figure8 --duration 0.5");
  EXPECT_EQ(r.status, 0) << r.out;
  for (const char* s :
       {"position (mm)", "orientation (deg)", "RMS", "max tension", "real-time factor"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST(CliSimulate, BadInputNamesTheOption) {
  auto r = run("simulate ennaiem --exercise no_such_exercise");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--exercise"), std::string::npos) << r.out;
  // A robot without winch data (CUBE^2's file with its winch line taken out): the error names
  // the YAML key to set.
  {
    std::ifstream in(std::string(CABLEKIT_TEST_DATA_DIR) + "/../data/robots/cube2.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string yaml = ss.str();
    const size_t at = yaml.find("\n  winch:");
    ASSERT_NE(at, std::string::npos);
    yaml.erase(at, yaml.find('\n', at + 1) - at);
    const std::string path = ::testing::TempDir() + "/cube2_no_winch.yaml";
    std::ofstream(path) << yaml;
    r = run("simulate " + path + " --exercise cube2_shoulder_flexion --duration 0.1");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("drum_radius"), std::string::npos) << r.out;
  }
  // An exercise of another motion pattern.
  r = run("simulate cube2 --exercise ennaiem_figure8");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--exercise"), std::string::npos) << r.out;
  r = run("simulate ennaiem --exercise ennaiem_figure8 --hand elbow");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--hand"), std::string::npos) << r.out;
  r = run("simulate ennaiem --exercise ennaiem_figure8 --physics-rate 10000 --control-rate 3000");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--control-rate"), std::string::npos) << r.out;
}
