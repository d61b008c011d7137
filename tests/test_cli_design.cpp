// cablekit design adaptive as a user runs it: the design example of thesis 3.2.4 against closed
// forms written out here and the thesis' numbers, the figure files, and errors on bad input.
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
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

using nlohmann::json;

namespace {

using cablekit::test::CliRun;
using cablekit::test::run;
using cablekit::test::runJson;

const json& designOf(const json& j, const std::string& type) {
  for (const json& d : j.at("designs"))
    if (d.at("type") == type) return d;
  static const json none;
  ADD_FAILURE() << "no design " << type;
  return none;
}

/// Rows of a CSV file (header first), split at commas.
std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(cell);
    if (!line.empty() && line.back() == ',') row.emplace_back();
    rows.push_back(row);
  }
  return rows;
}

double num(const std::string& s) {
  return s.empty() ? std::nan("") : std::stod(s);
}

const double kSqrt3 = std::sqrt(3.0);

}  // namespace

TEST(CliDesign, AdaptiveJsonIsTheDesignExampleOf324) {
  const json j = runJson("design adaptive --json");
  const double r = 0.3, F = 50;
  ASSERT_EQ(j.at("designs").size(), 4u);
  // Traditional, k = 0.25: (3.8) as the thesis prints it, and its numbers R ~ 741 mm, 231 N.
  const json& t = designOf(j, "traditional");
  const double k = 0.25, rho = (0.5 - 1 / k) + std::sqrt(1 / (k * k) - 0.75);
  EXPECT_NEAR(t.at("R").get<double>(), r / rho, 1e-12);
  EXPECT_NEAR(t.at("f_max").get<double>(), 2 * F / (kSqrt3 * k), 1e-9);
  EXPECT_NEAR(t.at("R").get<double>(), 0.741, 0.0005);
  EXPECT_NEAR(t.at("f_max").get<double>(), 231, 0.5);
  EXPECT_EQ(t.at("thesis").at("R_mm"), 741);
  // Fully adaptive: R = sqrt 2 r_REQ and r_REQ, f_max = 2 F_REQ / sqrt 3 ~ 58 N.
  const json& tr = designOf(j, "triangular");
  const json& c = designOf(j, "circular");
  EXPECT_NEAR(tr.at("R").get<double>(), std::sqrt(2.0) * r, 1e-12);
  EXPECT_NEAR(c.at("R").get<double>(), r, 1e-15);
  for (const json* d : {&tr, &c}) EXPECT_NEAR(d->at("f_max").get<double>(), 2 * F / kSqrt3, 1e-9);
  EXPECT_NEAR(tr.at("area_ratio").get<double>(), 2 * std::numbers::pi / 9, 1e-12);
  EXPECT_NEAR(c.at("area_ratio").get<double>(), 1, 1e-12);
  // Semi-adaptive, k = 0.4645: chi = pi - asin(k sqrt 3 / 2), alpha from the tangency condition
  // written with chi directly, H from the guide 2 H below the exits; thesis L ~ 506, H ~ 353 mm.
  const json& s = designOf(j, "semi-adaptive");
  const double ks = 0.4645, chi = std::numbers::pi - std::asin(ks * kSqrt3 / 2);
  const double alpha = -(1 + 2 * std::cos(chi)) / (1 + std::sin(chi));
  const double L = r / alpha, H = L * (1 / std::tan(chi / 2) / 2 + alpha);
  EXPECT_NEAR(s.at("L").get<double>(), L, 1e-9);
  EXPECT_NEAR(s.at("H").get<double>(), H, 1e-9);
  EXPECT_NEAR(s.at("L").get<double>(), 0.506, 0.0005);
  EXPECT_NEAR(s.at("H").get<double>(), 0.353, 0.0005);
  EXPECT_NEAR(s.at("f_max").get<double>(), 124, 0.5);
  EXPECT_NEAR(s.at("area_ratio").get<double>(), std::numbers::pi * r * r / (2 * H * (L + r)),
              1e-9);  // trapezium 2L, 2r, 2H
  // 3-DOF square design, kappa^-1 = 0.8: thesis 3.3.3 r_REQ/L ~ 0.465, A_us/A_tot ~ 0.170.
  // The workspace module's iF over the required disc: its minimum is F_REQ for every design
  // (the fully-adaptive ones keep iF = iF,max = F_REQ everywhere), a check independent of the
  // closed forms.
  for (const json& d : j.at("designs")) {
    EXPECT_NEAR(d.at("grid").at("min_iF").get<double>(), F, 1e-7 * F) << d.at("type");
    EXPECT_GT(d.at("grid").at("points").get<int>(), 31000) << d.at("type");
  }
  const json& sq = j.at("dexterity_designs").at(0);
  EXPECT_NEAR(sq.at("size_ratio").get<double>(), 0.465, 0.0015);
  EXPECT_NEAR(sq.at("area_ratio").get<double>(), 0.170, 0.0015);
  EXPECT_NEAR(sq.at("L").get<double>() * sq.at("size_ratio").get<double>(), r, 1e-12);
}

