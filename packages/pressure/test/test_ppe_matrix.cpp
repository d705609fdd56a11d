/// The PPE matrix on small tanks (2D and 3D): symmetric to the bit, positive definite (a dense Cholesky
/// factorisation succeeds), every row diagonally dominant; a closed, completely full tank (one cluster
/// with no Dirichlet particle) is singular before pinning (A 1 = 0) and nonsingular after; the solve through
/// LinearSolver returns the pressure that makes A p = b.
/// With Dirichlet values (the hydrostatic free-surface rule), a constant value c on every Dirichlet particle
/// shifts the solution by exactly c (A's rows sum to their Dirichlet coefficients), and scatter writes c there.
/// CG's product (CrsOperator) is Tpetra's apply to a few ulps of each row's scale (CrsOperatorCheck.hpp).
/// The system's cluster search against a serial flood on a percolating 48^3 lattice with ghost columns.
/// The pattern's stamp and the kept structure; LinearSolver's kept CG against Belos's own solver manager.
/// Catches: asymmetric assembly, Dirichlet values lost from b or from the scattered pressure, Dirichlet neighbours lost from the diagonal, a singular PPE left in.
#include <BelosLinearProblem.hpp>
#include <BelosSolverFactory.hpp>
#include <BelosSolverFactory_Tpetra.hpp>
#include <BelosTpetraAdapter.hpp>
#include <Ifpack2_Factory.hpp>
#include <Teuchos_DefaultComm.hpp>
#include <algorithm>
#include <cstring>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include "CrsOperatorCheck.hpp"
#include "TestSupport.hpp"
#include "mpsflow/pressure/LinearSolver.hpp"
#include "mpsflow/pressure/PressurePoisson.hpp"
#include "mpsflow/scene/Scene.hpp"

using namespace mpsflow;

struct HostCsr {
  std::vector<size_t> rp;
  std::vector<int> ci;
  std::vector<double> v;
  int n = 0;
};

HostCsr to_host(const DeviceCsr& A) {
  HostCsr h;
  auto rp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), A.row_ptr);
  auto ci = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), A.col_ind);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), A.values);
  h.n = A.num_rows();
  h.rp.assign(rp.data(), rp.data() + rp.extent(0));
  h.ci.assign(ci.data(), ci.data() + ci.extent(0));
  h.v.assign(v.data(), v.data() + v.extent(0));
  return h;
}

bool symmetric(const HostCsr& A) {
  std::map<std::pair<int, int>, double> e;
  for (int r = 0; r < A.n; ++r)
    for (size_t k = A.rp[r]; k < A.rp[r + 1]; ++k) e[{r, A.ci[k]}] = A.v[k];
  for (const auto& [rc, v] : e) {
    auto it = e.find({rc.second, rc.first});
    if (it == e.end() || it->second != v) return false;
  }
  return true;
}

bool cholesky_succeeds(const HostCsr& A) {
  const int n = A.n;
  std::vector<double> M(size_t(n) * n, 0.0);
  for (int r = 0; r < n; ++r)
    for (size_t k = A.rp[r]; k < A.rp[r + 1]; ++k) M[size_t(r) * n + A.ci[k]] = A.v[k];
  for (int j = 0; j < n; ++j) {
    double d = M[size_t(j) * n + j];
    for (int k = 0; k < j; ++k) d -= M[size_t(j) * n + k] * M[size_t(j) * n + k];
    if (!(d > 1e-12 * std::abs(M[size_t(j) * n + j]))) return false;
    d = std::sqrt(d);
    M[size_t(j) * n + j] = d;
    for (int i = j + 1; i < n; ++i) {
      double s = M[size_t(i) * n + j];
      for (int k = 0; k < j; ++k) s -= M[size_t(i) * n + k] * M[size_t(j) * n + k];
      M[size_t(i) * n + j] = s / d;
    }
  }
  return true;
}

double max_row_sum(const HostCsr& A) {
  double m = 0;
  for (int r = 0; r < A.n; ++r) {
    double s = 0, d = 0;
    for (size_t k = A.rp[r]; k < A.rp[r + 1]; ++k) {
      s += A.v[k];
      if (A.ci[k] == r) d = A.v[k];
    }
    m = std::max(m, std::abs(s) / d);
  }
  return m;
}

/// The small tank of these tests: d0 = 0.1 m, water 0.4 m deep (open top) or filling a closed tank.
template <int D>
SceneDescription small_tank(bool closed_and_full, double open_water_top = 0.4) {
  SceneDescription s;
  s.d0 = 0.1;
  const double L = D == 3 ? 0.6 : 1.0;
  const double height = closed_and_full ? 0.5 : std::max(0.5, open_water_top + 0.1);
  s.tank_size = {L, D == 3 ? L : height, D == 3 ? height : 0.0};
  s.open_top = !closed_and_full;
  const double top = closed_and_full ? 0.5 : open_water_top;
  s.water.push_back({{0, 0, 0}, {L, D == 3 ? L : top, D == 3 ? top : 0}, "Scene/Water"});
  return s;
}

/// CG + Jacobi to a relative tolerance.
Teuchos::ParameterList cg_jacobi(double tol) {
  Teuchos::ParameterList list;
  list.set("Solver", "CG");
  list.sublist("Solver Parameters").set("Convergence Tolerance", tol);
  list.set("Preconditioner", "RELAXATION");
  list.sublist("Preconditioner Parameters").set("relaxation: type", "Jacobi");
  return list;
}

/// A scene's particles at re = 2.1 d0 with their neighbour lists, number density and free-surface roles
/// (n* < 0.97 n0 Dirichlet): the common start of the tests below.
template <int D>
struct ClassifiedScene {
  Scheme sch;
  ParticleSet<D> ps;
  Operators<D> ops;
  NeighborList nl;
  View<int*> role;
  ClassifiedScene(const SceneDescription& s, bool walls_in_ppe, LaplacianModel lap)
      : sch(scheme(s, lap)), ps(to_particle_set<D>(build_particles(s, D, sch.max_radius()))), ops(sch, s.d0) {
    NeighborSearch<D> search;
    nl = search.build(ps, sch.max_radius());
    ops.number_density(ps, nl, ps.n);
    role = PressurePoisson<D>::classify(ps, ps.n, 0.97 * ops.constants().n0_number_density, walls_in_ppe);
  }
  static Scheme scheme(const SceneDescription& s, LaplacianModel lap) {
    Scheme sch;
    sch.laplacian = lap;
    sch.re_number_density = sch.re_gradient = sch.re_laplacian = sch.re_source = 2.1 * s.d0;
    return sch;
  }
};

bool same_roles(const View<int*>& a, const View<int*>& b) {
  auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), a);
  auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
  if (ha.extent(0) != hb.extent(0)) return false;
  for (size_t i = 0; i < ha.extent(0); ++i)
    if (ha(i) != hb(i)) return false;
  return true;
}

