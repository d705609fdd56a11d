/// Neighbour lists against brute force, on random and lattice sets in 2D and 3D, before and after the
/// reordering by cell; the reordering must keep every particle (ids and positions travel together).
/// Catches: missed cells at grid edges, off-by-one in the scan, a permutation that loses particles.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "TestSupport.hpp"
#include "mpsflow/neighbor/NeighborList.hpp"
#include "mpsflow/neighbor/VerletList.hpp"

using namespace mpsflow;

template <int D>
ParticleSet<D> make_set(bool lattice, int n_side, unsigned seed) {
  int n = 1;
  for (int k = 0; k < D; ++k) n *= n_side;
  ParticleSet<D> ps(n);
  auto x = Kokkos::create_mirror_view(ps.x);
  auto id = Kokkos::create_mirror_view(ps.id);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    int rem = i;
    for (int k = 0; k < D; ++k) {
      x(i, k) = lattice ? 0.1 * (rem % n_side) : u(rng) * 0.1 * n_side;
      rem /= n_side;
    }
    id(i) = 1000 + i;
  }
  Kokkos::deep_copy(ps.x, x);
  Kokkos::deep_copy(ps.id, id);
  return ps;
}

template <int D>
bool matches_brute_force(const ParticleSet<D>& ps, const NeighborList& nl, double radius, long long* pairs) {
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
  auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
  auto dist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.distance);
  const int n = ps.size();
  *pairs = 0;
  for (int i = 0; i < n; ++i) {
    // Each entry's kept distance is |r_j - r_i| at the current positions.
    for (int a = off(i); a < off(i + 1); ++a) {
      double r2 = 0;
      for (int k = 0; k < D; ++k) r2 += (x(nb(a), k) - x(i, k)) * (x(nb(a), k) - x(i, k));
      if (!(a < int(dist.extent(0)) && dist(a) == std::sqrt(r2))) return false;
    }
    std::set<int> expect, got(&nb(off(i)), &nb(0) + off(i + 1));
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      double r2 = 0;
      for (int k = 0; k < D; ++k) r2 += (x(j, k) - x(i, k)) * (x(j, k) - x(i, k));
      if (r2 < radius * radius) expect.insert(j);
    }
    if (expect != got || size_t(off(i + 1) - off(i)) != got.size()) return false;
    *pairs += got.size();
  }
  return true;
}

/// The same list to the bit: offsets, neighbours and distances.
bool same_lists(const NeighborList& a, const NeighborList& b) {
  auto equal = [](const auto& u, const auto& v) {
    if (u.extent(0) != v.extent(0)) return false;
    auto hu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), u);
    auto hv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    for (size_t k = 0; k < hu.extent(0); ++k)
      if (hu(k) != hv(k)) return false;
    return true;
  };
  return equal(a.offsets, b.offsets) && equal(a.neighbors, b.neighbors) && equal(a.distance, b.distance);
}

