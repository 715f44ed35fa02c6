// The Ipopt call for the refinement (problem definition: refinement_problem.cpp).
#include "magtensor/localisation/refinement.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace magtensor {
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

}  // namespace

std::string RefinementQuality::describe() const {
  if (good()) return "good";
  std::string s;
  auto add = [&](bool ok, const char* what) {
    if (!ok) s += (s.empty() ? "" : "; ") + std::string(what);
  };
  add(converged, "not converged");
  add(well_conditioned, "ill-conditioned");
  add(in_range, "out of range");
  add(residual_consistent, "residual above noise");
  return s;
}

Result<RefinedEstimate> refineDipole(const std::vector<ArrayObservation>& window,
                                     const Tetrahedron& geometry, const Dipole& initial,
                                     const Vec3& background_initial,
                                     const RefinementOptions& options) {
  using R = Result<RefinedEstimate>;
  if (window.empty()) return R::refused("refinement: empty window");
  const FitVector start = packFit(initial, background_initial);
  if (!start.allFinite()) return R::refused("refinement: initial estimate not finite");
  std::vector<FitPoint> points = fitPoints(window, geometry);
  for (const auto& p : points)
    if (!p.field_world.allFinite() || !p.position_world.allFinite())
      return R::refused("refinement: window holds a non-finite reading");

  const DipoleFitProblem problem(std::move(points), start, options.position_box_m);
  Ipopt::SmartPtr<DipoleFitTnlp> tnlp = new DipoleFitTnlp(problem);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetStringValue("nlp_scaling_method", "none");  // scaled by the problem
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  // "": no ipopt.opt from the working directory; the options above are the whole configuration.
  if (app->Initialize("") != Ipopt::Solve_Succeeded)
    return R::refused("refinement: Ipopt failed to initialise");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);

  RefinedEstimate est;
  est.solver_status = statusName(status);
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
  est.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : 0;
  est.window_samples = window.size();
  FitVector theta = tnlp->solution();
  if (tnlp->status() == Ipopt::UNASSIGNED || !theta.allFinite()) theta = start;
  est.dipole = fitDipole(theta);
  est.background_world = fitBackground(theta);

  // Uncertainty from the Jacobian at the solution, via the scaled J (better conditioned).
  const Eigen::VectorXd rho = problem.residuals(theta);
  const FitJacobian ju = problem.jacobian(theta) * problem.scale().asDiagonal();
  const FitMatrix nu = ju.transpose() * ju;
  const Eigen::SelfAdjointEigenSolver<FitMatrix> eig(nu);
  const double e_min = eig.eigenvalues().minCoeff();
  const double e_max = eig.eigenvalues().maxCoeff();
  est.condition = e_min > 0.0 ? e_max / e_min : std::numeric_limits<double>::infinity();
  const double dof = static_cast<double>(problem.residualCount()) - kFitParameterCount;
  est.residual_rms_nT = dof > 0 ? std::sqrt(rho.squaredNorm() / dof) : 0.0;
  est.sigma_nT = options.noise_nT > 0.0 ? options.noise_nT : est.residual_rms_nT;
  if (e_min > 0.0) {
    const FitVector& s = problem.scale();
    const FitMatrix inv = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                          eig.eigenvectors().transpose();
    est.covariance = est.sigma_nT * est.sigma_nT * (s.asDiagonal() * inv * s.asDiagonal());
    const FitVector sd = est.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    est.position_sigma_m = sd.segment<3>(0);
    est.moment_sigma = sd.segment<3>(3);
    est.background_sigma_nT = sd.segment<3>(6);
  }
  est.range_m = (window.back().pose.toWorld(geometry.centroid()) - est.dipole.position).norm();

  est.quality.converged =
      status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  est.quality.well_conditioned = std::isfinite(est.condition) && est.condition <= options.max_condition;
  est.quality.in_range = est.range_m <= options.max_range_m;
  est.quality.residual_consistent =
      options.noise_nT <= 0.0 || est.residual_rms_nT <= options.max_residual_ratio * options.noise_nT;
  return R::ok(est);
}

}  // namespace magtensor
