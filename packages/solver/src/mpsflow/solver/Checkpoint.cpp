#include "mpsflow/solver/Checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <stdexcept>

#include "mpsflow/io/Hdf5.hpp"
#include "mpsflow/solver/ParticleDatasets.hpp"

namespace mpsflow {

namespace fs = std::filesystem;

namespace {
constexpr const char* kFormat = "mpsflow checkpoint 1";

/// fsync of a file or a directory: the data (or the rename) reaches the disk, not only the page cache.
void sync_path(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

/// The test-only fault hook: MPSFLOW_TEST_FAULT = NAME or NAME:K (the K-th checkpoint of this process).
bool fault_requested(const char* name) {
  static int count[2] = {0, 0};
  const char* env = std::getenv("MPSFLOW_TEST_FAULT");
  if (!env) return false;
  const std::string spec(env), want(name);
  if (spec.compare(0, want.size(), want) != 0) return false;
  int k = 1;
  if (spec.size() > want.size() && spec[want.size()] == ':') k = std::atoi(spec.c_str() + want.size() + 1);
  const int slot = want == "checkpoint-torn" ? 1 : 0;
  return ++count[slot] == k;
}

[[noreturn]] void die_for_test(const char* what, const fs::path& tmp) {
  std::fprintf(stderr, "mpsflow: MPSFLOW_TEST_FAULT=%s: killing the process with %s on disk\n", what, tmp.c_str());
  std::fflush(stderr);
  std::raise(SIGKILL);
  std::abort();
}

/// Keeps the newest `keep` checkpoints of `dir` and removes leftover temporary files.
void prune(const fs::path& dir, int keep) {
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("checkpoint-", 0) != 0) continue;
    if (e.path().extension() == ".tmp") {
      std::error_code ec;
      fs::remove(e.path(), ec);
    } else if (e.path().extension() == ".h5") {
      found.push_back(e.path());
    }
  }
  std::sort(found.begin(), found.end());  // zero-padded steps: name order is step order
  for (size_t k = 0; k + size_t(keep) < found.size(); ++k) {
    std::error_code ec;
    fs::remove(found[k], ec);
  }
}
}  // namespace

fs::path checkpoint_path(const fs::path& run_dir, long long step) {
  char name[64];
  std::snprintf(name, sizeof(name), "checkpoint-%010lld.h5", step);
  return run_dir / "checkpoints" / name;
}

fs::path checkpoint_run_directory(const std::string& file) {
  const fs::path p = fs::absolute(file).lexically_normal();
  const fs::path dir = p.parent_path();
  return dir.filename() == "checkpoints" ? dir.parent_path() : dir;
}

std::string resolve_checkpoint(const std::string& path) {
  if (!fs::is_directory(path)) return path;
  fs::path dir = path;
  if (fs::is_directory(dir / "checkpoints")) dir /= "checkpoints";
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("checkpoint-", 0) == 0 && e.path().extension() == ".h5") found.push_back(e.path());
  }
  if (found.empty()) throw std::runtime_error(path + ": no checkpoint-*.h5 in " + dir.string());
  std::sort(found.begin(), found.end());
  return found.back().string();
}

std::string checkpoint_parameters(const std::string& file) {
  std::string format;
  try {
    format = io::read_hdf5_string_attribute(file, "format");
  } catch (const std::exception& e) {
    throw std::runtime_error(file + " is not an mpsflow checkpoint (" + e.what() + ")");
  }
  if (format != kFormat)
    throw std::runtime_error(file + " is a \"" + format + "\" file, not an \"" + kFormat + "\"");
  return io::read_hdf5_string_attribute(file, "parameters");
}

