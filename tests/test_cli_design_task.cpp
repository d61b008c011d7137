// cablekit design task as a user runs it: a tiny PSO run writes a robot every command accepts,
// the report and the figures; same seed, same design; errors on bad input (docs/task-design.md).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

using nlohmann::json;

namespace {

using cablekit::test::CliRun;
using cablekit::test::run;

TEST(CliDesignTask, TinyRunWritesARobotTheReportAndTheFigures) {
  const std::string dir = ::testing::TempDir() + "/cablekit_design_task";
  std::filesystem::remove_all(dir);
  const CliRun r =
      run("design task --population 12 --generations 4 --block 2 --seed 3 --pareto "
          "--weight-map 0.5 --map-generations 2 --quiet --json --out " +
              dir,
          false);
  ASSERT_EQ(r.status, 0) << r.out;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("family"), "ennaiem");
  EXPECT_EQ(j.at("points"), 331);
  EXPECT_EQ(j.at("generations"), 4);
  EXPECT_EQ(j.at("weight_map").size(), 6u);  // (b1, b2) on a 0.5 grid with b3 >= 0
  const json& e = j.at("evaluation");
  EXPECT_NEAR(e.at("weighted").get<double>(),
              0.45 * e.at("C1").get<double>() + 0.45 * e.at("C2").get<double>() +
                  0.1 * e.at("C3").get<double>(),
              1e-12);
  // The paper's design evaluated beside Table 3.
  EXPECT_NEAR(j.at("paper").at("table3").at("F").get<double>(), 0.35, 0);
  EXPECT_EQ(j.at("paper").at("evaluation").at("frame_violations"), 2);  // b1, b4 = -+0.39
  for (const char* f : {"design.yaml", "report.json", "report.txt", "history.csv", "history.png",
                        "profile.csv", "fig9a_tensions.svg", "fig9bc_stiffness_dexterity.png",
                        "pareto.csv", "weight_map.csv", "fig8d_F.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  for (const char* f :
       {"fig6_pareto.png", "fig6_pareto.svg", "fig7_histograms.png", "fig8a_C1.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  // The design is a robot the other commands accept, with the optimised pulleys.
  const CliRun show = run("show " + dir + "/design.yaml --json", false);
  ASSERT_EQ(show.status, 0) << show.out;
  const CliRun ik = run("ik " + dir + "/design.yaml --pose 0.03,0,0.1", true);
  EXPECT_EQ(ik.status, 0) << ik.out;
  // Evaluating the written robot gives the run's criteria.
  const CliRun ev = run("design task --quiet --json --evaluate " + dir + "/design.yaml", false);
  ASSERT_EQ(ev.status, 0) << ev.out;
  const json je = json::parse(ev.out);
  EXPECT_NEAR(je.at("evaluation").at("F").get<double>(), e.at("F").get<double>(), 1e-9);
  // Same seed, same design (one thread this time).
  const CliRun again =
      run("design task --population 12 --generations 4 --block 2 --seed 3 "
          "--threads 1 --quiet --json",
          false);
  ASSERT_EQ(again.status, 0);
  EXPECT_EQ(json::parse(again.out).at("design"), j.at("design"));
}

/// Columns of a CSV file with a header line, by name.
std::map<std::string, std::vector<double>> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) names.push_back(line);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    for (size_t i = 0; std::getline(ss, cell, ','); ++i)
      cols[names.at(i)].push_back(std::stod(cell));
  }
  return cols;
}

