#include "magtensor/localisation/pair_fit.hpp"

#include <cmath>
#include <limits>
#include <unsupported/Eigen/LevenbergMarquardt>

namespace magtensor {
namespace {

FitVector singleTheta(const PairVector& t, int k) {
  FitVector s;
  s << t.segment<6>(6 * k), Vec3::Zero();
  return s;
}

struct PairFunctor : Eigen::DenseFunctor<double> {
  explicit PairFunctor(const DipolePairProblem& p)
      : Eigen::DenseFunctor<double>(kPairParameterCount, static_cast<int>(p.residualCount())), p(p) {}
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    p.evaluate(x, f, nullptr);
    return f.allFinite() ? 0 : -1;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& j) const {
    Eigen::VectorXd f;
    p.evaluate(x, f, &j);
    return j.allFinite() ? 0 : -1;
  }
  const DipolePairProblem& p;
};

}  // namespace

DipolePairProblem::DipolePairProblem(std::vector<FitPoint> points)
    : single_(std::move(points), FitVector::Zero(), 0.0) {}

void DipolePairProblem::evaluate(const PairVector& theta, Eigen::VectorXd& rho, Eigen::MatrixXd* j) const {
  const std::size_t n = single_.points().size();
  rho.resize(static_cast<Eigen::Index>(3 * n));
  if (j) j->resize(static_cast<Eigen::Index>(3 * n), kPairParameterCount);
  const FitVector a = singleTheta(theta, 0), b = singleTheta(theta, 1);
  const Vec3 background = theta.segment<3>(12);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ta = single_.pointTerms(i, a, j != nullptr);
    const auto tb = single_.pointTerms(i, b, j != nullptr);
    rho.segment<3>(3 * i) = ta.residual + tb.residual - single_.points()[i].field_world - background;
    if (j) {
      j->block<3, 3>(3 * i, 0) = ta.d_position;
      j->block<3, 3>(3 * i, 3) = ta.d_moment;
      j->block<3, 3>(3 * i, 6) = tb.d_position;
      j->block<3, 3>(3 * i, 9) = tb.d_moment;
      j->block<3, 3>(3 * i, 12) = -Mat3::Identity();
    }
  }
}

DipolePairFit fitDipolePair(const std::vector<ArrayObservation>& window, const Tetrahedron& geometry,
                            const std::vector<PairVector>& starts, int max_iterations) {
  const DipolePairProblem problem(fitPoints(window, geometry));
  DipolePairFit best;
  best.residual_rms_nT = std::numeric_limits<double>::infinity();
  const double dof = std::max<double>(1.0, static_cast<double>(problem.residualCount()) - kPairParameterCount);
  for (const auto& start : starts) {
    PairFunctor f(problem);
    Eigen::LevenbergMarquardt<PairFunctor> lm(f);
    lm.setFtol(1e-10);
    lm.setXtol(1e-10);
    lm.setGtol(0.0);
    lm.setMaxfev(2 * max_iterations);
    Eigen::VectorXd x = start;
    const auto status = lm.minimize(x);
    Eigen::VectorXd rho;
    problem.evaluate(x, rho, nullptr);
    const double rms = std::sqrt(rho.squaredNorm() / dof);
    if (!(rms < best.residual_rms_nT)) continue;
    using namespace Eigen::LevenbergMarquardtSpace;
    best.first = Dipole{x.segment<3>(0), x.segment<3>(3)};
    best.second = Dipole{x.segment<3>(6), x.segment<3>(9)};
    best.background_world = x.segment<3>(12);
    best.residual_rms_nT = rms;
    best.iterations = static_cast<int>(lm.njev());
    best.converged = status != TooManyFunctionEvaluation && status != ImproperInputParameters &&
                     status != UserAsked && status != NotStarted && status != Running;
    best.status = "eigen-lm status " + std::to_string(static_cast<int>(status));
  }
  return best;
}

}  // namespace magtensor
