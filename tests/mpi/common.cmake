# Shared by the mpi.* tests: one run of the CLI in a single process and one at 2 MPI ranks.
# Expects -DCLI=cablekit -DMPIEXEC=mpiexec -DWORK_DIR=scratch.
file(MAKE_DIRECTORY ${WORK_DIR})
set(ENV{OMPI_ALLOW_RUN_AS_ROOT} 1)
set(ENV{OMPI_ALLOW_RUN_AS_ROOT_CONFIRM} 1)

# mpi_pair(ONE TWO args...): runs `CLI args` and `mpiexec -np 2 CLI args --mpi`, each with @OUT@ in
# the arguments replaced by its own scratch name (WORK_DIR/one, WORK_DIR/two); sets ONE and TWO
# to their standard output with that name replaced by OUT. Fails when either run fails.
function(mpi_pair one_var two_var)
  string(REPLACE "@OUT@" "${WORK_DIR}/one" args1 "${ARGN}")
  string(REPLACE "@OUT@" "${WORK_DIR}/two" args2 "${ARGN}")
  execute_process(COMMAND ${CLI} ${args1} OUTPUT_VARIABLE one ERROR_VARIABLE err1
                  RESULT_VARIABLE rc1)
  execute_process(COMMAND ${MPIEXEC} -np 2 --oversubscribe ${CLI} ${args2} --mpi
                  OUTPUT_VARIABLE two ERROR_VARIABLE err2 RESULT_VARIABLE rc2)
  if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
    message(FATAL_ERROR "runs failed: single ${rc1}, mpi ${rc2}\n${one}\n${err1}\n${two}\n${err2}")
  endif()
  string(REPLACE "${WORK_DIR}/one" "OUT" one "${one}")
  string(REPLACE "${WORK_DIR}/two" "OUT" two "${two}")
  set(${one_var} "${one}" PARENT_SCOPE)
  set(${two_var} "${two}" PARENT_SCOPE)
endfunction()

# expect_same(A B WHAT): fails naming WHAT unless A and B are equal and not empty.
function(expect_same a b what)
  if(NOT a STREQUAL b OR a STREQUAL "")
    message(FATAL_ERROR "${what} differs:\n--- one process\n${a}\n--- 2 ranks\n${b}")
  endif()
endfunction()

# expect_same_files(WHAT files...): WORK_DIR/one<file> and WORK_DIR/two<file> are equal.
function(expect_same_files what)
  foreach(f ${ARGN})
    file(READ ${WORK_DIR}/one${f} a)
    file(READ ${WORK_DIR}/two${f} b)
    expect_same("${a}" "${b}" "${what} ${f}")
  endforeach()
endfunction()
