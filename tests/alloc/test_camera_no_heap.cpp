// The camera pose source's reader never touches the heap while the camera thread allocates
// beside it (decoding and locating frames): CameraPoseSource::latest() and read(), and
// CameraPoseBackend::read() over the simulated device. The reading thread's own allocations are
// counted (counting_malloc.hpp's t_mallocs), not the camera thread's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "../runtime_rig.hpp"
#include "cablekit/device/camera_pose_source.hpp"
#include "counting_malloc.hpp"

using namespace cablekit;

TEST(CameraNoHeap, ReadingTheLatestFrameWhileTheThreadWorks) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("cablekit-camera-alloc-" + std::to_string(getpid()));
  fs::create_directories(dir);
  test::RuntimeRig rig("cube2");
  MarkerSpec marker;
  marker.marker_to_platform = defaultMarkerMount(rig.model);
  const CameraModel cam = loadCamera("cube2_webcam");
  RenderOptions ro;
  ro.noise = 2;
  char name[32];
  for (int k = 0; k < 30; ++k) {
    ro.seed = static_cast<unsigned long long>(k + 1);
    std::snprintf(name, sizeof name, "frame_%04d.png", k);
    writeImage(renderScene(rig.model, rig.model.home(), cam, {marker}, ro), (dir / name).string());
  }
  CameraPoseOptions o;
  o.device = (dir / "frame_%04d.png").string();
  o.frame_rate = 60;
  CameraPoseSource src(rig.model, o);
  CameraPoseBackend drive(*rig.backend, src);
  src.start();
  SensorReadings r;
  long reads = 0, valid = 0, allocations = 0;
  while (src.running()) {
    const long before = t_mallocs;
    const CameraPose p = src.latest();
    drive.read(r);  // the simulated drives, then the camera's frame
    allocations += t_mallocs - before;
    valid += r.pose_valid;
    reads += p.frame >= 0;
  }
  src.stop();
  fs::remove_all(dir);
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(reads, 0);
  EXPECT_GE(valid, 10);  // frames really handed on while counting
  EXPECT_EQ(src.latest().located, 30);
}
