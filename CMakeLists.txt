cmake_minimum_required(VERSION 3.20)
project(mpsflow LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Trilinos with Kokkos OpenMP, as scripts/install-deps.sh builds it (Trilinos_DIR or CMAKE_PREFIX_PATH).
find_package(Trilinos 13.2 REQUIRED COMPONENTS Kokkos KokkosKernels Teuchos Tpetra Belos Ifpack2 Zoltan2 Xpetra MueLu Amesos2)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# Parallel HDF5 (Debian's OpenMPI flavour) writes one snapshot from every rank at once.
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "mpsflow: the HDF5 found (${HDF5_C_LIBRARIES}) has no MPI-IO; install Debian's "
                      "libhdf5-openmpi-dev (scripts/install-deps.sh does) and configure a fresh build directory")
endif()

# Refuse a Kokkos without the OpenMP backend (Debian's binary Trilinos is Serial only).
set(_kokkos_config "")
foreach(dir ${Trilinos_INCLUDE_DIRS})
  if(EXISTS "${dir}/KokkosCore_config.h")
    set(_kokkos_config "${dir}/KokkosCore_config.h")
    break()
  endif()
endforeach()
if(NOT _kokkos_config)
  message(FATAL_ERROR "mpsflow: KokkosCore_config.h not found under Trilinos_INCLUDE_DIRS (${Trilinos_INCLUDE_DIRS})")
endif()
file(STRINGS "${_kokkos_config}" _kokkos_openmp REGEX "^#define KOKKOS_ENABLE_OPENMP")
if(NOT _kokkos_openmp)
  message(FATAL_ERROR
    "mpsflow: the Trilinos at ${Trilinos_DIR} has Kokkos without the OpenMP backend "
    "(${_kokkos_config} does not define KOKKOS_ENABLE_OPENMP).\n"
    "Build the right one with `bash scripts/install-deps.sh` and configure with "
    "-DTrilinos_DIR=$HOME/.cache/mpsflow-deps/trilinos/lib/cmake/Trilinos (or MPSFLOW_DEPS/trilinos/...).")
endif()
message(STATUS "mpsflow: Trilinos ${Trilinos_VERSION} at ${Trilinos_DIR}, Kokkos OpenMP backend found")

# Trilinos 13.2's exported variables carry neither the OpenMP flag nor the MPI include path: add both.
add_library(mpsflow_trilinos INTERFACE)
target_include_directories(mpsflow_trilinos SYSTEM INTERFACE ${Trilinos_INCLUDE_DIRS} ${Trilinos_TPL_INCLUDE_DIRS})
target_link_libraries(mpsflow_trilinos INTERFACE ${Trilinos_LIBRARIES} ${Trilinos_TPL_LIBRARIES}
                      MPI::MPI_CXX OpenMP::OpenMP_CXX)
add_library(mpsflow_hdf5 INTERFACE)
target_include_directories(mpsflow_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(mpsflow_hdf5 INTERFACE ${HDF5_C_LIBRARIES} MPI::MPI_C)

# OpenMPI's (and MPICH's) C++ bindings are not used anywhere and warn under -Wextra.
add_compile_definitions(OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)

add_library(mpsflow_warnings INTERFACE)
target_compile_options(mpsflow_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

enable_testing()
include(cmake/MpsflowTest.cmake)

add_subdirectory(packages)
add_subdirectory(apps)
add_subdirectory(test)
