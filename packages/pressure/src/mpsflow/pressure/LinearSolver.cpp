#include "mpsflow/pressure/LinearSolver.hpp"

#include "mpsflow/pressure/CrsOperator.hpp"

#include <BelosCGIter.hpp>
#include <BelosLinearProblem.hpp>
#include <BelosOutputManager.hpp>
#include <BelosPseudoBlockCGSolMgr.hpp>
#include <BelosStatusTestCombo.hpp>
#include <BelosStatusTestMaxIters.hpp>
#include <BelosStatusTestOutputFactory.hpp>
#include <BelosSolverFactory.hpp>
#include <BelosSolverFactory_Tpetra.hpp>
#include <BelosTpetraAdapter.hpp>
#include <Ifpack2_Factory.hpp>
#include <Kokkos_Timer.hpp>
#include <MueLu_CreateTpetraPreconditioner.hpp>
#include <Teuchos_CommHelpers.hpp>
#include <Teuchos_StandardParameterEntryValidators.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace mpsflow {

using Teuchos::ParameterList;
using Teuchos::RCP;
using Teuchos::rcp;

namespace {
/// Belos's linear problem whose "current" system, for one right-hand side, is X and B themselves: Belos's
/// takes a view of each (two MultiVectors, each a DualView allocation) at every solve.
class OneVectorProblem : public Belos::LinearProblem<Scalar, MultiVector, Operator> {
 public:
  OneVectorProblem(const RCP<const Operator>& A, const RCP<MultiVector>& X, const RCP<const MultiVector>& B)
      : Belos::LinearProblem<Scalar, MultiVector, Operator>(A, X, B) {}
  void setLSIndex(const std::vector<int>& index) override {
    if (index.size() != 1 || index[0] != 0 || X_->getNumVectors() != 1 || B_->getNumVectors() != 1) {
      Belos::LinearProblem<Scalar, MultiVector, Operator>::setLSIndex(index);
      return;
    }
    rhsIndex_ = index;  // what the base class does for {0} of one column, without the views
    blocksize_ = num2Solve_ = 1;
    curX_ = X_;
    curB_ = B_;
    ++lsNum_;
  }
};

/// Belos's CG iteration for one right-hand side (CGIter), run as PseudoBlockCGSolMgr::solve runs it - the same
/// status tests in the same order (at most Maximum Iterations, or the solver manager's own residual test), so
/// the same iterates to the bit - but kept with the structure: the solver manager builds a new iteration, and so
/// allocates its four work vectors, at every solve; this one allocates them once per structure.
class KeptConjugateGradient {
 public:
  /// `p`: the manager's parameters (parameters(manager)).
  KeptConjugateGradient(const RCP<OneVectorProblem>& problem, Belos::PseudoBlockCGSolMgr<Scalar, MultiVector, Operator>& manager,
                        const RCP<const ParameterList>& p)
      : problem_(problem) {
    conv_ = manager.getResidualStatusTest();  // tolerance, scaling and quorum as the manager set them
    max_iters_ = rcp(new Belos::StatusTestMaxIters<Scalar, MultiVector, Operator>(p->get<int>("Maximum Iterations")));
    using Combo = Belos::StatusTestCombo<Scalar, MultiVector, Operator>;
    combo_ = rcp(new Combo(Combo::OR, max_iters_, conv_));
    printer_ = rcp(new Belos::OutputManager<Scalar>(p->get<int>("Verbosity"), p->get<RCP<std::ostream>>("Output Stream")));
    Belos::StatusTestOutputFactory<Scalar, MultiVector, Operator> factory(p->get<int>("Output Style"));
    output_ = factory.create(printer_, combo_, p->get<int>("Output Frequency"), Belos::Passed + Belos::Failed + Belos::Undefined);
    ParameterList iteration;
    iteration.set("Assert Positive Definiteness", p->get<bool>("Assert Positive Definiteness"));
    iteration.set("Fold Convergence Detection Into Allreduce", p->get<bool>("Fold Convergence Detection Into Allreduce"));
    iter_ = rcp(new Belos::CGIter<Scalar, MultiVector, Operator>(problem_, printer_, output_, conv_, iteration));
  }

  int iterations() const { return iter_->getNumIters(); }

  /// The manager's parameters, its defaults where none was given.
  static RCP<const ParameterList> parameters(const Belos::SolverManager<Scalar, MultiVector, Operator>& manager) {
    auto p = rcp(new ParameterList(*manager.getValidParameters()));
    p->setParameters(*manager.getCurrentParameters());
    return p;
  }

  /// Whether the manager's solve is this one's: PseudoBlockCGSolMgr (Belos's "CG"), no condition estimate.
  static bool serves(const Belos::SolverManager<Scalar, MultiVector, Operator>& manager, const ParameterList& p) {
    return dynamic_cast<const Belos::PseudoBlockCGSolMgr<Scalar, MultiVector, Operator>*>(&manager) &&
           !p.get<bool>("Estimate Condition Number");
  }

