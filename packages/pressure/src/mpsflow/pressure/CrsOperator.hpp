#pragma once
/// \file CrsOperator.hpp
/// \brief The PPE matrix as the operator that CG multiplies by (y = A x), and the Tpetra matrix over a device CSR.
///
/// KokkosKernels' host SpMV (Tpetra's CrsMatrix::apply) sums each row's products one after the other: one
/// chain of dependent additions a row, whose latency, not the matrix's bytes, sets its speed on this machine.
/// CrsOperator sums each row in four interleaved partial sums (entries e = 0, 1, 2, 3 mod 4 of the row, then
/// (s0 + s2) + (s1 + s3), plus the row's last entries in a fifth sum): the same products, another rounding of
/// their sum (a relative 1e-16 per row), four independent chains, which the compiler keeps as vector lanes
/// (row_products, by chunks of rows; with AVX2 where the CPU has it, the same arithmetic to the bit). Measured
/// in the step (doc/performance.md, "CG's product with the PPE matrix"). The preconditioner keeps Tpetra's
/// apply; the solve's closing residual check is residual_squares, one pass.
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
    const Rows rows = local_rows();
    Kokkos::parallel_for("mpsflow::CrsOperator::apply", RangePolicy(0, rows.chunks()), KOKKOS_LAMBDA(const int k) {
      double sum[Rows::chunk];
      const int begin = k * Rows::chunk, end = rows.chunk_end(k);
      rows.products(begin, end, x.data(), sum);
      for (int r = begin; r < end; ++r)
        y(r) = beta == 0.0 ? alpha * sum[r - begin] : beta * y(r) + alpha * sum[r - begin];  // beta = 0: y not read
    });
  }

  /// The closing check of a solve in one pass over the rows and no residual vector: rr = ||b - A x||^2 and
  /// bb = ||b||^2 over all ranks, A x summed as apply() sums it.
  void residual_squares(const MultiVector& X, const MultiVector& B, double& rr, double& bb) const {
    const auto x = Kokkos::subview(on_columns(X).getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0);
    const auto b = Kokkos::subview(B.getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0);
    const Rows rows = local_rows();
    double local[2] = {0.0, 0.0}, global[2];
    Kokkos::parallel_reduce("mpsflow::CrsOperator::residual_squares", RangePolicy(0, rows.chunks()),
                            ResidualSquares<decltype(x), decltype(b)>{rows, x, b}, local);
    Teuchos::reduceAll(*matrix_->getComm(), Teuchos::REDUCE_SUM, 2, local, global);
    rr = global[0];
    bb = global[1];
  }

 private:
  using RowPtr = CrsMatrix::local_matrix_device_type::row_map_type;
  using Columns = CrsMatrix::local_matrix_device_type::index_type;
  using Values = CrsMatrix::local_matrix_device_type::values_type;

  /// The local rows, and their products with x by chunks of rows.
  struct Rows {
    static constexpr int chunk = 64;
    RowPtr row_ptr;
    Columns col;
    Values val;
    KOKKOS_INLINE_FUNCTION int count() const { return row_ptr.extent(0) > 1 ? int(row_ptr.extent(0)) - 1 : 0; }
    int chunks() const { return (count() + chunk - 1) / chunk; }
    KOKKOS_INLINE_FUNCTION int chunk_end(const int k) const {
      const int end = (k + 1) * chunk;
      return end < count() ? end : count();
    }
    KOKKOS_INLINE_FUNCTION void products(const int begin, const int end, const double* x, double* out) const {
      row_products(row_ptr.data(), col.data(), val.data(), x, begin, end, out);
    }
  };

  /// out[r - begin] = (A x)_r for the rows [begin, end): each row in four partial sums of every fourth entry,
  /// summed in pairs ((s0 + s2) + (s1 + s3)), the last entries in a fifth. A function of its own on raw
  /// pointers, not inlined into the kernel: there GCC keeps the four sums in vector registers (two pairs with
  /// SSE2, one register of four in the AVX2 clone: the same multiplies and adds, lane by lane, so both give
  /// the same bits; AVX2 has no fused multiply-add), which it does not do inside the Kokkos functor (measured,
  /// doc/performance.md, "CG's product with the PPE matrix").
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  __attribute__((noinline, target_clones("avx2", "default")))
#elif defined(__GNUC__)
  __attribute__((noinline))
#endif
  KOKKOS_FUNCTION static void row_products(const size_t* __restrict row_ptr, const int* __restrict c,
                                           const double* __restrict v, const double* __restrict x, const int begin,
                                           const int end, double* __restrict out) {
    for (int r = begin; r < end; ++r) {
      double s[4] = {0.0, 0.0, 0.0, 0.0};
      size_t e = row_ptr[r];
      const size_t last = row_ptr[r + 1];
      for (; e + 4 <= last; e += 4)
        for (int j = 0; j < 4; ++j) s[j] += v[e + j] * x[c[e + j]];
      double tail = 0.0;
      for (; e < last; ++e) tail += v[e] * x[c[e]];
      // (s0 + s2) + (s1 + s3) as a loop over halves: written as one expression, GCC 12 keeps the sums scalar
      for (int half = 2; half >= 1; half /= 2)
        for (int j = 0; j < half; ++j) s[j] += s[j + half];
      out[r - begin] = s[0] + tail;
    }
  }

  /// The two sums of residual_squares as one array reduction.
  template <class X, class B>
  struct ResidualSquares {
    using value_type = double[];
    Rows rows;
    X x;
    B b;
    unsigned value_count = 2;
    KOKKOS_INLINE_FUNCTION void operator()(const int k, value_type sums) const {
      double ax[Rows::chunk];
      const int begin = k * Rows::chunk, end = rows.chunk_end(k);
      rows.products(begin, end, x.data(), ax);
      for (int r = begin; r < end; ++r) {
        const double res = b(r) - ax[r - begin];
        sums[0] += res * res;
        sums[1] += b(r) * b(r);
      }
    }
    KOKKOS_INLINE_FUNCTION void init(value_type sums) const { sums[0] = sums[1] = 0.0; }
    KOKKOS_INLINE_FUNCTION void join(volatile value_type a, const volatile value_type c) const {
      a[0] += c[0];
      a[1] += c[1];
    }
  };

  Rows local_rows() const { return Rows{row_ptr_, col_, values_}; }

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
