/// The domain decomposition on 1, 2 and 3 ranks (run under mpirun), in 2D and 3D, on a set of particles whose
/// every field is a known function of its id, so that a particle that arrives with another's data is seen:
///  - partition: every particle owned exactly once, inside its owner's box, fields intact, weighted load
///    balanced (fluid counts more than solids);
///  - ghosts: each rank's ghosts are exactly the other ranks' particles within the halo of its box
///    (against a brute-force search over every particle of every rank), with their owners' fields;
///  - refresh: fields the owners change reach the ghosts in place;
///  - migration: 40 steps of random motion with a repartition every 10, none lost or duplicated, fields
///    travelling with their ids.
/// Catches: a box rule that gives a point two owners or none, a ghost missed across a corner, a refresh
/// that fills the wrong slots, a migration that drops the last particle of a send group.
#include "TestSupport.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include <Teuchos_DefaultComm.hpp>

#include "mpsflow/parallel/Decomposition.hpp"

using namespace mpsflow;

namespace {



/// A reproducible value in [0, 1) from (id, salt).
double hash01(long long id, long long salt) {
  std::uint64_t h = std::uint64_t(id) * 0x9E3779B97F4A7C15ull + std::uint64_t(salt) * 0xBF58476D1CE4E5B9ull;
  h ^= h >> 31;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 29;
  return double(h >> 11) / double(1ull << 53);
}

double field_p(long long id, int version) { return 0.5 * double(id) + 1000.0 * version; }
double field_n(long long id) { return 3.0 + 1e-3 * double(id); }
double field_u(long long id, int k) { return 1e-3 * double(id) * (k + 1); }
int field_kind(const double* x) { return x[0] < 0.15 ? kind_id(Kind::Wall) : kind_id(Kind::Fluid); }

/// The particles of id = rank, rank + size, ...: positions in the unit box, every field from the id.
template <int D>
ParticleSet<D> initial_set(long long total, int rank, int size) {
  std::vector<long long> mine;
  for (long long id = rank; id < total; id += size) mine.push_back(id);
  ParticleSet<D> ps(Index(mine.size()));
  auto x = Kokkos::create_mirror_view(ps.x);
  auto u = Kokkos::create_mirror_view(ps.u);
  auto p = Kokkos::create_mirror_view(ps.p);
  auto n = Kokkos::create_mirror_view(ps.n);
  auto kind = Kokkos::create_mirror_view(ps.kind);
  auto id = Kokkos::create_mirror_view(ps.id);
  for (size_t s = 0; s < mine.size(); ++s) {
    double xi[D];
    for (int k = 0; k < D; ++k) xi[k] = x(s, k) = hash01(mine[s], k);
    for (int k = 0; k < D; ++k) u(s, k) = field_u(mine[s], k);
    p(s) = field_p(mine[s], 0);
    n(s) = field_n(mine[s]);
    kind(s) = field_kind(xi);
    id(s) = mine[s];
  }
  Kokkos::deep_copy(ps.x, x);
  Kokkos::deep_copy(ps.u, u);
  Kokkos::deep_copy(ps.p, p);
  Kokkos::deep_copy(ps.n, n);
  Kokkos::deep_copy(ps.kind, kind);
  Kokkos::deep_copy(ps.id, id);
  return ps;
}

/// Every rank's owned (id, position), gathered on every rank.
template <int D>
void gather_owned(const ParticleSet<D>& ps, std::vector<long long>& ids, std::vector<double>& xs,
                  std::vector<int>& owner) {
  int size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  const int n = ps.num_owned;
  std::vector<long long> my_ids(n);
  std::vector<double> my_x(size_t(n) * D);
  for (int i = 0; i < n; ++i) {
    my_ids[i] = id(i);
    for (int k = 0; k < D; ++k) my_x[size_t(i) * D + k] = x(i, k);
  }
  std::vector<int> counts(size), displ(size + 1, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (int r = 0; r < size; ++r) displ[r + 1] = displ[r] + counts[r];
  ids.resize(displ[size]);
  owner.resize(displ[size]);
  MPI_Allgatherv(my_ids.data(), n, MPI_LONG_LONG, ids.data(), counts.data(), displ.data(), MPI_LONG_LONG,
                 MPI_COMM_WORLD);
  for (int r = 0; r < size; ++r)
    for (int s = displ[r]; s < displ[r + 1]; ++s) owner[s] = r;
  std::vector<int> cx(size), dx(size);
  for (int r = 0; r < size; ++r) {
    cx[r] = counts[r] * D;
    dx[r] = displ[r] * D;
  }
  xs.resize(size_t(displ[size]) * D);
  MPI_Allgatherv(my_x.data(), n * D, MPI_DOUBLE, xs.data(), cx.data(), dx.data(), MPI_DOUBLE, MPI_COMM_WORLD);
}

/// Owned particles: all present once, in their box, with the fields of their id (pressure of `version`).
template <int D>
bool owned_consistent(const Decomposition<D>& dec, const ParticleSet<D>& ps, long long total, int version,
                      std::string* why) {
  std::vector<long long> ids;
  std::vector<double> xs;
  std::vector<int> owner;
  gather_owned(ps, ids, xs, owner);
  std::set<long long> unique(ids.begin(), ids.end());
  if (ids.size() != size_t(total) || unique.size() != size_t(total) || *unique.begin() != 0 ||
      *unique.rbegin() != total - 1) {
    *why = "ids: " + std::to_string(ids.size()) + " owned, " + std::to_string(unique.size()) + " distinct of " +
           std::to_string(total);
    return false;
  }
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
  auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
  auto n = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.n);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  const auto& box = dec.regions()[dec.rank()];
  for (Index i = 0; i < ps.num_owned; ++i) {
    double xi[D];
    for (int k = 0; k < D; ++k) xi[k] = x(i, k);
    bool ok = box.contains(xi) && p(i) == field_p(id(i), version) && n(i) == field_n(id(i));
    for (int k = 0; k < D; ++k) ok = ok && u(i, k) == field_u(id(i), k);
    if (!ok) {
      *why = "particle id " + std::to_string(id(i)) + " outside its box or with another's fields";
      return false;
    }
  }
  return true;
}

/// Ghosts: exactly the other ranks' particles within `halo` of this rank's box, each with its owner's fields.
template <int D>
bool ghosts_exact(const Decomposition<D>& dec, const ParticleSet<D>& ps, double halo, int version, long long* count) {
  std::vector<long long> ids;
  std::vector<double> xs;
  std::vector<int> owner;
  gather_owned(ps, ids, xs, owner);
  const auto& box = dec.regions()[dec.rank()];
  std::map<long long, std::vector<double>> expect;
  for (size_t s = 0; s < ids.size(); ++s)
    if (owner[s] != dec.rank() && box.distance2(&xs[s * D]) < halo * halo)
      expect[ids[s]] = std::vector<double>(&xs[s * D], &xs[s * D] + D);
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
  auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  std::set<long long> got;
  bool fields = true;
  for (Index g = ps.num_owned; g < ps.size(); ++g) {
    got.insert(id(g));
    const auto it = expect.find(id(g));
    if (it == expect.end()) continue;
    for (int k = 0; k < D; ++k) fields = fields && x(g, k) == it->second[k] && u(g, k) == field_u(id(g), k);
    fields = fields && p(g) == field_p(id(g), version);
  }
  std::set<long long> want;
  for (const auto& e : expect) want.insert(e.first);
  *count = ps.num_ghost;
  return fields && got == want && size_t(ps.num_ghost) == got.size();
}

/// Sets every owned pressure to field_p(id, version).
template <int D>
void set_pressure(ParticleSet<D>& ps, int version) {
  auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  for (Index i = 0; i < ps.num_owned; ++i) p(i) = field_p(id(i), version);
  Kokkos::deep_copy(ps.p, p);
}

/// Moves every owned particle by up to `step` in each direction (reflected into the unit box).
template <int D>
void move(ParticleSet<D>& ps, int iteration, double step) {
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  for (Index i = 0; i < ps.num_owned; ++i)
    for (int k = 0; k < D; ++k) {
      double v = x(i, k) + step * (2.0 * hash01(id(i), 100 + 7 * iteration + k) - 1.0);
      if (v < 0.0) v = -v;
      if (v >= 1.0) v = 2.0 - v - 1e-12;
      x(i, k) = v;
    }
  Kokkos::deep_copy(ps.x, x);
}

template <int D>
void run(long long total) {
  const std::string tag = std::to_string(D) + "D, " + std::to_string(total) + " particles: ";
  auto comm = Teuchos::DefaultComm<int>::getComm();
  const int rank = comm->getRank(), size = comm->getSize();
  ParticleSet<D> ps = initial_set<D>(total, rank, size);
  Decomposition<D> dec(comm);
  dec.partition(ps);
  std::string why;
  bool ok = owned_consistent(dec, ps, total, 0, &why);
  test::check_all_ranks(ok, tag + "after the partition every particle is owned once, in its box, fields intact" +
                    (ok ? "" : " (" + why + ")"));
  const double imb = dec.imbalance(ps);
  test::check_all_ranks(imb <= 1.1, tag + "weighted imbalance " + test::str(imb) + " <= 1.1");
  // Fluid weighs 1 and solids 0.2: where a cut is made through walls the ranks differ in particle count.
  int owned = ps.num_owned, max_owned = 0;
  MPI_Allreduce(&owned, &max_owned, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (rank == 0) std::cout << "  largest owned count " << max_owned << " of " << total << " on " << size << " ranks\n";

  const double halo = 0.08;
  dec.build_ghosts(ps, halo);
  long long nghost = 0;
  ok = ghosts_exact(dec, ps, halo, 0, &nghost);
  long long all_ghosts = 0;
  MPI_Allreduce(&nghost, &all_ghosts, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  test::check_all_ranks(ok && (size == 1 ? all_ghosts == 0 : all_ghosts > 0),
            tag + "ghosts equal the brute-force halo set with their owners' fields (" + std::to_string(all_ghosts) +
                " ghosts over all ranks)");

  set_pressure(ps, 1);
  dec.refresh(ps);
  ok = ghosts_exact(dec, ps, halo, 1, &nghost);
  test::check_all_ranks(ok, tag + "a refresh brings the owners' new pressures to the ghosts in place");

  long long sent = 0;
  bool kept = true;
  for (int it = 1; it <= 40; ++it) {
    move(ps, it, 0.03);
    set_pressure(ps, it + 1);
    sent += (it % 10 == 0) ? dec.partition(ps) : dec.migrate(ps);
    kept = kept && owned_consistent(dec, ps, total, it + 1, &why);
    if (!kept) break;
    if (it % 5 == 0) {
      dec.build_ghosts(ps, halo);
      kept = ghosts_exact(dec, ps, halo, it + 1, &nghost);
      if (!kept) {
        why = "ghosts wrong after migration " + std::to_string(it);
        break;
      }
    }
  }
  long long all_sent = 0;
  MPI_Allreduce(&sent, &all_sent, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  test::check_all_ranks(kept && (size == 1 ? all_sent == 0 : all_sent > 0),
            tag + "40 migrations (repartition every 10): none lost or duplicated, fields travel with ids (" +
                std::to_string(all_sent) + " particles moved between ranks)" + (kept ? "" : " (" + why + ")"));
}

}  // namespace

int main(int argc, char** argv) {
  test::Session session(argc, argv, 1);
  run<2>(3000);
  run<3>(4000);
  return session.result();
}