/// Many clusters: a closed full tank (every fluid particle an unknown, walls extrapolated) thinned at random -
/// a share of the unknowns excluded, 2 % made Dirichlet - so that the fluid falls apart into clusters of every
/// size, some touching a Dirichlet particle and some not. The search on the assembled system must pin exactly
/// the particles the pair-by-pair reference pins.
template <int D>
void fragmented_clusters(double excluded_share) {
  const std::string what = std::to_string(D) + "D closed tank, " + test::str(excluded_share) + " of the unknowns excluded";
  SceneDescription s;
  s.d0 = 0.1;
  const double L = D == 3 ? 1.6 : 4.0;
  s.tank_size = {L, L, D == 3 ? L : 0.0};
  s.open_top = false;
  s.water.push_back({{0, 0, 0}, {L, L, D == 3 ? L : 0}, "Scene/Water"});
  ClassifiedScene<D> scene(s, false, Scheme().laplacian);
  const ParticleSet<D>& ps = scene.ps;
  const NeighborList& nl = scene.nl;
  View<int*> role = scene.role;
  {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role);
    std::mt19937 gen(12345);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (size_t i = 0; i < h.extent(0); ++i) {
      if (h(i) != role_id(PressureRole::Unknown)) continue;
      const double r = u(gen);
      if (r < excluded_share) h(i) = role_id(PressureRole::Excluded);
      else if (r < excluded_share + 0.02) h(i) = role_id(PressureRole::Dirichlet);
    }
    Kokkos::deep_copy(role, h);
  }
  View<double*> rhs("rhs", ps.size());
  const auto a = scene.ops.laplacian_coefficient();
  View<int*> role_sys("role_sys", ps.size()), role0("role0", ps.size());
  Kokkos::deep_copy(role_sys, role);
  Kokkos::deep_copy(role0, role);
  const int pinned = PressurePoisson<D>::pin_isolated_clusters(ps, nl, a, role);
  const PressureSystem before = PressurePoisson<D>::assemble(ps, nl, a, role_sys, rhs);
  int sweeps = 0;
  const int pinned_sys = PressurePoisson<D>::pin_isolated_clusters_of_system(before, ps, role_sys, MPI_COMM_WORLD,
                                                                           [](const auto&) {}, nullptr, &sweeps);
  std::cout << "  " << what << ": " << before.num_unknowns << " unknowns, reference pins " << pinned
            << ", the system's search " << pinned_sys << " (" << sweeps << " sweeps)\n";
  test::check(pinned > 5, what + ": the thinning leaves several isolated clusters (" + std::to_string(pinned) + ")");
  test::check(pinned_sys == pinned && same_roles(role, role_sys),
              what + ": the search on the assembled system pins exactly the reference's particles");
  // The skip's proof: each isolated cluster's highest member is a row that touches no Dirichlet particle and
  // couples to nothing higher, so cluster_tops marks it. Checked cluster by cluster against the search's labels.
  const int m = before.num_unknowns;
  View<int*> top("top", m), label("label", m);
  const long long tops = PressurePoisson<D>::cluster_tops(before, ps, MPI_COMM_WORLD, top);
  PressurePoisson<D>::label_csr_clusters(before.A, m, m, label);
  auto ht = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), top);
  auto hl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), label);
  auto htouch = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), before.touches_dirichlet);
  auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), before.particle_of_row);
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  std::map<int, int> highest;       // per cluster label: its highest row
  std::map<int, bool> anchored;     // per cluster label: some row touches a Dirichlet particle
  for (int r = 0; r < m; ++r) {
    const int l = hl(r);
    anchored[l] = anchored[l] || htouch(r);
    if (!highest.count(l) || hx(hp(r), D - 1) > hx(hp(highest[l]), D - 1)) highest[l] = r;
  }
  int isolated = 0, topped = 0, pinned_highest = 0;
  auto hrole = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role_sys);  // after the system's pins
  std::map<int, double> pin_height;  // per cluster: the height of the particle the search pinned
  for (int r = 0; r < m; ++r)
    if (hrole(hp(r)) == role_id(PressureRole::Dirichlet)) pin_height[hl(r)] = hx(hp(r), D - 1);
  for (const auto& [l, r] : highest)
    if (!anchored[l]) {
      ++isolated;
      topped += ht(r);
      pinned_highest += pin_height.count(l) && pin_height[l] == hx(hp(r), D - 1);
    }
  // The pin is each isolated cluster's highest particle (PressurePoisson::pin_keys), so that its pressure is
  // that of a free surface there and not negative (a pin at the bottom left a closed full tank with no pressure).
  test::check(pinned_highest == isolated, what + ": each isolated cluster is pinned at its highest particle (" +
                                              std::to_string(pinned_highest) + " of " + std::to_string(isolated) + ")");
  // With the run's band of d0/2 (bands counted down from the top of all particles): the pin is the lowest id
  // in the cluster's highest occupied band, so within d0/2 of its top; the same particles for both searches.
  {
    const double band = 0.5 * s.d0;
    View<int*> by_ref("by_ref", ps.size()), by_sys("by_sys", ps.size());
    Kokkos::deep_copy(by_ref, role0);
    Kokkos::deep_copy(by_sys, role0);
    const int pr = PressurePoisson<D>::pin_isolated_clusters(ps, nl, a, by_ref, nullptr, nullptr, band);
    const int ps_ = PressurePoisson<D>::pin_isolated_clusters_of_system(before, ps, by_sys, MPI_COMM_WORLD,
                                                                        [](const auto&) {}, nullptr, nullptr, nullptr,
                                                                        View<double*>(), band);
    auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), by_sys);
    int in_band = 0;
    for (const auto& [l, top] : highest) {
      if (anchored[l]) continue;
      const double ztop = hx(hp(top), D - 1);
      int pin = -1;
      for (int r = 0; r < m; ++r)
        if (hl(r) == l && hb(hp(r)) == role_id(PressureRole::Dirichlet)) pin = r;
      in_band += pin >= 0 && hx(hp(pin), D - 1) > ztop - band;
    }
    test::check(pr == pinned && ps_ == pinned && same_roles(by_ref, by_sys) && in_band == isolated,
                what + ": with a band of d0/2 both searches pin the same particles, each within the band below "
                       "its cluster's top (" + std::to_string(in_band) + " of " + std::to_string(isolated) + ")");
  }
  std::cout << "  " << what << ": " << tops << " candidate rows; " << topped << " of the " << isolated
            << " isolated clusters' highest rows among them\n";
  test::check(isolated == pinned && topped == isolated,
              what + ": cluster_tops marks the highest row of every isolated cluster (" + std::to_string(topped) +
                  " of " + std::to_string(isolated) + ")");
}

