/// Operators against analytical fields on lattices (2D and 3D), errors printed:
/// - number density of a particle with full support equals n0;
/// - each Laplacian on constant, linear and quadratic fields;
/// - each gradient on a linear field; GC exact for linear fields on disordered positions, with its fallback;
/// - Dn/Dt of a uniform expansion against -n0 div u;
/// - particle shifting: at rest on a lattice, back from a crowded side, tangential on the surface, Taylor-exact;
/// - ECS: its two terms on compressed and uncompressed particles;
/// - DS: the separation it restores, momentum conservation, pairs beyond its distance untouched;
/// - the HS source the step calls (hs_source) against expanding, quadratic and solenoidal velocity fields;
/// - CMPS momentum conservation on an irregular set with random pressures (negative ones too), both references:
///   sum_i grad p_i = 0 to round-off;
/// - the CMPS reference on a cut support: a surface particle (p = 0) of a hydrostatic field is not pushed by a
///   negative pressure elsewhere with the surface reference, and is with the minimum reference.
/// - the free surface's hydrostatic Dirichlet value: rho g d0/2 on a horizontal top, 0 on a side and on a bottom
///   face and inside; with it the CMPS gradient of a surface particle of a hydrostatic lattice is exact (re =
///   1.45 d0, to 1e-10) or within 1.6 % (2.1 d0), where p = 0 at its centre gives about half.
/// Catches: sign errors, wrong normalisation (n0, lambda0, the (5-d) of HL), a non-antisymmetric gradient.
#include <algorithm>
#include <random>
#include <vector>

#include "TestSupport.hpp"
#include "mpsflow/operators/Operators.hpp"

using namespace mpsflow;

template <int D>
struct Lattice {
  ParticleSet<D> ps;
  int centre = 0;
};

/// A (2m+1)^D lattice of fluid particles, spacing d0, centred at the origin; optional random jitter.
template <int D>
Lattice<D> make_lattice(int m, double d0, double jitter = 0.0) {
  const int side = 2 * m + 1;
  int n = 1;
  for (int k = 0; k < D; ++k) n *= side;
  Lattice<D> L{ParticleSet<D>(n), 0};
  auto x = Kokkos::create_mirror_view(L.ps.x);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) {
    int rem = i;
    bool centre = true;
    for (int k = 0; k < D; ++k) {
      const int c = rem % side - m;
      rem /= side;
      x(i, k) = c * d0 + jitter * d0 * u(rng);
      centre = centre && c == 0;
    }
    if (centre) L.centre = i;
  }
  Kokkos::deep_copy(L.ps.x, x);  // kind = 0 = fluid
  return L;
}

template <int D>
Scheme scheme_for(LaplacianModel lap, GradientModel grad, double d0) {
  Scheme s;
  s.laplacian = lap;
  s.gradient = grad;
  s.re_number_density = s.re_gradient = s.re_laplacian = s.re_source = 2.1 * d0;
  return s;
}

std::string gradient_name(GradientModel m) {
  return m == GradientModel::Standard ? "standard" : (m == GradientModel::CMPS ? "CMPS" : "CMPS-local-min");
}

template <int D>
double at(const View<double*>& v, int i) {
  double h = 0;
  Kokkos::deep_copy(h, Kokkos::subview(v, i));
  return h;
}

