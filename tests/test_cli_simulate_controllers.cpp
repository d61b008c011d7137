// cablekit simulate with the torque-mode controllers (docs/simulate.md): the virtual wall of thesis
// 5.7 with and without tension scaling, the elliptical force tunnel of 5.6.4 with hands, the
// operational PD with and without gravity compensation, ISO 9283 against the CSV, bad input.
#include <gtest/gtest.h>

#include <unistd.h>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

using cablekit::test::run;
using cablekit::test::runJson;

namespace {

constexpr double kDeg = std::numbers::pi / 180;

/// Depth of x1 = (-15, 0) mm into the wall of 5.7: the boundary through the origin at 2 pi / 3
/// has the outward normal (cos pi/6, sin pi/6), so the depth is 15 cos(pi / 6) mm.
double pathDepth() {
  return 0.015 * std::cos(std::numbers::pi / 6);
}

}  // namespace

TEST(CliSimulateWall, ScalingKeepsTheForceDirectionClampingTurnsIt) {
  const auto clamp = runJson("simulate sophia3 --controller wall --scaling clamp --json");
  const auto scale =
      runJson("simulate sophia3 --controller wall --scaling scale_about_base --json");
  for (const auto* j : {&clamp, &scale}) {
    const auto& w = (*j)["wall"];
    EXPECT_EQ((*j)["exercise"], "wall_5_7");
    EXPECT_EQ((*j)["hand"], "follow");
    EXPECT_TRUE((*j)["ok"].get<bool>());
    // The path enters the wall by 12.99 mm; the stiff hand (1e5 N/m) lags by about F / k_hand.
    EXPECT_GT(w["max_depth"].get<double>(), pathDepth() - 2e-3);
    EXPECT_LT(w["max_depth"].get<double>(), pathDepth() + 0.5e-3);
    // F_id = k d reaches ~130 N: the ideal tensions pass f_max = 100 N (Fig. 5.17, dashed).
    EXPECT_GT(w["max_ideal_tension"].get<double>(), 110.0);
    EXPECT_GT(w["saturated_compared_cycles"].get<int>(), 500);
    // Below saturation both render F_id along pi / 6 (up to the encoder and pose-estimate error).
    EXPECT_LT(w["unsaturated_max_angle_error"].get<double>(), 2.0 * kDeg);
    // Either way the magnitude drops once saturated (tensions bounded).
    EXPECT_LT(w["saturated_force_ratio"].get<double>(), 0.9);
    EXPECT_GT((*j)["saturated_cycles"].get<int>(), 500);
  }
  EXPECT_GT(clamp["clamped_cycles"].get<int>(), 500);
  EXPECT_GT(scale["scaled_cycles"].get<int>(), 500);
  // Measured: clamp turns the saturated force by +0.89 deg on average (1.1 deg at most), scaling
  // keeps it within 0.006 deg on average (0.12 deg at most: transients of the drums).
  const auto& wc = clamp["wall"];
  const auto& ws = scale["wall"];
  EXPECT_GT(std::abs(wc["saturated_mean_angle_error"].get<double>()), 0.5 * kDeg);
  EXPECT_LT(std::abs(ws["saturated_mean_angle_error"].get<double>()), 0.05 * kDeg);
  EXPECT_LT(ws["saturated_max_angle_error"].get<double>(), 0.5 * kDeg);
  EXPECT_GT(std::abs(wc["saturated_mean_angle_error"].get<double>()),
            10 * std::abs(ws["saturated_mean_angle_error"].get<double>()));
  EXPECT_LT(scale["max_tension"].get<double>(), 103.0);  // f_max up to the dynamics
}