template <int D>
void tank(bool closed_and_full, LaplacianModel lap, bool walls_in_ppe) {
  const std::string what = std::to_string(D) + "D " + (closed_and_full ? "closed full tank" : "open tank") +
                           (lap == LaplacianModel::HL ? ", HL" : ", standard") +
                           (walls_in_ppe ? ", walls in the PPE" : ", walls extrapolated");
  const SceneDescription s = small_tank<D>(closed_and_full);
  ClassifiedScene<D> scene(s, walls_in_ppe, lap);
  const ParticleSet<D>& ps = scene.ps;
  const NeighborList& nl = scene.nl;
  const Operators<D>& ops = scene.ops;
  View<int*> role = scene.role;
  View<double*> rhs("rhs", ps.size());
  Kokkos::deep_copy(rhs, 1.0);
  const auto a = ops.laplacian_coefficient();

  if (closed_and_full) {
    PressureSystem raw = PressurePoisson<D>::assemble(ps, nl, a, role, rhs);
    const HostCsr h = to_host(raw.A);
    std::cout << "  " << what << ": " << raw.num_unknowns << " unknowns, " << raw.num_dirichlet
              << " Dirichlet before pinning\n";
    test::check(raw.num_dirichlet == 0, what + ": no particle is Dirichlet by the surface rule");
    test::check(max_row_sum(h) < 1e-12, what + ": before pinning every row sums to zero (A 1 = 0: singular)");
  }
  View<int*> role_sys("role_sys", ps.size());  // for the run's search, on the assembled system
  Kokkos::deep_copy(role_sys, role);
  int sweeps = 0;
  const int pinned = PressurePoisson<D>::pin_isolated_clusters(ps, nl, a, role, &sweeps);
  {
    const PressureSystem before = PressurePoisson<D>::assemble(ps, nl, a, role_sys, rhs);
    const int pinned_sys =
        PressurePoisson<D>::pin_isolated_clusters_of_system(before, ps, role_sys, MPI_COMM_WORLD, [](const auto&) {});
    test::check(pinned_sys == pinned && same_roles(role, role_sys),
                what + ": the search on the assembled system pins the reference's particles (" +
                    std::to_string(pinned_sys) + " cluster(s))");
    // The search's skip (cluster_tops = 0) must not hide the closed tank's cluster, and must happen in the
    // open one, where the water's every unknown has an unknown or its Dirichlet surface above it (with walls
    // in the PPE too: their top layer is Dirichlet).
    const long long tops = PressurePoisson<D>::cluster_tops(before, ps, MPI_COMM_WORLD);
    std::cout << "  " << what << ": " << tops << " row(s) that could top an isolated cluster\n";
    if (closed_and_full)
      test::check(tops > 0, what + ": cluster_tops finds the cluster's top (the search runs)");
    else
      test::check(tops == 0, what + ": cluster_tops = 0 (the search is skipped)");
  }
  PressureSystem sys = PressurePoisson<D>::assemble(ps, nl, a, role, rhs);
  const HostCsr h = to_host(sys.A);
  std::cout << "  " << what << ": " << sys.num_unknowns << " unknowns, " << sys.num_dirichlet << " Dirichlet, "
            << pinned << " cluster(s) pinned, " << sweeps << " label sweeps\n";
  test::check(pinned == (closed_and_full ? 1 : 0), what + ": pinned clusters = " + std::to_string(pinned));
  test::check(symmetric(h), what + ": matrix is symmetric to the bit");
  test::check(cholesky_succeeds(h), what + ": matrix is positive definite (dense Cholesky succeeds)");

  Teuchos::ParameterList list = cg_jacobi(1e-10);
  LinearSolver solver(Teuchos::DefaultComm<int>::getComm(), list);
  const auto res = solver.solve(sys.A, sys.b, sys.x);
  test::check(res.converged && res.relative_residual < 1e-9,
              what + ": CG + Jacobi solves it (" + std::to_string(res.iterations) + " iterations, residual " +
                  test::str(res.relative_residual) + ")");
}

/// The open 2D/3D tank, HL, walls extrapolated: solve with every Dirichlet particle at 0, then at c; the
/// unknowns must move by c, the Dirichlet particles must read c, the excluded ones 0.
template <int D>
void dirichlet_values() {
  const std::string what = std::to_string(D) + "D open tank with Dirichlet values";
  const SceneDescription s = small_tank<D>(false);
  ClassifiedScene<D> scene(s, false, Scheme().laplacian);
  ParticleSet<D>& ps = scene.ps;
  const NeighborList& nl = scene.nl;
  const Operators<D>& ops = scene.ops;
  View<int*> role = scene.role;
  View<double*> rhs("rhs", ps.size());
  Kokkos::deep_copy(rhs, 1.0);
  const auto a = ops.laplacian_coefficient();
  PressurePoisson<D>::pin_isolated_clusters(ps, nl, a, role);
  const double c = 49.05;  // rho g d0/2 of water at d0 = 0.01 m
  View<double*> value("value", ps.size());
  auto hrole = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role);
  auto hv = Kokkos::create_mirror_view(value);
  for (size_t i = 0; i < hv.extent(0); ++i) hv(i) = hrole(i) == role_id(PressureRole::Dirichlet) ? c : 0.0;
  Kokkos::deep_copy(value, hv);
  Teuchos::ParameterList list = cg_jacobi(1e-12);
  LinearSolver solver(Teuchos::DefaultComm<int>::getComm(), list);
  View<double*> p0("p0", ps.size()), p1("p1", ps.size());
  for (bool with : {false, true}) {
    PressureSystem sys = with ? PressurePoisson<D>::assemble(ps, nl, a, role, rhs, View<double*>(), 0, value)
                              : PressurePoisson<D>::assemble(ps, nl, a, role, rhs);
    Kokkos::deep_copy(sys.x, 0.0);
    const auto res = solver.solve(sys.A, sys.b, sys.x);
    test::check(res.converged, what + ": solved (" + std::to_string(res.iterations) + " iterations)");
    PressurePoisson<D>::scatter(sys, with ? p1 : p0);
  }
  auto h0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p0);
  auto h1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p1);
  double worst = 0.0, scale = 0.0;
  int dirichlet = 0, unknown = 0;
  bool dirichlet_ok = true, excluded_ok = true;
  for (size_t i = 0; i < h0.extent(0); ++i) {
    scale = std::max(scale, std::abs(h0(i)));
    if (hrole(i) == role_id(PressureRole::Unknown)) {
      worst = std::max(worst, std::abs(h1(i) - h0(i) - c));
      ++unknown;
    } else if (hrole(i) == role_id(PressureRole::Dirichlet)) {
      dirichlet_ok = dirichlet_ok && h1(i) == c && h0(i) == 0.0;
      ++dirichlet;
    } else
      excluded_ok = excluded_ok && h1(i) == 0.0;
  }
  std::cout << "  " << what << ": " << unknown << " unknowns, " << dirichlet << " Dirichlet at c = " << c
            << " Pa; largest |p_c - p_0 - c| = " << worst << " Pa (p up to " << scale << ")\n";
  test::check(dirichlet > 0 && unknown > 0, what + ": both roles present");
  test::check(worst < 1e-8 * scale, what + ": the solution moves by exactly c");
  test::check(dirichlet_ok, what + ": scatter writes c on the Dirichlet particles (0 without values)");
  test::check(excluded_ok, what + ": excluded particles stay at 0");
}