template <int D>
void run(bool lattice, int n_side) {
  const std::string what = std::to_string(D) + "D " + (lattice ? "lattice" : "random") + " set";
  ParticleSet<D> ps = make_set<D>(lattice, n_side, 7);
  const double radius = 0.21;
  NeighborSearch<D> search;
  long long pairs = 0;
  NeighborList nl = search.build(ps, radius);
  const bool same = matches_brute_force<D>(ps, nl, radius, &pairs);
  test::check(same && pairs > 0, what + ": CSR list equals brute force (" + std::to_string(pairs) + " pairs)");
  auto before_x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto before_id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  search.sort_by_cell(ps, radius);
  auto after_x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto after_id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.id);
  bool kept = true;
  std::vector<int> seen(ps.size(), 0);
  for (int i = 0; i < ps.size(); ++i) {
    const int orig = int(after_id(i) - 1000);
    kept = kept && orig >= 0 && orig < ps.size() && !seen[orig];
    if (!kept) break;
    seen[orig] = 1;
    for (int k = 0; k < D; ++k) kept = kept && after_x(i, k) == before_x(orig, k) && before_id(orig) == after_id(i);
  }
  test::check(kept, what + ": sorting by cell is a permutation that keeps id and position together");
  long long pairs_sorted = 0;
  nl = search.build(ps, radius);
  test::check(matches_brute_force<D>(ps, nl, radius, &pairs_sorted) && pairs_sorted == pairs,
              what + ": after sorting the list still equals brute force");
  // The search straight after a sort, from the sort's cells: build()'s very list; at another radius (whose
  // grid the sort did not make) it must take build()'s path, and still equal brute force.
  search.sort_by_cell(ps, radius);
  const NeighborList after_sort = search.build_after_sort(ps, radius);
  NeighborSearch<D> fresh;
  test::check(same_lists(after_sort, fresh.build(ps, radius)),
              what + ": build_after_sort gives build()'s list to the bit (offsets, neighbours, distances)");
  search.sort_by_cell(ps, radius);
  long long pairs_wide = 0;
  const NeighborList wide = search.build_after_sort(ps, 2 * radius);
  const bool wide_right = matches_brute_force<D>(ps, wide, 2 * radius, &pairs_wide);  // before the message reads it
  test::check(wide_right && pairs_wide > pairs_sorted,
              what + ": build_after_sort at a radius the sort did not use equals brute force (" +
                  std::to_string(pairs_wide) + " pairs)");
  // Locality: after sorting, the mean |i - j| over neighbour pairs should drop (random sets start shuffled).
  if (!lattice) {
    auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
    auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
    double spread = 0;
    for (int i = 0; i < ps.size(); ++i)
      for (int a = off(i); a < off(i + 1); ++a) spread += std::abs(nb(a) - i);
    spread /= double(pairs_sorted);
    std::cout << "  mean index distance of neighbours after sorting: " << spread << " (of " << ps.size() << ")\n";
    test::check(spread < 0.2 * ps.size(), what + ": neighbours sit close in memory after sorting");
  }
}

/// Idle solids: with skip_idle_solids, fluid lists are unchanged, and a solid loses its list exactly when no
/// fluid particle is within the radius (a decision of the geometry, not of the grid's cells, so that every
/// decomposition makes it alike).
template <int D>
void idle_solids() {
  ParticleSet<D> ps = make_set<D>(true, D == 3 ? 12 : 30, 7);
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  auto kind = Kokkos::create_mirror_view(ps.kind);
  for (int i = 0; i < ps.size(); ++i) kind(i) = x(i, 0) < 0.45 ? kind_id(Kind::Fluid) : kind_id(Kind::Wall);
  Kokkos::deep_copy(ps.kind, kind);
  NeighborSearch<D> search;
  const double radius = 0.21;
  const NeighborList all = search.build(ps, radius, false);
  const NeighborList some = search.build(ps, radius, true);
  auto oa = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.offsets);
  auto na = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.neighbors);
  auto os = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), some.offsets);
  auto ns = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), some.neighbors);
  bool fluid_same = true, solids_right = true;
  int idle = 0, solids = 0;
  for (int i = 0; i < ps.size(); ++i) {
    const bool same = oa(i + 1) - oa(i) == os(i + 1) - os(i) &&
                      std::equal(&na(0) + oa(i), &na(0) + oa(i + 1), &ns(0) + os(i));
    bool fluid_near = false;
    for (int a = oa(i); a < oa(i + 1); ++a) fluid_near = fluid_near || kind(na(a)) == kind_id(Kind::Fluid);
    if (kind(i) == kind_id(Kind::Fluid)) {
      fluid_same = fluid_same && same;
    } else {
      ++solids;
      const bool empty = os(i + 1) == os(i);
      idle += empty;
      solids_right = solids_right && empty == !fluid_near && (empty || same);
    }
  }
  const std::string what = std::to_string(D) + "D idle solids";
  test::check(fluid_same, what + ": fluid lists unchanged");
  test::check(solids_right && idle > 0, what + ": " + std::to_string(idle) + " of " + std::to_string(solids) +
                                            " solids skipped: those and only those with no fluid within the radius");
}