TEST(CliSimulateWall, PenetrationOfACompliantHandIsTheSpringBalance) {
  // A soft hand (k_h = 2000 N/m) toward x1, D deep into the wall of k = 10 N/mm: along the
  // normal the hand and the wall balance at d = k_h D / (k_h + k); tangentially nothing resists.
  // Unsaturated (F = k d ~ 22 N), so the direction is kept without any scaling.
  const double kh = 2000, k = 1e4, D = pathDepth();
  // The wall acts at the pose estimated from the encoders, with the elongation compensated by
  // the lagged commanded tensions (measured 2.166 mm against 2.165).
  const auto j =
      runJson("simulate sophia3 --controller wall --scaling none --hand-stiffness 2000 --json");
  const auto& w = j["wall"];
  const double d = kh * D / (kh + k);
  EXPECT_NEAR(w["final_depth"].get<double>(), d, 0.02 * d);
  EXPECT_EQ(j["stale_pose_cycles"].get<int>(), 0);
  EXPECT_EQ(w["saturated_compared_cycles"].get<int>(), 0);
  EXPECT_LT(w["unsaturated_max_angle_error"].get<double>(), 2.0 * kDeg);
  // On the way in the hand lags its moving target (damping 300 N s/m) and the depth overshoots
  // the balance (measured 3.7 mm), but the wall keeps the soft hand far from its target's depth.
  EXPECT_GE(w["max_depth"].get<double>(), w["final_depth"].get<double>());
  EXPECT_LT(w["max_depth"].get<double>(), 0.5 * D);
}

TEST(CliSimulate, TrackingBlockKeepsTheLowerCableOrthogonalToItsGuide) {
  // Sophia-3's lower block on the hexagon: at home the lower cable swings 20 deg off the guide's
  // normal; tracking (3.24) in position mode keeps it within the servo's lag, bounded in
  // tests/test_simulator_blocks.cpp by atan((v_x (T + T_c) + e_x) / l_min) = 0.238 deg.
  for (const char* c : {"joint", "force"}) {
    const std::string cmd =
        std::string(
            "simulate sophia3 --exercise polygon_sophia3 --duration 6 --json --controller ") +
        c;
    const auto home = runJson(cmd);
    const auto track = runJson(cmd + " --blocks track");
    EXPECT_GT(home["block_cable_max_angle_deg"].get<double>(), 10.0) << c;
    EXPECT_LT(track["block_cable_max_angle_deg"].get<double>(), 0.3) << c;
    EXPECT_EQ(track["blocks"], "track");
    EXPECT_EQ(track["block_at_limit_cycles"].get<int>(), 0);
    EXPECT_LT(track["tracking"]["position"]["max_absolute"].get<double>(), 1e-3) << c;
    EXPECT_GT(track["min_tension"].get<double>(), 4.0) << c;  // taut (f_min 5 N up to dynamics)
  }
  const auto r = cablekit::test::run("simulate ennaiem --exercise ennaiem_figure8 --blocks track");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("no moving blocks"), std::string::npos) << r.out;
}

TEST(CliSimulateTunnel, GuidesAPassiveEndEffectorAroundThePolygon) {
  // No hand: the back of the tunnel drags the end-effector; each task ends with it on the
  // trailing side of the end circle, r from the target (up to the wall's compliance).
  const auto j = runJson("simulate sophia3 --controller tunnel --json");
  const auto& t = j["tunnel"];
  EXPECT_EQ(j["exercise"], "polygon_sophia3");
  EXPECT_EQ(t["tasks"].get<int>(), 8);
  EXPECT_EQ(t["tasks_completed"].get<int>(), 8);
  const double r = t["r"].get<double>();
  EXPECT_LT(t["max_target_distance"].get<double>(), r + 1e-3);
  EXPECT_GT(t["mean_target_distance"].get<double>(), 0.3 * r);
  EXPECT_LT(t["max_outside"].get<double>(), 2e-3);
}

TEST(CliSimulateTunnel, HoldsAgainstASpringHandAtTheSpringBalance) {
  // One task from home to (0, 100) mm against a hand spring (300 N/m) pulling back home: after
  // `time` the tunnel is the circle of radius r about the target and the end-effector rests
  // outside it by d = k_h (L - r) / (k_h + k), L = 100 mm.
  const double kh = 300, k = 1000, L = 0.1, r = 0.02;
  const auto j = runJson(
      "simulate sophia3 --controller tunnel --target 0,100 --hand spring --hand-start 0 "
      "--hand-end 100 --duration 6 --json");
  const auto& t = j["tunnel"];
  const double d = kh * (L - r) / (kh + k);
  EXPECT_NEAR(t["final_outside"].get<double>(), d, 0.1 * d);
  EXPECT_NEAR(t["final_target_distance"].get<double>(), r + d, 0.1 * d);
}

