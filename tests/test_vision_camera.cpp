// A real camera as the pose source (issue 13, docs/vision.md "A real webcam"): frames of known
// poses rendered into an image sequence and opened with VideoCapture as the camera; the poses
// published by the camera thread against the rendered truth, the handoff while the thread works,
// staleness, errors naming a missing device, repeated start and stop, and the runtime's
// autotuning fed from the camera (its marker-lost stop when the frames end).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cablekit/device/camera_pose_source.hpp"
#include "runtime_rig.hpp"
#include "support.hpp"
#include "vision_rig.hpp"

namespace cablekit {
namespace {

namespace fs = std::filesystem;
using test::cube2;
using test::errorOf;
using test::kDeg;
constexpr double mm = 1e-3;

Pose poseMmDeg(double x, double y, double z, double a, double b, double c) {
  Pose p(6);
  p << x * mm, y * mm, z * mm, a * kDeg, b * kDeg, c * kDeg;
  return p;
}

/// A scratch folder, removed at the end.
struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) {
    dir = fs::temp_directory_path() /
          (std::string("cablekit-camera-") + name + "-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
  std::string pattern() const { return (dir / "frame_%04d.png").string(); }
};

/// Renders `poses` as a webcam in room light sees them (noise 2, defocus 0.5 px, a new noise
/// seed per frame) into dir/frame_0000.png...
void writeSequence(const Scratch& s, const std::vector<Pose>& poses) {
  const CameraModel cam = loadCamera("cube2_webcam");
  RenderOptions o;
  o.noise = 2.0;
  o.blur = 0.5;
  char name[32];
  for (size_t k = 0; k < poses.size(); ++k) {
    o.seed = 100 + k;
    std::snprintf(name, sizeof name, "frame_%04zu.png", k);
    writeImage(renderScene(cube2(), poses[k], cam, {test::redSquare()}, o),
               (s.dir / name).string());
  }
}

/// Poses over the box, tilted a little (the autotuning's start poses).
std::vector<Pose> knownPoses() {
  return {poseMmDeg(0, 0, 0, 0, 0, 0),        poseMmDeg(40, -25, 30, 4, -3, 5),
          poseMmDeg(-60, 35, -40, -3, 2, -6), poseMmDeg(75, 60, 10, 2, 4, 0),
          poseMmDeg(-30, -70, 55, 0, -4, 3),  poseMmDeg(10, 20, -70, 5, 0, -2),
          poseMmDeg(-75, -10, 20, -2, -2, 8), poseMmDeg(55, -55, -25, 3, 3, -4)};
}

/// One frame's error bound at noise 2: the marker's tilt error times its 148 mm lever arm
/// dominates the platform's position, most where the marker faces the camera and IPPE's two
/// solutions fit alike (docs/vision.md, "Accuracy": one frame at noise up to 5, p95 3.2 mm, max
/// 11.3 mm; rotation p95 1.0 deg, max 4.3 deg).
void expectNear(const Pose& located, const Pose& truth, long frame) {
  EXPECT_LT((located.head(3) - truth.head(3)).norm(), 6 * mm) << "frame " << frame;
  EXPECT_LT((located.tail(3) - truth.tail(3)).cwiseAbs().maxCoeff(), 2.5 * kDeg)
      << "frame " << frame;
}

/// The results of the frames one by one (CameraFrameLocator, no thread): what the camera thread
/// must publish, frame for frame, to the last bit.
std::vector<CameraPose> oneByOne(const CameraPoseOptions& o) {
  CameraFrameLocator loc(cube2(), o);
  std::vector<CameraPose> v;
  CameraPose p;
  while (loc.next(p)) v.push_back(p);
  return v;
}

/// The same frame's result from the thread and from oneByOne.
void expectSame(const CameraPose& a, const CameraPose& b) {
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.found, b.found) << a.frame;
  EXPECT_EQ(a.confidence, b.confidence) << a.frame;
  ASSERT_EQ(a.platform.size(), b.platform.size()) << a.frame;
  for (int i = 0; i < a.platform.size(); ++i) EXPECT_EQ(a.platform[i], b.platform[i]) << a.frame;
}

CameraPoseOptions sequence(const Scratch& s, double rate) {
  CameraPoseOptions o;
  o.device = s.pattern();
  o.frame_rate = rate;
  return o;
}

/// Waits (wall clock) until the source's thread has stopped by itself, at most `limit` s.
bool waitEnded(CameraPoseSource& src, double limit) {
  const double t0 = cameraClock();
  while (src.running() && cameraClock() - t0 < limit)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return !src.running();
}

TEST(VisionCameraSource, ImageSequenceFramesOneByOneMatchTheRenderedPoses) {
  Scratch s("locator");
  const std::vector<Pose> poses = knownPoses();
  writeSequence(s, poses);
  CameraFrameLocator loc(cube2(), sequence(s, 0));
  EXPECT_EQ(loc.camera().name, "cube2_webcam");
  EXPECT_TRUE(loc.controls().empty());  // a file: no device controls
  CameraPose p;
  for (size_t k = 0; k < poses.size(); ++k) {
    ASSERT_TRUE(loc.next(p)) << k;
    EXPECT_EQ(p.frame, static_cast<long>(k));
    ASSERT_TRUE(p.found) << k << ": " << p.reason.data();
    EXPECT_GT(p.confidence, 0.5);
    expectNear(p.platform, poses[k], p.frame);
  }
  EXPECT_FALSE(loc.next(p));  // the sequence ends
  EXPECT_TRUE(p.ended);
  EXPECT_EQ(p.frames, static_cast<long>(poses.size()));
  EXPECT_EQ(p.located, static_cast<long>(poses.size()));
  EXPECT_EQ(p.not_found, 0);
}

TEST(VisionCameraSource, ThreadPublishesEveryFramesPoseAtItsRate) {
  Scratch s("thread");
  const std::vector<Pose> poses = knownPoses();
  writeSequence(s, poses);
  CameraPoseSource src(cube2(), sequence(s, 30));
  EXPECT_EQ(src.latest().frame, -1);  // nothing before the start
  const double t0 = cameraClock();
  src.start();
  std::map<long, CameraPose> seen;
  while (src.running() || seen.empty()) {
    const CameraPose p = src.latest();
    if (p.frame >= 0) seen[p.frame] = p;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
    if (cameraClock() - t0 > 10) break;
  }
  ASSERT_TRUE(waitEnded(src, 2.0));
  const CameraPose last = src.latest();
  EXPECT_TRUE(last.ended);
  EXPECT_EQ(last.frames, static_cast<long>(poses.size()));
  EXPECT_EQ(last.located, static_cast<long>(poses.size()));
  // At 30 frames/s, frames k apart were read at least k/30 s apart.
  const CameraPose& first = seen.begin()->second;
  EXPECT_GE(last.capture_time - first.capture_time, (last.frame - first.frame) / 30.0 - 0.01);
  // A poll every 0.5 ms sees most frames (the machine is shared: not necessarily all).
  EXPECT_GE(seen.size(), poses.size() / 2);
  const std::vector<CameraPose> ref = oneByOne(sequence(s, 0));
  ASSERT_EQ(ref.size(), poses.size());
  for (const auto& [k, p] : seen) {
    ASSERT_TRUE(p.found) << k << ": " << p.reason.data();
    expectSame(p, ref[static_cast<size_t>(k)]);
  }
}

TEST(VisionCameraSource, ReaderGetsWholeResultsWhileTheThreadWorks) {
  // The thread as fast as it decodes and locates (a few ms a frame): every result the reader
  // takes meanwhile is one frame's, whole (its pose matches that frame's truth), never older
  // than the one before.
  Scratch s("busy");
  std::vector<Pose> poses;
  for (int r = 0; r < 4; ++r)
    for (const Pose& x : knownPoses()) poses.push_back(x);
  writeSequence(s, poses);
  const std::vector<CameraPose> ref = oneByOne(sequence(s, 0));
  ASSERT_EQ(ref.size(), poses.size());
  CameraPoseSource src(cube2(), sequence(s, 0));
  src.start();
  long prev = -1, reads = 0, repeats = 0;
  while (src.running()) {
    const CameraPose p = src.latest();
    ++reads;
    if (p.frame < 0) continue;
    ASSERT_GE(p.frame, prev);
    if (p.frame == prev) ++repeats;  // the thread is busy with the next: the last result again
    prev = p.frame;
    ASSERT_TRUE(p.found) << p.frame << ": " << p.reason.data();
    expectSame(p, ref[static_cast<size_t>(p.frame)]);
    if (::testing::Test::HasFailure()) break;
  }
  std::printf("%ld reads while the thread located %zu frames, %ld of them the last result again\n",
              reads, poses.size(), repeats);
  EXPECT_GT(repeats, 0);
  EXPECT_EQ(src.latest().located, static_cast<long>(poses.size()));
}

TEST(VisionCameraSource, ResultsOlderThanTheBoundReadAsNoPose) {
  Scratch s("stale");
  const std::vector<Pose> poses(6, poseMmDeg(0, 0, 0, 0, 0, 0));
  writeSequence(s, poses);
  CameraPoseOptions o = sequence(s, 30);
  o.max_age = 0.1;
  CameraPoseSource src(cube2(), o);
  SensorReadings r;
  src.start();
  // Read promptly: each new frame once, fresh.
  int valid = 0, reads = 0;
  long lastFrame = -1;
  while (src.running()) {
    src.read(r, cameraClock());
    ++reads;
    if (r.pose_valid) {
      ++valid;
      const CameraPose p = src.latest();
      EXPECT_NE(p.frame, lastFrame);  // a frame is handed on once
      lastFrame = p.frame;
      expectNear(r.external_pose, poses[0], p.frame);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(valid, 3);
  EXPECT_LT(valid, reads);
  EXPECT_EQ(src.staleFrames(), 0);
  // The frames stopped: the last stays readable, but as a pose it is stale past the bound.
  const CameraPose last = src.latest();
  EXPECT_TRUE(last.ended);
  EXPECT_TRUE(last.found);
  src.read(r, cameraClock());  // the last frame, if the loop above ended before reading it
  src.read(r, cameraClock());
  EXPECT_FALSE(r.pose_valid);  // handed on once, never again

  // A reader that missed the last frame and reads it after the bound: no pose, counted stale.
  CameraPoseSource late(cube2(), o);
  late.start();
  ASSERT_TRUE(waitEnded(late, 5.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  const CameraPose l = late.latest();
  ASSERT_TRUE(l.found);
  EXPECT_GT(cameraClock() - l.capture_time, o.max_age);
  late.read(r, cameraClock());
  EXPECT_FALSE(r.pose_valid);
  EXPECT_EQ(late.staleFrames(), 1);
  // The same frame read within the bound (as the clock stood then) is a pose.
  CameraPoseSource prompt(cube2(), o);
  prompt.start();
  ASSERT_TRUE(waitEnded(prompt, 5.0));
  const CameraPose q = prompt.latest();
  prompt.read(r, q.capture_time + 0.5 * o.max_age);
  EXPECT_TRUE(r.pose_valid);
}

TEST(VisionCameraSource, AMissingDeviceOrFileIsAnErrorNamingIt) {
  CameraPoseOptions o;
  o.device = "/nonexistent-cablekit/frame_%04d.png";
  std::string e = errorOf([&] { CameraPoseSource src(cube2(), o); });
  EXPECT_NE(e.find("/nonexistent-cablekit/frame_%04d.png"), std::string::npos) << e;
  EXPECT_NE(e.find("no such folder"), std::string::npos) << e;
  o.device = "/nonexistent-cablekit.avi";
  e = errorOf([&] { CameraFrameLocator l(cube2(), o); });
  EXPECT_NE(e.find("/nonexistent-cablekit.avi: no such file"), std::string::npos) << e;
  // A folder that exists but holds no frame of the pattern.
  Scratch s("empty");
  o.device = s.pattern();
  e = errorOf([&] { CameraPoseSource src(cube2(), o); });
  EXPECT_NE(e.find(s.pattern()), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
  // A V4L2 device index with no device behind it (no camera on a test machine at index 63).
  o.device = "63";
  e = errorOf([&] { CameraPoseSource src(cube2(), o); });
  EXPECT_NE(e.find("/dev/video63"), std::string::npos) << e;
  o.device = "0";
  o.camera = "no-such-camera.yaml";
  e = errorOf([&] { CameraPoseSource src(cube2(), o); });
  EXPECT_NE(e.find("no-such-camera.yaml"), std::string::npos) << e;
  o.camera = "cube2_webcam";
  o.max_age = 0;
  e = errorOf([&] { CameraPoseSource src(cube2(), o); });
  EXPECT_NE(e.find("max_age"), std::string::npos) << e;
}

TEST(VisionCameraSource, FramesOfAnotherSizeAreNotFoundWithTheReason) {
  Scratch s("size");
  writeImage(renderScene(cube2(), cube2().home(), loadCamera("cube2_webcam"), {test::redSquare()}),
             (s.dir / "frame_0000.png").string());
  CameraModel small = loadCamera("cube2_webcam");  // the same camera binned 2 x 2
  small.width = 320;
  small.height = 240;
  small.fx /= 2;
  small.fy /= 2;
  small.cx = (small.cx + 0.5) / 2 - 0.5;
  small.cy = (small.cy + 0.5) / 2 - 0.5;
  saveCameraFile(small, (s.dir / "small.yaml").string());
  CameraPoseOptions o = sequence(s, 0);
  o.camera = (s.dir / "small.yaml").string();
  CameraFrameLocator loc(cube2(), o);
  CameraPose p;
  ASSERT_TRUE(loc.next(p));
  EXPECT_FALSE(p.found);
  EXPECT_NE(std::string(p.reason.data()).find("frame of 640x480 px"), std::string::npos)
      << p.reason.data();
  EXPECT_EQ(p.not_found, 1);
}

TEST(VisionCameraSource, StartsAndStopsRepeatedlyWithoutHanging) {
  Scratch s("restart");
  writeSequence(s, std::vector<Pose>(40, poseMmDeg(0, 0, 0, 0, 0, 0)));
  CameraPoseSource src(cube2(), sequence(s, 30));
  long frames = 0;
  for (int k = 0; k < 6; ++k) {
    src.start();
    src.start();  // a second start while running changes nothing
    EXPECT_TRUE(src.running());
    std::this_thread::sleep_for(std::chrono::milliseconds(k * 20));  // stop mid-wait, mid-frame
    const double t0 = cameraClock();
    src.stop();
    // The thread waits at most one frame's locate and a pacing wait that stop() cuts short.
    EXPECT_LT(cameraClock() - t0, 1.0) << k;
    EXPECT_FALSE(src.running());
    const CameraPose p = src.latest();
    EXPECT_GE(p.frames, frames);  // counts go on across restarts
    frames = p.frames;
  }
  EXPECT_GT(frames, 0);
  src.stop();  // stopping a stopped source
  // Run to the end, then start again: the sequence is opened again from its first frame.
  src.start();
  ASSERT_TRUE(waitEnded(src, 5.0));
  const long atEnd = src.latest().frames;
  src.start();
  ASSERT_TRUE(waitEnded(src, 5.0));
  EXPECT_EQ(src.latest().frames, atEnd + 40);
}

/// CUBE^2's runtime on the simulated device whose pose source is a camera thread over an image
/// sequence (CameraPoseBackend), the cycles paced at the control period in wall-clock time as on
/// hardware. The device stays at home and the frames show it at home: they follow the robot.
struct CameraRig : test::RigLoop {
  test::RuntimeRig base;
  CameraPoseSource camera;
  CameraPoseBackend drive;
  std::unique_ptr<Runtime> runtime;
  long frame_seen = -1;  // the last frame published, and the runtime time it was first seen
  double frame_seen_t = -1;
  std::chrono::steady_clock::time_point t0;
  long cycles = 0;

  CameraRig(const CameraPoseOptions& o, std::uint64_t seed)
      : base("cube2", seed), camera(base.model, o), drive(*base.backend, camera) {
    base.runtime.reset();
    runtime = std::make_unique<Runtime>(base.model, drive, base.options);
  }
  std::pair<std::string, double> leftAutotuning() const {
    for (const RuntimeEvent& e : events)
      if (e.kind == RuntimeEvent::Kind::Transition && e.from == DeviceState::Autotuning)
        return {e.cause, e.time};
    return {"", -1.0};
  }

 protected:
  Parts parts() override {
    return {&base.model, runtime.get(), &drive, base.backend.get(), base.person.get()};
  }
  void measure() override {
    if (cycles++ == 0) t0 = std::chrono::steady_clock::now();
    const long f = camera.latest().frame;
    if (f != frame_seen) frame_seen = f, frame_seen_t = runtime->row().time;
    std::this_thread::sleep_until(t0 + std::chrono::microseconds(1000 * cycles));
  }
};

TEST(VisionCameraSource, AutotuningFromTheCameraThreadReachesHome) {
  Scratch s("autotune");
  writeSequence(s, std::vector<Pose>(150, cube2().home()));  // 5 s at 30 frames/s
  CameraRig rig(sequence(s, 30), 5);
  rig.run(1);
  rig.camera.start();
  rig.send(DeviceEvent::Enable);
  ASSERT_TRUE(rig.until(DeviceState::WaitingForCommands, 4.8))
      << toString(rig.runtime->state()) << ", left autotuning: " << rig.leftAutotuning().first;
  EXPECT_EQ(rig.leftAutotuning().first, "autotune_done");
  EXPECT_GE(rig.runtime->autotuneIterations(), 1);
  rig.camera.stop();
  // The encoders reset from the camera's poses: the estimate agrees with the simulated truth.
  const Pose& truth = rig.base.backend->trueState()->pose;
  EXPECT_LT((rig.runtime->estimate().head(3) - truth.head(3)).norm(), 2 * mm);
  EXPECT_LT(truth.head(3).norm(), 2 * mm);
  EXPECT_GE(rig.camera.latest().located, 20);  // two locates of ten frames each
  EXPECT_EQ(rig.camera.staleFrames(), 0);
}

TEST(VisionCameraSource, FramesEndingStopAutotuningAsAMarkerLost) {
  // 24 frames (0.8 s): the first locate and the move home begin, then the camera gives nothing.
  Scratch s("lost");
  writeSequence(s, std::vector<Pose>(24, cube2().home()));
  CameraRig rig(sequence(s, 30), 6);
  rig.run(1);
  rig.camera.start();
  rig.send(DeviceEvent::Enable);
  ASSERT_TRUE(rig.until(DeviceState::WaitingForEnable, 3.0)) << toString(rig.runtime->state());
  const auto [cause, t] = rig.leftAutotuning();
  EXPECT_EQ(cause, "marker_lost");
  EXPECT_TRUE(rig.camera.latest().ended);
  // 0.5 s after the runtime saw the last frame (within a few cycles of pacing).
  EXPECT_GT(t - rig.frame_seen_t, 0.5 - 1e-3);
  EXPECT_LT(t - rig.frame_seen_t, 0.5 + 0.02);
  EXPECT_TRUE(rig.runtime->row().inhibited);
}

}  // namespace
}  // namespace cablekit