/// The neighbour-count free-surface rule (Scheme/Free Surface Neighbor Ratio): a droplet of two fluid particles
/// 0.5 d0 apart, the nearer 0.7 d0 from the wall above the water line. Their close pair and the wall raise n* above
/// beta n0 (2D), so the number-density rule alone makes one a PPE unknown (the 2D dam break's blow-up: a droplet at
/// the far wall took p = 5e5 Pa and 400 m/s); with the count rule (b = 0.8) both are Dirichlet, and no other
/// particle of the tank changes its role (the wall and dummy layers fill the support of the fluid beside them).
template <int D>
void neighbor_count_rule() {
  const std::string what = std::to_string(D) + "D neighbour-count rule";
  const SceneDescription s = small_tank<D>(false);
  Scheme sch;
  sch.re_number_density = sch.re_gradient = sch.re_laplacian = sch.re_source = 2.1 * s.d0;
  HostParticles h = build_particles(s, D, sch.max_radius());
  // The far wall's particle layer (wall particles are the one solid layer next to the fluid; dummies beyond),
  // above the water (top 0.4), at the tank's middle in y (3D).
  double xwall = -1e9;
  for (size_t i = 0; i < h.size(); ++i)
    if (h.kind[i] == kind_id(Kind::Wall)) xwall = std::max(xwall, h.x[3 * i]);
  const double z = 0.45, yc = D == 3 ? 0.3 - 0.05 : 0.0;
  for (double dx : {0.7, 1.2}) {
    h.x.insert(h.x.end(), {xwall - dx * s.d0, D == 3 ? yc : z, D == 3 ? z : 0.0});
    h.kind.push_back(kind_id(Kind::Fluid));
  }
  ParticleSet<D> ps = to_particle_set<D>(h);
  Operators<D> ops(sch, s.d0);
  NeighborSearch<D> search;
  const NeighborList nl = search.build(ps, sch.max_radius());
  ops.number_density(ps, nl, ps.n);
  View<int*> count("count", ps.size());
  ops.neighbor_count(ps, nl, count);
  const auto& c = ops.constants();
  const double threshold = 0.97 * c.n0_number_density;
  auto by_n = Kokkos::create_mirror_view_and_copy(
      Kokkos::HostSpace(), PressurePoisson<D>::classify(ps, ps.n, threshold, false));
  auto by_both = Kokkos::create_mirror_view_and_copy(
      Kokkos::HostSpace(), PressurePoisson<D>::classify(ps, ps.n, threshold, false, count, 0.8 * c.count0_number_density));
  auto hn = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.n);
  auto hc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), count);
  const int a = ps.size() - 2, b = ps.size() - 1;
  std::cout << "  " << what << ": N0 = " << c.count0_number_density << ", n0 = " << c.n0_number_density
            << "; droplet n* = " << hn(a) << ", " << hn(b) << ", counts " << hc(a) << ", " << hc(b) << "\n";
  const int U = role_id(PressureRole::Unknown), B = role_id(PressureRole::Dirichlet);
  // In 2D the close pair and the wall raise the nearer particle's n* above beta n0 (as in the dam break); a 3D
  // wall's half support is thinner relative to n0, so there the rule is checked for its effect only.
  if (D == 2)
    test::check(by_n(a) == U || by_n(b) == U, what + ": by n* alone the droplet pressed on the wall has an unknown");
  test::check(by_both(a) == B && by_both(b) == B, what + ": with the count rule both droplet particles are Dirichlet");
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  int changed = 0, unknowns = 0;
  for (int i = 0; i < a; ++i) {
    double r2 = 0.0;
    for (int k = 0; k < D; ++k) r2 += (hx(i, k) - hx(a, k)) * (hx(i, k) - hx(a, k));
    if (r2 < 4.0 * sch.re_number_density * sch.re_number_density) continue;  // the droplet's own neighbourhood
    changed += by_n(i) != by_both(i);
    unknowns += by_n(i) == U;
  }
  test::check(changed == 0 && unknowns > 0, what + ": no other particle changes its role (" +
                                                std::to_string(unknowns) + " unknowns, walls beside them included)");
}

/// offset_coupling(standard)'s own check: the standard gradient minus the difference form of a pressure x >= 0
/// (0 on Dirichlet particles and solids) is 2 x_i G_i on the rows with a Dirichlet neighbour within re, and G is
/// 0 on the rest and at the Dirichlet particles.
template <int D, class Dist>
void standard_term_is_the_gradients(const std::string& what, const ParticleSet<D>& ps, const NeighborList& nl,
                                    Scheme sch, double d0, const View<int*>& role, const OffsetCoupling<D>& oc,
                                    Dist& u01, std::mt19937& rng) {
  const int U = role_id(PressureRole::Unknown), B = role_id(PressureRole::Dirichlet);
  auto hrole = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role);
  auto hkind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.kind);
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
  View<double*> p("p", ps.size());
  auto hp = Kokkos::create_mirror_view(p);
  for (int i = 0; i < ps.size(); ++i)
    hp(i) = hkind(i) == kind_id(Kind::Fluid) && hrole(i) == U ? 1000.0 * (1.0 + u01(rng)) : 0.0;
  Kokkos::deep_copy(p, hp);
  View<double* [D]> g_std("g_std", ps.size()), g_diff("g_diff", ps.size());
  Operators<D>(sch, d0).gradient(ps, p, nl, kAllKinds, kFluidOnly, g_std);
  sch.gradient = GradientModel::Difference;
  Operators<D>(sch, d0).gradient(ps, p, nl, kAllKinds, kFluidOnly, g_diff);
  auto hs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g_std);
  auto hd = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), g_diff);
  std::vector<typename View<double*>::HostMirror> hg;
  for (int k = 0; k < D; ++k) hg.push_back(Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), oc.g[k]));
  const double re2 = sch.re_gradient * sch.re_gradient;
  int beside = 0, inner = 0;
  double worst = 0.0, largest = 0.0, stray = 0.0;
  for (int i = 0; i < ps.size(); ++i) {
    if (hkind(i) != kind_id(Kind::Fluid)) continue;
    bool near = false;
    for (int j = 0; j < ps.size() && hrole(i) == U; ++j) {
      double r2 = 0.0;
      for (int k = 0; k < D; ++k) r2 += (hx(i, k) - hx(j, k)) * (hx(i, k) - hx(j, k));
      near = near || (j != i && r2 < re2 && hkind(j) == kind_id(Kind::Fluid) && hrole(j) == B);
    }
    for (int k = 0; k < D; ++k) {
      if (!near) { stray = std::max(stray, std::abs(hg[k](i))); continue; }
      const double term = hs(i, k) - hd(i, k);
      worst = std::max(worst, std::abs(term - 2.0 * hp(i) * hg[k](i)));
      largest = std::max(largest, std::abs(term));
    }
    beside += near;
    inner += hrole(i) == U && !near;
  }
  std::ostringstream os;
  os << what << ": standard - difference gradient = 2 p_i G_i on the " << beside << " rows beside the surface "
     << "(largest difference " << worst << " of terms up to " << largest << "); G = 0 on the other " << inner
     << " rows and the Dirichlet particles (largest " << stray << ")";
  std::cout << "  " << os.str() << "\n";
  test::check(beside > 0 && inner > 0 && largest > 0.0 && worst < 1e-12 * largest && stray == 0.0, os.str());
}