template <int D>
fs::path write_checkpoint(const fs::path& run_dir, const ParticleSet<D>& ps, const RunState& s, MPI_Comm mpi,
                          int keep) {
  int rank = 0, size = 1;
  MPI_Comm_rank(mpi, &rank);
  MPI_Comm_size(mpi, &size);
  const fs::path dir = run_dir / "checkpoints";
  if (rank == 0) fs::create_directories(dir);
  MPI_Barrier(mpi);
  const fs::path file = checkpoint_path(run_dir, s.step);
  const fs::path tmp = file.string() + ".tmp";

  const size_t n = ps.num_owned;
  std::vector<io::Dataset> sets = owned_particle_datasets(ps, D);
  // One row per rank: how many particles it owned (a restart on as many ranks gives them back), its escaped
  // count and its timer totals.
  io::Dataset rows{"rank_rows", 1}, escaped{"rank_escaped", 1}, timers{"rank_timers", 1, Timers::N};
  rows.ints = {(long long)n};
  escaped.ints = {s.escaped};
  timers.doubles.assign(s.timer_totals.begin(), s.timer_totals.end());
  // Rank 0's histories (the other ranks add no rows).
  const bool root = rank == 0;
  const size_t nsnap = root ? s.snapshot_times.size() : 0, nsample = root ? s.probe_time.size() : 0;
  const size_t nprobe = s.probe_values.size();
  io::Dataset snap_t{"snapshot_times", nsnap}, snap_n{"snapshot_particles", nsnap}, probe_t{"probe_time", nsample};
  if (root) {
    snap_t.doubles = s.snapshot_times;
    snap_n.ints.assign(s.snapshot_particles.begin(), s.snapshot_particles.end());
    probe_t.doubles = s.probe_time;
  }
  sets.insert(sets.end(), {rows, escaped, timers, snap_t, snap_n, probe_t});
  if (nprobe > 0) {
    io::Dataset pv{"probe_values", nsample, nprobe};
    for (size_t j = 0; j < nsample; ++j)
      for (size_t k = 0; k < nprobe; ++k) pv.doubles.push_back(s.probe_values[k][j]);
    sets.push_back(pv);
  }
  io::Attributes a;
  a.strings = {{"format", kFormat}, {"parameters", s.parameters_xml}};
  a.ints = {{"dimension", D},
            {"ranks", size},
            {"repartitions", s.repartitions},
            {"ppe_iterations", s.ppe_iterations},
            {"max_ppe_iterations", s.max_ppe_iterations},
            {"particles", s.particles},
            {"fluid", s.fluid},
            {"wall", s.wall},
            {"dummy", s.dummy},
            {"probes", (long long)nprobe}};
  a.reals = {{"next_snapshot", s.next_snapshot}, {"next_checkpoint", s.next_checkpoint},
             {"wall_seconds", s.wall_seconds}};
  io::write_hdf5_collective(tmp.string(), mpi, sets, s.t, s.step, a);
  MPI_Barrier(mpi);
  if (root) {
    if (fault_requested("checkpoint-torn")) {  // as if killed in the middle of the write
      fs::resize_file(tmp, fs::file_size(tmp) / 2);
      die_for_test("checkpoint-torn", tmp);
    }
    sync_path(tmp);
    if (fault_requested("checkpoint-before-rename")) die_for_test("checkpoint-before-rename", tmp);
    fs::rename(tmp, file);
    sync_path(dir);
    prune(dir, keep);
  }
  MPI_Barrier(mpi);
  return file;
}

