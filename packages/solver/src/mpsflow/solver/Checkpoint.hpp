#pragma once
/// \file Checkpoint.hpp
/// \brief Checkpoints: one HDF5 file holding everything a run needs to continue as if it had not stopped
/// (every owned particle field and id, time, step, the pressure that warm-starts the next solve, escaped
/// counts, the run's counters and timer totals, its snapshot and probe histories, the full parameter list).
/// Written by every rank at once to a temporary name, synced, then renamed, so that a kill at any instant
/// leaves the previous checkpoint whole; the last K are kept. Read back on any number of ranks.
#include <mpi.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/solver/Timers.hpp"

namespace mpsflow {

/// A run's state beside its particles. Fields marked "rank 0" are only meaningful there.
struct RunState {
  double t = 0.0;
  long long step = 0;
  double next_snapshot = -1.0;    ///< simulated time of the next snapshot (-1: first and last only)
  double next_checkpoint = -1.0;  ///< simulated time of the next checkpoint (-1: none by time)
  double wall_seconds = 0.0;      ///< wall time of the run so far, over all its restarts
  long long escaped = 0;          ///< this rank's escaped particles (the summary sums them)
  long long repartitions = 0;
  long long ppe_iterations = 0;
  int max_ppe_iterations = 0;
  long long particles = 0, fluid = 0, wall = 0, dummy = 0;  ///< at the start of the run
  std::array<double, Timers::N> timer_totals{};               ///< this rank's
  std::vector<double> snapshot_times;                         ///< rank 0: the snapshots written so far
  std::vector<size_t> snapshot_particles;                     ///< rank 0
  std::vector<double> probe_time;                             ///< rank 0: every probe sample so far
  std::vector<std::vector<double>> probe_values;              ///< rank 0: [probe][sample]
  std::string parameters_xml;                                 ///< the run's validated list (values only)
};

/// `run_dir`/checkpoints/checkpoint-SSSSSSSS.h5 for the state's step.
std::filesystem::path checkpoint_path(const std::filesystem::path& run_dir, long long step);

/// Writes the checkpoint of `ps` (owned particles) and `state` (collective), then keeps the newest `keep`
/// checkpoints of the directory. Returns the file written. Test hook: with MPSFLOW_TEST_FAULT =
/// checkpoint-before-rename, rank 0 kills the process (SIGKILL) after the temporary file is complete and
/// before it is renamed; checkpoint-during-write, after the particle data is written and before the file is
/// closed.
template <int D>
std::filesystem::path write_checkpoint(const std::filesystem::path& run_dir, const ParticleSet<D>& ps,
                                       const RunState& state, MPI_Comm mpi, int keep);

/// Reads a checkpoint on the ranks of `mpi`: on as many ranks as wrote it, each rank gets the particles it
/// owned; on another count, an even share of the rows (the caller repartitions). Throws naming the file
/// when it is not a checkpoint of dimension D.
template <int D>
ParticleSet<D> read_checkpoint(const std::string& file, MPI_Comm mpi, RunState& state);

/// The parameter list stored in a checkpoint (XML), without reading its particles.
std::string checkpoint_parameters(const std::string& file);

/// The checkpoint file `path` names: the file itself, or for a run directory (or its checkpoints/ folder)
/// the newest complete checkpoint in it. Throws when there is none.
std::string resolve_checkpoint(const std::string& path);

/// The run directory a checkpoint belongs to: RUN for RUN/checkpoints/checkpoint-X.h5.
std::filesystem::path checkpoint_run_directory(const std::string& file);

extern template std::filesystem::path write_checkpoint<2>(const std::filesystem::path&, const ParticleSet<2>&,
                                                          const RunState&, MPI_Comm, int);
extern template std::filesystem::path write_checkpoint<3>(const std::filesystem::path&, const ParticleSet<3>&,
                                                          const RunState&, MPI_Comm, int);
extern template ParticleSet<2> read_checkpoint<2>(const std::string&, MPI_Comm, RunState&);
extern template ParticleSet<3> read_checkpoint<3>(const std::string&, MPI_Comm, RunState&);

}  // namespace mpsflow
