// The cablekit command as a user runs it: text and JSON output, and clear errors on bad input.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <sys/wait.h>

#include <unistd.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "support.hpp"

using nlohmann::json;
using namespace cablekit;

namespace {

using test::CliRun;
using test::run;
using test::runJson;

std::string csv(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += fmt::format("{:.17g}", v[i]);
  }
  return s;
}

}  // namespace

TEST(Cli, RobotsListsBuiltinsAsObjectsWithName) {
  const json j = runJson("robots --json");
  ASSERT_TRUE(j.is_array());
  std::vector<std::string> names;
  for (const auto& r : j) names.push_back(r.at("name").get<std::string>());
  EXPECT_EQ(names, builtinRobotNames());
  for (const char* n :
       {"cube2", "cube", "ennaiem", "feriba3", "cddr", "cdhd", "sophia4", "sophia3", "triangle"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  const CliRun text = run("robots");
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("cube2"), std::string::npos);
}

TEST(Cli, IkJsonMatchesLibrary) {
  const RobotModel r = loadRobot("cube2");
  Pose x(6);
  x << 0.01, -0.02, 0.03, 0.05, -0.04, 0.1;
  const json j = runJson("ik cube2 --json --pose " + csv(x));
  KinematicsData d(r);
  ASSERT_EQ(inverseKinematics(r, x, d), KinematicsStatus::Ok);
  ASSERT_EQ(j.at("lengths").size(), 6u);
  ASSERT_EQ(j.at("unit_vectors").size(), 6u);
  ASSERT_EQ(j.at("structure_matrix").size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(j["lengths"][static_cast<size_t>(i)].get<double>(), d.length[i], 1e-15);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(j["unit_vectors"][static_cast<size_t>(i)][static_cast<size_t>(k)].get<double>(),
                  d.unit_vectors(k, i), 1e-15);
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(
          j["structure_matrix"][static_cast<size_t>(k)][static_cast<size_t>(i)].get<double>(),
          d.A(k, i), 1e-15);
  }
  // The same pose in mm and degrees.
  const json jm = runJson("ik cube2 --json --mm-deg --pose 10,-20,30," +
                          fmt::format("{:.17g},{:.17g},{:.17g}", 0.05 * 180 / M_PI,
                                      -0.04 * 180 / M_PI, 0.1 * 180 / M_PI));
  EXPECT_NEAR(jm["lengths"][0].get<double>(), d.length[0], 1e-12);
}

TEST(Cli, FkRecoversThePose) {
  const RobotModel r = loadRobot("ennaiem");
  Pose x(3);
  x << 0.03, -0.02, 0.1;
  KinematicsData d(r);
  ASSERT_EQ(inverseKinematics(r, x, d), KinematicsStatus::Ok);
  const json j = runJson("fk ennaiem --json --lengths " + csv(d.length));
  EXPECT_EQ(j.at("status"), "converged");
  ASSERT_EQ(j.at("pose").size(), 3u);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(j["pose"][static_cast<size_t>(k)].get<double>(), x[k], 1e-9);
  EXPECT_NEAR(j.at("pose_named").at("theta").get<double>(), 0.1, 1e-9);
}

TEST(Cli, FkInvoluteOnSophia3) {
  const RobotModel r = loadRobot("sophia3");
  Pose x = r.home();
  x[0] += 0.05;
  KinematicsData d(r);
  ASSERT_EQ(inverseKinematics(r, x, d), KinematicsStatus::Ok);
  const auto [a, b] = involuteCablePair(r);
  ASSERT_GE(b, 0);
  const json j =
      runJson(fmt::format("fk sophia3 --json --method involute --cables {},{} --lengths {}", a + 1,
                          b + 1, csv(d.length)));
  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_NEAR(j["pose"][0].get<double>(), x[0], 1e-9);
  EXPECT_NEAR(j["pose"][1].get<double>(), x[1], 1e-9);
}

TEST(Cli, AnalyzeSaysWhatADesignerNeeds) {
  const json j = runJson("analyze ennaiem --json");
  EXPECT_EQ(j.at("motion"), "planar_rigid");
  EXPECT_EQ(j.at("class"), "CRPM");
  EXPECT_EQ(j.at("cables"), 4);
  EXPECT_EQ(j.at("rank"), 3);
  EXPECT_TRUE(j.at("wrench_closure").get<bool>());
  EXPECT_EQ(j.at("lengths").size(), 4u);
  const json c = runJson("analyze cube2 --json");
  EXPECT_EQ(c.at("class"), "IRPM");
  EXPECT_FALSE(c.at("wrench_closure").get<bool>());
  EXPECT_FALSE(c.at("reason").get<std::string>().empty());
  const CliRun text = run("analyze cube2");
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("wrench closure"), std::string::npos);
  EXPECT_NE(text.out.find("IRPM"), std::string::npos);
}

