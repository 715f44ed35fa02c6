// The refinement's common part: posing the problem, choosing the solver, covariance and
// quality. Problem definition: refinement_problem.cpp; solver calls: refinement_*.cpp.
#include "magtensor/localisation/refinement.hpp"

#include <cmath>
#include <limits>

#include "refinement_solvers.hpp"

namespace magtensor {

const char* toString(RefinementSolver s) {
  switch (s) {
    case RefinementSolver::Ceres: return "ceres";
    case RefinementSolver::EigenLevenbergMarquardt: return "eigen-lm";
    case RefinementSolver::Ipopt: return "ipopt";
    case RefinementSolver::IpoptPersistent: return "ipopt-persistent";
  }
  return "unknown";
}

bool parseRefinementSolver(const std::string& name, RefinementSolver& out) {
  for (const auto s : {RefinementSolver::Ceres, RefinementSolver::EigenLevenbergMarquardt,
                       RefinementSolver::Ipopt, RefinementSolver::IpoptPersistent})
    if (name == toString(s)) {
      out = s;
      return true;
    }
  return false;
}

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

Result<RefinedEstimate> DipoleRefiner::refine(const std::vector<ArrayObservation>& window,
                                              const Tetrahedron& geometry, const Dipole& initial,
                                              const Vec3& background_initial) {
  return refine(window, geometry, std::vector<FitVector>{packFit(initial, background_initial)});
}

Result<RefinedEstimate> DipoleRefiner::refine(const std::vector<ArrayObservation>& window,
                                              const Tetrahedron& geometry,
                                              const std::vector<FitVector>& starts) {
  const RefinementOptions& options = options_;
  using R = Result<RefinedEstimate>;
  if (window.empty()) return R::refused("refinement: empty window");
  if (starts.empty()) return R::refused("refinement: no initial estimate");
  for (const auto& s : starts)
    if (!s.allFinite()) return R::refused("refinement: initial estimate not finite");
  std::vector<FitPoint> points = fitPoints(window, geometry);
  for (const auto& p : points)
    if (!p.field_world.allFinite() || !p.position_world.allFinite())
      return R::refused("refinement: window holds a non-finite reading");

  DipoleFitProblem problem(std::move(points), starts.front(), options_.position_box_m);
  std::size_t best = 0;
  if (starts.size() > 1) {
    double best_cost = problem.objective(starts.front());
    for (std::size_t k = 1; k < starts.size(); ++k) {
      const double c = problem.objective(starts[k]);
      if (c < best_cost) {
        best_cost = c;
        best = k;
      }
    }
    if (best != 0) problem.setReference(starts[best]);
  }
  const FitVector& start = starts[best];
  detail::SolverOutcome solved;
  switch (options_.solver) {
    case RefinementSolver::Ceres: solved = detail::solveWithCeres(problem, options_); break;
    case RefinementSolver::EigenLevenbergMarquardt:
      solved = detail::solveWithEigenLevenbergMarquardt(problem, options_);
      break;
    case RefinementSolver::Ipopt: solved = detail::solveWithIpopt(problem, options_, nullptr); break;
    case RefinementSolver::IpoptPersistent:
      solved = detail::solveWithIpopt(problem, options_, &state_);
      break;
  }

  RefinedEstimate est;
  est.solver_status = solved.status;
  est.iterations = solved.iterations;
  est.evaluations = solved.evaluations;
  est.window_samples = window.size();
  est.start_used = best;
  FitVector theta = solved.theta.allFinite() ? solved.theta : start;
  est.dipole = fitDipole(theta);
  est.background_world = fitBackground(theta);

  // Uncertainty from the Jacobian at the solution, via the column-scaled J (better conditioned).
  Eigen::VectorXd rho;
  const FitJacobian j = problem.jacobian(theta, rho);
  FitVector s;
  for (int c = 0; c < kFitParameterCount; ++c) {
    const double n = j.col(c).norm();
    s[c] = (std::isfinite(n) && n > 0.0) ? 1.0 / n : 1.0;
  }
  const FitMatrix nu = s.asDiagonal() * (j.transpose() * j) * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<FitMatrix> eig(nu);
  const double e_min = eig.eigenvalues().minCoeff();
  const double e_max = eig.eigenvalues().maxCoeff();
  est.condition = e_min > 0.0 ? e_max / e_min : std::numeric_limits<double>::infinity();
  const double dof = static_cast<double>(problem.residualCount()) - kFitParameterCount;
  est.residual_rms_nT = dof > 0 ? std::sqrt(rho.squaredNorm() / dof) : 0.0;
  est.sigma_nT = options.noise_nT > 0.0 ? options.noise_nT : est.residual_rms_nT;
  if (e_min > 0.0) {
    const FitMatrix inv = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                          eig.eigenvectors().transpose();
    est.covariance = est.sigma_nT * est.sigma_nT * (s.asDiagonal() * inv * s.asDiagonal());
    const FitVector sd = est.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    est.position_sigma_m = sd.segment<3>(0);
    est.moment_sigma = sd.segment<3>(3);
    est.background_sigma_nT = sd.segment<3>(6);
  }
  est.range_m = (window.back().pose.toWorld(geometry.centroid()) - est.dipole.position).norm();

  est.quality.converged = solved.converged;
  est.quality.well_conditioned = std::isfinite(est.condition) && est.condition <= options.max_condition;
  est.quality.in_range = est.range_m <= options.max_range_m;
  est.quality.residual_consistent =
      options.noise_nT <= 0.0 || est.residual_rms_nT <= options.max_residual_ratio * options.noise_nT;
  return R::ok(est);
}

Result<RefinedEstimate> refineDipole(const std::vector<ArrayObservation>& window,
                                     const Tetrahedron& geometry, const Dipole& initial,
                                     const Vec3& background_initial,
                                     const RefinementOptions& options) {
  DipoleRefiner refiner(options);
  return refiner.refine(window, geometry, initial, background_initial);
}

}  // namespace magtensor
