#pragma once
/// \file Decomposition.hpp
/// \brief Spatial domain decomposition of the particles: Zoltan2's multi-jagged partitioner cuts space into
/// one box per rank (weighted: fluid particles, the PPE's unknowns, count more than solids), a particle
/// belongs to the rank whose box holds it, particles that leave a box migrate to its neighbour, and each
/// rank holds ghost copies of the other ranks' particles within a halo of its box.
///
/// Ownership is decided by the boxes alone (lo <= x < hi in every direction; the boxes' outer faces are
/// pushed to infinity so that every point has an owner), never by Zoltan2's part list: a point on a cut
/// then has one owner however it got there. All transport goes through ParticleExchange.
///
/// Order of use in a step: `migrate` (or `partition`), then any reordering of the owned particles, then
/// `build_ghosts`, then `refresh` as often as owned fields change. A reordering of the owned particles
/// invalidates the ghost plan (its send list holds owned indices): build the ghosts again after one.
#include <Zoltan2_BasicVectorAdapter.hpp>
#include <Zoltan2_PartitioningProblem.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "mpsflow/parallel/ParticleExchange.hpp"

namespace mpsflow {

/// The `Parallel` parameters that shape the decomposition.
struct DecompositionSettings {
  double fluid_weight = 1.0;           ///< partition weight of a fluid particle
  double solid_weight = 0.2;           ///< of a wall or dummy particle (never a PPE unknown on its own)
  double zoltan_imbalance = 1.02;      ///< Zoltan2's imbalance_tolerance for each cut
};

/// An axis-aligned box of space, one per rank.
template <int D>
struct Region {
  double lo[D], hi[D];
  bool empty = false;  ///< a rank that owns no space (every rank but 0 before the first partition)
  bool contains(const double* x) const {
    if (empty) return false;
    for (int k = 0; k < D; ++k)
      if (!(x[k] >= lo[k] && x[k] < hi[k])) return false;
    return true;
  }
  /// Squared distance from x to the box (0 inside).
  double distance2(const double* x) const {
    if (empty) return std::numeric_limits<double>::infinity();
    double s = 0.0;
    for (int k = 0; k < D; ++k) {
      const double d = std::max({lo[k] - x[k], 0.0, x[k] - hi[k]});
      s += d * d;
    }
    return s;
  }
};

template <int D>
class Decomposition {
 public:
  /// The kept buffers the run's set lives in on several ranks, for the cell sort to reorder into
  /// (NeighborSearch::sort_by_cell): a set is always written into the store that does not hold its source.
  ParticleStorePair<D>& stores() { return stores_; }

  Decomposition(Teuchos::RCP<const Teuchos::Comm<int>> comm, DecompositionSettings settings = {})
      : exchange_(std::move(comm)), settings_(settings) {
    // Before the first partition one rank owns all of space (and ghosts nothing).
    Region<D> all;
    for (int k = 0; k < D; ++k) {
      all.lo[k] = -std::numeric_limits<double>::infinity();
      all.hi[k] = std::numeric_limits<double>::infinity();
    }
    Region<D> none = all;
    none.empty = true;
    regions_.assign(exchange_.size(), none);
    regions_[0] = all;
  }

  int rank() const { return exchange_.rank(); }
  int size() const { return exchange_.size(); }
  const std::vector<Region<D>>& regions() const { return regions_; }
  const ParticleExchange& exchange() const { return exchange_; }

  /// Cut space anew from the owned particles (ghosts are dropped) and send each particle to its new owner.
  /// Collective. Returns how many particles this rank sent away.
  int partition(ParticleSet<D>& ps) {
    drop_ghosts(ps);
    cut(ps);
    return migrate(ps);
  }

  /// The rank whose box holds x. A point in no box (a gap of round-off between two cuts) goes to the
  /// nearest box, ties to the lower rank.
  int owner_of(const double* x) const {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int r = 0; r < int(regions_.size()); ++r) {
      if (regions_[r].contains(x)) return r;
      const double d = regions_[r].distance2(x);
      if (d < best_d) {
        best_d = d;
        best = r;
      }
    }
    if (best < 0) throw std::runtime_error("Decomposition: a particle position is not finite");
    return best;
  }

  /// Send every owned particle outside this rank's box to its owner; ghosts are dropped. Collective.
  /// Returns how many particles this rank sent.
  int migrate(ParticleSet<D>& ps) {
    drop_ghosts(ps);
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    std::vector<std::pair<int, int>> leave;
    std::vector<int> keep;
    double xi[D];
    for (Index i = 0; i < ps.num_owned; ++i) {
      for (int k = 0; k < D; ++k) xi[k] = x(i, k);
      const int r = owner_of(xi);
      if (r == rank())
        keep.push_back(i);
      else
        leave.emplace_back(i, r);
    }
    const ExchangePlan pl = exchange_.plan(leave);
    ParticleSet<D> arrived = exchange_.send(ps, pl, &received_);
    ps = concatenate(ps, keep, arrived, Index(keep.size()) + arrived.size(), 0);
    ghost_plan_ = ExchangePlan{};
    return int(leave.size());
  }

