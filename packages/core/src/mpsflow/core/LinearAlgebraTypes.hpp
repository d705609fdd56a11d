#pragma once
/// \file LinearAlgebraTypes.hpp
/// \brief Tpetra / Belos type aliases for the pressure Poisson equation.
#include <Tpetra_CrsMatrix.hpp>
#include <Tpetra_Map.hpp>
#include <Tpetra_MultiVector.hpp>
#include <Tpetra_Operator.hpp>
#include <Tpetra_Vector.hpp>
#include <vector>

#include "mpsflow/core/KokkosTypes.hpp"

namespace mpsflow {

using Scalar = double;
using LocalOrdinal = int;
using GlobalOrdinal = long long;
using Map = Tpetra::Map<LocalOrdinal, GlobalOrdinal, Node>;
using CrsMatrix = Tpetra::CrsMatrix<Scalar, LocalOrdinal, GlobalOrdinal, Node>;
using MultiVector = Tpetra::MultiVector<Scalar, LocalOrdinal, GlobalOrdinal, Node>;
using Vector = Tpetra::Vector<Scalar, LocalOrdinal, GlobalOrdinal, Node>;
using Operator = Tpetra::Operator<Scalar, LocalOrdinal, GlobalOrdinal, Node>;
using RowMatrix = Tpetra::RowMatrix<Scalar, LocalOrdinal, GlobalOrdinal, Node>;

/// A local CSR matrix on the particle device: the form every assembly kernel produces.
struct DeviceCsr {
  View<size_t*> row_ptr;
  View<LocalOrdinal*> col_ind;
  View<Scalar*> values;
  /// Several ranks: the global id of every local column, this rank's rows first (contiguous, in rank
  /// order), then the ghost unknowns. Empty on one rank, where columns are the rows.
  std::vector<GlobalOrdinal> column_gids;
  /// The sparsity pattern's stamp: two matrices in the same buffers (row_ptr, col_ind) with the same stamp of 0
  /// or more have the same pattern, so a solver may keep what it built on the first (PressurePoisson::assemble
  /// stamps its systems; LinearSolver's "Keep Structure"). -1: unknown, never kept.
  long long pattern = -1;
  LocalOrdinal num_rows() const { return row_ptr.extent(0) == 0 ? 0 : LocalOrdinal(row_ptr.extent(0) - 1); }
};

}  // namespace mpsflow
