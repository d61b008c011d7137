// Session (session/session.hpp), its record and measures (session/measures.hpp) and the JSON of
// results (cablekit_json): a session on the Runner's plant is the Runner's run bit for bit, the
// tension clamp sends r f_max / G, stop and duration end a run where they say, the CSV is the
// record, and the measures are their closed forms on hand-made records.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stop_token>
#include <string>
#include <vector>

#include "cablekit/control/controller.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/measures.hpp"
#include "cablekit/session/runner_backend.hpp"
#include "cablekit/session/session.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "cablekit_json/results.hpp"

using namespace cablekit;

namespace {

/// Hardware-like drives: no true state; time advances by the period; the last write kept.
class FakeDrives final : public DriveBackend {
 public:
  explicit FakeDrives(int n) : n_(n) {}
  double period() const noexcept override { return 1e-3; }
  BackendStatus read(SensorReadings& r) noexcept override {
    r.time = t_;
    r.motor_angle.setZero(n_);
    r.motor_speed.setZero(n_);
    return BackendStatus::Ok;
  }
  BackendStatus write(const DriveCommand& c) noexcept override {
    written = c;
    return BackendStatus::Ok;
  }
  BackendStatus advance() noexcept override {
    t_ += 1e-3;
    return BackendStatus::Ok;
  }
  DriveCommand written;

 private:
  int n_;
  double t_ = 0.0;
};

/// A controller that asks fixed tensions (as static torques r f / G).
class FixedTensions final : public Controller {
 public:
  FixedTensions(const DriveMap& d, CableVector f) : Controller(ControllerSpec{}), d_(d), f_(f) {
    pose_.setZero(2);
  }
  bool warmStart(const Pose&, CableVector& f) noexcept override {
    f = f_;
    return true;
  }
  void setGoal(const ControllerGoal&, double) noexcept override {}
  ControllerStatus update(const SensorReadings&, DriveCommand& out) noexcept override {
    out.mode = DriveMode::Torque;
    out.value.resize(f_.size());
    for (int i = 0; i < f_.size(); ++i) out.value[i] = d_.torque(i, f_[i]);
    return ControllerStatus::Ok;
  }
  void reset() noexcept override {}
  const Pose& pose() const noexcept override { return pose_; }
  const Pose& reference() const noexcept override { return pose_; }
  const CableVector& tensions() const noexcept override { return f_; }
  const BlockVector& blocks() const noexcept override { return blocks_; }
  void setBlocks(const BlockVector& s) noexcept override { blocks_ = s; }

 private:
  const DriveMap& d_;
  CableVector f_;
  Pose pose_;
  BlockVector blocks_;
};

/// The joint controller following polygon_sophia3 from its start.
std::unique_ptr<Controller> jointOnPolygon(const RobotModel& m, const DriveMap& d,
                                           const Trajectory& ex) {
  ControllerSpec spec;
  auto c = makeController(m, d, spec);
  ControllerGoal g;
  g.kind = ControllerGoal::Kind::Trajectory;
  g.trajectory = &ex;
  c->setGoal(g, 0.0);
  return c;
}

}  // namespace

TEST(Session, OnTheRunnersPlantIsTheRunnersRunBitForBit) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap drives(m);
  const Trajectory ex = loadTrajectory("polygon_sophia3");
  TrajectoryState s0;
  ex.evaluate(ex.startTime(), s0);
  SimulatorOptions so;
  so.cable_damping_time = 1e-3;
  // Before: the Runner calls the controller itself.
  auto a = jointOnPolygon(m, drives, ex);
  Simulator simA(m, so);
  simA.reset(s0.pose, a->start(s0.pose), m.homeBlocks());
  Runner runner(simA);
  std::vector<Pose> poses;
  std::vector<CableVector> tensions;
  runner.run(
      0.3, [&](const SensorReadings& in, DriveCommand& out) { a->update(in, out); },
      [&](const Runner&) {
        poses.push_back(simA.state().pose);
        tensions.push_back(simA.outputs().tension);
      });
  // After: a Session on a RunnerBackend.
  auto b = jointOnPolygon(m, drives, ex);
  Simulator simB(m, so);
  simB.reset(s0.pose, b->start(s0.pose), m.homeBlocks());
  RunnerBackend backend(simB, RunOptions{});
  SessionOptions o;
  o.duration = 0.3;
  o.limits = TensionLimitMode::None;
  Session session(m, drives, backend, *b, o);
  EXPECT_EQ(session.run(), SessionStatus::Ok);
  const SessionRecord& r = session.record();
  ASSERT_EQ(r.rows(), 300);
  ASSERT_EQ(poses.size(), 300u);
  EXPECT_EQ(backend.runner().physicsSteps(), 3000);
  const RecordChannel &sim = *r.channel("simulated"), &f = *r.channel("tension");
  for (long k = 0; k < r.rows(); ++k) {
    for (int i = 0; i < 2; ++i) ASSERT_EQ(r.at(k, sim, i), poses[static_cast<size_t>(k)][i]);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(r.at(k, f, i), tensions[static_cast<size_t>(k)][i]);
  }
  EXPECT_NEAR(r.at(299, *r.channel("t"), 0), 0.3, 1e-12);
  EXPECT_EQ(session.cycle(), SessionStatus::Finished);
  EXPECT_EQ(r.channel("reference")->columns, (std::vector<std::string>{"ref_x", "ref_y"}));
}

