// The figures' contents, read from the gnuplot scripts and data the plot layer keeps with
// CABLEKIT_PLOT_KEEP=1: equal aspect for geometry, units on the axes, titles naming the robot and
// the exercise, legends naming the data; cablekit draw and simulate --animate.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

namespace {

namespace fs = std::filesystem;
using cablekit::test::CliRun;
using cablekit::test::run;
using cablekit::test::runJson;
using nlohmann::json;

/// A fresh directory per test, with the plot scripts kept.
class Figures : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cablekit_figures-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ::setenv("CABLEKIT_PLOT_KEEP", "1", 1);
  }
  void TearDown() override {
    ::unsetenv("CABLEKIT_PLOT_KEEP");
    fs::remove_all(dir_);
  }
  std::string path(const std::string& f) const { return (dir_ / f).string(); }
  std::string read(const std::string& f) const {
    std::ifstream in(path(f));
    EXPECT_TRUE(in.good()) << path(f);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

/// The lines of gp that start with `prefix`.
std::vector<std::string> linesStarting(const std::string& gp, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(gp);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(prefix, 0) == 0) out.push_back(l);
  return out;
}

/// The data rows (non-comment, non-blank) of block `title` of a line plot's data file.
std::vector<std::vector<std::string>> block(const std::string& dat, const std::string& title) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(dat);
  bool inside = false;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("# ", 0) == 0) {
      inside = l.substr(2) == title;
      continue;
    }
    if (!inside || l.empty()) continue;
    std::istringstream w(l);
    std::vector<std::string> row;
    for (std::string v; w >> v;) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

/// How many frames an animation's script draws.
size_t frameCount(const std::string& gp) {
  size_t frames = 0;
  for (size_t at = gp.find("$frame << EOD"); at != std::string::npos;
       at = gp.find("$frame << EOD", at + 1))
    ++frames;
  return frames;
}

/// The robot's cable names, from `cablekit show`.
std::vector<std::string> cableNames(const std::string& robot) {
  std::vector<std::string> names;
  const json shown = runJson("show " + robot + " --json");  // kept: the loop reads into it
  for (const json& c : shown.at("cable_list")) names.push_back(c.at("name").get<std::string>());
  return names;
}

TEST_F(Figures, PlanarPathIsEqualAspectWithUnitsAndTitlesNameRobotAndExercise) {
  const std::string stem = path("fig8");
  const CliRun r =
      run("simulate ennaiem --exercise ennaiem_figure8 --duration 1 --out " + stem, true);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string gp = read("fig8_path.gp");
  EXPECT_TRUE(has(gp, "set size ratio -1")) << gp;
  EXPECT_TRUE(has(gp, "set xlabel \"x [mm]\"")) << gp;
  EXPECT_TRUE(has(gp, "set ylabel \"y [mm]\"")) << gp;
  for (const char* f : {"fig8_path.gp", "fig8_errors.gp", "fig8_tensions.gp"}) {
    const std::string s = read(f);
    const auto titles = linesStarting(s, "set title ");
    ASSERT_EQ(titles.size(), 1u) << f;
    EXPECT_TRUE(has(titles[0], "ennaiem")) << titles[0];
    EXPECT_TRUE(has(titles[0], "figure8")) << titles[0];
  }
  const std::string tensions = read("fig8_tensions.gp");
  EXPECT_TRUE(has(tensions, "set xlabel \"t [s]\"")) << tensions;
  EXPECT_TRUE(has(tensions, "set ylabel \"tension [N]\"")) << tensions;
  // A tension at its bound is not drawn on the frame line: the y range has a margin.
  EXPECT_TRUE(has(tensions, "set offsets 0, 0, graph 0.05, graph 0.05")) << tensions;
  for (const std::string& c : cableNames("ennaiem")) {
    EXPECT_TRUE(has(tensions, "title \"" + c + "\"")) << c;
  }
  // The errors plot's subscripts are gnuplot enhanced text; the exercise's underscore is not.
  const std::string errors = read("fig8_errors.gp");
  EXPECT_TRUE(has(errors, "p_{ref}")) << errors;
  EXPECT_TRUE(has(errors, "ennaiem\\\\_figure8")) << errors;
}