TEST(Cli, ShowAcceptsAPath) {
  const json j =
      runJson(std::string("show --json ") + CABLEKIT_TEST_DATA_DIR + "/robots/planar_mixed.yaml");
  EXPECT_EQ(j.at("name"), "planar_mixed");
  EXPECT_EQ(j.at("cable_list").size(), 6u);
  EXPECT_EQ(j.at("block_list").size(), 2u);
  // Sophia-3's motor and axis limits (thesis Table 4.4, Sec. 4.4); none for ennaiem.
  const json s = runJson("show sophia3 --json");
  EXPECT_EQ(s.at("cable_list")[0].at("winch").at("max_torque"), 6.44);
  EXPECT_NEAR(s.at("cable_list")[2].at("winch").at("max_speed").get<double>(), 523.599, 1e-3);
  EXPECT_FALSE(s.at("cable_list")[0].at("winch").contains("brake_torque"));
  EXPECT_EQ(s.at("block_list")[0].at("max_acceleration"), 7.5);
  EXPECT_FALSE(
      runJson("show ennaiem --json").at("cable_list")[0].at("winch").contains("max_torque"));
}

TEST(Cli, BadArgumentsGiveClearErrors) {
  CliRun r = run("ik cube2 --pose 1,2");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--pose"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("6 coordinates"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("roll"), std::string::npos) << r.out;

  r = run("ik cube2 --pose 0,0,zero,0,0,0");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("item 3 ('zero')"), std::string::npos) << r.out;

  r = run("analyze cubee2");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("did you mean 'cube2'"), std::string::npos) << r.out;

  r = run("fk cube2 --lengths 0.3,0.3");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("6 cables"), std::string::npos) << r.out;

  r = run("fk sophia3 --lengths 0.3,0.3,0.3 --method involute --cables 1,3");
  EXPECT_NE(r.status, 0);

  r = run("ik /nonexistent/robot.yaml");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;

  r = run("frobnicate");
  EXPECT_NE(r.status, 0);
}

TEST(Cli, TensionsBalanceTheWrenchWithinBounds) {
  const json j = runJson("tensions ennaiem --json --pose 0.02,-0.03,0.1 --wrench 0,-4.905,0.05");
  EXPECT_EQ(j.at("status"), "tensions found within the bounds");
  const RobotModel r = loadRobot("ennaiem");
  Pose x(3);
  x << 0.02, -0.03, 0.1;
  KinematicsData d(r);
  ASSERT_EQ(inverseKinematics(r, x, d), KinematicsStatus::Ok);
  CableVector f(4);
  for (int i = 0; i < 4; ++i) {
    f[i] = j["tensions"][static_cast<size_t>(i)].get<double>();
    EXPECT_GE(f[i], r.cable(i).f_min - 1e-12);
    EXPECT_LE(f[i], r.cable(i).f_max + 1e-12);
  }
  const Wrench w = d.A * f;
  EXPECT_NEAR(w[0], 0.0, 1e-9);
  EXPECT_NEAR(w[1], -4.905, 1e-9);
  EXPECT_NEAR(w[2], 0.05, 1e-9);
  const CliRun bad = run("tensions ennaiem --wrench 1,2");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("3 wrench components"), std::string::npos) << bad.out;
}

