// Progress on standard error (progress.hpp).
#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cablekit::cli {

Progress::Progress(std::string label, bool quiet)
    : Progress(std::move(label), quiet, isatty(fileno(stderr)) != 0) {}

Progress::Progress(std::string label, bool quiet, bool terminal)
    : label_(std::move(label)),
      quiet_(quiet),
      terminal_(terminal),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() {
  if (!finished_ && terminal_ && !quiet_ && quarter_ >= 0) std::fputc('\n', stderr);
}

void Progress::line(double fraction, std::string_view detail) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  fmt::print(stderr, "{}: {:3.0f} %{}{}  {:.1f} s\n", label_, 100 * fraction,
             detail.empty() ? "" : "  ", detail, s);
}

void Progress::update(double fraction, std::string_view detail) {
  if (quiet_ || finished_) return;
  fraction = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  fraction_ = fraction;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (terminal_) {
    if (quarter_ >= 0 && since < 0.1 && fraction < 1) return;
    constexpr int kWidth = 30;
    const int full = static_cast<int>(std::round(fraction * kWidth));
    fmt::print(stderr, "\r{}: [{}{}] {:3.0f} %{}{}\033[K", label_, std::string(full, '#'),
               std::string(kWidth - full, '.'), 100 * fraction, detail.empty() ? "" : "  ", detail);
    std::fflush(stderr);
    quarter_ = 0, last_ = now;
    return;
  }
  const int q = static_cast<int>(std::floor(fraction * 4));
  if (q > quarter_ || since >= 30) {
    line(fraction, detail);
    quarter_ = std::max(q, quarter_), last_ = now;
  }
}

void Progress::done(std::string_view detail) {
  if (quiet_ || finished_) return;
  finished_ = true;
  if (terminal_) {
    if (quarter_ >= 0) std::fputc('\n', stderr);
    return;
  }
  if (quarter_ < 4 || !detail.empty())
    line(fraction_, detail.empty() ? std::string_view("done") : detail);
}

}  // namespace cablekit::cli
