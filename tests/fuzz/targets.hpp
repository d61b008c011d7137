// The properties the fuzz targets check, one function per reader of outside text. libFuzzer runs
// them (tests/fuzz/fuzzer.cpp, -DCABLEKIT_BUILD_FUZZERS=ON) and the normal test run replays the
// kept inputs of tests/fuzz/regressions/ through them (tests/test_fuzz_regressions.cpp).
//
// Each returns normally when the reader accepted the input and the result holds its invariants,
// or when it rejected it with a cablekit::Error of the documented form; otherwise it traps (a
// violated property) or lets the exception escape. Loops and unbounded allocations are caught by
// the caller's limits (libFuzzer's -timeout and -rss_limit_mb; the replay's alarm and rlimit).
#pragma once

#include <string>

namespace cablekit::fuzz {

/// A robot file: loadRobotFromString.
void robotInput(const std::string& text);
/// An exercise YAML file: loadTrajectoryYaml.
void exerciseInput(const std::string& text);
/// An exercise CSV file: loadTrajectoryCsv.
void csvInput(const std::string& text);
/// A design-family file: loadDesignFamilyFromString.
void familyInput(const std::string& text);
/// The command's number options: byte 0 picks the parser, mm/deg and a built-in robot.
void numbersInput(const std::string& text);

/// A console request (console/api.hpp): byte 0 picks the parser and the role, the rest is the body.
void consoleInput(const std::string& text);

/// A fuzz target: its name (the folder of its kept inputs) and its function.
struct Target {
  const char* name;
  void (*run)(const std::string&);
};
/// Every target, in the order of tests/fuzz/CMakeLists.txt.
inline constexpr Target kTargets[] = {{"robot", robotInput},     {"exercise", exerciseInput},
                                      {"csv", csvInput},         {"family", familyInput},
                                      {"numbers", numbersInput}, {"console", consoleInput}};

}  // namespace cablekit::fuzz
