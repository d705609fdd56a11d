#pragma once
/// CrsOperator against Tpetra's own apply on one matrix (one rank or several): y = A x, y = alpha A x + beta y,
/// beta = 0 over a y of NaNs (not read), two vectors at once (Tpetra's apply itself, to the bit), and the
/// closing residual check residual_squares against Tpetra's b - A x. Differences
/// are measured against each row's scale sum_j |a_ij x_j| (the rounding of the four partial sums is a few ulps of
/// it); a partial sum dropped, an entry counted twice or a ghost value not imported is O(1) of it.
#include <Teuchos_Comm.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "TestSupport.hpp"
#include "mpsflow/pressure/CrsOperator.hpp"

namespace mpsflow::test {

inline void check_crs_operator(const Teuchos::RCP<const Teuchos::Comm<int>>& comm, const DeviceCsr& A,
                               const std::string& what) {
  const auto matrix = tpetra_matrix(comm, A);
  const CrsOperator op(matrix);
  const auto map = matrix->getDomainMap();
  MultiVector X(map, 2), Z(map, 1), Y_ref(map, 1), Y(map, 1), abs_row(map, 1);
  std::mt19937 rng(11 + comm->getRank());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  {
    auto hx = X.getLocalViewHost(Tpetra::Access::OverwriteAll);
    auto hz = Z.getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (size_t r = 0; r < hx.extent(0); ++r) {
      hx(r, 0) = u(rng);
      hx(r, 1) = u(rng);
      hz(r, 0) = u(rng);
    }
  }
  const auto x0 = X.getVector(0);
  // each row's scale: |A| |x|, by Tpetra's apply on a copy of the matrix with |a_ij| and on |x|
  DeviceCsr absA{A.row_ptr, A.col_ind, View<double*>("abs_values", A.values.extent(0)), A.column_gids};
  const auto v = A.values;
  auto av = absA.values;
  Kokkos::parallel_for("abs", RangePolicy(0, v.extent(0)), KOKKOS_LAMBDA(const int e) { av(e) = Kokkos::Experimental::fabs(v(e)); });
  MultiVector absx(map, 1);
  absx.abs(*x0);
  tpetra_matrix(comm, absA)->apply(absx, abs_row);
  auto worst = [&](const MultiVector& a, const MultiVector& b) {
    auto ha = a.getLocalViewHost(Tpetra::Access::ReadOnly);
    auto hb = b.getLocalViewHost(Tpetra::Access::ReadOnly);
    auto hs = abs_row.getLocalViewHost(Tpetra::Access::ReadOnly);
    double w = 0.0;
    for (size_t r = 0; r < ha.extent(0); ++r) {
      const double d = std::abs(ha(r, 0) - hb(r, 0));
      w = std::max(w, std::isfinite(d) ? d / std::max(hs(r, 0), 1e-300) : std::numeric_limits<double>::infinity());
    }
    double all = 0.0;
    Teuchos::reduceAll(*comm, Teuchos::REDUCE_MAX, w, Teuchos::outArg(all));
    return all;
  };
  const double eps = std::numeric_limits<double>::epsilon();
  matrix->apply(*x0, Y_ref);
  op.apply(*x0, Y);
  const double plain = worst(Y, Y_ref);
  check_all_ranks(plain <= 8 * eps, what + "CrsOperator's y = A x is Tpetra's to " + str(plain) + " of each row's |A| |x| (<= 8 eps)");

  Y_ref.assign(Z);
  Y.assign(Z);
  matrix->apply(*x0, Y_ref, Teuchos::NO_TRANS, 2.5, -0.5);
  op.apply(*x0, Y, Teuchos::NO_TRANS, 2.5, -0.5);
  const double scaled = worst(Y, Y_ref) / 2.5;
  check_all_ranks(scaled <= 16 * eps, what + "y = 2.5 A x - 0.5 y the same to " + str(scaled) + " (<= 16 eps)");

  Y.putScalar(std::numeric_limits<double>::quiet_NaN());
  op.apply(*x0, Y);
  matrix->apply(*x0, Y_ref);
  const double over_nan = worst(Y, Y_ref);
  check_all_ranks(over_nan <= 8 * eps, what + "beta = 0 does not read y (a y of NaNs: " + str(over_nan) + ")");

  MultiVector Y2(map, 2), Y2_ref(map, 2);
  op.apply(X, Y2);
  matrix->apply(X, Y2_ref);
  Y2.update(-1.0, Y2_ref, 1.0);
  Teuchos::Array<double> n2(2);
  Y2.normInf(n2());
  check_all_ranks(n2[0] == 0.0 && n2[1] == 0.0, what + "two vectors at once: Tpetra's apply, to the bit");

  // The closing residual check: against Tpetra's b - A x and its norms, for a b unrelated to x, and for
  // b = A x + 1e-6 z (a converged solve's small residual, where a missing row or ghost would dominate it). The
  // residual's norm may differ by the two products' rounding, each row within 8 eps of its |A| |x| (above), and
  // by the update's: 24 eps ||(|A| |x|)||, plus 1e-12 of the norm.
  const double rounding = 24 * eps * abs_row.getVector(0)->norm2();
  auto check_residual = [&](const MultiVector& B, const double r_ref, const std::string& label) {
    double rr = -1.0, bb = -1.0;
    op.residual_squares(*x0, B, rr, bb);
    const double bb_ref = std::pow(B.getVector(0)->norm2(), 2);
    const double dr = std::abs(std::sqrt(rr) - r_ref), allowed = rounding + 1e-12 * r_ref;
    const double dbb = std::abs(bb - bb_ref) / bb_ref;
    check_all_ranks(dr <= allowed && dbb <= 1e-13,
                    what + "residual_squares, " + label + ": ||b - A x|| " + str(std::sqrt(rr)) + " against " +
                        str(r_ref) + " (off by " + str(dr) + ", rounding allows " + str(allowed) +
                        "), ||b||^2 to " + str(dbb) + " (<= 1e-13)");
  };
  MultiVector R(map, 1);
  matrix->apply(*x0, R);
  R.update(1.0, Z, -1.0);
  check_residual(Z, R.getVector(0)->norm2(), "b unrelated to x");
  MultiVector B(map, 1);
  matrix->apply(*x0, B);
  B.update(1e-6, Z, 1.0);
  check_residual(B, 1e-6 * Z.getVector(0)->norm2(), "b = A x + 1e-6 z");
}

}  // namespace mpsflow::test
