// Tests of the robot-file loader (src/model/load.cpp, docs/robot-format.md).
//
// Error messages have the form  file:line:col: key 'a.b[1].c': problem  and every check below
// asserts the file, the key path and the problem; the LoaderFile tests write real files into a
// temporary directory and also assert the line. A failing test here means the loader is wrong:
// the expectations follow the spec, not the current implementation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "cablekit/cablekit.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using cablekit::Attachment;
using cablekit::FrameExit;
using cablekit::Guide;
using cablekit::MotionPattern;
using cablekit::RobotModel;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// ---------------------------------------------------------------------------------------------
// Helpers

/// The message of the cablekit::Error thrown by f; a marker text when f throws something else or
/// nothing (so that the assertions below print what actually happened).
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const cablekit::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<not a cablekit::Error but ") + typeid(e).name() + ": " + e.what() + ">";
  } catch (...) {
    return "<unknown exception>";
  }
  return "<no error: the robot loaded>";
}

std::string stringError(const std::string& yaml, const std::string& origin = "t.yaml") {
  return errorOf([&] { (void)cablekit::loadRobotFromString(yaml, origin); });
}

std::string fileError(const fs::path& p) {
  return errorOf([&] { (void)cablekit::loadRobotFile(p.string()); });
}

/// Checks that msg is "file:line:col: key 'key': ..." (line 0: any line or none) and contains
/// every problem text.
::testing::AssertionResult isError(const std::string& msg, const std::string& file, int line,
                                   const std::string& key,
                                   std::initializer_list<std::string> problems) {
  const std::string prefix = line > 0 ? file + ":" + std::to_string(line) + ":" : file + ":";
  if (msg.rfind(prefix, 0) != 0)
    return ::testing::AssertionFailure()
           << "expected the message to start with '" << prefix << "'\n  message: " << msg;
  if (line > 0) {
    // The column follows: digits then ": ".
    size_t i = prefix.size();
    const size_t start = i;
    while (i < msg.size() && std::isdigit(static_cast<unsigned char>(msg[i]))) ++i;
    if (i == start || msg.compare(i, 2, ": ") != 0)
      return ::testing::AssertionFailure()
             << "expected 'file:line:col: ' at the start\n  message: " << msg;
  }
  if (!key.empty() && msg.find("key '" + key + "':") == std::string::npos)
    return ::testing::AssertionFailure()
           << "expected the key path \"key '" << key << "'\"\n  message: " << msg;
  for (const auto& p : problems) {
    if (msg.find(p) == std::string::npos)
      return ::testing::AssertionFailure()
             << "expected the text \"" << p << "\"\n  message: " << msg;
  }
  return ::testing::AssertionSuccess();
}

/// 1-based line of the n-th occurrence of needle in text (0 when absent).
int lineOf(const std::string& text, const std::string& needle, int n = 1) {
  size_t pos = 0;
  for (int k = 0; k < n; ++k) {
    pos = text.find(needle, k == 0 ? 0 : pos + 1);
    if (pos == std::string::npos) return 0;
  }
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Replaces the single occurrence of from in text (fails the test when it is not there once).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the text";
  EXPECT_EQ(text.find(from, pos + 1), std::string::npos)
      << "test bug: '" << from << "' occurs twice";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

using cablekit::test::yamlFilesIn;

// ---------------------------------------------------------------------------------------------
// Valid base robots (flow style); tests replace one piece each.

/// A 2T robot: three eyelets around the origin.
const std::string k2T = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - {name: a, exit: {type: eyelet, point: [1, 0]}}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
const std::string k2TCableA = "{name: a, exit: {type: eyelet, point: [1, 0]}}";

/// A 3T robot: four eyelets of a tetrahedron.
const std::string k3T = R"(name: t
motion: spatial_point
workspace: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - {name: a, exit: {type: eyelet, point: [1, 0, -0.35]}}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866, -0.35]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866, -0.35]}}
  - {name: d, exit: {type: eyelet, point: [0, 0, 1]}}
)";
const std::string k3TCableA = "{name: a, exit: {type: eyelet, point: [1, 0, -0.35]}}";

/// A 2R3T robot: three cables to each end of the platform axis.
const std::string k2R3T = R"(name: t
motion: spatial_axis
workspace: {min_mm_deg: [-100, -100, -100, -20, -20], max_mm_deg: [100, 100, 100, 20, 20]}
defaults: {f_min: 1, f_max: 100}
cables:
  - {name: l1, exit: {type: eyelet, point_mm: [433, 0, -325]}, attachment: {point_mm: [0, 0, -60]}}
  - {name: l2, exit: {type: eyelet, point_mm: [-216.5, 375, -325]}, attachment: {point_mm: [0, 0, -60]}}
  - {name: l3, exit: {type: eyelet, point_mm: [-216.5, -375, -325]}, attachment: {point_mm: [0, 0, -60]}}
  - {name: u1, exit: {type: eyelet, point_mm: [433, 0, 325]}, attachment: {point_mm: [0, 0, 60]}}
  - {name: u2, exit: {type: eyelet, point_mm: [-216.5, 375, 325]}, attachment: {point_mm: [0, 0, 60]}}
  - {name: u3, exit: {type: eyelet, point_mm: [-216.5, -375, 325]}, attachment: {point_mm: [0, 0, 60]}}
)";

/// Twelve eyelet lines for cable-count tests (names c1..c12).
std::string eyeletCables(int n, bool planar) {
  std::string s = "cables:\n";
  for (int i = 1; i <= n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    s += "  - {name: c" + std::to_string(i) + ", exit: {type: eyelet, point: [" +
         std::to_string(std::cos(a)) + ", " + std::to_string(std::sin(a)) +
         (planar ? "" : ", 0.5") + "]}}\n";
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Tests on real files in a temporary directory: file name and line number.

class LoaderFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("cablekit_loader_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// Writes text to dir/name and returns the path.
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

TEST_F(LoaderFile, UnknownKeySuggestsClosestValidKey) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit:
      type: pulley
      centre: [1, 0]
      radus: 0.03
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("unknown_key.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "radus:"), "cables[0].exit.radus",
                      {"unknown key", "did you mean 'radius'?"}));
}

TEST_F(LoaderFile, UnknownTopLevelKeySuggestsClosest) {
  const std::string y = replaced(k2T, "workspace:", "workspce:");
  const auto p = write("top.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "workspce:"), "workspce",
                      {"unknown key", "did you mean 'workspace'?"}));
}

TEST_F(LoaderFile, MissingFMaxPointsAtTheCable) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1}
cables:
  - {name: a, exit: {type: eyelet, point: [1, 0]}, f_max: 100}
  - name: b
    exit: {type: eyelet, point: [-0.5, 0.866]}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}, f_max: 100}
)";
  const auto p = write("missing_fmax.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "name: b"), "cables[1].f_max",
                      {"missing (required)"}));
}

TEST_F(LoaderFile, MissingPulleyCentrePointsAtTheExit) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit:
      type: pulley
      radius: 0.03
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("missing_centre.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "type: pulley"), "cables[0].exit.centre",
                      {"missing (required; give 'centre' or 'centre_mm')"}));
}

TEST_F(LoaderFile, StringWhereNumberGoes) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - {name: a, exit: {type: eyelet, point: [1, 0]}}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - name: c
    exit: {type: eyelet, point: [-0.5, -0.866]}
    f_max: lots
)";
  const auto p = write("string_number.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "f_max: lots"), "cables[2].f_max",
                      {"expected a number, got 'lots'"}));
}

TEST_F(LoaderFile, InfinityRejected) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit:
      type: pulley
      centre: [1, 0]
      radius: .inf
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("inf.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "radius: .inf"), "cables[0].exit.radius",
                      {"expected a finite number, got '.inf'"}));
}

TEST_F(LoaderFile, NegativeRadiusRejected) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit:
      type: pulley
      centre: [1, 0]
      radius: -0.03
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("neg_radius.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "radius: -0.03"), "cables[0].exit.radius",
                      {"must be > 0", "-0.03"}));
}

TEST_F(LoaderFile, FMinNotBelowFMaxPointsAtFMax) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
cables:
  - {name: a, exit: {type: eyelet, point: [1, 0]}, f_min: 1, f_max: 100}
  - name: b
    exit: {type: eyelet, point: [-0.5, 0.866]}
    f_min: 10
    f_max: 10
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}, f_min: 1, f_max: 100}
)";
  const auto p = write("fmin_fmax.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "f_max: 10\n"), "cables[1].f_max",
                      {"must exceed f_min = 10, got 10"}));
}

TEST_F(LoaderFile, BlockHomeOutsideGuidePointsAtHome) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
blocks:
  - name: slider
    guide: {type: line, origin: [0, -0.5], direction: [1, 0], min: -0.2, max: 0.2}
    home: 0.5
cables:
  - {name: a, exit: {type: eyelet, point: [1, 0], block: slider}}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("block_home.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "home: 0.5"), "blocks[0].home",
                      {"0.5 is outside the guide travel [-0.2, 0.2]"}));
}