template <int D>
void laplacians_and_gradients() {
  const double d0 = 0.1;
  const std::string dim = std::to_string(D) + "D";
  Lattice<D> L = make_lattice<D>(4, d0);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(L.ps, 2.1 * d0);
  const int n = L.ps.size();
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);

  // phi = sum_k c_k x_k^2 + linear part: lap phi = 2 sum c_k
  const double c[3] = {1.0, 2.0, 3.0}, lin[3] = {0.7, -1.3, 0.4};
  View<double*> quad("quad", n), linear("linear", n), constant("constant", n), out("out", n);
  auto hq = Kokkos::create_mirror_view(quad);
  auto hl = Kokkos::create_mirror_view(linear);
  double lap_exact = 0.0;
  for (int k = 0; k < D; ++k) lap_exact += 2.0 * c[k];
  for (int i = 0; i < n; ++i) {
    hq(i) = 5.0;
    hl(i) = 5.0;
    for (int k = 0; k < D; ++k) {
      hq(i) += c[k] * hx(i, k) * hx(i, k) + lin[k] * hx(i, k);
      hl(i) += lin[k] * hx(i, k);
    }
  }
  Kokkos::deep_copy(quad, hq);
  Kokkos::deep_copy(linear, hl);
  Kokkos::deep_copy(constant, 5.0);

  for (LaplacianModel model : {LaplacianModel::Standard, LaplacianModel::HL}) {
    Operators<D> ops(scheme_for<D>(model, GradientModel::Standard, d0), d0);
    const std::string name = dim + (model == LaplacianModel::HL ? " HL" : " standard") + " Laplacian";
    ops.number_density(L.ps, nl, L.ps.n);
    test::check_near(at<D>(L.ps.n, L.centre), ops.constants().n0_number_density, 1e-12,
                     dim + " number density with full support equals n0");
    ops.laplacian(L.ps, constant, nl, kAllKinds, kAllKinds, out);
    test::check_near(at<D>(out, L.centre), 0.0, 1e-9, name + " of a constant");
    ops.laplacian(L.ps, linear, nl, kAllKinds, kAllKinds, out);
    test::check_near(at<D>(out, L.centre), 0.0, 1e-9, name + " of a linear field");
    ops.laplacian(L.ps, quad, nl, kAllKinds, kAllKinds, out);
    const double v = at<D>(out, L.centre);
    const double rel = std::abs(v - lap_exact) / lap_exact;
    std::cout << "  " << name << " of a quadratic: " << v << " (exact " << lap_exact << ", relative error " << rel
              << ")\n";
    if (model == LaplacianModel::Standard) {
      test::check(rel < 1e-10, name + " is exact for quadratics on the lattice (lambda0 is built for it)");
    } else if (D == 3) {
      // (1/n0) sum 2 re / r^3 x^2 is exact in the continuum; the lattice sum gives 2.146 for 2.
      test::check(rel < 0.08, name + " within 8 % on the lattice (lattice sum 2.146 for 2: see doc/theory.md)");
    } else {
      // Table 1's 2D form (w'' - w'/r) = 3 re / r^3 over-estimates by 3/2 in the continuum and by 2.13x on
      // the lattice (doc/theory.md); this pins that characterisation.
      test::check(std::abs(v / lap_exact - 2.126) < 0.01, name + " equals 2.126 x exact on the lattice");
    }
  }

  for (GradientModel model : {GradientModel::Standard, GradientModel::CMPS, GradientModel::CMPSLocalMin}) {
    Operators<D> ops(scheme_for<D>(LaplacianModel::HL, model, d0), d0);
    View<double* [D]> g("grad", n);
    ops.gradient(L.ps, linear, nl, kAllKinds, kAllKinds, g);
    auto hg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g);
    double err = 0.0, mag = 0.0;
    for (int k = 0; k < D; ++k) {
      err = std::max(err, std::abs(hg(L.centre, k) - lin[k]));
      mag = std::max(mag, std::abs(hg(L.centre, k)));
    }
    const std::string name = dim + " " + gradient_name(model) + " gradient";
    std::cout << "  " << name << " of a linear field: max component error " << err << "\n";
    if (model == GradientModel::CMPSLocalMin)  // differentiates p - pmin, constant here (doc/theory.md)
      test::check(mag < 1e-10, name + " vanishes for a linear field on the lattice, as derived");
    else
      test::check(err < 1e-10, name + " is exact for linear fields on the lattice");
  }

  // The Wendland-derived gradient weight (Scheme/Gradient Kernel = wendland) with its own n0: exact for linear
  // fields on the lattice like the standard weight; with the standard kernel's n0 it would be off by their ratio.
  // CMPS's part beyond the difference form, 2 (p_i - C) sum r/r^2 w, is the term offset_coupling's G_i carries:
  // the CMPS gradient minus the difference form equals 2 p_i G_i at every particle (C = 0).
  for (GradientModel model : {GradientModel::Standard, GradientModel::CMPS}) {
    Scheme scheme = scheme_for<D>(LaplacianModel::HL, model, d0);
    scheme.gradient_wendland = true;
    Operators<D> ops(scheme, d0);
    test::check(std::abs(ops.constants().n0_gradient_weight - ops.constants().n0_gradient) >
                    0.5 * ops.constants().n0_gradient_weight,
                dim + " the Wendland weight's n0 differs from the standard kernel's (so the normalisation is tested)");
    View<double* [D]> g("grad", n);
    ops.gradient(L.ps, linear, nl, kAllKinds, kAllKinds, g);
    auto hg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g);
    double err = 0.0;
    for (int k = 0; k < D; ++k) err = std::max(err, std::abs(hg(L.centre, k) - lin[k]));
    const std::string name = dim + " " + gradient_name(model) + " gradient, Wendland weight";
    std::cout << "  " << name << " of a linear field: max component error " << err << "\n";
    test::check(err < 1e-10, name + " is exact for linear fields on the lattice");
  }
  {
    Scheme cmps = scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0), diff = cmps;
    diff.gradient = GradientModel::Difference;
    cmps.gradient_wendland = diff.gradient_wendland = true;
    cmps.cmps_clip_negative = false;
    Operators<D> oc(cmps, d0), od(diff, d0);
    View<double* [D]> gc("gc", n), gd("gd", n);
    oc.gradient(L.ps, quad, nl, kAllKinds, kAllKinds, gc);
    od.gradient(L.ps, quad, nl, kAllKinds, kAllKinds, gd);
    const OffsetCoupling<D> coupling = oc.offset_coupling(L.ps, nl, true);
    auto hc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), gc);
    auto hd = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), gd);
    double worst = 0.0, largest = 0.0;
    for (int k = 0; k < D; ++k) {
      auto hG = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), coupling.g[k]);
      for (int i = 0; i < n; ++i) {
        const double term = 2.0 * hq(i) * hG(i);
        worst = std::max(worst, std::abs(hc(i, k) - hd(i, k) - term));
        largest = std::max(largest, std::abs(term));
      }
    }
    std::cout << "  " << dim << " Wendland CMPS - difference form against 2 p G: " << worst << " (largest term "
              << largest << ")\n";
    test::check(largest > 1.0 && worst < 1e-9 * largest,
                dim + " with the Wendland weight, the CMPS term of offset_coupling is the gradient's own");
  }

  // HS: a uniform expansion u = e x has div u = D e; Dn/Dt = -n0 div u (continuum), lattice factor printed.
  {
    Operators<D> ops(scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0), d0);
    View<double* [D]> u("u", n);
    auto hu = Kokkos::create_mirror_view(u);
    const double e = 0.3;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) hu(i, k) = e * hx(i, k);
    Kokkos::deep_copy(u, hu);
    View<double*> dndt("dndt", n);
    ops.number_density_rate(L.ps, u, nl, dndt);
    const double ratio = at<D>(dndt, L.centre) / (-ops.constants().n0_source * D * e);
    std::cout << "  " << dim << " HS: Dn/Dt / (-n0 div u) = " << ratio << " on the lattice\n";
    test::check(ratio > 0.9 && ratio < 1.5, dim + " Dn/Dt has the sign and size of -n0 div u");
    // HL and HS share the kernel derivative: in 3D their lattice factors agree, so the PPE is consistent.
    if (D == 3) test::check_near(ratio, 2.146239559913286 / 2.0, 1e-9, "3D HS lattice factor equals HL's");
  }
}

