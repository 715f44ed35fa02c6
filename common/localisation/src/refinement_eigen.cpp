// The refinement solved with Eigen's unsupported LevenbergMarquardt (a port of MINPACK's
// lmder: column-pivoting QR, automatic column scaling). No bounds: the position box of the
// other solvers is only a safeguard. Model: DipoleFitProblem::pointTerms().
#include <unsupported/Eigen/LevenbergMarquardt>

#include "refinement_solvers.hpp"

namespace magtensor::detail {
namespace {

struct WindowFunctor : Eigen::DenseFunctor<double> {
  explicit WindowFunctor(const DipoleFitProblem& p)
      : Eigen::DenseFunctor<double>(kFitParameterCount, static_cast<int>(p.residualCount())),
        p(p) {}
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    const FitVector theta = x;
    for (std::size_t i = 0; i < p.points().size(); ++i)
      f.segment<3>(3 * i) = p.pointTerms(i, theta, false).residual;
    return f.allFinite() ? 0 : -1;  // negative: MINPACK stops (UserAsked)
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& j) const {
    const FitVector theta = x;
    for (std::size_t i = 0; i < p.points().size(); ++i) {
      const auto t = p.pointTerms(i, theta, true);
      j.block<3, 3>(3 * i, 0) = t.d_position;
      j.block<3, 3>(3 * i, 3) = t.d_moment;
      j.block<3, 3>(3 * i, 6) = -Mat3::Identity();
    }
    return j.allFinite() ? 0 : -1;
  }
  const DipoleFitProblem& p;
};

const char* statusName(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case NotStarted: return "NotStarted";
    case Running: return "Running";
    case ImproperInputParameters: return "ImproperInputParameters";
    case RelativeReductionTooSmall: return "RelativeReductionTooSmall";
    case RelativeErrorTooSmall: return "RelativeErrorTooSmall";
    case RelativeErrorAndReductionTooSmall: return "RelativeErrorAndReductionTooSmall";
    case CosinusTooSmall: return "CosinusTooSmall";
    case TooManyFunctionEvaluation: return "TooManyFunctionEvaluation";
    case FtolTooSmall: return "FtolTooSmall";
    case XtolTooSmall: return "XtolTooSmall";
    case GtolTooSmall: return "GtolTooSmall";
    case UserAsked: return "UserAsked";
  }
  return "unknown";
}

}  // namespace

SolverOutcome solveWithEigenLevenbergMarquardt(const DipoleFitProblem& problem,
                                               const RefinementOptions& options) {
  WindowFunctor f(problem);
  Eigen::LevenbergMarquardt<WindowFunctor> lm(f);
  lm.setFtol(options.tolerance);
  lm.setXtol(options.tolerance);
  lm.setGtol(0.0);
  // MINPACK counts function evaluations; an iteration takes one or more.
  lm.setMaxfev(2 * options.max_iterations);
  Eigen::VectorXd x = problem.reference();
  const auto status = lm.minimize(x);
  using namespace Eigen::LevenbergMarquardtSpace;
  SolverOutcome out;
  out.theta = x;
  out.iterations = static_cast<int>(lm.njev());
  out.evaluations = static_cast<int>(lm.nfev());
  // 6–8: the tolerance cannot be met in double precision, i.e. no further reduction possible.
  const bool stopped_at_optimum =
      status == RelativeReductionTooSmall || status == RelativeErrorTooSmall ||
      status == RelativeErrorAndReductionTooSmall || status == CosinusTooSmall ||
      status == FtolTooSmall || status == XtolTooSmall || status == GtolTooSmall;
  out.converged = stopped_at_optimum && out.iterations <= options.max_iterations;
  out.status = std::string("eigen-lm ") + statusName(status);
  return out;
}

}  // namespace magtensor::detail
