// `cablekit vision` as a user runs it (issue 13, "Commands"): render a frame and locate the
// marker in it (pnp and the paper's similarity method), render chessboards and calibrate from
// them, ArUco markers, "not found" with exit status 1, errors naming the bad file or option, and
// `vision watch` over an image sequence, the camera pose source of `run` refused where it cannot
// work.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

using cablekit::test::CliRun;
using cablekit::test::run;
using cablekit::test::runJson;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() / ("cablekit-cli-vision-" + std::to_string(getpid()));
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
  std::string operator/(const std::string& f) const { return (dir / f).string(); }
};

}  // namespace

TEST(CliVision, RenderThenLocateFindsThePlatformWhereItWas) {
  Scratch s;
  const json t =
      runJson("vision render cube2 --pose 20,-15,10,3,-2,4 --mm-deg --noise 2 --blur 0.8 --out " +
              (s / "frame.png") + " --json");
  EXPECT_TRUE(t["in_view"].get<bool>());
  ASSERT_TRUE(fs::exists(s / "frame.png"));
  // Camera frame only.
  const json a = runJson("vision locate " + (s / "frame.png") + " --json");
  ASSERT_TRUE(a["found"].get<bool>()) << a.dump();
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(a["position"][k].get<double>(), t["marker_position"][k].get<double>(), 1e-3) << k;
  EXPECT_GT(a["confidence"].get<double>(), 0.8);
  EXPECT_NEAR(a["width_px"].get<double>(), 42.49 * 1080 / (1080 - 10), 1.0);
  EXPECT_EQ(a["rotation"].size(), 3u);
  EXPECT_EQ(a["centroid_px"].size(), 2u);
  // With the robot: the platform's pose in its coordinates.
  const json p = runJson("vision locate " + (s / "frame.png") + " --robot cube2 --json");
  ASSERT_TRUE(p["found"].get<bool>());
  EXPECT_NEAR(p["platform"]["x"].get<double>(), 0.020, 2e-3);
  EXPECT_NEAR(p["platform"]["y"].get<double>(), -0.015, 2e-3);
  EXPECT_NEAR(p["platform"]["z"].get<double>(), 0.010, 2e-3);
  EXPECT_NEAR(p["platform"]["yaw"].get<double>(), 4 * M_PI / 180, 0.5 * M_PI / 180);
  // Readable text too.
  const CliRun txt = run("vision locate " + (s / "frame.png"));
  EXPECT_EQ(txt.status, 0) << txt.out;
  EXPECT_NE(txt.out.find("pnp (IPPE square)"), std::string::npos) << txt.out;
}

TEST(CliVision, ThePapersSimilarityMethodFromAHomeImage) {
  Scratch s;
  run("vision render cube2 --out " + (s / "home.png"));
  run("vision render cube2 --pose 30,-20,40,0,0,0 --mm-deg --noise 2 --out " + (s / "now.png"));
  const json j = runJson("vision locate " + (s / "now.png") + " --method similarity --home-image " +
                         (s / "home.png") + " --json");
  ASSERT_TRUE(j["found"].get<bool>()) << j.dump();
  const json& sim = j["similarity"];
  EXPECT_NEAR(sim["focal_px"].get<double>(), 655.56, 0.5);  // (9) from the home image
  EXPECT_NEAR(sim["X_a"].get<double>(), 0.030, 1e-3);       // (8)
  EXPECT_NEAR(sim["Y_a"].get<double>(), -0.020, 1e-3);
  EXPECT_NEAR(sim["Z_cp"].get<double>(), 1.040, 0.0104);         // (10): 1 % of the distance
  EXPECT_NEAR(sim["Z_b"].get<double>(), 0.040 + 0.074, 0.0104);  // (11), with d/2 = 74 mm
  EXPECT_TRUE(j["rotation"].is_null());
  // Without the home image: an error that says what is needed.
  const CliRun r = run("vision locate " + (s / "now.png") + " --method similarity");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--home-image"), std::string::npos) << r.out;
}