/// The HS source the step calls (Operators::hs_source, fluid pairs) against analytical velocity fields on a
/// lattice, at a particle with full support away from the centre (x_i != 0):
/// - u = e x (uniform expansion): b_i = -(rho/dt) div u times the lattice factor of the kernel derivative
///   (in 3D HL's 2.146/2; in 2D the same sum over the square lattice);
/// - u_k = c_k x_k^2 (div u = 2 sum c_k x_k, varying in space): the same factor at every particle, since the
///   quadratic part of u_ij is even in r_ij and drops;
/// - u = a solenoidal shear (u_0 = x_1, u_1 = x_0 in 2D, plus u_2 = x_0 in 3D): b_i = 0.
/// Catches a sign error (compression must raise the pressure: b > 0 for div u < 0), a wrong n0 or dt scaling,
/// and a source that responds to rotation or shear.
template <int D>
void hs_source_analytical() {
  const double d0 = 0.1, rho = 1000.0, dt = 1e-3;
  const std::string dim = std::to_string(D) + "D";
  Lattice<D> L = make_lattice<D>(5, d0);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(L.ps, 2.1 * d0);
  const int n = L.ps.size();
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);
  Operators<D> ops(scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0), d0);
  // Particles with full support: at least 3 d0 from the lattice's edge (re = 2.1 d0).
  std::vector<int> inner;
  for (int i = 0; i < n; ++i) {
    bool in = true;
    for (int k = 0; k < D; ++k) in = in && std::abs(hx(i, k)) < 2.5 * d0;
    if (in) inner.push_back(i);
  }
  // b of a velocity field; with `role`, the step's call (only the rows, role 0, summed). b starts at 1 so that an
  // entry hs_source leaves unwritten shows.
  auto source_of = [&](auto field, const View<int*>& role = View<int*>()) {
    View<double* [D]> u("u", n);
    auto hu = Kokkos::create_mirror_view(u);
    for (int i = 0; i < n; ++i) {
      double xi[3] = {0, 0, 0}, ui[3] = {0, 0, 0};
      for (int k = 0; k < D; ++k) xi[k] = hx(i, k);
      field(xi, ui);
      for (int k = 0; k < D; ++k) hu(i, k) = ui[k];
    }
    Kokkos::deep_copy(u, hu);
    View<double*> b("b", n);
    Kokkos::deep_copy(b, 1.0);
    ops.hs_source(L.ps, u, nl, rho, dt, false, b, role, 0);
    return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
  };
  const double e = 0.3;
  auto expansion = [&](const double* x, double* u) {
    for (int k = 0; k < D; ++k) u[k] = e * x[k];
  };
  auto b_exp = source_of(expansion);
  const double factor = b_exp(L.centre) / (-(rho / dt) * D * e);
  std::cout << "  " << dim << " hs_source, uniform expansion: b / (-(rho/dt) div u) = " << factor << "\n";
  test::check(factor > 0.9 && factor < 1.5, dim + " hs_source has the sign and size of -(rho/dt) div u");
  // the same lattice sum as Dn/Dt's (number_density_rate): 1.073 in 3D (HL's 2.146/2), 1.417 in 2D
  {
    View<double* [D]> u("u", n);
    auto hu = Kokkos::create_mirror_view(u);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) hu(i, k) = e * hx(i, k);
    Kokkos::deep_copy(u, hu);
    View<double*> dndt("dndt", n);
    ops.number_density_rate(L.ps, u, nl, dndt);
    test::check_near(factor, at<D>(dndt, L.centre) / (-ops.constants().n0_source * D * e), 1e-12,
                     dim + " hs_source's lattice factor equals Dn/Dt's");
  }
  if (D == 3) test::check_near(factor, 2.146239559913286 / 2.0, 1e-9, "3D hs_source lattice factor equals HL's");
  double worst_uniform = 0.0;
  for (int i : inner) worst_uniform = std::max(worst_uniform, std::abs(b_exp(i) / b_exp(L.centre) - 1.0));
  test::check(worst_uniform < 1e-10, dim + " hs_source of a uniform expansion is the same at every inner particle");

  const double c[3] = {0.8, -1.7, 0.5};
  auto b_quad = source_of([&](const double* x, double* u) {
    for (int k = 0; k < D; ++k) u[k] = c[k] * x[k] * x[k];
  });
  double worst = 0.0, largest = 0.0;
  for (int i : inner) {
    double div = 0.0;
    for (int k = 0; k < D; ++k) div += 2.0 * c[k] * hx(i, k);
    const double expected = -(rho / dt) * div * factor;
    worst = std::max(worst, std::abs(b_quad(i) - expected));
    largest = std::max(largest, std::abs(expected));
  }
  std::cout << "  " << dim << " hs_source, u_k = c_k x_k^2: max |b - factor (-(rho/dt) div u)| = " << worst
            << " of max |b| " << largest << " over " << inner.size() << " particles\n";
  test::check(largest > 1e3 && worst < 1e-9 * largest,
              dim + " hs_source follows a spatially varying divergence with the lattice factor");

  auto b_shear = source_of([&](const double* x, double* u) {
    u[0] = x[1];
    u[1] = x[0];
    if (D == 3) u[2] = x[0];
  });
  double shear = 0.0;
  for (int i : inner) shear = std::max(shear, std::abs(b_shear(i)));
  std::cout << "  " << dim << " hs_source of a solenoidal shear: max |b| = " << shear << "\n";
  test::check(shear < 1e-9 * std::abs(b_exp(L.centre)), dim + " hs_source vanishes for a divergence-free field");

  // With the PPE's roles (the step's call): the rows (role `unknown`) get the very sums above, the others 0.
  const int unknown = 0, other = 1;
  View<int*> role("role", n);
  auto hrole = Kokkos::create_mirror_view(role);
  for (int i = 0; i < n; ++i) hrole(i) = i % 3 == 0 ? other : unknown;
  Kokkos::deep_copy(role, hrole);
  const auto hb = source_of(expansion, role);
  bool rows_same = true;
  int rows = 0;
  for (int i = 0; i < n; ++i) {
    rows += hrole(i) == unknown;
    rows_same = rows_same && (hrole(i) == unknown ? hb(i) == b_exp(i) : hb(i) == 0.0);
  }
  test::check(rows_same && rows > 0, dim + " hs_source with roles: the " + std::to_string(rows) +
                                         " rows' sums to the bit, 0 at the other particles");
}