TEST(CliDesignTask, BothReadingsOfC1FollowFromTheWrittenTensionProfile) {
  // (11) read as mean_i(mean_j T_i / T_max) ("bound") and as mean_i(mean_j T_i / max_j T_i)
  // ("per-cable-max"), recomputed here from the Fig. 9 tensions of profile.csv.
  const std::string dir = ::testing::TempDir() + "/cablekit_design_c1";
  std::filesystem::remove_all(dir);
  const CliRun r =
      run("design task --population 8 --generations 2 --seed 5 --c1 per-cable-max "
          "--weights 1,0,0 --quiet --json --out " +
              dir,
          false);
  ASSERT_EQ(r.status, 0) << r.out;
  const json e = json::parse(r.out).at("evaluation");
  const auto cols = readCsv(dir + "/profile.csv");
  ASSERT_EQ(cols.at("T1").size(), 331u);
  double bound = 0, perCable = 0;
  const double tmax = 15.0;  // Table 1
  for (const char* c : {"T1", "T2", "T3", "T4"}) {
    double sum = 0, peak = 0;
    for (double t : cols.at(c)) sum += std::clamp(t, 0.0, tmax), peak = std::max(peak, t);
    const double mean = sum / static_cast<double>(cols.at(c).size());
    bound += mean / tmax / 4, perCable += mean / peak / 4;
  }
  EXPECT_NEAR(e.at("C1").get<double>(), perCable, 1e-9);
  EXPECT_NEAR(e.at("C1_per_cable_max").get<double>(), perCable, 1e-9);
  EXPECT_NEAR(e.at("C1_bound").get<double>(), bound, 1e-9);
  EXPECT_NEAR(e.at("weighted").get<double>(), perCable, 1e-9);  // beta = (1, 0, 0)
  // The same design read the other way.
  const CliRun b = run(
      "design task --quiet --json --c1 bound --weights 1,0,0 --evaluate " + dir + "/design.yaml",
      false);
  ASSERT_EQ(b.status, 0) << b.out;
  EXPECT_NEAR(json::parse(b.out).at("evaluation").at("C1").get<double>(), bound, 1e-9);
}

TEST(CliDesignTask, WeightMapCellsAreWeightedSumsOfTheirCriteria) {
  const std::string dir = ::testing::TempDir() + "/cablekit_design_map";
  std::filesystem::remove_all(dir);
  const CliRun r =
      run("design task --population 8 --generations 1 --weight-map 0.25 "
          "--map-generations 2 --quiet --json --out " +
              dir,
          false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto m = readCsv(dir + "/weight_map.csv");
  ASSERT_EQ(m.at("F").size(), 15u);  // (b1, b2) on a 0.25 grid with b3 >= 0: 5 + 4 + 3 + 2 + 1
  for (size_t k = 0; k < m.at("F").size(); ++k) {
    const double b1 = m.at("beta1")[k], b2 = m.at("beta2")[k], b3 = m.at("beta3")[k];
    EXPECT_NEAR(b1 + b2 + b3, 1.0, 1e-12);
    const double weighted = b1 * m.at("C1")[k] + b2 * m.at("C2")[k] + b3 * m.at("C3")[k];
    // (19): F is the weighted sum, plus the penalties of (15)-(17) for an infeasible optimum.
    if (m.at("feasible")[k] == 1)
      EXPECT_NEAR(m.at("F")[k], weighted, 1e-7) << k;
    else
      EXPECT_GE(m.at("F")[k], weighted + 10.0) << k;
  }
  for (const char* f : {"fig8a_C1.png", "fig8b_C2.svg", "fig8c_C3.png", "fig8d_F.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
}

TEST(CliDesignTask, BadInputIsReported) {
  CliRun r = run("design task --weights 0.5,0.5,0.5 --generations 0 --quiet");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("sum to 1"), std::string::npos) << r.out;
  r = run("design task --c1 maximal --generations 0 --quiet");
  EXPECT_NE(r.out.find("--c1"), std::string::npos) << r.out;
  r = run("design task --family ennaiemm --generations 0 --quiet");
  EXPECT_NE(r.out.find("did you mean 'ennaiem'"), std::string::npos) << r.out;
  r = run("design task --algorithm nsga2 --population 10 --generations 1 --quiet");
  EXPECT_NE(r.out.find("multiple of 4"), std::string::npos) << r.out;
}

}  // namespace
