# libFuzzer targets, one per reader of outside text (docs/testing.md, "Fuzzing"). Configured with
# -DCABLEKIT_BUILD_FUZZERS=ON and clang (the top CMakeLists.txt sets the instrumentation). Each
# becomes a ctest test that replays its regression corpus and seeds, then fuzzes for
# CABLEKIT_FUZZ_SECONDS with a time and memory limit per input; new crashes, timeouts and
# out-of-memory inputs are written to ${CMAKE_CURRENT_BINARY_DIR}/artifacts/ (keep them in
# tests/fuzz/regressions/<target>/, which the normal test run replays too).
set(CABLEKIT_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz test runs")
set(CABLEKIT_FUZZ_INPUT_TIMEOUT 5 CACHE STRING "Seconds one input may take before it counts as a hang")
set(CABLEKIT_FUZZ_RSS_MB 1024 CACHE STRING "Memory (MB) the fuzzer may use; one malloc may take as much")

set(src ${PROJECT_SOURCE_DIR})
set(art ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
file(MAKE_DIRECTORY ${art})

# The library sources the readers use (not the optimisers, dynamics or controllers: building the
# whole library instrumented would take most of a test run). A reader that comes to use another
# part of the library fails to link here: add the source.
set(CABLEKIT_FUZZ_LIBRARY_SOURCES
  model/load.cpp model/robot_model.cpp model/yaml_read.cpp model/device.cpp
  trajectory/trajectory.cpp trajectory/trajectory_io.cpp
  design/family.cpp design/conditions.cpp
  kinematics/inverse.cpp kinematics/blocks.cpp
  statics/tension_distribution.cpp statics/wrench_closure.cpp statics/wrench_set.cpp
  indices/indices.cpp indices/power.cpp
  workspace/grid.cpp workspace/pose_indices.cpp
  device/state_machine.cpp console/api.cpp)
list(TRANSFORM CABLEKIT_FUZZ_LIBRARY_SOURCES PREPEND ${src}/src/)
# The properties and the command's number parsing (apps/ sources compiled in), shared by all.
add_library(cablekit_fuzz_targets STATIC targets.cpp ${src}/apps/format.cpp ${src}/apps/common.cpp
            ${CABLEKIT_FUZZ_LIBRARY_SOURCES})
target_include_directories(cablekit_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${src}/apps
                           ${src}/include)
target_compile_definitions(cablekit_fuzz_targets PRIVATE
  CABLEKIT_SOURCE_DATA_DIR="${CABLEKIT_DATA_DIR}"
  CABLEKIT_INSTALL_DATA_DIR="${CABLEKIT_INSTALL_DATA_DIR}")
target_link_libraries(cablekit_fuzz_targets PUBLIC Eigen3::Eigen Threads::Threads yaml-cpp fmt::fmt
                      CLI11::CLI11 nlohmann_json::nlohmann_json)

# One executable and one test per target; the seeds follow the regression corpus (the first
# directory, in the build tree, receives the new inputs).
function(cablekit_fuzzer name function)
  add_executable(${name}_fuzzer fuzzer.cpp)
  target_compile_definitions(${name}_fuzzer PRIVATE CABLEKIT_FUZZ_TARGET=${function})
  target_link_libraries(${name}_fuzzer PRIVATE cablekit_fuzz_targets)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz.${name}
    COMMAND ${name}_fuzzer -max_total_time=${CABLEKIT_FUZZ_SECONDS}
      -timeout=${CABLEKIT_FUZZ_INPUT_TIMEOUT} -rss_limit_mb=${CABLEKIT_FUZZ_RSS_MB}
      -max_len=16384 -print_final_stats=1 -artifact_prefix=${art}/${name}-
      ${work} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name} ${ARGN})
  set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 300
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endfunction()

cablekit_fuzzer(robot robotInput ${src}/tests/corpus ${src}/tests/robots ${src}/data/robots)
cablekit_fuzzer(exercise exerciseInput ${src}/tests/exercises ${src}/data/exercises)
cablekit_fuzzer(csv csvInput ${src}/tests/exercises ${src}/data/exercises)
cablekit_fuzzer(family familyInput ${src}/data/families)
cablekit_fuzzer(numbers numbersInput)
cablekit_fuzzer(console consoleInput)
add_custom_target(cablekit_fuzzers DEPENDS robot_fuzzer exercise_fuzzer csv_fuzzer family_fuzzer
                                           numbers_fuzzer console_fuzzer)
