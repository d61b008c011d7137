// Verdicts that do not lie (issue 14): judgeRun over records built by hand, the row-space tension
// solver on rank-deficient structure matrices, the tension floor of the joint PID, and cablekit
// simulate's verdicts, exercise check and built-in exercises from the command.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

#include "cablekit/control/joint_pid.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/measures.hpp"
#include "cablekit/session/record.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "cli_run.hpp"

namespace cablekit {
namespace {

using test::run;
using test::runJson;

/// Runs the command expecting exit status `status` and parses its standard output as JSON.
nlohmann::json runJsonStatus(const std::string& args, int status) {
  const test::CliRun r = run(args, false);
  EXPECT_EQ(r.status, status) << args << "\n" << r.out;
  return nlohmann::json::parse(r.out);
}

/// A record of `rows` rows at 1 ms on robot m: reference and simulated at home, tensions f0.
SessionRecord homeRecord(const RobotModel& m, long rows, double f0) {
  SessionRecord r;
  r.addChannel("t", {"t"});
  std::vector<std::string> pose, cables;
  for (int c = 0; c < m.dof(); ++c) pose.push_back(fmt::format("c{}", c));
  for (int i = 0; i < m.numCables(); ++i) cables.push_back(m.cable(i).name);
  r.addChannel("reference", pose);
  r.addChannel("simulated", pose);
  r.addChannel("tension", cables);
  r.reserve(rows);
  const RecordChannel &t = *r.channel("t"), &ref = *r.channel("reference"),
                      &sim = *r.channel("simulated"), &f = *r.channel("tension");
  for (long k = 0; k < rows; ++k) {
    double* row = r.appendRow();
    row[t.offset] = (k + 1) * 1e-3;
    for (int c = 0; c < m.dof(); ++c) row[ref.offset + c] = row[sim.offset + c] = m.home()[c];
    for (int i = 0; i < m.numCables(); ++i) row[f.offset + i] = f0;
  }
  return r;
}

double& cell(SessionRecord& r, long k, const char* channel, int c) {
  return const_cast<double*>(r.row(k))[r.channel(channel)->offset + c];
}

TEST(RunVerdict, ASoundRunHasNoFinding) {
  const RobotModel m = loadRobot("ennaiem");
  const SessionRecord r = homeRecord(m, 100, 0.5 * (m.cable(0).f_min + m.cable(0).f_max));
  EXPECT_TRUE(judgeRun(m, r).ok());
}

TEST(RunVerdict, EachFindingHasItsFirstTimeCountAndWorstValue) {
  const RobotModel m = loadRobot("ennaiem");  // 1R2T: x, y, theta
  const double fmax = m.cable(2).f_max;
  SessionRecord r = homeRecord(m, 100, 1.0);
  // Position error of 60 mm along y at rows 10..19 (80 mm at row 15), inside the box (|y| <= 100
  // mm): only the error counts.
  for (long k = 10; k < 20; ++k) cell(r, k, "simulated", 1) += k == 15 ? 0.08 : 0.06;
  // 40 deg of orientation error at rows 30..31: the reference turns, the end-effector stays home
  // (inside the box).
  for (long k = 30; k < 32; ++k) cell(r, k, "reference", 2) += 40 * std::numbers::pi / 180;
  // Cable 3 slack at rows 50..57 (8 ms, longer than the device's 5 ms slack rule), cable 1 at
  // row 52 as well; a 2 ms snap at rows 60..61 adds to the count but not to the longest stretch.
  for (long k = 50; k < 58; ++k) cell(r, k, "tension", 3) = 0.0;
  cell(r, 52, "tension", 1) = 0.0;
  for (long k = 60; k < 62; ++k) cell(r, k, "tension", 0) = 0.0;
  // Cable 2 above f_max by 5 % at rows 70 and 71.
  cell(r, 70, "tension", 2) = 1.05 * fmax;
  cell(r, 71, "tension", 2) = 1.02 * fmax;
  // Leaves the box along x at row 90 by 10 mm.
  cell(r, 90, "simulated", 0) = m.workspaceMax()[0] + 0.01;
  cell(r, 90, "reference", 0) = m.workspaceMax()[0] + 0.01;  // no position error with it
  const RunVerdict v = judgeRun(m, r);
  ASSERT_EQ(v.findings.size(), 5u);
  const RunFinding &pos = v.findings[0], &ori = v.findings[1], &box = v.findings[2],
                   &slack = v.findings[3], &above = v.findings[4];
  EXPECT_EQ(pos.kind, RunFindingKind::PositionDiverged);
  EXPECT_EQ(pos.first_row, 10);
  EXPECT_NEAR(pos.first_time, 11e-3, 1e-12);
  EXPECT_EQ(pos.rows, 10);
  EXPECT_NEAR(pos.worst, 0.08, 1e-12);
  EXPECT_EQ(ori.kind, RunFindingKind::OrientationDiverged);
  EXPECT_EQ(ori.first_row, 30);
  EXPECT_EQ(ori.rows, 2);
  EXPECT_NEAR(ori.worst, 40 * std::numbers::pi / 180, 1e-12);
  EXPECT_EQ(box.kind, RunFindingKind::OutsideWorkspace);
  EXPECT_EQ(box.first_row, 90);
  EXPECT_EQ(box.rows, 1);
  EXPECT_EQ(box.index, 0);
  EXPECT_NEAR(box.worst, 0.01, 1e-12);
  EXPECT_EQ(slack.kind, RunFindingKind::SlackCable);
  EXPECT_EQ(slack.first_row, 50);
  EXPECT_EQ(slack.rows, 10);
  EXPECT_EQ(slack.index, 3);
  EXPECT_EQ(slack.worst, 0.0);
  EXPECT_NEAR(slack.longest, 8e-3, 1e-12);
  EXPECT_TRUE(v.notes.empty());
  EXPECT_EQ(above.kind, RunFindingKind::AboveMaxTension);
  EXPECT_EQ(above.first_row, 70);
  EXPECT_EQ(above.rows, 2);
  EXPECT_EQ(above.index, 2);
  EXPECT_NEAR(above.worst, 1.05 * fmax, 1e-12);
}

TEST(RunVerdict, LimitsAreInclusiveBoundsAndNonFiniteIsItsOwnFinding) {
  const RobotModel m = loadRobot("ennaiem");
  SessionRecord r = homeRecord(m, 10, 1.0);
  RunLimits lim;
  cell(r, 2, "simulated", 1) += 0.9 * lim.max_position_error;  // inside the bound
  cell(r, 3, "tension", 0) = 1.005 * m.cable(0).f_max;         // within the 1 % margin
  cell(r, 4, "tension", 0) = 2 * lim.slack_tension;            // loose, not slack
  EXPECT_TRUE(judgeRun(m, r, lim).ok());
  // Slack for 2 ms, shorter than the device's 5 ms slack rule: a note, not a failure.
  ASSERT_NEAR(m.device().faults.slack_time, 5e-3, 1e-12);
  cell(r, 7, "tension", 2) = cell(r, 8, "tension", 2) = 0.0;
  RunVerdict brief = judgeRun(m, r, lim);
  EXPECT_TRUE(brief.ok());
  ASSERT_EQ(brief.notes.size(), 1u);
  EXPECT_EQ(brief.notes[0].kind, RunFindingKind::SlackCable);
  EXPECT_NEAR(brief.notes[0].longest, 2e-3, 1e-12);
  lim.slack_time = 1e-3;  // a stricter rule fails it
  EXPECT_FALSE(judgeRun(m, r, lim).ok());
  lim.slack_time = std::nan("");
  cell(r, 7, "tension", 2) = cell(r, 8, "tension", 2) = 1.0;
  // The run's own f_max (a controller working to 100 N on 94 N cables) replaces the cables'.
  cell(r, 3, "tension", 0) = 1.5 * m.cable(0).f_max;
  EXPECT_FALSE(judgeRun(m, r, lim).ok());
  lim.f_max = CableVector::Constant(m.numCables(), 2 * m.cable(0).f_max);
  EXPECT_TRUE(judgeRun(m, r, lim).ok());
  lim.f_max.resize(0);
  cell(r, 3, "tension", 0) = 1.0;
  cell(r, 6, "simulated", 0) = std::nan("");
  const RunVerdict v = judgeRun(m, r, lim);
  ASSERT_EQ(v.findings.size(), 1u);
  EXPECT_EQ(v.findings[0].kind, RunFindingKind::NonFinite);
  EXPECT_EQ(v.findings[0].first_row, 6);
  lim.max_position_error = 0;
  EXPECT_THROW(judgeRun(m, r, lim), Error);
}

// A rank-deficient A: the exact solver needs independent rows; the row-space solver finds the
// solution of the same problem with the dependent row removed (a second, independent route).
TEST(RowSpaceTensions, DependentRowsGiveTheSolutionOfTheIndependentOnes) {
  StructureMatrix A(3, 4);
  A << 1, -1, 0.5, -0.5,                                      //
      0.2, 0.3, -1, 0.4,                                      //
      2, -2, 1, -1;                                           // twice the first row
  const Wrench w = (Wrench(3) << 0.1, -0.2, 0.2).finished();  // consistent: w2 = 2 w0
  const CableVector lo = CableVector::Constant(4, 0.5), hi = CableVector::Constant(4, 20.0),
                    ref = CableVector::Constant(4, 3.0);
  MinimumNormResult reduced, independent;
  double dropped = -1;
  rowSpaceNearestTensions(A, w, lo, hi, ref, TensionOptions{}, 1e-9, reduced, dropped);
  const StructureMatrix A2 = A.topRows(2);
  const Wrench w2 = w.head(2);
  nearestTensions(A2, w2, lo, hi, ref, TensionOptions{}, independent);
  ASSERT_TRUE(independent.ok());
  ASSERT_TRUE(reduced.ok()) << toString(reduced.status);
  EXPECT_LT(dropped, 1e-12);
  EXPECT_LT((reduced.f - independent.f).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((A * reduced.f - w).norm(), 1e-9);
  EXPECT_EQ(reduced.multipliers.size(), 3);
  // The optimality certificate holds on the rows of A: f - f_ref = A^T y + z.
  EXPECT_LT((reduced.f - ref - A.transpose() * reduced.multipliers - reduced.bound_multipliers)
                .cwiseAbs()
                .maxCoeff(),
            1e-8);
  // An inconsistent w: its part outside the range of A is dropped and reported.
  const Wrench bad = (Wrench(3) << 0.1, -0.2, 0.5).finished();
  rowSpaceNearestTensions(A, bad, lo, hi, ref, TensionOptions{}, 1e-9, reduced, dropped);
  // range(A) = span(e0 + 2 e2, e1) / norms: the off part is (0.5 - 0.2) along (2 e0 - e2)/sqrt5.
  EXPECT_NEAR(dropped, std::abs(2 * 0.1 - 0.5) / std::sqrt(5.0), 1e-12);
}

TEST(RowSpaceTensions, Cube2AtHomeBalancesGravityOnItsRankFiveMatrix) {
  const RobotModel m = loadRobot("cube2");
  KinematicsData kd(m);
  ASSERT_EQ(inverseKinematics(m, m.home(), BlockVector(), kd, kAll), KinematicsStatus::Ok);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(kd.A));
  ASSERT_LT(svd.singularValues()[5], 1e-9 * svd.singularValues()[0]);  // rank 5 at home
  Wrench w = Wrench::Zero(6);
  w[2] = m.platform().mass * 9.81;  // the cables hold the weight (centre of mass at the origin)
  ASSERT_LT(m.platform().com.norm(), 1e-12);
  CableVector lo(6), hi(6);
  for (int i = 0; i < 6; ++i) lo[i] = m.cable(i).f_min, hi[i] = m.cable(i).f_max;
  MinimumNormResult res;
  double dropped = -1;
  rowSpaceNearestTensions(kd.A, w, lo, hi, lo, TensionOptions{}, 1e-9, res, dropped);
  ASSERT_TRUE(res.ok()) << toString(res.status);
  EXPECT_LT(dropped, 1e-12);
  EXPECT_LT((kd.A * res.f - w).norm(), 1e-9);
  EXPECT_GE(res.f.minCoeff(), lo.minCoeff() - 1e-12);
  EXPECT_LE(res.f.maxCoeff(), hi.maxCoeff() + 1e-12);
}

TEST(JointPid, TheTensionFloorHoldsAndDoesNotWindUp) {
  PidGains g;
  g.kp = 2.0, g.ki = 4.0, g.kd = 0.0, g.output_limit = 1.0, g.output_floor = 0.05;
  ASSERT_EQ(g.validate(), "");
  Pid floored(g);
  g.output_floor = -std::numeric_limits<double>::infinity();
  Pid free(g);
  bool sat = false;
  // One second of a negative error: the free PID pays out (u < 0), the floored one holds 0.05.
  double uf = 0, uq = 0;
  for (int k = 0; k < 1000; ++k) {
    uf = floored.update(-0.1, 0.0, 0.0, 1e-3, sat);
    uq = free.update(-0.1, 0.0, 0.0, 1e-3, sat);
  }
  EXPECT_EQ(uf, 0.05);
  EXPECT_TRUE(floored.atFloor());
  EXPECT_LT(uq, -0.2);
  EXPECT_FALSE(free.atFloor());
  EXPECT_DOUBLE_EQ(floored.integral(), 0.0);  // no wind-up against the floor (it starts there)
  EXPECT_NEAR(free.integral(), -0.1, 1e-9);
  // The error turns: the floored PID answers at once with kp e (its integral did not wind up).
  EXPECT_NEAR(floored.update(0.1, 0.0, 0.0, 1e-3, sat), 2.0 * 0.1 + 4.0 * 0.1 * 1e-3, 1e-12);
  EXPECT_FALSE(floored.atFloor());
  PidGains bad = g;
  bad.output_floor = 2.0;  // above the limit
  EXPECT_NE(bad.validate().find("output_floor"), std::string::npos);
}

// From the command: the cases the issue saw, before the fix reported "ok" with exit 0.
TEST(CliVerdict, ADivergedRunFailsAndSaysWhenItStarted) {
  const auto r =
      run("simulate ennaiem --exercise ennaiem_figure8 --hand push --hand-force 1e6 --duration 3");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("FAILED: diverged: position error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("slack cable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict: FAILED"), std::string::npos) << r.out;
  const auto j = runJsonStatus(
      "simulate ennaiem --exercise ennaiem_figure8 --hand push --hand-force 1e6 --duration 3 "
      "--json",
      1);
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_FALSE(j["verdict"]["ok"].get<bool>());
  bool position = false;
  for (const auto& f : j["verdict"]["findings"]) {
    if (f["kind"] == "position_diverged") {
      position = true;
      // The push starts at --hand-start 1 s; the error grows past 50 mm right after.
      EXPECT_GE(f["first_time"].get<double>(), 1.0);
      EXPECT_LT(f["first_time"].get<double>(), 1.5);
      EXPECT_GT(f["worst"].get<double>(), 0.05);
    }
  }
  EXPECT_TRUE(position) << j["verdict"].dump();
}

TEST(CliVerdict, AnUnstableGainIsAFailedRun) {
  const auto j = runJsonStatus(
      "simulate ennaiem --exercise ennaiem_figure8 --bandwidth 1e6 --duration 2 --json", 1);
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_FALSE(j["verdict"]["findings"].empty());
}

TEST(CliVerdict, AnExerciseOutsideTheBoxIsRefusedAtOnceNamingWhereAndWhen) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("cablekit_verdict-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string far = (dir / "far.csv").string();
  {
    // ennaiem's box ends at |x| = 0.2 m or so; 2 s from home to x = 900 mm.
    std::ofstream f(far);
    f << "# robot: ennaiem\nt,x_mm,y_mm,theta_deg\n0,0,0,0\n1,100,0,0\n2,900,0,0\n";
  }
  auto r = run("simulate ennaiem --exercise " + far);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("cannot follow it: it leaves the workspace box at t = "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(x)"), std::string::npos) << r.out;
  // --no-check runs it, and the run's verdict says it left the box.
  r = run("simulate ennaiem --no-check --exercise " + far);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("verdict: FAILED"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(CliVerdict, EveryBuiltInExerciseRunsCleanlyOnItsRobot) {
  for (const std::string& name : builtinExerciseNames()) {
    const Trajectory t = loadTrajectory(name);
    const std::string robot = t.info().robot;
    ASSERT_FALSE(robot.empty()) << name << " names no robot";
    const auto j = runJson("simulate " + robot + " --exercise " + name + " --json");
    EXPECT_TRUE(j["ok"].get<bool>()) << name << ": " << j["verdict"].dump();
    EXPECT_EQ(j["status"], "ok") << name;
    EXPECT_EQ(j["controller_faults"].get<long>(), 0) << name;
    EXPECT_TRUE(j["verdict"]["findings"].empty()) << name << ": " << j["verdict"].dump();
    // Taut cables all along: above the slack bound, not only at the end.
    EXPECT_GT(j["min_tension"].get<double>(), 0.1) << name;
  }
}

}  // namespace
}  // namespace cablekit