  /// The solve of the problem as set (LinearProblem::setProblem): throws where CG breaks down, as Belos does.
  Belos::ReturnType solve(int& iterations, double& achieved) {
    problem_->setLSIndex(index_);
    output_->reset();
    iter_->resetNumIters();
    output_->resetNumCalls();
    Belos::CGIterationState<Scalar, MultiVector> state;
    state.R = Teuchos::rcp_const_cast<MultiVector>(problem_->getInitResVec());  // its one column, as a whole
    iter_->initializeCG(state);
    iter_->iterate();
    const bool converged = conv_->getStatus() == Belos::Passed;
    if (!converged && max_iters_->getStatus() != Belos::Passed)
      throw std::logic_error("LinearSolver: CGIter::iterate returned with no status test passed");
    problem_->setCurrLS();
    iterations = max_iters_->getNumIters();
    const std::vector<double>* values = conv_->getTestValue();
    achieved = values && !values->empty() ? *std::max_element(values->begin(), values->end()) : 0.0;
    return converged ? Belos::Converged : Belos::Unconverged;
  }

 private:
  RCP<OneVectorProblem> problem_;
  std::vector<int> index_{0};
  RCP<Belos::StatusTestGenResNorm<Scalar, MultiVector, Operator>> conv_;
  RCP<Belos::StatusTestMaxIters<Scalar, MultiVector, Operator>> max_iters_;
  RCP<Belos::StatusTest<Scalar, MultiVector, Operator>> combo_;
  RCP<Belos::OutputManager<Scalar>> printer_;
  RCP<Belos::StatusTestOutput<Scalar, MultiVector, Operator>> output_;
  RCP<Belos::CGIter<Scalar, MultiVector, Operator>> iter_;
};
}  // namespace

struct LinearSolver::Impl {
  RCP<const Teuchos::Comm<int>> comm;
  std::string solver_name;
  std::string preconditioner_name;
  bool left_preconditioner = true;
  RCP<ParameterList> solver_params;
  RCP<ParameterList> preconditioner_params;
  RCP<Belos::SolverManager<Scalar, MultiVector, Operator>> solver;
  int schwarz_overlap = 0;
  // Preconditioner Reuse: the preconditioner of an earlier solve, on its own copy of that solve's matrix
  int reuse_steps = 1;
  double reuse_growth = 2.0;
  RCP<CrsMatrix> kept_matrix;
  RCP<Operator> kept_prec;
  View<int*> kept_row_of_id;  ///< per global id: the kept matrix's local row, -1 where none
  int kept_uses = 0;          ///< solves it has served, its own included
  int kept_iterations = -1;   ///< the fewest iterations of a solve it has served
  // Keep Structure: what a solve built on its matrix's sparsity pattern, kept while the pattern is the same
  bool keep_structure = true;
  struct Structure {
    long long pattern = -1;  ///< DeviceCsr::pattern of the matrix it was built on
    const void* buffers[3] = {nullptr, nullptr, nullptr};  ///< that matrix's row_ptr, col_ind and values
    LocalOrdinal rows = -1;
    size_t entries = 0;
    RCP<CrsMatrix> matrix;  ///< over those buffers: the values refilled in place are its values
    RCP<CrsOperator> product;
    RCP<Vector> B, X;
    RCP<OneVectorProblem> problem;
    RCP<KeptConjugateGradient> cg;  ///< CG's iteration on problem, where the solver is CG (KeptConjugateGradient)
    RCP<Ifpack2::Preconditioner<Scalar, LocalOrdinal, GlobalOrdinal, Node>> ifpack;  ///< initialized on matrix
    RCP<MueLu::TpetraOperator<Scalar, LocalOrdinal, GlobalOrdinal, Node>> muelu;  ///< built on matrix (muelu_reuse)
  } structure;
  bool muelu_reuse = false;  ///< MueLu with a "reuse: type" other than none: its hierarchy updated on a kept graph
  RCP<const ParameterList> cg_parameters;  ///< the solver manager's, its defaults filled in
  const void* cg_parameters_of = nullptr;  ///< the manager they are of
};

namespace {
/// Preconditioners that factorize the rows of one rank (Ifpack2 applies them to the local block only).
bool is_local_factorization(const std::string& name) {
  return name == "RILUK" || name == "ILUT" || name == "RBILUK" || name == "FAST_ILU" || name == "FAST_IC" ||
         name == "FAST_ILDL";
}

/// The one preconditioner that is not Ifpack2's: MueLu's algebraic multigrid, its "Preconditioner Parameters"
/// being MueLu's own parameter list (multigrid algorithm, smoother, coarse solver, ...).
const char* const kMueLu = "MueLu";
}  // namespace

