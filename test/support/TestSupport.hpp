#pragma once
/// \file TestSupport.hpp
/// \brief A small harness for mpsflow's test executables: MPI and Kokkos set up with 2 OpenMP threads
/// (the test fails unless the default execution space is OpenMP), and checks that count failures.
#include <mpi.h>

#include <Kokkos_Core.hpp>
#include <Teuchos_GlobalMPISession.hpp>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <type_traits>

namespace mpsflow::test {

inline int& failures() {
  static int f = 0;
  return f;
}

/// Records a failed check with its message; the test's exit code is the number of failures.
inline bool check(bool ok, const std::string& what) {
  std::cout << (ok ? "  [ok]   " : "  [FAIL] ") << what << "\n";
  if (!ok) ++failures();
  return ok;
}

inline std::string str(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// MPI tests: a check that holds only if it holds on every rank of MPI_COMM_WORLD (collective); rank 0
/// prints it, every rank counts a failure.
inline bool check_all_ranks(bool ok, const std::string& what) {
  int mine = ok ? 1 : 0, all = 0, rank = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) return check(all != 0, what);
  if (!all) ++failures();
  return all != 0;
}

/// check |value - expected| <= tol, printing both.
inline bool check_near(double value, double expected, double tol, const std::string& what) {
  const bool ok = std::isfinite(value) && std::abs(value - expected) <= tol;
  return check(ok, what + ": " + str(value) + " vs " + str(expected) + " (tol " + str(tol) + ")");
}

/// MPI and Kokkos for the lifetime of a test; Kokkos gets 2 OpenMP threads (1 per rank in MPI tests,
/// which run several ranks on the 2 cores).
class Session {
 public:
  Session(int& argc, char**& argv, int threads = 2) : mpi_(&argc, &argv, nullptr) {
    Kokkos::InitArguments args;
    args.num_threads = threads;
    Kokkos::initialize(args);
    const bool openmp = std::is_same<Kokkos::DefaultExecutionSpace, Kokkos::OpenMP>::value;
    std::cout << "Kokkos default execution space: " << Kokkos::DefaultExecutionSpace::name() << " with "
              << Kokkos::DefaultExecutionSpace::concurrency() << " threads\n";
    check(openmp, "the default execution space is Kokkos::OpenMP");
    check(Kokkos::DefaultExecutionSpace::concurrency() == threads,
          "Kokkos runs " + std::to_string(threads) + " thread" + (threads == 1 ? "" : "s"));
  }
  ~Session() { Kokkos::finalize(); }
  int result() const {
    std::cout << (failures() == 0 ? "PASSED" : "FAILED") << " (" << failures() << " failed checks)\n";
    return failures() == 0 ? 0 : 1;
  }

 private:
  Teuchos::GlobalMPISession mpi_;
};

}  // namespace mpsflow::test