/// A runaway particle (1e7 m away): unbounded, the grid would need ~(1e7 / radius)^D cells and the search
/// refuses; bounded to the set's box plus a margin, the grid stays small and the lists still equal brute force
/// (the runaway sits in an edge cell, alone within the radius).
template <int D>
void runaway() {
  const int n_side = D == 3 ? 10 : 30;
  ParticleSet<D> ps = make_set<D>(false, n_side, 11);
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  x(0, D - 1) = 1.0e7;  // far above
  x(1, 0) = -3.0e6;     // far to one side
  // Two pairs beyond the bounded grid, each pair's particles 0.05 apart: in the edge cells, which reach out
  // to infinity (a search that took the edge cells' faces for their bounds would lose both pairs).
  for (int k = 0; k < D; ++k) {
    x(2, k) = x(3, k) = 0.3;
    x(4, k) = x(5, k) = 0.3;
  }
  x(2, D - 1) = 0.1 * n_side + 2.0;
  x(3, D - 1) = x(2, D - 1) + 0.05;  // apart across the cell rows
  x(4, 0) = -1.5;
  x(5, 0) = -1.5;
  x(5, D - 1) += 0.05;  // beyond the grid along x, apart across the rows
  Kokkos::deep_copy(ps.x, x);
  const double radius = 0.21;
  const std::string what = std::to_string(D) + "D runaway particles";
  NeighborSearch<D> unbounded;
  bool refused = false;
  try {
    unbounded.build(ps, radius);
  } catch (const std::runtime_error&) {
    refused = true;
  }
  test::check(refused, what + ": an unbounded grid would be too large and is refused");
  NeighborSearch<D> search;
  double lo[D], hi[D];
  for (int k = 0; k < D; ++k) {
    lo[k] = -0.5;
    hi[k] = 0.1 * n_side + 0.5;
  }
  search.bound_to(lo, hi);
  const NeighborList nl = search.build(ps, radius);
  long long pairs = 0;
  const bool same = matches_brute_force<D>(ps, nl, radius, &pairs);
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
  auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
  auto has = [&](int i, int j) { return std::find(&nb(off(i)), &nb(0) + off(i + 1), j) != &nb(0) + off(i + 1); };
  test::check(has(2, 3) && has(3, 2) && has(4, 5) && has(5, 4),
              what + ": the pairs beyond the grid, in its edge cells, find each other");
  test::check(same && pairs > 0 && search.grid().num_cells < 100000,
              what + ": bounded grid of " + std::to_string(search.grid().num_cells) +
                  " cells, lists equal brute force (" + std::to_string(pairs) + " pairs)");
}

/// Verlet lists: particles take random steps (each up to 0.15 of the skin per step, so a particle may reach
/// skin/2 after a few); at every step the filtered list must equal brute force and a fresh cell search at the
/// radius, a rebuild must come only when some particle has moved skin/2 or more, and most steps must reuse.
template <int D>
void verlet() {
  ParticleSet<D> ps = make_set<D>(false, D == 3 ? 12 : 36, 5);
  const double radius = 0.21, skin = 0.06;
  const std::string what = std::to_string(D) + "D Verlet list";
  NeighborSearch<D> search, fresh;
  VerletList<D> verlet(radius, skin);
  test::check(verlet.stale(ps), what + ": stale before the first build");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> step(-0.15 * skin / std::sqrt(double(D)), 0.15 * skin / std::sqrt(double(D)));
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  std::vector<double> x_built(size_t(ps.size()) * D);
  auto remember = [&] {
    for (int i = 0; i < ps.size(); ++i)
      for (int k = 0; k < D; ++k) x_built[i * D + k] = x(i, k);
  };
  remember();
  bool all_equal = true, rebuilds_right = true;
  long long pairs_total = 0;
  const int steps = 40;
  for (int s = 0; s < steps; ++s) {
    double moved2 = 0.0;  // the largest displacement since the last build, on the host
    for (int i = 0; i < ps.size(); ++i) {
      double d2 = 0.0;
      for (int k = 0; k < D; ++k) d2 += (x(i, k) - x_built[i * D + k]) * (x(i, k) - x_built[i * D + k]);
      moved2 = std::max(moved2, d2);
    }
    const bool stale = verlet.stale(ps);
    rebuilds_right = rebuilds_right && (s == 0 || stale == (4.0 * moved2 >= skin * skin));
    if (stale) {
      verlet.rebuild(ps, search, false);
      remember();
    }
    const NeighborList nl = verlet.filter(ps);
    long long pairs = 0;
    all_equal = all_equal && matches_brute_force<D>(ps, nl, radius, &pairs) &&
                brute_force_mismatches<D>(ps, nl, radius, ps.size()) == 0;
    const NeighborList direct = fresh.build(ps, radius);
    long long direct_pairs = 0;
    all_equal = all_equal && matches_brute_force<D>(ps, direct, radius, &direct_pairs) && direct_pairs == pairs;
    pairs_total += pairs;
    for (int i = 0; i < ps.size(); ++i)
      for (int k = 0; k < D; ++k) x(i, k) += step(rng);
    Kokkos::deep_copy(ps.x, x);
  }
  test::check(all_equal && pairs_total > 0,
              what + ": at each of " + std::to_string(steps) + " steps the list equals brute force (" +
                  std::to_string(pairs_total) + " pairs in all)");
  test::check(rebuilds_right, what + ": rebuilt exactly when a particle had moved skin/2 or more");
  test::check(verlet.builds() > 1 && verlet.reuses() > verlet.builds(),
              what + ": " + std::to_string(verlet.builds()) + " builds, " + std::to_string(verlet.reuses()) +
                  " steps from earlier candidates");
  verlet.invalidate();
  test::check(verlet.stale(ps), what + ": stale after invalidate()");
}