// Thesis 2.5: Feriba-3 is isotropic at the centre (dexterity and inertial isotropy 1), and over the
// reference circle of radius l/4 its dexterity spans Table 2.1's 1.00 / 0.79 (mean 0.85).
TEST(Cli, IndicesAndWorkspaceReproduceFeriba3) {
  const json c = runJson("indices feriba3 --json");
  EXPECT_NEAR(c.at("dexterity").get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(c.at("inertial").get<double>(), 1.0, 1e-12);
  const std::string stem = (std::filesystem::temp_directory_path() /
                            ("cablekit_cli_feriba_dex-" + std::to_string(::getpid())))
                               .string();
  const json w = runJson(
      "workspace feriba3 --json --index dexterity --circle 0,0,0.1125 --points 81 --out " + stem);
  EXPECT_NEAR(w["statistics"]["max"].get<double>(), 1.00, 0.01);
  EXPECT_NEAR(w["statistics"]["min"].get<double>(), 0.79, 0.01);
  EXPECT_NEAR(w["statistics"]["mean"].get<double>(), 0.85, 0.01);
  for (const char* ext : {".csv", ".png", ".svg"}) {
    EXPECT_TRUE(std::filesystem::exists(stem + ext)) << ext;
    EXPECT_GT(std::filesystem::file_size(stem + ext), 1000u) << ext;
  }
}

// Thesis Table 2.1 (thesis text, Table 2.1: theta_e = 0, reference circle r = l/4), typed here from
// the thesis so the test does not compare the program with its own copy: {max, min, mean, sd}.
struct Table21Row {
  const char* robot;
  const char* index;
  double v[4];
};
constexpr Table21Row kTable21[] = {
    {"feriba3", "iF", {1.00, 0.65, 0.78, 0.08}},
    {"cddr", "iF", {0.96, 0.50, 0.73, 0.10}},
    {"cdhd", "iF", {0.94, 0.34, 0.68, 0.14}},
    {"feriba3", "iM", {1.00, 0.62, 0.77, 0.09}},
    {"cddr", "iM", {0.99, 0.47, 0.70, 0.12}},
    {"cdhd", "iM", {0.81, 0.28, 0.53, 0.12}},
    {"feriba3", "iI", {0.65, 0.59, 0.62, 0.01}},
    {"cddr", "iI", {0.64, 0.56, 0.60, 0.02}},
    {"cdhd", "iI", {0.67, 0.54, 0.60, 0.03}},
    {"feriba3", "P", {2.42, 1.00, 1.74, 0.36}},
    {"cddr", "P", {3.97, 1.00, 1.95, 0.65}},
    {"cdhd", "P", {7.55, 1.00, 2.46, 1.26}},
    {"feriba3", "dexterity", {1.00, 0.79, 0.85, 0.05}},
    {"cddr", "dexterity", {0.75, 0.70, 0.73, 0.02}},
    {"cdhd", "dexterity", {0.84, 0.58, 0.67, 0.06}},
    {"feriba3", "inertial", {1.00, 0.69, 0.78, 0.07}},
    {"cddr", "inertial", {0.68, 0.60, 0.65, 0.02}},
    {"cdhd", "inertial", {0.78, 0.45, 0.57, 0.07}},
};

// Table 2.1 from the command line: max, min and mean within 0.02 (P/P_min within 1 %); the
// standard deviations (0.01-1.26) within 25 % of the value plus the table's rounding (0.005),
// since an absolute 0.02 would accept twice the printed 0.01.
TEST(Cli, CompareReproducesTable21) {
  const json j = runJson("compare feriba3 cddr cdhd --json");
  int checked = 0;
  const char* stat[] = {"max", "min", "mean", "sd"};
  for (const Table21Row& row : kTable21) {
    const auto& got = j.at("robots").at(row.robot).at(row.index);
    for (size_t k = 0; k < 4; ++k) {
      const double g = got.at(stat[k]).get<double>(), w = row.v[k];
      const bool P = std::string(row.index) == "P";
      const double tol = k == 3 ? 0.25 * w + 0.005 : P ? std::max(0.01 * w, 0.005) : 0.02;
      EXPECT_NEAR(g, w, tol) << row.robot << " " << row.index << " " << stat[k];
      // The program prints the thesis' values beside its own: they must be the thesis'.
      EXPECT_EQ(j.at("thesis").at(row.robot).at(row.index)[k].get<double>(), w)
          << row.robot << " " << row.index << " " << stat[k];
      ++checked;
    }
  }
  EXPECT_EQ(checked, 72);
  const CliRun bad = run("compare sophia3");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("planar rigid"), std::string::npos) << bad.out;
}

