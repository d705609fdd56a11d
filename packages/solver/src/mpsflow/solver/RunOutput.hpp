#pragma once
/// \file RunOutput.hpp
/// \brief Diagnostics and output of a run: the fluid's motion, particle snapshots (one HDF5 file from every
/// rank, the XDMF index), probes (probes.csv every step, probes.h5 at the end), steps.csv, summary.json and
/// parameters.xml. Every call is made on every rank (the sums over ranks are collective); rank 0 writes the
/// files that are not snapshots.
#include <mpi.h>

#include <Teuchos_ParameterList.hpp>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/io/Hdf5.hpp"
#include "mpsflow/pressure/LinearSolver.hpp"
#include "mpsflow/pressure/PressurePoisson.hpp"
#include "mpsflow/solver/Checkpoint.hpp"
#include "mpsflow/solver/Probes.hpp"
#include "mpsflow/solver/Simulation.hpp"
#include "mpsflow/solver/Timers.hpp"

namespace mpsflow {

/// RMS and largest speed of the fluid particles over all ranks, and their count: how still a fluid at rest
/// stays, step by step. Collective.
struct FluidMotion {
  long long count = 0;
  double rms_speed = 0.0, max_speed = 0.0;
};
template <int D>
FluidMotion fluid_motion(const ParticleSet<D>& ps, MPI_Comm mpi);

/// One row of energy.csv (Output/Energy Budget): the fluid's kinetic and potential energy after a step, and the
/// work of that step's pressure force on the fluid, whole and the part of the antisymmetric pair gradient
/// (doc/theory.md, "Where the standard gradient's energy comes from"). J, or J per metre of depth in 2D.
struct EnergyRecord {
  double kinetic = 0.0, potential = 0.0, pressure_work = 0.0, antisymmetric_work = 0.0;
};

/// What summary.json says beside the counters of RunSummary.
struct RunDescription {
  std::string case_name, scheme, linear_solver;
  int ranks = 1;
};

template <int D>
class RunOutput {
 public:
  /// Creates `dir`/snapshots (rank 0, then a barrier) and, on rank 0, opens steps.csv and probes.csv.
  /// With `resume` (a restart), the run's files continue from that state instead: steps.csv and probes.csv
  /// keep their header and the rows of its steps (a killed run's later rows go), the XDMF index its
  /// snapshots (later snapshot files are removed), the probe history comes from the checkpoint.
  RunOutput(std::filesystem::path dir, std::vector<ProbeDefinition> probes, MPI_Comm mpi, bool root,
            const RunState* resume = nullptr);

  const std::filesystem::path& directory() const { return dir_; }
  /// parameters.xml: the run's fully-defaulted list (values only).
  void write_parameters(const Teuchos::ParameterList& params) const;
  /// One snapshot of the owned particles of every rank (collective), indexed in particles.xdmf.
  void write_snapshot(const ParticleSet<D>& ps, double t, long long step);
  /// Every probe at t, appended to probes.csv (collective).
  void sample_probes(const ParticleSet<D>& ps, double t);
  /// One row of steps.csv (collective: the PPE sizes and the fluid motion are global).
  void log_step(long long step, double t, double dt, const LinearSolver::Result& solve, const PressureSystem& sys,
                const Timers& timers, double wall, const ParticleSet<D>& ps);
  /// energy.csv (rank 0): a new one with its header, or after a restart the one on disk with the rows of the
  /// checkpoint's steps (its start row and one per step).
  void open_energy_log(const RunState* resume);
  /// One row of energy.csv (rank 0 writes; `e` must already be global).
  void log_energy(long long step, double t, const EnergyRecord& e);
  /// The snapshot and probe histories into a checkpoint's state (rank 0's are the ones written).
  void save_histories(RunState& state) const;
  /// steps.csv and probes.csv on disk up to the last row written.
  void flush();
  /// probes.h5 (rank 0) and summary.json with each rank's particles and timers (collective).
  void finish(const RunSummary& summary, const RunDescription& run, long long escaped_here, long long repartitions,
              const Timers& timers, const ParticleSet<D>& ps, double t, long long step);

 private:
  void resume_from(const RunState& state);
  void open_step_log();   // a new steps.csv with its header
  void open_probe_csv();  // a new probes.csv with its header
  void write_probe_row(size_t row);  // the probe history's row `row` as a probes.csv line
  void write_summary(const RunSummary& summary, const RunDescription& run, long long escaped_here,
                     long long repartitions, const Timers& timers, const ParticleSet<D>& ps) const;

  std::filesystem::path dir_;
  std::vector<ProbeDefinition> probes_;
  MPI_Comm mpi_;
  bool root_;
  std::unique_ptr<io::XdmfIndex> xdmf_;
  std::ofstream step_log_, probe_csv_, energy_log_;
  std::vector<double> probe_time_;
  std::vector<std::vector<double>> probe_values_;
  ProbeSampler<D> sampler_;  ///< every probe of a step in at most three passes
  std::vector<double> snapshot_times_;
  std::vector<size_t> snapshot_particles_;
  int snapshot_count_ = 0;
};

extern template class RunOutput<2>;
extern template class RunOutput<3>;

}  // namespace mpsflow