TEST(CliDesign, AdaptiveTextTableAndOptions) {
  const CliRun def = run("design adaptive");
  ASSERT_EQ(def.status, 0) << def.out;
  for (const char* w : {"traditional", "triangular", "circular", "semi-adaptive", "thesis 3.2.4",
                        "741", "424.3", "square-adaptive"})
    EXPECT_NE(def.out.find(w), std::string::npos) << w << "\n" << def.out;
  // Another requirement: the thesis column goes, a fixed f_max sets k for every design.
  const json j = runJson("design adaptive --json --r-req 0.2 --f-req 20 --f-max 60");
  const double k = 2 * 20 / (kSqrt3 * 60);
  EXPECT_NEAR(designOf(j, "traditional").at("k").get<double>(), k, 1e-12);
  EXPECT_NEAR(designOf(j, "semi-adaptive").at("k").get<double>(), k, 1e-12);
  EXPECT_NEAR(designOf(j, "circular").at("R").get<double>(), 0.2, 1e-15);
  EXPECT_FALSE(designOf(j, "traditional").contains("thesis"));
  const CliRun text = run("design adaptive --r-req 0.2");
  EXPECT_EQ(text.out.find("thesis 3.2.4"), std::string::npos) << text.out;
}

TEST(CliDesign, AdaptiveRejectsBadRequirements) {
  const CliRun k = run("design adaptive --k-traditional 1.5");
  EXPECT_EQ(k.status, 2) << k.out;
  EXPECT_NE(k.out.find("k = F_REQ / i_F,max"), std::string::npos) << k.out;
  // f_max below 2 F_REQ / sqrt 3 = 57.735 N: the message gives the value needed.
  const CliRun f = run("design adaptive --f-max 40");
  EXPECT_EQ(f.status, 2) << f.out;
  EXPECT_NE(f.out.find("57.73"), std::string::npos) << f.out;
  const CliRun r = run("design adaptive --r-req -1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("r_REQ"), std::string::npos) << r.out;
  EXPECT_NE(run("design").status, 0);  // a design method is required
}

TEST(CliDesign, AdaptiveOutWritesTheFigures) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cablekit-design-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  const json j = runJson("design adaptive --json --samples 21 --points 61 --out " + dir.string());
  ASSERT_TRUE(j.contains("files"));
  for (const json& f : j.at("files")) {
    const std::filesystem::path p = f.get<std::string>();
    ASSERT_TRUE(std::filesystem::exists(p)) << p;
    EXPECT_GT(std::filesystem::file_size(p), 100u) << p;
    if (p.extension() == ".png") {
      std::ifstream in(p, std::ios::binary);
      std::array<char, 4> magic{};
      in.read(magic.data(), 4);
      EXPECT_EQ(std::string(magic.data() + 1, 3), "PNG") << p;
    }
  }
  for (const char* stem : {"fig3_3", "fig3_4", "fig3_8a", "fig3_8b", "fig3_6b", "fig3_2b"})
    for (const char* ext : {".png", ".svg"})
      EXPECT_TRUE(std::filesystem::exists(dir / (std::string(stem) + ext))) << stem << ext;
  // Fig. 3.3: (3.8) and the semi-adaptive ratio at every k, against the closed forms.
  const auto f33 = readCsv(dir / "fig3_3.csv");
  ASSERT_EQ(f33.size(), 22u);
  EXPECT_EQ(f33[0][0], "k");
  for (size_t i = 2; i < f33.size(); ++i) {  // k > 0.05
    const double k = num(f33[i][0]);
    EXPECT_NEAR(num(f33[i][1]), (0.5 - 1 / k) + std::sqrt(1 / (k * k) - 0.75), 1e-10) << k;
    const double chi = std::numbers::pi - std::asin(k * kSqrt3 / 2);
    EXPECT_NEAR(num(f33[i][2]), -(1 + 2 * std::cos(chi)) / (1 + std::sin(chi)), 1e-10) << k;
  }
  // Fig. 3.8: A_us/A_tot = pi rho^2 / 4, and kappa^-1 falls from 1 at the centre.
  const auto f38 = readCsv(dir / "fig3_8.csv");
  ASSERT_EQ(f38.size(), 22u);
  EXPECT_NEAR(num(f38[1][1]), 1.0, 1e-9);
  for (size_t i = 1; i < f38.size(); ++i)
    EXPECT_NEAR(num(f38[i][2]), std::numbers::pi * std::pow(num(f38[i][0]), 2) / 4, 1e-10);
  // Fig. 3.6(b) map: iF/iF,max >= k inside the required disc (3.1), and below k somewhere outside.
  const auto map = readCsv(dir / "fig3_6b.csv");
  ASSERT_GT(map.size(), 1000u);
  ASSERT_EQ(map[0].size(), 4u);
  double inside_min = 1e9, outside_min = 1e9;
  int inside = 0;
  for (size_t i = 1; i < map.size(); ++i) {
    const double x = num(map[i][0]), y = num(map[i][1]), v = num(map[i][3]);
    if (!std::isfinite(v)) continue;
    if (std::hypot(x, y) <= 0.3)
      inside_min = std::min(inside_min, v), ++inside;
    else
      outside_min = std::min(outside_min, v);
  }
  EXPECT_GT(inside, 800);
  EXPECT_GE(inside_min, 0.4645 - 1e-9);
  EXPECT_LT(inside_min, 0.4645 + 0.05);  // the disc touches the critical contour
  EXPECT_LT(outside_min, 0.4645);
  std::filesystem::remove_all(dir);
}