TEST_F(Figures, SpatialPathIsDrawnAsThreeProjectionsOnOneScale) {
  const std::string stem = path("circle");
  run("simulate cube2 --exercise cube2_frontal_circle --duration 4 --out " + stem, true);
  const std::string gp = read("circle_path.gp");
  EXPECT_TRUE(has(gp, "set multiplot layout 1,3")) << gp;
  EXPECT_TRUE(has(gp, "set size ratio -1")) << gp;
  for (const char* cols : {"using 1:2 ", "using 1:3 ", "using 2:3 "}) {
    EXPECT_TRUE(has(gp, cols)) << cols << "\n" << gp;
  }
  // One length for every panel: all x and y ranges span the same.
  const std::regex range(R"(set [xy]range \[([-0-9.e+]+):([-0-9.e+]+)\])");
  std::vector<double> spans;
  for (std::sregex_iterator i(gp.begin(), gp.end(), range), e; i != e; ++i)
    spans.push_back(std::stod((*i)[2]) - std::stod((*i)[1]));
  ASSERT_EQ(spans.size(), 6u) << gp;
  for (double s : spans) EXPECT_NEAR(s, spans[0], 1e-3 * spans[0]);
  // The circle is in y-z: the y and z columns of the reference vary, x does not.
  const auto ref = block(read("circle_path.dat"), "reference");
  ASSERT_FALSE(ref.empty());
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& row : ref)
    for (size_t c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], std::stod(row[c])), hi[c] = std::max(hi[c], std::stod(row[c]));
    }
  EXPECT_LT(hi[0] - lo[0], 1.0);   // mm
  EXPECT_GT(hi[1] - lo[1], 10.0);  // mm
  EXPECT_GT(hi[2] - lo[2], 10.0);  // mm
}

TEST_F(Figures, WallIsEqualAspectAndTheUndefinedAngleIsAGap) {
  const std::string stem = path("wall");
  const CliRun r = run("simulate sophia3 --controller wall --out " + stem, true);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string wall = read("wall_wall.gp");
  EXPECT_TRUE(has(wall, "set size ratio -1")) << wall;
  EXPECT_TRUE(has(wall, "sophia3, wall_5_7")) << wall;
  EXPECT_TRUE(has(wall, "120 deg")) << wall;
  // The boundary line's direction is 120 deg in data (mm on both axes).
  const auto line = block(read("wall_wall.dat"), "wall boundary");
  ASSERT_EQ(line.size(), 2u);
  const double dx = std::stod(line[1][0]) - std::stod(line[0][0]);
  const double dy = std::stod(line[1][1]) - std::stod(line[0][1]);
  EXPECT_NEAR(std::atan2(dy, dx) * 180 / 3.14159265358979, 120.0, 1e-3);
  // Below 20 N the ideal force has no direction: NaN (a gap), never a drawn 0.
  const std::string dat = read("wall_force_angle.dat");
  const auto angle = block(dat, "angle(F) - angle(F_{id})");
  const auto ideal = block(read("wall_force.dat"), "|F_{id}| (wall)");
  ASSERT_EQ(angle.size(), ideal.size());
  int gaps = 0;
  for (size_t k = 0; k < angle.size(); ++k) {
    if (std::stod(ideal[k][1]) <= 20.0) {
      EXPECT_EQ(angle[k][1], "NaN") << "t = " << angle[k][0];
      ++gaps;
    } else {
      EXPECT_NE(angle[k][1], "NaN") << "t = " << angle[k][0];
    }
  }
  EXPECT_GT(gaps, 0);
}

TEST_F(Figures, TunnelFigureShowsTheTunnelAndEveryTarget) {
  const std::string stem = path("tunnel");
  const CliRun r = run("simulate sophia3 --controller tunnel --json --out " + stem, false);
  ASSERT_EQ(r.status, 0) << r.out;
  const json j = json::parse(r.out);
  const std::string gp = read("tunnel_tunnel_path.gp");
  EXPECT_TRUE(has(gp, "set size ratio -1")) << gp;
  EXPECT_TRUE(has(gp, "title \"targets\"")) << gp;
  const std::string dat = read("tunnel_tunnel_path.dat");
  EXPECT_EQ(block(dat, "targets").size(), j.at("tunnel").at("tasks").get<size_t>());
  // Two circles of radius r per task, joined by their tangents.
  const auto tube = block(dat, "tunnel (r = 20 mm)");
  EXPECT_GE(tube.size(), 2 * 73 * j.at("tunnel").at("tasks").get<size_t>());
}

