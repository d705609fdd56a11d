#include "mpsflow/solver/Simulation.hpp"

#include <Teuchos_XMLParameterListHelpers.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "mpsflow/io/Hdf5.hpp"
#include "mpsflow/neighbor/NeighborList.hpp"
#include "mpsflow/operators/Operators.hpp"
#include "mpsflow/parallel/Collective.hpp"
#include "mpsflow/parallel/Decomposition.hpp"
#include "mpsflow/pressure/LinearSolver.hpp"
#include "mpsflow/pressure/PressurePoisson.hpp"
#include "mpsflow/scene/Scene.hpp"
#include "mpsflow/solver/Probes.hpp"
#include "mpsflow/solver/Timers.hpp"

namespace mpsflow {

namespace fs = std::filesystem;
using Teuchos::ParameterList;
using Teuchos::RCP;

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

/// An error every rank raises at the same point of the same step (a global check failed): the run ends
/// collectively, with everything written. Any other exception on one rank of several cannot be written out
/// without the others, which wait in a collective call: that rank aborts the job (run()).
struct CollectiveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void request_stop(int sig) { g_stop_signal = sig; }

/// The particles whose id is rank modulo nranks: a first, even share of a lattice every rank built.
template <int D>
ParticleSet<D> every_nth(const ParticleSet<D>& all, int rank, int nranks) {
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.x);
  auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.u);
  auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.kind);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.id);
  std::vector<Index> mine;
  for (Index i = 0; i < all.size(); ++i)
    if (id(i) % nranks == rank) mine.push_back(i);
  ParticleSet<D> out(Index(mine.size()));
  auto ox = Kokkos::create_mirror_view(out.x);
  auto ou = Kokkos::create_mirror_view(out.u);
  auto ok = Kokkos::create_mirror_view(out.kind);
  auto oi = Kokkos::create_mirror_view(out.id);
  for (size_t s = 0; s < mine.size(); ++s) {
    for (int k = 0; k < D; ++k) {
      ox(s, k) = x(mine[s], k);
      ou(s, k) = u(mine[s], k);
    }
    ok(s) = kind(mine[s]);
    oi(s) = id(mine[s]);
  }
  Kokkos::deep_copy(out.x, ox);
  Kokkos::deep_copy(out.u, ou);
  Kokkos::deep_copy(out.kind, ok);
  Kokkos::deep_copy(out.id, oi);
  return out;
}

std::string fmt(double v, int prec = 6) {
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}
}  // namespace

template <int D>
struct Simulation<D>::Impl {
  RCP<ParameterList> params;
  std::string case_name;
  double rho = 1000.0;
  SceneDescription scene;
  Gravity gravity;
  Scheme scheme;
  std::unique_ptr<Operators<D>> ops;
  std::unique_ptr<LinearSolver> linear_solver;
  NeighborSearch<D> search;
  ParticleSet<D> ps;
  std::vector<ProbeDefinition> probes;

  // time
  bool courant = false;
  double dt_fixed = 1e-3, courant_number = 0.2, dt_max = 1e-3, dt_min = 0.0, end_time = 0.3;
  long long max_steps = -1;
  int reorder_interval = 1;
  bool skip_idle_solids = true;
  // output
  fs::path out_dir;
  double snapshot_interval = 0.05, progress_interval = 5.0;
  std::unique_ptr<io::XdmfIndex> xdmf;
  std::ofstream step_log, probe_csv;
  std::vector<double> probe_time;
  std::vector<std::vector<double>> probe_values;
  int snapshot_count = 0;

  // MPI: one rank, or a domain decomposition with ghosts (packages/parallel)
  MPI_Comm mpi = MPI_COMM_SELF;
  int rank = 0, nranks = 1;
  bool root = true;  ///< rank 0 writes the logs, the summary and the console
  std::unique_ptr<Decomposition<D>> dec;
  double repartition_imbalance = 1.1;
  long long repartitions = 0, migrated = 0;

  Timers timers;
  RunSummary summary;
  double t = 0.0;
  long long step = 0;

  // work views
  View<double* [D]> grad;
  View<double*> rhs;
  LinearSolver::Result last_solve;
  PressureSystem last_system;

  void setup(RCP<const Teuchos::Comm<int>> comm);
  void distribute(bool reorder);
  void refresh_motion();
  void refresh(const View<double*>& v) const;
  void write_parameters() const;
  double choose_dt() const;
  void advance(double dt);
  void check_state() const;
  void remove_escaped();
  long long escaped = 0;
  void sample_probes();
  void write_snapshot();
  void log_step(double dt, double wall);
  struct FluidMotion {
    long long count = 0;
    double rms_speed = 0.0, max_speed = 0.0;
  };
  FluidMotion fluid_motion() const;
  void write_summary() const;
  void write_probe_hdf5() const;
};

