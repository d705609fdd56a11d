/// End-to-end check of the toolchain on the Kokkos OpenMP backend: a 3D 7-point Poisson matrix filled by
/// Kokkos kernels (count, scan, fill) into a local CSR, wrapped as a Tpetra::CrsMatrix and solved by the
/// Belos solver and Ifpack2 preconditioner that a solver XML names; the solution is checked against the
/// manufactured one and written to HDF5 and read back.
/// Catches: a Trilinos without OpenMP, a broken CSR-to-Tpetra path, solver XML not reaching Belos/Ifpack2,
/// and HDF5 round-trip errors.
#include <Teuchos_DefaultComm.hpp>
#include <Teuchos_XMLParameterListHelpers.hpp>
#include <cmath>

#include "TestSupport.hpp"
#include "mpsflow/io/Hdf5.hpp"
#include "mpsflow/pressure/LinearSolver.hpp"

using namespace mpsflow;

int main(int argc, char** argv) {
  test::Session session(argc, argv);
  if (argc < 2) {
    std::cerr << "usage: test_toolchain_poisson SOLVER.xml\n";
    return 2;
  }
  {
    const int N = 40;  // interior points per axis: 64,000 unknowns
    const int n = N * N * N;
    const double h = 1.0 / (N + 1);
    const double pi = 3.14159265358979323846;

    // count, scan, fill on device
    View<size_t*> row_ptr("row_ptr", n + 1);
    Kokkos::parallel_for("test::poisson::count", RangePolicy(0, n), KOKKOS_LAMBDA(const int r) {
      const int i = r % N, j = (r / N) % N, k = r / (N * N);
      row_ptr(r) = 1 + (i > 0) + (i < N - 1) + (j > 0) + (j < N - 1) + (k > 0) + (k < N - 1);
    });
    Kokkos::parallel_scan("test::poisson::scan", RangePolicy(0, n + 1),
                          KOKKOS_LAMBDA(const int r, size_t& acc, const bool final) {
                            const size_t c = r < n ? row_ptr(r) : 0;
                            if (final) row_ptr(r) = acc;
                            acc += c;
                          });
    size_t nnz = 0;
    Kokkos::deep_copy(nnz, Kokkos::subview(row_ptr, n));
    View<int*> col("col", nnz);
    View<double*> val("val", nnz);
    View<double*> u_exact("u_exact", n), b("b", n), x("x", n);
    Kokkos::parallel_for("test::poisson::fill", RangePolicy(0, n), KOKKOS_LAMBDA(const int r) {
      const int i = r % N, j = (r / N) % N, k = r / (N * N);
      size_t p = row_ptr(r);
      auto put = [&](int c, double v) { col(p) = c; val(p) = v; ++p; };
      // columns in increasing order
      if (k > 0) put(r - N * N, -1.0 / (h * h));
      if (j > 0) put(r - N, -1.0 / (h * h));
      if (i > 0) put(r - 1, -1.0 / (h * h));
      put(r, 6.0 / (h * h));
      if (i < N - 1) put(r + 1, -1.0 / (h * h));
      if (j < N - 1) put(r + N, -1.0 / (h * h));
      if (k < N - 1) put(r + N * N, -1.0 / (h * h));
      // Not an eigenvector of the discrete Laplacian (a single sine product would be, and CG would finish
      // in one iteration): a product of sines plus a smooth non-separable part.
      const double x = (i + 1) * h, y = (j + 1) * h, z = (k + 1) * h;
      u_exact(r) = Kokkos::Experimental::sin(pi * x) * Kokkos::Experimental::sin(2 * pi * y) *
                       Kokkos::Experimental::sin(3 * pi * z) +
                   Kokkos::Experimental::exp(x * y) * z * (1.0 - z);
    });
    // manufactured right-hand side b = A u_exact
    Kokkos::parallel_for("test::poisson::rhs", RangePolicy(0, n), KOKKOS_LAMBDA(const int r) {
      double s = 0.0;
      for (size_t p = row_ptr(r); p < row_ptr(r + 1); ++p) s += val(p) * u_exact(col(p));
      b(r) = s;
    });

    auto file_params = Teuchos::getParametersFromXmlFile(argv[1]);
    Teuchos::ParameterList& list = file_params->sublist("Linear Solver");
    list.sublist("Solver Parameters").set("Convergence Tolerance", 1e-10);
    LinearSolver solver(Teuchos::DefaultComm<int>::getComm(), list);
    std::cout << "solver from " << argv[1] << ": " << solver.description() << "\n";
    const LinearSolver::Result res = solver.solve(DeviceCsr{row_ptr, col, val, {}}, b, x);
    std::cout << "  " << res.iterations << " iterations, relative residual " << res.relative_residual
              << ", solve " << res.solve_seconds << " s, preconditioner " << res.preconditioner_seconds << " s\n";
    test::check(res.converged, "Belos reports convergence");
    test::check(res.iterations > 5, "the solve takes real iterations (" + std::to_string(res.iterations) + ")");
    test::check(res.relative_residual < 1e-9, "true relative residual below 1e-9: " + test::str(res.relative_residual));

    double err2 = 0.0, ref2 = 0.0;
    Kokkos::parallel_reduce("test::poisson::error", RangePolicy(0, n),
                            KOKKOS_LAMBDA(const int r, double& e, double& f) {
                              e += (x(r) - u_exact(r)) * (x(r) - u_exact(r));
                              f += u_exact(r) * u_exact(r);
                            },
                            err2, ref2);
    const double rel = std::sqrt(err2 / ref2);
    test::check(rel < 1e-7, "solution matches the manufactured one: relative error " + test::str(rel));

    // HDF5 round trip of the solution field
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x);
    io::Dataset d{"pressure", size_t(n), 1};
    d.doubles.assign(hx.data(), hx.data() + n);
    const std::string path = "toolchain_poisson.h5";
    io::write_hdf5(path, {d}, 1.5, 7);
    size_t rows = 0, cols = 0;
    const auto back = io::read_hdf5_doubles(path, "pressure", &rows, &cols);
    bool same = rows == size_t(n) && cols == 1;
    for (int r = 0; same && r < n; ++r) same = back[r] == hx(r);
    test::check(same, "HDF5 write and read back give the same field (" + std::to_string(rows) + " values)");
  }
  return session.result();
}
