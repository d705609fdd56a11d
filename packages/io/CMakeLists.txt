add_library(mpsflow_io src/mpsflow/io/Hdf5.cpp)
target_include_directories(mpsflow_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mpsflow_io PUBLIC mpsflow_hdf5 PRIVATE mpsflow_warnings)
mpsflow_add_mpi_test(NAME io_hdf5_collective SOURCES test/test_hdf5_collective.cpp LIBS mpsflow_io mpsflow_trilinos
                     LABELS unit RANKS 1 2 3)
