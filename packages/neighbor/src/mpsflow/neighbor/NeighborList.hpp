#pragma once
/// \file NeighborList.hpp
/// \brief Cell-grid neighbour search: a grid over the occupied bounds, particles reordered by cell for
/// locality, and CSR neighbour lists (count, scan, fill) rebuilt every step.
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mpsflow/core/ParticleSet.hpp"
#include "mpsflow/core/Vec.hpp"

namespace mpsflow {

/// Neighbours j != i with |r_j - r_i| < radius, in CSR form, with each pair's distance.
struct NeighborList {
  View<int*> offsets;    ///< size n + 1
  View<int*> neighbors;  ///< size offsets(n)
  /// |r_j - r_i| of each entry at the positions the list was made at (fill_distances), computed once for the
  /// pair loops of the step that all read them at those positions (number density, source, PPE, gradient):
  /// valid until the particles move. Loops that run after a position update compute their own.
  View<double*> distance;
  double radius = 0.0;
  Index num_particles() const { return offsets.extent(0) == 0 ? 0 : Index(offsets.extent(0) - 1); }
};

/// nl.distance = |r_j - r_i| of every entry at the current positions, into `storage` (at least as long as the
/// list). The expression is the one the pair loops used before the distances were kept, so their sums are
/// bitwise those of computing it in each loop.
template <int D>
void fill_distances(const ParticleSet<D>& ps, NeighborList& nl, View<double*> storage) {
  const Index n = nl.num_particles();
  nl.distance = Kokkos::subview(storage, std::make_pair(size_t(0), nl.neighbors.extent(0)));
  const auto x = ps.x;
  const auto off = nl.offsets;
  const auto nb = nl.neighbors;
  auto dist = nl.distance;
  Kokkos::parallel_for("mpsflow::NeighborList::distances", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
    for (int a = off(i); a < off(i + 1); ++a) {
      const Vec<D> r = difference<D>(x, i, nb(a));
      dist(a) = Kokkos::Experimental::sqrt(dot(r, r));
    }
  });
}

/// A uniform grid of cubic cells of side >= radius over the bounding box of the particles.
template <int D>
struct CellGrid {
  double lo[D];
  double h = 1.0;
  int dims[D];
  long long num_cells = 0;

  KOKKOS_INLINE_FUNCTION int axis_cell(double x, int k) const {
    int c = int((x - lo[k]) / h);
    return c < 0 ? 0 : (c >= dims[k] ? dims[k] - 1 : c);
  }
  KOKKOS_INLINE_FUNCTION long long linear(const int* c) const {
    long long l = 0;
    for (int k = D - 1; k >= 0; --k) l = l * dims[k] + c[k];
    return l;
  }
};

/// Reorders particles by cell and builds neighbour lists. Holds its work arrays between steps: a search of
/// about the last one's size allocates nothing (core/KokkosTypes.hpp, Scratch).
template <int D>
class NeighborSearch {
 public:
  /// Largest grid the search accepts; a larger one means particles spread absurdly far (a blow-up).
  static constexpr long long max_cells = 200000000LL;
  /// Cells a search radius spans: a particle's neighbours lie within this many cells of its own on every
  /// axis. 2 visits a box of (5/2 radius)^D where 1 visits (3 radius)^D (3D: 15.6 against 27 radius^3 around
  /// the sphere's 4.2, 1.7 times fewer candidates) for 2^D times the cells.
  static constexpr int cells_per_radius = 2;

  /// Sort the particle set by cell (stable: equal cells keep their current order), so that neighbours
  /// sit close in memory. All views of the set are permuted; ids travel with their particles.
  /// With `stores` (several ranks: the set lives in the decomposition's kept buffers, which its concatenations
  /// reuse by turns) the reordered set goes into the store that does not hold it, instead of the spares.
  void sort_by_cell(ParticleSet<D>& ps, double radius, ParticleStorePair<D>* stores = nullptr) {
    const Index n = ps.size();
    make_grid(ps, radius);
    compute_cells(ps);
    View<int*> perm = perm_.get(n);  // bucket fills every slot
    bucket(n, perm);
    if (stores)
      permute_into_store(ps, perm, *stores);
    else
      permute_into_spares(ps, perm);
    compute_cells(ps);
    sorted_size_ = n;
    sorted_radius_ = radius;
    sorted_x_ = ps.x.data();
  }

