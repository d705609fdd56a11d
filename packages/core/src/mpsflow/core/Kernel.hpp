#pragma once
/// \file Kernel.hpp
/// \brief The standard MPS kernel w(r) = re/r - 1 and its derivatives, and lattice reference values.
#include <Kokkos_Core.hpp>
#include <cmath>

namespace mpsflow {

KOKKOS_INLINE_FUNCTION double kernel_w(double r, double re) { return (r > 0.0 && r < re) ? re / r - 1.0 : 0.0; }
KOKKOS_INLINE_FUNCTION double kernel_dw(double r, double re) { return (r > 0.0 && r < re) ? -re / (r * r) : 0.0; }
KOKKOS_INLINE_FUNCTION double kernel_d2w(double r, double re) {
  return (r > 0.0 && r < re) ? 2.0 * re / (r * r * r) : 0.0;
}

/// n0 and lambda0 of a particle with full support in the D-dimensional cubic lattice of spacing d0.
struct LatticeReference {
  double n0 = 0.0;       ///< sum_j w(r_ij)
  double lambda0 = 0.0;  ///< sum_j r_ij^2 w(r_ij) / n0
};

/// Calls f(r2) with the squared distance to every point of the D-dimensional cubic lattice of spacing d0 within
/// a box of half-width ceil(re / d0) + 1 spacings around a lattice point (the point itself included, r2 = 0).
template <int D, class F>
void for_each_lattice_point(double d0, double re, F&& f) {
  const int m = int(std::ceil(re / d0)) + 1;
  int total = 1;
  for (int k = 0; k < D; ++k) total *= 2 * m + 1;
  for (int c = 0; c < total; ++c) {
    int rem = c;
    double r2 = 0.0;
    for (int k = 0; k < D; ++k) {
      const int idx = rem % (2 * m + 1) - m;
      rem /= (2 * m + 1);
      r2 += double(idx) * idx * d0 * d0;
    }
    f(r2);
  }
}

template <int D>
LatticeReference lattice_reference(double d0, double re) {
  double n0 = 0.0, l = 0.0;
  for_each_lattice_point<D>(d0, re, [&](double r2) {
    const double w = kernel_w(std::sqrt(r2), re);
    n0 += w;
    l += r2 * w;
  });
  return {n0, l / n0};
}

/// The number of lattice points (spacing d0) within re of a point of the lattice, the point itself excluded:
/// N0 of the neighbour-count free-surface rule.
template <int D>
int lattice_count(double d0, double re) {
  int count = 0;
  for_each_lattice_point<D>(d0, re, [&](double r2) { count += r2 > 0.0 && r2 < re * re; });
  return count;
}

}  // namespace mpsflow