TEST(Session, ClampSendsTheTorqueOfTheBoundAndCountsTheCycle) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap drives(m);
  FakeDrives dev(3);
  CableVector ask(3);
  ask << 0.0, 1e4, 0.5 * (m.cable(2).f_min + m.cable(2).f_max);
  FixedTensions ctl(drives, ask);
  SessionOptions o;
  o.duration = 0.002;
  Session s(m, drives, dev, ctl, o);
  EXPECT_EQ(s.cycle(), SessionStatus::Ok);
  auto torque = [&](int i, double f) {  // tau = r f / G (thesis (2.18) at rest)
    return drives.winch(i).drum_radius * f / m.cable(i).winch.gear_ratio;
  };
  EXPECT_NEAR(dev.written.value[0], torque(0, m.cable(0).f_min), 1e-12);
  EXPECT_NEAR(dev.written.value[1], torque(1, m.cable(1).f_max), 1e-12);
  EXPECT_NEAR(dev.written.value[2], torque(2, ask[2]), 1e-12);
  EXPECT_EQ(s.counters().limited, 1);
  // Hardware: no simulated pose or true tension channels; the commanded tensions are recorded.
  EXPECT_EQ(s.record().channel("simulated"), nullptr);
  EXPECT_EQ(s.record().channel("tension"), nullptr);
  EXPECT_EQ(s.record().at(0, *s.record().channel("tension_commanded"), 1), 1e4);
  EXPECT_DOUBLE_EQ(s.time(), 1e-3);
  // None: sent as asked.
  SessionOptions none = o;
  none.limits = TensionLimitMode::None;
  Session n(m, drives, dev, ctl, none);
  n.cycle();
  EXPECT_NEAR(dev.written.value[1], torque(1, 1e4), 1e-9);
  EXPECT_EQ(n.counters().limited, 0);
}

TEST(Session, StopRequestEndsTheRunAtThatCycleAndProgressIsCalled) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap drives(m);
  FakeDrives dev(3);
  FixedTensions ctl(drives, CableVector::Constant(3, 20.0));
  SessionOptions o;
  o.duration = 1.0;
  o.progress_interval = 0.01;  // every 10 cycles
  Session s(m, drives, dev, ctl, o);
  std::stop_source stop;
  int calls = 0;
  const SessionStatus st = s.run(
      [&](const Session& x) {
        ++calls;
        if (x.counters().cycles >= 50) stop.request_stop();
      },
      stop.get_token());
  EXPECT_EQ(st, SessionStatus::Stopped);
  EXPECT_EQ(s.counters().cycles, 50);
  EXPECT_EQ(s.record().rows(), 50);
  EXPECT_EQ(calls, 6);  // cycles 10..50, and the end
  EXPECT_EQ(s.plannedCycles(), 1000);
}