TEST_F(LoaderFile, HomeOutsideWorkspacePointsAtHome) {
  const std::string y = replaced(k2T, "defaults:", "home: [0.05, 0.5]\ndefaults:");
  const auto p = write("home.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "home:"), "home",
                      {"coordinate y = 0.5 lies outside the workspace box [-0.1, 0.1]"}));
}

TEST_F(LoaderFile, DuplicateCableNamePointsAtSecondName) {
  const std::string y = replaced(k2T, "{name: c,", "{name: a,");
  const auto p = write("dup_cable.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "{name: a,", 2), "cables[2].name",
                      {"duplicate cable name 'a'"}));
}

TEST_F(LoaderFile, DuplicateYamlKeyPointsAtSecondKey) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
cables:
  - name: a
    exit: {type: eyelet, point: [1, 0]}
    f_min: 1
    f_max: 100
    f_max: 200
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}, f_min: 1, f_max: 100}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}, f_min: 1, f_max: 100}
)";
  const auto p = write("dup_key.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "f_max: 200"), "cables[0].f_max",
                      {"duplicate key"}));
}

TEST_F(LoaderFile, DuplicateTopLevelKey) {
  const std::string y = k2T + "name: u\n";
  const auto p = write("dup_top.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "name: u"), "name", {"duplicate key"}));
}

TEST_F(LoaderFile, TooFewCablesForMotionPattern) {
  const std::string y = R"(name: t
motion: planar_rigid
workspace: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables: [{name: a, exit: {type: eyelet, point: [1, 0]}}, {name: b, exit: {type: eyelet, point: [-1, 0]}}]
)";
  const auto p = write("two_cables.yaml", y);
  EXPECT_TRUE(isError(
      fileError(p), p.string(), lineOf(y, "cables:"), "cables",
      {"2 cables cannot control the 3 DOF of motion pattern planar_rigid (1R2T)", "at least 3"}));
}

TEST_F(LoaderFile, SwivelPulleyRejectedInPlanar) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit:
      type: swivel_pulley
      point: [1, 0]
      axis: [-1, 0, 0]
      radius: 0.03
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("swivel_planar.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "type: swivel_pulley"),
                      "cables[0].exit.type", {"swivel pulleys are for spatial robots"}));
}

TEST_F(LoaderFile, FixedPlanePulleyRejectedInSpatial) {
  const std::string y = R"(name: t
motion: spatial_point
workspace: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit:
      type: pulley
      centre: [1, 0, -0.35]
      radius: 0.03
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866, -0.35]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866, -0.35]}}
  - {name: d, exit: {type: eyelet, point: [0, 0, 1]}}
)";
  const auto p = write("pulley_spatial.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "type: pulley"), "cables[0].exit.type",
                      {"fixed-plane pulley cannot follow a spatial platform", "swivel_pulley"}));
}

TEST_F(LoaderFile, AxisAttachmentOffTheAxisRejected) {
  std::string y = replaced(
      k2R3T,
      "  - {name: u3, exit: {type: eyelet, point_mm: [-216.5, -375, 325]}, attachment: {point_mm: "
      "[0, 0, 60]}}\n",
      "  - name: u3\n    exit: {type: eyelet, point_mm: [-216.5, -375, 325]}\n    attachment:\n"
      "      point_mm: [10, 0, 60]\n");
  const auto p = write("axis_off.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "point_mm: [10, 0, 60]"),
                      "cables[5].attachment.point_mm", {"spatial_axis (2R3T)", "x = y = 0"}));
}

TEST_F(LoaderFile, InvalidYamlSyntaxReportsTheLine) {
  const std::string y = "name: t\nmotion: planar_point\nworkspace: {min: [0, 0]}: x\ncables: []\n";
  const auto p = write("syntax.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), 3, "", {"not valid YAML"}));
}

TEST_F(LoaderFile, TabIndentationReportsTheLine) {
  const std::string y = "name: t\nmotion: planar_point\n\tworkspace: {}\n";
  const auto p = write("tab.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), 3, "", {"not valid YAML"}));
}

TEST_F(LoaderFile, EmptyFile) {
  const auto p = write("empty.yaml", "");
  EXPECT_TRUE(isError(fileError(p), p.string(), 0, "", {"empty"}));
  const auto q = write("comments.yaml", "# nothing but a comment\n\n");
  EXPECT_TRUE(isError(fileError(q), q.string(), 0, "", {"empty"}));
}

TEST_F(LoaderFile, MissingFileNamed) {
  const fs::path p = dir_ / "does_not_exist.yaml";
  EXPECT_TRUE(isError(fileError(p), p.string(), 0, "", {"cannot open"}));
}

TEST_F(LoaderFile, UnknownBlockNameSuggestsClosest) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
blocks:
  - {name: slider, guide: {type: line, origin: [0, -0.5], direction: [1, 0], min: -0.2, max: 0.2}}
  - {name: arm, guide: {type: arc, centre: [0, 0], radius: 0.6, start: [0, 1], min_deg: -30, max_deg: 30}}
cables:
  - name: a
    exit:
      type: eyelet
      point: [1, 0]
      block: slidr
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("block_name.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "block: slidr"), "cables[0].exit.block",
                      {"no block 'slidr'", "did you mean 'slider'?"}));
}

TEST_F(LoaderFile, PlanarZNonZeroRejected) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit:
      type: eyelet
      point: [1, 0, 0.5]
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("planar_z.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "point: [1, 0, 0.5]"),
                      "cables[0].exit.point", {"planar robots need z = 0"}));
}

TEST_F(LoaderFile, NegativeWinchDrumRadiusPointsAtTheValue) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit: {type: eyelet, point: [1, 0]}
    winch:
      gear_ratio: 2
      drum_radius: -0.01
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("winch.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "drum_radius: -0.01"),
                      "cables[0].winch.drum_radius", {"must be >= 0"}));
}

TEST_F(LoaderFile, NegativeSpringFreeLengthPointsAtTheValue) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - name: a
    exit: {type: eyelet, point: [1, 0]}
    spring:
      stiffness: 1000
      free_length: -0.01
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const auto p = write("spring.yaml", y);
  EXPECT_TRUE(isError(fileError(p), p.string(), lineOf(y, "free_length: -0.01"),
                      "cables[0].spring.free_length", {"must be >= 0"}));
}

TEST_F(LoaderFile, ErrorsNameTheFileGivenToLoadRobot) {
  const std::string y = replaced(k2T, "planar_point", "planar_pint");
  const auto p = write("via_load_robot.yaml", y);
  const std::string msg = errorOf([&] { (void)cablekit::loadRobot(p.string()); });
  EXPECT_TRUE(isError(msg, p.string(), lineOf(y, "planar_pint"), "motion",
                      {"did you mean 'planar_point'?"}));
}

// ---------------------------------------------------------------------------------------------
// Error messages from loadRobotFromString (origin, key path and problem).

TEST(LoaderErrors, UnknownKeyInDefaultsSuggestsClosest) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "f_max: 100}", "f_mx: 100}")), "t.yaml", 0,
                      "defaults.f_mx", {"unknown key", "did you mean 'f_max'?"}));
}

TEST(LoaderErrors, UnknownKeyInCableSuggestsClosest) {
  EXPECT_TRUE(isError(
      stringError(replaced(k2T, k2TCableA, "{name: a, exti: {type: eyelet, point: [1, 0]}}")),
      "t.yaml", 0, "cables[0].exti", {"unknown key", "did you mean 'exit'?"}));
}

TEST(LoaderErrors, UnknownKeyListsTheValidKeys) {
  const std::string msg =
      stringError(replaced(k2T, k2TCableA, "{name: a, exit: {type: eyelet, pint: [1, 0]}}"));
  EXPECT_TRUE(isError(msg, "t.yaml", 0, "cables[0].exit.pint",
                      {"did you mean 'point'?", "point_mm", "block"}));
}

TEST(LoaderErrors, MissingName) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "name: t\n", "")), "t.yaml", 1, "name",
                      {"missing (required)"}));
}

TEST(LoaderErrors, MissingMotion) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "motion: planar_point\n", "")), "t.yaml", 0,
                      "motion", {"missing (required)"}));
}

TEST(LoaderErrors, MissingCables) {
  const std::string y = k2T.substr(0, k2T.find("cables:"));
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables", {"missing (required)"}));
}

TEST(LoaderErrors, MissingWorkspace) {
  EXPECT_TRUE(
      isError(stringError(replaced(k2T, "workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}\n", "")),
              "t.yaml", 0, "workspace", {"missing (required)"}));
}

TEST(LoaderErrors, MissingWorkspaceMax) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, ", max: [0.1, 0.1]}", "}")), "t.yaml", 0,
                      "workspace.max", {"missing (required; give 'max' or 'max_mm_deg')"}));
}

