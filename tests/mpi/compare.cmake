# The same workspace grid in one process and split across 2 MPI ranks must give identical output
# (the JSON summary and the CSV of every grid value). Run by ctest as mpi.workspace_identical.
include(${CMAKE_CURRENT_LIST_DIR}/common.cmake)
mpi_pair(one two workspace feriba3 --index dexterity --circle 0,0,0.1125 --points 61
         --sweep theta,-10,10,3 --json --out @OUT@)
expect_same("${one}" "${two}" "JSON")
expect_same_files("the grid values" .csv)
file(READ ${WORK_DIR}/one.csv csv)
string(LENGTH "${csv}" n)
message(STATUS "identical: ${n} bytes of CSV and the JSON summary")
