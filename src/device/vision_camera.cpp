#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "cablekit/device/camera_pose_source.hpp"
#include "cablekit/error.hpp"
#include "opencv_bridge.hpp"
#include "vision_internal.hpp"

namespace cablekit {
namespace {

void setReason(CameraPose& p, const char* text) noexcept {
  std::snprintf(p.reason.data(), p.reason.size(), "%s", text);
}

bool isDeviceIndex(const std::string& s) {
  return !s.empty() && s.size() < 6 &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(c) != 0; });
}

std::chrono::steady_clock::time_point steadyAt(double seconds) {
  return std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(seconds)));
}

}  // namespace

double cameraClock() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string CameraPoseOptions::validate() const {
  if (device.empty()) return "device: empty (a V4L2 index such as 0, or a file or pattern)";
  if (!(max_age > 0 && max_age <= 10))
    return fmt::format("max_age {}: must be in (0, 10] s", max_age);
  if (!(frame_rate >= 0 && frame_rate <= 1000))
    return fmt::format("frame_rate {}: must be in [0, 1000] frames/s", frame_rate);
  return "";
}

struct CameraFrameLocator::Impl {
  const RobotModel& robot;
  CameraPoseOptions opt;
  CameraModel camera;
  MarkerSpec marker;
  DetectorOptions detector;
  std::optional<Mat3> prior;  // the marker's last rotation in the camera
  cv::VideoCapture capture;
  cv::Mat frame;
  std::string controls;

  Impl(const RobotModel& r, const CameraPoseOptions& o) : robot(r), opt(o), marker(o.marker) {}

  /// V4L2: manual exposure, white balance and focus, as far as the device accepts them.
  void lockControls() {
    std::vector<std::string> done;
    auto set = [&](int prop, double value, const char* what) {
      const bool ok = capture.set(prop, value);
      done.push_back(fmt::format("{} {}", what, ok ? "set" : "refused"));
    };
    // OpenCV's V4L2 backend passes CAP_PROP_AUTO_EXPOSURE to V4L2_CID_EXPOSURE_AUTO: 1 is manual.
    set(cv::CAP_PROP_AUTO_EXPOSURE, 1, "exposure manual");
    if (opt.exposure >= 0) set(cv::CAP_PROP_EXPOSURE, opt.exposure, "exposure");
    set(cv::CAP_PROP_AUTO_WB, 0, "white balance manual");
    if (opt.white_balance >= 0)
      set(cv::CAP_PROP_WB_TEMPERATURE, opt.white_balance, "white balance");
    set(cv::CAP_PROP_AUTOFOCUS, 0, "focus manual");
    if (opt.focus >= 0) set(cv::CAP_PROP_FOCUS, opt.focus, "focus");
    controls = detail::commaList(done);
  }

