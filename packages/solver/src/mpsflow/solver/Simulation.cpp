#include "mpsflow/solver/Simulation.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <exception>
#include <cmath>
#include <cstdio>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "mpsflow/neighbor/NeighborList.hpp"
#include "mpsflow/neighbor/VerletList.hpp"
#include "mpsflow/operators/Operators.hpp"
#include "mpsflow/pressure/LinearSolver.hpp"
#include "mpsflow/pressure/PressurePoisson.hpp"
#include "mpsflow/parallel/Collective.hpp"
#include "mpsflow/scene/Scene.hpp"
#include "mpsflow/solver/CaseParameters.hpp"
#include "mpsflow/solver/Checkpoint.hpp"
#include "mpsflow/solver/ParallelDomain.hpp"
#include "mpsflow/solver/Probes.hpp"
#include "mpsflow/solver/RunOutput.hpp"
#include "mpsflow/solver/Timers.hpp"

namespace mpsflow {

namespace fs = std::filesystem;
using Teuchos::ParameterList;
using Teuchos::RCP;

namespace {
/// An error every rank raises at the same point of the same step (a global check failed): the run ends
/// collectively, with everything written. Any other exception on one rank of several cannot be written out
/// without the others, which wait in a collective call: that rank aborts the job (run()).
struct CollectiveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

volatile std::sig_atomic_t g_stop_signal = 0;
/// The first SIGINT / SIGTERM asks the run to stop at the end of the step (everything written); a second one,
/// e.g. during a long PPE solve, stops at once: the files are whole at any instant (rows are written whole, the
/// XDMF index and checkpoints are renamed into place), so the newest checkpoint continues the run.
extern "C" void request_stop(int sig) {
  if (g_stop_signal) {
    static const char msg[] = "\nmpsflow: second signal: stopping at once; the newest checkpoint continues the run\n";
    (void)!::write(2, msg, sizeof(msg) - 1);
    ::_exit(128 + sig);
  }
  g_stop_signal = sig;
}

std::string fmt(double v, int prec = 6) {
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

/// The obstacle_interiors of Simulation::Impl (the check_state test): box b less d0 on every face inside the
/// tank, +-infinity across a face on a tank wall.
template <int D>
View<double**> interiors_of_obstacles(const SceneDescription& scene) {
  View<double**> v("mpsflow::Simulation::obstacle_interiors", scene.boxes.size(), 2 * D);
  auto h = Kokkos::create_mirror_view(v);
  const double d0 = scene.d0, far = 1e300;
  for (size_t b = 0; b < scene.boxes.size(); ++b)
    for (int k = 0; k < D; ++k) {
      const double lo = scene.boxes[b].lo[k], hi = scene.boxes[b].hi[k];
      const double tank_lo = scene.tank_lo[k], tank_hi = tank_lo + scene.tank_size[k];
      h(b, k) = lo > tank_lo + 0.5 * d0 ? lo + d0 : -far;  // the same test of a face as the scene's layout
      h(b, D + k) = hi < tank_hi - 0.5 * d0 ? hi - d0 : far;
    }
  Kokkos::deep_copy(v, h);
  return v;
}

/// Whether position i of x lies in interior b of interiors_of_obstacles (device kernel and host message alike).
template <int D, class Boxes, class Positions>
KOKKOS_INLINE_FUNCTION bool in_obstacle_interior(const Boxes& box, int b, const Positions& x, int i) {
  bool inside = true;
  for (int k = 0; k < D; ++k) inside = inside && x(i, k) > box(b, k) && x(i, k) < box(b, D + k);
  return inside;
}
/// The Dirichlet value of each particle pinned this step (role Unknown in `before`, Dirichlet in `role`; owned
/// ones, the caller refreshes the ghosts): `lid_value` where a solid lies above it within `re`, else 0 (see the
/// step's pinning for why).
template <int D>
void set_pin_values(const ParticleSet<D>& ps, const NeighborList& nl, const View<int*>& before,
                    const View<int*>& role, const double re, const double lid_value, const View<double*>& value) {
  const auto kind = ps.kind;
  const auto x = ps.x;
  const auto off = nl.offsets;
  const auto nb = nl.neighbors;
  const auto dist = nl.distance;
  Kokkos::parallel_for("mpsflow::Simulation::pin_value", RangePolicy(0, ps.num_owned), KOKKOS_LAMBDA(const int i) {
    if (!(before(i) == role_id(PressureRole::Unknown) && role(i) == role_id(PressureRole::Dirichlet))) return;
    bool lid = false;
    for (int q = off(i); q < off(i + 1); ++q) {
      const int j = nb(q);
      lid = lid || (kind(j) != kind_id(Kind::Fluid) && dist(q) < re && x(j, D - 1) > x(i, D - 1));
    }
    value(i) = lid ? lid_value : 0.0;
  });
}

}  // namespace

template <int D>
struct Simulation<D>::Impl {
  RCP<ParameterList> params;
  std::string case_name;
  double rho = 1000.0;
  SceneDescription scene;
  /// Per obstacle, the region a fluid particle has reached only through the obstacle's wall layer: the box
  /// less d0 on each face inside the tank (the layer sits d0/2 inside it), unbounded across faces on the tank's
  /// walls (the tank's own check covers those); rows lo[0..D), hi[0..D)
  View<double**> obstacle_interiors;
  Gravity gravity;
  Scheme scheme;
  std::unique_ptr<Operators<D>> ops;
  std::unique_ptr<LinearSolver> linear_solver;
  NeighborSearch<D> search;
  std::unique_ptr<VerletList<D>> verlet;  ///< lists with a skin (Neighbor Search/Skin > 0); null: rebuilt every step
  bool verify_lists = false;
  ParticleSet<D> ps;
  std::vector<ProbeDefinition> probes;

