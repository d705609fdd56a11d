#pragma once
/// \file Operators.hpp
/// \brief The MPS particle operators of doc/theory.md as Kokkos kernels over a neighbour list.
///
/// Every operator visits the neighbours j of i with r_ij < re of that operator. A kind mask says which
/// neighbour kinds take part (the gradient and Laplacian of pressure leave dummy particles out: they carry
/// no pressure).
#include <Kokkos_Core.hpp>
#include <functional>

#include "mpsflow/core/Kernel.hpp"
#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/core/Vec.hpp"
#include "mpsflow/neighbor/NeighborList.hpp"
#include "mpsflow/operators/Scheme.hpp"

namespace mpsflow {

/// Bit mask of particle kinds.
using KindMask = int;
constexpr KindMask kAllKinds = 0b111;
constexpr KindMask kPressureKinds = (1 << kind_id(Kind::Fluid)) | (1 << kind_id(Kind::Wall));
constexpr KindMask kFluidOnly = 1 << kind_id(Kind::Fluid);
KOKKOS_INLINE_FUNCTION bool in_mask(KindMask m, int kind) { return (m >> kind) & 1; }

/// Pair coefficient a(r) of a Laplacian: <lap phi>_i = sum_j a(r_ij) (phi_j - phi_i). Symmetric in i, j.
struct LaplacianCoefficient {
  bool higher_order = true;
  double re = 0.0;
  double scale = 0.0;  ///< 2d/(lambda0 n0) (standard) or (5-d)/n0 (HL)
  KOKKOS_INLINE_FUNCTION double operator()(double r) const {
    if (!(r > 0.0 && r < re)) return 0.0;
    return higher_order ? scale * re / (r * r * r) : scale * (re / r - 1.0);
  }
};

/// The pair coefficients c_ij of the HS source, b_i = -(rho/dt) sum_j c_ij r_ij . (u_j - u_i): re / (n0 r^3) within
/// the source radius; for a solid neighbour, when walls are not in the PPE, the wall-flux coefficient a(r) of the
/// Laplacian at r >= r_floor. One definition for hs_source (which uses r_floor and wall) and the PPE's CMPS term.
struct SourceCoefficient {
  double re_source = 0.0;
  double inv_n0_source = 0.0;
  bool solid_flux = true;  ///< solids couple through the wall-flux coefficient (walls not in the PPE)
  double r_floor = 0.0;    ///< a(r) grows as 1/r^3 with no diagonal term to balance it: closer pairs use a(r_floor)
  LaplacianCoefficient wall;
  KOKKOS_INLINE_FUNCTION double operator()(double r, bool solid) const {
    if (solid && solid_flux) return wall(r > r_floor ? r : r_floor);
    return r > 0.0 && r < re_source ? re_source * inv_n0_source / (r * r * r) : 0.0;
  }
};

/// What CMPS's pressure-proportional term does to the HS source, for the PPE matrix (Scheme/CMPS Offset In PPE;
/// doc/theory.md, "The CMPS term in the PPE"). With C = 0 the CMPS gradient is the difference form plus
/// 2 p_i G_i, G_i = s (d/n0) sum_j r_ij / r^2 w (all kinds, gradient radius; s the offset scale), which is 0 on a
/// full lattice and not elsewhere. The correction u -= (dt/rho) 2 p G changes the HS source b_i by the row
/// -2 sum_j c_ij r_ij . (p_j G_j - p_i G_i) of p, which the HL Laplacian does not hold. `g` holds G (fluid
/// particles; 0 for others), `pair` the c_ij.
template <int D>
struct OffsetCoupling {
  View<double*> g[3];  ///< G_i by component, at every particle (ghosts from their owners)
  SourceCoefficient pair;
};

/// Reference values of each operator's kernel on the initial lattice.
struct OperatorConstants {
  double n0_number_density = 0, n0_gradient = 0, n0_gradient_weight = 0, n0_laplacian = 0, lambda0_laplacian = 0, n0_source = 0;
  int count0_number_density = 0;  ///< N0: neighbours within the number-density radius on the full lattice
};

/// Solves M g = b in place (g <- M^-1 b) for the symmetric D x D moment matrix M of the gradient correction,
/// unless M is ill-conditioned: cond_F(M) = |M|_F |M^-1|_F > max_condition (or det M <= 0) leaves b as it is
/// and returns false (the fallback to the uncorrected gradient).
template <int D>
KOKKOS_INLINE_FUNCTION bool apply_inverse_moment(const double (&m)[3][3], double (&b)[3], double max_condition) {
  double inv[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double det;
  if (D == 2) {
    det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if (!(det > 0.0)) return false;
    inv[0][0] = m[1][1] / det;
    inv[1][1] = m[0][0] / det;
    inv[0][1] = -m[0][1] / det;
    inv[1][0] = -m[1][0] / det;
  } else {
    const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1], c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2],
                 c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    if (!(det > 0.0)) return false;
    inv[0][0] = c00 / det;
    inv[1][0] = c01 / det;
    inv[2][0] = c02 / det;
    inv[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
    inv[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
    inv[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
    inv[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
    inv[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
    inv[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
  }
  double nm = 0.0, ni = 0.0;
  for (int a = 0; a < D; ++a)
    for (int c = 0; c < D; ++c) {
      nm += m[a][c] * m[a][c];
      ni += inv[a][c] * inv[a][c];
    }
  if (!(Kokkos::Experimental::sqrt(nm * ni) <= max_condition)) return false;
  double g[3] = {0, 0, 0};
  for (int a = 0; a < D; ++a)
    for (int c = 0; c < D; ++c) g[a] += inv[a][c] * b[c];
  for (int a = 0; a < D; ++a) b[a] = g[a];
  return true;
}

template <int D>
class Operators {
 public:
  Operators(const Scheme& scheme, double d0) : scheme_(scheme), d0_(d0) {
    c_.n0_number_density = lattice_reference<D>(d0, scheme.re_number_density).n0;
    c_.count0_number_density = lattice_count<D>(d0, scheme.re_number_density);
    c_.n0_gradient = lattice_reference<D>(d0, scheme.re_gradient).n0;
    c_.n0_gradient_weight = lattice_gradient_n0<D>(d0, scheme.re_gradient, scheme.gradient_wendland);
    const auto lap = lattice_reference<D>(d0, scheme.re_laplacian);
    c_.n0_laplacian = lap.n0;
    c_.lambda0_laplacian = lap.lambda0;
    c_.n0_source = lattice_reference<D>(d0, scheme.re_source).n0;
  }

  const Scheme& scheme() const { return scheme_; }
  const OperatorConstants& constants() const { return c_; }

  LaplacianCoefficient laplacian_coefficient() const {
    LaplacianCoefficient a;
    a.higher_order = scheme_.laplacian == LaplacianModel::HL;
    a.re = scheme_.re_laplacian;
    a.scale = a.higher_order ? (5.0 - D) / c_.n0_laplacian : 2.0 * D / (c_.lambda0_laplacian * c_.n0_laplacian);
    return a;
  }

  /// n_i = sum_j w(r_ij), all kinds.
  void number_density(const ParticleSet<D>& ps, const NeighborList& nl, View<double*> n) const {
    const auto off = nl.offsets;
    const double re = scheme_.re_number_density;
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::Operators::number_density", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      double s = 0.0;
      for (int a = off(i); a < off(i + 1); ++a) s += kernel_w(dist(a), re);
      n(i) = s;
    });
  }

  /// N_i: the neighbours within the number-density radius, all kinds.
  void neighbor_count(const ParticleSet<D>& ps, const NeighborList& nl, View<int*> count) const {
    const auto x = ps.x;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re2 = scheme_.re_number_density * scheme_.re_number_density;
    Kokkos::parallel_for("mpsflow::Operators::neighbor_count", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      int c = 0;
      for (int a = off(i); a < off(i + 1); ++a) {
        const Vec<D> r = difference<D>(x, i, nb(a));
        c += dot(r, r) < re2;
      }
      count(i) = c;
    });
  }

  /// Dn/Dt_i = sum_j w'(r_ij) (r_ij . u_ij) / r_ij over all kinds (walls and dummies move with their u).
  void number_density_rate(const ParticleSet<D>& ps, const View<double* [D]>& u, const NeighborList& nl,
                           View<double*> dndt) const {
    const auto x = ps.x;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_source;
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::Operators::number_density_rate", RangePolicy(0, ps.size()),
                         KOKKOS_LAMBDA(const int i) {
                           double s = 0.0;
                           for (int a = off(i); a < off(i + 1); ++a) {
                             const int j = nb(a);
                             const double rr = dist(a);
                             if (rr >= re) continue;
                             const Vec<D> r = difference<D>(x, i, j);
                             double ru = 0.0;
                             for (int k = 0; k < D; ++k) ru += r[k] * (u(j, k) - u(i, k));
                             s += kernel_dw(rr, re) * ru / rr;
                           }
                           dndt(i) = s;
                         });
  }

  /// out_i = <lap phi>_i over neighbours whose kind is in mask, for particles whose kind is in targets.
  void laplacian(const ParticleSet<D>& ps, const View<double*>& phi, const NeighborList& nl, KindMask mask,
                 KindMask targets, View<double*> out) const {
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const auto a_of = laplacian_coefficient();
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::Operators::laplacian", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (!in_mask(targets, kind(i))) return;
      double s = 0.0;
      for (int a = off(i); a < off(i + 1); ++a) {
        const int j = nb(a);
        if (!in_mask(mask, kind(j))) continue;
        s += a_of(dist(a)) * (phi(j) - phi(i));
      }
      out(i) = s;
    });
  }