TEST(LoaderErrors, MissingFMaxWithoutDefaults) {
  EXPECT_TRUE(isError(
      stringError(replaced(k2T, "defaults: {f_min: 1, f_max: 100}", "defaults: {f_min: 1}")),
      "t.yaml", 0, "cables[0].f_max", {"missing (required)"}));
}

TEST(LoaderErrors, MissingExit) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, k2TCableA, "{name: a}")), "t.yaml", 0,
                      "cables[0].exit", {"missing (required)"}));
}

TEST(LoaderErrors, MissingCableName) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "{name: a, ", "{")), "t.yaml", 0, "cables[0].name",
                      {"missing (required)"}));
}

TEST(LoaderErrors, MissingExitType) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, k2TCableA, "{name: a, exit: {point: [1, 0]}}")),
                      "t.yaml", 0, "cables[0].exit.type",
                      {"missing", "eyelet, pulley or swivel_pulley"}));
}

TEST(LoaderErrors, MissingSwivelAxis) {
  EXPECT_TRUE(
      isError(stringError(replaced(
                  k3T, k3TCableA,
                  "{name: a, exit: {type: swivel_pulley, point: [1, 0, -0.35], radius: 0.03}}")),
              "t.yaml", 0, "cables[0].exit.axis", {"missing (required)"}));
}

TEST(LoaderErrors, MissingGuide) {
  const std::string y = replaced(k2T, "defaults:", "blocks: [{name: s}]\ndefaults:");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "blocks[0].guide", {"missing (required)"}));
}

TEST(LoaderErrors, MappingWhereListGoes) {
  const std::string y = k2T.substr(0, k2T.find("cables:")) +
                        "cables: {name: a, exit: {type: eyelet, point: [1, 0]}}\n";
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables", {"expected a list, got a mapping"}));
  EXPECT_TRUE(isError(stringError(replaced(k2T, "point: [1, 0]", "point: {x: 1, y: 0}")), "t.yaml",
                      0, "cables[0].exit.point", {"expected a list of numbers, got a mapping"}));
}

TEST(LoaderErrors, ListWhereMappingGoes) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}",
                                           "workspace: [[-0.1, -0.1], [0.1, 0.1]]")),
                      "t.yaml", 0, "workspace", {"expected a mapping, got a list"}));
  EXPECT_TRUE(isError(stringError(replaced(k2T, k2TCableA, "{name: a, exit: [eyelet, 1, 0]}")),
                      "t.yaml", 0, "cables[0].exit", {"expected a mapping, got a list"}));
}

TEST(LoaderErrors, ListWhereTextGoes) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "name: t", "name: [t]")), "t.yaml", 0, "name",
                      {"expected text, got a list"}));
}

TEST(LoaderErrors, ListWhereExitTypeGoesIsCalledAList) {
  // A non-text type is not "missing": the message should say what was found.
  const std::string msg =
      stringError(replaced(k2T, "type: eyelet, point: [1, 0]", "type: [eyelet], point: [1, 0]"));
  EXPECT_TRUE(isError(msg, "t.yaml", 0, "cables[0].exit.type", {"a list"}));
}

TEST(LoaderErrors, NullWhereNumberGoes) {
  // The value is in defaults (line 4 of k2T): the defaults key is at fault.
  EXPECT_TRUE(isError(stringError(replaced(k2T, "f_max: 100", "f_max: ~")), "t.yaml",
                      lineOf(k2T, "defaults:"), "defaults.f_max",
                      {"expected a number, got nothing (null)"}));
}

TEST(LoaderErrors, NanRejected) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "f_min: 1", "f_min: .nan")), "t.yaml",
                      lineOf(k2T, "defaults:"), "defaults.f_min",
                      {"expected a finite number, got '.nan'"}));
}

TEST(LoaderErrors, NegativeInfinityInPoseRejected) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "min: [-0.1, -0.1]", "min: [-.inf, -0.1]")),
                      "t.yaml", 0, "workspace.min[0]", {"expected a finite number, got '-.inf'"}));
}

TEST(LoaderErrors, OverflowingNumberRejected) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "f_max: 100", "f_max: 1e999")), "t.yaml",
                      lineOf(k2T, "defaults:"), "defaults.f_max", {"'1e999'"}));
}

TEST(LoaderErrors, WrongVectorLength) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "point: [1, 0]", "point: [1]")), "t.yaml", 0,
                      "cables[0].exit.point", {"expected 2 to 3 numbers, got 1"}));
  EXPECT_TRUE(isError(stringError(replaced(k3T, "point: [1, 0, -0.35]", "point: [1, 0]")), "t.yaml",
                      0, "cables[0].exit.point", {"expected 3 numbers, got 2"}));
}

TEST(LoaderErrors, PoseWithWrongCoordinateCount) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", "home: [0, 0, 0]\ndefaults:")),
                      "t.yaml", 0, "home", {"motion pattern 2T has 2 coordinates (x, y), got 3"}));
}

TEST(LoaderErrors, NegativeRadiusGivenInMmNamesTheKeyWritten) {
  const std::string y =
      replaced(k2T, k2TCableA, "{name: a, exit: {type: pulley, centre: [1, 0], radius_mm: -5}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.radius_mm", {"must be > 0"}));
}

TEST(LoaderErrors, ZeroRadiusRejected) {
  const std::string y =
      replaced(k2T, k2TCableA, "{name: a, exit: {type: pulley, centre: [1, 0], radius: 0}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.radius", {"must be > 0"}));
}

TEST(LoaderErrors, FMaxBelowFMin) {
  EXPECT_TRUE(isError(
      stringError(replaced(k2T, k2TCableA,
                           "{name: a, exit: {type: eyelet, point: [1, 0]}, f_min: 50, f_max: 20}")),
      "t.yaml", 0, "cables[0].f_max", {"must exceed f_min = 50, got 20"}));
}

TEST(LoaderErrors, NegativeFMin) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "f_min: 1", "f_min: -1")), "t.yaml",
                      lineOf(k2T, "defaults:"), "defaults.f_min",
                      {"must be >= 0, got -1", "cable 'a'"}));
}

TEST(LoaderErrors, NegativeMass) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", "platform: {mass: -1}\ndefaults:")),
                      "t.yaml", 0, "platform.mass", {"must be >= 0"}));
}

TEST(LoaderErrors, TiltBeyondNinetyDegrees) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", "plane_tilt: 1.6\ndefaults:")),
                      "t.yaml", 0, "plane_tilt", {"must be within [-90, 90] degrees"}));
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", "plane_tilt_deg: 95\ndefaults:")),
                      "t.yaml", 0, "plane_tilt_deg", {"must be within [-90, 90] degrees"}));
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", "plane_tilt_deg: -90.5\ndefaults:")),
                      "t.yaml", 0, "plane_tilt_deg", {"must be within [-90, 90] degrees"}));
}

TEST(LoaderErrors, TiltOfExactlyNinetyDegreesAccepted) {
  for (const char* t : {"90", "-90"}) {
    const RobotModel m = cablekit::loadRobotFromString(
        replaced(k2T, "defaults:", std::string("plane_tilt_deg: ") + t + "\ndefaults:"));
    EXPECT_DOUBLE_EQ(std::abs(m.planeTilt()), std::numbers::pi / 2) << t;
  }
}

TEST(LoaderErrors, BlockHomeOutsideGuide) {
  const std::string arc =
      "blocks: [{name: arm, guide: {type: arc, centre: [0, 0], radius: 0.6, min_deg: -30, max_deg: "
      "30}, "
      "home_deg: 31}]\ndefaults:";
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", arc)), "t.yaml", 0,
                      "blocks[0].home_deg", {"outside the guide travel"}));
}

TEST(LoaderErrors, WorkspaceMinNotBelowMax) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "max: [0.1, 0.1]", "max: [0.1, -0.1]")), "t.yaml",
                      0, "workspace", {"min y must be below max"}));
}

TEST(LoaderErrors, DuplicateCableName) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "{name: b,", "{name: a,")), "t.yaml", 0,
                      "cables[1].name", {"duplicate cable name 'a'"}));
}

TEST(LoaderErrors, EmptyCableNameRejectedWithKey) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "{name: a,", "{name: '',")), "t.yaml", 0,
                      "cables[0].name", {"empty"}));
}

TEST(LoaderErrors, DuplicateBlockName) {
  const std::string b =
      "blocks:\n  - {name: s, guide: {type: line, origin: [0, 0], direction: [1, 0], min: -1, max: "
      "1}}\n"
      "  - {name: s, guide: {type: line, origin: [0, 0], direction: [0, 1], min: -1, max: 1}}\n"
      "defaults:";
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", b)), "t.yaml", 0, "blocks[1].name",
                      {"duplicate block name 's'"}));
}

TEST(LoaderErrors, DuplicateYamlKeyInFlowMapping) {
  EXPECT_TRUE(isError(
      stringError(replaced(k2T, "{f_min: 1, f_max: 100}", "{f_min: 1, f_max: 100, f_min: 2}")),
      "t.yaml", 4, "defaults.f_min", {"duplicate key"}));
}

