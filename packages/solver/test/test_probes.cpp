/// Water-height probes on flat films of k lattice layers (fluid particles at z = (l + 1/2) d0 above the floor,
/// l < k), in 2D and 3D, with the line on a lattice column and between columns: both height methods against
/// the film's thickness k d0, the one-layer film that the number-density method cannot see, a droplet above
/// a gap that the column volume must not count, and a dry line.
/// ProbeSampler (every probe of a step in three passes) against the probes one by one, to the bit, on a film
/// with walls and random pressures: pressure points of both sample kinds and radii, one out of reach (NaN),
/// gauges of both methods, in mixed order.
/// Catches: a wrong normalisation of the cone, a method that reads the top particle's centre instead of the
/// surface, a connected-column walk that takes spray or stops inside the film.
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "TestSupport.hpp"
#include "mpsflow/solver/Probes.hpp"

using namespace mpsflow;

namespace {
constexpr double kD0 = 0.02;

/// A film of `layers` lattice layers over [0, 20 d0]^(D-1), plus (droplet) one particle 4 d0 above its top.
template <int D>
ParticleSet<D> film(int layers, bool droplet) {
  const int side = 21;
  std::vector<std::array<double, D>> pos;
  for (int l = 0; l < layers; ++l)
    for (int a = 0; a < side; ++a)
      for (int b = 0; b < (D == 3 ? side : 1); ++b) {
        std::array<double, D> p{};
        p[0] = a * kD0;
        if (D == 3) p[1] = b * kD0;
        p[D - 1] = (l + 0.5) * kD0;
        pos.push_back(p);
      }
  if (droplet) {
    std::array<double, D> p{};
    p[0] = 10 * kD0;
    if (D == 3) p[1] = 10 * kD0;
    p[D - 1] = (layers + 4.0) * kD0;
    pos.push_back(p);
  }
  ParticleSet<D> ps(Index(pos.size()));
  auto x = Kokkos::create_mirror_view(ps.x);
  auto kind = Kokkos::create_mirror_view(ps.kind);
  for (size_t i = 0; i < pos.size(); ++i) {
    for (int k = 0; k < D; ++k) x(i, k) = pos[i][k];
    kind(i) = kind_id(Kind::Fluid);
  }
  Kokkos::deep_copy(ps.x, x);
  Kokkos::deep_copy(ps.kind, kind);
  return ps;
}

template <int D>
ProbeDefinition gauge(double offset, bool column_volume) {
  ProbeDefinition p;
  p.type = ProbeDefinition::Type::WaterHeight;
  p.name = "H";
  p.position[0] = (10.0 + offset) * kD0;  // mid-film, on a lattice column (offset 0) or between columns
  if (D == 3) p.position[1] = (10.0 + offset) * kD0;
  p.radius = 2.1 * kD0;
  p.d0 = kD0;
  p.bottom = 0.0;
  p.top = 1.0;
  p.n0 = lattice_reference<D>(kD0, p.radius).n0;
  p.column_volume = column_volume;
  return p;
}

template <int D>
void run() {
  const std::string dim = std::to_string(D) + "D ";
  for (const double offset : {0.0, 0.5}) {
    const std::string where = offset == 0.0 ? " (line on a column)" : " (line between columns)";
    for (const int layers : {1, 2, 4}) {
      const auto ps = film<D>(layers, false);
      // The cone summed over the lattice instead of integrated: in 2D sum_x (1 - |x|/R) / R = 2.1428 / 2.1 on a
      // column (+2.0 %), in 3D 4.59 / 4.618 (-0.6 %) at R = 2.1 d0; the tolerances hold those and no more.
      const double h = sample_water_height<D>(ps, gauge<D>(offset, true));
      test::check_near(h / kD0, layers, (D == 2 ? 0.025 : 0.01) * layers,
                       dim + "column volume: a film of " + std::to_string(layers) + " layers reads its thickness" + where);
      if (layers >= 2) {
        const double hn = sample_water_height<D>(ps, gauge<D>(offset, false));
        test::check_near(hn / kD0, layers, 0.5,
                         dim + "number density: a film of " + std::to_string(layers) + " layers, to half a layer" + where);
      }
    }
    // One layer: on a column n_f = 0.45 n0 (3D) and the number density reads the film as dry; between columns
    // the nearest particles are 0.7 d0 away and it reads a height: the method sees one layer or not by
    // where the line sits, which is what the column volume removes.
    const auto one = film<D>(1, false);
    const double h1 = sample_water_height<D>(one, gauge<D>(offset, false));
    test::check(offset == 0.0 ? h1 == 0.0 : h1 > 0.0,
                dim + "number density: one layer reads " + test::str(h1 / kD0) + " d0" + where);
    const auto spray = film<D>(2, true);
    test::check_near(sample_water_height<D>(spray, gauge<D>(offset, true)) / kD0, 2.0, D == 2 ? 0.05 : 0.02,
                     dim + "column volume: a droplet 4 d0 above the film is not counted" + where);
  }
  const auto dry = film<D>(0, true);  // the droplet alone, 4 d0 up: nothing connected to the floor
  test::check(sample_water_height<D>(dry, gauge<D>(0.0, true)) == 0.0, dim + "column volume: a dry line reads 0");
}

ProbeDefinition point(double x, double y, double z, double radius_d0, bool wall) {
  ProbeDefinition p;
  p.name = "P";
  p.position[0] = x * kD0;
  p.position[1] = y * kD0;
  p.position[2] = z * kD0;
  p.radius = radius_d0 * kD0;
  p.include_wall = wall;
  return p;
}

template <int D>
void sampler_matches_single() {
  const std::string dim = std::to_string(D) + "D ";
  auto ps = film<D>(4, true);
  {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-500.0, 3000.0);
    auto kind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
    auto p = Kokkos::create_mirror_view(ps.p);
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    for (Index i = 0; i < ps.size(); ++i) {
      p(i) = u(rng);
      if (x(i, D - 1) < kD0) kind(i) = kind_id(Kind::Wall);  // the lowest layer: a floor sampled or not
    }
    Kokkos::deep_copy(ps.kind, kind);
    Kokkos::deep_copy(ps.p, p);
  }
  const double zd = D == 3 ? 1.0 : 0.0;  // the point's last coordinate is the height
  std::vector<ProbeDefinition> probes = {
      point(10.0, D == 3 ? 10.0 : 0.6, zd * 0.6, 2.1, true), gauge<D>(0.0, false),
      point(3.3, D == 3 ? 7.1 : 1.7, zd * 1.7, 1.5, false), gauge<D>(0.5, true),
      point(10.0, D == 3 ? 10.0 : 60.0, zd * 60.0, 2.1, true),  // out of reach of every particle: NaN
      point(15.2, D == 3 ? 4.4 : 0.5, zd * 0.5, 1.0, true),     gauge<D>(0.5, false), gauge<D>(0.0, true)};
  for (auto& p : probes)
    if (p.type == ProbeDefinition::Type::PressurePoint && D == 2) p.position[2] = 0.0;
  ProbeSampler<D> sampler(probes);
  for (int repeat = 0; repeat < 2; ++repeat) {  // the second with the kept buffers
    const std::vector<double> all = sampler.sample(ps, MPI_COMM_SELF);
    int same = 0, nan = 0;
    for (size_t k = 0; k < probes.size(); ++k) {
      const double one = sample_probe<D>(ps, probes[k]);
      if (std::isnan(one) && std::isnan(all[k])) ++nan;
      else if (std::memcmp(&one, &all[k], sizeof(double)) == 0) ++same;
    }
    test::check(same + nan == int(probes.size()) && nan == 1,
                dim + "ProbeSampler: " + std::to_string(same) + " of " + std::to_string(probes.size() - 1) +
                    " probes to the bit as one by one, the one out of reach NaN in both (" + std::to_string(nan) + ")" +
                    (repeat ? ", again with its kept buffers" : ""));
  }
}
}  // namespace

int main(int argc, char** argv) {
  test::Session session(argc, argv);
  run<2>();
  run<3>();
  sampler_matches_single<2>();
  sampler_matches_single<3>();
  return session.result();
}
