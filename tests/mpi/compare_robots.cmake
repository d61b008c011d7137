# cablekit compare (thesis 2.5) in one process and split across 2 MPI ranks must print the same
# JSON and write the same map CSVs. Run by ctest as mpi.compare_identical.
include(${CMAKE_CURRENT_LIST_DIR}/common.cmake)
mpi_pair(one two compare feriba3 cddr --points 41 --json)
expect_same("${one}" "${two}" "JSON")
# The maps (drawing them is most of the time: one robot, one orientation).
mpi_pair(one two compare feriba3 --points 21 --maps @OUT@ --orientations 30 --map-points 21 --json)
expect_same("${one}" "${two}" "JSON with maps")
expect_same_files("the map values" /feriba3_thetap30.csv)
message(STATUS "identical: the JSON and the map CSV")