/// GC (Gradient Correction): on the irregular start's positions (half the particles moved by +-0.05 d0 in the
/// horizontal axes, as Scene/Perturbation does) and on a strongly disordered set (+-0.2 d0 in every axis), the
/// corrected difference gradient of a linear field is exact to 1e-10 at every particle with enough neighbours,
/// the free-surface layer (half support) included; the uncorrected one is not (so the check can fail). A particle
/// whose neighbours lie on one line has a singular moment matrix: it falls back to the uncorrected sum.
template <int D>
void gradient_correction() {
  const double d0 = 0.1;
  const std::string dim = std::to_string(D) + "D";
  const double lin[3] = {0.7, -1.3, 0.4};
  struct Start {
    std::string name;
    bool irregular_start;
    double jitter;
  };
  for (const Start& start : {Start{"the irregular start", true, 0.0}, Start{"a +-0.2 d0 disorder", false, 0.2}}) {
    Lattice<D> L = make_lattice<D>(4, d0, start.jitter);
    const int n = L.ps.size();
    if (start.irregular_start) {
      auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);
      std::mt19937 rng(2012);
      std::uniform_real_distribution<double> pick(0.0, 1.0);
      for (int i = 0; i < n; ++i) {
        if (pick(rng) >= 0.5) continue;
        for (int k = 0; k < std::max(1, D - 1); ++k) hx(i, k) += (pick(rng) < 0.5 ? -0.05 : 0.05) * d0;
      }
      Kokkos::deep_copy(L.ps.x, hx);
    }
    NeighborSearch<D> search;
    const NeighborList nl = search.build(L.ps, 2.1 * d0);
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);
    View<double*> p("p", n);
    auto hp = Kokkos::create_mirror_view(p);
    for (int i = 0; i < n; ++i) {
      hp(i) = 5.0;
      for (int k = 0; k < D; ++k) hp(i) += lin[k] * hx(i, k);
    }
    Kokkos::deep_copy(p, hp);
    for (int variant : {0, 1, 2}) {  // uncorrected, GC, GC with the Wendland weight
      const bool gc = variant > 0;
      Scheme scheme = scheme_for<D>(LaplacianModel::HL, GradientModel::Difference, d0);
      scheme.gradient_correction = gc;
      scheme.gradient_wendland = variant == 2;
      Operators<D> ops(scheme, d0);
      View<double* [D]> g("g", n);
      ops.gradient(L.ps, p, nl, kAllKinds, kAllKinds, g);
      auto hg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g);
      // every particle but the lattice's edges and corners; the top layer (half support) stays in
      double worst = 0.0, worst_top = 0.0;
      int count = 0, top = 0;
      for (int i = 0; i < n; ++i) {
        bool inner = true;
        for (int k = 0; k + 1 < D; ++k) inner = inner && std::abs(hx(i, k)) < 2.5 * d0;
        inner = inner && hx(i, D - 1) > -2.5 * d0;
        if (!inner) continue;
        double e = 0.0;
        for (int k = 0; k < D; ++k) e = std::max(e, std::abs(hg(i, k) - lin[k]));
        worst = std::max(worst, e);
        ++count;
        if (hx(i, D - 1) > 3.5 * d0) {
          worst_top = std::max(worst_top, e);
          ++top;
        }
      }
      const std::string name = dim + " difference gradient" + (gc ? " with GC" : "") +
                               (variant == 2 ? " (Wendland weight)" : "") + " on " + start.name;
      std::cout << "  " << name << ": max component error " << worst << " over " << count << " particles (top layer "
                << worst_top << " over " << top << ")\n";
      if (gc)
        test::check(worst < 1e-10 && top > 0, name + " is exact for a linear field, the free-surface layer included");
      else
        test::check(worst > 1e-4, name + " is not exact (what GC corrects)");
    }
  }
  // Fallback: three particles on one line. Their moment matrix has rank 1 (det = 0), so GC must leave the
  // uncorrected sum (finite) instead of dividing by zero.
  {
    ParticleSet<D> ps(3);
    auto hx = Kokkos::create_mirror_view(ps.x);
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < D; ++k) hx(i, k) = 0.0;
      hx(i, 0) = (i - 1) * d0;
    }
    Kokkos::deep_copy(ps.x, hx);
    NeighborSearch<D> search;
    const NeighborList nl = search.build(ps, 2.1 * d0);
    View<double*> p("p", 3);
    auto hp = Kokkos::create_mirror_view(p);
    for (int i = 0; i < 3; ++i) hp(i) = lin[0] * hx(i, 0);
    Kokkos::deep_copy(p, hp);
    View<double* [D]> g0("g0", 3), g1("g1", 3);
    Scheme scheme = scheme_for<D>(LaplacianModel::HL, GradientModel::Difference, d0);
    Operators<D>(scheme, d0).gradient(ps, p, nl, kAllKinds, kAllKinds, g0);
    scheme.gradient_correction = true;
    Operators<D>(scheme, d0).gradient(ps, p, nl, kAllKinds, kAllKinds, g1);
    auto h0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g0);
    auto h1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g1);
    bool same = true;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < D; ++k) same = same && std::isfinite(h1(i, k)) && h1(i, k) == h0(i, k);
    test::check(same, dim + " GC falls back to the uncorrected gradient where the moment matrix is singular");
  }
}

/// DS (dynamic stabilisation): on a disordered set with random velocities and a solid row, pairs closer than
/// d_DS end the step separating at least at (d_DS - r)/dt (checked on the isolated pair, where only one pair
/// acts), the fluid's total momentum is unchanged where no solid is involved, a pair at or beyond d_DS is not
/// touched, and a fluid particle next to a solid gets the whole correction.
template <int D>
void dynamic_stabilization() {
  const double d0 = 0.1, dt = 1e-3, d_ds = 0.8 * d0;
  const std::string dim = std::to_string(D) + "D";
  Scheme scheme = scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0);
  Operators<D> ops(scheme, d0);
  // 1. an isolated fluid pair at 0.5 d0, approaching at 0.1 m/s each; a pair at 0.9 d0 far from it.
  {
    ParticleSet<D> ps(4);
    auto hx = Kokkos::create_mirror_view(ps.x);
    auto hu = Kokkos::create_mirror_view(ps.u);
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < D; ++k) hx(i, k) = hu(i, k) = 0.0;
    hx(1, 0) = 0.5 * d0;
    hu(0, 0) = 0.1;
    hu(1, 0) = -0.1;
    hx(2, 1) = hx(3, 1) = 10 * d0;
    hx(3, 0) = 0.9 * d0;
    hu(2, 0) = 0.1;
    hu(3, 0) = -0.1;
    Kokkos::deep_copy(ps.x, hx);
    Kokkos::deep_copy(ps.u, hu);
    NeighborSearch<D> search;
    const NeighborList nl = search.build(ps, 2.1 * d0);
    ops.stabilize(ps, nl, d_ds, dt);
    auto u1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
    auto x1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    test::check_near(u1(1, 0) - u1(0, 0), (d_ds - 0.5 * d0) / dt, 1e-12,
                     dim + " DS: a pair at 0.5 d0 separates at (d_DS - r)/dt after the step");
    test::check_near(u1(0, 0) + u1(1, 0), 0.0, 1e-12, dim + " DS: the pair's momentum is unchanged");
    // the relative velocity changed by (u1_1 - u1_0) - (-0.2); the separation by dt times that
    test::check_near(x1(1, 0) - x1(0, 0), 0.5 * d0 + dt * ((u1(1, 0) - u1(0, 0)) + 0.2), 1e-12,
                     dim + " DS: positions move by dt du");
    test::check(u1(2, 0) == 0.1 && u1(3, 0) == -0.1, dim + " DS: a pair at 0.9 d0 (beyond d_DS) is untouched");
  }
  // 2. a disordered fluid block with random velocities: momentum conserved; a solid next to one particle.
  {
    Lattice<D> L = make_lattice<D>(3, d0, 0.3);
    const int n = L.ps.size();
    auto hu = Kokkos::create_mirror_view(L.ps.u);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> v(-0.2, 0.2);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) hu(i, k) = v(rng);
    Kokkos::deep_copy(L.ps.u, hu);
    NeighborSearch<D> search;
    const NeighborList nl = search.build(L.ps, 2.1 * d0);
    double before[3] = {0, 0, 0}, after[3] = {0, 0, 0};
    std::vector<double> u0(n * D);  // a copy: on a host backend the mirror view is the view itself
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) {
        before[k] += hu(i, k);
        u0[i * D + k] = hu(i, k);
      }
    ops.stabilize(L.ps, nl, d_ds, dt);
    auto h1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.u);
    double changed = 0.0;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) {
        after[k] += h1(i, k);
        changed = std::max(changed, std::abs(h1(i, k) - u0[i * D + k]));
      }
    double drift = 0.0;
    for (int k = 0; k < D; ++k) drift = std::max(drift, std::abs(after[k] - before[k]));
    std::cout << "  " << dim << " DS on a +-0.3 d0 disordered block: largest du " << changed
              << " m/s, momentum change " << drift << "\n";
    test::check(changed > 1e-3, dim + " DS acts on the disordered block (some pair is closer than d_DS)");
    test::check(drift < 1e-12 * n, dim + " DS conserves the fluid's momentum to round-off");
  }
  // 3. a fluid particle 0.5 d0 above a wall particle, at rest: it gets the whole (d_DS - r)/dt, the wall none.
  {
    ParticleSet<D> ps(2);
    auto hx = Kokkos::create_mirror_view(ps.x);
    auto hk = Kokkos::create_mirror_view(ps.kind);
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k < D; ++k) hx(i, k) = 0.0;
    hx(0, D - 1) = 0.5 * d0;
    hk(0) = kind_id(Kind::Fluid);
    hk(1) = kind_id(Kind::Wall);
    Kokkos::deep_copy(ps.x, hx);
    Kokkos::deep_copy(ps.kind, hk);
    NeighborSearch<D> search;
    const NeighborList nl = search.build(ps, 2.1 * d0);
    ops.stabilize(ps, nl, d_ds, dt);
    auto h1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
    test::check_near(h1(0, D - 1), (d_ds - 0.5 * d0) / dt, 1e-12,
                     dim + " DS: a fluid particle at 0.5 d0 from a wall leaves it at (d_DS - r)/dt");
    test::check(h1(1, D - 1) == 0.0, dim + " DS: the wall does not move");
  }
}