template <int D>
void Simulation<D>::Impl::setup(RCP<const Teuchos::Comm<int>> comm) {
  mpi = raw_mpi_comm(comm);
  rank = comm->getRank();
  nranks = comm->getSize();
  root = rank == 0;
  case_name = params->get<std::string>("Case Name");
  rho = params->sublist("Fluid").get<double>("Density");
  ParameterList& scene_list = params->sublist("Scene");
  scene = SceneDescription::from_parameters(scene_list, D);
  gravity = Gravity::from_parameters(scene_list.sublist("Gravity"));
  scheme = Scheme::from_parameters(params->sublist("Scheme"), scene.d0);
  ops = std::make_unique<Operators<D>>(scheme, scene.d0);
  if (nranks > 1)
    ops->set_parallel([this](double v) { return global_min(mpi, v); }, [this](const View<double*>& v) { refresh(v); });
  linear_solver = std::make_unique<LinearSolver>(comm, params->sublist("Linear Solver"));

  const ParameterList& time = params->sublist("Time");
  courant = time.get<std::string>("Control") == "courant";
  dt_fixed = time.get<double>("Time Step");
  courant_number = time.get<double>("Courant Number");
  dt_max = time.get<double>("Maximum Time Step");
  dt_min = time.get<double>("Minimum Time Step");
  end_time = time.get<double>("End Time");
  max_steps = time.get<int>("Maximum Steps");
  reorder_interval = params->sublist("Neighbor Search").get<int>("Reorder Interval");
  skip_idle_solids = params->sublist("Neighbor Search").get<bool>("Skip Idle Solids");

  const ParameterList& out = params->sublist("Output");
  out_dir = out.get<std::string>("Directory");
  snapshot_interval = out.get<double>("Snapshot Interval");
  progress_interval = out.get<double>("Progress Interval");
  if (root) fs::create_directories(out_dir / "snapshots");
  MPI_Barrier(mpi);  // every rank writes snapshots into it
  probes = read_probes<D>(params->sublist("Probes"), scene.d0, scene.tank_lo[D - 1],
                          scene.tank_lo[D - 1] + scene.tank_size[D - 1]);

  const HostParticles host = build_particles(scene, D, scheme.max_radius());
  ps = to_particle_set<D>(host);
  if (nranks > 1) {
    // Every rank builds the same lattice and keeps every nranks-th particle; Zoltan2 then cuts space and the
    // particles move to the ranks that own their boxes.
    const ParameterList& par = params->sublist("Parallel");
    DecompositionSettings ds;
    ds.fluid_weight = par.get<double>("Fluid Weight");
    ds.solid_weight = par.get<double>("Solid Weight");
    ds.zoltan_imbalance = par.get<double>("Cut Tolerance");
    repartition_imbalance = par.get<double>("Repartition Imbalance");
    dec = std::make_unique<Decomposition<D>>(comm, ds);
    ps = every_nth(ps, rank, nranks);
    dec->partition(ps);
  }
  summary.particles = host.size();
  summary.fluid = host.count(Kind::Fluid);
  summary.wall = host.count(Kind::Wall);
  summary.dummy = host.count(Kind::Dummy);
  summary.output_directory = out_dir.string();

  const Index n = ps.size();
  grad = View<double* [D]>("mpsflow::Simulation::grad", n);
  rhs = View<double*>("mpsflow::Simulation::rhs", n);

  probe_values.resize(probes.size());  // every rank samples (collectively); rank 0 writes
  if (!root) return;  // rank 0 alone writes the index, the logs and the console
  xdmf = std::make_unique<io::XdmfIndex>((out_dir / "particles.xdmf").string());
  step_log.open(out_dir / "steps.csv");
  step_log << "step,time,dt,ppe_iterations,ppe_residual,ppe_converged,unknowns,dirichlet,pinned_clusters,"
              "t_neighbor,t_operators,t_assembly,t_preconditioner,t_solve,t_output,t_step,fluid,rms_speed,max_speed\n";
  probe_csv.open(out_dir / "probes.csv");
  probe_csv << "time";
  for (const auto& p : probes) probe_csv << "," << p.name;
  probe_csv << "\n";
  write_parameters();

  std::cout << "mpsflow: case \"" << case_name << "\", " << D << "D, scheme " << scheme.name() << ", d0 = "
            << scene.d0 << " m\n"
            << "  particles: " << summary.particles << " (fluid " << summary.fluid << ", wall " << summary.wall
            << ", dummy " << summary.dummy << ")\n"
            << "  n0 = " << ops->constants().n0_number_density << ", lambda0 = " << ops->constants().lambda0_laplacian
            << " m^2, PPE solver: " << linear_solver->description() << "\n"
            << "  Kokkos execution space: " << ExecSpace::name() << " with " << ExecSpace::concurrency()
            << " threads" << (nranks > 1 ? " on each of " + std::to_string(nranks) + " MPI ranks" : std::string())
            << "\n  output: " << out_dir.string() << "\n";
}