  /// Build the CSR list of neighbours within radius. Particles need not be sorted, but are much faster
  /// to search when they are. With skip_idle_solids, a wall or dummy particle with no fluid particle within
  /// radius gets an empty list (one with no fluid in its cells within reach is not even searched): it takes
  /// part in nothing this step, and most of a dam break's tank is such solid. Fluid lists are unchanged (an
  /// idle solid is out of every fluid's reach).
  /// With `distances` (the default), the list carries each pair's distance (NeighborList::distance).
  NeighborList build(const ParticleSet<D>& ps, double radius, bool skip_idle_solids = false, bool distances = true) {
    sorted_x_ = nullptr;
    const Index n = ps.size();
    make_grid(ps, radius);
    compute_cells(ps);
    View<int*> sorted = sorted_.get(n);  // bucket fills every slot
    bucket(n, sorted);  // sorted(k): particle in slot k; cells contiguous via cell_start_
    return search(ps, radius, sorted, skip_idle_solids, distances);
  }

  /// build() for a set that sort_by_cell has just ordered at the same radius, its particles unmoved since and
  /// none added (the caller's word: a run's step on one rank sorts and searches at the same positions). The
  /// sort's grid, cells and cell starts serve the search, and every slot holds its own particle (the bucket
  /// is stable, so on the sorted set it gives exactly that): build()'s list, without its second grid, cells
  /// and bucket. A set of another size, or whose positions are not the buffer the sort left, takes build().
  NeighborList build_after_sort(const ParticleSet<D>& ps, double radius, bool skip_idle_solids = false,
                                bool distances = true) {
    const Index n = ps.size();
    if (sorted_x_ == nullptr || sorted_x_ != ps.x.data() || n != sorted_size_ || radius != sorted_radius_)
      return build(ps, radius, skip_idle_solids, distances);
    sorted_x_ = nullptr;  // one search per sort
    // every slot holds its own particle: no slot table
    return search(ps, radius, View<int*>(), skip_idle_solids, distances);
  }

