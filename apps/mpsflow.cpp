/// \file mpsflow.cpp
/// \brief The main driver: reads a case XML (plus optional overlay XMLs and --set overrides), validates
/// it, writes the fully-defaulted list beside the output and runs the case.
#include <Kokkos_Core.hpp>
#include <Teuchos_DefaultComm.hpp>
#include <Teuchos_GlobalMPISession.hpp>
#include <mpi.h>
#include <Teuchos_XMLParameterListHelpers.hpp>
#include <csignal>
#include <iostream>
#include <memory>
#include <type_traits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mpsflow/solver/CaseParameters.hpp"
#include "mpsflow/solver/Checkpoint.hpp"
#include "mpsflow/solver/Simulation.hpp"

namespace {
void usage(std::ostream& os) {
  os << "usage: mpsflow CASE.xml [--solver FILE.xml] [--scheme FILE.xml] [--overlay FILE.xml]... [--set KEY=VALUE]...\n"
        "       mpsflow --restart RUN/checkpoints/checkpoint-STEP.h5|RUN [--solver FILE.xml] [--set KEY=VALUE]...\n"
        "       mpsflow --print-valid-params\n"
        "  --restart FILE|RUN           continue a run from a checkpoint (for a run directory: its newest) in\n"
        "                               the run's directory, with the checkpoint's case; --solver and --set\n"
        "                               may change Time/End Time, Time/Maximum Steps, Output/..., Parallel/...\n"
        "                               and Linear Solver/...\n"
        "  --solver/--scheme/--overlay  merge a ParameterList XML over the case (a solver file holds a\n"
        "                               \"Linear Solver\" sublist, a scheme file a \"Scheme\" sublist)\n"
        "  --set KEY=VALUE              override one entry; KEY is a path, e.g. Scheme/Laplacian=standard,\n"
        "                               \"Time/End Time=0.1\", Linear Solver/Solver Parameters/Convergence Tolerance=1e-6\n"
        "  --ignore-memory-limit        run a case whose estimated memory exceeds what this machine has available\n"
        "  --kokkos-...=VALUE           passed to Kokkos (e.g. --kokkos-threads=2, --kokkos-help)\n";
}

/// One --set, its error naming the case it applies to.
void set_one(Teuchos::ParameterList& params, const std::string& assignment, const std::string& source) {
  try {
    mpsflow::apply_override(params, assignment);
  } catch (const std::exception& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
}
}  // namespace

int main(int argc, char** argv) {
  // A file size limit (ulimit -f) is a failed write that the run reports and survives (its last checkpoint
  // whole), not a kill; HDF5 may still write when it closes a file that failed.
  std::signal(SIGXFSZ, SIG_IGN);
  Teuchos::GlobalMPISession mpi(&argc, &argv, nullptr);
  // Every rank reads and checks the same case; rank 0 alone says what is wrong with it.
  int me = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &me);
  if (me != 0) {
    std::cout.setstate(std::ios::failbit);
    std::cerr.setstate(std::ios::failbit);
  }
  std::string case_file, restart;
  std::vector<std::string> overlays, sets;
  bool print_valid = false, memory_limit = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "mpsflow: " << a << " needs a value\n";
        usage(std::cerr);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--print-valid-params") print_valid = true;
    else if (a == "--solver" || a == "--scheme" || a == "--overlay") overlays.push_back(value());
    else if (a == "--set") sets.push_back(value());
    else if (a == "--restart") restart = value();
    else if (a == "--ignore-memory-limit") memory_limit = false;
    else if (a == "-h" || a == "--help") { usage(std::cout); return 0; }
    else if (a.rfind("--kokkos-", 0) == 0) continue;  // Kokkos::initialize reads these (e.g. --kokkos-threads=2)
    else if (!a.empty() && a[0] == '-') { std::cerr << "mpsflow: unknown option " << a << "\n"; usage(std::cerr); return 2; }
    else if (case_file.empty()) case_file = a;
    else { std::cerr << "mpsflow: more than one case file (" << case_file << ", " << a << ")\n"; return 2; }
  }
  if (print_valid) {
    mpsflow::case_valid_parameters()->print(
        std::cout, Teuchos::ParameterList::PrintOptions().showDoc(true).indent(2).showTypes(true));
    std::cout << "\nEach sublist of Probes:\n";
    mpsflow::probe_valid_parameters()->print(
        std::cout, Teuchos::ParameterList::PrintOptions().showDoc(true).indent(2).showTypes(true));
    return 0;
  }
  if (!restart.empty() && !case_file.empty()) {
    std::cerr << "mpsflow: --restart continues the checkpoint's own case: give no case file with it (only "
                 "--solver, --overlay and --set, for what a restart may change)\n";
    return 2;
  }
  if (case_file.empty() && restart.empty()) {
    std::cerr << "mpsflow: no case file given (a case XML, e.g. input/hydrostatic/excited-tank-2d.xml, or --restart)\n";
    usage(std::cerr);
    return 2;
  }

  Teuchos::RCP<Teuchos::ParameterList> params;
  std::string source = restart.empty() ? case_file : restart;
  try {
    if (!restart.empty()) {
      // The checkpoint's validated case, the --set changes, then the check that they change nothing that is
      // simulated; the run continues in the checkpoint's run directory.
      restart = mpsflow::resolve_checkpoint(restart);
      source = restart;
      params = mpsflow::case_from_xml(mpsflow::checkpoint_parameters(restart), restart);
      const Teuchos::ParameterList before = *params;
      // A solver file swaps the PPE solver of a run under way; what else an overlay changes is refused below.
      for (const auto& f : overlays) {
        mpsflow::merge_overlay(*params, *mpsflow::read_case(f));
        source += " + " + f;
      }
      for (const auto& s : sets) set_one(*params, s, source);
      const std::string run_dir = mpsflow::checkpoint_run_directory(restart).string();
      params->sublist("Output").set("Directory", run_dir);
      mpsflow::validate_case(*params, source);
      Teuchos::ParameterList was = before;
      was.sublist("Output").set("Directory", run_dir);
      mpsflow::check_restart_changes(was, *params, source);
    } else {
      params = mpsflow::read_case(case_file);
    }
    if (restart.empty()) {
      for (const auto& f : overlays) {
        mpsflow::merge_overlay(*params, *mpsflow::read_case(f));
        source += " + " + f;
      }
      for (const auto& s : sets) {
        set_one(*params, s, source);
        source += " + --set " + s;
      }
      mpsflow::validate_case(*params, source);
      if (memory_limit) mpsflow::check_memory(*params, source);
    }
  } catch (const std::exception& e) {
    std::cerr << "mpsflow: " << e.what() << "\n";
    return 2;
  }

  int rc = 0;
  Kokkos::initialize(argc, argv);
  try {
    auto comm = Teuchos::DefaultComm<int>::getComm();
    const int dim = params->get<int>("Dimension");
    // Set-up refusals (the PPE solver's settings, an output directory that cannot be made) name the case and
    // end with 2 like the input errors above; a failure of the run itself ends with 1.
    auto run = [&](auto dimension) {
      constexpr int D = decltype(dimension)::value;
      std::unique_ptr<mpsflow::Simulation<D>> sim;
      try {
        sim = std::make_unique<mpsflow::Simulation<D>>(params, comm, restart);
      } catch (const std::invalid_argument& e) {
        std::cerr << "mpsflow: " << source << ": " << e.what() << "\n";
        return 2;
      }
      sim->run();
      return 0;
    };
    rc = dim == 2 ? run(std::integral_constant<int, 2>{}) : run(std::integral_constant<int, 3>{});
  } catch (const std::exception& e) {
    std::cerr << "mpsflow: " << e.what() << "\n";
    rc = 1;
  }
  Kokkos::finalize();
  return rc;
}