namespace {
/// The values of a list without its validators (XML writers do not know the enum validators).
ParameterList values_only(const ParameterList& in) {
  ParameterList out(in.name());
  for (auto it = in.begin(); it != in.end(); ++it) {
    const std::string& name = in.name(it);
    const Teuchos::ParameterEntry& e = in.entry(it);
    if (e.isList())
      out.set(name, values_only(Teuchos::getValue<ParameterList>(e)));
    else
      out.setEntry(name, Teuchos::ParameterEntry(e.getAny(false), e.isDefault(), false, e.docString()));
  }
  return out;
}
}  // namespace

template <int D>
void Simulation<D>::Impl::write_parameters() const {
  Teuchos::writeParameterListToXmlFile(values_only(*params), (out_dir / "parameters.xml").string());
}

template <int D>
double Simulation<D>::Impl::choose_dt() const {
  if (!courant) return dt_fixed;
  const long long step_ = step;
  const auto u = ps.u;
  const auto kind = ps.kind;
  const auto nd = ps.n;
  double umax2 = 0.0;
  // A fluid particle with no neighbour at the last step (n = 0: a lone droplet in flight) interacts with
  // nothing and does not limit dt; it would otherwise hold the whole flow to its ballistic speed.
  Kokkos::parallel_reduce(
      "mpsflow::Simulation::max_speed", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, double& m) {
        if (kind(i) != kind_id(Kind::Fluid) || (step_ > 0 && nd(i) == 0.0)) return;
        double s = 0.0;
        for (int k = 0; k < D; ++k) s += u(i, k) * u(i, k);
        m = s > m ? s : m;
      },
      Kokkos::Max<double>(umax2));
  umax2 = global_max(mpi, umax2);
  double dt = dt_max;
  if (umax2 > 0.0) dt = std::min(dt, courant_number * scene.d0 / std::sqrt(umax2));
  if (scheme.viscosity && scheme.nu > 0.0) dt = std::min(dt, 0.2 * scene.d0 * scene.d0 / scheme.nu);
  if (dt < dt_min)
    throw CollectiveError("blow-up at step " + std::to_string(step) + " (t = " + fmt(t) + " s): the Courant time step " +
                             fmt(dt, 3) + " s fell below Time/Minimum Time Step = " + fmt(dt_min, 3) +
                             " s (max fluid speed " + fmt(std::sqrt(umax2), 3) + " m/s)");
  return dt;
}

/// Several ranks: particles that left their rank's box move to its owner, space is cut anew when the load
/// is out of balance, the owned particles are reordered by cell (every Reorder Interval steps), then every
/// rank takes ghost copies of the particles within the largest kernel radius of its box: exactly the
/// particles any owned particle can interact with at these positions. One rank: the reordering alone.
template <int D>
void Simulation<D>::Impl::distribute(bool reorder) {
  if (dec) {
    migrated += dec->migrate(ps);
    if (dec->imbalance(ps) > repartition_imbalance) {
      migrated += dec->partition(ps);
      ++repartitions;
    }
  }
  if (reorder) search.sort_by_cell(ps, scheme.max_radius());
  if (dec) dec->build_ghosts(ps, scheme.max_radius());
  const Index n = ps.size();
  if (grad.extent(0) != size_t(n)) grad = View<double* [D]>("mpsflow::Simulation::grad", n);
  if (rhs.extent(0) != size_t(n)) rhs = View<double*>("mpsflow::Simulation::rhs", n);
}

/// The ghosts' positions and velocities from their owners (after an owned update that a pair kernel reads).
template <int D>
void Simulation<D>::Impl::refresh_motion() {
  if (!dec) return;
  dec->refresh(ps.x, ps.num_owned);
  dec->refresh(ps.u, ps.num_owned);
}

