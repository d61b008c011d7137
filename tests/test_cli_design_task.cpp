// cablekit design task as a user runs it: a tiny PSO run writes a robot every command accepts,
// the report and the figures; same seed, same design; errors on bad input (docs/task-design.md).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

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