  /// Append ghosts: a copy of every other rank's owned particle within `halo` of this rank's box (the
  /// largest interaction radius plus any skin). Collective.
  void build_ghosts(ParticleSet<D>& ps, double halo) {
    drop_ghosts(ps);
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    std::vector<std::pair<int, int>> copies;
    const double h2 = halo * halo;
    double xi[D];
    for (Index i = 0; i < ps.num_owned; ++i) {
      for (int k = 0; k < D; ++k) xi[k] = x(i, k);
      for (int r = 0; r < size(); ++r)
        if (r != rank() && regions_[r].distance2(xi) < h2) copies.emplace_back(i, r);
    }
    ghost_plan_ = exchange_.plan(copies);
    ParticleSet<D> ghosts = exchange_.send(ps, ghost_plan_, &received_);
    std::vector<int> all(ps.num_owned);
    for (Index i = 0; i < ps.num_owned; ++i) all[i] = i;
    ps = concatenate(ps, all, ghosts, ps.num_owned, ghosts.size());
  }

  /// The ghosts' positions, velocities, pressures and number densities from their owners, in place.
  void refresh(ParticleSet<D>& ps) const {
    exchange_.refresh<D>(ps.x, ghost_plan_, ps.num_owned);
    exchange_.refresh<D>(ps.u, ghost_plan_, ps.num_owned);
    exchange_.refresh(ps.p, ghost_plan_, ps.num_owned);
    exchange_.refresh(ps.n, ghost_plan_, ps.num_owned);
  }

  /// One per-particle scalar (e.g. a neighbourhood minimum) for the ghosts, in place.
  void refresh(const View<double*>& field, Index num_owned) const { exchange_.refresh(field, ghost_plan_, num_owned); }

  /// One per-particle vector (positions or velocities alone) for the ghosts, in place.
  void refresh(const View<double* [D]>& field, Index num_owned) const {
    exchange_.refresh<D>(field, ghost_plan_, num_owned);
  }

  /// Integer labels (PPE roles) for the ghosts, in place; they travel as doubles (exact below 2^53).
  void refresh(const View<int*>& field, Index num_owned) const {
    View<double*> d("mpsflow::Decomposition::int_field", field.extent(0));
    const auto f = field;
    Kokkos::parallel_for("mpsflow::Decomposition::int_to_double", RangePolicy(0, field.extent(0)),
                         KOKKOS_LAMBDA(const int i) { d(i) = f(i); });
    exchange_.refresh(d, ghost_plan_, num_owned);
    Kokkos::parallel_for("mpsflow::Decomposition::double_to_int", RangePolicy(num_owned, field.extent(0)),
                         KOKKOS_LAMBDA(const int i) { f(i) = int(d(i)); });
  }

  /// Whether a ghost plan is in place (build_ghosts since the last migrate or partition).
  bool has_ghosts() const { return !ghost_plan_.send_count.empty(); }

  /// max over ranks / mean of the weighted owned count (1 on one rank). Collective.
  double imbalance(const ParticleSet<D>& ps) const {
    const double w = weighted_count(ps);
    double mx = 0.0, sum = 0.0;
    MPI_Allreduce(&w, &mx, 1, MPI_DOUBLE, MPI_MAX, raw_mpi_comm(exchange_.comm()));
    MPI_Allreduce(&w, &sum, 1, MPI_DOUBLE, MPI_SUM, raw_mpi_comm(exchange_.comm()));
    return sum > 0.0 ? mx / (sum / size()) : 1.0;
  }

 private:
  using UserTypes = Zoltan2::BasicUserTypes<double, int, long long>;
  using Adapter = Zoltan2::BasicVectorAdapter<UserTypes>;

  double weight_of(int kind) const {
    return kind == kind_id(Kind::Fluid) ? settings_.fluid_weight : settings_.solid_weight;
  }

  double weighted_count(const ParticleSet<D>& ps) const {
    auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
    double w = 0.0;
    for (Index i = 0; i < ps.num_owned; ++i) w += weight_of(kind(i));
    return w;
  }

