#include "mpsflow/solver/RunOutput.hpp"

#include <Teuchos_XMLParameterListHelpers.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <stdexcept>

#include "mpsflow/parallel/Collective.hpp"
#include "mpsflow/solver/CaseParameters.hpp"
#include "mpsflow/solver/ParticleDatasets.hpp"

namespace mpsflow {

namespace fs = std::filesystem;

namespace {
/// A string as a JSON string literal's content.
std::string json_escape(const std::string& in) {
  std::string out;
  for (char c : in) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

template <int D>
FluidMotion fluid_motion(const ParticleSet<D>& ps, MPI_Comm mpi) {
  const auto u = ps.u;
  const auto kind = ps.kind;
  double sum2 = 0.0, max2 = 0.0;
  long long count = 0;
  Kokkos::parallel_reduce(
      "mpsflow::RunOutput::fluid_motion", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, double& s, double& m, long long& c) {
        if (kind(i) != kind_id(Kind::Fluid)) return;
        double q = 0.0;
        for (int k = 0; k < D; ++k) q += u(i, k) * u(i, k);
        s += q;
        m = q > m ? q : m;
        ++c;
      },
      sum2, Kokkos::Max<double>(max2), count);
  sum2 = global_sum(mpi, sum2);
  max2 = global_max(mpi, max2);
  count = global_sum(mpi, count);
  return {count, count ? std::sqrt(sum2 / count) : 0.0, std::sqrt(max2)};
}

namespace {
/// A log stream that failed (a full disk, a file size limit, a vanished directory) ends the run, saying so.
void check_written(const std::ofstream& os, const fs::path& file) {
  if (os.good()) return;
  const int err = errno;
  throw std::runtime_error("cannot write " + file.string() + (err ? std::string(": ") + std::strerror(err) : "") +
                           " (disk full, file size limit, or the directory is gone?)");
}

/// Keeps the header and the first `rows` complete lines of a CSV log (a killed run may have written more, or
/// torn its last line); returns how many data rows it kept.
long long truncate_log(const fs::path& file, long long rows) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t end = 0;
  long long kept = -1;  // the header is line 0
  while (kept < rows) {
    const size_t nl = text.find('\n', end);
    if (nl == std::string::npos) break;
    end = nl + 1;
    ++kept;
  }
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(text.data(), std::streamsize(end));
  }
  fs::rename(tmp, file);
  return std::max(kept, 0LL);
}
}  // namespace

template <int D>
RunOutput<D>::RunOutput(fs::path dir, std::vector<ProbeDefinition> probes, MPI_Comm mpi, bool root,
                        const RunState* resume)
    : dir_(std::move(dir)), probes_(std::move(probes)), mpi_(mpi), root_(root), sampler_(probes_) {
  std::string problem;
  if (root_) {
    std::error_code ec;
    fs::create_directories(dir_ / "snapshots", ec);
    if (ec) problem = "cannot create the output directory " + dir_.string() + " (Output/Directory): " + ec.message();
  }
  problem = first_error(mpi_, problem);  // every rank writes snapshots into it, or every rank stops here
  if (!problem.empty()) throw std::invalid_argument(problem);
  probe_values_.resize(probes_.size());  // every rank samples (collectively); rank 0 writes
  if (resume) {
    resume_from(*resume);
    return;
  }
  if (!root_) return;
  xdmf_ = std::make_unique<io::XdmfIndex>((dir_ / "particles.xdmf").string());
  open_step_log();
  open_probe_csv();
  flush();
}

template <int D>
void RunOutput<D>::open_step_log() {
  step_log_.open(dir_ / "steps.csv");
  step_log_ << "step,time,dt,ppe_iterations,ppe_residual,ppe_converged,unknowns,dirichlet,pinned_clusters,"
               "t_neighbor,t_operators,t_assembly,t_preconditioner,t_solve,t_output,t_pinning,t_matrix,t_step,fluid,rms_speed,"
               "max_speed,cluster_sweeps,cluster_rounds,preconditioner_reused,cluster_tops,structure_kept\n";
}