/// brute_force_mismatches, the run-time check behind "Neighbor Search/Verify Lists", must catch a list with a
/// neighbour missing, one too many (beyond the radius), and a duplicate, and pass the right list.
template <int D>
void brute_force_check() {
  ParticleSet<D> ps = make_set<D>(false, D == 3 ? 10 : 30, 9);
  const double radius = 0.21;
  NeighborSearch<D> search;
  const NeighborList nl = search.build(ps, radius);
  const std::string what = std::to_string(D) + "D brute-force check";
  test::check(brute_force_mismatches<D>(ps, nl, radius, ps.size()) == 0, what + ": passes the right list");
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
  auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
  int row = 0;
  while (off(row + 1) - off(row) < 2) ++row;
  // The same list with the row's last neighbour replaced: by a particle beyond the radius, by a duplicate.
  auto corrupt = [&](int value) {
    NeighborList bad = nl;
    bad.neighbors = View<int*>("bad", nl.neighbors.extent(0));
    auto h = Kokkos::create_mirror_view(bad.neighbors);
    Kokkos::deep_copy(h, nb);
    h(off(row + 1) - 1) = value;
    Kokkos::deep_copy(bad.neighbors, h);
    Index first = -2;
    const Index n_bad = brute_force_mismatches<D>(ps, bad, radius, ps.size(), &first);
    return n_bad == 1 && first == row;
  };
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  int far = 0;
  for (;; ++far) {
    double r2 = 0.0;
    for (int k = 0; k < D; ++k) r2 += (x(far, k) - x(row, k)) * (x(far, k) - x(row, k));
    if (r2 > 4 * radius * radius) break;
  }
  test::check(corrupt(far), what + ": catches a neighbour beyond the radius (and so one missing)");
  test::check(corrupt(nb(off(row))), what + ": catches a duplicate");
  {  // the row's last distance one unit in the last place off: what a loop reading stale distances would see
    NeighborList bad = nl;
    bad.distance = View<double*>("bad_distance", nl.distance.extent(0));
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.distance);
    h(off(row + 1) - 1) = std::nextafter(h(off(row + 1) - 1), 1e9);
    Kokkos::deep_copy(bad.distance, h);
    Index first = -2;
    test::check(brute_force_mismatches<D>(ps, bad, radius, ps.size(), &first) == 1 && first == row,
                what + ": catches a kept distance one ulp off");
  }
  NeighborList short_list = nl;  // the row's count one short: its last neighbour missing, the next row shifted
  short_list.offsets = View<int*>("short", nl.offsets.extent(0));
  auto so = Kokkos::create_mirror_view(short_list.offsets);
  Kokkos::deep_copy(so, off);
  so(row + 1) -= 1;
  Kokkos::deep_copy(short_list.offsets, so);
  Index first = -2;
  test::check(brute_force_mismatches<D>(ps, short_list, radius, ps.size(), &first) >= 1 && first == row,
              what + ": catches a missing neighbour");
}