template <int D>
void Simulation<D>::Impl::refresh(const View<double*>& v) const {
  if (dec) dec->refresh(v, ps.num_owned);
}

template <int D>
void Simulation<D>::Impl::advance(double dt) {
  const double t_next = t + dt;
  const double gf = gravity.factor(t_next);  // the pressure of this step balances g(t^{n+1})
  double g[D];
  for (int k = 0; k < D; ++k) g[k] = gravity.g[k] * gf;

  // 1. explicit part, fluid only: u* = u + dt (g + nu lap u), r* = r + dt u*
  timers.mark();
  View<double* [D]> acc;  // viscous acceleration: only allocated and computed when the case enables it
  const bool viscous = scheme.viscosity;
  if (viscous) {
    distribute(true);  // the lists below are built at r^n: reorder for them whatever the interval
    acc = View<double* [D]>("mpsflow::Simulation::acc", ps.size());  // sorted order
    const NeighborList nl = search.build(ps, scheme.max_radius(), skip_idle_solids);
    timers.charge(Component::Neighbor);
    ops->add_viscous_acceleration(ps, nl, acc);
  }
  {
    auto x = ps.x;
    auto u = ps.u;
    const auto kind = ps.kind;
    Kokkos::parallel_for("mpsflow::Simulation::explicit", RangePolicy(0, ps.num_owned), KOKKOS_LAMBDA(const int i) {
      if (kind(i) != kind_id(Kind::Fluid)) return;
      for (int k = 0; k < D; ++k) {
        u(i, k) += dt * (g[k] + (viscous ? acc(i, k) : 0.0));
        x(i, k) += dt * u(i, k);
      }
    });
  }
  timers.charge(Component::Operators);

  // 2. particles to their ranks and ghosts at r*; neighbours, n*, free surface
  distribute(step % reorder_interval == 0);
  const Index n = ps.size();
  const NeighborList nl = search.build(ps, scheme.max_radius(), skip_idle_solids);
  timers.charge(Component::Neighbor);
  ops->number_density(ps, nl, ps.n);
  refresh(ps.n);  // a ghost's own neighbours reach beyond the halo: its owner's value
  const auto& c = ops->constants();
  View<int*> role =  // a ghost's role from its owner's n*: its owner's role
      PressurePoisson<D>::classify(ps, ps.n, scheme.beta * c.n0_number_density, scheme.walls_in_ppe);

  // 3. source: b = -s with A = -L
  {
    const auto nd = ps.n;
    if (scheme.source == SourceModel::HS) {
      ops->hs_source(ps, ps.u, nl, rho, dt, !scheme.walls_in_ppe, rhs);
      if (scheme.ecs) ops->add_error_compensating_source(ps.n, rho, dt, rhs);
      if (scheme.density_relaxation > 0.0) {
        const double relax = scheme.density_relaxation * rho / (dt * dt);
        const double n0 = c.n0_number_density;
        auto b = rhs;
        Kokkos::parallel_for("mpsflow::Simulation::source_relaxation", RangePolicy(0, n),
                             KOKKOS_LAMBDA(const int i) { b(i) += relax * (nd(i) - n0) / n0; });
      }
    } else {
      const double scale = rho / (dt * dt);
      const double n0 = c.n0_number_density;
      auto b = rhs;
      Kokkos::parallel_for("mpsflow::Simulation::source_standard", RangePolicy(0, n),
                           KOKKOS_LAMBDA(const int i) { b(i) = scale * (nd(i) - n0) / n0; });
    }
  }
  timers.charge(Component::Operators);

  // 4. PPE
  const LaplacianCoefficient a_of = ops->laplacian_coefficient();
  int sweeps = 0;
  int pinned = 0;
  View<double*> row_gid;
  long long row_offset = 0;
  // A cluster split over two ranks is one cluster, pinned at its lowest id on 1 rank as on N.
  pinned = PressurePoisson<D>::pin_isolated_clusters_across_ranks(
      ps, nl, a_of, role, mpi, [&](const View<double*>& v) { refresh(v); }, &sweeps);
  if (dec) {
    dec->refresh(role, ps.num_owned);  // the pinned particle's ghosts are Dirichlet too
    row_offset = PressurePoisson<D>::number_rows_across_ranks(
        ps, role, mpi, [&](const View<double*>& v) { refresh(v); }, row_gid);
  }
  PressureSystem sys = PressurePoisson<D>::assemble(ps, nl, a_of, role, rhs, row_gid, row_offset);
  sys.pinned_clusters = pinned;
  sys.cluster_sweeps = sweeps;
  timers.charge(Component::Assembly);
  last_solve = linear_solver->solve(sys.A, sys.b, sys.x);
  timers.add(Component::Assembly, last_solve.matrix_seconds);
  timers.add(Component::Preconditioner, last_solve.preconditioner_seconds);
  timers.add(Component::Solve, last_solve.solve_seconds);
  timers.mark();
  PressurePoisson<D>::scatter(sys, ps.p);
  refresh(ps.p);
  last_system = sys;
  if (!last_solve.converged) {
    std::ostringstream os;
    os << "PPE did not converge at step " << step + 1 << " (t = " << t_next << " s): " << last_solve.iterations
       << " iterations, relative residual " << last_solve.relative_residual << " (" << linear_solver->description()
       << ")";
    if (!last_solve.message.empty()) os << "; " << last_solve.message;
    if (linear_solver->stop_on_failure())  // the solve is global: every rank stops here
      throw CollectiveError(os.str() + "; set \"Linear Solver/On Failure\" = continue to go on");
    if (root) std::cerr << "warning: " << os.str() << "\n";
  }

  // 5. correction, fluid only: u = u* - dt/rho grad p, r = r* + dt (u - u*)
  ops->extrapolate_solid_pressure(ps, nl, g, rho,
                                  scheme.walls_in_ppe ? (1 << kind_id(Kind::Dummy)) : (kAllKinds & ~kFluidOnly));
  refresh(ps.p);  // the ghost solids' extrapolated pressures, from their owners' fluid
  ops->gradient(ps, ps.p, nl, kAllKinds, kFluidOnly, grad);
  {
    auto x = ps.x;
    auto u = ps.u;
    const auto kind = ps.kind;
    const auto gr = grad;
    const double s = dt / rho;
    Kokkos::parallel_for("mpsflow::Simulation::correct", RangePolicy(0, ps.num_owned), KOKKOS_LAMBDA(const int i) {
      if (kind(i) != kind_id(Kind::Fluid)) return;
      for (int k = 0; k < D; ++k) {
        const double du = -s * gr(i, k);
        u(i, k) += du;
        x(i, k) += dt * du;
      }
    });
  }
  // The pair kernels below read their neighbours' positions and velocities as the previous kernel left them.
  if (scheme.collision) {
    refresh_motion();
    ops->collide(ps, nl, scheme.collision_distance, scheme.collision_wall_distance, scheme.restitution, dt);
  }
  if (scheme.stabilization) {
    refresh_motion();
    ops->stabilize(ps, nl, scheme.stabilization_distance, dt);
  }
  if (scheme.shifting) {
    refresh_motion();
    ops->shift(ps, nl, scheme.shifting_coefficient, scheme.shifting_max, dt, scheme.beta * c.n0_number_density);
  }
  timers.charge(Component::Operators);
  t = t_next;
  ++step;
}