TEST_F(Figures, AreaAboveLevelStandsOutAndExitLabelsStayInside) {
  const std::string stem = path("map");
  const CliRun r = run("workspace ennaiem --index tension --area-above 0.8 --out " + stem, true);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string gp = read("map.gp");
  EXPECT_TRUE(has(gp, "set size ratio -1")) << gp;
  EXPECT_TRUE(has(gp, "lw 3.5")) << gp;
  EXPECT_TRUE(has(gp, "tension = 0.8 (bounds the area above)")) << gp;
  EXPECT_TRUE(fs::exists(path("map.highlight.dat")));
  EXPECT_FALSE(has(gp, "--wrench")) << gp;  // the title names the wrench, not the option
  EXPECT_TRUE(has(gp, "set xlabel \"x [mm]\"")) << gp;
  // Every exit label lies within the plotted ranges.
  const std::regex xr(R"(set xrange \[([-0-9.e+]+):([-0-9.e+]+)\])"),
      yr(R"(set yrange \[([-0-9.e+]+):([-0-9.e+]+)\])"),
      label(R"(set label \d+ ".*" at ([-0-9.e+]+),([-0-9.e+]+) )");
  std::smatch mx, my;
  ASSERT_TRUE(std::regex_search(gp, mx, xr));
  ASSERT_TRUE(std::regex_search(gp, my, yr));
  int labels = 0;
  for (std::sregex_iterator i(gp.begin(), gp.end(), label), e; i != e; ++i, ++labels) {
    const double x = std::stod((*i)[1]), y = std::stod((*i)[2]);
    EXPECT_GE(x, std::stod(mx[1]) - 1e-6);
    EXPECT_LE(x, std::stod(mx[2]) + 1e-6);
    EXPECT_GE(y, std::stod(my[1]) - 1e-6);
    EXPECT_LE(y, std::stod(my[2]) + 1e-6);
  }
  EXPECT_EQ(labels, 4);
}

TEST_F(Figures, DesignFiguresUseSubscripts) {
  const CliRun r = run("design adaptive --samples 20 --out " + path("adaptive"), true);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string f33 = read("adaptive/fig3_3.gp"), f38 = read("adaptive/fig3_8a.gp");
  EXPECT_TRUE(has(f33, "r_{REQ}")) << f33;
  EXPECT_TRUE(has(f33, " enhanced")) << f33;
  EXPECT_FALSE(has(f33, "r_REQ")) << f33;
  EXPECT_TRUE(has(f38, "κ(Ā)^{-1}_{min}")) << f38;
  EXPECT_FALSE(has(f38, "kappa")) << f38;
}

TEST_F(Figures, Fig9IsOverTimeWithTheCableNamesAndTMin) {
  const CliRun r = run(
      "design task --population 8 --generations 1 --seed 3 --quiet --out " + path("task"), true);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string gp = read("task/fig9a_tensions.gp");
  EXPECT_TRUE(has(gp, "set xlabel \"t [s]\"")) << gp;
  EXPECT_TRUE(has(gp, "T_{min}")) << gp;
  const std::vector<std::string> names = cableNames(path("task/design.yaml"));
  ASSERT_FALSE(names.empty());
  for (const std::string& c : names) {
    EXPECT_TRUE(has(gp, "title \"" + c + "\"")) << c << "\n" << gp;
  }
  // The abscissae are the trajectory's times (profile.csv's t column), not point numbers.
  std::ifstream csv(path("task/profile.csv"));
  std::string header, last, l;
  std::getline(csv, header);
  while (std::getline(csv, l))
    if (!l.empty()) last = l;
  const double tEnd = std::stod(last.substr(last.find(',') + 1));
  const auto c1 = block(read("task/fig9a_tensions.dat"), names[0]);
  ASSERT_FALSE(c1.empty());
  EXPECT_NEAR(std::stod(c1.back()[0]), tEnd, 1e-6);
  EXPECT_NE(std::stod(c1.back()[0]), static_cast<double>(c1.size() - 1));
}