  /// acc_i += nu <lap u>_i for fluid particles (neighbours of every kind; solids carry their own u).
  void add_viscous_acceleration(const ParticleSet<D>& ps, const NeighborList& nl, View<double* [D]> acc) const {
    const auto u = ps.u;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const auto a_of = laplacian_coefficient();
    const double nu = scheme_.nu;
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::Operators::viscosity", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (kind(i) != kind_id(Kind::Fluid)) return;
      double s[D] = {};
      for (int a = off(i); a < off(i + 1); ++a) {
        const int j = nb(a);
        const double c = a_of(dist(a));
        for (int k = 0; k < D; ++k) s[k] += c * (u(j, k) - u(i, k));
      }
      for (int k = 0; k < D; ++k) acc(i, k) += nu * s[k];
    });
  }

  /// Pressure of solid particles (kinds in `solids`) from the fluid around them, the extrapolation of
  /// Adami, Hu & Adams (2012): p_s = sum_f w (p_f + rho a . (r_s - r_f)) / sum_f w over fluid neighbours f
  /// within the gradient radius, a the body acceleration (walls at rest). A solid with no fluid in reach
  /// gets 0: no fluid gradient sees it. It gives the fluid next to a wall a full, hydrostatically
  /// consistent stencil for the pressure gradient.
  void extrapolate_solid_pressure(ParticleSet<D>& ps, const NeighborList& nl, const double* accel, double rho,
                                  KindMask solids) const {
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    auto p = ps.p;
    const double re = scheme_.re_gradient;
    const bool clip = scheme_.solid_pressure_floor;
    const auto dist = nl.distance;
    double a[D];
    for (int k = 0; k < D; ++k) a[k] = accel[k];
    Kokkos::parallel_for("mpsflow::Operators::solid_pressure", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (!in_mask(solids, kind(i))) return;
      double ws = 0.0, s = 0.0;
      for (int q = off(i); q < off(i + 1); ++q) {
        const int j = nb(q);
        if (kind(j) != kind_id(Kind::Fluid)) continue;
        const Vec<D> r = difference<D>(x, i, j);  // r_f - r_s
        const double w = kernel_w(dist(q), re);
        double h = 0.0;
        for (int k = 0; k < D; ++k) h -= a[k] * r[k];  // a . (r_s - r_f)
        ws += w;
        s += w * (p(j) + rho * h);
      }
      const double ps_ = ws > 0.0 ? s / ws : 0.0;
      p(i) = clip && ps_ < 0.0 ? 0.0 : ps_;
    });
  }

  /// Dirichlet value of the free-surface fluid particles (n* < beta n0), `Free Surface Pressure = hydrostatic`:
  /// p_i = rho (d0/2) max(0, -a . n_i), a the body acceleration (gravity), n_i = -m_i / |m_i| the outward
  /// normal, m_i = sum_j r_ij w(r_ij) over all neighbours within the number-density radius. A surface particle
  /// stands for the fluid of its cell, whose centre lies half a spacing below the surface: on a horizontal
  /// surface at rest its exact pressure is rho g d0/2, and 0 is the value of the surface itself. 0 where no
  /// neighbour gives a direction, and for every other particle (doc/theory.md).
  void surface_dirichlet_pressure(const ParticleSet<D>& ps, const NeighborList& nl, const View<double*>& n_star,
                                  const double* accel, double rho, View<double*> value) const {
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_number_density;
    const double surface_n = scheme_.beta * c_.n0_number_density;
    const double half = 0.5 * d0_;
    const auto dist = nl.distance;
    double a[D];
    for (int k = 0; k < D; ++k) a[k] = accel[k];
    Kokkos::parallel_for("mpsflow::Operators::surface_pressure", RangePolicy(0, ps.num_owned),
                         KOKKOS_LAMBDA(const int i) {
                           value(i) = 0.0;
                           if (kind(i) != kind_id(Kind::Fluid) || !(n_star(i) < surface_n)) return;
                           double m[D] = {};
                           for (int q = off(i); q < off(i + 1); ++q) {
                             const Vec<D> r = difference<D>(x, i, nb(q));
                             const double w = kernel_w(dist(q), re);
                             for (int k = 0; k < D; ++k) m[k] += r[k] * w;
                           }
                           double len2 = 0.0, am = 0.0;
                           for (int k = 0; k < D; ++k) {
                             len2 += m[k] * m[k];
                             am += a[k] * m[k];  // -a . n |m|
                           }
                           if (!(len2 > 0.0)) return;
                           const double down = am / Kokkos::Experimental::sqrt(len2);  // -a . n
                           value(i) = down > 0.0 ? rho * half * down : 0.0;
                         });
  }

  /// Dirichlet value of the free-surface fluid particles, `Free Surface Pressure = gradient`: the pressure half a
  /// spacing inside the surface by the pressure's own slope, p_i = (d0/2) max(0, -n_i . G_i), n_i the outward
  /// normal of surface_dirichlet_pressure and G_i the corrected difference gradient of the pressures `p` (the
  /// last step's: every kind, their positions now), G_i = C_i^-1 (d/n0) sum_j (p_j - p_i) r_ij / r^2 w, which
  /// is exact for a linear field on a cut support (GC, Khayyer & Gotoh 2011). At rest this is the hydrostatic
  /// value rho g d0/2; on a face the flow accelerates away from (the dam's front at its release) it is
  /// rho (d0/2) |a . n| where `hydrostatic` gives 0, and in free fall 0. Where C_i is ill-conditioned (a
  /// splash, a line of particles) or no neighbour gives a normal: 0. For every other particle: 0 (doc/theory.md).
  void surface_gradient_pressure(const ParticleSet<D>& ps, const NeighborList& nl, const View<double*>& n_star,
                                 const View<double*>& p, View<double*> value) const {
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_number_density, re_grad = scheme_.re_gradient;
    const bool wendland = scheme_.gradient_wendland;
    const double scale = double(D) / c_.n0_gradient_weight;
    const double max_condition = scheme_.gc_max_condition;
    const double surface_n = scheme_.beta * c_.n0_number_density;
    const double half = 0.5 * d0_;
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::Operators::surface_gradient_pressure", RangePolicy(0, ps.num_owned),
                         KOKKOS_LAMBDA(const int i) {
                           value(i) = 0.0;
                           if (kind(i) != kind_id(Kind::Fluid) || !(n_star(i) < surface_n)) return;
                           double m[D] = {};
                           double g[3] = {0, 0, 0};
                           double moment[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
                           for (int q = off(i); q < off(i + 1); ++q) {
                             const int j = nb(q);
                             const Vec<D> r = difference<D>(x, i, j);
                             const double w = kernel_w(dist(q), re);
                             for (int k = 0; k < D; ++k) m[k] += r[k] * w;
                             const double wg = gradient_weight(dist(q), re_grad, wendland);
                             if (wg == 0.0) continue;
                             const double r2 = dot(r, r);
                             const double dp = p(j) - p(i);
                             for (int k = 0; k < D; ++k) {
                               g[k] += scale * dp * r[k] / r2 * wg;
                               for (int l = 0; l < D; ++l) moment[k][l] += scale * r[k] * r[l] / r2 * wg;
                             }
                           }
                           double len2 = 0.0;
                           for (int k = 0; k < D; ++k) len2 += m[k] * m[k];
                           if (!(len2 > 0.0) || !apply_inverse_moment<D>(moment, g, max_condition)) return;
                           double gm = 0.0;  // G . m = -(G . n) |m|
                           for (int k = 0; k < D; ++k) gm += g[k] * m[k];
                           const double inward = gm / Kokkos::Experimental::sqrt(len2);
                           value(i) = inward > 0.0 ? half * inward : 0.0;
                         });
  }

  /// HS source b_i = -(rho / (n0 dt)) Dn/Dt_i of the PPE A p = b (A = -L), for fluid rows. Fluid pairs use
  /// the HS pair term re (-r_ij . u_ij) / r^3. With `solid_flux`, a pair with a solid neighbour (excluded
  /// from the PPE) uses the Laplacian's own pair coefficient instead, (rho/dt) a(r) (-r_ij . u_ij): the
  /// term the truncated Laplacian lacks for a pressure that balances the wall's push, so a fluid at rest
  /// under any uniform acceleration has the exact hydrostatic solution on a lattice (doc/theory.md).
  /// With `role`, only the particles whose role is `unknown` (the PPE's rows: no other particle's b is read)
  /// get their sum; the others get 0.
  void hs_source(const ParticleSet<D>& ps, const View<double* [D]>& u, const NeighborList& nl, double rho, double dt,
                 bool solid_flux, View<double*> b, const View<int*>& role = View<int*>(), int unknown = -1) const {
    // A fluid particle driven into the wall layer would get an unbounded source from a(r); pairs closer than
    // r_floor = 0.8 d0 (never the case on the initial lattice, where solids sit >= d0 away) use a(0.8 d0).
    const SourceCoefficient sc = source_coefficient(solid_flux);
    const double r_floor = sc.r_floor;
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_source;
    const double hs_scale = rho / (c_.n0_source * dt);
    const auto a_of = sc.wall;
    const auto dist = nl.distance;
    const bool rows_only = role.extent(0) > 0;
    Kokkos::parallel_for("mpsflow::Operators::hs_source", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      double s = 0.0;
      const int end = rows_only && role(i) != unknown ? off(i) : off(i + 1);
      for (int q = off(i); q < end; ++q) {
        const int j = nb(q);
        const Vec<D> r = difference<D>(x, i, j);
        const double rr = dist(q);
        double ru = 0.0;
        for (int k = 0; k < D; ++k) ru += r[k] * (u(j, k) - u(i, k));
        if (solid_flux && kind(j) != kind_id(Kind::Fluid))
          s -= a_of(rr > r_floor ? rr : r_floor) * ru / dt * rho;
        else if (rr < re)
          s -= hs_scale * re * ru / (rr * rr * rr);
      }
      b(i) = s;
    });
  }

  /// The HS source's pair coefficients (SourceCoefficient).
  SourceCoefficient source_coefficient(bool solid_flux) const {
    SourceCoefficient sc;
    sc.re_source = scheme_.re_source;
    sc.inv_n0_source = 1.0 / c_.n0_source;
    sc.solid_flux = solid_flux;
    sc.r_floor = 0.8 * d0_;
    sc.wall = laplacian_coefficient();
    return sc;
  }

  /// The coupling of a gradient's pressure-proportional term into the PPE (OffsetCoupling): G_i at every fluid
  /// particle i; the ghosts' values come from their owners through the ghost refresh.
  /// - CMPS (Scheme/CMPS Offset In PPE; `role` empty): the term is 2 p_i G_i, the offset scale s included.
  /// - standard (Scheme/Standard Offset In PPE): (p_i - pmin_i) G_i, which on a row with a Dirichlet (p = 0)
  ///   neighbour within the gradient's radius is p_i G_i when no pressure near it is negative. G is halved (the
  ///   coupling applies 2 p G) and kept only at particles of role != dirichlet with such a neighbour: elsewhere
  ///   pmin_i is an unknown's value and the term the local variation of p, not held (doc/theory.md).
  OffsetCoupling<D> offset_coupling(const ParticleSet<D>& ps, const NeighborList& nl, bool solid_flux,
                                    const View<int*>& role = View<int*>(), int dirichlet = -1) const {
    OffsetCoupling<D> oc;
    for (int k = 0; k < D; ++k) oc.g[k] = offset_g_[k].get(ps.size());
    for (int k = D; k < 3; ++k) oc.g[k] = oc.g[0];
    oc.pair = source_coefficient(solid_flux);
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_gradient;
    const bool beside_surface_only = role.extent(0) > 0;
    const double s = beside_surface_only ? 0.5 : scheme_.cmps_offset_scale;
    const double scale = s * double(D) / c_.n0_gradient_weight;
    const bool wendland = scheme_.gradient_wendland;  // G_i is the gradient's own sum: its weight
    const auto g = oc;
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::Operators::offset_coupling", RangePolicy(0, ps.num_owned), KOKKOS_LAMBDA(const int i) {
      double sum[3] = {0, 0, 0};
      bool beside = !beside_surface_only;
      if (kind(i) == kind_id(Kind::Fluid) && !(beside_surface_only && role(i) == dirichlet))
        for (int a = off(i); a < off(i + 1); ++a) {
          const int j = nb(a);
          const Vec<D> r = difference<D>(x, i, j);
          const double r2 = dot(r, r);
          const double w = gradient_weight(dist(a), re, wendland);
          if (w == 0.0) continue;
          if (beside_surface_only && kind(j) == kind_id(Kind::Fluid) && role(j) == dirichlet) beside = true;
          for (int k = 0; k < D; ++k) sum[k] += r[k] / r2 * w;
        }
      for (int k = 0; k < D; ++k) g.g[k](i) = beside ? scale * sum[k] : 0.0;
    });
    if (ghost_refresh_)
      for (int k = 0; k < D; ++k) ghost_refresh_(oc.g[k]);
    return oc;
  }

  /// ECS (Khayyer & Gotoh 2011; doc/theory.md) added to an HS source b = (rho / (n0 dt)) Dn/Dt:
  ///   b_i += (rho / (n0 dt)) [ |e_i| Dn/Dt_i + |dt Dn/Dt_i / n0| (n*_i - n0) / dt ],  e_i = (n*_i - n0) / n0,
  /// with Dn/Dt_i read back from b_i. Both terms vanish for a fluid at its reference density that is not being
  /// compressed; the second restores a density error at a rate set by the flow's own compression rate.
  void add_error_compensating_source(const View<double*>& n_star, double rho, double dt, View<double*> b) const {
    const double n0 = c_.n0_number_density;
    const double to_rate = n0 * dt / rho;  // b -> Dn/Dt
    const double scale = rho / (n0 * dt);
    Kokkos::parallel_for("mpsflow::Operators::ecs", RangePolicy(0, b.extent(0)), KOKKOS_LAMBDA(const int i) {
      const double rate = b(i) * to_rate;
      const double e = (n_star(i) - n0) / n0;
      b(i) += scale * (Kokkos::Experimental::fabs(e) * rate +
                       Kokkos::Experimental::fabs(dt * rate / n0) * (n_star(i) - n0) / dt);
    });
  }

  /// Contact of close, approaching particles, after Koshizuka's collision model: a fluid particle i closer than
  /// a distance to a neighbour j and approaching it loses the approaching normal velocity, with restitution e:
  /// against a solid (infinite mass) du_i = (1 + e) (u_ij . n) n, against fluid (equal mass) half of it,
  /// n = r_ij / |r_ij|. Two distances and restitutions: fluid pairs (the collision model, 0 = off) and fluid
  /// against wall or dummy particles (the wall contact, 0 = off). Only approaching pairs count, so momentum
  /// exchanged between fluid particles sums to zero and the contact never adds kinetic energy. The wall contact
  /// is the kinematic no-penetration condition that pressure alone cannot give: a free-surface particle holds
  /// the Dirichlet value, and its walls extrapolate about that, so nothing else stops it at a wall.
  void collide(ParticleSet<D>& ps, const NeighborList& nl, double fluid_distance, double fluid_restitution,
               double solid_distance, double solid_restitution, double dt) const {
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const auto u = ps.u;
    View<double* [D]> du = collision_du_.filled(ps.size(), 0.0);
    const double d2_fluid = fluid_distance * fluid_distance, d2_solid = solid_distance * solid_distance;
    const double e_fluid = fluid_restitution, e_solid = solid_restitution;
    Kokkos::parallel_for("mpsflow::Operators::collide", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (kind(i) != kind_id(Kind::Fluid)) return;
      double acc[D] = {};
      for (int q = off(i); q < off(i + 1); ++q) {
        const int j = nb(q);
        const Vec<D> r = difference<D>(x, i, j);
        const double r2 = dot(r, r);
        const bool fluid_j = kind(j) == kind_id(Kind::Fluid);
        if (r2 >= (fluid_j ? d2_fluid : d2_solid) || r2 == 0.0) continue;
        double un = 0.0;  // (u_j - u_i) . n
        const double rr = Kokkos::Experimental::sqrt(r2);
        for (int k = 0; k < D; ++k) un += (u(j, k) - u(i, k)) * r[k] / rr;
        if (un >= 0.0) continue;  // separating
        const double push = fluid_j ? 0.5 * (1.0 + e_fluid) : 1.0 + e_solid;
        for (int k = 0; k < D; ++k) acc[k] += push * un * r[k] / rr;
      }
      for (int k = 0; k < D; ++k) du(i, k) = acc[k];
    });
    apply_velocity_change(ps, du, dt);
  }

  /// Dynamic stabilisation (DS, after Tsuruta, Khayyer & Gotoh 2013; doc/theory.md): a fluid particle i closer
  /// than d_DS to a neighbour j gets the part of the separating normal velocity the pair lacks to be back at
  /// d_DS after one step, Delta v = max(0, (d_DS - r)/dt - (u_j - u_i) . n), shared by mass: half of it against
  /// a fluid neighbour (which takes the other half with the opposite sign, so momentum is conserved exactly),
  /// all of it against a solid (infinite mass, at rest). Pairs at or beyond d_DS are untouched. Positions move
  /// by dt du. Returns nothing; du is computed from one state (Jacobi), so the result does not depend on order.
  void stabilize(ParticleSet<D>& ps, const NeighborList& nl, double distance, double dt) const {
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const auto u = ps.u;
    View<double* [D]> du = stabilization_du_.filled(ps.size(), 0.0);
    const double d2 = distance * distance;
    Kokkos::parallel_for("mpsflow::Operators::stabilize", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (kind(i) != kind_id(Kind::Fluid)) return;
      double acc[D] = {};
      for (int q = off(i); q < off(i + 1); ++q) {
        const int j = nb(q);
        const Vec<D> r = difference<D>(x, i, j);
        const double r2 = dot(r, r);
        if (r2 >= d2 || r2 == 0.0) continue;
        const double rr = Kokkos::Experimental::sqrt(r2);
        double vn = 0.0;  // (u_j - u_i) . n, n = r_ij / r: positive when separating
        for (int k = 0; k < D; ++k) vn += (u(j, k) - u(i, k)) * r[k] / rr;
        const double lack = (distance - rr) / dt - vn;
        if (lack <= 0.0) continue;
        const double share = kind(j) == kind_id(Kind::Fluid) ? 0.5 : 1.0;
        for (int k = 0; k < D; ++k) acc[k] -= share * lack * r[k] / rr;
      }
      for (int k = 0; k < D; ++k) du(i, k) = acc[k];
    });
    apply_velocity_change(ps, du, dt);
  }

  /// Particle shifting (Lind et al. 2012, with Skillen et al. 2013's velocity-scaled coefficient; doc/theory.md):
  /// fluid particle i moves by dr_i = -A re |u_i| dt gradC_i, gradC_i = (d/n0) sum_j r_ij / r^2 w over neighbours
  /// of every kind within the gradient radius (it points to the crowded side; 0 on a full lattice), capped at
  /// `max_shift`. On the free surface (n* < surface_n) only the part tangent to the surface is kept (the normal
  /// from the fluid neighbours alone: walls would tilt it toward themselves), so the surface is not pushed
  /// outward. The velocity is carried to the new position by a
  /// first-order Taylor step u_i += (grad u)_i dr_i, grad u from fluid neighbours with the gradient correction
  /// (exact for a linear velocity field). Returns the largest shift.
  double shift(ParticleSet<D>& ps, const NeighborList& nl, double coefficient, double max_shift, double dt,
               double surface_n) const {
    const auto x = ps.x;
    const auto u = ps.u;
    const auto kind = ps.kind;
    const auto nd = ps.n;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_gradient;
    const double scale = double(D) / c_.n0_gradient;
    const double max_condition = scheme_.gc_max_condition;  // velocity-gradient correction and its fallback
    View<double* [D]> dr = shift_dr_.filled(ps.size(), 0.0);
    View<double* [D]> du = shift_du_.filled(ps.size(), 0.0);
    Kokkos::parallel_for("mpsflow::Operators::shift", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (kind(i) != kind_id(Kind::Fluid)) return;
      double gc[3] = {0, 0, 0}, gf[3] = {0, 0, 0}, gu[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      double moment[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      double speed2 = 0.0;
      for (int k = 0; k < D; ++k) speed2 += u(i, k) * u(i, k);
      for (int q = off(i); q < off(i + 1); ++q) {
        const int j = nb(q);
        const Vec<D> r = difference<D>(x, i, j);
        const double r2 = dot(r, r);
        const double w = kernel_w(Kokkos::Experimental::sqrt(r2), re);
        if (w == 0.0) continue;
        for (int k = 0; k < D; ++k) gc[k] += scale * r[k] / r2 * w;
        if (kind(j) != kind_id(Kind::Fluid)) continue;
        for (int k = 0; k < D; ++k) gf[k] += r[k] / r2 * w;
        for (int k = 0; k < D; ++k)
          for (int l = 0; l < D; ++l) {
            gu[k][l] += scale * (u(j, k) - u(i, k)) * r[l] / r2 * w;  // d u_k / d x_l
            moment[k][l] += scale * r[k] * r[l] / r2 * w;
          }
      }
      double d[3] = {0, 0, 0};
      const double a = coefficient * re * Kokkos::Experimental::sqrt(speed2) * dt;
      for (int k = 0; k < D; ++k) d[k] = -a * gc[k];
      if (nd(i) < surface_n) {  // free surface: keep the part tangent to the fluid's own surface
        double g2 = 0.0, dn = 0.0;
        for (int k = 0; k < D; ++k) g2 += gf[k] * gf[k];
        if (g2 > 0.0) {
          for (int k = 0; k < D; ++k) dn += d[k] * gf[k];
          for (int k = 0; k < D; ++k) d[k] -= dn * gf[k] / g2;
        }
      }
      double len2 = 0.0;
      for (int k = 0; k < D; ++k) len2 += d[k] * d[k];
      if (len2 > max_shift * max_shift) {
        const double f = max_shift / Kokkos::Experimental::sqrt(len2);
        for (int k = 0; k < D; ++k) d[k] *= f;
      }
      for (int k = 0; k < D; ++k) {
        double row[3] = {gu[k][0], gu[k][1], gu[k][2]};  // grad of u_k, corrected: C^-1 row
        apply_inverse_moment<D>(moment, row, max_condition);
        double s = 0.0;
        for (int l = 0; l < D; ++l) s += row[l] * d[l];
        du(i, k) = s;
        dr(i, k) = d[k];
      }
    });
    auto xw = ps.x;
    auto uw = ps.u;
    double largest = 0.0;
    Kokkos::parallel_reduce(
        "mpsflow::Operators::shift_apply", RangePolicy(0, ps.size()),
        KOKKOS_LAMBDA(const int i, double& m) {
          double l2 = 0.0;
          for (int k = 0; k < D; ++k) {
            xw(i, k) += dr(i, k);
            uw(i, k) += du(i, k);
            l2 += dr(i, k) * dr(i, k);
          }
          m = l2 > m ? l2 : m;
        },
        Kokkos::Max<double>(largest));
    return Kokkos::Experimental::sqrt(largest);
  }

  /// pmin_i = min of p over i and its neighbours in mask (within the gradient radius).
  void pressure_minimum(const ParticleSet<D>& ps, const View<double*>& p, const NeighborList& nl, KindMask mask,
                        View<double*> pmin) const {
    const auto x = ps.x;
    const auto kind = ps.kind;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_gradient;
    Kokkos::parallel_for("mpsflow::Operators::pressure_minimum", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      double m = p(i);
      for (int a = off(i); a < off(i + 1); ++a) {
        const int j = nb(a);
        if (!in_mask(mask, kind(j))) continue;
        const Vec<D> r = difference<D>(x, i, j);
        if (dot(r, r) < re * re && p(j) < m) m = p(j);
      }
      pmin(i) = m;
    });
  }

  /// grad_i = <grad p>_i for particles whose kind is in targets, over neighbours in mask:
  ///   standard:        (d/n0) sum (p_j - pmin_i) r_ij / r^2 w
  ///   CMPS:            (d/n0) sum ((p_i + p_j) - 2 C) r_ij / r^2 w, C = 0 ("surface"; with "clip" p as max(p, 0))
  ///                    or C = the lowest fluid p, at most 0 ("minimum"); written as (p_j - p_i) + s 2 (p_i - C),
  ///                    s = "CMPS Offset Scale", 1 by default
  ///   CMPS-local-min:  (d/n0) sum ((p_i + p_j) - (pmin_i + pmin_j)) r_ij / r^2 w
  ///   difference:      (d/n0) sum (p_j - p_i) r_ij / r^2 w
  /// With Gradient Correction the sum at i is multiplied by C_i^-1, C_i = (d/n0) sum r r^T / r^2 w, where C_i is
  /// well conditioned (Khayyer & Gotoh 2011; doc/theory.md).
  /// Both CMPS forms are antisymmetric in i, j (linear momentum is conserved). The local-minimum form
  /// differentiates p - pmin, which is constant for a linear p on a lattice: see doc/theory.md.
  void gradient(const ParticleSet<D>& ps, const View<double*>& p, const NeighborList& nl, KindMask mask,
                KindMask targets, View<double* [D]> grad) const {
    // The local minima serve the standard and local-minimum models only: CMPS takes one reference.
    View<double*> pmin;
    if (scheme_.gradient == GradientModel::Standard || scheme_.gradient == GradientModel::CMPSLocalMin) {
      pmin = pmin_.filled(ps.size(), 0.0);
      pressure_minimum(ps, p, nl, scheme_.pmin_fluid_only ? (mask & kFluidOnly) : mask, pmin);
      if (ghost_refresh_) ghost_refresh_(pmin);  // the local-minimum model reads its neighbours' pmin_j
    }
    const auto kind = ps.kind;
    // CMPS reference C of the pair scalar (p_i + p_j) - 2 C (doc/theory.md).
    //  surface: C = 0. The pressure-proportional part 2 (p_i - C) sum r/r^2 w is largest where the support
    //    is cut, on the free surface, and vanishes there only when C is the surface value. With "clip",
    //    negative pressures count as 0, so no pair attracts (tensile instability).
    //  minimum: C = the lowest target (fluid) pressure, never above 0. Not of the solids: a wall above the free
    //    surface extrapolates a negative pressure that would add 2 |p_wall| of repulsion to every pair.
    const bool surface = scheme_.cmps_surface_reference;
    const bool clip = surface && scheme_.cmps_clip_negative;
    double floor = 0.0;
    if (scheme_.gradient == GradientModel::CMPS && !surface)
      Kokkos::parallel_reduce(
          "mpsflow::Operators::pressure_floor", RangePolicy(0, ps.size()),
          KOKKOS_LAMBDA(const int i, double& m) {
            if (in_mask(targets, kind(i)) && p(i) < m) m = p(i);
          },
          Kokkos::Min<double>(floor));
    if (scheme_.gradient == GradientModel::CMPS && !surface && global_min_) floor = global_min_(floor);
    pair_gradient(ps, p, nl, mask, targets, grad, scheme_.gradient, pmin, floor, clip, scheme_.cmps_offset_scale,
                  scheme_.gradient_correction);
  }

  /// The antisymmetric pair gradient of the same p, for the energy budget (Output/Energy Budget): the CMPS form
  /// with C = 0 and no correction, (d/n0) sum (p_i + p_j) r_ij / r^2 w, with the gradient's own weight, radius
  /// and n0. Its pair forces are equal and opposite along r_ij, so their work on the fluid is p times the
  /// compression rate of the matching divergence (doc/theory.md, "Where the standard gradient's energy comes
  /// from"); the gradient a step uses minus this one is the part that is not a pair force of that kind.
  void antisymmetric_gradient(const ParticleSet<D>& ps, const View<double*>& p, const NeighborList& nl,
                              KindMask mask, KindMask targets, View<double* [D]> grad) const {
    pair_gradient(ps, p, nl, mask, targets, grad, GradientModel::CMPS, View<double*>(), 0.0, false, 1.0, false);
  }

 private:
  /// The pair sum of gradient() for a given model (pmin: the local minima, for the standard and local-minimum
  /// models; floor, clip and offset_scale: CMPS's reference; correct: GC).
  void pair_gradient(const ParticleSet<D>& ps, const View<double*>& p, const NeighborList& nl, KindMask mask,
                     KindMask targets, View<double* [D]> grad, GradientModel gradient_model, const View<double*>& pmin,
                     double floor, bool clip, double offset_scale, bool correct) const {
    // Two instances: without GC the moment's nine sums are not in the loop, so its three sums stay in registers
    // (with them all in one loop they spilled to the stack and each addition waited on a store).
    if (correct)
      pair_gradient_kernel<true>(ps, p, nl, mask, targets, grad, gradient_model, pmin, floor, clip, offset_scale);
    else
      pair_gradient_kernel<false>(ps, p, nl, mask, targets, grad, gradient_model, pmin, floor, clip, offset_scale);
  }

  template <bool correct>
  void pair_gradient_kernel(const ParticleSet<D>& ps, const View<double*>& p, const NeighborList& nl, KindMask mask,
                            KindMask targets, View<double* [D]> grad, GradientModel gradient_model,
                            const View<double*>& pmin, double floor, bool clip, double offset_scale) const {
    const auto kind = ps.kind;
    const auto x = ps.x;
    const auto off = nl.offsets;
    const auto nb = nl.neighbors;
    const double re = scheme_.re_gradient;
    const double scale = double(D) / c_.n0_gradient_weight;
    const bool wendland = scheme_.gradient_wendland;
    const int model = int(gradient_model);
    const int cmps = int(GradientModel::CMPS), local = int(GradientModel::CMPSLocalMin),
              difference_form = int(GradientModel::Difference);
    const bool surface_only = scheme_.gc_surface_only;
    const double surface_n = scheme_.beta * c_.n0_number_density;
    const auto nd = ps.n;
    const double max_condition = scheme_.gc_max_condition;
    const auto dist = nl.distance;
    Kokkos::parallel_for("mpsflow::Operators::gradient", RangePolicy(0, ps.size()), KOKKOS_LAMBDA(const int i) {
      if (!in_mask(targets, kind(i))) return;
      double g[3] = {0, 0, 0};
      double moment[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // (d/n0) sum r r^T / r^2 w, for GC
      for (int a = off(i); a < off(i + 1); ++a) {
        const int j = nb(a);
        if (!in_mask(mask, kind(j))) continue;
        const Vec<D> r = difference<D>(x, i, j);
        const double r2 = dot(r, r);
        const double w = gradient_weight(dist(a), re, wendland);
        if (w == 0.0) continue;
        double dp;
        if (model == cmps) {
          const double pi = clip && p(i) < 0.0 ? 0.0 : p(i), pj = clip && p(j) < 0.0 ? 0.0 : p(j);
          dp = (pj - pi) + offset_scale * 2.0 * (pi - floor);  // s = 1: (p_i + p_j) - 2 C
        }
        else if (model == local)
          dp = (p(i) + p(j)) - (pmin(i) + pmin(j));
        else if (model == difference_form)
          dp = p(j) - p(i);
        else
          dp = p(j) - pmin(i);
        for (int k = 0; k < D; ++k) g[k] += dp * r[k] / r2 * w;
        if constexpr (correct)
          for (int k = 0; k < D; ++k)
            for (int l = 0; l < D; ++l) moment[k][l] += scale * r[k] * r[l] / r2 * w;
      }
      for (int k = 0; k < D; ++k) g[k] *= scale;
      if constexpr (correct)
        if (!surface_only || nd(i) < surface_n) apply_inverse_moment<D>(moment, g, max_condition);
      for (int k = 0; k < D; ++k) grad(i, k) = g[k];
    });
  }

  /// u += du and r += dt du for every particle: a velocity change applied after the pressure correction moves the
  /// particle as if it had been in the corrected velocity (r^{n+1} = r^n + dt u^{n+1}).
  static void apply_velocity_change(ParticleSet<D>& ps, const View<double* [D]>& du, double dt) {
    auto x = ps.x;
    auto u = ps.u;
    Kokkos::parallel_for("mpsflow::Operators::apply_velocity_change", RangePolicy(0, ps.size()),
                         KOKKOS_LAMBDA(const int i) {
                           for (int k = 0; k < D; ++k) {
                             u(i, k) += du(i, k);
                             x(i, k) += dt * du(i, k);
                           }
                         });
  }

  Scheme scheme_;
  double d0_;
  OperatorConstants c_;
  std::function<double(double)> global_min_;
  std::function<void(const View<double*>&)> ghost_refresh_;
  // Work arrays kept from step to step (Scratch): a step allocates none of them.
  mutable Scratch<double* [D]> collision_du_{"mpsflow::Operators::collision_du"};
  mutable Scratch<double* [D]> stabilization_du_{"mpsflow::Operators::stabilization_du"};
  mutable Scratch<double* [D]> shift_dr_{"mpsflow::Operators::shift_dr"};
  mutable Scratch<double* [D]> shift_du_{"mpsflow::Operators::shift_du"};
  mutable Scratch<double*> pmin_{"mpsflow::Operators::pmin"};
  mutable Scratch<double*> offset_g_[3] = {Scratch<double*>("mpsflow::Operators::offset_g0"),
                                           Scratch<double*>("mpsflow::Operators::offset_g1"),
                                           Scratch<double*>("mpsflow::Operators::offset_g2")};

 public:
  /// Several ranks: the reduction that makes a per-rank minimum (the CMPS "minimum" reference) global, and the
  /// ghost refresh of a per-particle field that a kernel computes and then reads at its neighbours (pmin).
  void set_parallel(std::function<double(double)> global_min, std::function<void(const View<double*>&)> refresh) {
    global_min_ = std::move(global_min);
    ghost_refresh_ = std::move(refresh);
  }
};

}  // namespace mpsflow
