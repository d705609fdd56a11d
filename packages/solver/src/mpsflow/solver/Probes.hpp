#pragma once
/// \file Probes.hpp
/// \brief Probes sampled every step.
///
/// - pressure-point: kernel-weighted mean of the pressure of the sampled particles (fluid, or fluid and
///   wall) within Radius of Position, sum_j w(r_j) p_j / sum_j w(r_j) with the MPS kernel (r clamped to
///   1e-3 re so a particle on the point counts finitely); NaN when nothing is in reach. A sensor on a wall
///   face sits between the fluid and the wall particles, so fluid-and-wall averages both sides.
/// - water-height: along the vertical line through Position, the fluid number density n_f(z) (fluid
///   particles only, kernel radius Radius) is sampled every d0/4 from the bottom up; the height is the first
///   z where n_f drops below half of n0 (n0 of the same radius): at a flat free surface that is about half a
///   spacing above the top particle layer, where the physical surface is. A line dry at its lowest sample
///   (half a spacing above the floor) reads 0. A film of one layer has n_f = 0.45 n0 (3D, re = 2.1 d0: its
///   in-plane neighbours only) and reads 0 too: the thinnest film this method sees is two layers.
///   With `Height Method` = column-volume the height is instead the volume per unit area of the fluid column
///   connected to the floor: sum_j W(r_h,j) d0^D over the particles within Radius of the line, W the cone
///   (1 - r_h/R) normalised to unit integral over the disc (3D) or segment (2D), from the lowest particle up to
///   the first vertical gap wider than 1.5 d0 (spray above the surface is not water at the gauge). A flat
///   film of k layers reads k d0 (to the lattice sum of the cone at R = 2.1 d0: -0.6 % in 3D, up to +2.0 % in
///   2D), one layer d0.
///
/// On several ranks each rank sums over its owned particles (never its ghosts, which would count twice) and
/// the sums, or the water-height line's particles, are combined over the ranks: a probe near a rank boundary
/// reads what it reads on one rank (to the round-off of the summation order).
#include <Teuchos_Array.hpp>
#include <Teuchos_ParameterList.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mpsflow/core/Kernel.hpp"
#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/parallel/Collective.hpp"

namespace mpsflow {

struct ProbeDefinition {
  enum class Type { PressurePoint, WaterHeight } type = Type::PressurePoint;
  std::string name;
  double position[3] = {0, 0, 0};
  double radius = 0.0;
  bool include_wall = false;
  double d0 = 0.0, bottom = 0.0, top = 1.0;  // water-height sampling range
  double n0 = 0.0;                           // water-height reference
  bool column_volume = false;                // water-height: Height Method = column-volume
};

/// Reads the "Probes" sublist (already validated).
template <int D>
std::vector<ProbeDefinition> read_probes(const Teuchos::ParameterList& probes, double d0, double bottom, double top) {
  std::vector<ProbeDefinition> out;
  for (auto it = probes.begin(); it != probes.end(); ++it) {
    const std::string& name = probes.name(it);
    const Teuchos::ParameterList& p = probes.sublist(name);
    ProbeDefinition d;
    d.name = name;
    d.type = p.get<std::string>("Type") == "water-height" ? ProbeDefinition::Type::WaterHeight
                                                           : ProbeDefinition::Type::PressurePoint;
    const auto pos = p.get<Teuchos::Array<double>>("Position");
    if (int(pos.size()) != D)
      throw std::invalid_argument("Probes/" + name + "/Position needs " + std::to_string(D) + " components");
    for (int k = 0; k < D; ++k) d.position[k] = pos[k];
    d.radius = p.get<double>("Radius re/d0") * d0;
    d.include_wall = p.get<std::string>("Sample Kinds") == "fluid-and-wall";
    d.d0 = d0;
    d.bottom = bottom;
    d.top = top;
    d.n0 = lattice_reference<D>(d0, d.radius).n0;
    d.column_volume = p.get<std::string>("Height Method") == "column-volume";
    out.push_back(d);
  }
  return out;
}

template <int D>
double sample_pressure(const ParticleSet<D>& ps, const ProbeDefinition& probe, MPI_Comm comm = MPI_COMM_SELF) {
  const auto x = ps.x;
  const auto p = ps.p;
  const auto kind = ps.kind;
  const double re = probe.radius;
  const bool wall = probe.include_wall;
  double c[D];
  for (int k = 0; k < D; ++k) c[k] = probe.position[k];
  double wsum = 0.0, psum = 0.0;
  Kokkos::parallel_reduce(
      "mpsflow::Probe::pressure", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, double& ws, double& ps_) {
        const bool take = kind(i) == kind_id(Kind::Fluid) || (wall && kind(i) == kind_id(Kind::Wall));
        if (!take) return;
        double r2 = 0.0;
        for (int k = 0; k < D; ++k) r2 += (x(i, k) - c[k]) * (x(i, k) - c[k]);
        const double w = kernel_w(Kokkos::Experimental::fmax(Kokkos::Experimental::sqrt(r2), 1e-3 * re), re);
        ws += w;
        ps_ += w * p(i);
      },
      wsum, psum);
  wsum = global_sum(comm, wsum);
  psum = global_sum(comm, psum);
  return wsum > 0.0 ? psum / wsum : std::numeric_limits<double>::quiet_NaN();
}