/// CMPS's term in the PPE (Scheme/CMPS Offset In PPE) on the small open tank, fluid moved by up to +-0.1 d0 per axis
/// (seeded): the added matrix dA is symmetric to the bit; its quadratic form is the one of the consistent, unsymmetric
/// operator, x^T dA x = -sum_i x_i b_i(du) with du = -(dt/rho) 2 x G the velocity that CMPS's term gives a pressure
/// x (b from hs_source itself), for random x, and its diagonal is that operator's diagonal; on the unperturbed
/// lattice rows deeper than re below the surface are unchanged (G = 0 there). Catches: a wrong sign or factor, a
/// solid's coupling lost or given to the matrix off its diagonal, a coefficient that is not hs_source's.
/// standard: the standard gradient's term (Scheme/Standard Offset In PPE) at re = 2.1 d0, with the same checks
/// and one more: for a pressure x >= 0 (0 on the Dirichlet particles and solids), so that pmin_i = 0 beside the
/// surface, the standard gradient minus the difference form is 2 x_i G_i on every row with a Dirichlet neighbour
/// within re (G as the coupling holds it), and G = 0 on every other row and at the Dirichlet particles. Catches:
/// G at full CMPS weight, the term kept on a row whose pmin_i is not 0, a Dirichlet neighbour missed.
template <int D>
void offset_coupling(bool standard) {
  const std::string what = std::to_string(D) + (standard ? "D standard gradient's term" : "D CMPS term") + " in the PPE";
  // On the lattice the standard term changes rows down to re + re_source below the surface: a deeper tank
  // keeps rows below that reach
  const double water_top = standard ? 0.8 : 0.4;
  const SceneDescription s = small_tank<D>(false, water_top);
  Scheme sch;
  sch.re_number_density = sch.re_laplacian = sch.re_source = 2.1 * s.d0;
  sch.re_gradient = (standard ? 2.1 : 1.45) * s.d0;
  if (standard) sch.gradient = GradientModel::Standard;
  for (bool perturbed : {true, false}) {
    HostParticles h = build_particles(s, D, sch.max_radius());
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u01(-0.1, 0.1);
    if (perturbed)
      for (size_t i = 0; i < h.size(); ++i)
        if (h.kind[i] == kind_id(Kind::Fluid))
          for (int k = 0; k < D; ++k) h.x[3 * i + k] += u01(rng) * s.d0;
    ParticleSet<D> ps = to_particle_set<D>(h);
    Operators<D> ops(sch, s.d0);
    NeighborSearch<D> search;
    const NeighborList nl = search.build(ps, sch.max_radius());
    ops.number_density(ps, nl, ps.n);
    View<int*> role = PressurePoisson<D>::classify(ps, ps.n, 0.97 * ops.constants().n0_number_density, false);
    View<double*> rhs("rhs", ps.size());
    const auto a = ops.laplacian_coefficient();
    PressureSystem s0 = PressurePoisson<D>::assemble(ps, nl, a, role, rhs);
    PressureSystem s1 = PressurePoisson<D>::assemble(ps, nl, a, role, rhs);
    const int B = role_id(PressureRole::Dirichlet);
    const OffsetCoupling<D> oc =
        standard ? ops.offset_coupling(ps, nl, true, role, B) : ops.offset_coupling(ps, nl, true);
    PressurePoisson<D>::add_offset_coupling(s1, ps, nl, oc, role);
    {  // the run's form: the coupling added by the fill itself, to the bit the two-pass form's
      PressureWorkspace ws;
      PressureSystem s2 = PressurePoisson<D>::assemble(ps, nl, a, role, rhs, View<double*>(), 0, View<double*>(), &ws, &oc);
      const HostCsr h1 = to_host(s1.A), h2 = to_host(s2.A);
      auto b1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s1.b);
      auto b2 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s2.b);
      bool same = h1.rp == h2.rp && h1.ci == h2.ci && h1.v.size() == h2.v.size() && b1.extent(0) == b2.extent(0);
      for (size_t k = 0; same && k < h1.v.size(); ++k) same = std::memcmp(&h1.v[k], &h2.v[k], sizeof(double)) == 0;
      for (size_t k = 0; same && k < b1.extent(0); ++k) same = std::memcmp(&b1(k), &b2(k), sizeof(double)) == 0;
      const HostCsr h0 = to_host(s0.A);
      int changed = 0;
      for (size_t k = 0; k < h2.v.size(); ++k) changed += h2.v[k] != h0.v[k];
      test::check(same && changed > 0, what + ": the coupling in the fill gives the matrix and b of the fill + "
                                              "add_offset_coupling to the bit (" + std::to_string(changed) + " entries changed by it)");
    }
    HostCsr A0 = to_host(s0.A), A1 = to_host(s1.A), dA = A1;
    for (size_t k = 0; k < dA.v.size(); ++k) dA.v[k] = A1.v[k] - A0.v[k];
    auto particle = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s0.particle_of_row);
    auto hg0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), oc.g[0]);
    auto hg1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), oc.g[1]);
    auto hg2 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), oc.g[2]);
    const int n = A0.n;
    // b(du) for a pressure x on the rows: du_i = -2 x_i G_i (rho = dt = 1), zero elsewhere.
    auto source_of = [&](const std::vector<double>& xr) {
      View<double* [D]> du("du", ps.size());
      auto hdu = Kokkos::create_mirror_view(du);
      for (int r = 0; r < n; ++r) {
        const double g[3] = {hg0(particle(r)), hg1(particle(r)), hg2(particle(r))};
        for (int k = 0; k < D; ++k) hdu(particle(r), k) = -2.0 * xr[r] * g[k];
      }
      Kokkos::deep_copy(du, hdu);
      View<double*> b("b", ps.size());
      ops.hs_source(ps, du, nl, 1.0, 1.0, true, b);
      auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
      std::vector<double> out(n);
      for (int r = 0; r < n; ++r) out[r] = hb(particle(r));
      return out;
    };
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.x);
    if (standard && perturbed) standard_term_is_the_gradients<D>(what, ps, nl, sch, s.d0, role, oc, u01, rng);
    if (perturbed) {
      test::check(symmetric(dA), what + ": the added matrix is symmetric to the bit");
      double worst = 0.0;
      for (int trial = 0; trial < 3; ++trial) {
        std::vector<double> xr(n);
        for (double& v : xr) v = u01(rng);
        const std::vector<double> bs = source_of(xr);
        double form = 0.0, consistent = 0.0, scale = 0.0;
        for (int r = 0; r < n; ++r) {
          for (size_t k = dA.rp[r]; k < dA.rp[r + 1]; ++k) form += xr[r] * dA.v[k] * xr[dA.ci[k]];
          consistent -= xr[r] * bs[r];
          scale += std::abs(xr[r] * bs[r]);
        }
        worst = std::max(worst, std::abs(form - consistent) / scale);
        if (trial == 0)
          std::cout << "  " << what << ": " << n << " unknowns; x^T dA x = " << form << ", -x^T b(du) = " << consistent
                    << "\n";
      }
      std::ostringstream os;
      os << what << ": x^T dA x is the consistent operator's quadratic form (3 random x, largest relative difference "
         << worst << ")";
      test::check(worst < 1e-12, os.str());
      double worst_diag = 0.0, largest = 0.0;
      for (int r = 0; r < n; r += 7) {
        std::vector<double> e(n, 0.0);
        e[r] = 1.0;
        const double d = -source_of(e)[r];
        double got = 0.0;
        for (size_t k = dA.rp[r]; k < dA.rp[r + 1]; ++k)
          if (dA.ci[k] == r) got = dA.v[k];
        worst_diag = std::max(worst_diag, std::abs(got - d));
        largest = std::max(largest, std::abs(d));
      }
      test::check(largest > 0.0 && worst_diag < 1e-12 * largest,
                  what + ": the diagonal is the consistent operator's (every 7th row; largest " + std::to_string(largest) + ")");
    } else {
      const double top = water_top - 0.5 * s.d0;  // the centre of the top fluid layer
      // G_j != 0 where j's support is cut, within re of the surface layer (CMPS at 1.45 d0: its own row); the
      // standard term only where j is unknown beside a Dirichlet one: a row is changed through any such j
      // within the source's radius
      const double reach = standard ? sch.re_gradient + sch.re_source : 2.1 * s.d0;
      double changed = 0.0, diag = 0.0;
      int deep = 0;
      for (int r = 0; r < n; ++r) {
        if (hx(particle(r), D - 1) > top - reach) continue;
        ++deep;
        for (size_t k = dA.rp[r]; k < dA.rp[r + 1]; ++k) {
          changed = std::max(changed, std::abs(dA.v[k]));
          if (dA.ci[k] == r) diag = std::max(diag, A0.v[k]);
        }
      }
      std::cout << "  " << what << ": lattice, " << deep << " rows deeper than re below the surface, largest change "
                << changed << " (diagonal up to " << diag << ")\n";
      test::check(deep > 0 && changed < 1e-12 * diag, what + ": on the lattice the rows below the surface layer's reach are unchanged");
    }
  }
}

