#pragma once
/// \file PressurePoisson.hpp
/// \brief The pressure Poisson equation on particles: roles (unknown, Dirichlet, excluded), unknown
/// numbering on device, detection of clusters with no Dirichlet particle, and assembly of A = -L as a
/// device CSR (count, scan, fill, sort).
#include <Kokkos_Core.hpp>
#include <mpi.h>

#include <array>
#include <cmath>
#include <map>
#include <vector>
#include <stdexcept>
#include <type_traits>

#include "mpsflow/core/LinearAlgebraTypes.hpp"
#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/neighbor/NeighborList.hpp"
#include "mpsflow/operators/Operators.hpp"

namespace mpsflow {

/// A particle's part in the PPE.
enum class PressureRole : int {
  Unknown = 0,    ///< a row of the matrix
  Dirichlet = 1,  ///< p = 0: free surface, or the pinned (highest) particle of a cluster with no Dirichlet neighbour
  Excluded = 2    ///< dummy particles: number density only
};
KOKKOS_INLINE_FUNCTION constexpr int role_id(PressureRole r) { return static_cast<int>(r); }

/// One assembled PPE: A p = b over the unknown particles.
struct PressureSystem {
  DeviceCsr A;
  View<double*> b;
  View<double*> x;               ///< initial guess (last pressure), then the solution
  View<int*> row_of_particle;    ///< the local column of each particle (rows first, then ghost unknowns), -1 if none
  View<int*> particle_of_row;    ///< the particle of each local column: the rows, then the ghost unknowns' columns
  View<int*> touches_dirichlet;  ///< per row: 1 where the row's particle has a Dirichlet neighbour with a(r) > 0
  int num_unknowns = 0;
  int num_dirichlet = 0;
  int pinned_clusters = 0;       ///< clusters with no Dirichlet particle, each pinned at one particle
  int cluster_rounds = 0;        ///< rounds of the cluster search's cross-rank merge (1 on one rank)
  int cluster_sweeps = 0;        ///< passes over the entries of the system's cluster search (this rank's; its
                                 ///< union-find takes one; 0 where cluster_tops proved it could find nothing)
  long long cluster_tops = 0;    ///< rows over all ranks that could top an isolated cluster (cluster_tops)
  View<double*> dirichlet_value;  ///< per particle, p of a Dirichlet particle; empty: every Dirichlet p is 0
};

/// The PPE's work arrays, kept from step to step (issue 13: no allocation in the step's hot path). A run holds
/// one and passes it to every call; the views a call returns (roles, the system) live in its buffers and are
/// overwritten by the next step's call. Without one, each call allocates its own.
struct PressureWorkspace {
  Scratch<int*> role{"mpsflow::PPE::role"};
  // cluster search
  Scratch<int*> label{"mpsflow::PPE::cluster_label"};
  Scratch<int*> touches{"mpsflow::PPE::touches_dirichlet"};
  Scratch<int*> coupled_count{"mpsflow::PPE::cluster_count"};
  Scratch<int*> coupled_start{"mpsflow::PPE::cluster_start"};
  Scratch<int*> coupled{"mpsflow::PPE::cluster_coupled"};
  Scratch<int*> has_dirichlet{"mpsflow::PPE::cluster_has_dirichlet"};
  Scratch<double*> lowest_id{"mpsflow::PPE::cluster_lowest_id"};
  Scratch<double*> pin_key{"mpsflow::PPE::cluster_pin_key"};
  Scratch<double*> touch{"mpsflow::PPE::cluster_touch"};
  Scratch<double*> lent_id{"mpsflow::PPE::lent_id"};
  Scratch<double*> lent_touch{"mpsflow::PPE::lent_touch"};
  // assembly
  Scratch<double*> global_row{"mpsflow::PPE::global_row"};
  Scratch<int*> row_of_particle{"mpsflow::PPE::row_of_particle"};
  Scratch<int*> particle_of_row{"mpsflow::PPE::particle_of_row"};
  Scratch<int*> touches_dirichlet{"mpsflow::PPE::touches_dirichlet_row"};
  Scratch<size_t*> row_ptr{"mpsflow::PPE::row_ptr"};
  Scratch<LocalOrdinal*> col_ind{"mpsflow::PPE::col_ind"};
  Scratch<double*> values{"mpsflow::PPE::values"};
  Scratch<double*> b{"mpsflow::PPE::b"};
  Scratch<double*> x{"mpsflow::PPE::x"};
  // the last assembled system's sparsity pattern, for its stamp (DeviceCsr::pattern)
  Scratch<size_t*> pattern_row_ptr{"mpsflow::PPE::pattern_row_ptr"};
  const void* pattern_buffers[2] = {nullptr, nullptr};  ///< the row_ptr and col_ind buffers it is in
  std::vector<GlobalOrdinal> pattern_gids;              ///< its columns' global ids (several ranks)
  int pattern_rows = -1;
  long long pattern_stamp = -1;
};

template <int D>
class PressurePoisson {
 public:
  /// The longest row whose pattern the assembly compares with the last system's (3D at re = 2.1 d0: 33 entries).
  static constexpr int kComparedRow = 160;
  /// Free-surface rule: fluid (and, when walls_in_ppe, wall) particles with n* < threshold are Dirichlet;
  /// dummies, and walls otherwise, are excluded.
  /// With `count` (neighbour counts, not empty), a particle with count < count_threshold is Dirichlet too.
  static View<int*> classify(const ParticleSet<D>& ps, const View<double*>& n_star, double threshold,
                             bool walls_in_ppe = true, const View<int*>& count = View<int*>(),
                             double count_threshold = 0.0, PressureWorkspace* ws = nullptr) {
    PressureWorkspace local;
    View<int*> role = (ws ? *ws : local).role.get(ps.size());  // every entry written below
    const auto kind = ps.kind;
    const bool by_count = count.extent(0) > 0;
    Kokkos::parallel_for("mpsflow::PPE::classify", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (kind(i) == kind_id(Kind::Dummy) || (!walls_in_ppe && kind(i) == kind_id(Kind::Wall)))
        role(i) = role_id(PressureRole::Excluded);
      else
        role(i) = n_star(i) < threshold || (by_count && count(i) < count_threshold) ? role_id(PressureRole::Dirichlet)
                                                                                   : role_id(PressureRole::Unknown);
    });
    return role;
  }

