# Domain decomposition: Zoltan2 partitioning, migration and ghosts, over one MPI transport (ParticleExchange).
add_library(mpsflow_parallel INTERFACE)
target_include_directories(mpsflow_parallel INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mpsflow_parallel INTERFACE mpsflow_core)
mpsflow_add_mpi_test(NAME parallel_decomposition SOURCES test/test_decomposition.cpp LIBS mpsflow_parallel
                     LABELS unit RANKS 1 2 3)
