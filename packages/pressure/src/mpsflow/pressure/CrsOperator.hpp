#pragma once
/// \file CrsOperator.hpp
/// \brief The PPE matrix as the operator that CG multiplies by (y = A x), and the Tpetra matrix over a device CSR.
///
/// KokkosKernels' host SpMV (Tpetra's CrsMatrix::apply) sums each row's products one after the other: one
/// chain of dependent additions a row, whose latency, not the matrix's bytes, sets its speed on this machine.
/// CrsOperator sums each row in four interleaved partial sums (entries e = 0, 1, 2, 3 mod 4 of the row, then
/// (s0 + s1) + (s2 + s3)): the same products, another rounding of their sum (a relative 1e-16 per row), four
/// independent chains. Measured in the step (doc/performance.md, "CG's product with the PPE matrix"). The
/// preconditioner keeps Tpetra's apply; the solve's closing residual check is residual_squares, one pass.
#include <Teuchos_Comm.hpp>
#include <Teuchos_CommHelpers.hpp>
#include <Teuchos_RCP.hpp>

#include "mpsflow/core/LinearAlgebraTypes.hpp"

namespace mpsflow {

/// The fill-complete Tpetra matrix over a device CSR (its views, not a copy). One rank: rows and columns are
/// 0..n-1. Several: rows are contiguous global ids in rank order (the assembly's offsets), columns the rows then
/// the ghost unknowns (DeviceCsr::column_gids); the constructor builds the Import that brings ghost values in.
Teuchos::RCP<CrsMatrix> tpetra_matrix(const Teuchos::RCP<const Teuchos::Comm<int>>& comm, const DeviceCsr& A);

/// y = alpha A x + beta y on one vector, untransposed, row by row in four partial sums a row, the ghost columns
/// brought in through the matrix's own Import first (several ranks). Anything else (several vectors, a
/// transpose) goes to Tpetra's apply.
class CrsOperator : public Operator {
 public:
  explicit CrsOperator(Teuchos::RCP<const CrsMatrix> matrix) : matrix_(std::move(matrix)) {
    const auto local = matrix_->getLocalMatrixDevice();
    row_ptr_ = local.graph.row_map;
    col_ = local.graph.entries;
    values_ = local.values;
  }
  Teuchos::RCP<const Map> getDomainMap() const override { return matrix_->getDomainMap(); }
  Teuchos::RCP<const Map> getRangeMap() const override { return matrix_->getRangeMap(); }
  bool hasTransposeApply() const override { return true; }

  void apply(const MultiVector& X, MultiVector& Y, Teuchos::ETransp mode = Teuchos::NO_TRANS, Scalar alpha = 1.0,
             Scalar beta = 0.0) const override {
    if (mode != Teuchos::NO_TRANS || X.getNumVectors() != 1 || Y.getNumVectors() != 1) {
      matrix_->apply(X, Y, mode, alpha, beta);
      return;
    }
    const auto x = Kokkos::subview(on_columns(X).getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0);
    const auto y = Kokkos::subview(Y.getLocalViewDevice(Tpetra::Access::ReadWrite), Kokkos::ALL(), 0);
    const Rows rows{row_ptr_, col_, values_};
    Kokkos::parallel_for("mpsflow::CrsOperator::apply", RangePolicy(0, rows.count()), KOKKOS_LAMBDA(const int r) {
      const double sum = rows.product(r, x);
      y(r) = beta == 0.0 ? alpha * sum : beta * y(r) + alpha * sum;  // beta = 0: y not read
    });
  }

  /// The closing check of a solve in one pass over the rows and no residual vector: rr = ||b - A x||^2 and
  /// bb = ||b||^2 over all ranks, A x summed as apply() sums it.
  void residual_squares(const MultiVector& X, const MultiVector& B, double& rr, double& bb) const {
    const auto x = Kokkos::subview(on_columns(X).getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0);
    const auto b = Kokkos::subview(B.getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0);
    double local[2] = {0.0, 0.0};
    Kokkos::parallel_reduce("mpsflow::CrsOperator::residual_squares", RangePolicy(0, Rows{row_ptr_, col_, values_}.count()),
                            ResidualSquares<decltype(x), decltype(b)>{{row_ptr_, col_, values_}, x, b}, local);
    double global[2] = {local[0], local[1]};
    Teuchos::reduceAll(*matrix_->getComm(), Teuchos::REDUCE_SUM, 2, local, global);
    rr = global[0];
    bb = global[1];
  }

 private:
  using RowPtr = CrsMatrix::local_matrix_device_type::row_map_type;
  using Columns = CrsMatrix::local_matrix_device_type::index_type;
  using Values = CrsMatrix::local_matrix_device_type::values_type;

  /// The local rows, and one row's product with x in four interleaved partial sums.
  struct Rows {
    RowPtr row_ptr;
    Columns col;
    Values val;
    int count() const { return row_ptr.extent(0) > 1 ? int(row_ptr.extent(0)) - 1 : 0; }
    template <class X>
    KOKKOS_INLINE_FUNCTION double product(const int r, const X& x) const {
      double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
      size_t e = row_ptr(r);
      const size_t end = row_ptr(r + 1);
      for (; e + 4 <= end; e += 4) {
        s0 += val(e) * x(col(e));
        s1 += val(e + 1) * x(col(e + 1));
        s2 += val(e + 2) * x(col(e + 2));
        s3 += val(e + 3) * x(col(e + 3));
      }
      for (; e < end; ++e) s0 += val(e) * x(col(e));
      return (s0 + s1) + (s2 + s3);
    }
  };

  /// The two sums of residual_squares as one array reduction.
  template <class X, class B>
  struct ResidualSquares {
    using value_type = double[];
    Rows rows;
    X x;
    B b;
    unsigned value_count = 2;
    KOKKOS_INLINE_FUNCTION void operator()(const int r, value_type sums) const {
      const double res = b(r) - rows.product(r, x);
      sums[0] += res * res;
      sums[1] += b(r) * b(r);
    }
    KOKKOS_INLINE_FUNCTION void init(value_type sums) const { sums[0] = sums[1] = 0.0; }
    KOKKOS_INLINE_FUNCTION void join(volatile value_type a, const volatile value_type c) const {
      a[0] += c[0];
      a[1] += c[1];
    }
  };

  /// X itself on one rank; on several, X on the column map (the rows, then the ghosts) through the Import.
  const MultiVector& on_columns(const MultiVector& X) const {
    const auto importer = matrix_->getGraph()->getImporter();
    if (importer.is_null()) return X;
    if (x_col_.is_null()) x_col_ = Teuchos::rcp(new MultiVector(matrix_->getColMap(), 1, false));
    x_col_->doImport(X, *importer, Tpetra::INSERT);
    return *x_col_;
  }

  Teuchos::RCP<const CrsMatrix> matrix_;
  RowPtr row_ptr_;
  Columns col_;
  Values values_;
  mutable Teuchos::RCP<MultiVector> x_col_;  ///< several ranks: x on the column map (the rows, then the ghosts)
};

}  // namespace mpsflow