RCP<CrsMatrix> tpetra_matrix(const RCP<const Teuchos::Comm<int>>& comm, const DeviceCsr& A) {
  const LocalOrdinal n = A.num_rows();
  using local_matrix = CrsMatrix::local_matrix_device_type;
  if (comm->getSize() == 1) {
    auto map = rcp(new Map(GlobalOrdinal(n), 0, comm));
    local_matrix lcl("mpsflow::PPE", n, n, A.values.extent(0), A.values, A.row_ptr, A.col_ind);
    auto matrix = rcp(new CrsMatrix(map, map, lcl));
    if (!matrix->isFillComplete()) matrix->fillComplete();
    return matrix;
  }
  const Tpetra::global_size_t invalid = Teuchos::OrdinalTraits<Tpetra::global_size_t>::invalid();
  auto map = rcp(new Map(invalid, size_t(n), GlobalOrdinal(0), comm));
  if (n > 0 && map->getMinGlobalIndex() != A.column_gids[0])
    throw std::logic_error("LinearSolver: the rows' global ids are not this rank's contiguous block");
  Teuchos::ArrayView<const GlobalOrdinal> gids(A.column_gids.data(), A.column_gids.size());
  auto col_map = rcp(new Map(invalid, gids, GlobalOrdinal(0), comm));
  local_matrix lcl("mpsflow::PPE", n, LocalOrdinal(A.column_gids.size()), A.values.extent(0), A.values, A.row_ptr,
                   A.col_ind);
  return rcp(new CrsMatrix(lcl, map, col_map, map, map));
}

namespace {

/// Runs the solver on its problem; a Belos exception (e.g. CG breakdown on an indefinite preconditioned
/// operator) becomes `message` and an unconverged return.
Belos::ReturnType run_belos(Belos::SolverManager<Scalar, MultiVector, Operator>& solver, std::string& message) {
  try {
    return solver.solve();
  } catch (const std::exception& e) {
    const std::string what = e.what();
    const size_t cut = what.find_last_not_of(" \n");
    message = "Belos threw: " + what.substr(0, cut == std::string::npos ? what.size() : cut + 1);
    return Belos::Unconverged;
  }
}

/// A preconditioner built for an earlier system, applied to this one through the global ids of the rows
/// (Preconditioner Reuse): z = S^T M_old^{-1} S r on the rows whose id the old system had (S takes each such
/// row to its old row on this rank), z = r / a_ii on the others. S is a partial permutation, so with M_old
/// symmetric positive definite the whole is too, and CG may use it.
class RemappedPreconditioner : public Operator {
 public:
  RemappedPreconditioner(RCP<const Map> map, RCP<Operator> inner, View<int*> old_row, View<double*> inv_diag)
      : map_(std::move(map)), inner_(std::move(inner)), old_row_(std::move(old_row)), inv_diag_(std::move(inv_diag)) {}
  RCP<const Map> getDomainMap() const override { return map_; }
  RCP<const Map> getRangeMap() const override { return map_; }
  bool hasTransposeApply() const override { return false; }
  void apply(const MultiVector& X, MultiVector& Y, Teuchos::ETransp = Teuchos::NO_TRANS, Scalar alpha = 1.0,
             Scalar beta = 0.0) const override {
    const size_t nv = X.getNumVectors();
    if (x_old_.is_null() || x_old_->getNumVectors() != nv) {
      x_old_ = rcp(new MultiVector(inner_->getDomainMap(), nv));
      y_old_ = rcp(new MultiVector(inner_->getRangeMap(), nv));
    }
    x_old_->putScalar(0.0);
    const auto old_row = old_row_;
    const auto inv_diag = inv_diag_;
    const int n = int(old_row.extent(0));
    {
      auto xo = x_old_->getLocalViewDevice(Tpetra::Access::ReadWrite);
      auto xv = X.getLocalViewDevice(Tpetra::Access::ReadOnly);
      Kokkos::parallel_for("mpsflow::LinearSolver::remap_in", RangePolicy(0, n), KOKKOS_LAMBDA(const int r) {
        const int o = old_row(r);
        if (o >= 0)
          for (size_t c = 0; c < nv; ++c) xo(o, c) = xv(r, c);
      });
    }
    inner_->apply(*x_old_, *y_old_);
    auto yo = y_old_->getLocalViewDevice(Tpetra::Access::ReadOnly);
    auto xv = X.getLocalViewDevice(Tpetra::Access::ReadOnly);
    auto yv = Y.getLocalViewDevice(Tpetra::Access::ReadWrite);
    Kokkos::parallel_for("mpsflow::LinearSolver::remap_out", RangePolicy(0, n), KOKKOS_LAMBDA(const int r) {
      const int o = old_row(r);
      for (size_t c = 0; c < nv; ++c) {
        const double z = o >= 0 ? yo(o, c) : inv_diag(r) * xv(r, c);
        yv(r, c) = beta == 0.0 ? alpha * z : beta * yv(r, c) + alpha * z;
      }
    });
  }

 private:
  RCP<const Map> map_;
  RCP<Operator> inner_;
  View<int*> old_row_;
  View<double*> inv_diag_;
  mutable RCP<MultiVector> x_old_, y_old_;
};

}  // namespace

LinearSolver::~LinearSolver() = default;