/// Height Method = column-volume, from the horizontal distances^2 and heights of the fluid particles within
/// Radius of the line: the cone-weighted volume per unit area of the column connected to the floor.
template <int D>
double column_volume_height(const std::vector<double>& rh2, const std::vector<double>& z,
                            const ProbeDefinition& probe) {
  std::vector<int> order(z.size());
  for (size_t a = 0; a < order.size(); ++a) order[a] = int(a);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return z[a] < z[b]; });
  const double R = probe.radius;
  // W integrates to 1: over the disc, int (1 - r/R) 2 pi r dr = pi R^2 / 3; over the segment, R.
  const double norm = D == 3 ? 3.0 / (M_PI * R * R) : 1.0 / R;
  double volume_d0 = 1.0;
  for (int k = 0; k < D; ++k) volume_d0 *= probe.d0;
  double h = 0.0, below = probe.bottom;
  for (const int a : order) {
    if (z[a] - below > 1.5 * probe.d0) break;  // a gap: what lies above is not connected to the floor
    h += norm * (1.0 - std::sqrt(rh2[a]) / R) * volume_d0;
    below = z[a];
  }
  return h;
}

template <int D>
double water_height_of_line(const std::vector<double>& local, const ProbeDefinition& probe, MPI_Comm comm);

/// One gauge on its own (the run samples every probe at once, ProbeSampler; this is the reference it is held to).
template <int D>
double sample_water_height(const ParticleSet<D>& ps, const ProbeDefinition& probe, MPI_Comm comm = MPI_COMM_SELF) {
  const auto x = ps.x;
  const auto kind = ps.kind;
  const double re = probe.radius;
  double c[D];
  for (int k = 0; k < D; ++k) c[k] = probe.position[k];
  // Gather the fluid particles within re of the line (few: count them, then list them, so that the list is
  // of their size and not the whole set's), then sample n_f(z) on the host.
  auto near = KOKKOS_LAMBDA(const int i) {
    double r2 = 0.0;
    for (int k = 0; k < D - 1; ++k) r2 += (x(i, k) - c[k]) * (x(i, k) - c[k]);
    return kind(i) == kind_id(Kind::Fluid) && r2 < re * re;
  };
  int count = 0;
  Kokkos::parallel_reduce(
      "mpsflow::Probe::count_near_line", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, int& acc) { acc += near(i) ? 1 : 0; }, count);
  View<int*> flag = uninitialized_view<int*>("mpsflow::Probe::near_line", count);  // the scan writes each
  Kokkos::parallel_scan(
      "mpsflow::Probe::near_line", RangePolicy(0, ps.num_owned),
      KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
        if (!near(i)) return;
        if (final) flag(acc) = i;
        ++acc;
      },
      count);
  auto hflag = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), flag);
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x);
  std::vector<double> local(2 * size_t(count));  // (r_h^2, z) pairs of this rank's particles near the line
  for (int a = 0; a < count; ++a) {
    const int i = hflag(a);
    double r2 = 0.0;
    for (int k = 0; k < D - 1; ++k) r2 += (hx(i, k) - c[k]) * (hx(i, k) - c[k]);
    local[2 * a] = r2;
    local[2 * a + 1] = hx(i, D - 1);
  }
  return water_height_of_line<D>(local, probe, comm);
}