TEST(LoaderErrors, TwoCablesCannotControlPlanarRigid) {
  const std::string y =
      replaced(replaced(k2T, "planar_point", "planar_rigid"),
               "  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}\n", "");
  const std::string y3 = replaced(y, "max: [0.1, 0.1]}", "max: [0.1, 0.1, 0.1]}");
  EXPECT_TRUE(isError(stringError(replaced(y3, "min: [-0.1, -0.1]", "min: [-0.1, -0.1, -0.1]")),
                      "t.yaml", 0, "cables",
                      {"2 cables cannot control the 3 DOF of motion pattern planar_rigid (1R2T)"}));
}

TEST(LoaderErrors, FiveCablesCannotControlSpatialRigid) {
  const std::string y =
      "name: t\nmotion: spatial_rigid\nworkspace: {min: [-1, -1, -1, -1, -1, -1], max: [1, 1, 1, "
      "1, 1, 1]}\n"
      "defaults: {f_min: 1, f_max: 100}\n" +
      eyeletCables(5, false);
  EXPECT_TRUE(isError(
      stringError(y), "t.yaml", 0, "cables",
      {"5 cables cannot control the 6 DOF of motion pattern spatial_rigid (3R3T)", "at least 6"}));
}

TEST(LoaderErrors, ZeroAndThirteenCables) {
  const std::string head = k2T.substr(0, k2T.find("cables:"));
  EXPECT_TRUE(
      isError(stringError(head + "cables: []\n"), "t.yaml", 0, "cables", {"at least one cable"}));
  EXPECT_TRUE(isError(stringError(head + eyeletCables(13, true)), "t.yaml", 0, "cables",
                      {"13 cables given, at most 12 supported"}));
  EXPECT_NO_THROW((void)cablekit::loadRobotFromString(head + eyeletCables(12, true)))
      << "12 cables is allowed";
}

TEST(LoaderErrors, UnknownMotionPatternSuggestsClosest) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "planar_point", "planar_rigd")), "t.yaml", 2,
                      "motion",
                      {"unknown motion pattern 'planar_rigd'", "did you mean 'planar_rigid'?",
                       "spatial_axis (2R3T)"}));
}

TEST(LoaderErrors, UnknownMotionAliasSuggestsTheAlias) {
  // A mistyped short name (wrong case) should be matched against the aliases too.
  const std::string msg = stringError(replaced(k3T, "spatial_point", "3t"));
  EXPECT_TRUE(isError(msg, "t.yaml", 2, "motion", {"unknown motion pattern '3t'"}));
  EXPECT_TRUE(msg.find("did you mean '3T'?") != std::string::npos ||
              msg.find("did you mean 'spatial_point'?") != std::string::npos)
      << msg;
}

TEST(LoaderErrors, MotionAliasesAccepted) {
  const std::vector<std::pair<std::string, MotionPattern>> cases = {
      {"2T", MotionPattern::PlanarPoint}, {"planar_point", MotionPattern::PlanarPoint}};
  for (const auto& [name, m] : cases)
    EXPECT_EQ(cablekit::loadRobotFromString(replaced(k2T, "planar_point", name)).motion(), m)
        << name;
  EXPECT_EQ(cablekit::loadRobotFromString(replaced(k3T, "spatial_point", "3T")).motion(),
            MotionPattern::SpatialPoint);
  EXPECT_EQ(cablekit::loadRobotFromString(replaced(k2R3T, "spatial_axis", "2R3T")).motion(),
            MotionPattern::SpatialAxis);
}

TEST(LoaderErrors, BothRadiusAndRadiusMm) {
  const std::string y =
      replaced(k2T, k2TCableA,
               "{name: a, exit: {type: pulley, centre: [1, 0], radius: 0.03, radius_mm: 30}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.radius_mm",
                      {"give either 'radius' or 'radius_mm', not both"}));
}

TEST(LoaderErrors, BothPointAndPointMm) {
  const std::string y = replaced(k2T, "point: [1, 0]", "point: [1, 0], point_mm: [1000, 0]");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.point_mm",
                      {"give either 'point' or 'point_mm', not both"}));
}

TEST(LoaderErrors, BothHomeAndHomeMmDeg) {
  const std::string y = replaced(k2T, "defaults:", "home: [0, 0]\nhome_mm_deg: [0, 0]\ndefaults:");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "home_mm_deg",
                      {"give either 'home' or 'home_mm_deg', not both"}));
}

TEST(LoaderErrors, BothTiltAndTiltDeg) {
  const std::string y = replaced(k2T, "defaults:", "plane_tilt: 0.1\nplane_tilt_deg: 5\ndefaults:");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "plane_tilt_deg",
                      {"give either 'plane_tilt' or 'plane_tilt_deg', not both"}));
}

TEST(LoaderErrors, BothReferenceAndReferenceDeg) {
  const std::string y = replaced(k2T, k2TCableA,
                                 "{name: a, exit: {type: pulley, centre: [1, 0], radius: 0.03, "
                                 "reference: [0, 1], reference_deg: 90}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.reference_deg",
                      {"give either 'reference' or 'reference_deg', not both"}));
}

TEST(LoaderErrors, BlockHomeInWrongUnitRejected) {
  // A line guide's coordinate is a length: home_deg would be silently ignored.
  const std::string line =
      "blocks: [{name: s, guide: {type: line, origin: [0, 0], direction: [1, 0], min: -1, max: 1}, "
      "home_deg: 10}]\n"
      "defaults:";
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", line)), "t.yaml", 0,
                      "blocks[0].home_deg", {}));
  // An arc guide's coordinate is an angle: home_mm would be silently ignored.
  const std::string arc =
      "blocks: [{name: s, guide: {type: arc, centre: [0, 0], radius: 1, min: -1, max: 1}, home_mm: "
      "10}]\ndefaults:";
  EXPECT_TRUE(
      isError(stringError(replaced(k2T, "defaults:", arc)), "t.yaml", 0, "blocks[0].home_mm", {}));
}

TEST(LoaderErrors, UnknownExitTypeSuggestsClosest) {
  EXPECT_TRUE(isError(
      stringError(replaced(k2T, "type: eyelet, point: [1, 0]", "type: pully, point: [1, 0]")),
      "t.yaml", 0, "cables[0].exit.type", {"unknown exit type 'pully'", "did you mean 'pulley'?"}));
}

TEST(LoaderErrors, UnknownAttachmentTypeSuggestsClosest) {
  const std::string y = replaced(
      k2T, k2TCableA,
      "{name: a, exit: {type: eyelet, point: [1, 0]}, attachment: {type: circel, radius: 1}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].attachment.type",
                      {"unknown attachment type 'circel'", "did you mean 'circle'?"}));
}

TEST(LoaderErrors, UnknownGuideTypeSuggestsClosest) {
  const std::string b =
      "blocks: [{name: s, guide: {type: lin, origin: [0, 0], direction: [1, 0], min: -1, max: "
      "1}}]\ndefaults:";
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", b)), "t.yaml", 0,
                      "blocks[0].guide.type",
                      {"unknown guide type 'lin'", "did you mean 'line'?"}));
}

TEST(LoaderErrors, BadCircleSense) {
  const std::string y = replaced(k2T, k2TCableA,
                                 "{name: a, exit: {type: eyelet, point: [1, 0]}, attachment: "
                                 "{type: circle, radius: 0.1, sense: clockwise}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].attachment.sense",
                      {"expected ccw or cw, got 'clockwise'"}));
}

TEST(LoaderErrors, CircleAttachmentRejectedInSpatial) {
  const std::string y = replaced(k3T, k3TCableA,
                                 "{name: a, exit: {type: eyelet, point: [1, 0, -0.35]}, "
                                 "attachment: {type: circle, radius: 0.1}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].attachment.type",
                      {"circle attachments need a planar"}));
}

TEST(LoaderErrors, PulleyReferenceParallelToAxis) {
  const std::string y = replaced(
      k2T, k2TCableA,
      "{name: a, exit: {type: pulley, centre: [1, 0], radius: 0.03, reference: [0, 0, 1]}}");
  EXPECT_TRUE(
      isError(stringError(y), "t.yaml", 0, "cables[0].exit.reference", {"must not be parallel"}));
}

TEST(LoaderErrors, ZeroDirectionRejected) {
  const std::string y = replaced(k3T, k3TCableA,
                                 "{name: a, exit: {type: swivel_pulley, point: [1, 0, -0.35], "
                                 "radius: 0.03, axis: [0, 0, 0]}}");
  EXPECT_TRUE(
      isError(stringError(y), "t.yaml", 0, "cables[0].exit.axis", {"must be a non-zero vector"}));
}

TEST(LoaderErrors, PlanarPulleyAxisMustBeAlongZ) {
  const std::string y = replaced(k2T, k2TCableA,
                                 "{name: a, exit: {type: pulley, centre: [1, 0], radius: 0.03, "
                                 "axis: [0, 1, 0], reference: [1, 0]}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.axis", {"[0,0,1] or [0,0,-1]"}));
}