/// CG's product with the PPE matrix (CrsOperator) against Tpetra's apply, on the tanks' matrices.
template <int D>
void crs_operator(bool closed) {
  const std::string what = std::to_string(D) + "D " + (closed ? "closed" : "open") + " tank, HL: ";
  ClassifiedScene<D> scene(small_tank<D>(closed), false, LaplacianModel::HL);
  View<double*> rhs("rhs", scene.ps.size());
  PressureSystem sys = PressurePoisson<D>::assemble(scene.ps, scene.nl, scene.ops.laplacian_coefficient(), scene.role, rhs);
  test::check_crs_operator(Teuchos::DefaultComm<int>::getComm(), sys.A, what);
}

/// The system's cluster search (label_csr_clusters, a union-find over the couplings) against a serial search
/// on a graph large enough for the threads to race: a 48^3 lattice, each of its 6-neighbour bonds kept with
/// probability 0.3 (just above 3D bond percolation's 0.249: one large component and thousands of small ones),
/// numbered at random (long trees), its last 4 % of columns ghosts (no row: their couplings only in the rows').
/// Every column's label must be its component's lowest column, in each of 20 runs.
void lattice_clusters() {
  const int L = 48, N = L * L * L, m = N - N / 25;
  std::mt19937 rng(7);
  std::vector<int> number(N);
  for (int v = 0; v < N; ++v) number[v] = v;
  std::shuffle(number.begin(), number.end(), rng);
  std::bernoulli_distribution keep(0.3);
  std::vector<std::vector<int>> adj(N);
  auto at = [&](int x, int y, int z) { return number[(z * L + y) * L + x]; };
  for (int z = 0; z < L; ++z)
    for (int y = 0; y < L; ++y)
      for (int x = 0; x < L; ++x)
        for (int d = 0; d < 3; ++d) {
          const int x2 = x + (d == 0), y2 = y + (d == 1), z2 = z + (d == 2);
          if (x2 == L || y2 == L || z2 == L || !keep(rng)) continue;
          const int a = at(x, y, z), b = at(x2, y2, z2);
          if (a >= m && b >= m) continue;  // two ghosts: no row holds their coupling
          adj[a].push_back(b);
          adj[b].push_back(a);
        }
  // reference: the lowest column of each component, by a serial flood
  std::vector<int> ref(N, -1);
  for (int s = 0; s < N; ++s) {
    if (ref[s] >= 0) continue;
    std::vector<int> stack{s};
    ref[s] = s;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int u : adj[v])
        if (ref[u] < 0) {
          ref[u] = s;
          stack.push_back(u);
        }
    }
  }
  std::map<int, int> sizes;
  for (int v = 0; v < N; ++v) ++sizes[ref[v]];
  int largest = 0;
  for (const auto& [root, size] : sizes) largest = std::max(largest, size);
  // the CSR: m rows, each with its diagonal and its couplings, sorted by column
  DeviceCsr A;
  A.row_ptr = View<size_t*>("row_ptr", m + 1);
  auto hp = Kokkos::create_mirror_view(A.row_ptr);
  std::vector<int> cols;
  hp(0) = 0;
  for (int r = 0; r < m; ++r) {
    std::vector<int> row = adj[r];
    row.push_back(r);
    std::sort(row.begin(), row.end());
    cols.insert(cols.end(), row.begin(), row.end());
    hp(r + 1) = cols.size();
  }
  A.col_ind = View<int*>("col_ind", cols.size());
  auto hc = Kokkos::create_mirror_view(A.col_ind);
  for (size_t k = 0; k < cols.size(); ++k) hc(k) = cols[k];
  Kokkos::deep_copy(A.row_ptr, hp);
  Kokkos::deep_copy(A.col_ind, hc);
  View<int*> label("label", N);
  int wrong_runs = 0, wrong_first = 0;
  for (int run = 0; run < 20; ++run) {
    PressurePoisson<3>::label_csr_clusters(A, m, N, label);
    auto hl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), label);
    int wrong = 0;
    for (int v = 0; v < N; ++v) wrong += hl(v) != ref[v];
    if (wrong > 0 && wrong_runs++ == 0) wrong_first = wrong;
  }
  test::check(sizes.size() > 1000 && largest > N / 10,
              "48^3 lattice at bond probability 0.3: " + std::to_string(sizes.size()) + " components, the largest " +
                  std::to_string(largest) + " columns (several, one large)");
  test::check(wrong_runs == 0, "the union-find labels every column with its component's lowest column in 20 of 20 runs on " +
                                   std::to_string(Kokkos::DefaultExecutionSpace().concurrency()) + " threads (" +
                                   std::to_string(wrong_runs) + " runs wrong, the first at " +
                                   std::to_string(wrong_first) + " columns)");
}