namespace {

// Rows of a cablekit CSV: the header's names, then one vector per row (NaN for empty cells).
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
};

Csv readCsv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return c;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) c.names.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    size_t start = 0;
    for (;;) {
      const size_t end = line.find(',', start);
      const std::string cell = line.substr(start, end == std::string::npos ? end : end - start);
      row.push_back(cell.empty() ? std::nan("") : std::stod(cell));
      if (end == std::string::npos) break;
      start = end + 1;
    }
    c.rows.push_back(row);
  }
  return c;
}

}  // namespace

// --sweep worst over theta = -30, 0, 30 deg equals, point by point, the minimum of three runs at
// fixed orientations (undefined if any of them is).
TEST(Cli, WorkspaceSweepWorstIsTheMinimumOverFixedOrientations) {
  const std::string dir = std::filesystem::temp_directory_path().string() + "/cablekit_cli_sweep-" +
                          std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const CliRun s =
      run("workspace cddr --index dexterity --points 21 --sweep theta,-30,30,3 --out " + dir +
          "/sweep");
  ASSERT_EQ(s.status, 0) << s.out;
  const Csv sweep = readCsv(dir + "/sweep.csv");
  std::vector<Csv> fixed;
  for (const char* t : {"-30", "0", "30"}) {
    const CliRun f =
        run(fmt::format("workspace cddr --mm-deg --index dexterity --points 21 --base "
                        "0,0,{} --out {}/fixed{}",
                        t, dir, t));
    ASSERT_EQ(f.status, 0) << f.out;
    fixed.push_back(readCsv(fmt::format("{}/fixed{}.csv", dir, t)));
  }
  ASSERT_EQ(sweep.rows.size(), 21u * 21u);
  int defined = 0, undefined = 0, lower = 0;
  for (size_t i = 0; i < sweep.rows.size(); ++i) {
    double want = 1e300;
    bool any_nan = false;
    for (const Csv& f : fixed) {
      ASSERT_EQ(f.rows.size(), sweep.rows.size());
      ASSERT_EQ(f.rows[i][0], sweep.rows[i][0]);
      const double v = f.rows[i][2];
      any_nan = any_nan || std::isnan(v);
      want = std::min(want, v);
    }
    const double got = sweep.rows[i][2];
    if (any_nan) {
      EXPECT_TRUE(std::isnan(got)) << i;
      ++undefined;
    } else {
      EXPECT_NEAR(got, want, 1e-8) << i;
      ++defined;
      lower += got < fixed[1].rows[i][2] - 1e-3;
    }
  }
  EXPECT_GT(defined, 100);
  EXPECT_LT(undefined, 21 * 21 - 100);
  EXPECT_GT(lower, 100);  // tilting lowers the dexterity of most points: the sweep matters
  const CliRun bad = run("workspace cddr --sweep phi,-30,30,3");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("--sweep"), std::string::npos) << bad.out;
}

