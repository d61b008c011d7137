// Shared helpers of the session-log tests (tests/test_log_*.cpp).
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "cablekit/log/store.hpp"

namespace cablekit::test {

/// A scratch folder removed at the end of the test.
struct LogScratch {
  std::filesystem::path dir;
  explicit LogScratch(const std::string& name)
      : dir(std::filesystem::temp_directory_path() /
            fmt::format("cablekit_{}_{}", name, ::getpid())) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~LogScratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  /// A file in the folder.
  std::string file(const std::string& name) const { return (dir / name).string(); }
};

/// A sample whose numbers are a function of k (so that a reader can check each one).
inline LogSample numberedSample(long k, int cables = 4) {
  LogSample s;
  s.time = 1e-3 * static_cast<double>(k);
  s.state = static_cast<int>(k % 11);
  s.pose = Pose::Constant(3, 0.001 * static_cast<double>(k));
  s.reference = Pose::Constant(3, -0.002 * static_cast<double>(k));
  s.tension = CableVector::LinSpaced(cables, static_cast<double>(k), static_cast<double>(k + 3));
  s.tension_cmd = s.tension * 0.5;
  s.force.resize(0);
  return s;
}

}  // namespace cablekit::test