TEST_F(Figures, DrawPlanarRobotWithTensions) {
  const json j = runJson("draw ennaiem --tensions --json --out " + path("e"));
  EXPECT_EQ(j.at("method"), "min-norm");
  for (const char* f : {"e.png", "e.svg"}) EXPECT_TRUE(fs::exists(path(f))) << f;
  const json show = runJson("show ennaiem --json");
  const auto& cables = show.at("cable_list");
  ASSERT_EQ(j.at("tensions").size(), cables.size());
  for (size_t i = 0; i < cables.size(); ++i) {
    const double f = j.at("tensions")[i].get<double>();
    EXPECT_GE(f, cables[i].at("f_min").get<double>() - 1e-9);
    EXPECT_LE(f, cables[i].at("f_max").get<double>() + 1e-9);
  }
  const std::string gp = read("e.gp");
  EXPECT_TRUE(has(gp, "set size ratio -1")) << gp;
  EXPECT_TRUE(has(gp, "lc palette")) << gp;
  EXPECT_TRUE(has(gp, "set cblabel 'cable tension [N]'")) << gp;
  EXPECT_TRUE(has(gp, "title \"pulleys\"")) << gp;
  EXPECT_TRUE(has(gp, "set title \"ennaiem at")) << gp;
  // One segment per cable, coloured by its tension (column 4).
  const size_t from = gp.find("$cables << EOD\n"), to = gp.find("EOD\n", from + 15);
  ASSERT_NE(from, std::string::npos);
  std::istringstream seg(gp.substr(from + 15, to - from - 15));
  std::vector<double> colour;
  for (std::string l; std::getline(seg, l);) {
    if (l.empty()) continue;
    std::istringstream w(l);
    double x, y, z, f;
    w >> x >> y >> z >> f;
    colour.push_back(f);
  }
  ASSERT_EQ(colour.size(), 2 * cables.size());
  for (size_t i = 0; i < cables.size(); ++i) {
    EXPECT_NEAR(colour[2 * i], j.at("tensions")[i].get<double>(), 1e-4);
  }
}

TEST_F(Figures, DrawSpatialRobotIn3dAndThreeProjections) {
  const json j = runJson("draw cube2 --json --out " + path("c"));
  EXPECT_TRUE(j.at("tensions").is_null());
  const std::string gp = read("c.gp");
  EXPECT_TRUE(has(gp, "set multiplot layout 2,2")) << gp;
  EXPECT_TRUE(has(gp, "set view equal xyz")) << gp;
  EXPECT_EQ(linesStarting(gp, "splot ").size(), 1u);
  EXPECT_EQ(linesStarting(gp, "plot ").size(), 3u);
  for (const char* l : {"set zlabel 'z [mm]'", "set xlabel \"y [mm]\"", "set ylabel \"z [mm]\""}) {
    EXPECT_TRUE(has(gp, l)) << l;
  }
}

TEST_F(Figures, DrawRejectsBadInputInTheDocumentedForm) {
  CliRun r = run("draw ennaiem --pose 1,2 --out " + path("bad"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "cablekit: error: --pose")) << r.out;
  r = run("draw ennaiem --blocks 1 --out " + path("bad"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.out, "cablekit: error:")) << r.out;
  EXPECT_FALSE(fs::exists(path("bad.png")));
}

TEST_F(Figures, AnimationPlaysInRealTimeAtMost25FramesASecond) {
  const std::string stem = path("anim");
  CliRun r =
      run("simulate ennaiem --exercise ennaiem_figure8 --duration 2 --animate " + stem, true);
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream gif(stem + ".gif", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(gif)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.substr(0, 6), "GIF89a");
  const size_t gce = bytes.find("\x21\xf9\x04");
  ASSERT_NE(gce, std::string::npos);
  EXPECT_EQ(static_cast<unsigned char>(bytes[gce + 4]), 4);  // 1/25 s per frame
  // 2 s at 25 fps, both ends included.
  const std::string gp = read("anim.gp");
  EXPECT_EQ(frameCount(gp), 51u);
  EXPECT_TRUE(has(gp, "t = 2 s")) << gp.substr(0, 2000);
  // A longer run keeps at most 250 frames, still in real time (whole hundredths per frame).
  r = run("simulate ennaiem --exercise ennaiem_figure8 --duration 11 --animate " + stem, true);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(frameCount(read("anim.gp")), 221u);  // 0.05 s apart over 11 s
}

}  // namespace
