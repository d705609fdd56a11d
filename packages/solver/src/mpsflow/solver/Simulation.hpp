#pragma once
/// \file Simulation.hpp
/// \brief The MPS time step (projection, semi-implicit) composed from the components a case enables,
/// with dt control, blow-up checks, per-component timers, probes, logs and snapshots.
#include <Teuchos_Comm.hpp>
#include <Teuchos_ParameterList.hpp>
#include <memory>
#include <string>

#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/operators/Scheme.hpp"

namespace mpsflow {

/// What a run did, for the summary (JSON) and for tests.
struct RunSummary {
  std::string status = "not started";  ///< "completed" or "failed: ..."
  long long steps = 0;
  double end_time = 0.0;
  double wall_seconds = 0.0;
  long long particles = 0, fluid = 0, wall = 0, dummy = 0;
  long long ppe_iterations = 0;
  int max_ppe_iterations = 0;
  double particle_steps_per_second = 0.0;
  long long list_builds = 0;  ///< cell searches for neighbour lists (this run piece: a restart counts anew)
  long long list_reuses = 0;  ///< lists filtered from earlier candidates (Neighbor Search/Skin > 0)
  long long list_second_passes = 0;  ///< builds whose rows outgrew the one-pass buffer (the first of each piece)
  std::string output_directory;
};

/// Runs one case, dimension D. The parameter list must have passed validate_case().
template <int D>
class Simulation {
 public:
  /// With `restart_from` (a checkpoint file) the run continues from that state in its directory; `params`
  /// is then the checkpoint's list with the restart's changes (check_restart_changes).
  Simulation(Teuchos::RCP<Teuchos::ParameterList> params, Teuchos::RCP<const Teuchos::Comm<int>> comm,
             const std::string& restart_from = "");
  ~Simulation();
  /// Runs to the end time. On failure the last state, the probes and the summary are still written,
  /// then the error is rethrown.
  RunSummary run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

extern template class Simulation<2>;
extern template class Simulation<3>;

}  // namespace mpsflow
