// CUBE^2's autotuning with the camera in the loop (docs/vision.md, "Autotuning"): the vision pose
// source against the renderer's truth, locate-move iterations to home from start poses whose
// encoder zeros are unknown, and the aborts when the marker is hidden or the pose jumps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "cablekit/device/vision_pose_source.hpp"
#include "runtime_rig.hpp"

namespace cablekit {
namespace {

using S = DeviceState;
constexpr double mm = 1e-3, deg = 3.14159265358979323846 / 180;

Pose poseMmDeg(double x, double y, double z, double a, double b, double c) {
  Pose p(6);
  p << x * mm, y * mm, z * mm, a * deg, b * deg, c * deg;
  return p;
}

/// CUBE^2 for the pose sources, which keep a reference to their robot.
const RobotModel& cube2() {
  static const RobotModel m = loadRobot("cube2");
  return m;
}

/// The runtime rig with the simulated device's pose source replaced by `source`.
struct VisionRig {
  test::RuntimeRig rig;
  VisionRig(SimulatedPoseSource& source, std::uint64_t seed, const Pose& start)
      : rig("cube2", seed, start) {
    rig.runtime.reset();
    rig.device.pose_source = PoseSourceKind::Vision;
    rig.device.vision = &source;
    rig.backend = std::make_unique<SimulatedBackend>(rig.model, rig.device, start,
                                                     test::restTensions(rig.model, start));
    rig.runtime = std::make_unique<Runtime>(rig.model, *rig.backend, rig.options);
  }
  /// The transition out of autotuning (its cause and time), empty cause when none.
  std::pair<std::string, double> leftAutotuning() const {
    for (const RuntimeEvent& e : rig.events)
      if (e.kind == RuntimeEvent::Kind::Transition && e.from == S::Autotuning)
        return {e.cause, e.time};
    return {"", -1.0};
  }
};

TEST(AutotuneVision, PoseSourceMatchesTheRenderedTruthAndSeesNoHiddenMarker) {
  const RobotModel m = loadRobot("cube2");
  VisionPoseSource vs(m);
  SimulatorState st;
  st.pose = poseMmDeg(40, -25, 30, 4, -3, 5);
  Pose out;
  ASSERT_TRUE(vs.measure(st, out)) << vs.lastReason();
  // One frame, noise 2: the marker's tilt error times its 148 mm lever arm dominates (docs).
  EXPECT_LT((out.head(3) - st.pose.head(3)).norm(), 3 * mm);
  EXPECT_LT((out.tail(3) - st.pose.tail(3)).cwiseAbs().maxCoeff(), 1.5 * deg);
  // A still platform: successive frames' positions differ by the measurement only, well inside
  // the jump allowance of 2 max_speed / 30 fps (6 mm on CUBE^2) that the runtime leaves them.
  st.pose = poseMmDeg(0, 0, 0, 0, 0, 0);  // face-on at home: the worst tilt noise (docs/vision.md)
  Pose prev;
  double worst = 0.0;
  for (int k = 0; k < 30; ++k) {
    ASSERT_TRUE(vs.measure(st, out)) << vs.lastReason();
    if (k > 0) worst = std::max(worst, (out.head(3) - prev.head(3)).norm());
    prev = out;
  }
  std::printf("still platform at home: largest frame-to-frame change %.3f mm in 30 frames\n",
              worst / mm);
  EXPECT_LT(worst, 2 * loadRobot("cube2").device().limits.max_speed / 30);
  vs.scene().occlusion = {0, 0, 640, 480};  // a hand over the whole view
  EXPECT_FALSE(vs.measure(st, out));
  EXPECT_EQ(vs.frames(), 32);
  EXPECT_EQ(vs.found(), 31);
}

TEST(AutotuneVision, LocatesAndMovesHomeWithinTwoMillimetres) {
  // A critical pose (the box's +X limit) and a tilted start; encoder zeros unknown (+-0.5 turn).
  const Pose starts[] = {poseMmDeg(80, 0, 0, 0, 0, 0), poseMmDeg(-35, 30, -55, 6, -5, 4)};
  std::uint64_t seed = 3;
  for (const Pose& x : starts) {
    VisionPoseSource vs(cube2());
    VisionRig v(vs, seed++, x);
    test::RuntimeRig& r = v.rig;
    ASSERT_TRUE(r.calibrate()) << toString(r.runtime->state()) << " from " << x.transpose();
    EXPECT_EQ(v.leftAutotuning().first, "autotune_done");
    const int it = r.runtime->autotuneIterations();
    EXPECT_GE(it, 1);
    EXPECT_LE(it, 5);
    r.wait(0.3);
    // The truth (not the camera) is home, and the reset encoders agree with it.
    EXPECT_LT(r.backend->trueState()->pose.head(3).norm(), 2 * mm) << "from " << x.transpose();
    EXPECT_LT(r.estimateError(), 1 * mm);
    EXPECT_TRUE(r.of(RuntimeEvent::Kind::Fault).empty());
    EXPECT_GT(vs.found(), 10 * it);  // each locate averaged ten frames
  }
}

TEST(AutotuneVision, MarkerHiddenForHalfASecondStops) {
  VisionPoseSource vs(cube2());
  VisionRig v(vs, 7, poseMmDeg(0, 60, 20, 0, 0, 0));
  test::RuntimeRig& r = v.rig;
  r.run(1);
  r.send(DeviceEvent::Enable);
  r.wait(0.8);  // the first locate is done and the move home has begun
  ASSERT_EQ(r.runtime->state(), S::Autotuning);
  const double hidden = r.backend->trueState()->time;
  vs.scene().occlusion = {0, 0, 640, 480};
  ASSERT_TRUE(r.until(S::WaitingForEnable, 2.0));
  const auto [cause, t] = v.leftAutotuning();
  EXPECT_EQ(cause, "marker_lost");
  // The last frame with a pose came at most one frame interval (1/30 s) before the hand.
  EXPECT_GT(t - hidden, 0.5 - 1.0 / 30 - 1e-3);
  EXPECT_LE(t - hidden, 0.5 + 2e-3);
  EXPECT_TRUE(r.runtime->row().inhibited);
}

/// The camera in the loop, its positions moved by `offset` once `jump` is set: what a wrong
/// object taken for the marker, or the mirror solution of a planar square, would report.
struct JumpingSource final : SimulatedPoseSource {
  VisionPoseSource& camera;
  bool jump = false;
  Vec3 offset = Vec3::Zero();
  explicit JumpingSource(VisionPoseSource& c) : camera(c) {}
  bool measure(const SimulatorState& truth, Pose& measured) noexcept override {
    if (!camera.measure(truth, measured)) return false;
    if (jump) measured.head(3) += offset;
    return true;
  }
};

TEST(AutotuneVision, APoseJumpBeyondTheSpeedLimitStops) {
  VisionPoseSource vs(cube2());
  JumpingSource js(vs);
  VisionRig v(js, 9, poseMmDeg(-50, 0, -30, 0, 0, 0));
  test::RuntimeRig& r = v.rig;
  r.run(1);
  r.send(DeviceEvent::Enable);
  r.wait(0.8);  // moving home at up to the speed limit: no jump so far
  ASSERT_EQ(r.runtime->state(), S::Autotuning);
  // 12 mm between two frames 1/30 s apart is 0.36 m/s, four times CUBE^2's 0.09 m/s.
  js.offset = Vec3(0, 12 * mm, 0);
  js.jump = true;
  ASSERT_TRUE(r.until(S::WaitingForEnable, 0.1));
  EXPECT_EQ(v.leftAutotuning().first, "pose_jump");
}

TEST(AutotuneVision, ASecondRedSquareWithTheMarkerCoveredIsNoPose) {
  VisionPoseSource vs(cube2());
  VisionRig v(vs, 9, poseMmDeg(-50, 0, -30, 0, 0, 0));
  test::RuntimeRig& r = v.rig;
  r.run(1);
  r.send(DeviceEvent::Enable);
  r.wait(0.8);
  ASSERT_EQ(r.runtime->state(), S::Autotuning);
  // The marker covered by a hand, a red square of its size 100 px (about 160 mm) away: the
  // detector does not take it for the marker, so autotuning sees the marker lost.
  RenderTruth truth;
  MarkerSpec marker;
  marker.marker_to_platform = defaultMarkerMount(r.model);
  renderScene(r.model, r.backend->trueState()->pose, vs.camera(), {marker}, {}, &truth);
  vs.scene().occlusion = {truth.centre.x() - 40, truth.centre.y() - 40, 80, 80};
  Distractor d;
  d.shape = Distractor::Shape::Rectangle;
  d.centre = truth.centre + Vec2(0, truth.centre.y() > 240 ? -100 : 100);
  d.size = Vec2(42, 42);
  vs.scene().distractors = {d};
  const long found = vs.found();
  ASSERT_TRUE(r.until(S::WaitingForEnable, 1.0));
  EXPECT_EQ(v.leftAutotuning().first, "marker_lost");
  EXPECT_EQ(vs.found(), found);  // not one frame gave a pose
}

}  // namespace
}  // namespace cablekit
