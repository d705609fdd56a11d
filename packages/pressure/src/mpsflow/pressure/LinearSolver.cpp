#include "mpsflow/pressure/LinearSolver.hpp"

#include <BelosLinearProblem.hpp>
#include <BelosSolverFactory.hpp>
#include <BelosSolverFactory_Tpetra.hpp>
#include <BelosTpetraAdapter.hpp>
#include <Ifpack2_Factory.hpp>
#include <Kokkos_Timer.hpp>
#include <MueLu_CreateTpetraPreconditioner.hpp>
#include <Teuchos_StandardParameterEntryValidators.hpp>
#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace mpsflow {

using Teuchos::ParameterList;
using Teuchos::RCP;
using Teuchos::rcp;

struct LinearSolver::Impl {
  RCP<const Teuchos::Comm<int>> comm;
  std::string solver_name;
  std::string preconditioner_name;
  bool left_preconditioner = true;
  RCP<ParameterList> solver_params;
  RCP<ParameterList> preconditioner_params;
  RCP<Belos::SolverManager<Scalar, MultiVector, Operator>> solver;
  int schwarz_overlap = 0;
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

LinearSolver::Result LinearSolver::solve(const DeviceCsr& A, const View<double*>& b, View<double*> x) {
  Result res;
  const LocalOrdinal n = A.num_rows();
  const bool distributed = impl_->comm->getSize() > 1;
  if (distributed && A.column_gids.size() < size_t(n))
    throw std::logic_error("LinearSolver: on several ranks the matrix needs the global id of every column "
                           "(PressurePoisson::assemble with the ghosts' global rows)");

  Kokkos::Timer timer;
  using local_matrix = CrsMatrix::local_matrix_device_type;
  RCP<const Map> map;
  RCP<CrsMatrix> matrix;
  if (!distributed) {
    map = rcp(new Map(GlobalOrdinal(n), 0, impl_->comm));
    local_matrix lcl("mpsflow::PPE", n, n, A.values.extent(0), A.values, A.row_ptr, A.col_ind);
    matrix = rcp(new CrsMatrix(map, map, lcl));
    if (!matrix->isFillComplete()) matrix->fillComplete();
  } else {
    // Rows: contiguous global ids in rank order (the assembly's offsets); columns: the rows, then the
    // ghost unknowns. The constructor builds the Import that brings ghost values in for every apply.
    const Tpetra::global_size_t invalid = Teuchos::OrdinalTraits<Tpetra::global_size_t>::invalid();
    map = rcp(new Map(invalid, size_t(n), GlobalOrdinal(0), impl_->comm));
    if (n > 0 && map->getMinGlobalIndex() != A.column_gids[0])
      throw std::logic_error("LinearSolver: the rows' global ids are not this rank's contiguous block");
    Teuchos::ArrayView<const GlobalOrdinal> gids(A.column_gids.data(), A.column_gids.size());
    auto col_map = rcp(new Map(invalid, gids, GlobalOrdinal(0), impl_->comm));
    local_matrix lcl("mpsflow::PPE", n, LocalOrdinal(A.column_gids.size()), A.values.extent(0), A.values,
                     A.row_ptr, A.col_ind);
    matrix = rcp(new CrsMatrix(lcl, map, col_map, map, map));
  }

  auto B = rcp(new Vector(map, false));
  auto X = rcp(new Vector(map, false));
  Kokkos::deep_copy(Kokkos::subview(B->getLocalViewDevice(Tpetra::Access::OverwriteAll), Kokkos::ALL(), 0), b);
  Kokkos::deep_copy(Kokkos::subview(X->getLocalViewDevice(Tpetra::Access::OverwriteAll), Kokkos::ALL(), 0), x);
  res.matrix_seconds = timer.seconds();

  timer.reset();
  auto problem = rcp(new Belos::LinearProblem<Scalar, MultiVector, Operator>(matrix, X, B));
  if (impl_->preconditioner_name == kMueLu) {
    // A new hierarchy every step: the matrix's rows (the unknowns, in the step's particle order) change from
    // one step to the next, so neither the aggregates nor the prolongator of the last step fit this matrix.
    ParameterList muelu(*impl_->preconditioner_params);  // MueLu writes into its list
    RCP<Operator> op = matrix;
    RCP<Operator> prec = MueLu::CreateTpetraPreconditioner(op, muelu);
    if (impl_->left_preconditioner)
      problem->setLeftPrec(prec);
    else
      problem->setRightPrec(prec);
  } else if (impl_->preconditioner_name != "none") {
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
    if (impl_->left_preconditioner)
      problem->setLeftPrec(prec);
    else
      problem->setRightPrec(prec);
  }
  problem->setProblem();
  res.preconditioner_seconds = timer.seconds();

  timer.reset();
  impl_->solver->setProblem(problem);
  Belos::ReturnType ret = Belos::Unconverged;
  try {
    ret = impl_->solver->solve();
  } catch (const std::exception& e) {  // e.g. CG breakdown on an indefinite preconditioned operator
    const std::string what = e.what();
    const size_t cut = what.find_last_not_of(" \n");
    res.message = "Belos threw: " + what.substr(0, cut == std::string::npos ? what.size() : cut + 1);
  }
  res.converged = ret == Belos::Converged;
  res.iterations = impl_->solver->getNumIters();
  res.achieved_tolerance = impl_->solver->achievedTol();
  res.solve_seconds = timer.seconds();

  Vector R(map, false);
  matrix->apply(*X, R);
  R.update(1.0, *B, -1.0);
  const double bn = B->norm2();
  res.relative_residual = bn > 0.0 ? R.norm2() / bn : R.norm2();
  Kokkos::deep_copy(x, Kokkos::subview(X->getLocalViewDevice(Tpetra::Access::ReadOnly), Kokkos::ALL(), 0));
  return res;
}

}  // namespace mpsflow
