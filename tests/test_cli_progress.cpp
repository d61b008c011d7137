// The command's one progress convention (apps/progress.hpp, docs/cli.md "Progress"): a bar on a
// terminal, a few lines otherwise, nothing with --quiet.
#include <gtest/gtest.h>

#include <string>

#include "progress.hpp"

namespace {

using cablekit::cli::Progress;

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(CliProgress, LinesAtEachQuarterWhenNotATerminal) {
  testing::internal::CaptureStderr();
  {
    Progress p("compare: feriba3", false, false);
    for (int k = 0; k <= 1000; ++k) p.update(k / 1000.0, "detail");
    p.done();
  }
  const std::string out = testing::internal::GetCapturedStderr();
  // 0, 25, 50, 75 and 100 %: five lines, each naming the work, no carriage returns.
  EXPECT_EQ(count(out, "\n"), 5) << out;
  EXPECT_EQ(count(out, "compare: feriba3: "), 5) << out;
  EXPECT_EQ(count(out, "\r"), 0) << out;
  for (const char* pct : {"  0 %", " 25 %", " 50 %", " 75 %", "100 %"})
    EXPECT_NE(out.find(pct), std::string::npos) << pct << "\n" << out;
}

TEST(CliProgress, DoneSaysSoWhenTheLastQuarterWasNotReached) {
  testing::internal::CaptureStderr();
  {
    Progress p("design task", false, false);
    p.update(0.1);
    p.done("stopped");
  }
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(count(out, "\n"), 2) << out;
  EXPECT_NE(out.find("stopped"), std::string::npos) << out;
}

TEST(CliProgress, ABarRedrawnOnOneLineOnATerminal) {
  testing::internal::CaptureStderr();
  {
    Progress p("workspace", false, true);
    p.update(0.0);
    p.update(1.0);
    p.done();
  }
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(count(out, "\n"), 1) << out;  // the bar's line ends once
  EXPECT_GE(count(out, "\r"), 2) << out;
  EXPECT_NE(out.find("[##############################] 100 %"), std::string::npos) << out;
}

TEST(CliProgress, QuietPrintsNothing) {
  testing::internal::CaptureStderr();
  {
    Progress p("workspace", true, false);
    p.update(0.5);
    p.done();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

}  // namespace
