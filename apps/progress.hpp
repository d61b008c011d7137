// One progress convention for the long commands (docs/cli.md "Progress"): on a terminal a bar on
// one line of standard error, redrawn at most ten times a second; otherwise a line at the start,
// at every quarter and at the end, and at least every 30 s between; nothing with --quiet.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

namespace cablekit::cli {

/// Progress of one long piece of work on standard error.
class Progress {
 public:
  /// `label` starts every line ("compare: feriba3"); `quiet` silences it. Terminal or not is
  /// standard error's.
  Progress(std::string label, bool quiet);
  /// As above with the terminal decided by the caller (tests).
  Progress(std::string label, bool quiet, bool terminal);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  /// Work done, fraction in [0, 1], with an optional detail ("gen 40/100 best 0.31").
  void update(double fraction, std::string_view detail = {});
  /// The work is over: the bar's line ends; otherwise a last line with the fraction reached and
  /// `detail` ("done" when empty) unless the 100 % line was already printed without one.
  void done(std::string_view detail = {});

 private:
  void line(double fraction, std::string_view detail);
  std::string label_;
  bool quiet_, terminal_, finished_ = false;
  int quarter_ = -1;     ///< Last quarter printed (lines).
  double fraction_ = 0;  ///< Last fraction given.
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace cablekit::cli
