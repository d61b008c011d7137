// Vision benchmarks (issue 13 targets: locate on a 640 x 480 frame <= 5 ms, render <= 5 ms):
// CUBE^2's webcam frame rendered (clean, and with noise 5 and blur 1.5), the red square and an
// ArUco marker found and located (detection, sub-pixel edges, solvePnP, the platform's pose).
#include <benchmark/benchmark.h>

#include <vector>

#include "cablekit/device/camera.hpp"
#include "cablekit/device/vision.hpp"
#include "cablekit/model/load.hpp"

using namespace cablekit;

namespace {

struct VisionRig {
  RobotModel robot = loadRobot("cube2");
  CameraModel camera = loadCamera("cube2_webcam");
  MarkerSpec marker;
  DetectorOptions detector;
  Pose x;
  VisionRig() : x(robot.home()) {
    marker.marker_to_platform = defaultMarkerMount(robot);
    detector = detectorFor(robot, camera, marker);
    x << 0.03, -0.02, 0.04, 0.05, -0.03, 0.08;
  }
};

void BM_VisionRender(benchmark::State& state) {
  VisionRig rig;
  RenderOptions o;
  if (state.range(0) != 0) {
    o.noise = 5;
    o.blur = 1.5;
  }
  for (auto _ : state) {
    o.seed++;
    Image im = renderScene(rig.robot, rig.x, rig.camera, {rig.marker}, o);
    benchmark::DoNotOptimize(im.pixels.data());
  }
  state.SetLabel(state.range(0) ? "640x480, noise 5, blur 1.5" : "640x480, clean");
}
BENCHMARK(BM_VisionRender)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_VisionLocate(benchmark::State& state) {
  VisionRig rig;
  const bool aruco = state.range(0) != 0;
  if (aruco) {
    MarkerSpec a = parseMarker("aruco:DICT_4X4_50:7", 0.07);
    a.marker_to_platform = rig.marker.marker_to_platform;
    rig.marker = a;
  }
  RenderOptions o;
  o.noise = 5;
  o.blur = 1.5;
  const Image im = renderScene(rig.robot, rig.x, rig.camera, {rig.marker}, o);
  for (auto _ : state) {
    const MarkerDetection d = detectMarker(im, rig.marker, rig.detector);
    const MarkerLocation loc = locatePlatform(rig.robot, rig.camera, rig.marker, d, rig.detector);
    if (!loc.found) state.SkipWithError(loc.reason.c_str());
    benchmark::DoNotOptimize(loc.platform.data());
  }
  state.SetLabel(aruco ? "640x480, ArUco 4x4" : "640x480, red square");
}
BENCHMARK(BM_VisionLocate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