TEST(Session, OptionsNameWhatIsWrong) {
  const RobotModel m = loadRobot("sophia3");
  SessionOptions o;
  o.duration = -1;
  EXPECT_NE(o.validate(m, 1e-3).find("duration"), std::string::npos);
  o.duration = 1;
  o.f_max = CableVector::Constant(2, 10.0);
  EXPECT_NE(o.validate(m, 1e-3).find("f_max: 2 values for 3 cables"), std::string::npos);
  o.f_max = CableVector::Constant(3, 1.0);
  o.f_min = CableVector::Constant(3, 2.0);
  EXPECT_NE(o.validate(m, 1e-3).find("f_min, f_max: cable"), std::string::npos);
  o.f_min.resize(0), o.f_max.resize(0);
  o.progress_interval = 0;
  EXPECT_NE(o.validate(m, 1e-3).find("progress_interval"), std::string::npos);
  o.progress_interval = 0.1;
  EXPECT_EQ(o.validate(m, 1e-3), "");
  EXPECT_NE(o.validate(m, 0).find("period"), std::string::npos);
}

TEST(SessionRecord, CsvIsTheRowsInTheChannelsOrder) {
  SessionRecord r;
  r.addChannel("t", {"t"});
  r.addChannel("p", {"a", "b"});
  EXPECT_THROW(r.addChannel("p", {"c"}), Error);
  r.reserve(2);
  double* row = r.appendRow();
  row[0] = 0.001, row[1] = 1.0 / 3.0, row[2] = -2.5e-7;
  row = r.appendRow();
  row[0] = 0.002, row[1] = 4, row[2] = 1e10;
  EXPECT_EQ(r.appendRow(), nullptr);  // full
  std::ostringstream all, some;
  r.writeCsv(all);
  EXPECT_EQ(all.str(), "t,a,b\n0.001,0.333333333,-2.5e-07\n0.002,4,1e+10\n");
  r.writeCsv(some, {"p", "t"});
  EXPECT_EQ(some.str(), "a,b,t\n0.333333333,-2.5e-07,0.001\n4,1e+10,0.002\n");
  EXPECT_THROW(r.writeCsv(some, {"q"}), Error);
  EXPECT_EQ(r.pose(1, *r.channel("p"))[1], 1e10);
}

TEST(SessionMeasures, RestKnotsAndTheirVisitsAcrossRepeats) {
  // Knots (0,0) (1,0) (1,0) (0,0) at rest at t = 0, 1, 2, 3: the hold (1,0) ends at knot 2, the
  // last knot is 3.
  Eigen::MatrixXd p(2, 4), v = Eigen::MatrixXd::Zero(2, 4);
  p << 0, 1, 1, 0, 0, 0, 0, 0;
  const Trajectory t(MotionPattern::PlanarPoint, {0, 1, 2, 3}, p, v);
  EXPECT_EQ(restKnots(t), (std::vector<int>{2, 3}));
  const std::vector<Pose> targets = restTargets(t);  // (1, 0), then back at (0, 0)
  ASSERT_EQ(targets.size(), 2u);
  EXPECT_EQ(targets[0][0], 1.0);
  EXPECT_EQ(targets[1][0], 0.0);
  // Two cycles of T = 3 s at 0.5 s: times 2, 3, 5, 6 -> rows 3, 5, 9, 11 (row k ends at (k+1) h).
  const std::vector<PoseVisit> vs = restPointVisits(t, 2, 0.5, 11);
  ASSERT_EQ(vs.size(), 3u);  // row 11 is outside 11 rows
  EXPECT_EQ(vs[0].row, 3);
  EXPECT_EQ(vs[1].row, 5);
  EXPECT_EQ(vs[2].row, 9);
  EXPECT_EQ(vs[2].id, 1);
  EXPECT_EQ(vs[1].commanded[0], 0.0);
}

