find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
# GLPK (Debian libglpk-dev, which ships no pkg-config file) is a reference solver of the tests only.
find_path(GLPK_INCLUDE_DIR glpk.h)
find_library(GLPK_LIBRARY glpk)
if(NOT GLPK_INCLUDE_DIR OR NOT GLPK_LIBRARY)
  message(FATAL_ERROR "GLPK not found (glpk.h: ${GLPK_INCLUDE_DIR}, libglpk: ${GLPK_LIBRARY}): the "
                      "tests use it as a reference LP solver. Install libglpk-dev "
                      "(scripts/install-deps.sh) or set GLPK_INCLUDE_DIR and GLPK_LIBRARY.")
endif()

# Every tests/test_*.cpp is part of one GoogleTest executable; each TEST becomes a ctest entry.
file(GLOB CABLEKIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(cablekit_tests ${CABLEKIT_TEST_SOURCES})
target_link_libraries(cablekit_tests PRIVATE cablekit::cablekit cablekit::console cablekit::json GTest::gtest GTest::gtest_main rapidcheck
                      nlohmann_json::nlohmann_json fmt::fmt cablekit_warnings ${GLPK_LIBRARY})
target_include_directories(cablekit_tests SYSTEM PRIVATE ${GLPK_INCLUDE_DIR})
target_compile_definitions(cablekit_tests PRIVATE
  CABLEKIT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  CABLEKIT_ROBOTS_DIR="${CABLEKIT_DATA_DIR}/robots"
  CABLEKIT_CLI="$<TARGET_FILE:cablekit_cli>")
add_dependencies(cablekit_tests cablekit_cli)
# The fuzz targets' properties (tests/fuzz/targets.cpp, with the command's number parsing from
# apps/) replay the kept fuzz inputs in test_fuzz_regressions.cpp.
find_package(CLI11 REQUIRED)
target_sources(cablekit_tests PRIVATE fuzz/targets.cpp ${PROJECT_SOURCE_DIR}/apps/format.cpp
               ${PROJECT_SOURCE_DIR}/apps/common.cpp ${PROJECT_SOURCE_DIR}/apps/progress.cpp)
target_include_directories(cablekit_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps)
# CUBE^2's board firmware: the protocol and the portable core are tested on the host
# (tests/test_serial_*.cpp, tests/test_firmware_*.cpp).
target_include_directories(cablekit_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/common
                           ${PROJECT_SOURCE_DIR}/firmware/cube2_board
                           ${PROJECT_SOURCE_DIR}/firmware/cube2_board/sim)
# The firmware's AVR build in simavr (tests/test_firmware_simavr.cpp), when both are there.
if(TARGET cube2_simavr_board AND TARGET cube2_board_firmware)
  target_link_libraries(cablekit_tests PRIVATE cube2_simavr_board)
  target_compile_definitions(cablekit_tests PRIVATE CABLEKIT_HAVE_SIMAVR=1
                             CUBE2_BOARD_ELF="${CUBE2_BOARD_ELF}")
  add_dependencies(cablekit_tests cube2_board_firmware)
elseif(TARGET cube2_simavr_board)
  target_compile_definitions(cablekit_tests PRIVATE CABLEKIT_HAVE_SIMAVR=0
                             CABLEKIT_SIMAVR_MISSING="avr-g++ was not found, no firmware to run")
else()
  target_compile_definitions(cablekit_tests PRIVATE CABLEKIT_HAVE_SIMAVR=0
                             "CABLEKIT_SIMAVR_MISSING=\"simavr (simavr/sim_avr.h, libsimavr) was not found\"")
endif()
target_link_libraries(cablekit_tests PRIVATE CLI11::CLI11)
# The session-log tests read the files with SQLite itself (tests/test_log_store.cpp).
target_link_libraries(cablekit_tests PRIVATE SQLite::SQLite3)
# The console's tests talk to the server with a Beast client (tests/test_serve*.cpp).
target_link_libraries(cablekit_tests PRIVATE Boost::headers)
include(GoogleTest)
if(CABLEKIT_SANITIZE)
  # simavr 1.6's avr_terminate leaves its IRQ tables and the ELF symbol table allocated; the
  # suppression names only that library, so a leak of ours still fails the test.
  gtest_discover_tests(cablekit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_simavr.supp")
else()
  gtest_discover_tests(cablekit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# The allocation tests replace malloc, which the sanitizers also replace: they are
# built only without them.
if(NOT CABLEKIT_SANITIZE)
# It compiles the real-time sources itself with EIGEN_RUNTIME_NO_MALLOC and assertions enabled
# (their archive members are then never pulled from the library, which gives it the rest) and
# counts every malloc besides (counting_malloc.hpp).
get_target_property(CABLEKIT_LIB_SOURCES cablekit SOURCES)
list(TRANSFORM CABLEKIT_LIB_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/src/)
set(CABLEKIT_RT_SOURCES ${CABLEKIT_LIB_SOURCES})
list(FILTER CABLEKIT_RT_SOURCES INCLUDE REGEX "/(kinematics|statics|indices|dynamics|session|device)/|/trajectory/trajectory\\.cpp$|/control/(drives|ellipse|force_field|force_control|pose_estimator|joint_pid|block_control|controllers)\\.cpp$")
list(FILTER CABLEKIT_RT_SOURCES EXCLUDE REGEX "/device/(vision_[a-z_]*|camera)\\.cpp$")
add_executable(cablekit_alloc_tests alloc/test_no_heap.cpp ${CABLEKIT_RT_SOURCES})
target_include_directories(cablekit_alloc_tests PRIVATE ${PROJECT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/firmware/common
  ${PROJECT_SOURCE_DIR}/firmware/cube2_board ${PROJECT_SOURCE_DIR}/firmware/cube2_board/sim)
target_link_libraries(cablekit_alloc_tests PRIVATE cablekit::cablekit yaml-cpp tinyxml2::tinyxml2
                      fmt::fmt GTest::gtest GTest::gtest_main cablekit_warnings)
target_compile_definitions(cablekit_alloc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC
  CABLEKIT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  CABLEKIT_SOURCE_DATA_DIR="${CABLEKIT_DATA_DIR}" CABLEKIT_INSTALL_DATA_DIR="${CABLEKIT_INSTALL_DATA_DIR}")
# Assertions on (so Eigen's malloc guard fires).
set_source_files_properties(${CABLEKIT_RT_SOURCES} alloc/test_no_heap.cpp PROPERTIES COMPILE_OPTIONS "-UNDEBUG")
gtest_discover_tests(cablekit_alloc_tests DISCOVERY_TIMEOUT 60)
# Session::cycle, in an executable of its own that counts every malloc (operator new's and
# Eigen's) against the library as built.
add_executable(cablekit_session_alloc_tests alloc/test_session_no_heap.cpp)
target_link_libraries(cablekit_session_alloc_tests PRIVATE cablekit::cablekit GTest::gtest
                      GTest::gtest_main cablekit_warnings)
gtest_discover_tests(cablekit_session_alloc_tests DISCOVERY_TIMEOUT 60)
# SerialBackend's read and write over the simulated CUBE^2 board, likewise.
add_executable(cablekit_serial_alloc_tests alloc/test_serial_no_heap.cpp)
target_link_libraries(cablekit_serial_alloc_tests PRIVATE cablekit::cablekit GTest::gtest
                      GTest::gtest_main cablekit_warnings)
gtest_discover_tests(cablekit_serial_alloc_tests DISCOVERY_TIMEOUT 60)

endif()

# find_package(cablekit) from another project: install into a scratch prefix and build a consumer.
add_test(NAME consumer.find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer.find_package PROPERTIES TIMEOUT 900)

# workspace, compare and design task with --mpi give the single-process results (CABLEKIT_MPI,
# Open MPI's mpiexec): tests/mpi/*.cmake.
if(CABLEKIT_MPI)
  foreach(t workspace:compare compare:compare_robots design:design)
    string(REPLACE ":" ";" t ${t})
    list(GET t 0 name)
    list(GET t 1 script)
    add_test(NAME mpi.${name}_identical
      COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:cablekit_cli> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/mpi-work/${name}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/${script}.cmake)
    set_tests_properties(mpi.${name}_identical PROPERTIES TIMEOUT 600)
  endforeach()
endif()
