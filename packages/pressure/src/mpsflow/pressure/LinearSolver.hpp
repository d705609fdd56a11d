#pragma once
/// \file LinearSolver.hpp
/// \brief Solves A x = b for a local CSR matrix with Belos and an Ifpack2 or MueLu preconditioner, both named
/// and tuned in a Teuchos ParameterList ("Linear Solver" sublist or a separate solver XML).
///
/// Lifecycle: the Belos solver is created once from Belos::SolverFactory; a solve on a new sparsity pattern wraps
/// the device CSR in a fill-complete Tpetra::CrsMatrix, creates the preconditioner from Ifpack2::Factory for the
/// graph (initialize) and values (compute) or MueLu's hierarchy for the matrix (MueLu::CreateTpetraPreconditioner),
/// and solves from the initial guess in x (warm start). While the pattern stays the same (DeviceCsr::pattern,
/// "Keep Structure") the matrix, vectors, linear problem, Ifpack2's initialize() and, for CG, Belos's iteration
/// serve again: only compute() (or MueLu's update, where its list names a "reuse: type") and the solve run. With
/// "Preconditioner Reuse" K > 1 a preconditioner built on a copy of one solve's matrix serves the next K - 1
/// solves through the global ids of their rows (doc/performance.md, "A hierarchy that serves several steps").
#include <BelosTypes.hpp>
#include <Teuchos_Comm.hpp>
#include <Teuchos_ParameterList.hpp>
#include <Teuchos_RCP.hpp>
#include <string>

#include "mpsflow/core/LinearAlgebraTypes.hpp"

namespace mpsflow {

class LinearSolver {
 public:
  struct Result {
    bool converged = false;
    int iterations = 0;
    double achieved_tolerance = 0.0;  ///< Belos' own measure
    double relative_residual = 0.0;   ///< ||b - A x|| / ||b||, computed after the solve
    double matrix_seconds = 0.0;      ///< Tpetra matrix construction
    double preconditioner_seconds = 0.0;
    double solve_seconds = 0.0;
    bool preconditioner_reused = false;  ///< this solve used a preconditioner built (MueLu: in part) at an earlier one
    bool structure_kept = false;  ///< the last solve's matrix, vectors and preconditioner graph served (Keep Structure)
    std::string message;  ///< why the solve failed, when Belos said more than "not converged"
  };

  /// list is validated here (defaults set in place); the tolerance and iteration limit are checked, and a
  /// small system is solved so that Belos and Ifpack2 refuse a wrong entry of their sublists now, in one line
  /// (std::invalid_argument), rather than at the run's first step.
  LinearSolver(Teuchos::RCP<const Teuchos::Comm<int>> comm, Teuchos::ParameterList& list);
  ~LinearSolver();

  static Teuchos::RCP<const Teuchos::ParameterList> getValidParameters();

  /// Solve; x holds the initial guess on entry and the solution on return. `row_ids` (optional): a global
  /// id of what each local row stands for (the particle's), which lets a preconditioner built at an earlier
  /// solve serve this one ("Preconditioner Reuse"); without them every solve builds its own.
  Result solve(const DeviceCsr& A, const View<double*>& b, View<double*> x,
               const View<long long*>& row_ids = View<long long*>());

  /// The next solve builds its own preconditioner (a run restarted from a checkpoint has none kept: the run
  /// that wrote it forgets its own, so that from there the two build and reuse at the same steps).
  void forget_preconditioner();
  /// Whether solve() can use row ids (Preconditioner Reuse > 1 and a preconditioner): without, none are needed.
  bool wants_row_ids() const;
  bool stop_on_failure() const { return stop_on_failure_; }
  std::string description() const;  ///< e.g. "CG + RELAXATION(Jacobi), tol 1e-08"

 private:
  void check_settings();
  bool structure_unchanged(const DeviceCsr& A) const;
  void build_structure(const DeviceCsr& A);
  Belos::ReturnType run_solver(int& iterations, double& achieved, std::string& message);
  Teuchos::RCP<Operator> build_preconditioner(const Teuchos::RCP<CrsMatrix>& matrix) const;
  Teuchos::RCP<Operator> remapped_preconditioner(const Teuchos::RCP<CrsMatrix>& matrix,
                                                 const View<long long*>& row_ids) const;
  void keep_preconditioner(const DeviceCsr& A, const View<long long*>& row_ids);
  struct Impl;
  Teuchos::RCP<Impl> impl_;
  bool stop_on_failure_ = true;
};

}  // namespace mpsflow