TEST(LoaderErrors, FractionalEncoderCounts) {
  const std::string y = replaced(k2T, "f_max: 100}", "f_max: 100, winch: {counts_per_turn: 2.5}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", lineOf(y, "defaults:"),
                      "defaults.winch.counts_per_turn", {"whole number"}));
}

TEST(LoaderErrors, MotorLimitsMustBePositive) {
  for (const char* key : {"max_torque", "max_speed", "max_speed_rpm", "brake_torque"}) {
    SCOPED_TRACE(key);
    const std::string y = replaced(
        k2T, "f_max: 100}", std::string("f_max: 100, winch: {drum_radius: 0.01, ") + key + ": 0}}");
    EXPECT_TRUE(isError(stringError(y), "t.yaml", lineOf(y, "defaults:"),
                        std::string("defaults.winch.") + key, {"must be > 0, got 0"}));
  }
  const std::string both =
      replaced(k2T, "f_max: 100}", "f_max: 100, winch: {max_speed: 10, max_speed_rpm: 100}}");
  EXPECT_TRUE(isError(stringError(both), "t.yaml", lineOf(both, "defaults:"),
                      "defaults.winch.max_speed_rpm",
                      {"give either 'max_speed' or 'max_speed_rpm', not both"}));
  const std::string word = replaced(k2T, "f_max: 100}", "f_max: 100, winch: {max_torque: lots}}");
  EXPECT_TRUE(isError(stringError(word), "t.yaml", lineOf(word, "defaults:"),
                      "defaults.winch.max_torque", {"expected a number"}));
}

TEST(LoaderErrors, BlockAxisLimitsMustBePositive) {
  const std::string base = replaced(k2T, "cables:",
                                    "blocks:\n  - {name: lower, guide: {type: line, origin: [0, "
                                    "-0.3], direction: [1, 0], min: -0.2, max: 0.2}, home: 0, "
                                    "LIMIT}\ncables:");
  for (const char* key : {"max_speed", "max_acceleration"}) {
    SCOPED_TRACE(key);
    const std::string y = replaced(base, "LIMIT", std::string(key) + ": -2");
    EXPECT_TRUE(isError(stringError(y), "t.yaml", lineOf(y, "blocks:") + 1,
                        std::string("blocks[0].") + key, {"must be > 0, got -2"}));
  }
}

TEST(LoaderErrors, InvalidRobotName) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "name: t", "name: My Robot")), "t.yaml", 1, "name",
                      {"a-z, 0-9, '_' and '-'"}));
}

TEST(LoaderErrors, TopLevelNotAMapping) {
  EXPECT_TRUE(
      isError(stringError("hello\n"), "t.yaml", 1, "", {"expected a mapping, got 'hello'"}));
  EXPECT_TRUE(
      isError(stringError("- a\n- b\n"), "t.yaml", 1, "", {"expected a mapping, got a list"}));
}

TEST(LoaderErrors, InvalidYamlSyntaxReportsLine) {
  EXPECT_TRUE(isError(stringError("name: t\nmotion: [planar_point\nworkspace: x\n", "bad.yaml"),
                      "bad.yaml", 0, "", {"not valid YAML"}));
  EXPECT_TRUE(isError(stringError("name: t\nmotion: planar_point: x\n", "bad.yaml"), "bad.yaml", 2,
                      "", {"not valid YAML"}));
}

TEST(LoaderErrors, EmptyDocument) {
  EXPECT_TRUE(isError(stringError("", "e.yaml"), "e.yaml", 0, "", {"empty"}));
  EXPECT_TRUE(
      isError(stringError("   \n\n# only a comment\n", "e.yaml"), "e.yaml", 0, "", {"empty"}));
  EXPECT_TRUE(isError(stringError("---\n...\n", "e.yaml"), "e.yaml", 0, "", {"empty"}));
}

TEST(LoaderErrors, SecondYamlDocumentRejected) {
  // A robot file holds one document; anything after '---' would otherwise be silently ignored,
  // even when it is not valid YAML.
  const std::string msg = stringError(k2T + "---\nname: [\n");
  EXPECT_NE(msg, "<no error: the robot loaded>")
      << "a second (broken) document was silently ignored";
  EXPECT_TRUE(isError(msg, "t.yaml", 0, "", {}));
  EXPECT_NE(stringError(k2T + "---\n" + replaced(k2T, "name: t", "name: u")),
            "<no error: the robot loaded>")
      << "a file with two robots was accepted";
}

TEST(LoaderErrors, ModelErrorsStillNameTheOrigin) {
  // Even a problem found by RobotModel's own validation must name the file it came from.
  const std::string y = replaced(
      k2T, k2TCableA,
      "{name: a, exit: {type: swivel_pulley, point: [1, 0], axis: [-1, 0, 0], radius: 0.03}}");
  const std::string msg = stringError(y, "origin.yaml");
  EXPECT_EQ(msg.rfind("origin.yaml:", 0), 0u) << msg;
}