template <int D>
void RunOutput<D>::open_probe_csv() {
  probe_csv_.open(dir_ / "probes.csv");
  probe_csv_ << "time";
  for (const auto& p : probes_) probe_csv_ << "," << p.name;
  probe_csv_ << "\n";
}

template <int D>
void RunOutput<D>::write_probe_row(size_t row) {
  probe_csv_ << std::setprecision(8) << probe_time_[row];
  for (size_t k = 0; k < probes_.size(); ++k) probe_csv_ << "," << std::setprecision(10) << probe_values_[k][row];
  probe_csv_ << "\n";
}

template <int D>
void RunOutput<D>::resume_from(const RunState& state) {
  snapshot_count_ = int(global_max(mpi_, (long long)state.snapshot_times.size()));  // rank 0 holds the history
  if (!root_) return;
  probe_time_ = state.probe_time;
  probe_values_ = state.probe_values;
  probe_values_.resize(probes_.size());
  snapshot_times_ = state.snapshot_times;
  snapshot_particles_ = state.snapshot_particles;
  std::vector<std::string> files;
  for (int k = 0; k < snapshot_count_; ++k) {
    char name[64];
    std::snprintf(name, sizeof(name), "snapshots/particles_%05d.h5", k);
    files.push_back(name);
  }
  // Snapshots a killed run wrote after the checkpoint are rewritten by this one; any beyond go now.
  for (const auto& e : fs::directory_iterator(dir_ / "snapshots")) {
    int k = -1;
    if (std::sscanf(e.path().filename().c_str(), "particles_%d.h5", &k) == 1 && k >= snapshot_count_)
      fs::remove(e.path());
  }
  xdmf_ = std::make_unique<io::XdmfIndex>((dir_ / "particles.xdmf").string());
  xdmf_->restore(snapshot_times_, files, snapshot_particles_);
  // A log that is gone (a checkpoint copied or moved without its run) starts again with its header: steps.csv
  // from the checkpoint's step on, probes.csv whole, from the probe history the checkpoint holds.
  const bool have_steps = fs::is_regular_file(dir_ / "steps.csv") && fs::file_size(dir_ / "steps.csv") > 0;
  const bool have_probes = fs::is_regular_file(dir_ / "probes.csv") && fs::file_size(dir_ / "probes.csv") > 0;
  for (const char* log : {"steps.csv", "probes.csv"}) {
    if (!(std::string(log) == "steps.csv" ? have_steps : have_probes)) {
      std::cerr << "warning: " << (dir_ / log).string() << " was missing: a new one starts at the checkpoint"
                << (std::string(log) == "probes.csv" ? " with the probe history it holds" : "'s step") << "\n";
      continue;
    }
    const long long kept = truncate_log(dir_ / log, state.step);
    if (kept < state.step)
      std::cerr << "warning: " << (dir_ / log).string() << " held " << kept << " of the " << state.step
                << " rows before the checkpoint; the rows of the restarted steps follow them\n";
  }
  if (have_steps) step_log_.open(dir_ / "steps.csv", std::ios::app);
  else open_step_log();
  if (have_probes) {
    probe_csv_.open(dir_ / "probes.csv", std::ios::app);
  } else {
    open_probe_csv();
    for (size_t row = 0; row < probe_time_.size(); ++row) write_probe_row(row);
  }
  flush();
}

template <int D>
void RunOutput<D>::open_energy_log(const RunState* resume) {
  if (!root_) return;
  const fs::path file = dir_ / "energy.csv";
  if (resume && fs::exists(file)) {
    truncate_log(file, resume->step + 1);
    energy_log_.open(file, std::ios::app);
  } else {
    energy_log_.open(file);
    energy_log_ << "step,time,kinetic,potential,pressure_work,antisymmetric_work\n";
  }
  energy_log_.flush();
  check_written(energy_log_, file);
}

template <int D>
void RunOutput<D>::log_energy(long long step, double t, const EnergyRecord& e) {
  if (!root_) return;
  energy_log_ << step << "," << std::setprecision(10) << t << "," << std::setprecision(12) << e.kinetic << ","
              << e.potential << "," << e.pressure_work << "," << e.antisymmetric_work << "\n";
  energy_log_.flush();
  check_written(energy_log_, dir_ / "energy.csv");
}