TEST(SessionMeasures, Iso9283AndTensionExtremaAreTheirClosedForms) {
  SessionRecord r;
  r.addChannel("t", {"t"});
  r.addChannel("simulated", {"sim_x", "sim_y"});
  r.addChannel("tension", {"f1", "f2"});
  r.reserve(3);
  const double rows[3][5] = {{0.1, 0, 0, 3, 7}, {0.2, 2e-3, 0, 9, -1}, {0.3, 5, 5, 9, 2}};
  for (const auto& x : rows) std::copy(x, x + 5, r.appendRow());
  Pose c(2);
  c << 1e-3, 1e-3;
  // Two visits of pose 1 at (0, 0) and (2, 0) mm: barycentre (1, 0) mm, AP = 1 mm, l_j = 1 mm,
  // S_l = 0, RP = l + 3 S_l = 1 mm; CUBE^2 (12): R_x = 1 mm, R_y = 0. Pose 2 visited once: none.
  const std::vector<PoseMeasure> pm =
      poseMeasures(MotionPattern::PlanarPoint, r, {{1, 0, c}, {1, 1, c}, {2, 2, c}, {1, 7, c}});
  ASSERT_EQ(pm.size(), 1u);
  EXPECT_EQ(pm[0].iso.count, 2);
  EXPECT_NEAR(pm[0].iso.barycentre.x(), 1e-3, 1e-15);
  EXPECT_NEAR(pm[0].iso.accuracy, 1e-3, 1e-15);
  EXPECT_NEAR(pm[0].iso.repeatability, 1e-3, 1e-15);
  EXPECT_NEAR(pm[0].axes.repeatability.x(), 1e-3, 1e-15);
  EXPECT_NEAR(pm[0].axes.repeatability.y(), 0.0, 1e-15);
  EXPECT_EQ(pm[0].times, (std::vector<double>{0.1, 0.2}));
  const TensionExtrema e = tensionExtrema(r);
  EXPECT_EQ(e.max, 9);  // first reached by cable 1 (index 0) in row 2
  EXPECT_EQ(e.max_cable, 0);
  EXPECT_EQ(e.min, -1);
  const TrackingErrors te = trackingErrors(MotionPattern::PlanarPoint, r, "simulated", "simulated");
  EXPECT_EQ(te.position.max_absolute, 0.0);
  EXPECT_EQ(te.position.count, 3);
  EXPECT_THROW(tensionExtrema(r, "nope"), Error);
}

TEST(SessionMeasures, BlockGuideAngleVanishesWhenTheBlocksTrack) {
  const RobotModel m = loadRobot("sophia3");
  SessionRecord r;
  r.addChannel("simulated", {"x", "y"});
  std::vector<std::string> b;
  for (const Block& k : m.blocks()) b.push_back(k.name);
  r.addChannel("block", b);
  r.reserve(1);
  double* row = r.appendRow();
  Pose x(2);
  x << 0.05, 0.02;
  const BlockVector s = trackingBlocks(m, x);
  row[0] = x[0], row[1] = x[1];
  for (int k = 0; k < m.numBlocks(); ++k) row[2 + k] = s[k];
  const BlockGuideAngle a = blockGuideAngle(m, r);
  EXPECT_TRUE(a.active);
  EXPECT_LT(a.max_angle, 1e-9);  // thesis 3.24: the cable leaves orthogonally to the guide
  EXPECT_FALSE(blockGuideAngle(loadRobot("cube2"), r).active);
}

TEST(ResultsJson, KeysAndValuesOfTheMeasuresAndTheSummary) {
  ErrorStatistics s;
  s.count = 2, s.rms = 0.5, s.max_absolute = 1.0;
  const nlohmann::json j = toJson(s);
  EXPECT_EQ(j["count"], 2);
  EXPECT_EQ(j["rms"], 0.5);
  EXPECT_EQ(j["max_absolute"], 1.0);
  PoseMeasure p;
  p.id = 3;
  p.commanded.resize(2);
  p.commanded << 0.1, 0.2;
  p.times = {1.0, 2.0};
  const nlohmann::json pj = toJson(MotionPattern::PlanarPoint, p);
  EXPECT_EQ(pj["pose"], 3);
  EXPECT_EQ(pj["commanded"]["y"], 0.2);
  EXPECT_EQ(pj["times"].size(), 2u);
  EXPECT_FALSE(pj.contains("accuracy_angles"));
  const RobotModel m = loadRobot("sophia3");
  const DriveMap drives(m);
  FakeDrives dev(3);
  FixedTensions ctl(drives, CableVector::Constant(3, 20.0));
  SessionOptions o;
  o.duration = 0.005;
  Session ses(m, drives, dev, ctl, o);
  const SessionStatus st = ses.run();
  const nlohmann::json sj = summaryJson(ses, st);
  EXPECT_EQ(sj["status"], "ok");
  EXPECT_EQ(sj["cycles"], 5);
  EXPECT_EQ(sj["ok"], true);
  EXPECT_EQ(sj["controller"]["type"], "joint");
  EXPECT_EQ(sj["controller"]["counters"]["saturated_cycles"], 0);
  TensionExtrema e;
  e.max = 12, e.max_cable = 1, e.min = 3;
  EXPECT_EQ(toJson(m, e)["max_tension_cable"], m.cable(1).name);
}