 private:
  /// The lists from the cells (cell_, cell_start_, grid_) and slots (`sorted`; empty: slot k holds particle k,
  /// a set that sort_by_cell has just ordered) of the particles' current positions.
  NeighborList search(const ParticleSet<D>& ps, double radius, const View<int*>& sorted, bool skip_idle_solids,
                      bool distances) {
    const Index n = ps.size();
    const View<int*> active = active_particles(ps, skip_idle_solids);

    NeighborList list;
    list.radius = radius;
    list.offsets = recycle_ ? offsets_.get(n + 1)  // count, then the scan
                            : uninitialized_view<int*>("mpsflow::NeighborList::offsets", n + 1);
    const auto x = ps.x;
    const auto grid = grid_;
    const auto cell_start = cell_start_;
    const double r2max = radius * radius;
    auto offsets = list.offsets;
    const bool own_slots = sorted.extent(0) == 0;

    // Visit each particle j != i in the cells within `reach` cells of i's on every axis (the grid has
    // cells_per_radius cells a radius): f(j, |r_ij| < radius). Cells that differ only in x are adjacent in
    // the slot order, so each row of cells along x is one run of slots. The callers use the flag without a
    // branch: most candidates are not neighbours, and a branch on each mispredicts often.
    constexpr int reach = cells_per_radius;
    auto for_each_candidate = [=] KOKKOS_FUNCTION(int i, auto&& f) {
      // i's position and the radius in registers: the callers' stores (int) could otherwise, as far as the
      // compiler knows, change the closure's copies, which it then reloads at every candidate
      const double r2 = r2max;
      double xi[D];
      int lo[D], hi[D], c[D];
      for (int k = 0; k < D; ++k) {
        xi[k] = x(i, k);
        const int ci = grid.axis_cell(xi[k], k);
        lo[k] = ci - reach > 0 ? ci - reach : 0;
        hi[k] = ci + reach < grid.dims[k] ? ci + reach : grid.dims[k] - 1;
        c[k] = lo[k];
      }
      // The rows' slot ranges first, then their candidates: the ranges' loads issue together, and after each
      // row's end (a branch that mispredicts: rows hold a few candidates each) the next row's range is at hand
      // instead of behind its cell index and two loads. (Trimming each row to the cells nearer than the radius
      // across the other axes, a third fewer candidates in 3D, was measured no faster: doc/performance.md.)
      constexpr int max_rows = D == 3 ? (2 * reach + 1) * (2 * reach + 1) : 2 * reach + 1;
      int begin[max_rows], end[max_rows];
      int rows = 0;
      while (true) {
        c[0] = lo[0];
        const long long first = grid.linear(c);
        begin[rows] = cell_start(first);
        end[rows] = cell_start(first + (hi[0] - lo[0]) + 1);
        ++rows;
        int k = 1;
        while (k < D && ++c[k] > hi[k]) { c[k] = lo[k]; ++k; }
        if (k == D) break;
      }
      for (int q = 0; q < rows; ++q)
        for (int s = begin[q]; s < end[q]; ++s) {
          const int j = own_slots ? s : sorted(s);
          if (j == i) continue;
          double d2 = 0.0;
          for (int k = 0; k < D; ++k) {
            const double d = x(j, k) - xi[k];
            d2 += d * d;
          }
          f(j, d2 < r2);
        }
    };

    // One pass over the candidates: each row's neighbours go to a padded buffer of `width` slots a row (the
    // widest row of the last build plus a margin), its count to offsets(i); then the scan and a copy into the
    // list. A row wider than the buffer (the first build, or a particle crowded past the margin) sends the build
    // to a second pass that writes the list directly, as the two-pass build did (the counts are already there).
    // The candidates are visited in the same order either way, so the lists are the same.
    const int width = row_width_;
    const bool padded = width > 0 && size_t(n) * size_t(width) <= max_padded_entries;
    View<int*> pad = padded ? padded_.get(size_t(n) * size_t(width)) : View<int*>();
    int widest = 0;
    const auto kind = ps.kind;
    Kokkos::parallel_reduce("mpsflow::NeighborList::count", BalancedPolicy(0, n), KOKKOS_LAMBDA(const int i, int& w) {
      int count = 0;
      if (active(i)) {
        // A solid with no fluid within the radius is idle whatever its cells hold: a decision of the geometry
        // alone, the same on any number of ranks (every fluid particle within the radius is there, owned or
        // a ghost), where the cells' reach depends on the grid that each rank's particles span.
        const bool idle_unless_fluid = skip_idle_solids && kind(i) != kind_id(Kind::Fluid);
        int fluid = 0;
        const size_t base = padded ? size_t(i) * size_t(width) : 0;
        // a candidate written, kept only if within; the loop in two forms, so that neither tests the kind
        // of particle i at every candidate
        if (idle_unless_fluid)
          for_each_candidate(i, [&](int j, bool within) {
            if (padded && count < width) pad(base + count) = j;
            count += within;
            fluid += within && kind(j) == kind_id(Kind::Fluid);
          });
        else
          for_each_candidate(i, [&](int j, bool within) {
            if (padded && count < width) pad(base + count) = j;
            count += within;
          });
        if (idle_unless_fluid && fluid == 0) count = 0;
      }
      offsets(i) = count;
      if (count > w) w = count;
    }, Kokkos::Max<int>(widest));
    Kokkos::parallel_scan("mpsflow::NeighborList::scan", RangePolicy(0, n + 1),
                          KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
                            const int c = i < n ? offsets(i) : 0;
                            if (final) offsets(i) = acc;
                            acc += c;
                          });
    int total = 0;
    Kokkos::deep_copy(total, Kokkos::subview(offsets, n));
    // Every entry is written below: no zero-fill (a memset of the whole list, and its page faults, each build).
    list.neighbors = recycle_ ? neighbors_.get(total)
                              : uninitialized_view<int*>("mpsflow::NeighborList::neighbors", total);
    auto neighbors = list.neighbors;
    View<double*> dist = !distances ? View<double*>()
                         : recycle_ ? distances_.get(total)
                                    : uninitialized_view<double*>("mpsflow::NeighborList::distance", total);
    if (padded && widest <= width) {
      // The copy out of the buffer also fills the distances (fill_distances' expression, so its bits): one
      // pass over the list instead of two.
      Kokkos::parallel_for("mpsflow::NeighborList::compact", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
        const size_t base = size_t(i) * size_t(width);
        for (int a = offsets(i), k = 0; a < offsets(i + 1); ++a, ++k) {
          const int j = pad(base + k);
          neighbors(a) = j;
          if (distances) {
            const Vec<D> r = difference<D>(x, i, j);
            dist(a) = Kokkos::Experimental::sqrt(dot(r, r));
          }
        }
      });
      if (distances) list.distance = dist;
    } else {
      ++second_passes_;
      Kokkos::parallel_for("mpsflow::NeighborList::fill", BalancedPolicy(0, n), KOKKOS_LAMBDA(const int i) {
        int pos = offsets(i);
        const int end = offsets(i + 1);
        // Write every candidate at pos, advance past the neighbours only (pos < end: never into the next row).
        if (active(i) && pos < end) for_each_candidate(i, [&](int j, bool within) {
          if (pos < end) neighbors(pos) = j;
          pos += within;
        });
      });
      if (distances) fill_distances(ps, list, dist);
    }
    row_width_ = widest + widest / 4 + 4;  // the next build's buffer: this one's widest row with a margin
    return list;
  }

 public:
  const CellGrid<D>& grid() const { return grid_; }
  /// Builds that needed the second pass over the candidates (the first, and any with a row wider than the
  /// padded buffer).
  long long second_passes() const { return second_passes_; }

  /// With `on`, the list a build() returns shares its storage with the next build's, so that a run's step
  /// allocates no list: only for a caller that is done with each list before it builds the next (the run's
  /// step, a Verlet list's candidates). Off by default: each list then owns its views.
  void recycle_lists(bool on) { recycle_ = on; }

  /// Bounds the cell grid to a box (the tank with its solid layers and a margin): particles beyond it fall
  /// into the edge cells. Clamping a coordinate never moves two points further apart in cells, so two
  /// particles closer than the radius still sit in the same or adjacent cells and no pair is missed; but a
  /// runaway particle (a ballistic splash, a blow-up) can no longer stretch the grid over millions of empty
  /// cells before the run's checks stop it.
  void bound_to(const double* lo, const double* hi) {
    bounded_ = true;
    for (int k = 0; k < D; ++k) {
      bound_lo_[k] = lo[k];
      bound_hi_[k] = hi[k];
    }
  }

  /// 1 for particles that need a list: all, or (skip_idle_solids) fluid and solids with fluid in their cells.
  View<int*> active_particles(const ParticleSet<D>& ps, bool skip_idle_solids) {
    const Index n = ps.size();
    View<int*> active = active_.get(n);  // both branches write all
    if (!skip_idle_solids) {
      Kokkos::deep_copy(active, 1);
      return active;
    }
    View<int*> fluid_in_cell = fluid_in_cell_.filled(grid_.num_cells, 0);
    const auto cell = cell_;
    const auto kind = ps.kind;
    const auto x = ps.x;
    const auto grid = grid_;
    Kokkos::parallel_for("mpsflow::NeighborSearch::mark_fluid_cells", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      if (kind(i) == kind_id(Kind::Fluid)) fluid_in_cell(cell(i)) = 1;  // same value from every writer
    });
    Kokkos::parallel_for("mpsflow::NeighborSearch::mark_active", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      if (kind(i) == kind_id(Kind::Fluid)) {
        active(i) = 1;
        return;
      }
      int ci[D], c[D], lo[D], hi[D];
      for (int k = 0; k < D; ++k) {
        ci[k] = grid.axis_cell(x(i, k), k);
        lo[k] = ci[k] - cells_per_radius > 0 ? ci[k] - cells_per_radius : 0;
        hi[k] = ci[k] + cells_per_radius < grid.dims[k] ? ci[k] + cells_per_radius : grid.dims[k] - 1;
        c[k] = lo[k];
      }
      // Row by row along x (one run of cells each), stopping at the first fluid cell: a solid beside the
      // fluid is decided in a few cells, and only an idle one reads all (2 reach + 1)^D.
      int a = 0;
      while (!a) {
        const long long first = grid.linear(c);
        for (int s = 0; s <= hi[0] - lo[0]; ++s) a |= fluid_in_cell(first + s);
        int k = 1;
        while (k < D && ++c[k] > hi[k]) { c[k] = lo[k]; ++k; }
        if (k == D) break;
      }
      active(i) = a;
    });
    return active;
  }

  /// Drops the particles whose flag is nonzero (keeping the others in order); returns how many went.
  static Index remove(ParticleSet<D>& ps, const View<int*>& drop) {
    const Index n = ps.size();
    int kept = 0;
    View<int*> perm("mpsflow::NeighborSearch::keep", n);
    Kokkos::parallel_scan("mpsflow::NeighborSearch::keep", RangePolicy(0, n),
                          KOKKOS_LAMBDA(const int i, int& acc, const bool final) {
                            if (drop(i)) return;
                            if (final) perm(acc) = i;
                            ++acc;
                          },
                          kept);
    if (kept == n) return 0;
    permute(ps, Kokkos::subview(perm, std::make_pair(0, kept)));
    ps.num_owned = kept;
    ps.num_ghost = 0;
    return n - kept;
  }

 private:
  CellGrid<D> grid_;
  bool bounded_ = false;
  double bound_lo_[D] = {}, bound_hi_[D] = {};
  View<long long*> cell_;       // cell of each particle
  View<int*> cell_start_;       // first slot of each cell, size num_cells + 1
  bool recycle_ = false;
  // the set the last sort_by_cell left (build_after_sort): its size, radius and position buffer
  Index sorted_size_ = -1;
  double sorted_radius_ = 0.0;
  const double* sorted_x_ = nullptr;
  Scratch<long long*> cell_buffer_{"mpsflow::NeighborSearch::cell"};
  Scratch<int*> cell_start_buffer_{"mpsflow::NeighborSearch::cell_start"};
  Scratch<int*> bucket_fill_{"mpsflow::NeighborSearch::bucket_fill"};
  Scratch<int*> perm_{"mpsflow::NeighborSearch::perm"};
  Scratch<int*> sorted_{"mpsflow::NeighborSearch::sorted"};
  Scratch<int*> active_{"mpsflow::NeighborSearch::active"};
  Scratch<int*> fluid_in_cell_{"mpsflow::NeighborSearch::fluid_in_cell"};
  Scratch<int*> offsets_{"mpsflow::NeighborList::offsets"};
  Scratch<int*> neighbors_{"mpsflow::NeighborList::neighbors"};
  Scratch<double*> distances_{"mpsflow::NeighborList::distance"};
  Scratch<int*> padded_{"mpsflow::NeighborList::padded"};  // one pass's rows, `row_width_` slots each
  int row_width_ = 0;            // slots a row of the padded buffer: 0 until a build has measured its rows
  long long second_passes_ = 0;
  static constexpr size_t max_padded_entries = size_t(1) << 28;  // 1 GiB of int: beyond it, two passes
  ParticleSet<D> spare_;        // the reordering's targets: the arrays the last reordering left behind

  void make_grid(const ParticleSet<D>& ps, double radius) {
    if (!(radius > 0.0)) throw std::invalid_argument("NeighborSearch: radius must be > 0");
    const Index n = ps.size();
    const auto x = ps.x;
    for (int k = 0; k < D; ++k) {
      double mn = 0.0, mx = 0.0;
      Kokkos::parallel_reduce(
          "mpsflow::NeighborSearch::bounds", RangePolicy(0, n),
          KOKKOS_LAMBDA(const int i, double& a, double& b) {
            a = x(i, k) < a ? x(i, k) : a;
            b = x(i, k) > b ? x(i, k) : b;
          },
          Kokkos::Min<double>(mn), Kokkos::Max<double>(mx));
      if (!std::isfinite(mn) || !std::isfinite(mx))
        throw std::runtime_error("NeighborSearch: non-finite particle position (the run has blown up)");
      if (bounded_) {
        mn = std::max(mn, bound_lo_[k]);
        mx = std::max(mn, std::min(mx, bound_hi_[k]));
      }
      grid_.lo[k] = mn;
      grid_.dims[k] = std::max(1, int(std::floor((mx - mn) / (radius / cells_per_radius))) + 1);
    }
    grid_.h = radius / cells_per_radius;
    grid_.num_cells = 1;
    for (int k = 0; k < D; ++k) grid_.num_cells *= grid_.dims[k];
    if (grid_.num_cells > max_cells)
      throw std::runtime_error("NeighborSearch: particles spread over " + std::to_string(grid_.num_cells) +
                               " cells (more than " + std::to_string(max_cells) + "): the run has blown up");
  }

  void compute_cells(const ParticleSet<D>& ps) {
    const Index n = ps.size();
    cell_ = cell_buffer_.get(n);  // every entry written below
    const auto x = ps.x;
    const auto grid = grid_;
    auto cell = cell_;
    Kokkos::parallel_for("mpsflow::NeighborSearch::cells", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      int c[D];
      for (int k = 0; k < D; ++k) c[k] = grid.axis_cell(x(i, k), k);
      cell(i) = grid.linear(c);
    });
  }

  /// Counting sort of particles by cell; slot order within a cell follows the particle index, so the
  /// result is deterministic whatever the thread count.
  void bucket(Index n, View<int*> slot_particle) {
    const long long nc = grid_.num_cells;
    cell_start_ = cell_start_buffer_.filled(nc + 1, 0);
    auto start = cell_start_;
    auto cell = cell_;
    Kokkos::parallel_for("mpsflow::NeighborSearch::bucket_count", RangePolicy(0, n),
                         KOKKOS_LAMBDA(const int i) { Kokkos::atomic_increment(&start(cell(i))); });
    Kokkos::parallel_scan("mpsflow::NeighborSearch::bucket_scan", Kokkos::RangePolicy<ExecSpace, long long>(0, nc + 1),
                          KOKKOS_LAMBDA(const long long c, int& acc, const bool final) {
                            const int v = c < nc ? start(c) : 0;
                            if (final) start(c) = acc;
                            acc += v;
                          });
    View<int*> fill = bucket_fill_.filled(nc, 0);
    Kokkos::parallel_for("mpsflow::NeighborSearch::bucket_place", RangePolicy(0, n), KOKKOS_LAMBDA(const int i) {
      const long long c = cell(i);
      const int s = start(c) + Kokkos::atomic_fetch_add(&fill(c), 1);
      slot_particle(s) = i;
    });
    Kokkos::parallel_for("mpsflow::NeighborSearch::bucket_order", Kokkos::RangePolicy<ExecSpace, long long>(0, nc),
                         KOKKOS_LAMBDA(const long long c) {
                           for (int a = start(c) + 1; a < start(c + 1); ++a) {  // insertion sort, cells are small
                             const int v = slot_particle(a);
                             int b = a - 1;
                             while (b >= start(c) && slot_particle(b) > v) {
                               slot_particle(b + 1) = slot_particle(b);
                               --b;
                             }
                             slot_particle(b + 1) = v;
                           }
                         });
  }

  /// out(i) = view(perm(i)) for every row of out.
  template <class V, class P>
  static void gather(const V& view, const P& perm, const V& out) {
    Kokkos::parallel_for("mpsflow::NeighborSearch::permute", RangePolicy(0, perm.extent(0)), KOKKOS_LAMBDA(const int i) {
      if constexpr (V::rank == 1) {
        out(i) = view(perm(i));
      } else {
        for (size_t k = 0; k < view.extent(1); ++k) out(i, k) = view(perm(i), k);
      }
    });
  }

  /// out(i) = view(perm(i)) into `spare` (reallocated when its size differs), then the two swap: the old
  /// arrays are the next reordering's targets, so a reordering of the same size allocates nothing.
  template <class V, class P>
  static void gather_into(V& view, const P& perm, V& spare) {
    if (spare.extent(0) != perm.extent(0))  // every row written below
      spare = V(Kokkos::view_alloc(Kokkos::WithoutInitializing, view.label()), perm.extent(0));
    gather(view, perm, spare);
    std::swap(view, spare);
  }

  template <class P>
  static void permute_into(ParticleSet<D>& ps, const P& perm, ParticleSet<D>& spare) {
    for_each_field(ps, spare, [&](auto& view, auto& spare_view) { gather_into(view, perm, spare_view); });
  }
  template <class P>
  void permute_into_spares(ParticleSet<D>& ps, const P& perm) { permute_into(ps, perm, spare_); }

  template <class P>
  static void permute_into_store(ParticleSet<D>& ps, const P& perm, ParticleStorePair<D>& stores) {
    ParticleSet<D> out = stores.get_avoiding(ps, ps, ps.num_owned, ps.num_ghost);
    for_each_field(ps, out, [&](auto& view, auto& out_view) { gather(view, perm, out_view); });
    ps = out;
  }

  /// The same into new arrays (remove(): rare, and its set shrinks).
  template <class P>
  static void permute(ParticleSet<D>& ps, const P& perm) {
    ParticleSet<D> fresh;
    permute_into(ps, perm, fresh);
  }
};