/// The contact of close, approaching particles (collision model for fluid pairs, wall contact for fluid against
/// solids): a fluid particle 0.5 d0 above a wall particle, falling with a tangential velocity, leaves with the
/// normal velocity reflected at restitution e and the tangential one kept, its position moved by dt du; the wall
/// does not move; a separating particle, one beyond the distance, and any pair whose distance is 0 (off) are not
/// touched; an approaching fluid pair loses (1 + e) of its closing speed, shared equally (momentum unchanged).
template <int D>
void contact() {
  const double d0 = 0.1, dt = 1e-3, e = 0.2;
  const std::string dim = std::to_string(D) + "D";
  Scheme scheme = scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0);
  Operators<D> ops(scheme, d0);
  // Two particles: 0 fluid at x0 with velocity u0, 1 of kind k1 at the origin with velocity u1 (each along
  // axis `axis`), particle 0 also moving at 0.05 m/s along x when axis is vertical; one collide() with the given
  // distances; returns the set after it.
  auto collide_two = [&](Kind k1, int axis, double x0, double u0, double u1, double fluid_distance,
                         double solid_distance) {
    ParticleSet<D> ps(2);
    auto hx = Kokkos::create_mirror_view(ps.x);
    auto hu = Kokkos::create_mirror_view(ps.u);
    auto hk = Kokkos::create_mirror_view(ps.kind);
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k < D; ++k) hx(i, k) = hu(i, k) = 0.0;
    hx(0, axis) = x0;
    hu(0, axis) = u0;
    hu(1, axis) = u1;
    if (axis != 0) hu(0, 0) = 0.05;
    hk(0) = kind_id(Kind::Fluid);
    hk(1) = kind_id(k1);
    Kokkos::deep_copy(ps.x, hx);
    Kokkos::deep_copy(ps.u, hu);
    Kokkos::deep_copy(ps.kind, hk);
    NeighborSearch<D> search;
    const NeighborList nl = search.build(ps, 2.1 * d0);
    ops.collide(ps, nl, fluid_distance, e, solid_distance, e, dt);
    return ps;
  };
  // particle 0 at height h above a wall particle, falling (un < 0) or rising, with a tangential velocity
  struct After { double ut, un, z, wall_un; };
  auto against_wall = [&](double h, double un, double fluid_distance, double solid_distance) {
    ParticleSet<D> ps = collide_two(Kind::Wall, D - 1, h, un, 0.0, fluid_distance, solid_distance);
    auto u1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
    auto x1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    return After{u1(0, 0), u1(0, D - 1), x1(0, D - 1), u1(1, D - 1)};
  };
  const double wall_d = 0.8 * d0;
  After a = against_wall(0.5 * d0, -0.1, 0.0, wall_d);
  test::check_near(a.un, e * 0.1, 1e-15, dim + " wall contact: the approaching normal velocity is reflected at e");
  test::check(a.ut == 0.05, dim + " wall contact: the tangential velocity is kept");
  test::check_near(a.z, 0.5 * d0 + dt * (1 + e) * 0.1, 1e-15, dim + " wall contact: the position moves by dt du");
  test::check(a.wall_un == 0.0, dim + " wall contact: the wall does not move");
  test::check(against_wall(0.5 * d0, +0.1, 0.0, wall_d).un == 0.1, dim + " wall contact: a separating particle is not touched");
  test::check(against_wall(0.9 * d0, -0.1, 0.0, wall_d).un == -0.1, dim + " wall contact: beyond its distance nothing happens");
  test::check(against_wall(0.5 * d0, -0.1, 0.5 * d0, 0.0).un == -0.1,
              dim + " wall contact off (distance 0): the fluid-pair distance does not act on solids");
  // a fluid pair 0.4 d0 apart along x, closing at 0.2 m/s (particle 0 at -0.4 d0 moving +x, 1 moving -x)
  auto pair = [&](double fluid_distance, double solid_distance, double& u0, double& u1) {
    ParticleSet<D> ps = collide_two(Kind::Fluid, 0, -0.4 * d0, 0.1, -0.1, fluid_distance, solid_distance);
    auto h1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.u);
    u0 = h1(0, 0);
    u1 = h1(1, 0);
  };
  double u0 = 0, u1 = 0;
  pair(0.5 * d0, 0.0, u0, u1);
  test::check_near(u1 - u0, e * 0.2, 1e-15, dim + " collision: a fluid pair's closing speed is reflected at e");
  test::check_near(u0 + u1, 0.0, 1e-15, dim + " collision: the pair's momentum is unchanged");
  pair(0.0, wall_d, u0, u1);
  test::check(u0 == 0.1 && u1 == -0.1, dim + " collisions off (distance 0): the wall contact leaves fluid pairs alone");
}

