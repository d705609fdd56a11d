add_library(mpsflow_pressure src/mpsflow/pressure/LinearSolver.cpp)
target_include_directories(mpsflow_pressure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mpsflow_pressure PUBLIC mpsflow_operators PRIVATE mpsflow_warnings)
mpsflow_add_test(NAME pressure_ppe_matrix SOURCES test/test_ppe_matrix.cpp LIBS mpsflow_pressure mpsflow_scene LABELS unit)
mpsflow_add_mpi_test(NAME pressure_ppe_distributed SOURCES test/test_ppe_distributed.cpp
                     LIBS mpsflow_pressure mpsflow_scene mpsflow_parallel LABELS unit RANKS 1 2 3)
