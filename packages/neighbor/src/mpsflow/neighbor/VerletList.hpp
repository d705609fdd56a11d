#pragma once
/// \file VerletList.hpp
/// \brief Neighbour lists with a skin (Verlet lists): the cell search runs at radius + skin, and each step
/// the exact list within radius is filtered from those candidates, until some particle has moved skin/2 or
/// more since the build. Exact: two particles that are closer than radius now were closer than
/// radius + skin at the build (each moved less than skin/2), so no interaction is ever missed.
#include <Kokkos_Core.hpp>
#include <stdexcept>

#include "mpsflow/neighbor/NeighborList.hpp"

namespace mpsflow {

template <int D>
class VerletList {
 public:
  VerletList() = default;
  /// radius: the interaction radius of the lists the step uses; skin > 0: the extra search distance.
  VerletList(double radius, double skin) : radius_(radius), skin_(skin) {
    if (!(radius > 0.0) || !(skin > 0.0)) throw std::invalid_argument("VerletList: radius and skin must be > 0");
  }

  double radius() const { return radius_; }
  double skin() const { return skin_; }
  /// The search radius of the candidate lists, and so the ghost halo a decomposition needs.
  double search_radius() const { return radius_ + skin_; }
  long long builds() const { return builds_; }
  long long reuses() const { return reuses_; }  ///< filters from candidates built at an earlier call

  /// The candidates no longer cover every pair: never built, the particle set changed size, a particle moved
  /// skin/2 or more since the build (this rank's view; on several ranks the caller reduces it), or invalidated.
  bool stale(const ParticleSet<D>& ps) const {
    if (!valid_ || ps.size() != built_size_) return true;
    const auto x = ps.x;
    const auto x0 = x_built_;
    double m2 = 0.0;
    Kokkos::parallel_reduce(
        "mpsflow::VerletList::displacement", RangePolicy(0, ps.size()),
        KOKKOS_LAMBDA(const int i, double& m) {
          double d2 = 0.0;
          for (int k = 0; k < D; ++k) d2 += (x(i, k) - x0(i, k)) * (x(i, k) - x0(i, k));
          m = d2 > m ? d2 : m;
        },
        Kokkos::Max<double>(m2));
    // Non-finite positions (a blow-up) compare false: rebuild, and let the search report them.
    return !(4.0 * m2 < skin_ * skin_);
  }

  /// Forget the candidates (the particles were reordered or moved between ranks, or a checkpoint was written:
  /// a run continued from it rebuilds at its first step, and so does this one, so the two stay bitwise equal).
  void invalidate() { valid_ = false; }

  /// New candidates at the current positions: the cell search at radius + skin.
  void rebuild(const ParticleSet<D>& ps, NeighborSearch<D>& search, bool skip_idle_solids) {
    candidates_ = search.build(ps, search_radius(), skip_idle_solids, false);  // distances: each filter's own
    built_size_ = ps.size();
    if (x_built_.extent(0) != size_t(built_size_)) x_built_ = View<double* [D]>("mpsflow::VerletList::x_built", built_size_);
    Kokkos::deep_copy(x_built_, Kokkos::subview(ps.x, std::make_pair(0, int(built_size_)), Kokkos::ALL));
    const size_t cap = candidates_.neighbors.extent(0);
    if (list_.neighbors.extent(0) < cap) list_.neighbors = View<int*>("mpsflow::VerletList::neighbors", cap);
    if (distance_.extent(0) < cap) distance_ = View<double*>("mpsflow::VerletList::distance", cap);
    if (list_.offsets.extent(0) != size_t(built_size_ + 1))
      list_.offsets = View<int*>("mpsflow::VerletList::offsets", built_size_ + 1);
    list_.radius = radius_;
    valid_ = true;
    fresh_ = true;
    ++builds_;
  }

  /// The exact neighbours within radius at the current positions, from the candidates (call after rebuild()
  /// or a stale() that said false). The list's views are this object's buffers: valid until the next call.
  NeighborList filter(const ParticleSet<D>& ps) {
    if (!valid_) throw std::logic_error("VerletList::filter: no candidates (rebuild first)");
    if (!fresh_) ++reuses_;
    fresh_ = false;
    const Index n = built_size_;
    const auto x = ps.x;
    const auto coff = candidates_.offsets;
    const auto cnb = candidates_.neighbors;
    const auto off = list_.offsets;
    const auto nb = list_.neighbors;
    const double r2max = radius_ * radius_;
    auto within = [=] KOKKOS_FUNCTION(int i, int j) {
      double r2 = 0.0;
      for (int k = 0; k < D; ++k) r2 += (x(j, k) - x(i, k)) * (x(j, k) - x(i, k));
      return r2 < r2max;
    };
    Kokkos::parallel_for("mpsflow::VerletList::count", BalancedPolicy(0, n), KOKKOS_LAMBDA(const int i) {
      int c = 0;
      for (int a = coff(i); a < coff(i + 1); ++a) c += within(i, cnb(a)) ? 1 : 0;
      off(i) = c;
    });
    Kokkos::parallel_scan("mpsflow::VerletList::scan", RangePolicy(0, n + 1),
                          KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
                            const int c = i < n ? off(i) : 0;
                            if (final) off(i) = acc;
                            acc += c;
                          });
    // Candidates keep the cell search's order, so the filtered list is the one a search at radius would give
    // at the build's positions, less the pairs that have since parted.
    // Branch-free as in NeighborSearch::build: write each candidate, advance past the neighbours only.
    Kokkos::parallel_for("mpsflow::VerletList::fill", BalancedPolicy(0, n), KOKKOS_LAMBDA(const int i) {
      int pos = off(i);
      const int end = off(i + 1);
      for (int a = coff(i); a < coff(i + 1); ++a) {
        const int j = cnb(a);
        if (pos < end) nb(pos) = j;
        pos += within(i, j);
      }
    });
    fill_distances(ps, list_, distance_);
    return list_;
  }

 private:
  double radius_ = 0.0, skin_ = 0.0;
  bool valid_ = false, fresh_ = false;  // fresh_: built since the last filter
  Index built_size_ = 0;
  long long builds_ = 0, reuses_ = 0;
  NeighborList candidates_;   ///< within radius + skin at the build
  View<double* [D]> x_built_;  ///< positions at the build
  NeighborList list_;          ///< the filtered list's buffers (capacity: the candidates)
  View<double*> distance_;     ///< the filtered list's distances (capacity: the candidates)
};

}  // namespace mpsflow