  void open() {
    const std::string& spec = opt.device;
    if (isDeviceIndex(spec)) {
      const int index = std::stoi(spec);
      if (!capture.open(index, cv::CAP_V4L2))
        throw Error(fmt::format(
            "camera {}: cannot open V4L2 device /dev/video{} (no such device, busy, or not a "
            "camera)",
            spec, index));
      capture.set(cv::CAP_PROP_FRAME_WIDTH, camera.width);
      capture.set(cv::CAP_PROP_FRAME_HEIGHT, camera.height);
      if (opt.lock_controls) lockControls();
      return;
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    const bool pattern = spec.find('%') != std::string::npos;
    if (pattern) {
      const fs::path dir = fs::path(spec).parent_path();
      if (!dir.empty() && !fs::is_directory(dir, ec))
        throw Error(fmt::format("camera {}: no such folder {}", spec, dir.string()));
    } else if (!fs::exists(spec, ec)) {
      throw Error(fmt::format(
          "camera {}: no such file (give a V4L2 device index such as 0, a video file, or an image "
          "sequence such as dir/frame_%04d.png)",
          spec));
    }
    if (!capture.open(spec, pattern ? cv::CAP_IMAGES : cv::CAP_ANY))
      throw Error(fmt::format(
          "camera {}: VideoCapture cannot open it ({})", spec,
          pattern ? "no image of the sequence found: its first frame must be numbered 0 to 4"
                  : "not a video file OpenCV can read"));
  }
};

CameraFrameLocator::CameraFrameLocator(const RobotModel& robot, const CameraPoseOptions& options)
    : impl_(std::make_unique<Impl>(robot, options)) {
  if (const std::string e = options.validate(); !e.empty()) throw Error("camera pose source: " + e);
  detail::setUpPoseSource(robot, options.camera, "camera pose source", impl_->camera, impl_->marker,
                          impl_->detector);
  impl_->open();
}

CameraFrameLocator::~CameraFrameLocator() = default;

const CameraModel& CameraFrameLocator::camera() const noexcept {
  return impl_->camera;
}
const std::string& CameraFrameLocator::controls() const noexcept {
  return impl_->controls;
}

bool CameraFrameLocator::next(CameraPose& pose) {
  Impl& m = *impl_;
  if (!m.capture.read(m.frame) || m.frame.empty()) {
    pose.ended = true;
    setReason(pose, "the capture gave no further frame");
    return false;
  }
  pose.capture_time = cameraClock();
  pose.frame = pose.frames++;
  pose.found = false;
  pose.confidence = 0;
  try {
    if (m.frame.cols != m.camera.width || m.frame.rows != m.camera.height) {
      setReason(pose, fmt::format("frame of {}x{} px, camera {} calibrated for {}x{}", m.frame.cols,
                                  m.frame.rows, m.camera.name, m.camera.width, m.camera.height)
                          .c_str());
    } else {
      const MarkerLocation loc = detail::locateFrame(m.robot, m.camera, m.marker, m.detector,
                                                     detail::toImage(m.frame), m.prior);
      pose.found = loc.found;
      pose.confidence = loc.confidence;
      if (loc.found) pose.platform = loc.platform;
      setReason(pose, loc.found ? "" : loc.reason.c_str());
    }
  } catch (const std::exception& e) {  // a frame the pipeline could not take: no pose
    setReason(pose, e.what());
  }
  ++(pose.found ? pose.located : pose.not_found);
  return true;
}

CameraPoseSource::CameraPoseSource(const RobotModel& robot, const CameraPoseOptions& options)
    : robot_(robot),
      opt_(options),
      locator_(std::make_unique<CameraFrameLocator>(robot, options)) {}

CameraPoseSource::~CameraPoseSource() {
  stop();
}

void CameraPoseSource::start() {
  if (running()) return;
  if (thread_.joinable()) thread_.join();  // ended by itself (the capture ran out)
  if (!locator_ || work_.ended)  // stopped, or at its end: opened again (a file from its start)
    locator_ = std::make_unique<CameraFrameLocator>(robot_, opt_);
  stop_.store(false);
  work_.ended = false;
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void CameraPoseSource::stop() {
  {
    const std::lock_guard<std::mutex> lock(wake_mutex_);
    stop_.store(true);
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  running_.store(false, std::memory_order_release);
  locator_.reset();  // the capture released; start() opens it again
}

void CameraPoseSource::publish(const CameraPose& p) noexcept {
  slots_[static_cast<size_t>(back_)] = p;
  back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & 3;
}

CameraPose CameraPoseSource::latest() noexcept {
  if (middle_.load(std::memory_order_acquire) & kFresh)
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & 3;
  return slots_[static_cast<size_t>(front_)];
}

void CameraPoseSource::read(SensorReadings& r, double now) noexcept {
  r.pose_valid = false;
  const CameraPose p = latest();
  if (p.frame < 0 || p.frame == last_frame_) return;  // no new frame since the last read
  last_frame_ = p.frame;
  if (!p.found) return;
  if (now - p.capture_time > opt_.max_age) {
    ++stale_;
    return;
  }
  r.external_pose = p.platform;
  r.pose_valid = true;
}

void CameraPoseSource::run() noexcept {
  const double period = opt_.frame_rate > 0 ? 1.0 / opt_.frame_rate : 0.0;
  double due = cameraClock();
  while (!stop_.load()) {
    if (period > 0) {  // a file or sequence at the camera's rate; stop() cuts the wait short
      std::unique_lock<std::mutex> lock(wake_mutex_);
      wake_.wait_until(lock, steadyAt(due), [this] { return stop_.load(); });
      if (stop_.load()) break;
      due = std::max(due + period, cameraClock() - period);  // late: no burst to catch up
    }
    bool more = false;
    try {
      more = locator_->next(work_);
    } catch (const std::exception& e) {  // the capture failed: it ends here
      work_.ended = true;
      setReason(work_, e.what());
    }
    publish(work_);
    if (!more) break;
  }
  running_.store(false, std::memory_order_release);
}

BackendStatus CameraPoseBackend::read(SensorReadings& r) noexcept {
  const BackendStatus s = drives_.read(r);
  camera_.read(r, cameraClock());
  return s;
}

}  // namespace cablekit