template <int D>
void RunOutput<D>::save_histories(RunState& state) const {
  state.snapshot_times = snapshot_times_;
  state.snapshot_particles = snapshot_particles_;
  state.probe_time = probe_time_;
  state.probe_values = probe_values_;
}

template <int D>
void RunOutput<D>::flush() {
  if (!root_) return;
  step_log_.flush();
  probe_csv_.flush();
  check_written(step_log_, dir_ / "steps.csv");
  check_written(probe_csv_, dir_ / "probes.csv");
}

template <int D>
void RunOutput<D>::write_parameters(const Teuchos::ParameterList& params) const {
  if (!root_) return;
  std::ofstream os(dir_ / "parameters.xml");
  os << case_to_xml(params);
}

template <int D>
void RunOutput<D>::write_snapshot(const ParticleSet<D>& ps, double t, long long step) {
  const size_t n = ps.num_owned;  // every rank its own particles, in one file (ids say which is which)
  char name[64];
  std::snprintf(name, sizeof(name), "snapshots/particles_%05d.h5", snapshot_count_++);
  io::write_hdf5_collective((dir_ / name).string(), mpi_, owned_particle_datasets(ps, 3), t, step);
  const long long total = global_sum(mpi_, (long long)n);
  if (!root_) return;
  snapshot_times_.push_back(t);
  snapshot_particles_.push_back(size_t(total));
  xdmf_->add(t, name, size_t(total));
}

template <int D>
void RunOutput<D>::sample_probes(const ParticleSet<D>& ps, double t) {
  probe_time_.push_back(t);
  const std::vector<double> values = sampler_.sample(ps, mpi_);
  for (size_t k = 0; k < probes_.size(); ++k) probe_values_[k].push_back(values[k]);
  if (!root_) return;
  write_probe_row(probe_time_.size() - 1);
  probe_csv_.flush();
  check_written(probe_csv_, dir_ / "probes.csv");
}

template <int D>
void RunOutput<D>::log_step(long long step, double t, double dt, const LinearSolver::Result& solve,
                            const PressureSystem& sys, const Timers& timers, double wall, const ParticleSet<D>& ps) {
  const FluidMotion m = fluid_motion(ps, mpi_);
  const long long unknowns = global_sum(mpi_, (long long)sys.num_unknowns);
  const long long dirichlet = global_sum(mpi_, (long long)sys.num_dirichlet);
  if (!root_) return;
  step_log_ << step << "," << std::setprecision(8) << t << "," << dt << "," << solve.iterations << ","
            << std::setprecision(4) << solve.relative_residual << "," << int(solve.converged) << "," << unknowns << ","
            << dirichlet << "," << sys.pinned_clusters;
  for (int c = 0; c < Timers::N; ++c) step_log_ << "," << std::setprecision(4) << timers.step(Component(c));
  step_log_ << "," << wall << "," << m.count << "," << std::setprecision(6) << m.rms_speed << "," << m.max_speed << ","
            << sys.cluster_sweeps << "," << sys.cluster_rounds << "," << int(solve.preconditioner_reused) << ","
            << sys.cluster_tops << "," << int(solve.structure_kept) << "\n";
  step_log_.flush();  // one whole row per write: a killed run leaves no torn row
  check_written(step_log_, dir_ / "steps.csv");
}

template <int D>
void RunOutput<D>::finish(const RunSummary& summary, const RunDescription& run, long long escaped_here,
                          long long repartitions, const Timers& timers, const ParticleSet<D>& ps, double t,
                          long long step) {
  write_snapshot(ps, t, step);
  if (root_) {
    std::vector<io::Dataset> sets;
    io::Dataset time{"time", probe_time_.size(), 1};
    time.doubles = probe_time_;
    sets.push_back(time);
    for (size_t k = 0; k < probes_.size(); ++k) {
      io::Dataset d{probes_[k].name, probe_time_.size(), 1};
      d.doubles = probe_values_[k];
      sets.push_back(d);
    }
    io::write_hdf5((dir_ / "probes.h5").string(), sets, t, step);
  }
  write_summary(summary, run, escaped_here, repartitions, timers, ps);
  step_log_.flush();
}

