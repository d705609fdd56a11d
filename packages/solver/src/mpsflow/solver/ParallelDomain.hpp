#pragma once
/// \file ParallelDomain.hpp
/// \brief The parallel plumbing of a run: which rank this is, the domain decomposition (none on one rank),
/// the particles' first share, the per-step migration, repartition and ghosting, and the ghost refreshes the
/// step calls after each owned update that a pair kernel reads. On one rank every refresh is a no-op and
/// `distribute` only reorders, so the step has one code path for 1 and N ranks.
#include <Teuchos_Comm.hpp>
#include <Teuchos_ParameterList.hpp>
#include <memory>
#include <vector>

#include "mpsflow/neighbor/NeighborList.hpp"
#include "mpsflow/parallel/Decomposition.hpp"

namespace mpsflow {

template <int D>
class ParallelDomain {
 public:
  /// `parallel`: the case's validated "Parallel" sublist.
  ParallelDomain(Teuchos::RCP<const Teuchos::Comm<int>> comm, const Teuchos::ParameterList& parallel)
      : mpi_(raw_mpi_comm(comm)), rank_(comm->getRank()), size_(comm->getSize()) {
    if (size_ == 1) return;
    DecompositionSettings ds;
    ds.fluid_weight = parallel.get<double>("Fluid Weight");
    ds.solid_weight = parallel.get<double>("Solid Weight");
    ds.zoltan_imbalance = parallel.get<double>("Cut Tolerance");
    repartition_imbalance_ = parallel.get<double>("Repartition Imbalance");
    dec_ = std::make_unique<Decomposition<D>>(comm, ds);
  }

  MPI_Comm mpi() const { return mpi_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }  ///< rank 0 writes the logs, the summary and the console
  long long repartitions() const { return repartitions_; }
  long long migrated() const { return migrated_; }
  void restore_repartitions(long long r) { repartitions_ = r; }

  /// This rank's first particles from the whole set every rank built: every size-th particle by id, then
  /// Zoltan2 cuts space and each particle moves to the rank that owns its box. Collective.
  ParticleSet<D> initial_share(const ParticleSet<D>& all) {
    if (!dec_) return all;
    ParticleSet<D> mine = every_nth(all);
    dec_->partition(mine);
    return mine;
  }

  /// A restart's particles (each rank some rows of a checkpoint): cut space and move each particle to the
  /// rank that owns its box. Collective.
  ParticleSet<D> restart_share(ParticleSet<D> mine) {
    if (dec_) dec_->partition(mine);
    return mine;
  }

  /// At the step's positions: particles that left their rank's box move to its owner, space is cut anew when
  /// the busiest rank's weighted count exceeds Parallel/Repartition Imbalance times the mean, the owned
  /// particles are reordered by cell (when `reorder`), then every rank takes ghost copies of the particles
  /// within `radius` of its box: exactly the particles an owned particle can reach at these positions.
  /// Returns whether the set is then as the sort left it (reordered, one rank: no ghosts appended), so that
  /// the search may use the sort's cells (NeighborSearch::build_after_sort).
  bool distribute(ParticleSet<D>& ps, NeighborSearch<D>& search, double radius, bool reorder) {
    if (dec_) {
      migrated_ += dec_->migrate(ps);
      if (dec_->imbalance(ps) > repartition_imbalance_) {
        migrated_ += dec_->partition(ps);
        ++repartitions_;
      }
    }
    if (reorder) search.sort_by_cell(ps, radius, dec_ ? &dec_->stores() : nullptr);
    if (dec_) dec_->build_ghosts(ps, radius);
    return reorder && !dec_;
  }

  /// The ghosts' values of one per-particle field from their owners.
  void refresh(const ParticleSet<D>& ps, const View<double*>& v) const {
    if (dec_) dec_->refresh(v, ps.num_owned);
  }
  void refresh(const ParticleSet<D>& ps, const View<int*>& v) const {
    if (dec_) dec_->refresh(v, ps.num_owned);
  }
  /// The ghosts' positions and velocities (after an owned update that a pair kernel reads).
  void refresh_motion(ParticleSet<D>& ps) const {
    if (!dec_) return;
    dec_->refresh(ps.x, ps.num_owned);
    dec_->refresh(ps.u, ps.num_owned);
  }

 private:
  ParticleSet<D> every_nth(const ParticleSet<D>& all) const {
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.x);
    auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.u);
    auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.kind);
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.id);
    std::vector<Index> mine;
    for (Index i = 0; i < all.size(); ++i)
      if (id(i) % size_ == rank_) mine.push_back(i);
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

  MPI_Comm mpi_;
  int rank_ = 0, size_ = 1;
  std::unique_ptr<Decomposition<D>> dec_;
  double repartition_imbalance_ = 1.1;
  long long repartitions_ = 0, migrated_ = 0;
};

}  // namespace mpsflow