/// ECS on three particles: at n0 with a compression rate (no density error) it adds |e| Dn/Dt = 0 and
/// |dt Dn/Dt/n0| (n - n0)/dt = 0: unchanged; compressed (n = 1.02 n0) and being compressed it adds a positive
/// term of the formula's size; compressed but at rest (Dn/Dt = 0) it adds nothing (the coefficients follow
/// the flow's compression rate, not the error alone).
template <int D>
void error_compensating_source() {
  const double d0 = 0.1, rho = 1000.0, dt = 1e-3;
  const std::string dim = std::to_string(D) + "D";
  Operators<D> ops(scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0), d0);
  const double n0 = ops.constants().n0_number_density;
  View<double*> n("n", 3), b("b", 3);
  auto hn = Kokkos::create_mirror_view(n);
  auto hb = Kokkos::create_mirror_view(b);
  const double rate = 0.5 * n0;  // Dn/Dt [1/s]
  const double b_hs = rho / (n0 * dt) * rate;
  hn(0) = n0;
  hb(0) = b_hs;
  hn(1) = 1.02 * n0;
  hb(1) = b_hs;
  hn(2) = 1.02 * n0;
  hb(2) = 0.0;
  Kokkos::deep_copy(n, hn);
  Kokkos::deep_copy(b, hb);
  ops.add_error_compensating_source(n, rho, dt, b);
  auto out = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
  const double expected = b_hs + rho / (n0 * dt) * (0.02 * rate + std::abs(dt * rate / n0) * 0.02 * n0 / dt);
  test::check_near(out(0), b_hs, 1e-9 * b_hs, dim + " ECS leaves a particle at n0 unchanged");
  test::check_near(out(1), expected, 1e-9 * expected, dim + " ECS adds its two terms for a compressed, compressing particle");
  test::check(out(1) > b_hs, dim + " ECS raises the source (and the pressure) where the fluid is compressed");
  test::check_near(out(2), 0.0, 1e-12, dim + " ECS adds nothing where Dn/Dt = 0");
}

/// Particle shifting on a lattice with a linear velocity field u = U0 + G x: interior particles of the lattice
/// do not move (gradC = 0); a particle pushed 0.2 d0 toward a neighbour moves back (away from the crowded side);
/// a top-layer particle (free surface, gradC normal to it) keeps only the tangential part, here none; and the
/// shifted particle's velocity is the linear field at its new position (the corrected Taylor step is exact).
template <int D>
void particle_shifting() {
  const double d0 = 0.1, dt = 1e-3;
  const std::string dim = std::to_string(D) + "D";
  Lattice<D> L = make_lattice<D>(5, d0);
  const int n = L.ps.size();
  auto hx = Kokkos::create_mirror_view(L.ps.x);
  Kokkos::deep_copy(hx, L.ps.x);
  int moved = -1, top = -1;
  for (int i = 0; i < n; ++i) {
    bool at_origin = true, mid = true;
    for (int k = 0; k < D; ++k) at_origin = at_origin && std::abs(hx(i, k) - (k == 0 ? d0 : 0.0)) < 1e-9;
    for (int k = 0; k + 1 < D; ++k) mid = mid && std::abs(hx(i, k)) < 1e-9;
    if (at_origin) moved = i;
    if (mid && std::abs(hx(i, D - 1) - 5 * d0) < 1e-9) top = i;
  }
  hx(moved, 0) -= 0.2 * d0;  // toward the centre particle: crowded on its -x side
  Kokkos::deep_copy(L.ps.x, hx);
  const double U0[3] = {1.0, -0.5, 0.3}, G[3][3] = {{0.4, -0.2, 0.1}, {0.3, 0.5, -0.6}, {-0.1, 0.2, 0.7}};
  auto field = [&](const double* x, double* u) {
    for (int k = 0; k < D; ++k) {
      u[k] = U0[k];
      for (int l = 0; l < D; ++l) u[k] += G[k][l] * x[l];
    }
  };
  auto hu = Kokkos::create_mirror_view(L.ps.u);
  for (int i = 0; i < n; ++i) {
    double xi[3] = {0, 0, 0}, ui[3];
    for (int k = 0; k < D; ++k) xi[k] = hx(i, k);
    field(xi, ui);
    for (int k = 0; k < D; ++k) hu(i, k) = ui[k];
  }
  Kokkos::deep_copy(L.ps.u, hu);
  std::vector<double> x0(n * D);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) x0[i * D + k] = hx(i, k);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(L.ps, 2.1 * d0);
  Operators<D> ops(scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0), d0);
  ops.number_density(L.ps, nl, L.ps.n);
  const double surface_n = 0.97 * ops.constants().n0_number_density;
  ops.shift(L.ps, nl, 1.0, 0.1 * d0, dt, surface_n);
  auto x1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);
  auto u1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.u);
  double still = 0.0;
  int checked = 0;
  for (int i = 0; i < n; ++i) {
    bool far = true;  // full support and not next to the moved particle
    for (int k = 0; k < D; ++k) far = far && std::abs(x0[i * D + k]) < 2.5 * d0;
    double dist2 = 0.0;
    for (int k = 0; k < D; ++k) dist2 += (x0[i * D + k] - x0[moved * D + k]) * (x0[i * D + k] - x0[moved * D + k]);
    if (!far || dist2 < (2.4 * d0) * (2.4 * d0)) continue;
    for (int k = 0; k < D; ++k) still = std::max(still, std::abs(x1(i, k) - x0[i * D + k]));
    ++checked;
  }
  const double back = x1(moved, 0) - x0[moved * D];
  double top_shift = 0.0;
  for (int k = 0; k < D; ++k) top_shift = std::max(top_shift, std::abs(x1(top, k) - x0[top * D + k]));
  double xm[3] = {0, 0, 0}, um[3];
  for (int k = 0; k < D; ++k) xm[k] = x1(moved, k);
  field(xm, um);
  double taylor = 0.0;
  for (int k = 0; k < D; ++k) taylor = std::max(taylor, std::abs(u1(moved, k) - um[k]));
  std::cout << "  " << dim << " shifting: lattice particles moved by at most " << still << " m; the pushed particle by "
            << back << " m in x; the top-layer particle by " << top_shift << " m; velocity error after the Taylor step "
            << taylor << " m/s\n";
  test::check(checked > 5 && still < 1e-15, dim + " shifting leaves particles of a full lattice in place");
  test::check(back > 1e-6 && back <= 0.1 * d0 + 1e-15, dim + " shifting moves a crowded particle back, within the cap");
  test::check(top_shift < 1e-15, dim + " shifting keeps only the tangential part on the free surface (none here)");
  test::check(taylor < 1e-10, dim + " shifting's Taylor step carries a linear velocity field exactly");
}

