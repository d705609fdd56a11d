# mpsflow_add_test(NAME name SOURCES ... LIBS ... LABELS ...): an executable run by ctest with a fixed
# OpenMP environment, so that results do not depend on the caller's shell.
# MPSFLOW_TEST_CLUSTER_SKIP: every run under ctest searches for isolated PPE clusters even where cluster_tops
# proves there is none, and stops if the search finds one there (the skip checked at every step of every run).
set(MPSFLOW_TEST_ENV
  OMP_NUM_THREADS=2 OMP_PROC_BIND=spread OMP_PLACES=threads
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader MPSFLOW_TEST_CLUSTER_SKIP=1)

function(mpsflow_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} mpsflow_test_support mpsflow_warnings)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} ${T_ARGS} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "${MPSFLOW_TEST_ENV}" TIMEOUT ${T_TIMEOUT})
endfunction()

# mpsflow_add_mpi_test(NAME name SOURCES ... LIBS ... RANKS 1 2 3): one executable, run by ctest under
# mpirun on each rank count as name_npN (label mpi), one OpenMP thread per rank (3 ranks share 2 cores).
set(MPSFLOW_MPI_TEST_ENV
  OMP_NUM_THREADS=1 OMP_PROC_BIND=false MPSFLOW_TEST_CLUSTER_SKIP=1
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader OMPI_MCA_rmaps_base_oversubscribe=1)

function(mpsflow_add_mpi_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS;RANKS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} mpsflow_test_support mpsflow_warnings)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  foreach(np ${T_RANKS})
    add_test(NAME ${T_NAME}_np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe --bind-to none
                     ${MPIEXEC_PREFLAGS} $<TARGET_FILE:${T_NAME}> ${MPIEXEC_POSTFLAGS}
             WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(${T_NAME}_np${np} PROPERTIES LABELS "mpi;${T_LABELS}" ENVIRONMENT "${MPSFLOW_MPI_TEST_ENV}"
                         TIMEOUT ${T_TIMEOUT} PROCESSORS ${np})
  endforeach()
endfunction()
