find_package(benchmark REQUIRED)
# Every bench/bench_*.cpp is part of one Google Benchmark executable.
file(GLOB CABLEKIT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(cablekit_bench ${CABLEKIT_BENCH_SOURCES})
target_link_libraries(cablekit_bench PRIVATE cablekit::cablekit benchmark::benchmark benchmark::benchmark_main
                      cablekit_warnings)
# The test-data path only where it is read (the other objects then hash the same in every clone).
set_property(SOURCE bench_dynamics.cpp bench_kinematics.cpp bench_statics.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS CABLEKIT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests")
# CUBE^2's board protocol and firmware core (header-only, firmware/) for bench_serial.cpp.
target_include_directories(cablekit_bench PRIVATE ${PROJECT_SOURCE_DIR}/firmware/common
                           ${PROJECT_SOURCE_DIR}/firmware/cube2_board
                           ${PROJECT_SOURCE_DIR}/firmware/cube2_board/sim)