RCP<const ParameterList> LinearSolver::getValidParameters() {
  static RCP<ParameterList> valid;
  if (!valid.is_null()) return valid;
  valid = rcp(new ParameterList("Linear Solver"));
  valid->set("Solver", "CG",
             "Belos solver name as Belos::SolverFactory knows it (CG, Pseudoblock CG, GMRES, Pseudoblock GMRES, "
             "MINRES, TFQMR, BiCGStab, ...)");
  valid->sublist("Solver Parameters", false,
                 "passed to the Belos solver as they are (Convergence Tolerance, Maximum Iterations, ...)");
  valid->set("Preconditioner", "RELAXATION",
             "Ifpack2::Factory name (RELAXATION, CHEBYSHEV, RILUK, ILUT, ...), MueLu (algebraic multigrid) or none");
  valid->sublist("Preconditioner Parameters", false,
                 "passed to the Ifpack2 preconditioner (or to MueLu) as they are");
  valid->set("Preconditioner Side", "left", "apply the preconditioner on the left or the right",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("left", "right"))));
  valid->set("Schwarz Overlap", 0,
             "several MPI ranks: rows of overlap of the additive Schwarz that holds an incomplete factorization "
             "(RILUK, ILUT), 0 = block Jacobi over the ranks",
             rcp(new Teuchos::EnhancedNumberValidator<int>(0, 10)));
  valid->set("Preconditioner Reuse", 1,
             "solves one preconditioner serves: 1 = a new one every solve; K > 1: the one built at a solve serves "
             "the next K - 1 too, through the particle ids of their rows (a row whose particle it did not have gets "
             "Jacobi); rebuilt early when a solve fails or needs more than Reuse Iteration Growth times the "
             "fewest iterations of a solve it has served",
             rcp(new Teuchos::EnhancedNumberValidator<int>(1, 1000000)));
  valid->set("Reuse Iteration Growth", 2.0,
             "with Preconditioner Reuse > 1: the ratio to the fewest iterations it has given above which it is rebuilt",
             rcp(new Teuchos::EnhancedNumberValidator<double>(1.0, 1e6)));
  valid->set("Keep Structure", true,
             "while the PPE's sparsity pattern is the same as the last solve's (still water: most steps), keep the "
             "Tpetra matrix over its buffers, the vectors, the linear problem and the Ifpack2 preconditioner's "
             "initialize() (its compute() runs every step); the same solution to the bit either way");
  valid->set("On Failure", "stop", "a solve that does not converge stops the run, or the run goes on with a warning",
             rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("stop", "continue"))));
  return valid;
}

LinearSolver::LinearSolver(RCP<const Teuchos::Comm<int>> comm, ParameterList& list) : impl_(rcp(new Impl)) {
  list.validateParametersAndSetDefaults(*getValidParameters(), 0);  // sublists belong to Belos and Ifpack2
  impl_->comm = comm;
  impl_->solver_name = list.get<std::string>("Solver");
  impl_->preconditioner_name = list.get<std::string>("Preconditioner");
  impl_->left_preconditioner = list.get<std::string>("Preconditioner Side") == "left";
  stop_on_failure_ = list.get<std::string>("On Failure") == "stop";
  impl_->schwarz_overlap = list.get<int>("Schwarz Overlap");
  impl_->reuse_steps = list.get<int>("Preconditioner Reuse");
  impl_->reuse_growth = list.get<double>("Reuse Iteration Growth");
  impl_->keep_structure = list.get<bool>("Keep Structure");

  ParameterList& sp = list.sublist("Solver Parameters");
  // Scale residuals by ||b||, so that a warm start counts as progress and the tolerance means the same
  // thing whatever the initial guess.
  sp.get("Implicit Residual Scaling", std::string("Norm of RHS"));
  sp.get("Explicit Residual Scaling", std::string("Norm of RHS"));
  sp.get("Convergence Tolerance", 1.0e-8);
  sp.get("Maximum Iterations", 2000);
  impl_->solver_params = rcp(new ParameterList(sp));
  ParameterList& pp = list.sublist("Preconditioner Parameters");
  // MueLu prints its hierarchy at every set-up unless told otherwise: once a step would bury the run's log.
  if (impl_->preconditioner_name == kMueLu) pp.get("verbosity", std::string("none"));
  impl_->preconditioner_params = rcp(new ParameterList(pp));
  impl_->muelu_reuse = impl_->preconditioner_name == kMueLu && pp.isParameter("reuse: type") &&
                       pp.get<std::string>("reuse: type") != "none";

  Belos::SolverFactory<Scalar, MultiVector, Operator> factory;
  if (!factory.isSupported(impl_->solver_name)) {
    std::ostringstream os;
    os << "Linear Solver: \"Solver\" = \"" << impl_->solver_name << "\" is not a Belos solver. Valid choices:";
    for (const auto& s : factory.supportedSolverNames()) os << " \"" << s << "\"";
    throw std::invalid_argument(os.str());
  }
  impl_->solver = factory.create(impl_->solver_name, impl_->solver_params);
  // Belos fills in every default; keep them so that the run's echoed parameter list shows them.
  sp.setParameters(*impl_->solver->getCurrentParameters());

  if (impl_->preconditioner_name != "none" && impl_->preconditioner_name != kMueLu) {
    Ifpack2::Factory f;
    if (!f.isSupported<RowMatrix>(impl_->preconditioner_name))
      throw std::invalid_argument("Linear Solver: \"Preconditioner\" = \"" + impl_->preconditioner_name +
                                  "\" is not an Ifpack2 preconditioner nor MueLu (try RELAXATION, CHEBYSHEV, "
                                  "RILUK, ILUT, MueLu or none)");
  }
  check_settings();
}