/// Checks a list against brute force (every pair, O(N^2): a test and debugging aid): for each of the first
/// `rows` particles (the owned ones; a ghost's list misses neighbours beyond the halo), the listed neighbours
/// must be distinct, j != i, and exactly the particles within radius. A solid particle with an empty list is an
/// idle solid (NeighborSearch::build with skip_idle_solids) and passes when no fluid particle is within radius.
/// Where the list carries distances, each must be the pair's distance at the current positions, to the bit.
/// Returns the number of rows that fail; *first_bad gets the lowest such row (or -1).
template <int D>
Index brute_force_mismatches(const ParticleSet<D>& ps, const NeighborList& nl, double radius, Index rows,
                             Index* first_bad = nullptr) {
  const Index n = ps.size();
  const auto x = ps.x;
  const auto kind = ps.kind;
  const auto off = nl.offsets;
  const auto nb = nl.neighbors;
  const auto dist = nl.distance;
  const bool has_distance = dist.extent(0) >= nb.extent(0);
  const double r2max = radius * radius;
  auto r2 = [=] KOKKOS_FUNCTION(int i, int j) {
    double s = 0.0;
    for (int k = 0; k < D; ++k) s += (x(j, k) - x(i, k)) * (x(j, k) - x(i, k));
    return s;
  };
  Index bad = 0, first = -1;
  Kokkos::parallel_reduce(
      "mpsflow::NeighborList::brute_force_check", RangePolicy(0, rows),
      KOKKOS_LAMBDA(const int i, Index& b, Index& f) {
        const int len = off(i + 1) - off(i);
        bool ok = true;
        for (int a = off(i); a < off(i + 1) && ok; ++a) {
          const int j = nb(a);
          ok = j >= 0 && j < n && j != i && r2(i, j) < r2max;
          // The kept distance is the one the pair loops would compute at these positions, to the bit.
          if (ok && has_distance) {
            const Vec<D> r = difference<D>(x, i, j);
            ok = dist(a) == Kokkos::Experimental::sqrt(dot(r, r));
          }
          for (int c = off(i); c < a && ok; ++c) ok = nb(c) != j;  // distinct
        }
        const bool idle = len == 0 && kind(i) != kind_id(Kind::Fluid);
        int within = 0, fluid_within = 0;
        for (int j = 0; j < n; ++j)
          if (j != i && r2(i, j) < r2max) {
            ++within;
            fluid_within += kind(j) == kind_id(Kind::Fluid);
          }
        ok = ok && (idle ? fluid_within == 0 : within == len);  // listed ones all within and distinct: equal sets
        if (!ok) {
          ++b;
          if (i < f) f = i;  // the Min reducer starts f at the largest Index
        }
      },
      bad, Kokkos::Min<Index>(first));
  if (first_bad) *first_bad = bad ? first : -1;
  return bad;
}

}  // namespace mpsflow
