#pragma once
/// \file Scene.hpp
/// \brief The case geometry: a tank with wall and dummy layers (open or closed top), water blocks, an
/// optional seeded perturbation of the fluid particles, and the body force.
#include <Teuchos_ParameterList.hpp>
#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "mpsflow/core/ParticleSet.hpp"

namespace mpsflow {

/// Body force g(t): constant, or the designed exponentially excited sinusoid of the paper (eq. 7),
/// g(t) = g (1 + a sin(2 pi t / T) exp(c pi t / T)).
struct Gravity {
  bool excited = false;
  std::array<double, 3> g{0.0, 0.0, -9.81};
  double period = 0.02;
  double amplitude = 0.5;
  double growth = 0.03;
  double factor(double t) const;  ///< g(t) / g
  static Teuchos::RCP<const Teuchos::ParameterList> getValidParameters();
  static Gravity from_parameters(Teuchos::ParameterList& list);
};

/// The particle layout of a case, built on the host.
struct SceneDescription {
  double d0 = 0.01;
  std::array<double, 3> tank_lo{0, 0, 0}, tank_size{1, 1, 1};
  bool open_top = true;
  int wall_layers = 1;
  int dummy_layers = -1;  ///< -1: enough to cover the largest kernel radius
  struct Block {
    std::array<double, 3> lo, hi;
    std::string name;  ///< the entry that made it, for messages ("Scene/Water", "Scene/Obstacles/Box")
  };
  std::vector<Block> water;
  std::vector<Block> boxes;  ///< solid obstacles: a wall layer and dummy layers inside each face, hollow beyond
  /// A gate (Scene/Gate): a solid box shelled like an obstacle, but on every face inside the tank, its bottom
  /// too (it lifts off the floor), that rises along the vertical axis at `speed` from t = 0 until it has risen
  /// `travel` (a lifted door: what the water meets when it is released from behind one).
  struct Gate {
    bool enabled = false;
    Block box{{0, 0, 0}, {0, 0, 0}, "Scene/Gate"};
    double speed = 1.0, travel = 0.0;
    /// How far the gate has risen at time t.
    double lift(double t) const { return enabled ? std::min(speed * std::max(t, 0.0), travel) : 0.0; }
  };
  Gate gate;
  bool perturb = false;
  double perturb_fraction = 0.5, perturb_amplitude = 0.05;  ///< amplitude in d0
  unsigned perturb_seed = 1;

  static Teuchos::RCP<const Teuchos::ParameterList> getValidParameters();
  /// Validates the sublist and sets defaults; "Obstacles" holds sublists of any name, each a box.
  static void validate(Teuchos::ParameterList& list);
  static SceneDescription from_parameters(Teuchos::ParameterList& list, int dim);
  /// Refuses a scene that would run silently wrong: a tank of no size, a water block or an obstacle that is
  /// inverted, empty or outside the tank, a particle spacing larger than the water block (no fluid).
  /// Each message names the entry and what is valid.
  void check_geometry(int dim) const;
  /// The particle count build_particles would make, from the lattice alone (no allocation): the water blocks
  /// plus the tank's full shell of wall and dummy layers (an upper bound for an open tank and obstacles
  /// left out, which stay small beside the tank's shell).
  double estimate_particles(int dim, double max_radius) const;
};

/// Positions and kinds of a scene, before they go to the device.
struct HostParticles {
  std::vector<double> x;  ///< 3 per particle (z = 0 in 2D)
  std::vector<int> kind;
  long long gate_begin = -1;  ///< the gate's particles are those from this index (their ids) on; -1: no gate
  size_t size() const { return kind.size(); }
  size_t count(Kind k) const;
};

/// The lattice cells a tank of this size holds along one axis: those whose centre, (k + 1/2) d0 from the tank's
/// lower corner, lies inside it; the wall's first layer is the next cell.
int tank_cells(double size, double d0);

/// Lays out the particles of a scene in dimension dim (2: x-z plane of the description's x and z).
HostParticles build_particles(const SceneDescription& scene, int dim, double max_radius);

/// Copies host particles into a device particle set (velocity and pressure zero, ids in order).
template <int D>
ParticleSet<D> to_particle_set(const HostParticles& h) {
  ParticleSet<D> ps(Index(h.size()));
  auto x = Kokkos::create_mirror_view(ps.x);
  auto kind = Kokkos::create_mirror_view(ps.kind);
  auto id = Kokkos::create_mirror_view(ps.id);
  for (size_t i = 0; i < h.size(); ++i) {
    for (int k = 0; k < D; ++k) x(i, k) = h.x[3 * i + k];
    kind(i) = h.kind[i];
    id(i) = (long long)i;
  }
  Kokkos::deep_copy(ps.x, x);
  Kokkos::deep_copy(ps.kind, kind);
  Kokkos::deep_copy(ps.id, id);
  return ps;
}

}  // namespace mpsflow