TEST(CliSimulateTunnel, PushesBackAPushingHand) {
  // A 5 N sideways push during the first task: the end-effector leaves the tunnel and the wall
  // (1 N/mm) pushes back. The wall is undamped, so the impact overshoots the static F / k = 5 mm
  // (up to twice for a step at the wall, more with the speed gained inside); after the push the
  // tunnel brings it back inside.
  const double F = 5, k = 1000;
  const auto j = runJson(
      "simulate sophia3 --controller tunnel --hand push --hand-force 5 --hand-start 0.5 "
      "--hand-end 2 --duration 4 --json");
  const auto& t = j["tunnel"];
  EXPECT_GT(t["max_outside"].get<double>(), 0.8 * F / k);
  EXPECT_LT(t["max_outside"].get<double>(), 4 * F / k);
  // The field acts at the estimated pose one period earlier than the simulated one measured.
  EXPECT_NEAR(t["max_field_force"].get<double>(), k * t["max_outside"].get<double>(),
              0.2 * k * t["max_outside"].get<double>());
}

TEST(CliSimulateForce, GravityCompensationRemovesTheSagOnTheTiltedTable) {
  // Operational PD (2000 N/m) on the tilted table (30 deg): without compensation the rest poses
  // sag by m g sin(delta) / k_p = 0.5 9.81 0.5 / 2000 = 1.23 mm along -y (ISO 9283 AP).
  const double sag = 0.5 * 9.81 * std::sin(30 * kDeg) / 2000;
  const std::string base =
      "simulate sophia3 --controller force --exercise polygon_sophia3 --repeat 2 --tilt 30 --json";
  const auto off = runJson(base + " --gravity-compensation off");
  const auto on = runJson(base + " --gravity-compensation on");
  ASSERT_GT(off["pose_measures"].size(), 3u);
  for (const auto& p : off["pose_measures"]) {
    EXPECT_NEAR(p["accuracy"].get<double>(), sag, 0.15 * sag) << p.dump();
    EXPECT_GT(std::abs(p["accuracy_axes"][1].get<double>()), 0.8 * sag);  // along the slope
  }
  for (const auto& p : on["pose_measures"]) EXPECT_LT(p["accuracy"].get<double>(), 0.2 * sag);
  EXPECT_LT(on["tracking"]["position"]["rms"].get<double>(), 1e-3);
  EXPECT_TRUE(on["ok"].get<bool>());
}

TEST(CliSimulate, Iso9283RepeatabilityIsTheCsvsClosedForm) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("cablekit_cli_simulate_iso-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string stem = (dir / "rep").string();
  const auto j = runJson(
      "simulate sophia3 --controller force --exercise polygon_sophia3 --repeat 3 --hand push "
      "--hand-force 2 --json --out " +
      stem);
  ASSERT_FALSE(j["pose_measures"].empty());
  // Read the CSV: t, ref_x, ref_y, sim_x, sim_y, ...
  std::ifstream in(stem + ".csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::array<double, 3>> rows;  // t, sim_x, sim_y
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    rows.push_back({v[0], v[3], v[4]});
  }
  for (const auto& p : j["pose_measures"]) {
    // The attained positions at the recorded times, from the CSV; RP = l + 3 S_l (ISO 9283).
    std::vector<std::array<double, 2>> att;
    for (const auto& t : p["times"]) {
      const double tt = t.get<double>();
      for (const auto& r : rows)
        if (std::abs(r[0] - tt) < 1e-6) att.push_back({r[1], r[2]});
    }
    ASSERT_EQ(att.size(), p["times"].size());
    const double n = static_cast<double>(att.size());
    double bx = 0, by = 0;
    for (const auto& a : att) bx += a[0] / n, by += a[1] / n;
    double l = 0;
    for (const auto& a : att) l += std::hypot(a[0] - bx, a[1] - by) / n;
    double s2 = 0;
    for (const auto& a : att) s2 += std::pow(std::hypot(a[0] - bx, a[1] - by) - l, 2);
    const double rp = l + 3 * std::sqrt(s2 / (n - 1));
    EXPECT_NEAR(p["repeatability"].get<double>(), rp, 1e-8 + 1e-6 * rp);
    const double cx = p["commanded"]["x"].get<double>(), cy = p["commanded"]["y"].get<double>();
    EXPECT_NEAR(p["accuracy"].get<double>(), std::hypot(bx - cx, by - cy), 1e-8);
  }
  // The PD repeats its rest poses well within a millimetre despite the push of the first cycle.
  for (const auto& p : j["pose_measures"]) EXPECT_LT(p["repeatability"].get<double>(), 1e-3);
  fs::remove_all(dir);
}