namespace {
/// A Belos or Ifpack2 message in one line: without the throw location, "Throw number" and "Throw test".
std::string first_lines(const std::string& raw) {
  std::istringstream in(raw);
  std::string line, flat;
  while (std::getline(in, line)) {
    const size_t a = line.find_first_not_of(" \t"), b = line.find_last_not_of(" \t\r");
    if (a == std::string::npos) continue;
    line = line.substr(a, b - a + 1);
    const bool location = line.find(".hpp:") != std::string::npos || line.find(".cpp:") != std::string::npos;
    if (location || line.rfind("Throw number", 0) == 0 || line.rfind("Throw test", 0) == 0) continue;
    flat += (flat.empty() ? "" : " ") + line;
  }
  for (const char* from : {"ANONYMOUS->", "->"})
    for (size_t at = flat.find(from); at != std::string::npos; at = flat.find(from))
      flat.replace(at, std::strlen(from), std::string(from) == "->" ? "/" : "");
  return flat.size() > 400 ? flat.substr(0, 400) + " ..." : flat;
}
}  // namespace

void LinearSolver::check_settings() {
  const double tol = impl_->solver_params->get<double>("Convergence Tolerance");
  if (!(tol > 0.0 && tol < 1.0)) {
    std::ostringstream os;
    os << "Linear Solver: \"Solver Parameters/Convergence Tolerance\" = " << tol
       << " is out of range; valid: a relative residual above 0 and below 1 (e.g. 1e-8)";
    throw std::invalid_argument(os.str());
  }
  const int iters = impl_->solver_params->get<int>("Maximum Iterations");
  if (iters < 1)
    throw std::invalid_argument("Linear Solver: \"Solver Parameters/Maximum Iterations\" = " + std::to_string(iters) +
                                " is out of range; valid: 1 or more");
  // Belos and Ifpack2 check the rest of their sublists only when they build and apply: solve a small system
  // now (each rank 4 rows of a tridiagonal block), so that a wrong entry stops the run before it starts.
  const int n = 4, rank = impl_->comm->getRank();
  DeviceCsr A;
  A.row_ptr = View<size_t*>("mpsflow::LinearSolver::check_row_ptr", n + 1);
  A.col_ind = View<LocalOrdinal*>("mpsflow::LinearSolver::check_col", 3 * n - 2);
  A.values = View<Scalar*>("mpsflow::LinearSolver::check_values", 3 * n - 2);
  auto rp = Kokkos::create_mirror_view(A.row_ptr);
  auto ci = Kokkos::create_mirror_view(A.col_ind);
  auto va = Kokkos::create_mirror_view(A.values);
  size_t k = 0;
  for (int i = 0; i < n; ++i) {
    rp(i) = k;
    for (int j = i - 1; j <= i + 1; ++j) {
      if (j < 0 || j >= n) continue;
      ci(k) = j;
      va(k++) = i == j ? 2.0 : -1.0;
    }
  }
  rp(n) = k;
  Kokkos::deep_copy(A.row_ptr, rp);
  Kokkos::deep_copy(A.col_ind, ci);
  Kokkos::deep_copy(A.values, va);
  if (impl_->comm->getSize() > 1)
    for (int i = 0; i < n; ++i) A.column_gids.push_back(GlobalOrdinal(n) * rank + i);
  View<double*> b("mpsflow::LinearSolver::check_b", n), x("mpsflow::LinearSolver::check_x", n);
  Kokkos::deep_copy(b, 1.0);
  // The check is about the settings, not convergence: at most 50 iterations (a case may ask for 10^7).
  const RCP<Belos::SolverManager<Scalar, MultiVector, Operator>> run_solver = impl_->solver;
  auto capped = rcp(new ParameterList(*impl_->solver_params));
  capped->set("Maximum Iterations", std::min(iters, 50));
  std::string problem;
  try {
    impl_->solver = Belos::SolverFactory<Scalar, MultiVector, Operator>().create(impl_->solver_name, capped);
    const Result r = solve(A, b, x);
    if (!r.message.empty()) problem = r.message;
  } catch (const std::exception& e) {
    problem = e.what();
  }
  impl_->solver = run_solver;
  impl_->structure = Impl::Structure();  // built on the check's system and solver manager
  impl_->cg_parameters = Teuchos::null;
  impl_->cg_parameters_of = nullptr;
  if (!problem.empty())
    throw std::invalid_argument("Linear Solver: Belos or Ifpack2 refuse these settings (\"" + impl_->solver_name +
                                "\" + \"" + impl_->preconditioner_name + "\"): " + first_lines(problem));
}