template <int D>
void cmps_momentum() {
  const double d0 = 0.1;
  Lattice<D> L = make_lattice<D>(4, d0, 0.2);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(L.ps, 2.1 * d0);
  const int n = L.ps.size();
  View<double*> p("p", n);
  auto hp = Kokkos::create_mirror_view(p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-300.0, 1000.0);  // negative pressures too
  for (int i = 0; i < n; ++i) hp(i) = u(rng);
  Kokkos::deep_copy(p, hp);
  struct Variant {
    GradientModel model;
    bool surface;
    std::string name;
  };
  for (const Variant& v : {Variant{GradientModel::CMPS, true, "CMPS (surface reference)"},
                           Variant{GradientModel::CMPS, false, "CMPS (minimum reference)"},
                           Variant{GradientModel::CMPSLocalMin, true, "CMPS-local-min"},
                           Variant{GradientModel::Standard, true, "standard"}}) {
    const GradientModel model = v.model;
    Scheme scheme = scheme_for<D>(LaplacianModel::HL, model, d0);
    scheme.cmps_surface_reference = v.surface;
    Operators<D> ops(scheme, d0);
    View<double* [D]> g("grad", n);
    ops.gradient(L.ps, p, nl, kAllKinds, kAllKinds, g);
    auto hg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g);
    double sum[3] = {0, 0, 0}, mag = 0;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) {
        sum[k] += hg(i, k);
        mag += std::abs(hg(i, k));
      }
    double s = 0;
    for (int k = 0; k < D; ++k) s = std::max(s, std::abs(sum[k]));
    const std::string name = std::to_string(D) + "D " + v.name;
    std::cout << "  " << name << ": |sum_i grad p_i| / sum_i |grad p_i| = " << s / mag << "\n";
    if (model != GradientModel::Standard)
      test::check(s / mag < 1e-13, name + " conserves linear momentum to round-off on an irregular set");
    else
      test::check(s / mag > 1e-6, name + " does not (the check can tell the two apart)");
  }
}

/// A hydrostatic field p = rho g (z_top - z) >= 0 on a lattice whose top layer is the free surface (p = 0,
/// support cut above), and one particle deep down at -5000 Pa (a PPE undershoot). The gradient at a top-layer
/// particle far from it must not see it with the surface reference: there the pair scalar is p_j+, as in the
/// difference form. With the minimum reference, 2 |pmin| sum r/r^2 w pushes it out of the surface.
template <int D>
void cmps_reference_on_the_surface() {
  const double d0 = 0.1, rho_g = 9810.0;
  Lattice<D> L = make_lattice<D>(4, d0);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(L.ps, 2.1 * d0);
  const int n = L.ps.size();
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);
  const double top = 4 * d0;
  int surface = -1, deep = -1;
  for (int i = 0; i < n; ++i) {
    bool mid = true, low = true;
    for (int k = 0; k + 1 < D; ++k) mid = mid && std::abs(hx(i, k)) < 1e-9;
    for (int k = 0; k + 1 < D; ++k) low = low && std::abs(hx(i, k) - 4 * d0) < 1e-9;
    if (mid && std::abs(hx(i, D - 1) - top) < 1e-9) surface = i;
    if (low && std::abs(hx(i, D - 1) + 4 * d0) < 1e-9) deep = i;
  }
  View<double*> p("p", n), q("q", n);
  auto hp = Kokkos::create_mirror_view(p);
  for (int i = 0; i < n; ++i) hp(i) = rho_g * (top - hx(i, D - 1));
  Kokkos::deep_copy(q, hp);  // without the undershoot
  hp(deep) = -5000.0;
  Kokkos::deep_copy(p, hp);
  for (bool use_surface : {true, false}) {
    Scheme scheme = scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0);
    scheme.cmps_surface_reference = use_surface;
    Operators<D> ops(scheme, d0);
    View<double* [D]> g("g", n), g0("g0", n);
    ops.gradient(L.ps, p, nl, kAllKinds, kAllKinds, g);
    ops.gradient(L.ps, q, nl, kAllKinds, kAllKinds, g0);
    auto hg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g);
    auto hg0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g0);
    const double change = std::abs(hg(surface, D - 1) - hg0(surface, D - 1)) / rho_g;
    const std::string name = std::to_string(D) + "D CMPS (" + (use_surface ? "surface" : "minimum") + " reference)";
    std::cout << "  " << name << ": a -5000 Pa particle elsewhere changes the vertical gradient at a surface "
              << "particle by " << change << " rho g\n";
    if (use_surface)
      test::check(change < 1e-12, name + ": the surface particle does not feel a distant negative pressure");
    else
      test::check(change > 0.5, name + ": the surface particle is pushed by it (why the surface reference)");
  }
}

/// The lattice particle at x_0 = side, z = height, its other axes 0 (positions on the host); -1 where none.
template <int D, class X>
int lattice_particle_at(const X& hx, double side, double height) {
  for (int i = 0; i < int(hx.extent(0)); ++i) {
    bool ok = std::abs(hx(i, 0) - side) < 1e-9 && std::abs(hx(i, D - 1) - height) < 1e-9;
    for (int k = 1; k + 1 < D; ++k) ok = ok && std::abs(hx(i, k)) < 1e-9;
    if (ok) return i;
  }
  return -1;
}

