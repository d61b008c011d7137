// Where this build's test data, built-in robots and `cablekit` command are (tests/CMakeLists.txt
// generates their definitions and includes this header in every test source).
#pragma once

namespace cablekit_test {
const char* testDataDir();  ///< the checkout's tests/ folder
const char* robotsDir();    ///< the checkout's data/robots/ folder
const char* cliPath();      ///< the built `cablekit` executable
}  // namespace cablekit_test

#define CABLEKIT_TEST_DATA_DIR (::cablekit_test::testDataDir())
#define CABLEKIT_ROBOTS_DIR (::cablekit_test::robotsDir())
#define CABLEKIT_CLI (::cablekit_test::cliPath())