  // time
  bool courant = false;
  double dt_fixed = 1e-3, courant_number = 0.2, dt_max = 1e-3, dt_min = 0.0, end_time = 0.3;
  double max_fluid_speed = 0.0;  ///< Time/Maximum Fluid Speed; 0: no limit
  long long max_steps = -1;
  int reorder_interval = 1;
  bool skip_idle_solids = true;
  // output
  fs::path out_dir;
  double snapshot_interval = 0.05, progress_interval = 5.0;
  std::unique_ptr<RunOutput<D>> output;
  // checkpoints and restart
  std::string restart_from;  ///< the checkpoint this run continues from ("" for a new run)
  RunState resumed;          ///< its state
  double checkpoint_interval = 0.0, checkpoint_wall_seconds = 0.0;
  int checkpoints_kept = 3;
  double next_snapshot = -1.0, next_checkpoint = -1.0;
  double wall_before = 0.0;  ///< wall seconds of the run's earlier pieces (before the restart)
  void (*old_int)(int) = SIG_DFL;
  void (*old_term)(int) = SIG_DFL;  ///< the handlers before this run's, restored at its end

  // MPI: one rank, or a domain decomposition with ghosts (ParallelDomain)
  std::unique_ptr<ParallelDomain<D>> domain;
  MPI_Comm mpi = MPI_COMM_SELF;
  int rank = 0, nranks = 1;
  bool root = true;  ///< rank 0 writes the logs, the summary and the console

  Timers timers;
  RunSummary summary;
  double t = 0.0;
  long long step = 0;

  // work views
  View<double* [D]> grad;
  View<double*> rhs;
  LinearSolver::Result last_solve;
  PressureSystem last_system;
  PressureWorkspace ppe_workspace;  ///< the PPE's work arrays, reused step after step
  // The step's other work arrays, for the options that need them (viscosity, the neighbour-count rule,
  // hydrostatic surface pressure), reused likewise.
  Scratch<double* [D]> viscous_acc_buffer{"mpsflow::Simulation::acc"};
  Scratch<int*> neighbor_count_buffer{"mpsflow::Simulation::neighbor_count"};
  Scratch<int*> role_before_pin_buffer{"mpsflow::Simulation::role_before_pin"};
  Scratch<double*> surface_value_buffer{"mpsflow::Simulation::surface_pressure"};
  Scratch<int*> escaped_buffer{"mpsflow::Simulation::escaped"};  ///< the escape check's flags, every step
  Scratch<long long*> row_id_buffer{"mpsflow::Simulation::row_ids"};  ///< the particle id of each PPE row
  long long gate_begin = -1;  ///< Scene/Gate: its particles have ids from this one on; -1: no gate
  // Output/Energy Budget: energy.csv, the fluid's energies and the work of the step's pressure force
  bool energy_budget = false;
  double d0 = 0.01;
  Scratch<double* [D]> antisymmetric_grad_buffer{"mpsflow::Simulation::antisymmetric_grad"};
  double pressure_work = 0.0, antisymmetric_work = 0.0;  ///< of the last step, summed over the ranks
  void measure_pressure_work(double dt, const double* g, const NeighborList& nl);
  EnergyRecord energy_record() const;

