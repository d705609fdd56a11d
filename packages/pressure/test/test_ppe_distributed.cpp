/// The distributed PPE (run under mpirun on 1, 2 and 3 ranks): an open tank in 2D and 3D, decomposed with
/// Zoltan2 and ghosted by the Laplacian's radius, assembled with ghost columns and solved by Belos + Ifpack2
/// Jacobi across the ranks, against the same tank assembled and solved on one rank:
///  - every owned row holds the same entries (column particle, value) as the one-rank row of that particle;
///  - the solution agrees to 1e-10 relative at a tight tolerance (1e-13).
///  - CG's product (CrsOperator, which imports the ghost columns itself) is Tpetra's apply to a few ulps.
/// Catches: a ghost unknown numbered with the wrong global row, a ghost's role not its owner's, a row missing
/// a neighbour across a rank boundary, a column map out of step with the rows.
#include "TestSupport.hpp"
#include "CrsOperatorCheck.hpp"

#include <Teuchos_DefaultComm.hpp>
#include <Teuchos_DefaultSerialComm.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "mpsflow/parallel/Decomposition.hpp"
#include "mpsflow/pressure/LinearSolver.hpp"
#include "mpsflow/pressure/PressurePoisson.hpp"
#include "mpsflow/scene/Scene.hpp"

using namespace mpsflow;

namespace {



Teuchos::ParameterList tight_cg() {
  Teuchos::ParameterList list;
  list.set("Solver", "CG");
  list.sublist("Solver Parameters").set("Convergence Tolerance", 1e-13);
  list.sublist("Solver Parameters").set("Maximum Iterations", 5000);
  list.set("Preconditioner", "RELAXATION");
  list.sublist("Preconditioner Parameters").set("relaxation: type", "Jacobi");
  return list;
}

/// A source that is no special field: b = 1000 (1 + x + 2 y (+ 3 z)) for every particle.
template <int D>
View<double*> source(const ParticleSet<D>& ps) {
  View<double*> b("rhs", ps.size());
  const auto x = ps.x;
  Kokkos::parallel_for("rhs", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
    double s = 1.0;
    for (int k = 0; k < D; ++k) s += (k + 1) * x(i, k);
    b(i) = 1000.0 * s;
  });
  return b;
}

/// Row of particle id -> {column particle id -> value}.
using RowsById = std::map<long long, std::map<long long, double>>;

RowsById rows_by_id(const PressureSystem& sys, const View<long long*>& id_view, Index n) {
  auto rp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sys.A.row_ptr);
  auto ci = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sys.A.col_ind);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sys.A.values);
  auto row_of = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sys.row_of_particle);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id_view);
  std::map<int, long long> id_of_col;
  for (Index i = 0; i < n; ++i)
    if (row_of(i) >= 0) id_of_col[row_of(i)] = id(i);
  RowsById rows;
  for (int r = 0; r < sys.A.num_rows(); ++r)
    for (size_t k = rp(r); k < rp(r + 1); ++k) rows[id_of_col.at(r)][id_of_col.at(ci(k))] = v(k);
  return rows;
}

/// Ghost roles := their owners' roles (Decomposition::refresh). Returns whether they were already equal.
template <int D>
bool sync_ghost_roles(const Decomposition<D>& dec, const ParticleSet<D>& ps, View<int*> role) {
  auto before = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role);
  dec.refresh(role, ps.num_owned);
  auto after = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role);
  bool same = true;
  for (Index i = ps.num_owned; i < ps.size(); ++i) same = same && before(i) == after(i);
  return same;
}