/// A water-height gauge from this rank's (r_h^2, z) pairs of the fluid particles within Radius of its line
/// (collective: every rank's pairs are gathered).
template <int D>
double water_height_of_line(const std::vector<double>& local, const ProbeDefinition& probe, MPI_Comm comm) {
  const std::vector<double> all = all_gather(comm, local);
  const int count = int(all.size() / 2);
  const double re = probe.radius;
  std::vector<double> rh2(count), z(count);
  for (int a = 0; a < count; ++a) {
    rh2[a] = all[2 * a];
    z[a] = all[2 * a + 1];
  }
  if (probe.column_volume) return column_volume_height<D>(rh2, z, probe);
  const double dz = 0.25 * probe.d0;
  for (double zs = probe.bottom + 0.5 * probe.d0; zs <= probe.top; zs += dz) {
    double n = 0.0;
    for (int a = 0; a < count; ++a) n += kernel_w(std::sqrt(rh2[a] + (z[a] - zs) * (z[a] - zs)), re);
    if (n < 0.5 * probe.n0) return zs == probe.bottom + 0.5 * probe.d0 ? 0.0 : zs - probe.bottom;  // dry: 0
  }
  return probe.top - probe.bottom;
}

/// Collective when comm has several ranks.
template <int D>
double sample_probe(const ParticleSet<D>& ps, const ProbeDefinition& probe, MPI_Comm comm = MPI_COMM_SELF) {
  return probe.type == ProbeDefinition::Type::WaterHeight ? sample_water_height<D>(ps, probe, comm)
                                                          : sample_pressure<D>(ps, probe, comm);
}

/// Every probe of a step in at most three passes over the particles, whatever their number (the probes one by
/// one take one pass a pressure point and two a gauge: 16 for SPHERIC Test 2's eight and four). One pass sums
/// every pressure point's weights; one counts and one lists the fluid near any gauge's line, which each gauge
/// then takes its own from, in the same order. The values are those of sample_probe, to the bit (the same
/// sums in the same order; `ctest -R probes` compares them). The probes' definitions stay on the device and
/// the near-line list is kept from one step to the next.
template <int D>
class ProbeSampler {
 public:
  explicit ProbeSampler(std::vector<ProbeDefinition> probes) : probes_(std::move(probes)) {
    for (size_t k = 0; k < probes_.size(); ++k)
      (probes_[k].type == ProbeDefinition::Type::WaterHeight ? gauges_ : points_).push_back(int(k));
    points_def_ = definitions(points_, "mpsflow::Probe::points");
    gauges_def_ = definitions(gauges_, "mpsflow::Probe::gauges");
  }

  /// The value of every probe, in their order (collective when comm has several ranks).
  std::vector<double> sample(const ParticleSet<D>& ps, MPI_Comm comm) {
    std::vector<double> out(probes_.size(), 0.0);
    if (!points_.empty()) sample_points(ps, comm, out);
    if (!gauges_.empty()) sample_gauges(ps, comm, out);
    return out;
  }

 private:
  /// Per probe: the point (or the line's horizontal position), the radius, and whether walls are sampled.
  View<double**> definitions(const std::vector<int>& which, const char* label) const {
    View<double**> d(std::string(label), std::max<size_t>(which.size(), 1), size_t(D + 2));
    auto h = Kokkos::create_mirror_view(d);
    for (size_t a = 0; a < which.size(); ++a) {
      const ProbeDefinition& p = probes_[which[a]];
      for (int k = 0; k < D; ++k) h(a, k) = p.position[k];
      h(a, D) = p.radius;
      h(a, D + 1) = p.include_wall ? 1.0 : 0.0;
    }
    Kokkos::deep_copy(d, h);
    return d;
  }

