// The refinement solved with Ceres (Levenberg–Marquardt, dense QR): one cost function holding
// the whole window's 3N residuals over the one 9-parameter block θ = (x0, m, b). Model:
// DipoleFitProblem::pointTerms().
#include <ceres/ceres.h>

#include <algorithm>

#include "refinement_solvers.hpp"

namespace magtensor::detail {
namespace {

class WindowCost final : public ceres::CostFunction {
 public:
  explicit WindowCost(const DipoleFitProblem& p) : p_(p) {
    set_num_residuals(static_cast<int>(p.residualCount()));
    mutable_parameter_block_sizes()->push_back(kFitParameterCount);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const FitVector theta = Eigen::Map<const FitVector>(parameters[0]);
    double* jac = jacobians != nullptr ? jacobians[0] : nullptr;
    using RowJacobian = Eigen::Matrix<double, 3, kFitParameterCount, Eigen::RowMajor>;
    for (std::size_t i = 0; i < p_.points().size(); ++i) {
      const auto t = p_.pointTerms(i, theta, jac != nullptr);
      Eigen::Map<Vec3>(residuals + 3 * i) = t.residual;
      if (jac != nullptr) {
        Eigen::Map<RowJacobian> j(jac + 3 * i * kFitParameterCount);  // Ceres: row-major
        j.block<3, 3>(0, 0) = t.d_position;
        j.block<3, 3>(0, 3) = t.d_moment;
        j.block<3, 3>(0, 6) = -Mat3::Identity();
      }
    }
    return true;  // Ceres checks the arrays for non-finite values itself
  }

 private:
  const DipoleFitProblem& p_;
};

}  // namespace

SolverOutcome solveWithCeres(const DipoleFitProblem& problem, const RefinementOptions& options) {
  FitVector theta = problem.reference();
  WindowCost cost(problem);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(po);
  cp.AddResidualBlock(&cost, nullptr, theta.data());
  const FitVector lo = problem.lowerBounds();
  const FitVector hi = problem.upperBounds();
  for (int i = 0; i < 3; ++i) {  // the position box; moment and background are free
    cp.SetParameterLowerBound(theta.data(), i, lo[i]);
    cp.SetParameterUpperBound(theta.data(), i, hi[i]);
  }
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  // Ceres scales the Jacobian's columns itself (jacobi_scaling). Stop on the step: 1e-10 of
  // |θ| (dominated by |m| ≈ 10⁶ A·m²) is far below a millimetre and 1 A·m². The relative cost
  // change cannot be resolved much below 1e-9 (residuals ≈ noise are differences of 5·10⁴ nT
  // fields): asking for options.tolerance (1e-10) there only adds rejected steps.
  so.function_tolerance = std::max(options.tolerance, 1e-9);
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = options.tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &cp, &summary);

  SolverOutcome out;
  out.theta = theta;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;  // entry 0 is the start
  out.evaluations = summary.num_residual_evaluations;
  out.status = std::string("ceres ") + ceres::TerminationTypeToString(summary.termination_type);
  return out;
}

}  // namespace magtensor::detail