  /// The connected clusters of unknowns (coupled by a(r) > 0) among all particles of `ps`: label(i) = the lowest
  /// index of i's cluster (-1 for a non-unknown), touches(i) = 1 where i has a Dirichlet neighbour. Returns the
  /// sweeps taken.
  static int label_clusters(const ParticleSet<D>& ps, const NeighborList& nl, const LaplacianCoefficient& a_of,
                            const View<int*>& role, View<int*> label, View<int*> touches, PressureWorkspace& ws) {
    const Index n = ps.size();
    const auto x = ps.x;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const int U = role_id(PressureRole::Unknown), B = role_id(PressureRole::Dirichlet);
    // One pass over the pairs: each unknown's coupled unknown neighbours (a(r) > 0) into a compact list, and
    // whether it touches a Dirichlet particle. The sweeps then read only that list: no distance, no role test.
    // Without the zero-fill: every entry that is read is written first (count(n) is never read).
    View<int*> count = ws.coupled_count.get(n + 1);
    Kokkos::parallel_for("mpsflow::PPE::cluster_init", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      label(i) = role(i) == U ? i : -1;
      int t = 0, c = 0;
      if (role(i) == U)
        for (int k = off(i); k < off(i + 1); ++k) {
          const int j = nb(k);
          if (role(j) != U && role(j) != B) continue;
          const Vec<D> r = difference<D>(x, i, j);
          if (a_of(Kokkos::Experimental::sqrt(dot(r, r))) <= 0.0) continue;
          if (role(j) == B) t = 1;
          else ++c;
        }
      touches(i) = t;
      count(i) = c;
    });
    View<int*> start = ws.coupled_start.get(n + 1);
    Kokkos::parallel_scan("mpsflow::PPE::cluster_scan", RangePolicy(0, n + 1),
                          KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
                            const int v = i < n ? count(i) : 0;
                            if (final) start(i) = acc;
                            acc += v;
                          });
    int total = 0;
    Kokkos::deep_copy(total, Kokkos::subview(start, n));
    View<int*> coupled = ws.coupled.get(total);
    Kokkos::parallel_for("mpsflow::PPE::cluster_fill", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      if (role(i) != U) return;
      int s = start(i);
      for (int k = off(i); k < off(i + 1); ++k) {
        const int j = nb(k);
        if (role(j) != U) continue;
        const Vec<D> r = difference<D>(x, i, j);
        if (a_of(Kokkos::Experimental::sqrt(dot(r, r))) > 0.0) coupled(s++) = j;
      }
    });
    // Min-label propagation with pointer jumping; converges to the lowest index of each cluster whatever
    // the thread schedule, since labels only decrease. Labels other threads may lower are read with relaxed
    // atomic loads (a plain load on x86; a fetch-and-add of 0 locked the cache line at every read).
    int sweeps = 0;
    int changed = 1;
    while (changed > 0) {
      ++sweeps;
      changed = 0;
      Kokkos::parallel_reduce(
          "mpsflow::PPE::cluster_sweep", RangePolicy(0, n),
          KOKKOS_LAMBDA(const int i, int& c) {
            if (role(i) != U) return;
            int m = Kokkos::Impl::atomic_load(&label(i));
            const int mine = m;
            for (int k = start(i); k < start(i + 1); ++k) {
              const int lj = Kokkos::Impl::atomic_load(&label(coupled(k)));
              if (lj < m) m = lj;
            }
            const int lm = Kokkos::Impl::atomic_load(&label(m));  // pointer jumping
            if (lm < m) m = lm;
            if (m < mine) {
              Kokkos::atomic_fetch_min(&label(i), m);
              ++c;
            }
          },
          changed);
    }
    return sweeps;
  }

  /// Which particle of an isolated cluster is pinned (made Dirichlet; its value, 0 or a lid's, is the run's:
  /// Simulation's set_pin_values): its highest, to `band` (the run: d0/2; the
  /// lowest id among the cluster's particles in its highest occupied band of heights), as the cluster's lowest
  /// key. One double a particle, an integer below 2^53 (so exact, and the same on 1 rank as on N: the top and
  /// the largest id are over all ranks): bands below the top * 2^B + id, B the bits of the largest id; a band
  /// below range / 2^(52 - B) (0: the finest) is widened to that. Why a band: at rest a layer's particles
  /// differ in height by round-off, and the highest to the last bit changed from step to step among them; a
  /// pin that moves about the top layer every step (with the mean source out, it should not matter) let a
  /// closed, full 3D tank blow up at 4.57 s, a pin that stays held it 5 s.
  /// Why the highest: the cluster's pressure is fixed only up to a constant, and the pin sets it. A pin at the
  /// bottom (the lowest id, as before) makes every pressure above it negative: hydrostatic from 0 at the
  /// floor. CMPS with the surface reference reads max(p, 0) (doc/theory.md), so such a cluster feels no
  /// pressure at all and falls: a closed, full 2D tank blew up at t = 0.03 s. Pinned at its top, the pressure
  /// below it is that of a free surface there, p >= 0 at rest, and the same tank holds still for 10 s (ctest
  /// still_water_closed_*); a droplet pressed on a wall is pinned where its free surface most likely is.
  static View<double*> pin_keys(const ParticleSet<D>& ps, MPI_Comm comm, PressureWorkspace& w, double band = 0.0) {
    const Index n = ps.size();
    const auto x = ps.x;
    const auto id = ps.id;
    double local[3] = {-1e300, -1e300, 0.0}, global[3];  // the highest z, minus the lowest, the largest id
    Kokkos::parallel_reduce(
        "mpsflow::PPE::pin_key_top", RangePolicy(0, ps.num_owned),
        KOKKOS_LAMBDA(const int i, double& m) { m = x(i, D - 1) > m ? x(i, D - 1) : m; }, Kokkos::Max<double>(local[0]));
    Kokkos::parallel_reduce(
        "mpsflow::PPE::pin_key_bottom", RangePolicy(0, ps.num_owned),
        KOKKOS_LAMBDA(const int i, double& m) { m = -x(i, D - 1) > m ? -x(i, D - 1) : m; },
        Kokkos::Max<double>(local[1]));
    Kokkos::parallel_reduce(
        "mpsflow::PPE::pin_key_ids", RangePolicy(0, ps.num_owned),
        KOKKOS_LAMBDA(const int i, double& m) { m = double(id(i)) > m ? double(id(i)) : m; },
        Kokkos::Max<double>(local[2]));
    MPI_Allreduce(local, global, 3, MPI_DOUBLE, MPI_MAX, comm);
    const double top = global[0], range = global[0] + global[1];
    int bits = 1;
    while (bits < 52 && std::ldexp(1.0, bits) <= global[2]) ++bits;
    const double id_scale = std::ldexp(1.0, bits);
    const double levels = std::ldexp(1.0, 52 - bits);  // the most bands the key holds
    const double finest = range / levels;
    const double per_metre = band > finest ? 1.0 / band : (finest > 0.0 ? 1.0 / finest : 0.0);
    View<double*> key = w.pin_key.get(n);
    Kokkos::parallel_for("mpsflow::PPE::pin_key", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      double below = Kokkos::Experimental::floor((top - x(i, D - 1)) * per_metre);
      below = below < 0.0 ? 0.0 : (below > levels ? levels : below);  // a ghost beyond the owned range
      key(i) = below * id_scale + double(id(i));
    });
    return key;
  }

  /// Finds the connected clusters of unknowns (coupled by a(r) > 0) and, for each that touches no
  /// Dirichlet particle, turns its highest particle (pin_keys) into a Dirichlet particle (p = 0), which makes
  /// the matrix nonsingular and leaves it symmetric. Returns the number of clusters pinned. One rank, pair by
  /// pair from the neighbour list: the reference that pin_isolated_clusters_of_system (the run's search, on
  /// the assembled system) is tested against.
  static int pin_isolated_clusters(const ParticleSet<D>& ps, const NeighborList& nl, const LaplacianCoefficient& a_of,
                                   View<int*> role, int* sweeps_out = nullptr, PressureWorkspace* ws = nullptr,
                                   double band = 0.0) {
    const Index n = ps.size();
    PressureWorkspace local;
    PressureWorkspace& w = ws ? *ws : local;
    View<int*> label = w.label.get(n);      // label_clusters writes every entry
    View<int*> touches = w.touches.get(n);  // and these
    const int U = role_id(PressureRole::Unknown), B = role_id(PressureRole::Dirichlet);
    const int sweeps = label_clusters(ps, nl, a_of, role, label, touches, w);
    View<int*> has_dirichlet = w.has_dirichlet.filled(n, 0);
    const View<double*> key = pin_keys(ps, MPI_COMM_SELF, w, band);
    View<double*> lowest = w.lowest_id.filled(n, 1e300);  // per cluster, at its label: its lowest key
    Kokkos::parallel_for("mpsflow::PPE::cluster_dirichlet", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      if (role(i) != U) return;
      if (touches(i)) Kokkos::atomic_fetch_max(&has_dirichlet(label(i)), 1);
      Kokkos::atomic_fetch_min(&lowest(label(i)), key(i));
    });
    int pinned = 0;
    Kokkos::parallel_reduce(
        "mpsflow::PPE::cluster_pin", RangePolicy(0, n),
        KOKKOS_LAMBDA(const int i, int& c) {
          if (role(i) == U && !has_dirichlet(label(i)) && key(i) == lowest(label(i))) {
            role(i) = B;
            ++c;
          }
        },
        pinned);
    if (sweeps_out) *sweeps_out = sweeps;
    return pinned;
  }

  /// Assembles A = -L over the unknowns (Dirichlet neighbours add to the diagonal, and a(r) p_D to b where
  /// their value p_D = dirichlet_value(j) is not 0; excluded ones not at all), b as given per particle, and the
  /// initial guess from the particle pressure. An empty dirichlet_value means p_D = 0 everywhere.
  ///
  /// Rows are the owned unknowns only. On several ranks, ghost unknowns (role Unknown among the ghosts,
  /// whose roles the caller has made their owners') are columns after the owned ones, in ghost order;
  /// `ghost_row_gid` gives each ghost's global row (its owner's `row_gid_offset` + local row) and the matrix
  /// carries every column's global id (`DeviceCsr::column_gids`). On one rank both are left out.
  /// `coupling` (a gradient's pressure-proportional term, Operators::offset_coupling) adds what
  /// add_offset_coupling would, in the same pass.
  static PressureSystem assemble(const ParticleSet<D>& ps, const NeighborList& nl, const LaplacianCoefficient& a_of,
                                 const View<int*>& role, const View<double*>& rhs,
                                 const View<double*>& ghost_row_gid = View<double*>(),
                                 GlobalOrdinal row_gid_offset = 0,
                                 const View<double*>& dirichlet_value = View<double*>(),
                                 PressureWorkspace* ws = nullptr, const OffsetCoupling<D>* coupling = nullptr) {
    PressureWorkspace local;
    PressureWorkspace& w = ws ? *ws : local;
    PressureSystem sys;
    sys.dirichlet_value = dirichlet_value;
    const bool has_value = dirichlet_value.extent(0) > 0;
    const int B = role_id(PressureRole::Dirichlet);
    const Index n = ps.size();
    const Index owned = ps.num_owned;
    const int U = role_id(PressureRole::Unknown), X = role_id(PressureRole::Excluded);
    // Work arrays below come without a zero-fill (the workspace's buffers): each kernel that follows writes every entry.
    sys.row_of_particle = w.row_of_particle.get(n);
    auto row_of = sys.row_of_particle;
    int num_rows = 0, num_dirichlet = 0;
    // Owned unknowns number 0..m-1 (rows); ghost unknowns m, m+1, ... (columns only). row_of is the local
    // column of every particle, -1 where it is none.
    Kokkos::parallel_scan("mpsflow::PPE::number", RangePolicy(0, owned),
                          KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
                            if (final) row_of(i) = role(i) == U ? acc : -1;
                            if (role(i) == U) ++acc;
                          },
                          num_rows);
    int num_ghost_cols = 0;
    const int m = num_rows;
    Kokkos::parallel_scan("mpsflow::PPE::number_ghosts", RangePolicy(owned, n),
                          KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
                            if (final) row_of(i) = role(i) == U ? m + acc : -1;
                            if (role(i) == U) ++acc;
                          },
                          num_ghost_cols);
    if (ps.num_ghost > 0) {
      if (ghost_row_gid.extent(0) < size_t(n))
        throw std::logic_error("PressurePoisson::assemble: ghosts need their global rows (ghost_row_gid)");
      auto hrow = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sys.row_of_particle);
      auto hgid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ghost_row_gid);
      auto hrole = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role);
      sys.A.column_gids.resize(size_t(m) + num_ghost_cols);
      for (int r = 0; r < m; ++r) sys.A.column_gids[r] = row_gid_offset + r;
      for (Index i = owned; i < n; ++i)
        if (hrole(i) == U) {
          if (!(hgid(i) >= 0.0))
            throw std::logic_error("PressurePoisson::assemble: a ghost unknown has no global row");
          sys.A.column_gids[hrow(i)] = GlobalOrdinal(hgid(i));
        }
    }
    Kokkos::parallel_reduce("mpsflow::PPE::count_dirichlet", RangePolicy(0, owned),
                            KOKKOS_LAMBDA(const int i, int& c) { c += role(i) == role_id(PressureRole::Dirichlet); },
                            num_dirichlet);
    sys.num_unknowns = num_rows;
    sys.num_dirichlet = num_dirichlet;
    sys.particle_of_row = w.particle_of_row.get(num_rows + num_ghost_cols);
    sys.touches_dirichlet = w.touches_dirichlet.get(num_rows);
    auto particle_of = sys.particle_of_row;
    auto touches = sys.touches_dirichlet;
    Kokkos::parallel_for("mpsflow::PPE::invert_numbering", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      if (row_of(i) >= 0) particle_of(row_of(i)) = i;
    });

    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const auto dist = nl.distance;
    View<size_t*> row_ptr = w.row_ptr.get(num_rows + 1);
    Kokkos::parallel_for("mpsflow::PPE::count", RangePolicy(0, num_rows), KOKKOS_LAMBDA(const int r) {
      const int i = particle_of(r);
      size_t c = 1;
      for (int k = off(i); k < off(i + 1); ++k) {
        if (role(nb(k)) == U && a_of(dist(k)) > 0.0) ++c;
      }
      row_ptr(r) = c;
    });
    Kokkos::parallel_scan("mpsflow::PPE::scan", RangePolicy(0, num_rows + 1),
                          KOKKOS_LAMBDA(const int r, size_t& acc, const bool final) {
                            const size_t c = r < num_rows ? row_ptr(r) : 0;
                            if (final) row_ptr(r) = acc;
                            acc += c;
                          });
    size_t nnz = 0;
    Kokkos::deep_copy(nnz, Kokkos::subview(row_ptr, num_rows));
    View<LocalOrdinal*> col = w.col_ind.get(nnz);
    // The pattern's stamp (DeviceCsr::pattern): the last system's where this one has the same pattern in the
    // same buffers (its row offsets compared here, its columns by the fill as it writes over the last ones),
    // else a new one. Nearly free: the fill reads each column's old entry on the cache line it writes.
    const bool compare = pattern_comparable(w, ws != nullptr, row_ptr, col, sys.A.column_gids, num_rows);
    View<double*> val = w.values.get(nnz);
    sys.b = w.b.get(num_rows);
    sys.x = w.x.get(num_rows);
    auto b = sys.b;
    auto x0 = sys.x;
    const auto p = ps.p;
    // A gradient's pressure-proportional term (CMPS's, or the standard one's beside the surface) enters the
    // fill pair by pair, as add_offset_coupling would add it afterwards: the same sums, one pass over the pairs.
    const bool coupled = coupling != nullptr;
    const OffsetCoupling<D> oc = coupled ? *coupling : OffsetCoupling<D>{};
    const auto x = ps.x;
    const auto kind = ps.kind;
    // One row's fill, in two versions: with `compared` (std::true_type) it first keeps the last system's columns
    // of the row (the same row offsets: pattern_comparable) and returns whether the row it writes, sorted,
    // differs from them (a row longer than kComparedRow counts as changed); without, it is the plain fill (the
    // stack array and the comparison cost the fill 20 % where nothing can be kept: measured, doc/performance.md).
    auto fill_row = [=] KOKKOS_FUNCTION(const int r, auto compared) -> int {
      constexpr bool Compare = decltype(compared)::value;
      const int i = particle_of(r);
      LocalOrdinal last_row[Compare ? kComparedRow : 1];
      const size_t length = row_ptr(r + 1) - row_ptr(r);
      const bool check = Compare && length <= size_t(kComparedRow);
      if (check)
        for (size_t s = 0; s < length; ++s) last_row[s] = col(row_ptr(r) + s);
      size_t pos = row_ptr(r);
      // The diagonal's slot is taken where its column falls among the entries written so far (before the first
      // column above r): a list in column order (one rank, the particles sorted by cell) then gives a sorted row
      // with no sort. `in_order` says whether it did; the insertion sort below runs only where it did not.
      size_t diag_pos = row_ptr(r + 1);
      LocalOrdinal previous = -1;
      bool in_order = true;
      double diag = 0.0, known = 0.0, coupled_diag = 0.0, coupled_known = 0.0;
      const bool couple = coupled && kind(i) == kind_id(Kind::Fluid);
      int touch = 0;
      for (int k = off(i); k < off(i + 1); ++k) {
        const int j = nb(k);
        bool couples_entry = false;
        double entry = 0.0;  // c_ij r_ij . (G_i - G_j), the term's part of an unknown neighbour's entry
        if (couple) {
          const bool solid = kind(j) != kind_id(Kind::Fluid);
          const double c = oc.pair(dist(k), solid);
          if (c != 0.0) {
            const Vec<D> d = difference<D>(x, i, j);
            double dgi = 0.0, dgj = 0.0;
            for (int q = 0; q < D; ++q) {
              dgi += d[q] * oc.g[q](i);
              dgj += d[q] * oc.g[q](j);
            }
            coupled_diag += 2.0 * c * dgi;
            if (!solid && role(j) == U) {
              couples_entry = true;
              entry = c * (dgi - dgj);
            } else if (!solid && role(j) == B && has_value) {
              coupled_known += 2.0 * c * dgj * dirichlet_value(j);
            }
          }
        }
        if (role(j) == X) continue;
        const double a = a_of(dist(k));
        if (a <= 0.0) continue;
        diag += a;
        touch |= role(j) == B;
        if (has_value && role(j) == B) known += a * dirichlet_value(j);
        if (role(j) == U) {
          const LocalOrdinal cj = row_of(j);
          if (cj > LocalOrdinal(r) && diag_pos == row_ptr(r + 1)) diag_pos = pos++;
          in_order = in_order && cj > previous;
          previous = cj;
          col(pos) = cj;
          double v = -a;
          if (couples_entry) v += entry;
          val(pos) = v;
          ++pos;
        }
      }
      if (diag_pos == row_ptr(r + 1)) diag_pos = pos;  // every column below r: the diagonal last
      col(diag_pos) = r;
      val(diag_pos) = diag;
      if (couple) val(diag_pos) += coupled_diag;
      // A row not in column order is sorted (insertion sort: rows hold a few dozen entries).
      if (!in_order)
        for (size_t s = row_ptr(r) + 1; s < row_ptr(r + 1); ++s) {
          const LocalOrdinal c = col(s);
          const double v = val(s);
          size_t t = s;
          while (t > row_ptr(r) && col(t - 1) > c) {
            col(t) = col(t - 1);
            val(t) = val(t - 1);
            --t;
          }
          col(t) = c;
          val(t) = v;
        }
      b(r) = rhs(i) + known;
      if (couple) b(r) += coupled_known;
      x0(r) = p(i);
      touches(r) = touch;
      bool same = check;
      if (Compare)
        for (size_t s = 0; same && s < length; ++s) same = col(row_ptr(r) + s) == last_row[s];
      return Compare && !same ? 1 : 0;
    };
    int differ = 0;  // rows whose pattern differs from the last system's (where compared)
    if (compare)
      Kokkos::parallel_reduce("mpsflow::PPE::fill_compared", RangePolicy(0, num_rows),
                              KOKKOS_LAMBDA(const int r, int& d) { d += fill_row(r, std::true_type()); }, differ);
    else
      Kokkos::parallel_for("mpsflow::PPE::fill", RangePolicy(0, num_rows),
                           KOKKOS_LAMBDA(const int r) { fill_row(r, std::false_type()); });
    sys.A.row_ptr = row_ptr;
    sys.A.col_ind = col;
    sys.A.values = val;
    if (ws) stamp_pattern(w, compare && differ == 0, sys.A);
    return sys;
  }

  /// Whether a new system's pattern can be compared with the last one's: a workspace, the same rows in the same
  /// buffers, the same columns' global ids and the same row offsets (compared here).
  static bool pattern_comparable(PressureWorkspace& w, bool kept, const View<size_t*>& row_ptr,
                                 const View<LocalOrdinal*>& col, const std::vector<GlobalOrdinal>& gids, int rows) {
    if (!kept || rows != w.pattern_rows || row_ptr.data() != w.pattern_buffers[0] ||
        col.data() != w.pattern_buffers[1] || gids != w.pattern_gids)
      return false;
    const View<size_t*> last = w.pattern_row_ptr.get(size_t(rows) + 1);  // held rows + 1 entries: not regrown
    int differ = 0;
    Kokkos::parallel_reduce("mpsflow::PPE::pattern_rows", RangePolicy(0, rows + 1),
                            KOKKOS_LAMBDA(const int r, int& d) { d += row_ptr(r) != last(r); }, differ);
    return differ == 0;
  }

  /// The system's stamp: the last one where its pattern is the same, else a new one, whose row offsets,
  /// buffers and global ids are kept for the next comparison.
  static void stamp_pattern(PressureWorkspace& w, bool same, DeviceCsr& A) {
    if (!same) {
      const int rows = A.num_rows();
      Kokkos::deep_copy(w.pattern_row_ptr.get(size_t(rows) + 1), A.row_ptr);
      w.pattern_buffers[0] = A.row_ptr.data();
      w.pattern_buffers[1] = A.col_ind.data();
      w.pattern_gids = A.column_gids;
      w.pattern_rows = rows;
      ++w.pattern_stamp;
    }
    A.pattern = w.pattern_stamp;
  }

  /// The connected components of a symmetric CSR's couplings by column: label(c) := the lowest column of c's
  /// component, for the m rows' columns and the columns beyond them that only rows couple to (ghosts; columns
  /// = all of them). Union-find over the columns, each link from a larger root to a smaller one, so that each
  /// component's root is its lowest column whatever the thread schedule. A row starts linked to its first
  /// column (the lowest, the row being sorted) where that is lower; then every coupling to a lower row's
  /// column (the couplings among rows are symmetric: each once) and to every column beyond the rows (from this
  /// side only) unites the two trees; a last pass takes each column to its root. One pass over the entries.
  static void label_csr_clusters(const DeviceCsr& A, const int m, const int columns, const View<int*>& label) {
    const auto row_ptr = A.row_ptr;
    const auto col = A.col_ind;
    Kokkos::parallel_for("mpsflow::PPE::system_cluster_init", RangePolicy(0, columns), KOKKOS_LAMBDA(const int c) {
      const bool row = c < m && row_ptr(c) < row_ptr(c + 1);
      const int first = row ? col(row_ptr(c)) : c;
      label(c) = first < c ? first : c;
    });
    Kokkos::parallel_for("mpsflow::PPE::system_cluster_unite", RangePolicy(0, m), KOKKOS_LAMBDA(const int r) {
      for (size_t k = row_ptr(r); k < row_ptr(r + 1); ++k) {
        const int c = col(k);
        if (c < r || c >= m) unite_clusters(label, r, c);
      }
    });
    Kokkos::parallel_for("mpsflow::PPE::system_cluster_roots", RangePolicy(0, columns),
                         KOKKOS_LAMBDA(const int c) { label(c) = cluster_root(label, c); });
  }

  /// The root of column c's tree in the cluster search's union-find (label(c) = c at a root, else a lower
  /// column of the same tree), halving the path on the way: each entry passed is pointed at its grandparent.
  /// Entries only ever point lower and inside their tree, so a stale read costs a step, never a wrong root.
  KOKKOS_INLINE_FUNCTION static int cluster_root(const View<int*>& label, int c) {
    int parent = Kokkos::Impl::atomic_load(&label(c));
    while (parent != c) {
      const int grand = Kokkos::Impl::atomic_load(&label(parent));
      if (grand != parent) Kokkos::Impl::atomic_store(&label(c), grand);  // c is not a root: no link races it
      c = parent;
      parent = grand;
    }
    return c;
  }

  /// Unites the trees of columns a and b: the larger root is linked to the smaller one by a compare-and-swap,
  /// which fails only where another thread linked that root first; then from where it was linked.
  KOKKOS_INLINE_FUNCTION static void unite_clusters(const View<int*>& label, const int a, const int b) {
    int ra = cluster_root(label, a), rb = cluster_root(label, b);
    while (ra != rb) {
      if (ra > rb) {
        const int t = ra;
        ra = rb;
        rb = t;
      }
      const int seen = Kokkos::atomic_compare_exchange(&label(rb), rb, ra);
      if (seen == rb) return;
      rb = cluster_root(label, seen);
      ra = cluster_root(label, ra);
    }
  }

  /// The isolated-cluster search on an assembled system (what the run uses; pin_isolated_clusters is the
  /// pair-by-pair reference the tests hold it to): the clusters of unknowns are the connected components of
  /// the matrix's off-diagonal couplings, so the search reads the system's column indices and the rows'
  /// touches_dirichlet flags, and computes no distance. Labels are local columns (rows, then ghost unknowns),
  /// found by a union-find over the couplings in one pass over the entries (cluster_root, unite_clusters), so a
  /// ghost column, which has no row here, is labelled too; the result is the lowest column of each component
  /// whatever the thread schedule. On several ranks the components' lowest global id and any
  /// touch are then merged through the ghosts: each owned particle lends its component's pair of values to its ghost copies
  /// (`refresh`, collective), each component takes the lowest key and any touch among its ghosts' values, and
  /// rounds repeat until no rank changes anything (one per rank boundary a cluster crosses, plus one; a coupling of two
  /// particles is a row entry on the rank that owns either, so the merged components are the global ones). A
  /// cluster that touches no Dirichlet particle is pinned at its highest particle (the lowest pin_keys key; role
  /// := Dirichlet) on that particle's owner. Returns the clusters pinned over all ranks; the caller then assembles again (rare: pins
  /// were needed in 739 of the 1.3 million steps logged under out/ when this was written).
  ///
  /// `band`: pin_keys'. `source` (optional, per particle: the PPE's right-hand side before the Dirichlet terms): each isolated
  /// cluster's mean source is taken out of its particles' source. Its rows sum to zero (no Dirichlet neighbour:
  /// the diagonal is the sum of the couplings), so its singular system is solvable only where the source sums to
  /// zero over the cluster; the pin makes it solvable whatever the sum, by putting the whole sum at the pinned
  /// particle, a point source that in a closed, full 3D tank drove the pressure to -3.3 kPa around a 0 at the
  /// pin. With the mean out, the pinned solution solves every row, the pin's too, and the pin only sets the
  /// constant. (The sum is the whole cluster's compression, which walls all round forbid.) Not with CMPS's term
  /// in the PPE, whose rows do not sum to zero.
  template <class Refresh>
  static int pin_isolated_clusters_of_system(const PressureSystem& sys, const ParticleSet<D>& ps, View<int*> role,
                                             MPI_Comm comm, const Refresh& refresh, int* rounds_out = nullptr,
                                             int* sweeps_out = nullptr, PressureWorkspace* ws = nullptr,
                                             const View<double*>& source = View<double*>(), double band = 0.0) {
    PressureWorkspace local;
    PressureWorkspace& w = ws ? *ws : local;
    const Index n = ps.size(), owned = ps.num_owned;
    const int m = sys.num_unknowns;
    const int columns = int(sys.particle_of_row.extent(0));
    const auto particle_of = sys.particle_of_row;
    const auto row_of = sys.row_of_particle;
    const auto touches = sys.touches_dirichlet;
    View<int*> label = w.label.get(columns);
    label_csr_clusters(sys.A, m, columns, label);
    if (sweeps_out) *sweeps_out = 1;  // one pass over the entries
    const double none = 1e300;
    View<double*> cl = w.lowest_id.filled(columns, none);  // per component, at its lowest column
    View<double*> ct = w.touch.filled(columns, 0.0);
    const View<double*> key = pin_keys(ps, comm, w, band);  // the pin: each cluster's highest particle
    // Every member of a large cluster writes to one entry: read first, so that the locked updates (and the
    // cache line's trips between threads) are only for values that lower the minimum or set the touch.
    Kokkos::parallel_for("mpsflow::PPE::system_cluster_values", RangePolicy(0, columns), KOKKOS_LAMBDA(const int c) {
      const int l = label(c);
      const double v = key(particle_of(c));
      // (a volatile read: Kokkos' atomic_load takes no double; an aligned double load is whole on every target)
      if (v < *static_cast<volatile const double*>(&cl(l))) Kokkos::atomic_fetch_min(&cl(l), v);
      // a ghost's touch is its owner's row's: merged below
      if (c < m && touches(c) && *static_cast<volatile const double*>(&ct(l)) == 0.0) Kokkos::atomic_fetch_max(&ct(l), 1.0);
    });
    View<double*> pl = w.lent_id.get(n);
    View<double*> pt = w.lent_touch.get(n);
    int rounds = 0;
    for (;;) {
      ++rounds;
      Kokkos::parallel_for("mpsflow::PPE::system_cluster_lend", RangePolicy(0, owned), KOKKOS_LAMBDA(const int i) {
        const int c = row_of(i);
        pl(i) = c >= 0 ? cl(label(c)) : none;
        pt(i) = c >= 0 ? ct(label(c)) : 0.0;
      });
      refresh(pl);
      refresh(pt);
      int changed_here = 0;
      Kokkos::parallel_reduce(
          "mpsflow::PPE::system_cluster_merge", RangePolicy(owned, n),
          KOKKOS_LAMBDA(const int i, int& c) {
            if (row_of(i) < 0) return;
            const int r = label(row_of(i));
            if (pl(i) < Kokkos::atomic_fetch_min(&cl(r), pl(i))) ++c;
            if (pt(i) > Kokkos::atomic_fetch_max(&ct(r), pt(i))) ++c;
          },
          changed_here);
      int changed = 0;
      MPI_Allreduce(&changed_here, &changed, 1, MPI_INT, MPI_SUM, comm);
      if (changed == 0) break;
    }
    int pinned = 0;
    const int B = role_id(PressureRole::Dirichlet);
    Kokkos::parallel_reduce(
        "mpsflow::PPE::system_cluster_pin", RangePolicy(0, m),
        KOKKOS_LAMBDA(const int r, int& c) {
          const int i = particle_of(r);
          if (ct(label(r)) == 0.0 && cl(label(r)) == key(i)) {
            role(i) = B;
            ++c;
          }
        },
        pinned);
    int all = 0;
    MPI_Allreduce(&pinned, &all, 1, MPI_INT, MPI_SUM, comm);
    if (rounds_out) *rounds_out = rounds;
    if (all > 0 && source.extent(0) > 0) remove_cluster_means(sys, label, cl, ct, comm, source);
    return all;
  }

  /// The mean source of each isolated cluster out of its particles' source (pin_isolated_clusters_of_system's
  /// `source`). A cluster's rows may lie on several ranks; after the merge every part knows the cluster's lowest
  /// key (cl), which names it: each rank sums its rows by local component, all ranks gather the (key, sum,
  /// count) of their isolated components (few: one per cluster part), and each adds up the parts by key.
  static void remove_cluster_means(const PressureSystem& sys, const View<int*>& label, const View<double*>& cl,
                                   const View<double*>& ct, MPI_Comm comm, const View<double*>& source) {
    const int m = sys.num_unknowns;
    const auto particle_of = sys.particle_of_row;
    // (a component with a row has its lowest column among the rows: ghost columns come after them)
    auto hl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), label);
    auto hcl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cl);
    auto hct = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ct);
    auto hsrc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), source);
    auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particle_of);
    // Host pass (the rows of isolated clusters only; rare): per local component, its cluster's key, sum, count.
    std::map<int, std::array<double, 3>> parts;  // local label -> {key, sum, count}
    for (int r = 0; r < m; ++r) {
      const int l = hl(r);
      if (hct(l) != 0.0) continue;
      auto& e = parts[l];
      e[0] = hcl(l);
      e[1] += hsrc(hp(r));
      e[2] += 1.0;
    }
    std::vector<double> mine;
    for (const auto& [l, e] : parts) mine.insert(mine.end(), e.begin(), e.end());
    int size = 0;
    MPI_Comm_size(comm, &size);
    int n_mine = int(mine.size());
    std::vector<int> counts(size), displs(size, 0);
    MPI_Allgather(&n_mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    for (int k = 1; k < size; ++k) displs[k] = displs[k - 1] + counts[k - 1];
    std::vector<double> every(size_t(displs[size - 1] + counts[size - 1]));
    MPI_Allgatherv(mine.data(), n_mine, MPI_DOUBLE, every.data(), counts.data(), displs.data(), MPI_DOUBLE, comm);
    std::map<double, std::array<double, 2>> clusters;  // key -> {sum, count} over all ranks
    for (size_t k = 0; k + 2 < every.size(); k += 3) {
      clusters[every[k]][0] += every[k + 1];
      clusters[every[k]][1] += every[k + 2];
    }
    for (int r = 0; r < m; ++r) {
      const int l = hl(r);
      if (hct(l) != 0.0) continue;
      const auto& c = clusters[hcl(l)];
      hsrc(hp(r)) -= c[0] / c[1];
    }
    Kokkos::deep_copy(source, hsrc);
  }

  /// Whether the cluster search can find anything: the rows over all ranks that could be the highest member
  /// (largest last coordinate, the vertical) of a cluster touching no Dirichlet particle, i.e. rows that touch
  /// no Dirichlet particle and couple to no column higher up. 0 proves that there is no such cluster, and the
  /// run skips the search: a cluster C of unknowns that touches no Dirichlet particle is closed under the
  /// couplings, so its highest member's coupled columns all lie in C, none higher, and that member's row is
  /// counted here (on its owner, whose row holds every coupling, ghosts included). Any axis would do; the
  /// vertical counts nearly nothing in an open tank, where what lies above the water is its Dirichlet surface.
  /// The scan of a row starts at its highest column: particles are in cell order, the vertical slowest, so in
  /// the bulk the first column read is already higher. One pass over a few entries a row, no atomics.
  /// `top` (tests; optional, one entry per row): 1 at the rows counted, 0 elsewhere.
  static long long cluster_tops(const PressureSystem& sys, const ParticleSet<D>& ps, MPI_Comm comm,
                                const View<int*>& top = View<int*>()) {
    const auto row_ptr = sys.A.row_ptr;
    const auto col = sys.A.col_ind;
    const auto particle_of = sys.particle_of_row;
    const auto touches = sys.touches_dirichlet;
    const auto x = ps.x;
    const bool mark = top.extent(0) > 0;
    long long tops = 0;
    Kokkos::parallel_reduce(
        "mpsflow::PPE::cluster_tops", RangePolicy(0, sys.num_unknowns),
        KOKKOS_LAMBDA(const int r, long long& c) {
          if (mark) top(r) = 0;
          if (touches(r)) return;
          const double z = x(particle_of(r), D - 1);
          for (size_t k = row_ptr(r + 1); k > row_ptr(r); --k)
            if (x(particle_of(col(k - 1)), D - 1) > z) return;
          if (mark) top(r) = 1;
          ++c;
        },
        tops);
    long long all = 0;
    MPI_Allreduce(&tops, &all, 1, MPI_LONG_LONG, MPI_SUM, comm);
    return all;
  }

  /// Adds CMPS's term to an assembled system (Scheme/CMPS Offset In PPE; doc/theory.md, "The CMPS term in the
  /// PPE"). Row i of the consistent operator gains -2 sum_j c_ij r_ij . (p_j G_j - p_i G_i): on the diagonal
  /// 2 sum_j c_ij r_ij . G_i over neighbours of every kind (a solid does not move: G_j = 0); an unknown fluid j
  /// takes the symmetric part c_ij r_ij . (G_i - G_j) of the pair's two entries, so that CG still applies; a
  /// Dirichlet fluid j moves 2 c_ij r_ij . G_j p_j to the right-hand side. Every j with c_ij > 0 lies within
  /// the Laplacian's radius (Scheme checks Source re <= Laplacian re), so its column is in the row already.
  /// The run adds the same terms in assemble()'s fill (its `coupling`), in one pass; this two-pass form is the
  /// reference the tests hold that fill to, to the bit.
  static void add_offset_coupling(PressureSystem& sys, const ParticleSet<D>& ps, const NeighborList& nl,
                                  const OffsetCoupling<D>& oc, const View<int*>& role) {
    const int U = role_id(PressureRole::Unknown), B = role_id(PressureRole::Dirichlet);
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const auto particle_of = sys.particle_of_row;
    const auto row_of = sys.row_of_particle;
    const auto row_ptr = sys.A.row_ptr;
    const auto col = sys.A.col_ind;
    const auto val = sys.A.values;
    const auto b = sys.b;
    const auto value = sys.dirichlet_value;
    const bool has_value = value.extent(0) > 0;
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::PPE::offset_coupling", RangePolicy(0, sys.num_unknowns), KOKKOS_LAMBDA(const int r) {
      const int i = particle_of(r);
      if (kind(i) != kind_id(Kind::Fluid)) return;
      double diag = 0.0, known = 0.0;
      for (int q = off(i); q < off(i + 1); ++q) {
        const int j = nb(q);
        const Vec<D> d = difference<D>(x, i, j);
        const bool solid = kind(j) != kind_id(Kind::Fluid);
        const double c = oc.pair(dist(q), solid);
        if (c == 0.0) continue;
        double dgi = 0.0, dgj = 0.0;
        for (int k = 0; k < D; ++k) {
          dgi += d[k] * oc.g[k](i);
          dgj += d[k] * oc.g[k](j);
        }
        diag += 2.0 * c * dgi;
        if (solid) continue;
        if (role(j) == U) {
          const LocalOrdinal cj = row_of(j);
          size_t lo = row_ptr(r), hi = row_ptr(r + 1);  // the row is sorted by column
          while (lo < hi) {
            const size_t mid = (lo + hi) / 2;
            if (col(mid) < cj) lo = mid + 1; else hi = mid;
          }
          if (lo < row_ptr(r + 1) && col(lo) == cj) val(lo) += c * (dgi - dgj);
        } else if (role(j) == B && has_value) {
          known += 2.0 * c * dgj * value(j);
        }
      }
      for (size_t k = row_ptr(r); k < row_ptr(r + 1); ++k)
        if (col(k) == LocalOrdinal(r)) val(k) += diag;
      b(r) += known;
    });
  }

  /// Several ranks: the global row of every unknown, owned and ghost, as assemble() takes it. Owned unknowns
  /// number offset, offset + 1, ... in index order, offset = the unknowns of the lower ranks (the rows of a
  /// contiguous Tpetra map in rank order); ghosts learn theirs from their owners through `refresh` (the
  /// ghosts' roles must be their owners'). Returns the offset; `gid` is -1 where a particle is no unknown.
  template <class Refresh>
  static long long number_rows_across_ranks(const ParticleSet<D>& ps, const View<int*>& role, MPI_Comm comm,
                                            const Refresh& refresh, View<double*>& gid,
                                            PressureWorkspace* ws = nullptr) {
    const int U = role_id(PressureRole::Unknown);
    const auto ro = role;
    long long m = 0;
    Kokkos::parallel_reduce("mpsflow::PPE::count_owned_unknowns", RangePolicy(0, ps.num_owned),
                            KOKKOS_LAMBDA(const int i, long long& c) { c += ro(i) == U; }, m);
    long long offset = 0;
    MPI_Exscan(&m, &offset, 1, MPI_LONG_LONG, MPI_SUM, comm);
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    if (rank == 0) offset = 0;  // MPI_Exscan leaves rank 0's result undefined
    PressureWorkspace local;
    gid = (ws ? *ws : local).global_row.filled(ps.size(), -1.0);
    auto g = gid;
    const double first = double(offset);
    Kokkos::parallel_scan("mpsflow::PPE::number_global", RangePolicy(0, ps.num_owned),
                          KOKKOS_LAMBDA(const int i, long long& acc, const bool final) {
                            if (final) g(i) = ro(i) == U ? first + double(acc) : -1.0;
                            if (ro(i) == U) ++acc;
                          });
    refresh(gid);
    return offset;
  }

  /// p_i = solution for owned unknowns, the Dirichlet value (0 unless the system carries one) for the others.
  /// Ghost unknowns (columns beyond the rows) get 0: their owners solve for them, and a ghost refresh brings the
  /// value. Excluded particles carry no value (0), so the Dirichlet value view holds 0 there.
  static void scatter(const PressureSystem& sys, View<double*> p) {
    const auto row_of = sys.row_of_particle;
    const auto x = sys.x;
    const int rows = sys.num_unknowns;
    const auto known = sys.dirichlet_value;
    const bool has_value = known.extent(0) > 0;
    Kokkos::parallel_for("mpsflow::PPE::scatter", RangePolicy(0, p.extent(0)), KOKKOS_LAMBDA(const int i) {
      const bool unknown = row_of(i) >= 0;
      p(i) = unknown && row_of(i) < rows ? x(row_of(i)) : (!unknown && has_value ? known(i) : 0.0);
    });
  }
};

}  // namespace mpsflow