  /// Zoltan2 multi-jagged on the owned particles' coordinates; keeps its part boxes as the regions.
  void cut(const ParticleSet<D>& ps) {
    const Index n = ps.num_owned;
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
    auto hid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
    std::vector<double> coords(size_t(n) * D), weights(n);
    std::vector<long long> ids(n);
    for (Index i = 0; i < n; ++i) {
      for (int k = 0; k < D; ++k) coords[size_t(k) * n + i] = hx(i, k);
      weights[i] = weight_of(kind(i));
      ids[i] = hid(i);
    }
    std::vector<const double*> entries(D), wts{weights.data()};
    std::vector<int> strides(D, 1), wstrides{1};
    for (int k = 0; k < D; ++k) entries[k] = coords.data() + size_t(k) * n;
    Adapter adapter(n, ids.data(), entries, strides, wts, wstrides);
    Teuchos::ParameterList params("mpsflow decomposition");
    params.set("algorithm", "multijagged");
    params.set("mj_keep_part_boxes", true);
    params.set("num_global_parts", size());
    params.set("imbalance_tolerance", settings_.zoltan_imbalance);
    Zoltan2::PartitioningProblem<Adapter> problem(&adapter, &params, exchange_.comm());
    problem.solve();
    const auto& boxes = problem.getSolution().getPartBoxesView();
    if (int(boxes.size()) != size())
      throw std::runtime_error("Decomposition: Zoltan2 returned " + std::to_string(boxes.size()) + " boxes for " +
                               std::to_string(size()) + " ranks");
    std::vector<Region<D>> regions(size());
    double lo[D], hi[D];
    for (int k = 0; k < D; ++k) {
      lo[k] = std::numeric_limits<double>::infinity();
      hi[k] = -lo[k];
    }
    for (const auto& b : boxes)
      for (int k = 0; k < D; ++k) {
        lo[k] = std::min(lo[k], double(b.getlmins()[k]));
        hi[k] = std::max(hi[k], double(b.getlmaxs()[k]));
      }
    for (const auto& b : boxes) {
      Region<D>& r = regions.at(b.getpId());
      for (int k = 0; k < D; ++k) {
        // The outer faces of the cut space move to infinity: a particle beyond today's extent has an owner.
        r.lo[k] = b.getlmins()[k] <= lo[k] ? -std::numeric_limits<double>::infinity() : double(b.getlmins()[k]);
        r.hi[k] = b.getlmaxs()[k] >= hi[k] ? std::numeric_limits<double>::infinity() : double(b.getlmaxs()[k]);
      }
    }
    regions_ = regions;
  }

  static void drop_ghosts(ParticleSet<D>& ps) { ps.num_ghost = 0; }

  /// A set of the `keep` particles of `a`, then all of `b`; `owned` of them owned, `ghost` ghosts. In the kept
  /// buffers of the store pair (`stores()`, which the cell sort shares), in the one that holds neither `a` nor
  /// `b` (`b`, the received set, has a store of its own), so that a distribution of about the last one's size
  /// allocates nothing.
  ParticleSet<D> concatenate(const ParticleSet<D>& a, const std::vector<int>& keep, const ParticleSet<D>& b,
                             Index owned, Index ghost) {
    ParticleSet<D> out = stores_.get_avoiding(a, b, owned, ghost);
    const Index nk = Index(keep.size());
    View<int*> idx = keep_.get(size_t(nk));
    auto hidx = Kokkos::create_mirror_view(idx);
    for (Index s = 0; s < nk; ++s) hidx(s) = keep[s];
    Kokkos::deep_copy(idx, hidx);
    const auto ax = a.x, au = a.u, bx = b.x, bu = b.u;
    const auto ap = a.p, an = a.n, bp = b.p, bn = b.n;
    const auto ak = a.kind, bk = b.kind;
    const auto ai = a.id, bi = b.id;
    auto ox = out.x, ou = out.u;
    auto op = out.p, on = out.n;
    auto ok = out.kind;
    auto oi = out.id;
    Kokkos::parallel_for("mpsflow::Decomposition::concatenate", RangePolicy(0, nk + b.size()),
                         KOKKOS_LAMBDA(const int s) {
                           const bool from_a = s < nk;
                           const int i = from_a ? idx(s) : s - nk;
                           for (int k = 0; k < D; ++k) {
                             ox(s, k) = from_a ? ax(i, k) : bx(i, k);
                             ou(s, k) = from_a ? au(i, k) : bu(i, k);
                           }
                           op(s) = from_a ? ap(i) : bp(i);
                           on(s) = from_a ? an(i) : bn(i);
                           ok(s) = from_a ? ak(i) : bk(i);
                           oi(s) = from_a ? ai(i) : bi(i);
                         });
    return out;
  }

  ParticleExchange exchange_;
  ParticleStore<D> received_;     ///< the particles a send brings (migrants or ghosts)
  ParticleStorePair<D> stores_;   ///< the run's set, by turns: concatenations' and the cell sort's results
  Scratch<int*> keep_{"mpsflow::Decomposition::keep"};
  DecompositionSettings settings_;
  std::vector<Region<D>> regions_;
  ExchangePlan ghost_plan_;
};

}  // namespace mpsflow
