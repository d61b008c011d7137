// cablekit run --backend serial:... (apps/cmd_run.cpp): CUBE^2's session over the simulated
// serial board behind a pseudo-terminal ends as over sim, with the link's counters in the
// summary; a real port that cannot be opened, a missing --realtime, a malformed backend.
#include <gtest/gtest.h>

#include <string>

#include "cli_run.hpp"

namespace {

using cablekit::test::run;
using nlohmann::json;

json summaryOf(const std::string& out) {
  const auto at = out.rfind("{\"summary\"");
  EXPECT_NE(at, std::string::npos) << out;
  return json::parse(out.substr(at, out.find('\n', at) - at))["summary"];
}

TEST(SerialCli, Cube2SessionOverTheSimulatedBoardEndsAsOverSim) {
  const std::string script = std::string(CABLEKIT_TEST_DATA_DIR) +
                             "/../data/therapies/cube2_session.jsonl --start 20,-15,10,0,0,0";
  const auto ser = run("run cube2 --json --backend serial:sim --script " + script, false);
  const auto sim = run("run cube2 --json --backend sim --script " + script, false);
  ASSERT_EQ(ser.status, 0) << ser.out;
  ASSERT_EQ(sim.status, 0) << sim.out;
  const json a = summaryOf(ser.out), b = summaryOf(sim.out);
  EXPECT_EQ(a["state"], b["state"]);
  EXPECT_TRUE(a["ok"].get<bool>());
  EXPECT_NEAR(a["cycles"].get<double>(), b["cycles"].get<double>(), 5.0);
  EXPECT_LT(a["estimate_error"].get<double>(), 1e-3);
  EXPECT_TRUE(b["serial"].is_null());
  const json& l = a["serial"];
  EXPECT_EQ(l["link"], "up");
  EXPECT_EQ(l["errors"], 0);
  EXPECT_EQ(l["lost"], 0);
  EXPECT_EQ(l["statuses"].get<long>(), a["cycles"].get<long>() + 1);
  EXPECT_EQ(l["port"].get<std::string>().rfind("/dev/", 0), std::string::npos);  // a pty link
}

TEST(SerialCli, ErrorsNameThePortAndTheFix) {
  auto r = run("run cube2 --backend serial:/nonexistent/ttyACM7 --realtime");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("serial port /nonexistent/ttyACM7: cannot open it"), std::string::npos)
      << r.out;
  r = run("run cube2 --backend serial:/nonexistent/ttyACM7");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("a real port runs in wall-clock time: add --realtime"), std::string::npos)
      << r.out;
  r = run("run cube2 --backend serial:");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("serial:sim"), std::string::npos) << r.out;
  r = run("run cube2 --backend serial:/dev/null --realtime --inject emergency_button@1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--inject"), std::string::npos) << r.out;
}

}  // namespace
