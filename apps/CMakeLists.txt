# Every apps/*.cpp is part of the tool (main.cpp, common.cpp, format.cpp, plot.cpp, cmd_*.cpp).
file(GLOB CABLEKIT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(cablekit_cli ${CABLEKIT_CLI_SOURCES})
set_target_properties(cablekit_cli PROPERTIES OUTPUT_NAME cablekit)
target_link_libraries(cablekit_cli PRIVATE cablekit::cablekit cablekit::console cablekit::json CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      cablekit_warnings)
install(TARGETS cablekit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# --mpi of workspace, compare and design task (Debian libopenmpi-dev): work split across the ranks of mpirun.
if(CABLEKIT_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(cablekit_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(cablekit_cli PRIVATE CABLEKIT_HAVE_MPI)
endif()