/// A fluid particle above the rim of an open tank and outside its footprint has splashed out: it leaves
/// the simulation (counted in the summary as "escaped").
template <int D>
void Simulation<D>::Impl::remove_escaped() {
  if (!scene.open_top) return;
  const auto x = ps.x;
  const auto kind = ps.kind;
  double lo[D], hi[D];
  for (int k = 0; k < D; ++k) {
    lo[k] = scene.tank_lo[k];
    hi[k] = scene.tank_lo[k] + scene.tank_size[k];
  }
  ps.num_ghost = 0;  // the step is over: ghosts are rebuilt at the next one, and only owned particles leave
  View<int*> drop("mpsflow::Simulation::escaped", ps.size());
  int count = 0;
  Kokkos::parallel_reduce(
      "mpsflow::Simulation::escaped", RangePolicy(0, ps.size()),
      KOKKOS_LAMBDA(const int i, int& c) {
        if (kind(i) != kind_id(Kind::Fluid) || x(i, D - 1) <= hi[D - 1]) return;
        bool outside = false;
        for (int k = 0; k < D - 1; ++k) outside = outside || x(i, k) < lo[k] || x(i, k) > hi[k];
        if (outside) {
          drop(i) = 1;
          ++c;
        }
      },
      count);
  if (count == 0) return;
  escaped += NeighborSearch<D>::remove(ps, drop);  // this rank's; the summary sums over the ranks
}

