# cablekit design task in one process and with each population spread over 2 MPI ranks: the same
# design, report and population, also through a checkpoint and a resume. Run by ctest as
# mpi.design_identical.
include(${CMAKE_CURRENT_LIST_DIR}/common.cmake)
# Wall times differ between any two runs; everything else must not.
function(without_seconds var text)
  string(REGEX REPLACE "\"seconds\": [-+.0-9eE]+" "\"seconds\": T" text "${text}")
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

# PSO with the Pareto front (NSGA-II) and a weight map.
mpi_pair(one two design task --population 12 --generations 4 --block 2 --seed 3 --pareto
         --weight-map 0.5 --map-generations 2 --quiet --json --out @OUT@ --checkpoint @OUT@.pop)
without_seconds(one "${one}")
without_seconds(two "${two}")
expect_same("${one}" "${two}" "JSON")
expect_same_files("the run's" .pop /design.yaml /profile.csv /pareto.csv /weight_map.csv)
file(READ ${WORK_DIR}/one/report.json a)
file(READ ${WORK_DIR}/two/report.json b)
string(REPLACE "${WORK_DIR}/one" "OUT" a "${a}")
string(REPLACE "${WORK_DIR}/two" "OUT" b "${b}")
without_seconds(a "${a}")
without_seconds(b "${b}")
expect_same("${a}" "${b}" "report.json")
foreach(run one two)  # history.csv less its last column, the seconds
  file(STRINGS ${WORK_DIR}/${run}/history.csv rows)
  list(TRANSFORM rows REPLACE ",[^,]*$" "")
  set(${run} "${rows}")
endforeach()
expect_same("${one}" "${two}" "history.csv")

# Resumed at 2 ranks from the single process's checkpoint after 2 generations: the 4-generation
# population of the uninterrupted run.
execute_process(COMMAND ${CLI} design task --population 12 --generations 2 --block 2 --seed 3
                        --quiet --json --checkpoint ${WORK_DIR}/half.pop
                OUTPUT_QUIET RESULT_VARIABLE rc)
execute_process(COMMAND ${MPIEXEC} -np 2 --oversubscribe ${CLI} design task --population 12
                        --generations 4 --block 2 --seed 3 --quiet --json --resume
                        ${WORK_DIR}/half.pop --checkpoint ${WORK_DIR}/two.pop --mpi
                OUTPUT_QUIET RESULT_VARIABLE rc2)
if(NOT rc EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "checkpoint and resume runs failed: ${rc}, ${rc2}")
endif()
expect_same_files("the resumed population" .pop)

# NSGA-II alone (its batches are the offspring of each generation).
mpi_pair(one two design task --algorithm nsga2 --population 12 --generations 3 --seed 4 --quiet
         --json)
without_seconds(one "${one}")
without_seconds(two "${two}")
expect_same("${one}" "${two}" "NSGA-II JSON")
message(STATUS "identical: design, report, history and population at 1 process and 2 ranks")
