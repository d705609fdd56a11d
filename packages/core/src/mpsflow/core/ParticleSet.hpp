#pragma once
/// \file ParticleSet.hpp
/// \brief Particle data as a structure of arrays of Kokkos views, dimension a compile-time parameter.
#include <stdexcept>
#include <string>

#include "mpsflow/core/KokkosTypes.hpp"

namespace mpsflow {

/// What a particle is. Fluid moves; wall particles are the first solid layer and carry a pressure
/// unknown; dummy particles fill the outer layers so that wall particles see a full kernel support, and
/// count in the number density only.
enum class Kind : int { Fluid = 0, Wall = 1, Dummy = 2 };

KOKKOS_INLINE_FUNCTION constexpr int kind_id(Kind k) { return static_cast<int>(k); }

/// Particles owned by this rank, followed by ghosts (copies of neighbours' particles; none on one rank).
template <int D>
struct ParticleSet {
  static constexpr int dim = D;
  View<double* [D]> x;  ///< position
  View<double* [D]> u;  ///< velocity
  View<double*> p;      ///< pressure
  View<double*> n;      ///< number density
  View<int*> kind;      ///< Kind as int
  View<long long*> id;  ///< global id, unchanged by reordering
  Index num_owned = 0;
  Index num_ghost = 0;

  ParticleSet() = default;
  explicit ParticleSet(Index owned, Index ghost = 0) { resize(owned, ghost); }

  Index size() const { return num_owned + num_ghost; }

  void resize(Index owned, Index ghost = 0) {
    num_owned = owned;
    num_ghost = ghost;
    const Index n_all = owned + ghost;
    x = View<double* [D]>("mpsflow::ParticleSet::x", n_all);
    u = View<double* [D]>("mpsflow::ParticleSet::u", n_all);
    p = View<double*>("mpsflow::ParticleSet::p", n_all);
    n = View<double*>("mpsflow::ParticleSet::n", n_all);
    kind = View<int*>("mpsflow::ParticleSet::kind", n_all);
    id = View<long long*>("mpsflow::ParticleSet::id", n_all);
  }
};

/// f(a's view, b's view) for each per-particle field of two sets, in one order (x, u, p, n, kind, id): what
/// copies or permutes a whole set names each field once.
template <int D, class F>
void for_each_field(ParticleSet<D>& a, ParticleSet<D>& b, F&& f) {
  f(a.x, b.x);
  f(a.u, b.u);
  f(a.p, b.p);
  f(a.n, b.n);
  f(a.kind, b.kind);
  f(a.id, b.id);
}

/// Kept buffers for particle sets that a step makes anew (on several ranks: the particles received, the set
/// with its migrants or its ghosts appended): `get` returns a set whose views are the front of buffers that grow
/// with 25 % headroom (Scratch), so a step of about the last step's size allocates nothing. A set from `get`
/// is valid until the next `get` of the same store.
template <int D>
class ParticleStore {
 public:
  ParticleSet<D> get(Index owned, Index ghost = 0) {
    ParticleSet<D> s;
    s.num_owned = owned;
    s.num_ghost = ghost;
    const size_t n = size_t(owned) + size_t(ghost);
    s.x = x_.get(n);
    s.u = u_.get(n);
    s.p = p_.get(n);
    s.n = n_.get(n);
    s.kind = kind_.get(n);
    s.id = id_.get(n);
    return s;
  }
  /// Whether `s`'s positions are this store's buffer (then a `get` would overwrite them).
  bool holds(const ParticleSet<D>& s) const { return x_.data() != nullptr && s.x.data() == x_.data(); }

 private:
  Scratch<double* [D]> x_{"mpsflow::ParticleSet::x"}, u_{"mpsflow::ParticleSet::u"};
  Scratch<double*> p_{"mpsflow::ParticleSet::p"}, n_{"mpsflow::ParticleSet::n"};
  Scratch<int*> kind_{"mpsflow::ParticleSet::kind"};
  Scratch<long long*> id_{"mpsflow::ParticleSet::id"};
};

/// Two stores taken by turns for a set made from another (a concatenation, a reordering): the new set goes into
/// the store that holds neither of its sources, so a run whose set lives in one writes the next into the other.
template <int D>
class ParticleStorePair {
 public:
  ParticleSet<D> get_avoiding(const ParticleSet<D>& a, const ParticleSet<D>& b, Index owned, Index ghost = 0) {
    ParticleStore<D>& store = s_[0].holds(a) || s_[0].holds(b) ? s_[1] : s_[0];
    if (store.holds(a) || store.holds(b))
      throw std::logic_error("ParticleStorePair: both stores hold a source of the new set");
    return store.get(owned, ghost);
  }

 private:
  ParticleStore<D> s_[2];
};

}  // namespace mpsflow
