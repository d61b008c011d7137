// Runs the cablekit command as a user does, for the CLI tests.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace cablekit::test {

/// Exit status and output of one run.
struct CliRun {
  int status;
  std::string out;  ///< stdout, and stderr when merged
};

/// Runs `cablekit ARGS`; stdout and stderr together, or stdout only.
inline CliRun run(const std::string& args, bool mergeStderr = true) {
  const std::string cmd =
      std::string(CABLEKIT_CLI) + " " + args + (mergeStderr ? " 2>&1" : " 2>/dev/null");
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  std::string out;
  std::array<char, 4096> buf{};
  size_t k;
  while ((k = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), k);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

/// Runs `cablekit ARGS`, expects exit 0 and parses its stdout as JSON.
inline nlohmann::json runJson(const std::string& args) {
  const CliRun r = run(args, false);
  EXPECT_EQ(r.status, 0) << args << "\n" << r.out;
  return nlohmann::json::parse(r.out);
}

}  // namespace cablekit::test