template <int D>
void run(LaplacianModel lap, bool closed) {
  const std::string what = std::to_string(D) + (lap == LaplacianModel::HL ? "D HL" : "D standard") +
                           (closed ? " PPE, closed full tank: " : " PPE, open tank: ");
  auto comm = Teuchos::DefaultComm<int>::getComm();
  const int size = comm->getSize();
  SceneDescription s;
  s.d0 = D == 3 ? 0.05 : 0.025;
  const double L = D == 3 ? 0.5 : 1.0;
  s.tank_size = {L, D == 3 ? 0.4 : 0.5, D == 3 ? 0.4 : 0.0};
  s.open_top = !closed;
  const double top = closed ? (D == 3 ? 0.4 : 0.5) : (D == 3 ? 0.3 : 0.4);
  s.water.push_back({{0, 0, 0}, {L, D == 3 ? 0.4 : top, D == 3 ? top : 0}, "Scene/Water"});
  Scheme sch;
  sch.laplacian = lap;
  sch.re_number_density = sch.re_gradient = sch.re_laplacian = sch.re_source = 2.1 * s.d0;
  const ParticleSet<D> full = to_particle_set<D>(build_particles(s, D, sch.max_radius()));
  Operators<D> ops(sch, s.d0);
  const auto a = ops.laplacian_coefficient();
  const double threshold = 0.97 * ops.constants().n0_number_density;

  // One rank: the whole tank on this rank alone.
  ParticleSet<D> one = full;
  NeighborSearch<D> search;
  const NeighborList nl1 = search.build(one, sch.max_radius());
  ops.number_density(one, nl1, one.n);
  View<int*> role1 = PressurePoisson<D>::classify(one, one.n, threshold, false);
  const int pinned = PressurePoisson<D>::pin_isolated_clusters(one, nl1, a, role1);
  PressureSystem sys1 = PressurePoisson<D>::assemble(one, nl1, a, role1, source(one));
  Teuchos::ParameterList l1 = tight_cg();
  LinearSolver solver1(Teuchos::rcp(new Teuchos::SerialComm<int>()), l1);
  const auto res1 = solver1.solve(sys1.A, sys1.b, sys1.x);
  PressurePoisson<D>::scatter(sys1, one.p);
  const RowsById rows1 = rows_by_id(sys1, one.id, one.size());
  std::map<long long, double> p1;
  {
    auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), one.p);
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), one.id);
    for (Index i = 0; i < one.size(); ++i) p1[id(i)] = p(i);
  }
  test::check_all_ranks(res1.converged && pinned == (closed ? 1 : 0),
            what + "one-rank reference: " + std::to_string(sys1.num_unknowns) + " unknowns, " +
                std::to_string(pinned) + " cluster(s) pinned, " + std::to_string(res1.iterations) + " iterations");

  // N ranks: every rank starts with every size-th particle, Zoltan2 cuts, ghosts within the largest radius.
  ParticleSet<D> ps;
  {
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), full.id);
    std::vector<int> mine;
    for (Index i = 0; i < full.size(); ++i)
      if (id(i) % size == comm->getRank()) mine.push_back(i);
    ps = ParticleSet<D>(Index(mine.size()));
    auto fx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), full.x);
    auto fk = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), full.kind);
    auto x = Kokkos::create_mirror_view(ps.x);
    auto kind = Kokkos::create_mirror_view(ps.kind);
    auto pid = Kokkos::create_mirror_view(ps.id);
    for (size_t s2 = 0; s2 < mine.size(); ++s2) {
      for (int k = 0; k < D; ++k) x(s2, k) = fx(mine[s2], k);
      kind(s2) = fk(mine[s2]);
      pid(s2) = id(mine[s2]);
    }
    Kokkos::deep_copy(ps.x, x);
    Kokkos::deep_copy(ps.kind, kind);
    Kokkos::deep_copy(ps.id, pid);
  }
  Decomposition<D> dec(comm);
  dec.partition(ps);
  dec.build_ghosts(ps, sch.max_radius());
  const NeighborList nl = search.build(ps, sch.max_radius());
  ops.number_density(ps, nl, ps.n);
  dec.refresh(ps.n, ps.num_owned);  // a ghost's own neighbours reach beyond the halo: its owner's value
  View<int*> role = PressurePoisson<D>::classify(ps, ps.n, threshold, false);
  test::check_all_ranks(sync_ghost_roles(dec, ps, role), what + "every ghost's role from its refreshed number density is its owner's");
  // The run's order: global rows (owned unknowns in index order after this rank's offset; ghosts learn theirs
  // from their owners), the system, the cluster search on its couplings, and a second assembly after a pin.
  auto refresh = [&](const View<double*>& v) { dec.refresh(v, ps.num_owned); };
  auto assemble = [&]() {
    View<double*> gid;
    const long long offset = PressurePoisson<D>::number_rows_across_ranks(ps, role, MPI_COMM_WORLD, refresh, gid);
    return PressurePoisson<D>::assemble(ps, nl, a, role, source(ps), gid, offset);
  };
  PressureSystem sys = assemble();
  int rounds = 0;
  const int pinned_n =
      PressurePoisson<D>::pin_isolated_clusters_of_system(sys, ps, role, MPI_COMM_WORLD, refresh, &rounds);
  test::check_all_ranks(pinned_n == pinned, what + std::to_string(pinned_n) + " cluster(s) pinned across the ranks (" +
                                    std::to_string(rounds) + " rounds), as on one rank");
  if (pinned_n > 0) {
    sync_ghost_roles(dec, ps, role);  // the pinned particle's ghosts are Dirichlet too
    sys = assemble();
  }
  const RowsById rows = rows_by_id(sys, ps.id, ps.size());
  bool same_rows = true;
  double worst = 0.0;
  for (const auto& [rid, row] : rows) {
    const auto it = rows1.find(rid);
    if (it == rows1.end() || it->second.size() != row.size()) {
      same_rows = false;
      break;
    }
    for (const auto& [cid, v] : row) {
      const auto jt = it->second.find(cid);
      if (jt == it->second.end()) {
        same_rows = false;
        break;
      }
      worst = std::max(worst, std::abs(v - jt->second) / std::abs(it->second.at(rid)));
    }
  }
  long long rows_here = static_cast<long long>(rows.size()), rows_all = 0;
  MPI_Allreduce(&rows_here, &rows_all, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  test::check_all_ranks(same_rows && worst < 1e-14 && rows_all == sys1.num_unknowns,
            what + "every owned row equals the one-rank row of its particle (" + std::to_string(rows_all) +
                " rows over all ranks, largest difference " + test::str(worst) + " of the diagonal)");

  test::check_crs_operator(comm, sys.A, what);

  Teuchos::ParameterList l = tight_cg();
  LinearSolver solver(comm, l);
  const auto res = solver.solve(sys.A, sys.b, sys.x);
  PressurePoisson<D>::scatter(sys, ps.p);
  auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  double pmax = 0.0, diff = 0.0;
  for (const auto& e : p1) pmax = std::max(pmax, std::abs(e.second));
  for (Index i = 0; i < ps.num_owned; ++i) diff = std::max(diff, std::abs(p(i) - p1.at(id(i))));
  double all_diff = 0.0;
  MPI_Allreduce(&diff, &all_diff, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  test::check_all_ranks(res.converged && all_diff <= 1e-10 * pmax,
            what + "solved on " + std::to_string(size) + " rank(s) in " + std::to_string(res.iterations) +
                " iterations (one rank: " + std::to_string(res1.iterations) + "); largest pressure difference " +
                test::str(all_diff / pmax) + " of max |p| <= 1e-10");
}

}  // namespace

int main(int argc, char** argv) {
  test::Session session(argc, argv, 1);
  for (bool closed : {false, true})
    for (auto lap : {LaplacianModel::Standard, LaplacianModel::HL}) {
      run<2>(lap, closed);
      run<3>(lap, closed);
    }
  return session.result();
}