TEST(LoaderErrors, HugeButValidAxisIsNormalised) {
  // [0, 0, 1e200] is a perfectly good direction; normalising it must not overflow to zero.
  const std::string y = replaced(
      k2T, k2TCableA,
      "{name: a, exit: {type: pulley, centre: [1, 0], radius: 0.03, axis: [0, 0, 1e200]}}");
  const std::string msg = stringError(y);
  ASSERT_EQ(msg, "<no error: the robot loaded>");
  const RobotModel m = cablekit::loadRobotFromString(y);
  EXPECT_NEAR(m.cable(0).exit.axis.z(), 1.0, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Unit suffixes give exactly the SI values.

TEST(LoaderUnits, SuffixesGiveSIValues) {
  const std::string y = R"(name: units
motion: planar_rigid
plane_tilt_deg: 30
platform: {mass: 2, com_mm: [10, 20], inertia: [0, 0, 0.1]}
home_mm_deg: [10, -20, 15]
workspace: {min_mm_deg: [-100, -100, -20], max_mm_deg: [100, 100, 20]}
blocks:
  - {name: slider, guide: {type: line, origin_mm: [0, -500], direction: [1, 0], min_mm: -200, max_mm: 200}, home_mm: 50}
  - {name: arm, guide: {type: arc, centre_mm: [0, 250], radius_mm: 600, start: [0, 1], min_deg: -30, max_deg: 30}, home_deg: 10}
cables:
  - {name: p, exit: {type: pulley, centre_mm: [-500, -500], radius_mm: 37, reference_deg: 90}, attachment: {point_mm: [-50, -50]}, f_min: 1, f_max: 100, spring: {stiffness: 1000, free_length_mm: 250}, winch: {drum_radius_mm: 20}}
  - {name: q, exit: {type: pulley, centre_mm: [500, -500], radius_mm: 37, axis: [0, 0, -1], reference_deg: 180, block: slider}, attachment: {type: circle, centre_mm: [5, 0], radius_mm: 30, sense: cw, reference_deg: 45}, f_min: 1, f_max: 100}
  - {name: r, exit: {type: eyelet, point_mm: [500, 500]}, attachment: {point_mm: [50, 50]}, f_min: 1, f_max: 100}
  - {name: s, exit: {type: eyelet, point_mm: [0, 0], block: arm}, attachment: {point_mm: [0, 50]}, f_min: 1, f_max: 100}
)";
  const RobotModel m = cablekit::loadRobotFromString(y, "units.yaml");
  EXPECT_DOUBLE_EQ(m.planeTilt(), std::numbers::pi / 6);
  EXPECT_DOUBLE_EQ(m.platform().com.x(), 0.01);
  EXPECT_DOUBLE_EQ(m.platform().com.y(), 0.02);
  EXPECT_EQ(m.platform().com.z(), 0.0);
  ASSERT_EQ(m.home().size(), 3);
  EXPECT_DOUBLE_EQ(m.home()[0], 0.01);
  EXPECT_DOUBLE_EQ(m.home()[1], -0.02);
  EXPECT_DOUBLE_EQ(m.home()[2], std::numbers::pi / 12);
  EXPECT_DOUBLE_EQ(m.workspaceMin()[0], -0.1);
  EXPECT_DOUBLE_EQ(m.workspaceMax()[1], 0.1);
  EXPECT_DOUBLE_EQ(m.workspaceMin()[2], -std::numbers::pi / 9);
  EXPECT_DOUBLE_EQ(m.workspaceMax()[2], std::numbers::pi / 9);

  const Guide& line = m.blocks()[0].guide;
  EXPECT_DOUBLE_EQ(line.origin.y(), -0.5);
  EXPECT_DOUBLE_EQ(line.min, -0.2);
  EXPECT_DOUBLE_EQ(line.max, 0.2);
  EXPECT_DOUBLE_EQ(m.blocks()[0].home, 0.05);
  const Guide& arc = m.blocks()[1].guide;
  EXPECT_EQ(arc.type, Guide::Type::Arc);
  EXPECT_DOUBLE_EQ(arc.origin.y(), 0.25);
  EXPECT_DOUBLE_EQ(arc.radius, 0.6);
  EXPECT_DOUBLE_EQ(arc.min, -std::numbers::pi / 6);
  EXPECT_DOUBLE_EQ(arc.max, std::numbers::pi / 6);
  EXPECT_DOUBLE_EQ(m.blocks()[1].home, 10 * kDeg);

  const auto& p = m.cable(0);
  EXPECT_EQ(p.exit.type, FrameExit::Type::Pulley);
  EXPECT_DOUBLE_EQ(p.exit.point.x(), -0.5);
  EXPECT_DOUBLE_EQ(p.exit.point.y(), -0.5);
  EXPECT_DOUBLE_EQ(p.exit.radius, 0.037);
  EXPECT_NEAR(p.exit.reference.x(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(p.exit.reference.y(), 1.0);
  EXPECT_DOUBLE_EQ(p.attachment.point.x(), -0.05);
  ASSERT_TRUE(p.spring.has_value());
  EXPECT_DOUBLE_EQ(p.spring->free_length, 0.25);
  EXPECT_DOUBLE_EQ(p.spring->stiffness, 1000);
  EXPECT_DOUBLE_EQ(p.winch.drum_radius, 0.02);

  const auto& q = m.cable(1);
  EXPECT_DOUBLE_EQ(q.exit.axis.z(), -1.0);
  EXPECT_NEAR(q.exit.reference.x(), -1.0, 1e-15);
  EXPECT_NEAR(q.exit.reference.y(), 0.0, 1e-15);
  EXPECT_EQ(q.exit.block, 0);
  EXPECT_EQ(q.attachment.type, Attachment::Type::Circle);
  EXPECT_DOUBLE_EQ(q.attachment.point.x(), 0.005);
  EXPECT_DOUBLE_EQ(q.attachment.radius, 0.03);
  EXPECT_FALSE(q.attachment.ccw);
  EXPECT_DOUBLE_EQ(q.attachment.reference, std::numbers::pi / 4);

  EXPECT_DOUBLE_EQ(m.cable(2).exit.point.x(), 0.5);
  EXPECT_DOUBLE_EQ(m.cable(2).attachment.point.y(), 0.05);
  EXPECT_EQ(m.cable(3).exit.block, 1);
}

TEST(LoaderUnits, SuffixedAndSIFilesGiveTheSameModel) {
  const std::string mm = R"(name: u
motion: planar_point
workspace: {min_mm_deg: [-100, -100], max_mm_deg: [100, 100]}
defaults: {f_min: 1, f_max: 100}
cables:
  - {name: a, exit: {type: pulley, centre_mm: [1000, 0], radius_mm: 37}, attachment: {point_mm: [12.5, -7]}}
  - {name: b, exit: {type: eyelet, point_mm: [-500, 866]}}
  - {name: c, exit: {type: eyelet, point_mm: [-500, -866]}}
)";
  const std::string si = R"(name: u
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100}
cables:
  - {name: a, exit: {type: pulley, centre: [1, 0], radius: 0.037}, attachment: {point: [0.0125, -0.007]}}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}}
)";
  const RobotModel a = cablekit::loadRobotFromString(mm), b = cablekit::loadRobotFromString(si);
  for (int k = 0; k < 2; ++k) {
    EXPECT_DOUBLE_EQ(a.workspaceMin()[k], b.workspaceMin()[k]);
    EXPECT_DOUBLE_EQ(a.workspaceMax()[k], b.workspaceMax()[k]);
  }
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(a.cable(i).exit.point[k], b.cable(i).exit.point[k]) << i << "," << k;
      EXPECT_DOUBLE_EQ(a.cable(i).attachment.point[k], b.cable(i).attachment.point[k])
          << i << "," << k;
    }
    EXPECT_DOUBLE_EQ(a.cable(i).exit.radius, b.cable(i).exit.radius);
  }
}

TEST(LoaderUnits, MmDegPosesForSpatialPatterns) {
  // 2R3T: three mm then two deg; 3R3T: three mm then three deg.
  const RobotModel ax = cablekit::loadRobotFromString(
      replaced(k2R3T, "defaults:", "home_mm_deg: [10, 20, 30, 5, -5]\ndefaults:"));
  ASSERT_EQ(ax.home().size(), 5);
  EXPECT_DOUBLE_EQ(ax.home()[0], 0.01);
  EXPECT_DOUBLE_EQ(ax.home()[1], 0.02);
  EXPECT_DOUBLE_EQ(ax.home()[2], 0.03);
  EXPECT_DOUBLE_EQ(ax.home()[3], 5 * kDeg);
  EXPECT_DOUBLE_EQ(ax.home()[4], -5 * kDeg);
  EXPECT_DOUBLE_EQ(ax.workspaceMin()[2], -0.1);
  EXPECT_DOUBLE_EQ(ax.workspaceMin()[3], -20 * kDeg);
  EXPECT_DOUBLE_EQ(ax.cable(0).exit.point.x(), 0.433);
  EXPECT_DOUBLE_EQ(ax.cable(0).attachment.point.z(), -0.06);

  const std::string y =
      "name: t\nmotion: spatial_rigid\nhome_mm_deg: [10, 20, 30, 1, 2, 3]\n"
      "workspace: {min_mm_deg: [-100, -100, -100, -10, -10, -10], max_mm_deg: [100, 100, 100, 10, "
      "10, 10]}\n"
      "defaults: {f_min: 1, f_max: 100}\n" +
      eyeletCables(7, false);
  const RobotModel r = cablekit::loadRobotFromString(y);
  ASSERT_EQ(r.home().size(), 6);
  EXPECT_DOUBLE_EQ(r.home()[2], 0.03);
  EXPECT_DOUBLE_EQ(r.home()[3], 1 * kDeg);
  EXPECT_DOUBLE_EQ(r.home()[5], 3 * kDeg);
  EXPECT_DOUBLE_EQ(r.workspaceMax()[5], 10 * kDeg);
}

TEST(LoaderUnits, SwivelAndWinchSuffixes) {
  const std::string y = replaced(
      k3T, k3TCableA,
      "{name: a, exit: {type: swivel_pulley, point_mm: [1000, 0, -350], axis: [0, 0, 2], "
      "radius_mm: 40}, "
      "winch: {drum_radius_mm: 25, gear_ratio: 10, counts_per_turn: 4096, inertia: 0.001}}");
  const RobotModel m = cablekit::loadRobotFromString(y);
  const auto& c = m.cable(0);
  EXPECT_EQ(c.exit.type, FrameExit::Type::SwivelPulley);
  EXPECT_DOUBLE_EQ(c.exit.point.x(), 1.0);
  EXPECT_DOUBLE_EQ(c.exit.point.z(), -0.35);
  EXPECT_DOUBLE_EQ(c.exit.radius, 0.04);
  EXPECT_DOUBLE_EQ(c.exit.axis.z(), 1.0);  // normalised
  EXPECT_DOUBLE_EQ(c.winch.drum_radius, 0.025);
  EXPECT_DOUBLE_EQ(c.winch.gear_ratio, 10);
  EXPECT_EQ(c.winch.counts_per_turn, 4096);
  EXPECT_DOUBLE_EQ(c.winch.inertia, 0.001);
}