template <int D>
void Simulation<D>::Impl::check_state() const {
  const auto x = ps.x;
  const auto u = ps.u;
  const auto p = ps.p;
  const auto kind = ps.kind;
  const auto id = ps.id;
  double lo[D], hi[D];
  for (int k = 0; k < D; ++k) {
    lo[k] = scene.tank_lo[k] - scene.d0;
    hi[k] = scene.tank_lo[k] + scene.tank_size[k] + scene.d0;
  }
  const bool open_top = scene.open_top;
  const double rim = scene.tank_lo[D - 1] + scene.tank_size[D - 1];
  long long bad = -1;
  Kokkos::parallel_reduce(
      "mpsflow::Simulation::check", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, long long& b) {
        bool ok = Kokkos::Experimental::isfinite(p(i));
        for (int k = 0; k < D; ++k) ok = ok && Kokkos::Experimental::isfinite(x(i, k)) && Kokkos::Experimental::isfinite(u(i, k));
        // A fluid particle more than d0 beyond a wall has gone through it; above the rim of an open tank
        // it may fly anywhere (remove_escaped drops it once outside the footprint).
        const bool above_rim = open_top && x(i, D - 1) > rim;
        if (kind(i) == kind_id(Kind::Fluid) && !above_rim)
          for (int k = 0; k < D; ++k) ok = ok && x(i, k) >= lo[k] && x(i, k) <= hi[k];
        if (!ok && (b < 0 || i < b)) b = i;
      },
      Kokkos::Min<long long>(bad));
  std::string problem;
  if (bad >= 0 && bad < ps.num_owned) {
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
    auto hid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
    std::ostringstream os;
    os << "blow-up at step " << step << " (t = " << t << " s): particle id " << hid(bad) << " at (";
    for (int k = 0; k < D; ++k) os << (k ? ", " : "") << hx(bad, k);
    os << ") with p = " << hp(bad) << " is non-finite or has left the tank through a wall";
    problem = os.str();
  }
  problem = first_error(mpi, problem);
  if (!problem.empty()) throw CollectiveError(problem);
}

template <int D>
void Simulation<D>::Impl::sample_probes() {
  probe_time.push_back(t);
  for (size_t k = 0; k < probes.size(); ++k) probe_values[k].push_back(sample_probe<D>(ps, probes[k], mpi));
  if (!root) return;
  probe_csv << std::setprecision(8) << t;
  for (size_t k = 0; k < probes.size(); ++k) probe_csv << "," << std::setprecision(10) << probe_values[k].back();
  probe_csv << "\n";
  probe_csv.flush();
}

template <int D>
void Simulation<D>::Impl::write_snapshot() {
  const size_t n = ps.num_owned;  // every rank its own particles, in one file (ids say which is which)
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
  auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
  auto hn = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.n);
  auto hk = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
  auto hid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  io::Dataset pos{"position", n, 3}, vel{"velocity", n, 3}, pr{"pressure", n, 1}, nd{"number_density", n, 1},
      kind{"kind", n, 1}, id{"id", n, 1};
  pos.doubles.assign(3 * n, 0.0);
  vel.doubles.assign(3 * n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) {
      pos.doubles[3 * i + k] = hx(i, k);
      vel.doubles[3 * i + k] = hu(i, k);
    }
    pr.doubles.push_back(hp(i));
    nd.doubles.push_back(hn(i));
    kind.ints.push_back(hk(i));
    id.ints.push_back(hid(i));
  }
  char name[64];
  std::snprintf(name, sizeof(name), "snapshots/particles_%05d.h5", snapshot_count++);
  io::write_hdf5_collective((out_dir / name).string(), mpi, {pos, vel, pr, nd, kind, id}, t, step);
  const long long total = global_sum(mpi, (long long)n);
  if (root) xdmf->add(t, name, size_t(total));
}

template <int D>
void Simulation<D>::Impl::log_step(double dt, double wall) {
  const FluidMotion m = fluid_motion();  // collective
  const long long unknowns = global_sum(mpi, (long long)last_system.num_unknowns);
  const long long dirichlet = global_sum(mpi, (long long)last_system.num_dirichlet);
  if (!root) return;
  step_log << step << "," << std::setprecision(8) << t << "," << dt << "," << last_solve.iterations << ","
           << std::setprecision(4) << last_solve.relative_residual << "," << int(last_solve.converged) << ","
           << unknowns << "," << dirichlet << "," << last_system.pinned_clusters;
  for (int c = 0; c < Timers::N; ++c) step_log << "," << std::setprecision(4) << timers.step(Component(c));
  step_log << "," << wall << "," << m.count << "," << std::setprecision(6) << m.rms_speed << "," << m.max_speed << "\n";
}