/// A lattice cube of fluid; gravity -z. Dirichlet values from Operators::surface_dirichlet_pressure, then the CMPS
/// gradient of the hydrostatic field whose surface lies d0/2 above the top row, at the top-centre particle.
template <int D>
void surface_dirichlet_value() {
  const double d0 = 0.1, rho = 1000.0, g = 9.81;
  Lattice<D> L = make_lattice<D>(4, d0);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(L.ps, 2.1 * d0);
  const int n = L.ps.size();
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);
  auto find = [&](double side, double height) { return lattice_particle_at<D>(hx, side, height); };
  const double top = 4 * d0;
  const int surface = find(0.0, top), bottom = find(0.0, -top), side = find(-top, 0.0), inside = find(0.0, 0.0);
  double accel[D] = {};
  accel[D - 1] = -g;
  const std::string dim = std::to_string(D) + "D";
  for (double re_grad : {1.45, 2.1}) {
    Scheme scheme = scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0);
    scheme.re_gradient = re_grad * d0;
    Operators<D> ops(scheme, d0);
    View<double*> nd("n", n), value("value", n);
    ops.number_density(L.ps, nl, nd);
    ops.surface_dirichlet_pressure(L.ps, nl, nd, accel, rho, value);
    const double expect = rho * g * d0 / 2;
    if (re_grad == 1.45) {
      std::cout << "  " << dim << " surface value / (rho g d0/2): top " << at<D>(value, surface) / expect
                << ", bottom " << at<D>(value, bottom) / expect << ", side " << at<D>(value, side) / expect
                << ", inside " << at<D>(value, inside) / expect << "\n";
      test::check(std::abs(at<D>(value, surface) / expect - 1) < 1e-12, dim + ": a horizontal top takes rho g d0/2");
      test::check(at<D>(value, bottom) == 0.0, dim + ": a downward-facing surface takes 0");
      test::check(std::abs(at<D>(value, side)) < 1e-9 * expect, dim + ": a vertical side takes 0 (no depth below it)");
      test::check(at<D>(value, inside) == 0.0, dim + ": a particle with full support is no surface particle: 0");
    }
    for (bool hydrostatic : {true, false}) {
      // The hydrostatic field of each rule: p = rho g (h - z) with h = top + d0/2 (the top row then holds
      // rho g d0/2) or h = top (the top row holds 0 at its centre, the paper's rule)
      View<double*> p("p", n);
      auto hp = Kokkos::create_mirror_view(p);
      const double h = hydrostatic ? top + 0.5 * d0 : top;
      for (int i = 0; i < n; ++i) hp(i) = rho * g * (h - hx(i, D - 1));
      Kokkos::deep_copy(p, hp);
      View<double* [D]> grad("grad", n);
      ops.gradient(L.ps, p, nl, kAllKinds, kAllKinds, grad);
      auto hg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), grad);
      const double ratio = -hg(surface, D - 1) / (rho * g);
      const std::string name = dim + " CMPS, gradient re = " + test::str(re_grad) + " d0, surface p " +
                               (hydrostatic ? "rho g d0/2" : "0");
      std::cout << "  " << name << ": vertical gradient at the top particle / (rho g) = " << ratio << "\n";
      if (!hydrostatic)
        test::check(std::abs(ratio - 0.5) < 1e-10, name + ": half the hydrostatic support");
      else if (re_grad == 1.45)
        test::check(std::abs(ratio - 1) < 1e-10, name + ": the full hydrostatic support, exactly");
      else
        test::check(std::abs(ratio - 1) < 0.016, name + ": the hydrostatic support within 1.6 %");
    }
  }
}

/// Free Surface Pressure = gradient (Operators::surface_gradient_pressure) on a lattice cube of fluid: the value
/// is (d0/2) times the slope of the given pressure into the fluid, by GC's corrected difference gradient. A
/// hydrostatic field gives rho g d0/2 on the top (hydrostatic's value, to GC's exactness) and 0 on a side, a field
/// rising away from a side at slope rho a gives rho a d0/2 on that side, whatever the field's own value at the
/// surface particle (it cancels); a downward-facing surface, an interior particle and a field of 0 give 0.
template <int D>
void surface_gradient_value() {
  const double d0 = 0.1, rho = 1000.0, g = 9.81, a = 4.0;
  Lattice<D> L = make_lattice<D>(4, d0);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(L.ps, 2.1 * d0);
  const int n = L.ps.size();
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.ps.x);
  auto find = [&](double side, double height) { return lattice_particle_at<D>(hx, side, height); };
  const double top = 4 * d0;
  const int surface = find(0.0, top), bottom = find(0.0, -top), side = find(top, 0.0), inside = find(0.0, 0.0);
  const std::string dim = std::to_string(D) + "D";
  Scheme scheme = scheme_for<D>(LaplacianModel::HL, GradientModel::CMPS, d0);
  Operators<D> ops(scheme, d0);
  View<double*> nd("n", n), value("value", n), p("p", n);
  ops.number_density(L.ps, nl, nd);
  auto field = [&](auto f) {
    auto hp = Kokkos::create_mirror_view(p);
    for (int i = 0; i < n; ++i) hp(i) = f(hx(i, 0), hx(i, D - 1));
    Kokkos::deep_copy(p, hp);
    ops.surface_gradient_pressure(L.ps, nl, nd, p, value);
  };
  // hydrostatic, its surface d0/2 above the top row, plus 300 Pa: a constant does not enter a slope
  field([&](double, double z) { return rho * g * (top + 0.5 * d0 - z) + 300.0; });
  const double expect = rho * g * d0 / 2;
  std::cout << "  " << dim << " gradient surface value, hydrostatic field, / (rho g d0/2): top "
            << at<D>(value, surface) / expect << ", bottom " << at<D>(value, bottom) / expect << ", side "
            << at<D>(value, side) / expect << ", inside " << at<D>(value, inside) / expect << "\n";
  test::check(std::abs(at<D>(value, surface) / expect - 1) < 1e-10, dim + ": a horizontal top at rest takes rho g d0/2");
  test::check(at<D>(value, bottom) == 0.0, dim + ": a downward-facing surface takes 0");
  test::check(std::abs(at<D>(value, side)) < 1e-9 * expect, dim + ": a vertical side under a vertical slope takes 0");
  test::check(at<D>(value, inside) == 0.0, dim + ": a particle with full support is no surface particle: 0");
  // the face at x = top accelerating outward at a: p rises into the fluid at rho a
  field([&](double x, double) { return rho * a * (top + 0.5 * d0 - x); });
  const double face = rho * a * d0 / 2;
  std::cout << "  " << dim << " gradient surface value, a face accelerating at " << a << " m/s^2: side "
            << at<D>(value, side) / face << " of rho a d0/2, top " << at<D>(value, surface) << " Pa\n";
  test::check(std::abs(at<D>(value, side) / face - 1) < 1e-10, dim + ": the accelerating face takes rho a d0/2");
  test::check(std::abs(at<D>(value, surface)) < 1e-9 * face, dim + ": the top, under a horizontal slope, takes 0");
  field([&](double, double) { return 0.0; });
  test::check(at<D>(value, surface) == 0.0 && at<D>(value, side) == 0.0, dim + ": free fall (p = 0) takes 0");
}

int main(int argc, char** argv) {
  test::Session session(argc, argv);
  laplacians_and_gradients<2>();
  laplacians_and_gradients<3>();
  hs_source_analytical<2>();
  hs_source_analytical<3>();
  gradient_correction<2>();
  gradient_correction<3>();
  dynamic_stabilization<2>();
  dynamic_stabilization<3>();
  contact<2>();
  contact<3>();
  error_compensating_source<2>();
  error_compensating_source<3>();
  particle_shifting<2>();
  particle_shifting<3>();
  cmps_momentum<2>();
  cmps_momentum<3>();
  cmps_reference_on_the_surface<2>();
  cmps_reference_on_the_surface<3>();
  surface_dirichlet_value<2>();
  surface_dirichlet_value<3>();
  surface_gradient_value<2>();
  surface_gradient_value<3>();
  return session.result();
}