TEST(LoaderUnits, MotorAndAxisLimits) {
  // Sophia-3's file: SC05D and SA01A (thesis Table 4.4), the screw axis (Sec. 4.4, 4.4.2).
  const RobotModel m = cablekit::loadRobot("sophia3");
  const double rpm = 2 * std::numbers::pi / 60;
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(m.cable(i).winch.max_torque, 6.44);
    EXPECT_DOUBLE_EQ(m.cable(i).winch.max_speed, 3000 * rpm);  // 314.159 rad/s
    EXPECT_EQ(m.cable(i).winch.brake_torque, std::numeric_limits<double>::infinity());
  }
  EXPECT_EQ(m.cable(2).winch.max_torque, 0.955);
  EXPECT_NEAR(m.cable(2).winch.max_speed, 523.599, 1e-3);
  EXPECT_EQ(m.blocks()[0].max_speed, 0.75);
  EXPECT_EQ(m.blocks()[0].max_acceleration, 7.5);
  // rad/s as written; nothing written: unlimited.
  const std::string y =
      replaced(k2T, "f_max: 100}", "f_max: 100, winch: {max_speed: 12.5, brake_torque: 0.4}}");
  const RobotModel r = cablekit::loadRobotFromString(y);
  EXPECT_EQ(r.cable(1).winch.max_speed, 12.5);
  EXPECT_EQ(r.cable(1).winch.brake_torque, 0.4);
  EXPECT_EQ(r.cable(1).winch.max_torque, std::numeric_limits<double>::infinity());
  for (const char* name : {"cube2", "ennaiem"}) {  // their papers give no motor limits
    const RobotModel b = cablekit::loadRobot(name);
    EXPECT_EQ(b.cable(0).winch.max_torque, std::numeric_limits<double>::infinity()) << name;
    EXPECT_EQ(b.cable(0).winch.max_speed, std::numeric_limits<double>::infinity()) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// Planar robots: 2-vectors, z = 0.

TEST(LoaderPlanar, TwoVectorsMeanZeroZ) {
  const RobotModel m = cablekit::loadRobotFromString(replaced(
      k2T, k2TCableA,
      "{name: a, exit: {type: eyelet, point: [1, 0.25]}, attachment: {point: [0.01, 0.02]}}"));
  EXPECT_EQ(m.cable(0).exit.point, cablekit::Vec3(1, 0.25, 0));
  EXPECT_EQ(m.cable(0).attachment.point, cablekit::Vec3(0.01, 0.02, 0));
  // A 3-vector with z = 0 is also fine.
  const RobotModel m3 =
      cablekit::loadRobotFromString(replaced(k2T, "point: [1, 0]", "point: [1, 0.25, 0]"));
  EXPECT_EQ(m3.cable(0).exit.point, cablekit::Vec3(1, 0.25, 0));
}

TEST(LoaderPlanar, NonZeroZRejectedEverywhere) {
  EXPECT_TRUE(isError(
      stringError(replaced(
          k2T, k2TCableA,
          "{name: a, exit: {type: eyelet, point: [1, 0]}, attachment: {point: [0, 0, 0.1]}}")),
      "t.yaml", 0, "cables[0].attachment.point", {"planar robots need z = 0"}));
  EXPECT_TRUE(
      isError(stringError(replaced(
                  k2T, k2TCableA,
                  "{name: a, exit: {type: pulley, centre_mm: [1000, 0, 5], radius: 0.03}}")),
              "t.yaml", 0, "cables[0].exit.centre_mm", {"planar robots need z = 0"}));
  EXPECT_TRUE(isError(
      stringError(replaced(k2T, "defaults:", "platform: {mass: 1, com: [0, 0, 0.01]}\ndefaults:")),
      "t.yaml", 0, "platform.com", {"planar robots need z = 0"}));
  EXPECT_TRUE(
      isError(stringError(replaced(
                  k2T, "defaults:",
                  "blocks: [{name: s, guide: {type: line, origin: [0, 0, 1], direction: [1, 0], "
                  "min: -1, max: 1}}]\ndefaults:")),
              "t.yaml", 0, "blocks[0].guide.origin", {"planar robots need z = 0"}));
}

TEST(LoaderPlanar, GuideOutOfPlaneRejectedWithKey) {
  const std::string b =
      "blocks: [{name: s, guide: {type: line, origin: [0, 0], direction: [1, 0, 1], min: -1, max: "
      "1}}]\ndefaults:";
  EXPECT_TRUE(isError(stringError(replaced(k2T, "defaults:", b)), "t.yaml", 0,
                      "blocks[0].guide.direction", {"planar"}));
}

TEST(LoaderPlanar, SpatialNeedsThreeVectors) {
  EXPECT_TRUE(isError(stringError(replaced(k3T, "point: [0, 0, 1]", "point: [0, 0]")), "t.yaml", 0,
                      "cables[3].exit.point", {"expected 3 numbers, got 2"}));
}

TEST(LoaderPlanar, SwivelPulleyRejectedWithKey) {
  const std::string y = replaced(
      k2T, k2TCableA,
      "{name: a, exit: {type: swivel_pulley, point: [1, 0], axis: [-1, 0, 0], radius: 0.03}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.type",
                      {"swivel pulleys are for spatial robots"}));
}

TEST(LoaderPlanar, FixedPulleyRejectedInSpatialWithKey) {
  const std::string y = replaced(
      k3T, k3TCableA, "{name: a, exit: {type: pulley, centre: [1, 0, -0.35], radius: 0.03}}");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[0].exit.type", {"fixed-plane pulley"}));
}

TEST(LoaderPlanar, AxisAttachmentOffAxisRejectedWithKey) {
  const std::string y = replaced(k2R3T, "attachment: {point_mm: [0, 0, 60]}}\n  - {name: u2",
                                 "attachment: {point_mm: [0, 5, 60]}}\n  - {name: u2");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", 0, "cables[3].attachment.point_mm", {"x = y = 0"}));
  // On the axis (x = y = 0) is fine.
  EXPECT_EQ(cablekit::loadRobotFromString(k2R3T).numCables(), 6);
}

// ---------------------------------------------------------------------------------------------
// Defaults.

TEST(LoaderDefaults, AppliedAndOverriddenPerCable) {
  const std::string y = R"(name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
defaults: {f_min: 1, f_max: 100, ea: 50000, spring: {stiffness: 2000, free_length: 0.1}, winch: {drum_radius: 0.02, gear_ratio: 5}}
cables:
  - {name: a, exit: {type: eyelet, point: [1, 0]}}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.866]}, f_max: 50, ea: 0}
  - {name: c, exit: {type: eyelet, point: [-0.5, -0.866]}, f_min: 2, winch: {gear_ratio: 3}, spring: {stiffness: 10, free_length_mm: 5}}
)";
  const RobotModel m = cablekit::loadRobotFromString(y);
  const auto& a = m.cable(0);
  EXPECT_EQ(a.f_min, 1);
  EXPECT_EQ(a.f_max, 100);
  EXPECT_EQ(a.ea, 50000);
  ASSERT_TRUE(a.spring.has_value());
  EXPECT_EQ(a.spring->stiffness, 2000);
  EXPECT_EQ(a.spring->free_length, 0.1);
  EXPECT_EQ(a.winch.drum_radius, 0.02);
  EXPECT_EQ(a.winch.gear_ratio, 5);
  const auto& b = m.cable(1);
  EXPECT_EQ(b.f_min, 1);
  EXPECT_EQ(b.f_max, 50);
  EXPECT_EQ(b.ea, 0);
  ASSERT_TRUE(b.spring.has_value());
  EXPECT_EQ(b.spring->stiffness, 2000);
  // A cable that sets a key replaces the default of that key as a whole (spec: "applied to every
  // cable that does not set them"), so c's winch has the built-in drum radius 0.
  const auto& c = m.cable(2);
  EXPECT_EQ(c.f_min, 2);
  EXPECT_EQ(c.f_max, 100);
  EXPECT_EQ(c.ea, 50000);
  EXPECT_EQ(c.winch.gear_ratio, 3);
  EXPECT_EQ(c.winch.drum_radius, 0);
  ASSERT_TRUE(c.spring.has_value());
  EXPECT_EQ(c.spring->stiffness, 10);
  EXPECT_DOUBLE_EQ(c.spring->free_length, 0.005);
}

TEST(LoaderDefaults, BuiltInDefaults) {
  const RobotModel m = cablekit::loadRobotFromString(
      replaced(k2T, k2TCableA, "{name: a, exit: {type: pulley, centre: [1, 0], radius: 0.03}}"));
  EXPECT_EQ(m.gravity(), cablekit::Vec3(0, 0, -9.81));
  EXPECT_EQ(m.planeTilt(), 0.0);
  EXPECT_EQ(m.platform().mass, 0.0);
  EXPECT_TRUE(m.platform().com.isZero());
  EXPECT_TRUE(m.platform().inertia.isZero());
  ASSERT_EQ(m.home().size(), 2);
  EXPECT_TRUE(m.home().isZero());
  EXPECT_EQ(m.numBlocks(), 0);
  const auto& c = m.cable(0);
  EXPECT_EQ(c.exit.axis, cablekit::Vec3::UnitZ());
  EXPECT_EQ(c.exit.reference, cablekit::Vec3::UnitX());
  EXPECT_EQ(c.exit.block, -1);
  EXPECT_EQ(c.attachment.type, Attachment::Type::Point);
  EXPECT_TRUE(c.attachment.point.isZero());
  EXPECT_EQ(c.ea, 0.0);
  EXPECT_FALSE(c.spring.has_value());
  EXPECT_EQ(c.winch.gear_ratio, 1.0);
  EXPECT_EQ(c.winch.drum_radius, 0.0);
  EXPECT_EQ(c.winch.counts_per_turn, 0);
  // Attachment defaults: a circle without sense winds ccw, reference 0, centre at the origin.
  const RobotModel m2 = cablekit::loadRobotFromString(replaced(
      k2T, k2TCableA,
      "{name: a, exit: {type: eyelet, point: [1, 0]}, attachment: {type: circle, radius: 0.02}}"));
  EXPECT_TRUE(m2.cable(0).attachment.ccw);
  EXPECT_EQ(m2.cable(0).attachment.reference, 0.0);
  EXPECT_TRUE(m2.cable(0).attachment.point.isZero());
}

TEST(LoaderDefaults, DefaultsRejectNonCableKeys) {
  EXPECT_TRUE(isError(stringError(replaced(k2T, "{f_min: 1, f_max: 100}",
                                           "{f_min: 1, f_max: 100, exit: {type: eyelet}}")),
                      "t.yaml", 4, "defaults.exit", {"unknown key"}));
}