std::string LinearSolver::description() const {
  std::ostringstream os;
  os << impl_->solver_name << " + " << impl_->preconditioner_name;
  if (impl_->preconditioner_name == "RELAXATION" && impl_->preconditioner_params->isParameter("relaxation: type"))
    os << "(" << impl_->preconditioner_params->get<std::string>("relaxation: type") << ")";
  if (impl_->comm->getSize() > 1 && is_local_factorization(impl_->preconditioner_name))
    os << " in additive Schwarz over " << impl_->comm->getSize() << " ranks (overlap " << impl_->schwarz_overlap << ")";
  os << ", tol " << impl_->solver_params->get<double>("Convergence Tolerance");
  return os.str();
}

LinearSolver::Result LinearSolver::solve(const DeviceCsr& A, const View<double*>& b, View<double*> x,
                                         const View<long long*>& row_ids) {
  Result res;
  const LocalOrdinal n = A.num_rows();
  const bool distributed = impl_->comm->getSize() > 1;
  if (distributed && A.column_gids.size() < size_t(n))
    throw std::logic_error("LinearSolver: on several ranks the matrix needs the global id of every column "
                           "(PressurePoisson::assemble with the ghosts' global rows)");

  Kokkos::Timer timer;
  res.structure_kept = structure_unchanged(A);
  if (!res.structure_kept) build_structure(A);
  Impl::Structure& st = impl_->structure;
  const RCP<CrsMatrix> matrix = st.matrix;
  const RCP<CrsOperator> product = st.product;
  const RCP<Vector> B = st.B, X = st.X;
  const auto problem = st.problem;
  Kokkos::deep_copy(Kokkos::subview(B->getLocalViewDevice(Tpetra::Access::OverwriteAll), Kokkos::ALL(), 0), b);
  Kokkos::deep_copy(Kokkos::subview(X->getLocalViewDevice(Tpetra::Access::OverwriteAll), Kokkos::ALL(), 0), x);
  res.matrix_seconds = timer.seconds();

  timer.reset();
  // Preconditioner Reuse: the kept preconditioner serves while it has served fewer than K solves, none of
  // which failed or needed more than the growth factor times the fewest iterations it has given.
  const bool can_keep = wants_row_ids() && row_ids.extent(0) == size_t(n);
  const bool reuse = can_keep && !impl_->kept_prec.is_null() && impl_->kept_uses < impl_->reuse_steps;
  RCP<Operator> prec;
  if (reuse) {
    prec = remapped_preconditioner(matrix, row_ids);
  } else if (can_keep) {
    keep_preconditioner(A, row_ids);  // on its own copy of the matrix: A's buffers are the next step's
    prec = impl_->kept_prec;
  } else if (res.structure_kept && !st.ifpack.is_null()) {
    st.ifpack->compute();  // the graph is the one it was initialized on: the new values only
    prec = st.ifpack;
  } else if (res.structure_kept && !st.muelu.is_null()) {
    MueLu::ReuseTpetraPreconditioner(matrix, *st.muelu);  // what its list's "reuse: type" keeps, on the same graph
    prec = st.muelu;
    res.preconditioner_reused = true;  // part of it (RP: R and P) built at an earlier solve
  } else if (impl_->preconditioner_name != "none") {
    prec = build_preconditioner(matrix);
    if (impl_->keep_structure) {
      st.ifpack = Teuchos::rcp_dynamic_cast<Ifpack2::Preconditioner<Scalar, LocalOrdinal, GlobalOrdinal, Node>>(prec);
      if (impl_->muelu_reuse)
        st.muelu = Teuchos::rcp_dynamic_cast<MueLu::TpetraOperator<Scalar, LocalOrdinal, GlobalOrdinal, Node>>(prec);
    }
  }
  auto set_prec = [&](const RCP<Operator>& p) {
    if (p.is_null()) return;
    if (impl_->left_preconditioner)
      problem->setLeftPrec(p);
    else
      problem->setRightPrec(p);
  };
  set_prec(prec);
  problem->setProblem();
  res.preconditioner_seconds = timer.seconds();
  res.preconditioner_reused = res.preconditioner_reused || reuse;

  timer.reset();
  int iterations = 0;
  Belos::ReturnType ret = run_solver(iterations, res.achieved_tolerance, res.message);
  res.converged = ret == Belos::Converged;
  res.iterations = iterations;
  res.solve_seconds = timer.seconds();
  if (can_keep) {
    ++impl_->kept_uses;
    // The reference is the fewest iterations of a solve it has served: the build's own solve may start from a
    // cold guess (the first step's took 16 iterations at 1.04M particles, the next ones 10).
    const bool grown = reuse && res.iterations > impl_->reuse_growth * std::max(1, impl_->kept_iterations);
    impl_->kept_iterations = reuse ? std::min(impl_->kept_iterations, res.iterations) : res.iterations;
    if (grown || !res.converged) impl_->kept_uses = impl_->reuse_steps;  // the next solve builds a new one
    if (reuse && !res.converged) {
      // A stale preconditioner that fails is rebuilt at once, and the solve goes on from where it stopped.
      Kokkos::Timer again;
      keep_preconditioner(A, row_ids);
      impl_->kept_uses = 1;
      set_prec(impl_->kept_prec);
      problem->setProblem();
      res.preconditioner_seconds += again.seconds();
      again.reset();
      res.message.clear();
      ret = run_solver(iterations, res.achieved_tolerance, res.message);
      res.converged = ret == Belos::Converged;
      res.iterations += iterations;
      impl_->kept_iterations = iterations;
      res.solve_seconds += again.seconds();
    }
  }

  double rr = 0.0, bb = 0.0;
  product->residual_squares(*X, *B, rr, bb);
  res.relative_residual = bb > 0.0 ? std::sqrt(rr / bb) : std::sqrt(rr);
  Kokkos::deep_copy(x, Kokkos::subview(X->getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0));
  return res;
}