TEST(CliSimulate, ControllersWriteTheirPlots) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("cablekit_cli_simulate_plots-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string stem = (dir / "w").string();
  const auto j = runJson("simulate sophia3 --controller wall --duration 1 --json --out " + stem);
  for (const char* f : {".csv", "_path.png", "_errors.svg", "_tensions.png", "_wall.png",
                        "_wall.svg", "_force_angle.png", "_force.svg"})
    EXPECT_TRUE(fs::exists(stem + f)) << stem + f;
  EXPECT_EQ(j["files"].size(), 13u);
  std::ifstream in(stem + ".csv");
  std::string header;
  std::getline(in, header);
  EXPECT_NE(header.find("angle_error"), std::string::npos) << header;
  EXPECT_NE(header.find("wall_depth"), std::string::npos) << header;
  fs::remove_all(dir);
}

TEST(CliSimulate, BadControllerInputNamesTheOptionAndTheValue) {
  struct Case {
    const char* args;
    const char* option;
    const char* value;
  };
  for (const Case& c : std::vector<Case>{
           {"--controller wall --scaling softly", "--scaling", "softly"},
           {"--controller wall --wall-stiffness -3", "--wall-stiffness", "-3"},
           {"--controller tunnel --delay1 5", "--delay1", "5"},
           {"--controller tunnel --radius 0", "--radius", "0"},
           {"--controller tunnel --target 1,2,3", "--target", "1,2,3"},
           {"--controller force --exercise polygon_sophia3 --stiffness -1", "--stiffness", "-1"},
           {"--controller force --exercise polygon_sophia3 --gravity-compensation maybe",
            "--gravity-compensation", "maybe"},
           {"--controller wall --repeat 2", "--repeat", "2"},
           {"--controller wall --tilt 95", "--tilt", "95"},
           {"--controller force", "--exercise", ""},
       }) {
    const auto r = run(std::string("simulate sophia3 ") + c.args + " --duration 0.1");
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.option), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.value), std::string::npos) << c.args << "\n" << r.out;
  }
  // A force field on a robot that is not a planar point robot.
  const auto r = run("simulate ennaiem --controller tunnel --exercise ennaiem_figure8");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--controller tunnel"), std::string::npos) << r.out;
}

namespace {

TEST(CliSimulate, Cube2JointControlThroughVoltageDrives) {
  // CUBE^2's DC gear-motors behind an L298N-like bridge (2 V drop, 2 A, 8-bit PWM), the duty from
  // the torque command at the measured speed: the exercise is tracked about as with ideal torque
  // drives, and the bridges do not saturate. Both hold the lower cables at their tension floor
  // (docs/simulate.md "joint"), which the bridge's duty renders less exactly than a torque drive:
  // measured max 0.73 mm against 0.46 mm (RMS 0.25 against 0.21 mm), so the bounds are twice the
  // torque drives' plus 0.1 mm (max) and plus 0.05 mm (RMS).
  const std::string cmd = "simulate cube2 --exercise cube2_shoulder_flexion --duration 6 --json";
  const auto t = runJson(cmd);
  const auto v = runJson(cmd + " --drive voltage");
  EXPECT_EQ(v["drive"], "voltage");
  EXPECT_LT(v["peak_duty"].get<double>(), 1.0);
  EXPECT_GT(v["peak_duty"].get<double>(), 0.05);
  EXPECT_LT(v["tracking"]["position"]["max_absolute"].get<double>(),
            2 * t["tracking"]["position"]["max_absolute"].get<double>() + 0.1e-3);
  EXPECT_TRUE(v["verdict"]["ok"].get<bool>()) << v["verdict"].dump();
  EXPECT_LT(v["tracking"]["position"]["rms"].get<double>(),
            2 * t["tracking"]["position"]["rms"].get<double>() + 0.05e-3);
  auto r = run("simulate sophia3 --controller force --exercise polygon_sophia3 --drive voltage");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--drive voltage"), std::string::npos) << r.out;
  r = run("simulate cube2 --exercise cube2_shoulder_flexion --drive voltage --pwm-bits 40");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--pwm-bits 40"), std::string::npos) << r.out;
}

}  // namespace