// ---------------------------------------------------------------------------------------------
// Robot files that must load.

TEST(LoaderRobots, EveryFixtureLoads) {
  const auto files = yamlFilesIn(fs::path(CABLEKIT_TEST_DATA_DIR) / "robots");
  ASSERT_GE(files.size(), 5u) << "expected the fixtures in " << CABLEKIT_TEST_DATA_DIR << "/robots";
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    std::optional<RobotModel> m;
    EXPECT_NO_THROW(m.emplace(cablekit::loadRobotFile(f.string())));
    if (!m) continue;
    EXPECT_EQ(m->name(), f.stem().string()) << "a robot's name should match its file name";
    // Loading the same text from a string gives the same robot.
    EXPECT_EQ(cablekit::loadRobotFromString(readText(f), f.filename().string()).numCables(),
              m->numCables());
  }
}

TEST(LoaderRobots, EveryBuiltinRobotLoads) {
  const fs::path dir = CABLEKIT_ROBOTS_DIR;
  const auto files = yamlFilesIn(dir);
  ASSERT_FALSE(files.empty()) << "no built-in robot files (*.yaml) found in " << dir
                              << ": the library should ship its robots there";
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    std::optional<RobotModel> m;
    try {
      m.emplace(cablekit::loadRobotFile(f.string()));
    } catch (const std::exception& e) {
      ADD_FAILURE() << "built-in robot does not load: " << e.what();
      continue;
    }
    EXPECT_EQ(m->name(), f.stem().string()) << "a built-in robot's name should match its file name";
    EXPECT_GE(m->numCables(), m->dof());
  }
}

TEST(LoaderRobots, EveryBuiltinRobotLoadsByName) {
  const fs::path dir = CABLEKIT_ROBOTS_DIR;
  const auto files = yamlFilesIn(dir);
  ASSERT_FALSE(files.empty()) << "no built-in robot files (*.yaml) found in " << dir;
  std::vector<std::string> names;
  ASSERT_NO_THROW(names = cablekit::builtinRobotNames());
  EXPECT_EQ(names.size(), files.size())
      << "builtinRobotNames() lists " << cablekit::robotDataDirectory();
  for (const auto& n : names) {
    SCOPED_TRACE(n);
    EXPECT_NO_THROW((void)cablekit::loadRobot(n));
  }
}

/// Points CABLEKIT_DATA_DIR at a temporary data folder for the duration of a test.
class LoaderBuiltin : public LoaderFile {
 protected:
  void SetUp() override {
    LoaderFile::SetUp();
    if (const char* old = std::getenv("CABLEKIT_DATA_DIR")) old_ = old;
    fs::create_directories(dir_ / "robots");
    ::setenv("CABLEKIT_DATA_DIR", dir_.c_str(), 1);
  }
  void TearDown() override {
    if (old_)
      ::setenv("CABLEKIT_DATA_DIR", old_->c_str(), 1);
    else
      ::unsetenv("CABLEKIT_DATA_DIR");
    LoaderFile::TearDown();
  }
  void installFixtures() {
    for (const auto& f : yamlFilesIn(fs::path(CABLEKIT_TEST_DATA_DIR) / "robots"))
      fs::copy_file(f, dir_ / "robots" / f.filename());
  }
  std::optional<std::string> old_;
};

TEST_F(LoaderBuiltin, UnknownNameSuggestsClosest) {
  installFixtures();
  ASSERT_EQ(cablekit::robotDataDirectory(), (dir_ / "robots").string());
  const std::string msg = errorOf([] { (void)cablekit::loadRobot("swivl8"); });
  EXPECT_NE(msg.find("unknown robot 'swivl8'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'swivel8'?"), std::string::npos) << msg;
  EXPECT_NE(msg.find("point3"), std::string::npos)
      << "the message should list the built-in robots: " << msg;
  const std::string msg2 = errorOf([] { (void)cablekit::loadRobot("planar-mixed"); });
  EXPECT_NE(msg2.find("did you mean 'planar_mixed'?"), std::string::npos) << msg2;
}

TEST_F(LoaderBuiltin, KnownNameLoads) {
  installFixtures();
  const RobotModel m = cablekit::loadRobot("point3");
  EXPECT_EQ(m.name(), "point3");
  EXPECT_EQ(cablekit::builtinRobotPath("point3"), (dir_ / "robots" / "point3.yaml").string());
  const std::vector<std::string> expected = {"axis6", "planar_mixed", "point3", "spatial8",
                                             "swivel8"};
  EXPECT_EQ(cablekit::builtinRobotNames(), expected);
}

TEST_F(LoaderBuiltin, PathsAreLoadedAsFiles) {
  const std::string y = replaced(k2T, "name: t", "name: own");
  const auto p = write("own.yaml", y);
  EXPECT_EQ(cablekit::loadRobot(p.string()).name(), "own");
  const std::string msg =
      errorOf([&] { (void)cablekit::loadRobot((dir_ / "nope.yaml").string()); });
  EXPECT_TRUE(isError(msg, (dir_ / "nope.yaml").string(), 0, "", {"cannot open"}));
}

TEST_F(LoaderBuiltin, UnknownNameWithNoBuiltinsSaysSo) {
  // With an empty robots folder there is nothing to suggest: no "did you mean ''".
  const std::string msg = errorOf([] { (void)cablekit::loadRobot("feriba3"); });
  EXPECT_NE(msg.find("unknown robot 'feriba3'"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("did you mean ''"), std::string::npos) << msg;
}

TEST_F(LoaderBuiltin, OneSearchForEveryKind) {
  // Robots, exercises and families: $CABLEKIT_DATA_DIR/kind first, then the source tree.
  EXPECT_EQ(cablekit::robotDataDirectory(), cablekit::dataDirectory("robots"));
  EXPECT_EQ(cablekit::dataDirectory("robots"), (dir_ / "robots").string());
  fs::create_directories(dir_ / "exercises");
  EXPECT_EQ(cablekit::exerciseDataDirectory(), (dir_ / "exercises").string());
  const fs::path source = fs::path(CABLEKIT_ROBOTS_DIR).parent_path();
  EXPECT_EQ(cablekit::familyDataDirectory(), (source / "families").string());
  const std::string msg = errorOf([] { (void)cablekit::dataDirectory("nothing_here"); });
  EXPECT_NE(msg.find("built-in nothing_here not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find((dir_ / "nothing_here").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find((source / "nothing_here").string()), std::string::npos) << msg;
}

TEST(LoaderEditDistance, Basics) {
  EXPECT_EQ(cablekit::editDistance("", ""), 0);
  EXPECT_EQ(cablekit::editDistance("radius", "radius"), 0);
  EXPECT_EQ(cablekit::editDistance("radus", "radius"), 1);
  EXPECT_EQ(cablekit::editDistance("", "abc"), 3);
  EXPECT_EQ(cablekit::editDistance("kitten", "sitting"), 3);
  EXPECT_EQ(cablekit::editDistance("abc", "xyz"), 3);
}

}  // namespace

namespace {

// A limit from `defaults` that is wrong is blamed on the defaults key and its line, naming the
// cable it was checked for (it was blamed on cables[0].f_max).
TEST(LoaderErrors, BadDefaultIsBlamedOnTheDefaultsKey) {
  const std::string y =
      replaced(k2T, "defaults: {f_min: 1, f_max: 100}", "defaults:\n  f_min: 1\n  f_max: -5");
  EXPECT_TRUE(isError(stringError(y), "t.yaml", lineOf(y, "f_max: -5"), "defaults.f_max",
                      {"must exceed f_min = 1", "cable 'a'"}));
  // A cable's own limit against a default is still the cable's.
  const std::string own = replaced(k2T, k2TCableA,
                                   "{name: a, exit: {type: eyelet, point: [1, 0]}, "
                                   "f_max: 0.5}");
  EXPECT_TRUE(isError(stringError(own), "t.yaml", lineOf(own, "name: a"), "cables[0].f_max",
                      {"must exceed f_min"}));
}

// Numbers beyond a double are out of range, not "not a number".
TEST(LoaderErrors, NumbersBeyondADoubleAreOutOfRange) {
  for (const std::string big : {"1e400", "-1e400"}) {
    const std::string y = replaced(k2T, "f_max: 100", "f_max: " + big);
    const std::string msg = stringError(y);
    EXPECT_TRUE(
        isError(msg, "t.yaml", lineOf(y, big), "defaults.f_max", {"out of the range of a double"}))
        << msg;
    EXPECT_EQ(msg.find("expected a number"), std::string::npos) << msg;
  }
  // Text is still "expected a number".
  EXPECT_TRUE(isError(stringError(replaced(k2T, "f_max: 100", "f_max: lots")), "t.yaml", 4,
                      "defaults.f_max", {"expected a number"}));
}

}  // namespace
