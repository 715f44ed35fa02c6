#include "methods.hpp"

namespace magtensor::detail {

Calibration solveLinearised(const LinearProblem& problem, const EfBounds& bounds) {
  const RankAnalysis analysis = analyseRank(problem);
  const BoundedSolution sol = solveBoundedLeastSquares(analysis, bounds);
  Calibration cal;
  cal.kind = CalibrationKind::Linearised;
  cal.ef = EfParameters::fromVector(sol.theta);
  fillRank(cal, analysis);
  cal.residual_rms = problem.residualRms(sol.theta);
  cal.solver_status = describe(sol);
  cal.iterations = sol.iterations;
  return cal;
}

}  // namespace magtensor::detail