/// Belos on the structure's problem as set: CG's kept iteration where the solver is CG, else the solver manager;
/// an exception (e.g. CG's breakdown on an indefinite preconditioned operator) becomes `message` and an
/// unconverged return.
Belos::ReturnType LinearSolver::run_solver(int& iterations, double& achieved, std::string& message) {
  Impl::Structure& st = impl_->structure;
  if (st.cg.is_null()) {
    impl_->solver->setProblem(st.problem);
    const Belos::ReturnType ret = run_belos(*impl_->solver, message);
    iterations = impl_->solver->getNumIters();
    achieved = impl_->solver->achievedTol();
    return ret;
  }
  try {
    return st.cg->solve(iterations, achieved);
  } catch (const std::exception& e) {
    iterations = st.cg->iterations();
    const std::string what = e.what();
    const size_t cut = what.find_last_not_of(" \n");
    message = "Belos threw: " + what.substr(0, cut == std::string::npos ? what.size() : cut + 1);
    return Belos::Unconverged;
  }
}

/// Whether the last solve's structure serves this matrix (on every rank: the matrix and its Import are
/// collective): Keep Structure, the same pattern stamp in the same buffers.
bool LinearSolver::structure_unchanged(const DeviceCsr& A) const {
  const Impl::Structure& st = impl_->structure;
  int same = impl_->keep_structure && A.pattern >= 0 && A.pattern == st.pattern && !st.matrix.is_null() &&
             A.num_rows() == st.rows && A.values.extent(0) == st.entries && A.row_ptr.data() == st.buffers[0] &&
             A.col_ind.data() == st.buffers[1] && A.values.data() == st.buffers[2];
  if (impl_->comm->getSize() > 1) {
    int all = 0;
    Teuchos::reduceAll(*impl_->comm, Teuchos::REDUCE_MIN, 1, &same, &all);
    same = all;
  }
  return same != 0;
}

/// A new structure for A: the Tpetra matrix over its buffers, CrsOperator (CG's product: four partial sums a row,
/// CrsOperator.hpp; the preconditioner is built on the Tpetra matrix itself), the vectors and the linear problem.
void LinearSolver::build_structure(const DeviceCsr& A) {
  Impl::Structure st;
  st.pattern = A.pattern;
  st.buffers[0] = A.row_ptr.data();
  st.buffers[1] = A.col_ind.data();
  st.buffers[2] = A.values.data();
  st.rows = A.num_rows();
  st.entries = A.values.extent(0);
  impl_->structure = Impl::Structure();  // the old one freed before the new one is allocated
  st.matrix = tpetra_matrix(impl_->comm, A);
  st.product = rcp(new CrsOperator(st.matrix));
  st.B = rcp(new Vector(st.matrix->getRowMap(), false));
  st.X = rcp(new Vector(st.matrix->getRowMap(), false));
  st.problem = rcp(new OneVectorProblem(st.product, st.X, st.B));
  if (impl_->cg_parameters_of != impl_->solver.get()) {  // once per solver manager: a list's copy is ~50 us
    impl_->cg_parameters = KeptConjugateGradient::parameters(*impl_->solver);
    impl_->cg_parameters_of = impl_->solver.get();
  }
  if (KeptConjugateGradient::serves(*impl_->solver, *impl_->cg_parameters)) {
    try {
      st.cg = rcp(new KeptConjugateGradient(
          st.problem, dynamic_cast<Belos::PseudoBlockCGSolMgr<Scalar, MultiVector, Operator>&>(*impl_->solver),
          impl_->cg_parameters));
    } catch (const Teuchos::Exceptions::InvalidParameter&) {
      st.cg = Teuchos::null;  // e.g. Verbosity given as Belos::MsgType, not int: the solver manager solves
    }
  }
  impl_->structure = st;
}

bool LinearSolver::wants_row_ids() const {
  return impl_->reuse_steps > 1 && impl_->preconditioner_name != "none";
}

void LinearSolver::forget_preconditioner() {
  impl_->kept_prec = Teuchos::null;
  impl_->kept_matrix = Teuchos::null;
  impl_->kept_uses = 0;
}