/// The one-pass build: the first build of a search counts and fills in two passes, the next ones in one (into a
/// buffer as wide as the last widest row plus a margin); a set crowded past that margin (a lattice squeezed to
/// 0.6 of its spacing, 4.6 times the neighbours in 3D) falls back to the second pass. Every build's lists equal
/// brute force. Catches: a padded row cut short, a compaction off by a row, a fallback that is never taken.
template <int D>
void one_pass() {
  const std::string what = std::to_string(D) + "D one-pass build";
  ParticleSet<D> ps = make_set<D>(true, D == 3 ? 12 : 30, 3);
  NeighborSearch<D> search;
  const double radius = 0.21;
  long long pairs = 0;
  bool same = matches_brute_force<D>(ps, search.build(ps, radius), radius, &pairs);
  const long long first = search.second_passes();
  same = same && matches_brute_force<D>(ps, search.build(ps, radius), radius, &pairs);
  const long long second = search.second_passes();
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  for (int i = 0; i < ps.size(); ++i)
    for (int k = 0; k < D; ++k) x(i, k) *= 0.6;
  Kokkos::deep_copy(ps.x, x);
  long long crowded_pairs = 0;
  same = same && matches_brute_force<D>(ps, search.build(ps, radius), radius, &crowded_pairs);
  const long long third = search.second_passes();
  same = same && matches_brute_force<D>(ps, search.build(ps, radius), radius, &crowded_pairs);
  const long long fourth = search.second_passes();
  test::check(same && first == 1 && second == 1 && third == 2 && fourth == 2 && crowded_pairs > 2 * pairs,
              what + ": lists equal brute force; second passes after each build " + std::to_string(first) + ", " +
                  std::to_string(second) + ", " + std::to_string(third) + " (crowded), " + std::to_string(fourth));
}

/// Points on the cells' faces, a rounding's width to either side of them, and pairs at the radius to the last
/// bit must give brute force's lists: what a search that leaves out cells by their distance from the particle
/// (tried, doc/performance.md, "The rows' slot ranges first") gets wrong first. The lattice's spacing is the
/// cell's side (radius / 2), so its points sit on the faces and its pairs (2, 0, 0) apart lie at the radius;
/// each coordinate is scaled by 1, by a factor one or two ulps from 1, or by 1 +- 1e-10 (beyond the tried
/// search's margin of 1e-9 of a cell).
template <int D>
void near_faces() {
  const std::string what = std::to_string(D) + "D points on the cells' faces";
  const double radius = 0.2, side = radius / NeighborSearch<D>::cells_per_radius;
  const int n_side = D == 3 ? 11 : 40;
  ParticleSet<D> ps = make_set<D>(true, n_side, 5);
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  std::mt19937 rng(17);
  const double steps[] = {0.0, 2.3e-16, -1.2e-16, 4.5e-16, -2.3e-16, 1e-10, -1e-10};
  std::uniform_int_distribution<int> pick(0, 6);
  for (int i = 0; i < ps.size(); ++i) {
    int rem = i;
    for (int k = 0; k < D; ++k) {
      x(i, k) = side * (rem % n_side) * (1.0 + steps[pick(rng)]);
      rem /= n_side;
    }
  }
  Kokkos::deep_copy(ps.x, x);
  NeighborSearch<D> search;
  long long pairs = 0;
  const bool same = matches_brute_force<D>(ps, search.build(ps, radius), radius, &pairs);
  search.sort_by_cell(ps, radius);
  long long pairs_sorted = 0;
  const bool same_sorted = matches_brute_force<D>(ps, search.build_after_sort(ps, radius), radius, &pairs_sorted);
  test::check(same && same_sorted && pairs > 0 && pairs == pairs_sorted,
              what + ": lists equal brute force before and after the sort (" + std::to_string(pairs) + " pairs)");
}

int main(int argc, char** argv) {
  test::Session session(argc, argv);
  run<2>(false, 40);
  run<2>(true, 30);
  run<3>(false, 14);
  run<3>(true, 12);
  idle_solids<2>();
  idle_solids<3>();
  one_pass<2>();
  one_pass<3>();
  runaway<2>();
  runaway<3>();
  verlet<2>();
  verlet<3>();
  brute_force_check<2>();
  brute_force_check<3>();
  near_faces<2>();
  near_faces<3>();
  return session.result();
}