TEST(CliVision, CalibrateFromRenderedChessboardsRecoversTheWebcam) {
  Scratch s;
  const json b =
      runJson("vision boards --board chessboard:9x6:25 --views 10 --noise 2 --blur 0.5 --out " +
              (s / "boards") + " --json");
  ASSERT_EQ(b["files"].size(), 10u);
  std::string files;
  // Appended piece by piece: GCC 12's -Wrestrict misfires on " " + a temporary string.
  for (const auto& f : b["files"]) {
    files += ' ';
    files += f.get<std::string>();
  }
  std::string calibrate = "vision calibrate";
  calibrate += files;
  const json c =
      runJson(calibrate + " --board chessboard:9x6:25 --out " + (s / "cam.yaml") + " --json");
  EXPECT_LT(c["rms_px"].get<double>(), 0.2);
  EXPECT_GE(c["views"].size(), 8u);
  EXPECT_NEAR(c["camera_matrix"][0][0].get<double>(), 655.56, 0.005 * 655.56);
  EXPECT_NEAR(c["camera_matrix"][1][2].get<double>(), 237.8, 2.0);
  // The file is a camera the other commands take.
  run("vision render cube2 --out " + (s / "home.png"));
  const json l =
      runJson("vision locate " + (s / "home.png") + " --camera " + (s / "cam.yaml") + " --json");
  EXPECT_TRUE(l["found"].get<bool>());
  EXPECT_NEAR(l["position"][2].get<double>(), 1.080, 0.01);
  // A wrong board: not found in the images, said so.
  const CliRun w = run(calibrate + " --board chessboard:8x5:25 --out " + (s / "bad.yaml"));
  EXPECT_EQ(w.status, 2);
  EXPECT_NE(w.out.find("board was found in 0 of 10"), std::string::npos) << w.out;
}

TEST(CliVision, ArucoMarkersByDictionaryAndId) {
  Scratch s;
  run("vision render cube2 --marker aruco:DICT_4X4_50:3 --pose 10,10,0,0,0,0 --mm-deg --out " +
      (s / "a.png"));
  const json j = runJson("vision locate " + (s / "a.png") + " --marker aruco:4x4_50:3 --json");
  EXPECT_TRUE(j["found"].get<bool>()) << j.dump();
  EXPECT_EQ(j["marker"], "aruco:DICT_4X4_50:3");
  const CliRun other =
      run("vision locate " + (s / "a.png") + " --marker aruco:DICT_4X4_50:4 --json", false);
  EXPECT_EQ(other.status, 1);
  const json o = json::parse(other.out);
  EXPECT_FALSE(o["found"].get<bool>());
  EXPECT_NE(o["reason"].get<std::string>().find("id 4"), std::string::npos);
}

TEST(CliVision, AHiddenMarkerIsNotFoundWithExitStatusOne) {
  Scratch s;
  run("vision render cube2 --occlusion 270,190,100,100 --out " + (s / "hand.png"));
  const CliRun r = run("vision locate " + (s / "hand.png") + " --json", false);
  EXPECT_EQ(r.status, 1);
  const json j = json::parse(r.out);
  EXPECT_FALSE(j["found"].get<bool>());
  EXPECT_FALSE(j["reason"].get<std::string>().empty());
  EXPECT_FALSE(j.contains("position"));
}

TEST(CliVision, ErrorsNameTheBadFileOrOption) {
  Scratch s;
  run("vision render cube2 --out " + (s / "home.png"));
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"vision locate " + (s / "missing.png"), "missing.png"},
      {"vision locate " + (s / "home.png") + " --camera " + (s / "nocam.yaml"), "nocam.yaml"},
      {"vision locate " + (s / "home.png") + " --camera cube2_webcm",
       "did you mean 'cube2_webcam'"},
      {"vision locate " + (s / "home.png") + " --marker blue-circle", "--marker"},
      {"vision locate " + (s / "home.png") + " --method triangle", "--method"},
      {"vision locate " + (s / "home.png") + " --size-mm -3", "--size-mm"},
      {"vision locate " + (s / "home.png") + " --method similarity --home-image " +
           (s / "nohome.png"),
       "--home-image"},
      {"vision render cube2 --pose 1,2 --out " + (s / "x.png"), "--pose"},
      {"vision render cube2 --noise -1 --out " + (s / "x.png"), "--noise"},
      {"vision render cube2 --distractor square:1,2 --out " + (s / "x.png"), "--distractor"},
      {"vision render cube2 --out " + (s / "nofolder/x.png"), "--out"},
      {"vision calibrate " + (s / "home.png") + " --board chessboard:9x6 --out " + (s / "c.yaml"),
       "--board"},
      {"vision calibrate " + (s / "nope.png") + " --board chessboard:9x6:25 --out " +
           (s / "c.yaml"),
       "nope.png"},
  };
  for (const Case& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
  }
}