// Fig. 4.1(b): --area-above 50 on Sophia-4 (its file's 5 N / 87 N) agrees with counting the CSV's
// cells at or above 50 N, and the map is written with its exit points.
TEST(Cli, AreaAboveMatchesTheCellCountOfTheCsv) {
  const std::string stem = std::filesystem::temp_directory_path().string() + "/cablekit_cli_s4-" +
                           std::to_string(::getpid());
  const json j = runJson(
      "workspace sophia4 --index iF --area-above 50 --points 121 --rect "
      "-0.47,0.47,-0.36,0.27 --json --out " +
      stem);
  const Csv c = readCsv(stem + ".csv");
  ASSERT_EQ(c.rows.size(), 121u * 121u);
  const double cell = (0.94 / 120) * (0.63 / 120);
  int above = 0;
  for (const auto& r : c.rows) above += r[2] >= 50;
  const double area = j.at("area_above").at("area").get<double>();
  EXPECT_NEAR(area, above * cell, 0.03 * area);
  EXPECT_GT(area, 0.10);  // the useful region is most of the 0.37 m^2 trapezium's centre
  EXPECT_LT(area, 0.20);
  EXPECT_NEAR(j.at("area_defined").get<double>(), 0.94 * 0.63, 1e-9);
  for (const char* ext : {".png", ".svg"}) EXPECT_TRUE(std::filesystem::exists(stem + ext));
  EXPECT_FALSE(std::filesystem::exists(stem + ".gp"));  // scratch files are removed
  EXPECT_FALSE(std::filesystem::exists(stem + ".dat"));
}

// compare --maps: the 0 deg map's CSV restricted to the reference circle gives Table 2.1 again
// (coarser grid: within 0.03), and every map is written as PNG and SVG.
TEST(Cli, CompareMapsAtZeroReproduceTheTable) {
  const std::string dir = std::filesystem::temp_directory_path().string() + "/cablekit_cli_maps-" +
                          std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  const json j =
      runJson("compare feriba3 --maps " + dir + " --orientations 0 --map-points 101 --json");
  EXPECT_EQ(j.at("maps").size(), 6u);
  for (const auto& m : j.at("maps")) {
    const std::string png = m.get<std::string>();
    EXPECT_TRUE(std::filesystem::exists(png)) << png;
    EXPECT_TRUE(std::filesystem::exists(png.substr(0, png.size() - 4) + ".svg")) << png;
  }
  const Csv c = readCsv(dir + "/feriba3_thetap0.csv");
  ASSERT_EQ(c.names.size(), 8u);
  const double radius = j["settings"]["feriba3"]["reference_radius"].get<double>();
  for (size_t k = 2; k < 8; ++k) {
    double mx = -1e300, mn = 1e300, sum = 0;
    int n = 0;
    for (const auto& r : c.rows) {
      if (std::hypot(r[0], r[1]) > radius || std::isnan(r[k])) continue;
      mx = std::max(mx, r[k]), mn = std::min(mn, r[k]), sum += r[k], ++n;
    }
    const auto& want = j["thesis"]["feriba3"][c.names[k]];
    const double tol = c.names[k] == "P" ? 0.03 * want[0].get<double>() : 0.03;
    EXPECT_NEAR(mx, want[0].get<double>(), tol) << c.names[k];
    EXPECT_NEAR(mn, want[1].get<double>(), tol) << c.names[k];
    EXPECT_NEAR(sum / n, want[2].get<double>(), tol) << c.names[k];
  }
}

// indices: iF of Sophia-4 (its file's 5 N / 87 N) at a pose equals the brute-force hull of the
// 2^4 corner forces built from the eyelets; iM is undefined for a point mass; P/P_min >= 1.
TEST(Cli, IndicesGiveTheForceIndexAndPower) {
  const RobotModel r = loadRobot("sophia4");
  const json j = runJson("indices sophia4 --pose 0.05,-0.1 --json");
  Eigen::MatrixXd A(2, 4);
  for (int i = 0; i < 4; ++i) {  // unit vectors from the point to the eyelets
    const double dx = r.cable(i).exit.point.x() - 0.05, dy = r.cable(i).exit.point.y() + 0.1;
    A(0, i) = dx / std::hypot(dx, dy), A(1, i) = dy / std::hypot(dx, dy);
  }
  EXPECT_NEAR(j.at("iF").get<double>(), test::bruteForceIsotropicForce(A, 5.0, 87.0), 1e-9);
  EXPECT_GT(j.at("iF").get<double>(), 30.0);
  EXPECT_TRUE(j.at("iM").is_null());
  EXPECT_GE(j.at("P").get<double>(), 1.0 - 1e-12);
}