  /// sum_j w(r_j) and sum_j w(r_j) p_j of every pressure point, as sample_pressure sums them.
  struct PointSums {
    using value_type = double[];
    using size_type = unsigned;
    unsigned value_count;
    View<double**> def;
    decltype(ParticleSet<D>::x) x;
    decltype(ParticleSet<D>::p) p;
    decltype(ParticleSet<D>::kind) kind;
    KOKKOS_INLINE_FUNCTION void operator()(const int i, value_type sums) const {
      const bool fluid = kind(i) == kind_id(Kind::Fluid), wall = kind(i) == kind_id(Kind::Wall);
      if (!fluid && !wall) return;
      for (unsigned a = 0; 2 * a < value_count; ++a) {
        if (!fluid && def(a, D + 1) == 0.0) continue;
        const double re = def(a, D);
        double r2 = 0.0;
        for (int k = 0; k < D; ++k) r2 += (x(i, k) - def(a, k)) * (x(i, k) - def(a, k));
        if (r2 > 1.0001 * re * re) continue;  // w = 0 there, and a sum + 0 is the sum
        const double w = kernel_w(Kokkos::Experimental::fmax(Kokkos::Experimental::sqrt(r2), 1e-3 * re), re);
        sums[2 * a] += w;
        sums[2 * a + 1] += w * p(i);
      }
    }
    KOKKOS_INLINE_FUNCTION void init(value_type sums) const {
      for (unsigned j = 0; j < value_count; ++j) sums[j] = 0.0;
    }
    KOKKOS_INLINE_FUNCTION void join(volatile value_type dst, const volatile value_type src) const {
      for (unsigned j = 0; j < value_count; ++j) dst[j] += src[j];
    }
  };

  void sample_points(const ParticleSet<D>& ps, MPI_Comm comm, std::vector<double>& out) {
    const size_t K = points_.size();
    sums_.assign(2 * K, 0.0);
    PointSums f{unsigned(2 * K), points_def_, ps.x, ps.p, ps.kind};
    Kokkos::View<double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged> result(sums_.data(), 2 * K);
    Kokkos::parallel_reduce("mpsflow::Probe::pressure_points", RangePolicy(0, ps.num_owned), f, result);
    for (size_t a = 0; a < K; ++a) {
      const double ws = global_sum(comm, sums_[2 * a]), psum = global_sum(comm, sums_[2 * a + 1]);
      out[points_[a]] = ws > 0.0 ? psum / ws : std::numeric_limits<double>::quiet_NaN();
    }
  }

  void sample_gauges(const ParticleSet<D>& ps, MPI_Comm comm, std::vector<double>& out) {
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto def = gauges_def_;
    const int K = int(gauges_.size());
    auto near_any = KOKKOS_LAMBDA(const int i) {
      if (kind(i) != kind_id(Kind::Fluid)) return false;
      for (int a = 0; a < K; ++a) {
        double r2 = 0.0;
        for (int k = 0; k < D - 1; ++k) r2 += (x(i, k) - def(a, k)) * (x(i, k) - def(a, k));
        if (r2 < def(a, D) * def(a, D)) return true;
      }
      return false;
    };
    int count = 0;
    Kokkos::parallel_reduce(
        "mpsflow::Probe::count_near_lines", RangePolicy(0, ps.num_owned),
        KOKKOS_LAMBDA(const int i, int& acc) { acc += near_any(i) ? 1 : 0; }, count);
    View<int*> list = near_.get(size_t(count));
    Kokkos::parallel_scan(
        "mpsflow::Probe::near_lines", RangePolicy(0, ps.num_owned), KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
          if (!near_any(i)) return;
          if (final) list(acc) = i;
          ++acc;
        },
        count);
    auto hlist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list);
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x);
    for (int a = 0; a < K; ++a) {
      const ProbeDefinition& probe = probes_[gauges_[a]];
      const double re = probe.radius;
      local_.clear();
      for (int q = 0; q < count; ++q) {  // the particles near this line, in index order as sample_water_height's
        const int i = hlist(q);
        double r2 = 0.0;
        for (int k = 0; k < D - 1; ++k) r2 += (hx(i, k) - probe.position[k]) * (hx(i, k) - probe.position[k]);
        if (!(r2 < re * re)) continue;
        local_.push_back(r2);
        local_.push_back(hx(i, D - 1));
      }
      out[gauges_[a]] = water_height_of_line<D>(local_, probe, comm);
    }
  }

  std::vector<ProbeDefinition> probes_;
  std::vector<int> points_, gauges_;  ///< the probes' indices of each type
  View<double**> points_def_, gauges_def_;
  Scratch<int*> near_{"mpsflow::Probe::near_lines"};
  std::vector<double> sums_, local_;
};

}  // namespace mpsflow
