// The refinement solved with Ipopt 3.11 (exact Hessian, scaled variables, the position box as
// bounds): the issue-5 solver, kept for comparison (common/localisation/README.md). Model:
// DipoleFitProblem (refinement_problem.hpp).
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <cmath>

#include "refinement_solvers.hpp"

namespace magtensor {

// One Ipopt application for every solve of a DipoleRefiner (Initialize() once).
struct DipoleRefiner::PersistentState {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

DipoleRefiner::DipoleRefiner(RefinementOptions options) : options_(options) {}
DipoleRefiner::~DipoleRefiner() = default;
DipoleRefiner::DipoleRefiner(DipoleRefiner&&) noexcept = default;
DipoleRefiner& DipoleRefiner::operator=(DipoleRefiner&&) noexcept = default;

namespace detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// TNLP over the scaled variables u (θ = θ_ref + diag(s) u), no constraints, exact Hessian.
class DipoleFitTnlp : public Ipopt::TNLP {
 public:
  explicit DipoleFitTnlp(const DipoleFitProblem& problem) : p_(problem) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = kFitParameterCount;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = kFitParameterCount * (kFitParameterCount + 1) / 2;  // dense lower triangle
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    const FitVector lo = p_.scaled(p_.lowerBounds());
    const FitVector hi = p_.scaled(p_.upperBounds());
    for (int i = 0; i < kFitParameterCount; ++i) {
      x_l[i] = lo[i];
      x_u[i] = hi[i];
    }
    return true;
  }
  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    for (int i = 0; i < kFitParameterCount; ++i) x[i] = 0.0;  // u = 0 is θ_ref
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = p_.objective(theta(x));
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    const FitVector g = p_.scale().cwiseProduct(p_.gradient(theta(x)));
    for (int i = 0; i < kFitParameterCount; ++i) grad[i] = g[i];
    return g.allFinite();
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override {
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number*, bool,
              Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index i = 0; i < kFitParameterCount; ++i)
        for (Index j = 0; j <= i; ++j, ++k) {
          iRow[k] = i;
          jCol[k] = j;
        }
      return true;
    }
    const FitVector& s = p_.scale();
    const FitMatrix h = s.asDiagonal() * p_.hessian(theta(x)) * s.asDiagonal();
    Index k = 0;
    for (Index i = 0; i < kFitParameterCount; ++i)
      for (Index j = 0; j <= i; ++j, ++k) values[k] = obj_factor * h(i, j);
    return h.allFinite();
  }
  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    solution_ = theta(x);
  }

  Ipopt::SolverReturn status() const { return status_; }
  const FitVector& solution() const { return solution_; }

 private:
  FitVector theta(const Number* x) const { return p_.theta(Eigen::Map<const FitVector>(x)); }
  const DipoleFitProblem& p_;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
  FitVector solution_ = FitVector::Zero();
};

const char* statusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}


Ipopt::SmartPtr<Ipopt::IpoptApplication> newApplication(const RefinementOptions& options) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetStringValue("nlp_scaling_method", "none");  // scaled by the problem
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  // "": no ipopt.opt from the working directory; the options above are the whole configuration.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return nullptr;
  return app;
}

}  // namespace

SolverOutcome solveWithIpopt(const DipoleFitProblem& problem, const RefinementOptions& options,
                             std::unique_ptr<DipoleRefiner::PersistentState>* persistent) {
  SolverOutcome out;
  out.theta = problem.reference();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  if (persistent != nullptr) {
    if (!*persistent) *persistent = std::make_unique<DipoleRefiner::PersistentState>();
    if (Ipopt::IsNull((*persistent)->app)) (*persistent)->app = newApplication(options);
    app = (*persistent)->app;
  } else {
    app = newApplication(options);
  }
  if (Ipopt::IsNull(app)) {
    out.status = "ipopt failed to initialise";
    return out;
  }
  Ipopt::SmartPtr<DipoleFitTnlp> tnlp = new DipoleFitTnlp(problem);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  out.status = std::string("ipopt ") + statusName(status);
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
  if (Ipopt::IsValid(stats)) {
    out.iterations = stats->IterationCount();
    Index f = 0, g = 0, c = 0, j = 0, h = 0;
    stats->NumberOfEvaluations(f, g, c, j, h);
    out.evaluations = f;
  }
  if (tnlp->status() != Ipopt::UNASSIGNED && tnlp->solution().allFinite()) out.theta = tnlp->solution();
  out.converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  return out;
}

}  // namespace detail
}  // namespace magtensor