template <int D>
ParticleSet<D> read_checkpoint(const std::string& file, MPI_Comm mpi, RunState& s) {
  checkpoint_parameters(file);  // the format check
  const long long dim = io::read_hdf5_int_attribute(file, "dimension");
  if (dim != D)
    throw std::runtime_error(file + " holds a " + std::to_string(dim) + "D run, not a " + std::to_string(D) + "D one");
  int rank = 0, size = 1;
  MPI_Comm_rank(mpi, &rank);
  MPI_Comm_size(mpi, &size);
  const std::vector<long long> rows = io::read_hdf5_int_rows(file, "rank_rows");
  const int written_on = int(rows.size());
  long long total = 0, first = 0, count = 0;
  for (int r = 0; r < written_on; ++r) {
    if (r < rank) first += rows[r];
    total += rows[r];
  }
  if (written_on == size) {
    count = rows[rank];
  } else {  // an even share by file order; the caller repartitions
    first = total * rank / size;
    count = total * (rank + 1) / size - first;
  }
  size_t cols = 0;
  const auto x = io::read_hdf5_rows(file, "position", first, count, &cols);
  if (cols != size_t(D)) throw std::runtime_error(file + ": positions have " + std::to_string(cols) + " columns");
  const auto u = io::read_hdf5_rows(file, "velocity", first, count);
  const auto p = io::read_hdf5_rows(file, "pressure", first, count);
  const auto n = io::read_hdf5_rows(file, "number_density", first, count);
  const auto kind = io::read_hdf5_int_rows(file, "kind", first, count);
  const auto id = io::read_hdf5_int_rows(file, "id", first, count);
  ParticleSet<D> ps{Index(count)};
  auto hx = Kokkos::create_mirror_view(ps.x);
  auto hu = Kokkos::create_mirror_view(ps.u);
  auto hp = Kokkos::create_mirror_view(ps.p);
  auto hn = Kokkos::create_mirror_view(ps.n);
  auto hk = Kokkos::create_mirror_view(ps.kind);
  auto hid = Kokkos::create_mirror_view(ps.id);
  for (long long i = 0; i < count; ++i) {
    for (int k = 0; k < D; ++k) {
      hx(i, k) = x[D * i + k];
      hu(i, k) = u[D * i + k];
    }
    hp(i) = p[i];
    hn(i) = n[i];
    hk(i) = int(kind[i]);
    hid(i) = id[i];
  }
  Kokkos::deep_copy(ps.x, hx);
  Kokkos::deep_copy(ps.u, hu);
  Kokkos::deep_copy(ps.p, hp);
  Kokkos::deep_copy(ps.n, hn);
  Kokkos::deep_copy(ps.kind, hk);
  Kokkos::deep_copy(ps.id, hid);

  s.t = io::read_hdf5_real_attribute(file, "time");
  s.step = io::read_hdf5_int_attribute(file, "step");
  s.next_snapshot = io::read_hdf5_real_attribute(file, "next_snapshot");
  s.next_checkpoint = io::read_hdf5_real_attribute(file, "next_checkpoint");
  s.wall_seconds = io::read_hdf5_real_attribute(file, "wall_seconds");
  s.repartitions = io::read_hdf5_int_attribute(file, "repartitions");
  s.ppe_iterations = io::read_hdf5_int_attribute(file, "ppe_iterations");
  s.max_ppe_iterations = int(io::read_hdf5_int_attribute(file, "max_ppe_iterations"));
  s.particles = io::read_hdf5_int_attribute(file, "particles");
  s.fluid = io::read_hdf5_int_attribute(file, "fluid");
  s.wall = io::read_hdf5_int_attribute(file, "wall");
  s.dummy = io::read_hdf5_int_attribute(file, "dummy");
  s.parameters_xml = io::read_hdf5_string_attribute(file, "parameters");
  // Escaped counts and timers per rank where the ranks are the same; otherwise rank 0 carries the totals.
  const std::vector<long long> esc = io::read_hdf5_int_rows(file, "rank_escaped");
  s.escaped = 0;
  if (written_on == size) s.escaped = esc[rank];
  else if (rank == 0) for (long long e : esc) s.escaped += e;
  s.timer_totals.fill(0.0);
  if (rank < written_on) {
    const auto tm = io::read_hdf5_rows(file, "rank_timers", rank, 1);
    std::copy(tm.begin(), tm.begin() + Timers::N, s.timer_totals.begin());
  }
  s.snapshot_times.clear();
  s.snapshot_particles.clear();
  s.probe_time.clear();
  const long long nprobe = io::read_hdf5_int_attribute(file, "probes");
  s.probe_values.assign(size_t(nprobe), {});
  if (rank == 0) {
    s.snapshot_times = io::read_hdf5_rows(file, "snapshot_times");
    for (long long v : io::read_hdf5_int_rows(file, "snapshot_particles")) s.snapshot_particles.push_back(size_t(v));
    s.probe_time = io::read_hdf5_rows(file, "probe_time");
    if (nprobe > 0) {
      const auto pv = io::read_hdf5_rows(file, "probe_values");
      for (size_t j = 0; j < s.probe_time.size(); ++j)
        for (long long k = 0; k < nprobe; ++k) s.probe_values[k].push_back(pv[j * nprobe + k]);
    }
  }
  return ps;
}

template fs::path write_checkpoint<2>(const fs::path&, const ParticleSet<2>&, const RunState&, MPI_Comm, int);
template fs::path write_checkpoint<3>(const fs::path&, const ParticleSet<3>&, const RunState&, MPI_Comm, int);
template ParticleSet<2> read_checkpoint<2>(const std::string&, MPI_Comm, RunState&);
template ParticleSet<3> read_checkpoint<3>(const std::string&, MPI_Comm, RunState&);

}  // namespace mpsflow