template <int D>
void RunOutput<D>::write_summary(const RunSummary& summary, const RunDescription& run, long long escaped_here,
                                 long long repartitions, const Timers& timers, const ParticleSet<D>& ps) const {
  // Collective part: the totals over the ranks and each rank's own share and timers.
  const long long escaped_all = global_sum(mpi_, escaped_here);
  const auto kind_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
  double fluid_here = 0.0;
  for (Index i = 0; i < ps.num_owned; ++i) fluid_here += kind_h(i) == kind_id(Kind::Fluid);
  const std::vector<double> owned_of = all_gather(mpi_, double(ps.num_owned));
  const std::vector<double> fluid_of = all_gather(mpi_, fluid_here);
  std::vector<std::vector<double>> seconds_of(Timers::N);
  for (int c = 0; c < Timers::N; ++c) seconds_of[c] = all_gather(mpi_, timers.total(Component(c)));
  if (!root_) return;
  std::ofstream os(dir_ / "summary.json");
  os << std::setprecision(8) << "{\n"
     << "  \"case\": \"" << json_escape(run.case_name) << "\",\n  \"dimension\": " << D << ",\n  \"scheme\": \""
     << run.scheme << "\",\n  \"linear_solver\": \"" << json_escape(run.linear_solver) << "\",\n  \"status\": \""
     << json_escape(summary.status) << "\",\n  \"escaped_particles\": " << escaped_all << ",\n  \"steps\": "
     << summary.steps << ",\n  \"end_time\": " << summary.end_time << ",\n  \"wall_seconds\": " << summary.wall_seconds
     << ",\n  \"particles\": {\"total\": " << summary.particles << ", \"fluid\": " << summary.fluid
     << ", \"wall\": " << summary.wall << ", \"dummy\": " << summary.dummy
     << "},\n  \"ppe_iterations\": {\"total\": " << summary.ppe_iterations << ", \"max\": "
     << summary.max_ppe_iterations << ", \"mean\": "
     << (summary.steps ? double(summary.ppe_iterations) / summary.steps : 0.0)
     << "},\n  \"neighbor_lists\": {\"builds\": " << summary.list_builds << ", \"reuses\": " << summary.list_reuses
     << ", \"second_passes\": " << summary.list_second_passes
     << "},\n  \"particle_steps_per_second\": " << summary.particle_steps_per_second << ",\n  \"seconds\": {";
  for (int c = 0; c < Timers::N; ++c)
    os << (c ? ", " : "") << "\"" << component_name(Component(c)) << "\": " << timers.total(Component(c));
  os << "},\n  \"threads\": " << ExecSpace::concurrency() << ",\n  \"execution_space\": \"" << ExecSpace::name()
     << "\",\n  \"ranks\": " << run.ranks << ",\n  \"repartitions\": " << repartitions << ",\n  \"per_rank\": [";
  // Rank 0's timers are the ones above and in steps.csv; each rank's, with the particles it owns at the end:
  for (int r = 0; r < run.ranks; ++r) {
    os << (r ? ",\n    " : "\n    ") << "{\"rank\": " << r << ", \"owned_particles\": " << (long long)owned_of[r]
       << ", \"owned_fluid\": " << (long long)fluid_of[r] << ", \"seconds\": {";
    for (int c = 0; c < Timers::N; ++c)
      os << (c ? ", " : "") << "\"" << component_name(Component(c)) << "\": " << seconds_of[c][r];
    os << "}}";
  }
  os << "\n  ]\n}\n";
}

template FluidMotion fluid_motion<2>(const ParticleSet<2>&, MPI_Comm);
template FluidMotion fluid_motion<3>(const ParticleSet<3>&, MPI_Comm);
template class RunOutput<2>;
template class RunOutput<3>;

}  // namespace mpsflow