/// A new preconditioner for `matrix`: MueLu's hierarchy, or Ifpack2's (initialize for the graph, compute for the
/// values; on several ranks an incomplete factorization inside additive Schwarz).
RCP<Operator> LinearSolver::build_preconditioner(const RCP<CrsMatrix>& matrix) const {
  const bool distributed = impl_->comm->getSize() > 1;
  if (impl_->preconditioner_name == kMueLu) {
    ParameterList muelu(*impl_->preconditioner_params);  // MueLu writes into its list
    RCP<Operator> op = matrix;
    return MueLu::CreateTpetraPreconditioner(op, muelu);
  }
  Ifpack2::Factory factory;
  RCP<Ifpack2::Preconditioner<Scalar, LocalOrdinal, GlobalOrdinal, Node>> prec;
  if (distributed && is_local_factorization(impl_->preconditioner_name)) {
    // An incomplete factorization is of one rank's rows: on several ranks it sits inside Ifpack2's additive
    // Schwarz, each rank factorizing its own block (overlap "schwarz: overlap level", 0 by default).
    prec = factory.create<RowMatrix>("SCHWARZ", matrix);
    ParameterList schwarz;
    schwarz.set("schwarz: inner preconditioner name", impl_->preconditioner_name);
    schwarz.set("schwarz: inner preconditioner parameters", *impl_->preconditioner_params);
    schwarz.set("schwarz: overlap level", impl_->schwarz_overlap);
    prec->setParameters(schwarz);
  } else {
    prec = factory.create<RowMatrix>(impl_->preconditioner_name, matrix);
    prec->setParameters(*impl_->preconditioner_params);
  }
  prec->initialize();  // new graph every step
  prec->compute();     // new values
  return prec;
}

/// Builds the preconditioner on an owned copy of A (the assembly refills A's buffers at the next step) and
/// records, per global id, the row it had.
void LinearSolver::keep_preconditioner(const DeviceCsr& A, const View<long long*>& row_ids) {
  const LocalOrdinal n = A.num_rows();
  View<size_t*> row_ptr("mpsflow::LinearSolver::kept_row_ptr", A.row_ptr.extent(0));
  View<LocalOrdinal*> col_ind("mpsflow::LinearSolver::kept_col", A.col_ind.extent(0));
  View<Scalar*> values("mpsflow::LinearSolver::kept_values", A.values.extent(0));
  Kokkos::deep_copy(row_ptr, A.row_ptr);
  Kokkos::deep_copy(col_ind, A.col_ind);
  Kokkos::deep_copy(values, A.values);
  impl_->kept_matrix = tpetra_matrix(impl_->comm, DeviceCsr{row_ptr, col_ind, values, A.column_gids});
  impl_->kept_prec = build_preconditioner(impl_->kept_matrix);
  long long max_id = -1;
  Kokkos::parallel_reduce(
      "mpsflow::LinearSolver::max_id", RangePolicy(0, n),
      KOKKOS_LAMBDA(const int r, long long& m) { m = row_ids(r) > m ? row_ids(r) : m; }, Kokkos::Max<long long>(max_id));
  if (size_t(max_id + 1) > impl_->kept_row_of_id.extent(0))
    impl_->kept_row_of_id = View<int*>("mpsflow::LinearSolver::kept_row_of_id", size_t(1.25 * double(max_id + 1)) + 16);
  Kokkos::deep_copy(impl_->kept_row_of_id, -1);
  const auto table = impl_->kept_row_of_id;
  Kokkos::parallel_for("mpsflow::LinearSolver::keep_ids", RangePolicy(0, n),
                       KOKKOS_LAMBDA(const int r) { table(row_ids(r)) = r; });
  impl_->kept_uses = 0;
  impl_->kept_iterations = -1;
}

/// The kept preconditioner for this matrix (RemappedPreconditioner): each row to the kept row of its id on this
/// rank, Jacobi (1 / a_ii of this matrix) where there is none.
RCP<Operator> LinearSolver::remapped_preconditioner(const RCP<CrsMatrix>& matrix, const View<long long*>& row_ids) const {
  const int n = int(row_ids.extent(0));
  View<int*> old_row("mpsflow::LinearSolver::old_row", n);
  View<double*> inv_diag("mpsflow::LinearSolver::inv_diag", n);
  Vector diag(matrix->getRowMap(), false);
  matrix->getLocalDiagCopy(diag);
  const auto d = Kokkos::subview(diag.getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0);
  const auto table = impl_->kept_row_of_id;
  const long long size = (long long)table.extent(0);
  Kokkos::parallel_for("mpsflow::LinearSolver::remap", RangePolicy(0, n), KOKKOS_LAMBDA(const int r) {
    const long long id = row_ids(r);
    old_row(r) = id >= 0 && id < size ? table(id) : -1;
    inv_diag(r) = d(r) != 0.0 ? 1.0 / d(r) : 1.0;
  });
  return rcp(new RemappedPreconditioner(matrix->getRowMap(), impl_->kept_prec, old_row, inv_diag));
}

}  // namespace mpsflow