  void setup(RCP<const Teuchos::Comm<int>> comm);
  /// Migration, repartition, reordering and ghosts within `halo` at the current positions
  /// (ParallelDomain::distribute).
  /// Returns ParallelDomain::distribute's answer: whether the set is as the sort left it.
  bool distribute(bool reorder, double halo) {
    const bool as_sorted = domain->distribute(ps, search, halo, reorder);
    const Index n = ps.size();
    if (grad.extent(0) != size_t(n)) grad = View<double* [D]>("mpsflow::Simulation::grad", n);
    if (rhs.extent(0) != size_t(n)) rhs = View<double*>("mpsflow::Simulation::rhs", n);
    return as_sorted;
  }
  /// The neighbour lists at the current positions, with the particles distributed for them. Without a skin:
  /// distribute (reordering when `reorder`) and search. With one: while no particle anywhere has moved skin/2
  /// since the last build, the particles stay where they are (no migration, no reordering, the same ghosts,
  /// their motion refreshed) and the lists are filtered from the candidates; otherwise all of that is redone at
  /// re + skin (ghosts too: a pair within re now was within re + skin at the build).
  /// With `phase`, the distribution and the search are the step's regions "distribute" and "neighbor_search".
  NeighborList neighbor_lists(bool reorder, PhaseRegions* phase = nullptr);
  void verify(const NeighborList& nl) const;
  void refresh(const View<double*>& v) const { domain->refresh(ps, v); }
  void refresh_motion() { domain->refresh_motion(ps); }
  double choose_dt() const;
  void advance(double dt);
  void check_state() const;
  void remove_escaped();
  long long escaped = 0;
  /// Everything but the particles that a checkpoint holds.
  RunState state(double wall_now) const;
  /// A checkpoint of the current particles with `st` (collective); rank 0 names it on the console.
  void write_checkpoint_of(const RunState& st);
};

template <int D>
void Simulation<D>::Impl::setup(RCP<const Teuchos::Comm<int>> comm) {
  domain = std::make_unique<ParallelDomain<D>>(comm, params->sublist("Parallel"));
  mpi = domain->mpi();
  rank = domain->rank();
  nranks = domain->size();
  root = domain->root();
  case_name = params->get<std::string>("Case Name");
  rho = params->sublist("Fluid").get<double>("Density");
  ParameterList& scene_list = params->sublist("Scene");
  scene = SceneDescription::from_parameters(scene_list, D);
  gravity = Gravity::from_parameters(scene_list.sublist("Gravity"));
  obstacle_interiors = interiors_of_obstacles<D>(scene);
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
  max_fluid_speed = time.get<double>("Maximum Fluid Speed");
  end_time = time.get<double>("End Time");
  max_steps = time.get<int>("Maximum Steps");
  const ParameterList& neighbor = params->sublist("Neighbor Search");
  reorder_interval = neighbor.get<int>("Reorder Interval");
  skip_idle_solids = neighbor.get<bool>("Skip Idle Solids");
  verify_lists = neighbor.get<bool>("Verify Lists");
  if (neighbor.get<double>("Skin") > 0.0)
    verlet = std::make_unique<VerletList<D>>(scheme.max_radius(), neighbor.get<double>("Skin") * scene.d0);

  const ParameterList& out = params->sublist("Output");
  out_dir = out.get<std::string>("Directory");
  snapshot_interval = out.get<double>("Snapshot Interval");
  progress_interval = out.get<double>("Progress Interval");
  energy_budget = out.get<bool>("Energy Budget");
  d0 = scene.d0;
  probes = read_probes<D>(params->sublist("Probes"), scene.d0, scene.tank_lo[D - 1],
                          scene.tank_lo[D - 1] + scene.tank_size[D - 1]);

  // The cell grid spans at most the tank, its solid layers and a margin: a runaway particle cannot inflate it.
  double grid_lo[D], grid_hi[D];
  for (int k = 0; k < D; ++k) {
    const double margin = 4.0 * scheme.max_radius() + 2.0 * scene.d0;
    grid_lo[k] = scene.tank_lo[k] - margin;
    grid_hi[k] = scene.tank_lo[k] + scene.tank_size[k] + margin;
  }
  grid_hi[D - 1] += scene.gate.lift(1e300);  // the lifted gate stays on the grid
  search.bound_to(grid_lo, grid_hi);
  search.recycle_lists(true);  // each step's list (or a Verlet list's candidates) is done with before the next build
  checkpoint_interval = out.get<double>("Checkpoint Interval");
  checkpoint_wall_seconds = 60.0 * out.get<double>("Checkpoint Wall Interval");
  checkpoints_kept = out.get<int>("Checkpoints Kept");
  next_snapshot = snapshot_interval > 0 ? 0.0 : -1.0;
  next_checkpoint = checkpoint_interval > 0 ? checkpoint_interval : -1.0;
  if (restart_from.empty()) {
    const HostParticles host = build_particles(scene, D, scheme.max_radius());
    ps = domain->initial_share(to_particle_set<D>(host));
    summary.particles = host.size();
    summary.fluid = host.count(Kind::Fluid);
    summary.wall = host.count(Kind::Wall);
    summary.dummy = host.count(Kind::Dummy);
    gate_begin = host.gate_begin;
  } else {
    ps = domain->restart_share(read_checkpoint<D>(restart_from, mpi, resumed));
    t = resumed.t;
    step = resumed.step;
    escaped = resumed.escaped;
    if (scene.gate.enabled) gate_begin = build_particles(scene, D, scheme.max_radius()).gate_begin;  // ids persist
    wall_before = resumed.wall_seconds;
    summary.particles = resumed.particles;
    summary.fluid = resumed.fluid;
    summary.wall = resumed.wall;
    summary.dummy = resumed.dummy;
    summary.ppe_iterations = resumed.ppe_iterations;
    summary.max_ppe_iterations = resumed.max_ppe_iterations;
    timers.restore_totals(resumed.timer_totals);
    domain->restore_repartitions(resumed.repartitions);
    // The schedules continue; an interval changed on restart counts from the checkpoint's time.
    if (snapshot_interval > 0)
      next_snapshot = resumed.next_snapshot >= 0 && resumed.next_snapshot <= t + snapshot_interval + 1e-12
                          ? resumed.next_snapshot
                          : t + snapshot_interval;
    if (checkpoint_interval > 0)
      next_checkpoint = resumed.next_checkpoint > t && resumed.next_checkpoint <= t + checkpoint_interval + 1e-12
                            ? resumed.next_checkpoint
                            : t + checkpoint_interval;
  }
  summary.output_directory = out_dir.string();

  const Index n = ps.size();
  grad = View<double* [D]>("mpsflow::Simulation::grad", n);
  rhs = View<double*>("mpsflow::Simulation::rhs", n);

  output = std::make_unique<RunOutput<D>>(out_dir, probes, mpi, root, restart_from.empty() ? nullptr : &resumed);
  output->write_parameters(*params);
  if (energy_budget) output->open_energy_log(restart_from.empty() ? nullptr : &resumed);
  if (!root) return;  // rank 0 alone writes to the console
  if (!restart_from.empty())
    std::cout << "mpsflow: restart from " << restart_from << " at step " << step << " (t = " << t << " s), on "
              << nranks << " rank" << (nranks > 1 ? "s" : "") << "\n";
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

template <int D>
NeighborList Simulation<D>::Impl::neighbor_lists(bool reorder, PhaseRegions* phase) {
  if (phase) phase->enter("mpsflow::step::distribute");
  if (!verlet) {
    const bool as_sorted = distribute(reorder, scheme.max_radius());
    if (phase) phase->enter("mpsflow::step::neighbor_search");
    ++summary.list_builds;
    // straight after the sort, at the same positions: its cells serve the search
    NeighborList nl = as_sorted ? search.build_after_sort(ps, scheme.max_radius(), skip_idle_solids)
                                : search.build(ps, scheme.max_radius(), skip_idle_solids);
    summary.list_second_passes = search.second_passes();
    return nl;
  }
  int stale = verlet->stale(ps);
  if (nranks > 1) stale = global_max(mpi, stale);
  if (stale) {
    distribute(true, verlet->search_radius());
    if (phase) phase->enter("mpsflow::step::neighbor_search");
    verlet->rebuild(ps, search, skip_idle_solids);
    ++summary.list_builds;
  } else {
    refresh_motion();  // the ghosts' positions, for the filter below
    ++summary.list_reuses;
    if (phase) phase->enter("mpsflow::step::neighbor_search");
  }
  summary.list_second_passes = search.second_passes();
  return verlet->filter(ps);
}

template <int D>
void Simulation<D>::Impl::verify(const NeighborList& nl) const {
  Index first = -1;
  const Index bad = brute_force_mismatches<D>(ps, nl, scheme.max_radius(), ps.num_owned, &first);
  std::string problem;
  if (bad) {
    auto hid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
    problem = "Neighbor Search/Verify Lists: at step " + std::to_string(step + 1) + " the lists of " +
              std::to_string(bad) + " particles differ from brute force (first: particle id " +
              std::to_string(hid(first)) + ")";
  }
  problem = first_error(mpi, problem);
  if (!problem.empty()) throw CollectiveError(problem);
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

template <int D>
void Simulation<D>::Impl::advance(double dt) {
  const double t_next = t + dt;
  const double gf = gravity.factor(t_next);  // the pressure of this step balances g(t^{n+1})
  double g[D];
  for (int k = 0; k < D; ++k) g[k] = gravity.g[k] * gf;

  // 1. explicit part, fluid only: u* = u + dt (g + nu lap u), r* = r + dt u*
  timers.mark();
  PhaseRegions phase;
  View<double* [D]> acc;  // viscous acceleration: only allocated and computed when the case enables it
  const bool viscous = scheme.viscosity;
  if (viscous) {
    phase.enter("mpsflow::step::viscosity");
    const NeighborList nl = neighbor_lists(true);  // at r^n: reorder for them whatever the interval
    if (verify_lists) verify(nl);
    acc = viscous_acc_buffer.filled(ps.size(), 0.0);  // in the order of the lists
    timers.charge(Component::Neighbor);
    ops->add_viscous_acceleration(ps, nl, acc);
  }
  phase.enter("mpsflow::step::explicit");
  {
    auto x = ps.x;
    auto u = ps.u;
    const auto kind = ps.kind;
    const auto id = ps.id;
    const long long gate = gate_begin;  // the gate rises by its lift over the step, at that mean speed
    const double rise = scene.gate.lift(t_next) - scene.gate.lift(t);
    Kokkos::parallel_for("mpsflow::Simulation::explicit", RangePolicy(0, ps.num_owned), KOKKOS_LAMBDA(const int i) {
      if (gate >= 0 && id(i) >= gate) {
        x(i, D - 1) += rise;
        u(i, D - 1) = rise / dt;
        return;
      }
      if (kind(i) != kind_id(Kind::Fluid)) return;
      for (int k = 0; k < D; ++k) {
        u(i, k) += dt * (g[k] + (viscous ? acc(i, k) : 0.0));
        x(i, k) += dt * u(i, k);
      }
    });
  }
  timers.charge(Component::Operators);

  // 2. particles to their ranks and ghosts at r*; neighbours, n*, free surface
  const NeighborList nl = neighbor_lists(step % reorder_interval == 0, &phase);
  const Index n = ps.size();
  if (verify_lists) verify(nl);
  timers.charge(Component::Neighbor);
  phase.enter("mpsflow::step::number_density");
  ops->number_density(ps, nl, ps.n);
  refresh(ps.n);  // a ghost's own neighbours reach beyond the halo: its owner's value
  const auto& c = ops->constants();
  View<int*> count;  // Free Surface Neighbor Ratio: the neighbour counts (a ghost's from its owner)
  if (scheme.neighbor_beta > 0.0) {
    count = neighbor_count_buffer.filled(n, 0);
    ops->neighbor_count(ps, nl, count);
    domain->refresh(ps, count);
  }
  View<int*> role =  // a ghost's role from its owner's n* (and count): its owner's role
      PressurePoisson<D>::classify(ps, ps.n, scheme.beta * c.n0_number_density, scheme.walls_in_ppe, count,
                                   scheme.neighbor_beta * c.count0_number_density, &ppe_workspace);

  // 3. source: b = -s with A = -L
  phase.enter("mpsflow::step::source");
  {
    const auto nd = ps.n;
    if (scheme.source == SourceModel::HS) {
      ops->hs_source(ps, ps.u, nl, rho, dt, !scheme.walls_in_ppe, rhs, role, role_id(PressureRole::Unknown));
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

  // 4. PPE: the system, then the search for clusters with no Dirichlet particle on its couplings; a cluster
  // found (rarely) is pinned and the system assembled again, which the pinning's timer and region count.
  phase.enter("mpsflow::step::ppe_assembly");
  const LaplacianCoefficient a_of = ops->laplacian_coefficient();
  View<double*> surface_value;  // Free Surface Pressure = hydrostatic or gradient: the Dirichlet particles' own p
  if (scheme.surface_pressure_hydrostatic || scheme.surface_pressure_gradient) {
    surface_value = surface_value_buffer.filled(n, 0.0);
    if (scheme.surface_pressure_hydrostatic)
      ops->surface_dirichlet_pressure(ps, nl, ps.n, g, rho, surface_value);
    else  // from p^n, which ps.p holds until this step's solve
      ops->surface_gradient_pressure(ps, nl, ps.n, ps.p, surface_value);
    refresh(surface_value);  // a ghost Dirichlet neighbour's value, from its owner
  }
  auto assemble = [&]() {
    View<double*> row_gid;
    long long row_offset = 0;
    if (nranks > 1)  // global rows: a ghost's from its owner (whose role the ghost carries)
      row_offset = PressurePoisson<D>::number_rows_across_ranks(
          ps, role, mpi, [&](const View<double*>& v) { refresh(v); }, row_gid, &ppe_workspace);
    // What a gradient's pressure-proportional term does to the source, in the matrix (the fill adds it):
    // CMPS's 2 p_i G_i, or the standard gradient's p_i G_i beside the surface (which needs the roles, so it is
    // made again when a pinning changes them). The scheme allows one of the two.
    OffsetCoupling<D> oc;
    const OffsetCoupling<D>* coupling = nullptr;
    if (scheme.cmps_offset_in_ppe && scheme.standard_offset_in_ppe)
      throw std::logic_error("both CMPS Offset In PPE and Standard Offset In PPE");
    if (scheme.cmps_offset_in_ppe) oc = ops->offset_coupling(ps, nl, !scheme.walls_in_ppe);
    if (scheme.standard_offset_in_ppe)
      oc = ops->offset_coupling(ps, nl, !scheme.walls_in_ppe, role, role_id(PressureRole::Dirichlet));
    if (scheme.cmps_offset_in_ppe || scheme.standard_offset_in_ppe) coupling = &oc;
    return PressurePoisson<D>::assemble(ps, nl, a_of, role, rhs, row_gid, row_offset, surface_value, &ppe_workspace,
                                        coupling);
  };
  PressureSystem sys = assemble();
  timers.charge(Component::Assembly);
  phase.enter("mpsflow::step::ppe_pinning");
  int rounds = 0, sweeps = 0, pinned = 0;
  // The search runs only where it can find something: no row that could top an isolated cluster proves there
  // is none (PressurePoisson::cluster_tops). MPSFLOW_TEST_CLUSTER_SKIP=1 (tests) searches anyway and stops the
  // run where the proof would have been wrong.
  const long long tops = PressurePoisson<D>::cluster_tops(sys, ps, mpi);
  static const bool check_skip = std::getenv("MPSFLOW_TEST_CLUSTER_SKIP") != nullptr;
  View<int*> role_before_pin;
  if (tops > 0 || check_skip) {
    role_before_pin = role_before_pin_buffer.get(n);
    Kokkos::deep_copy(role_before_pin, role);
    // A cluster split over two ranks is one cluster, pinned at its highest particle on 1 rank as on N.
    // Each pinned cluster's mean source out of its source (the solvability of its pure-Neumann system), except
    // with a gradient's term in the PPE, whose rows do not sum to zero.
    const bool zero_row_sums = !scheme.cmps_offset_in_ppe && !scheme.standard_offset_in_ppe;
    pinned = PressurePoisson<D>::pin_isolated_clusters_of_system(
        sys, ps, role, mpi, [&](const View<double*>& v) { refresh(v); }, &rounds, &sweeps, &ppe_workspace,
        zero_row_sums ? rhs : View<double*>(), 0.5 * d0);  // the pin: the lowest id within d0/2 of the top
    if (tops == 0 && pinned > 0)  // pinned and tops are global: every rank throws
      throw std::logic_error("MPSFLOW_TEST_CLUSTER_SKIP: at step " + std::to_string(step + 1) + " the search pinned " +
                             std::to_string(pinned) + " cluster(s) where cluster_tops found no row to top one");
  }
  if (pinned > 0) {
    // A pin under a lid (a solid above it within the gradient's radius) holds rho |g_z| re_gradient, not 0: the
    // lid's particles extrapolate p_pin - rho |g_z| dz, dz up to re_gradient, which CMPS would read as 0 below
    // zero; pinned at 0 the closed, full 3D tank's top layer came loose (RMS speed 7e-6 -> 1.2e-3 m/s from 0.7
    // to 2 s), pinned so it settles (8e-8 m/s at 2 s; doc/validation.md, "A closed, full tank"). A droplet's
    // top, with nothing above it, keeps 0, the value of a free surface.
    if (surface_value.extent(0) == 0) surface_value = surface_value_buffer.filled(n, 0.0);
    set_pin_values<D>(ps, nl, role_before_pin, role, scheme.re_gradient, rho * std::abs(g[D - 1]) * scheme.re_gradient,
                      surface_value);
    refresh(surface_value);  // the pinned particle's value, for its ghosts' neighbours
    if (nranks > 1) domain->refresh(ps, role);  // the pinned particle's ghosts are Dirichlet too
    sys = assemble();  // in the same buffers: the first system is not read again
  }
  timers.charge(Component::Pinning);
  sys.pinned_clusters = pinned;
  sys.cluster_rounds = rounds;
  sys.cluster_sweeps = sweeps;
  sys.cluster_tops = tops;
  phase.enter("mpsflow::step::ppe_solve");  // Tpetra matrix, Ifpack2 set-up, Belos iterations
  if (linear_solver->wants_row_ids()) {  // each row's particle id: what lets a preconditioner serve later steps
    const int rows = int(sys.A.num_rows());
    auto ids = row_id_buffer.get(size_t(rows));
    const auto particle = sys.particle_of_row;
    const auto id = ps.id;
    Kokkos::parallel_for("mpsflow::Simulation::row_ids", RangePolicy(0, rows),
                         KOKKOS_LAMBDA(const int r) { ids(r) = id(particle(r)); });
    last_solve = linear_solver->solve(sys.A, sys.b, sys.x, ids);
  } else {
    last_solve = linear_solver->solve(sys.A, sys.b, sys.x);
  }
  phase.enter("mpsflow::step::ppe_scatter");
  timers.add(Component::Matrix, last_solve.matrix_seconds);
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
  phase.enter("mpsflow::step::correction");
  ops->extrapolate_solid_pressure(ps, nl, g, rho,
                                  scheme.walls_in_ppe ? (1 << kind_id(Kind::Dummy)) : (kAllKinds & ~kFluidOnly));
  refresh(ps.p);  // the ghost solids' extrapolated pressures, from their owners' fluid
  ops->gradient(ps, ps.p, nl, kAllKinds, kFluidOnly, grad);
  if (energy_budget) measure_pressure_work(dt, g, nl);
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
  if (scheme.collision || scheme.wall_contact) {  // one pass over the pairs for both
    phase.enter("mpsflow::step::collision");
    refresh_motion();
    ops->collide(ps, nl, scheme.collision ? scheme.collision_distance : 0.0, scheme.collision_restitution,
                 scheme.wall_contact ? scheme.wall_contact_distance : 0.0, scheme.wall_contact_restitution, dt);
  }
  if (scheme.stabilization) {
    phase.enter("mpsflow::step::stabilization");
    refresh_motion();
    ops->stabilize(ps, nl, scheme.stabilization_distance, dt);
  }
  if (scheme.shifting) {
    phase.enter("mpsflow::step::shifting");
    refresh_motion();
    ops->shift(ps, nl, scheme.shifting_coefficient, scheme.shifting_max, dt, scheme.beta * c.n0_number_density);
  }
  timers.charge(Component::Operators);
  phase.leave();
  t = t_next;
  ++step;
}

/// The work of the step's pressure force on the fluid, W = -dt sum_i V u_i^mid . grad_i (V = d0^D, u^mid = (u^n +
/// u^{n+1}) / 2 with u^n = u* - dt g, exact when the case has no viscosity), and the part of it that the
/// antisymmetric pair gradient of the same pressure does (Operators::antisymmetric_gradient). Called between
/// the gradient and the correction, when grad holds the step's gradient and u the predicted velocity u*.
template <int D>
void Simulation<D>::Impl::measure_pressure_work(double dt, const double* g_step, const NeighborList& nl) {
  auto anti = antisymmetric_grad_buffer.get(ps.size());
  ops->antisymmetric_gradient(ps, ps.p, nl, kAllKinds, kFluidOnly, anti);
  double g[D];
  for (int k = 0; k < D; ++k) g[k] = g_step[k];
  const auto u = ps.u;
  const auto kind = ps.kind;
  const auto gr = grad;
  const double s = dt / rho;
  double w = 0.0, wa = 0.0;
  Kokkos::parallel_reduce(
      "mpsflow::Simulation::pressure_work", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, double& acc, double& acc_anti) {
        if (kind(i) != kind_id(Kind::Fluid)) return;
        for (int k = 0; k < D; ++k) {
          const double mid = u(i, k) - 0.5 * dt * g[k] - 0.5 * s * gr(i, k);
          acc += mid * gr(i, k);
          acc_anti += mid * anti(i, k);
        }
      },
      w, wa);
  const double volume = std::pow(d0, D);
  pressure_work = -dt * volume * global_sum(mpi, w);
  antisymmetric_work = -dt * volume * global_sum(mpi, wa);
}

/// The fluid's kinetic energy sum m |u|^2 / 2 and potential energy -sum m g . r (the case's gravity vector, not
/// its excitation), m = rho d0^D (per metre of depth in 2D), with the last step's pressure works. Collective.
template <int D>
EnergyRecord Simulation<D>::Impl::energy_record() const {
  double g[D];
  for (int k = 0; k < D; ++k) g[k] = gravity.g[k];
  const auto u = ps.u;
  const auto x = ps.x;
  const auto kind = ps.kind;
  double kin = 0.0, pot = 0.0;
  Kokkos::parallel_reduce(
      "mpsflow::Simulation::energy", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, double& k2, double& gz) {
        if (kind(i) != kind_id(Kind::Fluid)) return;
        for (int k = 0; k < D; ++k) {
          k2 += u(i, k) * u(i, k);
          gz += g[k] * x(i, k);
        }
      },
      kin, pot);
  const double mass = rho * std::pow(d0, D);
  EnergyRecord e;
  e.kinetic = 0.5 * mass * global_sum(mpi, kin);
  e.potential = -mass * global_sum(mpi, pot);
  e.pressure_work = pressure_work;
  e.antisymmetric_work = antisymmetric_work;
  return e;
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
  View<int*> drop = escaped_buffer.filled(ps.num_owned, 0);
  int count = 0;
  Kokkos::parallel_reduce(
      "mpsflow::Simulation::escaped", RangePolicy(0, ps.num_owned),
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
  ps.num_ghost = 0;  // only owned particles leave; the ghosts are rebuilt at the next step
  escaped += NeighborSearch<D>::remove(ps, drop);  // this rank's; the summary sums over the ranks
  if (verlet) verlet->invalidate();  // on several ranks the others' ghost copies go too: stale() is reduced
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
  const auto box = obstacle_interiors;
  const int boxes = int(box.extent(0));
  const auto nd = ps.n;
  const double vmax2 = max_fluid_speed > 0.0 ? max_fluid_speed * max_fluid_speed : -1.0;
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
        // ... and one more than d0 inside an obstacle's face has gone through the obstacle's wall layer
        if (kind(i) == kind_id(Kind::Fluid))
          for (int b = 0; b < boxes; ++b) ok = ok && !in_obstacle_interior<D>(box, b, x, i);
        // ... and one with neighbours faster than the limit was kicked by a pressure spike (a lone droplet,
        // n = 0, flies ballistically and is exempt, as from the Courant limit)
        if (vmax2 > 0.0 && kind(i) == kind_id(Kind::Fluid) && nd(i) > 0.0) {
          double u2 = 0.0;
          for (int k = 0; k < D; ++k) u2 += u(i, k) * u(i, k);
          ok = ok && !(u2 > vmax2);
        }
        if (!ok && (b < 0 || i < b)) b = i;
      },
      Kokkos::Min<long long>(bad));
  std::string problem;
  if (bad >= 0 && bad < ps.num_owned) {
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
    auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
    auto hid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
    auto hbox = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), box);
    // which test failed, for the message (the kernel above only finds the particle)
    bool finite = std::isfinite(hp(bad));
    for (int k = 0; k < D; ++k) finite = finite && std::isfinite(hx(bad, k)) && std::isfinite(hu(bad, k));
    double u2 = 0.0;
    for (int k = 0; k < D; ++k) u2 += hu(bad, k) * hu(bad, k);
    bool crossed = false;  // through a tank wall (the kernel's test, repeated here for the message)
    for (int k = 0; k < D; ++k)
      crossed = crossed || ((hx(bad, k) < lo[k] || hx(bad, k) > hi[k]) && !(open_top && hx(bad, D - 1) > rim));
    std::string what = "has gone through a wall of the tank";
    if (!crossed && vmax2 > 0.0 && u2 > vmax2)
      what = "is faster than Time/Maximum Fluid Speed = " + fmt(max_fluid_speed, 4) +
             " m/s (a particle with neighbours kicked by a pressure spike)";
    if (!finite) what = "has a non-finite position, velocity or pressure";
    for (int b = 0; b < boxes && finite; ++b)
      if (in_obstacle_interior<D>(hbox, b, hx, int(bad)))
        what = "has gone through the wall layer of the obstacle \"" + scene.boxes[b].name + "\"";
    std::ostringstream os;
    os << "blow-up at step " << step << " (t = " << t << " s): particle id " << hid(bad) << " at (";
    for (int k = 0; k < D; ++k) os << (k ? ", " : "") << hx(bad, k);
    os << ") with p = " << hp(bad) << " and |u| = ";
    // the speed tells a particle that walked through a wall at the flow's speed from one thrown by a blow-up
    os << std::sqrt(u2) << " m/s " << what;
    problem = os.str();
  }
  problem = first_error(mpi, problem);
  if (!problem.empty()) throw CollectiveError(problem);
}

template <int D>
RunState Simulation<D>::Impl::state(double wall_now) const {
  RunState st;
  st.t = t;
  st.step = step;
  st.next_snapshot = next_snapshot;
  st.next_checkpoint = next_checkpoint;
  st.wall_seconds = wall_now;
  st.escaped = escaped;
  st.repartitions = domain->repartitions();
  st.ppe_iterations = summary.ppe_iterations;
  st.max_ppe_iterations = summary.max_ppe_iterations;
  st.particles = summary.particles;
  st.fluid = summary.fluid;
  st.wall = summary.wall;
  st.dummy = summary.dummy;
  st.timer_totals = timers.totals();
  output->save_histories(st);
  st.parameters_xml = case_to_xml(*params);
  return st;
}

template <int D>
void Simulation<D>::Impl::write_checkpoint_of(const RunState& st) {
  output->flush();  // the logs hold every row up to this step before the checkpoint says it is done
  // A run continued from this checkpoint builds its lists at its first step; so does this one, and the two
  // stay bitwise equal (the lists' order, and so every sum's, is the same).
  if (verlet) verlet->invalidate();
  linear_solver->forget_preconditioner();  // likewise its first solve builds a preconditioner (Preconditioner Reuse)
  const fs::path file = write_checkpoint<D>(out_dir, ps, st, mpi, checkpoints_kept);
  if (root) std::cout << "  checkpoint at step " << step << " (t = " << fmt(t, 6) << " s): " << file.string() << std::endl;
}

template <int D>
Simulation<D>::Simulation(RCP<ParameterList> params, RCP<const Teuchos::Comm<int>> comm, const std::string& restart_from)
    : impl_(std::make_unique<Impl>()) {
  // SIGINT / SIGTERM from here on (set-up included, and also where the shell started the run with them
  // ignored) end the run at the end of the current step with everything written; a second one at once.
  g_stop_signal = 0;
  impl_->old_int = std::signal(SIGINT, request_stop);
  impl_->old_term = std::signal(SIGTERM, request_stop);
  impl_->params = params;
  impl_->restart_from = restart_from;
  impl_->setup(comm);
}

template <int D>
Simulation<D>::~Simulation() {
  std::signal(SIGINT, impl_->old_int);
  std::signal(SIGTERM, impl_->old_term);
}

template <int D>
RunSummary Simulation<D>::run() {
  Impl& s = *impl_;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  double& next_snapshot = s.next_snapshot;
  double last_progress = 0.0, last_checkpoint_wall = 0.0;
  auto finish = [&](const std::string& status) {
    s.summary.status = status;
    s.summary.steps = s.step;
    s.summary.end_time = s.t;
    s.summary.wall_seconds = s.wall_before + elapsed();
    s.summary.particle_steps_per_second =
        s.summary.wall_seconds > 0 ? double(s.summary.particles) * s.step / s.summary.wall_seconds : 0.0;
    const RunDescription run{s.case_name, s.scheme.name(), s.linear_solver->description(), s.nranks};
    // The final state, failed or not, is a checkpoint. Its history leaves out the end-of-run snapshot: a run
    // continued from it goes on as if it had not stopped (that snapshot's slot is rewritten).
    // The checkpoint first and apart from the rest: on a nearly full disk it is the file that matters.
    std::exception_ptr failed;
    try {
      s.write_checkpoint_of(s.state(s.summary.wall_seconds));
    } catch (...) {
      failed = std::current_exception();
    }
    s.output->finish(s.summary, run, s.escaped, s.domain->repartitions(), s.timers, s.ps, s.t, s.step);
    if (failed) std::rethrow_exception(failed);
  };
  try {
    if (s.restart_from.empty()) {
      if (s.energy_budget) s.output->log_energy(s.step, s.t, s.energy_record());  // the start: no work yet
      s.output->write_snapshot(s.ps, s.t, s.step);
      if (next_snapshot >= 0) next_snapshot += s.snapshot_interval;
    }
    while (s.t < s.end_time - 1e-12 && (s.max_steps < 0 || s.step < s.max_steps)) {
      s.timers.new_step();
      const auto step_start = std::chrono::steady_clock::now();
      PhaseRegions region("mpsflow::step");
      const double dt = std::min(s.choose_dt(), s.end_time - s.t);
      s.advance(dt);
      region.enter("mpsflow::check");
      s.remove_escaped();
      s.check_state();
      s.timers.mark();
      region.enter("mpsflow::output");
      s.output->sample_probes(s.ps, s.t);
      if (next_snapshot >= 0 && s.t >= next_snapshot - 1e-12 && s.t < s.end_time - 1e-12) {
        s.output->write_snapshot(s.ps, s.t, s.step);
        next_snapshot += s.snapshot_interval;
      }
      s.timers.charge(Component::Output);
      s.summary.ppe_iterations += s.last_solve.iterations;
      s.summary.max_ppe_iterations = std::max(s.summary.max_ppe_iterations, s.last_solve.iterations);
      s.output->log_step(s.step, s.t, dt, s.last_solve, s.last_system, s.timers,
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count(), s.ps);
      if (s.energy_budget) s.output->log_energy(s.step, s.t, s.energy_record());
      // Checkpoints by simulated time, and by wall time as rank 0's clock says (every rank takes it together).
      bool due = s.next_checkpoint >= 0 && s.t >= s.next_checkpoint - 1e-12 && s.t < s.end_time - 1e-12;
      if (due) s.next_checkpoint += s.checkpoint_interval;
      if (s.checkpoint_wall_seconds > 0) {
        int by_wall = s.root && elapsed() - last_checkpoint_wall >= s.checkpoint_wall_seconds;
        if (s.nranks > 1) by_wall = global_max(s.mpi, by_wall);
        due = due || (by_wall && s.t < s.end_time - 1e-12);
      }
      if (due) {
        region.enter("mpsflow::checkpoint");
        s.timers.mark();
        s.write_checkpoint_of(s.state(s.wall_before + elapsed()));
        s.timers.charge(Component::Output);
        last_checkpoint_wall = elapsed();
      }
      // A signal on any rank stops every rank at the end of this step; so does an output directory that is
      // gone (open logs would go on writing into deleted files, and nothing later could be written).
      int stop = int(g_stop_signal) + (s.root && !fs::is_directory(s.out_dir) ? 1000 : 0);
      if (s.nranks > 1) stop = global_max(s.mpi, stop);
      if (stop >= 1000)
        throw CollectiveError("the output directory " + s.out_dir.string() + " vanished at step " +
                              std::to_string(s.step) + " (t = " + fmt(s.t) + " s); nothing more can be written");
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
    const std::exception_ptr failure = std::current_exception();
    try {
      finish(std::string("failed: ") + e.what());
    } catch (const std::exception& again) {  // e.g. the disk that failed the run fails its last writes too
      if (s.root)
        std::cerr << "mpsflow: the run failed (" << e.what() << ") and its final state could not be written: "
                  << again.what() << "\n";
      std::rethrow_exception(failure);
    }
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
