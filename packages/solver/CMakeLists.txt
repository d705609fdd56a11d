add_library(mpsflow_solver src/mpsflow/solver/CaseParameters.cpp src/mpsflow/solver/Simulation.cpp
            src/mpsflow/solver/RunOutput.cpp src/mpsflow/solver/Checkpoint.cpp)
target_include_directories(mpsflow_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mpsflow_solver PUBLIC mpsflow_pressure mpsflow_scene mpsflow_io mpsflow_parallel PRIVATE mpsflow_warnings)
mpsflow_add_test(NAME probes SOURCES test/test_probes.cpp LIBS mpsflow_solver LABELS unit)