/// The fill's rows in column order: on a set sorted by cell the list of each particle is in index order, so the
/// fill writes a sorted row with its diagonal in place and no sort; a list in any other order takes the sort.
/// Both must give rows sorted by column with the diagonal among them, and the same matrix: the sorted set's
/// list, and the same list with every row reversed (which sums the diagonal in the reverse order: equal to
/// 1e-13 of it, the off-diagonals and columns exactly).
template <int D>
void rows_in_column_order() {
  const std::string what = std::to_string(D) + "D open tank, sorted by cell";
  const SceneDescription s = small_tank<D>(false);
  const Scheme sch = ClassifiedScene<D>::scheme(s, LaplacianModel::HL);
  ParticleSet<D> ps = to_particle_set<D>(build_particles(s, D, sch.max_radius()));
  NeighborSearch<D> search;
  search.sort_by_cell(ps, sch.max_radius());
  const NeighborList nl = search.build_after_sort(ps, sch.max_radius());
  Operators<D> ops(sch, s.d0);
  ops.number_density(ps, nl, ps.n);
  const View<int*> role = PressurePoisson<D>::classify(ps, ps.n, 0.97 * ops.constants().n0_number_density, true);
  // the same list, each row reversed
  NeighborList reversed = nl;
  reversed.neighbors = View<int*>("reversed", nl.neighbors.extent(0));
  reversed.distance = View<double*>("reversed_distance", nl.distance.extent(0));
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offsets);
  auto nb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.neighbors);
  auto dist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.distance);
  auto rnb = Kokkos::create_mirror_view(reversed.neighbors);
  auto rdist = Kokkos::create_mirror_view(reversed.distance);
  bool index_order = true;
  for (int i = 0; i < ps.size(); ++i)
    for (int a = off(i), b = off(i + 1) - 1; a < off(i + 1); ++a, --b) {
      rnb(b) = nb(a);
      rdist(b) = dist(a);
      index_order = index_order && (a == off(i) || nb(a) > nb(a - 1));
    }
  Kokkos::deep_copy(reversed.neighbors, rnb);
  Kokkos::deep_copy(reversed.distance, rdist);
  test::check(index_order, what + ": every particle's list is in index order (the fill's path without a sort)");
  View<double*> rhs("rhs", ps.size());
  Kokkos::deep_copy(rhs, 1.0);
  const auto a_of = ops.laplacian_coefficient();
  const HostCsr in_order = to_host(PressurePoisson<D>::assemble(ps, nl, a_of, role, rhs).A);
  const HostCsr sorted = to_host(PressurePoisson<D>::assemble(ps, reversed, a_of, role, rhs).A);
  auto rows_sorted = [](const HostCsr& h) {
    for (int r = 0; r < h.n; ++r) {
      bool diagonal = false;
      for (size_t k = h.rp[r]; k < h.rp[r + 1]; ++k) {
        if (k > h.rp[r] && !(h.ci[k] > h.ci[k - 1])) return false;
        diagonal = diagonal || h.ci[k] == r;
      }
      if (!diagonal) return false;
    }
    return h.n > 0;
  };
  bool same = in_order.n == sorted.n && in_order.rp == sorted.rp && in_order.ci == sorted.ci;
  double worst_diag = 0.0;
  for (int r = 0; same && r < in_order.n; ++r)
    for (size_t k = in_order.rp[r]; k < in_order.rp[r + 1]; ++k)
      if (in_order.ci[k] == r)
        worst_diag = std::max(worst_diag, std::abs(in_order.v[k] - sorted.v[k]) / std::abs(in_order.v[k]));
      else
        same = same && in_order.v[k] == sorted.v[k];
  test::check(rows_sorted(in_order) && rows_sorted(sorted),
              what + ": rows sorted by column with their diagonal, from the list in order and from the reversed one (" +
                  std::to_string(in_order.n) + " rows)");
  test::check(same && worst_diag < 1e-13, what + ": the same matrix both ways (columns and off-diagonals exactly, "
                                                 "the diagonal to " + test::str(worst_diag) + ")");
}

/// The pattern's stamp and the solver's kept structure ("Keep Structure"). Assembled in one workspace, a
/// system with new values on the same pattern keeps the last one's stamp, one with a role changed gets a new one,
/// and so does one whose last columns or row offsets (tampered with in the workspace) differ. A solver that keeps
/// its structure gives, bit for bit, what a solver that builds everything anew gives, on each system in turn;
/// with Tpetra holding a copy of the values instead of the buffers, the kept solve would solve the old matrix.
template <int D>
void kept_structure() {
  const std::string what = std::to_string(D) + "D open tank, the structure kept";
  const SceneDescription s = small_tank<D>(false);
  ClassifiedScene<D> scene(s, false, LaplacianModel::HL);
  const ParticleSet<D>& ps = scene.ps;
  View<int*> role("role", ps.size());
  Kokkos::deep_copy(role, scene.role);
  View<double*> rhs("rhs", ps.size());
  Kokkos::deep_copy(rhs, 1.0);
  LaplacianCoefficient a = scene.ops.laplacian_coefficient();
  PressureWorkspace ws;
  const auto comm = Teuchos::DefaultComm<int>::getComm();
  Teuchos::ParameterList kept_list = cg_jacobi(1e-10), fresh_list = cg_jacobi(1e-10);
  fresh_list.set("Keep Structure", false);
  LinearSolver kept(comm, kept_list), fresh(comm, fresh_list);
  // Solves sys with both solvers from the same guess: whether the kept one kept its structure, and the two
  // solutions the same to the bit.
  auto solve_both = [&](PressureSystem& sys, bool& was_kept) {
    View<double*> guess("guess", sys.x.extent(0)), x_fresh("x_fresh", sys.x.extent(0));
    Kokkos::deep_copy(guess, sys.x);
    Kokkos::deep_copy(x_fresh, guess);
    const auto rf = fresh.solve(sys.A, sys.b, x_fresh);
    const auto rk = kept.solve(sys.A, sys.b, sys.x);
    was_kept = rk.structure_kept;
    auto hk = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sys.x);
    auto hf = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x_fresh);
    bool same = rk.iterations == rf.iterations && rk.converged && rf.converged && !rf.structure_kept;
    for (size_t r = 0; r < hk.extent(0); ++r) same = same && hk(r) == hf(r);
    return same;
  };
  bool was_kept = false;
  PressureSystem s0 = PressurePoisson<D>::assemble(ps, scene.nl, a, role, rhs, {}, 0, {}, &ws);
  const long long stamp0 = s0.A.pattern;
  test::check(stamp0 >= 0, what + ": a system assembled in a workspace is stamped");
  test::check(solve_both(s0, was_kept) && !was_kept, what + ": the first solve builds, as the fresh solver does");
  // New values on the same pattern: a(r) scaled, another source.
  a.scale *= 1.5;
  Kokkos::deep_copy(rhs, 2.0);
  PressureSystem s1 = PressurePoisson<D>::assemble(ps, scene.nl, a, role, rhs, {}, 0, {}, &ws);
  test::check(s1.A.pattern == stamp0, what + ": new values on the same pattern keep its stamp");
  test::check(solve_both(s1, was_kept) && was_kept,
              what + ": the kept structure solves the new values, to the bit what a fresh solver gives");
  // A role changed: the first unknown made Dirichlet.
  auto hrole = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), role);
  for (size_t i = 0; i < hrole.extent(0); ++i)
    if (hrole(i) == role_id(PressureRole::Unknown)) {
      hrole(i) = role_id(PressureRole::Dirichlet);
      break;
    }
  Kokkos::deep_copy(role, hrole);
  PressureSystem s2 = PressurePoisson<D>::assemble(ps, scene.nl, a, role, rhs, {}, 0, {}, &ws);
  test::check(s2.A.pattern > stamp0, what + ": a role changed gives a new stamp");
  test::check(solve_both(s2, was_kept) && !was_kept, what + ": and the solver builds anew, as the fresh one does");
  // The same pattern again, but the workspace's last columns (then its last row offsets) tampered with: the
  // comparison must see it.
  const long long stamp2 = s2.A.pattern;
  Kokkos::deep_copy(Kokkos::subview(s2.A.col_ind, 1), -7);  // row 0's first off-diagonal (its diagonal is first)
  PressureSystem s3 = PressurePoisson<D>::assemble(ps, scene.nl, a, role, rhs, {}, 0, {}, &ws);
  test::check(s3.A.pattern > stamp2, what + ": a column that differs from the last system's gives a new stamp");
  const long long stamp3 = s3.A.pattern;
  auto last_rows = ws.pattern_row_ptr.get(size_t(s3.A.num_rows()) + 1);
  Kokkos::deep_copy(Kokkos::subview(last_rows, 1), size_t(123456));
  PressureSystem s4 = PressurePoisson<D>::assemble(ps, scene.nl, a, role, rhs, {}, 0, {}, &ws);
  test::check(s4.A.pattern > stamp3, what + ": row offsets that differ from the last system's give a new stamp");
  PressureSystem s5 = PressurePoisson<D>::assemble(ps, scene.nl, a, role, rhs, {}, 0, {}, &ws);
  test::check(s5.A.pattern == s4.A.pattern, what + ": then the same again keeps it");
  test::check(solve_both(s5, was_kept) && !was_kept,
              what + ": the solver, which last saw the stamp before, builds anew and agrees with the fresh one");
  PressureSystem loose = PressurePoisson<D>::assemble(ps, scene.nl, a, role, rhs);
  test::check(loose.A.pattern == -1, what + ": a system assembled without a workspace is not stamped");
}

