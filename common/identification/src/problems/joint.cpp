// joint: manoeuvre rows (all 9 entries, §6) and target-window constraint rows (§5) in one
// bounded problem.
//
// Weighting. The two blocks have different error levels: manoeuvre rows only carry noise,
// whereas window rows also carry the model error of the constraints — G_ideal is the gradient
// averaged along the edges, symmetric and traceless only to O(L/R) (§2), tens of nT/m near the
// target. Rows are weighted by 1/σ of their block, with σ estimated from the block's RMS residual
// after an unweighted first pass (variance-component estimation, one iteration), floored at 1e-9
// of the block's RMS right-hand side so noise-free data stays finite.
#include <cmath>
#include <cstdio>

#include "../methods.hpp"
#include "magtensor/identification/bounded_least_squares.hpp"
#include "magtensor/identification/bounds.hpp"

namespace magtensor {

JointWeights jointWeights(const LinearProblem& manoeuvre, const LinearProblem& window) {
  LinearProblem first = manoeuvre.compressed();  // 36 rows, same normal equations
  first.append(window);
  const EfVector theta1 = analyseRank(first).minimumNorm();
  auto rms = [](const Eigen::VectorXd& v) { return std::sqrt(v.squaredNorm() / static_cast<double>(v.size())); };
  const double floor = 1e-9 * std::max(rms(manoeuvre.y), rms(window.y)) + 1e-300;
  JointWeights w;
  w.sigma_manoeuvre = std::max(manoeuvre.residualRms(theta1), floor);
  w.sigma_window = std::max(window.residualRms(theta1), floor);
  w.window_weight = w.sigma_manoeuvre / w.sigma_window;  // manoeuvre rows keep weight 1
  return w;
}

}  // namespace magtensor

namespace magtensor::detail {

Calibration joint(const IdentificationInput& in) {
  const std::string method = "joint";
  requireSamples(in.manoeuvre, 4, method, "manoeuvre");
  requireSamples(in.target_window, 1, method, "target-window");
  requireFinite(in.manoeuvre, "manoeuvre");
  requireFinite(in.target_window, "target window");
  requireAttitudeVariation(in.manoeuvre, method);
  const EfBounds bounds = efBounds(in.ranges, in.geometry);

  const LinearProblem manoeuvre = uniformFieldRows(in.geometry, in.manoeuvre);
  const LinearProblem window = seedConstraintRows(in.geometry, in.target_window);
  const LinearProblem manoeuvre_r = manoeuvre.compressed();  // 36 rows, same normal equations
  const JointWeights jw = jointWeights(manoeuvre, window);
  const double sigma_m = jw.sigma_manoeuvre, sigma_w = jw.sigma_window;
  const double window_weight = jw.window_weight;

  LinearProblem problem = manoeuvre_r;
  problem.append(window, window_weight);
  Calibration cal = solveLinearised(problem, bounds);
  const EfVector theta = cal.ef.toVector();
  const double ssq = std::pow(manoeuvre.residualRms(theta), 2) * static_cast<double>(manoeuvre.rows()) +
                     std::pow(window.residualRms(theta), 2) * static_cast<double>(window.rows());
  cal.residual_rms = std::sqrt(ssq / static_cast<double>(manoeuvre.rows() + window.rows()));  // unweighted
  cal.samples_used = in.manoeuvre.size() + in.target_window.size();
  char weights[200];
  std::snprintf(weights, sizeof weights,
                "; block sigmas manoeuvre %.3g, window %.3g nT/m, window rows weighted %.3g",
                sigma_m, sigma_w, window_weight);
  cal.solver_status += weights;
  return cal;
}

}  // namespace magtensor::detail