TEST(CliVision, WatchLocatesEveryFrameOfAnImageSequence) {
  Scratch s;
  const std::vector<std::string> poses = {"0,0,0,0,0,0", "30,-20,15,2,-3,4", "-45,25,-30,-2,2,-5"};
  for (size_t k = 0; k < poses.size(); ++k)
    runJson("vision render cube2 --pose " + poses[k] + " --mm-deg --noise 2 --blur 0.5 --seed " +
            std::to_string(k + 1) + " --out " + (s / ("frame_000" + std::to_string(k) + ".png")) +
            " --json");
  const std::string seq = s / "frame_%04d.png";
  const CliRun r = run("vision watch " + seq + " --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  std::vector<json> lines;
  size_t at = 0;
  while (at < r.out.size()) {
    const size_t nl = r.out.find('\n', at);
    lines.push_back(json::parse(r.out.substr(at, nl - at)));
    at = nl + 1;
  }
  ASSERT_EQ(lines.size(), poses.size() + 1);
  for (size_t k = 0; k < poses.size(); ++k) {
    const json& j = lines[k];
    EXPECT_EQ(j["frame"].get<long>(), static_cast<long>(k));
    ASSERT_TRUE(j["found"].get<bool>()) << j.dump();
    std::vector<double> v;
    std::stringstream in(poses[k]);
    for (std::string x; std::getline(in, x, ',');) v.push_back(std::stod(x));
    // One frame at noise 2: a few millimetres, the tilt's error through the marker's lever arm
    // (docs/vision.md, "Accuracy": p95 3.2 mm, max 11.3 mm at noise up to 5).
    EXPECT_NEAR(j["platform"]["x"].get<double>(), v[0] / 1000, 6e-3) << k;
    EXPECT_NEAR(j["platform"]["y"].get<double>(), v[1] / 1000, 6e-3) << k;
    EXPECT_NEAR(j["platform"]["z"].get<double>(), v[2] / 1000, 6e-3) << k;
    EXPECT_NEAR(j["platform"]["yaw"].get<double>(), v[5] * M_PI / 180, 1.5 * M_PI / 180) << k;
  }
  const json& sum = lines.back()["summary"];
  EXPECT_EQ(sum["frames"].get<long>(), 3);
  EXPECT_EQ(sum["located"].get<long>(), 3);
  EXPECT_TRUE(sum["ended"].get<bool>());
  // --frames stops early; the text names each frame.
  const CliRun two = run("vision watch " + seq + " --frames 2");
  EXPECT_EQ(two.status, 0) << two.out;
  EXPECT_NE(two.out.find("frame     1"), std::string::npos) << two.out;
  EXPECT_EQ(two.out.find("frame     2"), std::string::npos) << two.out;
  EXPECT_NE(two.out.find("2 frames, 2 located, 0 not found"), std::string::npos) << two.out;
}

TEST(CliVision, WatchAndRunNameAMissingCameraOrAWrongCombination) {
  CliRun r = run("vision watch /nonexistent-cablekit/frame_%04d.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("/nonexistent-cablekit/frame_%04d.png: no such folder"), std::string::npos)
      << r.out;
  r = run("vision watch x.png --frames -1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--frames -1"), std::string::npos) << r.out;
  // A real camera's frames would not follow a simulated device.
  r = run("run cube2 --pose-source camera:0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--pose-source camera:0: a real camera's frames would not follow"),
            std::string::npos)
      << r.out;
  r = run("run cube2 --backend serial:sim --pose-source camera:0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("would not follow the simulated device"), std::string::npos) << r.out;
  r = run("run cube2 --camera cam.yaml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--camera cam.yaml: only with --pose-source camera:SPEC"), std::string::npos)
      << r.out;
  // On a hardware backend the camera is opened first, and a missing one named.
  r =
      run("run cube2 --backend serial:/dev/nonexistent-cablekit --realtime --pose-source "
          "camera:/nonexistent-cablekit/f_%04d.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--pose-source camera:/nonexistent-cablekit/f_%04d.png: camera "
                       "/nonexistent-cablekit/f_%04d.png: no such folder"),
            std::string::npos)
      << r.out;
  r = run("run cube2 --pose-source webcam");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("expected noisy, vision or camera:SPEC"), std::string::npos) << r.out;
}