/// RMS and largest speed of the fluid particles, and their count: how still a fluid at rest stays, step by step.
template <int D>
typename Simulation<D>::Impl::FluidMotion Simulation<D>::Impl::fluid_motion() const {
  const auto u = ps.u;
  const auto kind = ps.kind;
  double sum2 = 0.0, max2 = 0.0;
  long long count = 0;
  Kokkos::parallel_reduce(
      "mpsflow::Simulation::fluid_motion", RangePolicy(0, ps.num_owned),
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

template <int D>
void Simulation<D>::Impl::write_probe_hdf5() const {
  if (!root) return;
  std::vector<io::Dataset> sets;
  io::Dataset time{"time", probe_time.size(), 1};
  time.doubles = probe_time;
  sets.push_back(time);
  for (size_t k = 0; k < probes.size(); ++k) {
    io::Dataset d{probes[k].name, probe_time.size(), 1};
    d.doubles = probe_values[k];
    sets.push_back(d);
  }
  io::write_hdf5((out_dir / "probes.h5").string(), sets, t, step);
}

template <int D>
void Simulation<D>::Impl::write_summary() const {
  // Collective part: the totals over the ranks and each rank's own share and timers.
  const long long escaped_all = global_sum(mpi, escaped);
  const auto kind_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
  double fluid_here = 0.0;
  for (Index i = 0; i < ps.num_owned; ++i) fluid_here += kind_h(i) == kind_id(Kind::Fluid);
  const std::vector<double> owned_of = all_gather(mpi, double(ps.num_owned));
  const std::vector<double> fluid_of = all_gather(mpi, fluid_here);
  std::vector<std::vector<double>> seconds_of(Timers::N);
  for (int c = 0; c < Timers::N; ++c) seconds_of[c] = all_gather(mpi, timers.total(Component(c)));
  if (!root) return;
  std::ofstream os(out_dir / "summary.json");
  os << std::setprecision(8) << "{\n"
     << "  \"case\": \"" << json_escape(case_name) << "\",\n  \"dimension\": " << D << ",\n  \"scheme\": \"" << scheme.name()
     << "\",\n  \"linear_solver\": \"" << json_escape(linear_solver->description()) << "\",\n  \"status\": \""
     << json_escape(summary.status)
     << "\",\n  \"escaped_particles\": " << escaped_all << ",\n  \"steps\": " << summary.steps << ",\n  \"end_time\": " << summary.end_time
     << ",\n  \"wall_seconds\": " << summary.wall_seconds << ",\n  \"particles\": {\"total\": " << summary.particles
     << ", \"fluid\": " << summary.fluid << ", \"wall\": " << summary.wall << ", \"dummy\": " << summary.dummy
     << "},\n  \"ppe_iterations\": {\"total\": " << summary.ppe_iterations << ", \"max\": "
     << summary.max_ppe_iterations << ", \"mean\": "
     << (summary.steps ? double(summary.ppe_iterations) / summary.steps : 0.0)
     << "},\n  \"particle_steps_per_second\": " << summary.particle_steps_per_second << ",\n  \"seconds\": {";
  for (int c = 0; c < Timers::N; ++c)
    os << (c ? ", " : "") << "\"" << component_name(Component(c)) << "\": " << timers.total(Component(c));
  os << "},\n  \"threads\": " << ExecSpace::concurrency() << ",\n  \"execution_space\": \"" << ExecSpace::name()
     << "\",\n  \"ranks\": " << nranks << ",\n  \"repartitions\": " << repartitions
     << ",\n  \"per_rank\": [";
  // Rank 0's timers are the ones above and in steps.csv; each rank's, with the particles it owns at the end:
  for (int r = 0; r < nranks; ++r) {
    os << (r ? ",\n    " : "\n    ") << "{\"rank\": " << r << ", \"owned_particles\": " << (long long)owned_of[r]
       << ", \"owned_fluid\": " << (long long)fluid_of[r] << ", \"seconds\": {";
    for (int c = 0; c < Timers::N; ++c)
      os << (c ? ", " : "") << "\"" << component_name(Component(c)) << "\": " << seconds_of[c][r];
    os << "}}";
  }
  os << "\n  ]\n}\n";
}

template <int D>
Simulation<D>::Simulation(RCP<ParameterList> params, RCP<const Teuchos::Comm<int>> comm)
    : impl_(std::make_unique<Impl>()) {
  impl_->params = params;
  impl_->setup(comm);
}

template <int D>
Simulation<D>::~Simulation() = default;

template <int D>
RunSummary Simulation<D>::run() {
  Impl& s = *impl_;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  double next_snapshot = s.snapshot_interval > 0 ? 0.0 : -1.0;
  double last_progress = 0.0;
  auto finish = [&](const std::string& status) {
    s.summary.status = status;
    s.summary.steps = s.step;
    s.summary.end_time = s.t;
    s.summary.wall_seconds = elapsed();
    s.summary.particle_steps_per_second =
        s.summary.wall_seconds > 0 ? double(s.summary.particles) * s.step / s.summary.wall_seconds : 0.0;
    s.write_snapshot();
    s.write_probe_hdf5();
    s.write_summary();
    s.step_log.flush();
  };
  // SIGINT / SIGTERM end the run at the end of the current step, with everything written.
  auto old_int = std::signal(SIGINT, request_stop);
  auto old_term = std::signal(SIGTERM, request_stop);
  struct RestoreSignals {
    decltype(old_int) a, b;
    ~RestoreSignals() { std::signal(SIGINT, a); std::signal(SIGTERM, b); }
  } restore{old_int, old_term};
  try {
    s.write_snapshot();
    if (next_snapshot >= 0) next_snapshot += s.snapshot_interval;
    while (s.t < s.end_time - 1e-12 && (s.max_steps < 0 || s.step < s.max_steps)) {
      s.timers.new_step();
      const auto step_start = std::chrono::steady_clock::now();
      const double dt = std::min(s.choose_dt(), s.end_time - s.t);
      s.advance(dt);
      s.remove_escaped();
      s.check_state();
      s.timers.mark();
      s.sample_probes();
      if (next_snapshot >= 0 && s.t >= next_snapshot - 1e-12 && s.t < s.end_time - 1e-12) {
        s.write_snapshot();
        next_snapshot += s.snapshot_interval;
      }
      s.timers.charge(Component::Output);
      s.summary.ppe_iterations += s.last_solve.iterations;
      s.summary.max_ppe_iterations = std::max(s.summary.max_ppe_iterations, s.last_solve.iterations);
      s.log_step(dt, std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count());
      // A signal on any rank stops every rank at the end of this step.
      const int stop = s.nranks > 1 ? global_max(s.mpi, int(g_stop_signal)) : int(g_stop_signal);
      if (stop)
        throw CollectiveError("interrupted by signal " + std::to_string(stop) + " at step " + std::to_string(s.step) +
                              " (t = " + fmt(s.t) + " s)");
      if (s.root && elapsed() - last_progress >= s.progress_interval) {
        last_progress = elapsed();
        const double frac = s.t / s.end_time;
        std::cout << "  step " << s.step << "  t = " << fmt(s.t, 5) << " / " << s.end_time << " s ("
                  << int(100 * frac) << " %)  dt = " << fmt(dt, 3) << "  PPE " << s.last_solve.iterations
                  << " it, res " << fmt(s.last_solve.relative_residual, 2) << "  wall " << fmt(elapsed(), 3)
                  << " s, ETA " << fmt(frac > 0 ? elapsed() * (1 - frac) / frac : 0.0, 3) << " s" << std::endl;
      }
    }
  } catch (const std::exception& e) {
    if (s.nranks > 1 && !dynamic_cast<const CollectiveError*>(&e)) {
      // Only this rank failed; the others wait in a collective call and cannot write the state with it.
      // stderr itself: the app silences std::cerr on every rank but 0.
      std::fprintf(stderr,
                   "mpsflow: rank %d of %d failed at step %lld (t = %g s): %s\n  aborting every rank; %s holds the "
                   "snapshots and logs up to the last completed step\n",
                   s.rank, s.nranks, s.step + 1, s.t, e.what(), s.out_dir.string().c_str());
      std::fflush(stderr);
      MPI_Abort(s.mpi, 1);
    }
    finish(std::string("failed: ") + e.what());
    if (s.root)
      std::cerr << "mpsflow: run failed: " << e.what() << "\n  the last state, probes and summary are in "
                << s.out_dir.string() << "\n";
    throw;
  }
  finish("completed");
  if (s.root)
    std::cout << "mpsflow: completed " << s.step << " steps to t = " << s.t << " s in " << fmt(s.summary.wall_seconds, 4)
            << " s (" << fmt(s.summary.particle_steps_per_second, 3) << " particle-steps/s, mean PPE iterations "
            << fmt(s.step ? double(s.summary.ppe_iterations) / s.step : 0.0, 3) << ")\n";
  return s.summary;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace mpsflow