/// LinearSolver's CG (KeptConjugateGradient: Belos's CGIter, run with a kept iteration) against Belos's own
/// PseudoBlockCGSolMgr on the same system, operator (CrsOperator) and preconditioner (Ifpack2's Jacobi): the same
/// iterations, the same achieved tolerance and the same solution, to the bit, converged and stopped at the
/// iteration limit alike, on a fresh structure and on a kept one.
template <int D>
void kept_cg_is_belos_cg() {
  const std::string what = std::to_string(D) + "D open tank, CG";
  const SceneDescription s = small_tank<D>(false);
  ClassifiedScene<D> scene(s, false, LaplacianModel::HL);
  View<double*> rhs("rhs", scene.ps.size());
  Kokkos::deep_copy(rhs, 1.0);
  PressureWorkspace ws;
  PressureSystem sys = PressurePoisson<D>::assemble(scene.ps, scene.nl, scene.ops.laplacian_coefficient(), scene.role,
                                                    rhs, {}, 0, {}, &ws);
  const auto comm = Teuchos::DefaultComm<int>::getComm();
  for (const int limit : {3, 2000}) {
    Teuchos::ParameterList list = cg_jacobi(1e-10);
    list.sublist("Solver Parameters").set("Maximum Iterations", limit);
    LinearSolver solver(comm, list);
    // Belos's own: its solver manager on the same operator and preconditioner.
    const auto matrix = tpetra_matrix(comm, sys.A);
    const auto product = Teuchos::rcp(new CrsOperator(matrix));
    Ifpack2::Factory factory;
    auto prec = factory.create<RowMatrix>("RELAXATION", matrix);
    Teuchos::ParameterList jacobi;
    jacobi.set("relaxation: type", "Jacobi");
    prec->setParameters(jacobi);
    prec->initialize();
    prec->compute();
    auto B = Teuchos::rcp(new Vector(matrix->getRowMap(), false));
    auto X = Teuchos::rcp(new Vector(matrix->getRowMap(), false));
    for (int pass = 0; pass < 2; ++pass) {  // the second solve on the kept structure
      View<double*> x("x", sys.x.extent(0));
      Kokkos::deep_copy(x, 0.0);
      const auto ours = solver.solve(sys.A, sys.b, x);
      Kokkos::deep_copy(Kokkos::subview(B->getLocalViewDevice(Tpetra::Access::OverwriteAll), Kokkos::ALL(), 0), sys.b);
      X->putScalar(0.0);
      auto problem = Teuchos::rcp(new Belos::LinearProblem<Scalar, MultiVector, Operator>(product, X, B));
      problem->setLeftPrec(prec);
      problem->setProblem();
      auto params = Teuchos::rcp(new Teuchos::ParameterList);
      params->set("Convergence Tolerance", 1e-10);
      params->set("Maximum Iterations", limit);
      params->set("Implicit Residual Scaling", std::string("Norm of RHS"));
      auto manager = Belos::SolverFactory<Scalar, MultiVector, Operator>().create("CG", params);
      manager->setProblem(problem);
      const bool converged = manager->solve() == Belos::Converged;
      auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x);
      auto hX = Kokkos::subview(X->getLocalViewHost(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0);
      bool same = hx.extent(0) == hX.extent(0);
      for (size_t r = 0; same && r < hx.extent(0); ++r) same = hx(r) == hX(r);
      std::ostringstream os;
      os << what << ", limit " << limit << (pass ? ", the structure kept" : ", a new structure") << ": "
         << ours.iterations << " iterations (Belos's " << manager->getNumIters() << "), achieved "
         << ours.achieved_tolerance << " (" << manager->achievedTol() << "), converged " << ours.converged
         << " (" << converged << "), the solution the same to the bit";
      test::check(same && ours.iterations == manager->getNumIters() && ours.converged == converged &&
                      ours.achieved_tolerance == manager->achievedTol() && ours.structure_kept == (pass == 1) &&
                      converged == (limit > 3),
                  os.str());
    }
  }
}

int main(int argc, char** argv) {
  test::Session session(argc, argv);
  for (bool walls : {true, false})
    for (auto lap : {LaplacianModel::Standard, LaplacianModel::HL}) {
      tank<2>(false, lap, walls);
      tank<2>(true, lap, walls);
      tank<3>(false, lap, walls);
      tank<3>(true, lap, walls);
    }
  dirichlet_values<2>();
  dirichlet_values<3>();
  neighbor_count_rule<2>();
  neighbor_count_rule<3>();
  for (bool standard : {false, true}) {
    offset_coupling<2>(standard);
    offset_coupling<3>(standard);
  }
  fragmented_clusters<2>(0.72);
  fragmented_clusters<3>(0.9);
  for (bool closed : {false, true}) {
    crs_operator<2>(closed);
    crs_operator<3>(closed);
  }
  lattice_clusters();
  rows_in_column_order<2>();
  rows_in_column_order<3>();
  kept_structure<2>();
  kept_structure<3>();
  kept_cg_is_belos_cg<2>();
  kept_cg_is_belos_cg<3>();
  return session.result();
}
