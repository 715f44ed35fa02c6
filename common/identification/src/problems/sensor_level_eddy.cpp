// sensor-level-eddy (METHOD §10): the affine correction of every sensor and its eddy terms,
// jointly, from a continuous uniform-field manoeuvre. The problem (rows, checks) is defined
// here; the Ipopt call is solveBlockQuadratic() (ipopt_quadratic.cpp).
#include <cmath>
#include <cstdio>

#include "../methods.hpp"
#include "magtensor/identification/eddy.hpp"

namespace magtensor {

Eigen::Matrix<double, 7, 1> EddyDesign::regressor(int i, std::size_t s, const IdentificationInput& in) const {
  Eigen::Matrix<double, 7, 1> x;
  x << in.manoeuvre[s][i], -1.0, -rate[s];
  return x;
}

EddyDesign eddyDesign(const IdentificationInput& in, const std::string& method) {
  detail::requireSamples(in.manoeuvre, 30, method, "manoeuvre");
  detail::requireFinite(in.manoeuvre, "manoeuvre");
  detail::checkAttitudes(in, method);
  if (in.manoeuvre_attitude.empty() || !in.earth_field_world)
    throw IdentificationError(method + ": needs the navigation attitude of every manoeuvre sample and the "
                              "Earth-field vector (the eddy terms are fitted against the body-frame field and its rate)");
  if (!(in.sample_period_s > 0.0) || !std::isfinite(in.sample_period_s))
    throw IdentificationError(method + ": needs the sample period of the manoeuvre (got " +
                              std::to_string(in.sample_period_s) + " s)");
  if (!in.manoeuvre_sequence.empty() && in.manoeuvre_sequence.size() != in.manoeuvre.size())
    throw IdentificationError(method + ": " + std::to_string(in.manoeuvre_sequence.size()) +
                              " sequence numbers for " + std::to_string(in.manoeuvre.size()) + " manoeuvre samples");
  const std::size_t n = in.manoeuvre.size();
  EddyDesign d;
  d.sample_period_s = in.sample_period_s;
  for (std::size_t s = 0; s < n; ++s) d.field.push_back(in.manoeuvre_attitude[s].conjugate() * *in.earth_field_world);
  // A rate needs a continuous attitude: a step above 10° between samples is a held random
  // attitude (uniform_field_manoeuvre), not a turn.
  const double max_step = 10.0 * M_PI / 180.0;
  int history = 0;
  d.rate.assign(n, Vec3::Zero());
  d.used.assign(n, false);
  for (std::size_t s = 0; s < n; ++s) {
    const bool gap = s == 0 || (!in.manoeuvre_sequence.empty() &&
                                in.manoeuvre_sequence[s] != in.manoeuvre_sequence[s - 1] + 1);
    if (gap) history = 0;
    if (!gap) {
      const double step = in.manoeuvre_attitude[s].angularDistance(in.manoeuvre_attitude[s - 1]);
      if (step > max_step) {
        char buf[200];
        std::snprintf(buf, sizeof buf, ": the attitude changes by %.1f deg between manoeuvre samples %zu and %zu; "
                      "eddy terms need a continuous manoeuvre (at most 10 deg a sample)", step * 180.0 / M_PI, s - 1, s);
        throw IdentificationError(method + buf);
      }
    }
    const int order = std::min(history, kEddyDerivativeOrder);
    const auto& w = backwardDifferenceWeights(order);
    Vec3 v = Vec3::Zero();
    for (int j = 0; j <= order; ++j) v += w[static_cast<std::size_t>(j)] * d.field[s - static_cast<std::size_t>(j)];
    d.rate[s] = v / in.sample_period_s;
    d.used[s] = order == kEddyDerivativeOrder;
    ++history;
  }
  for (int i = 0; i < kSensorCount; ++i) {
    d.normal[i].setZero();
    d.rhs[i].setZero();
  }
  for (std::size_t s = 0; s < n; ++s) {
    if (!d.used[s]) continue;
    ++d.rows;
    for (int i = 0; i < kSensorCount; ++i) {
      const auto x = d.regressor(i, s, in);
      d.normal[i] += x * x.transpose();
      d.rhs[i] += x * d.field[s].transpose();
    }
  }
  if (d.rows < 30)
    throw IdentificationError(method + ": only " + std::to_string(d.rows) +
                              " manoeuvre samples have a full-order rate estimate (need 30)");
  return d;
}

namespace detail {

Calibration sensorLevelEddy(const IdentificationInput& in) {
  const std::string method = "sensor-level-eddy";
  const EddyDesign d = eddyDesign(in, method);
  // Column scaling (B' ~ 5e4 nT, 1, d ~ 1e3 nT/s) so the blocks are O(1); rank per sensor from
  // the singular values of the scaled design (eigenvalues of the scaled normal matrix).
  std::vector<Eigen::MatrixXd> blocks;
  Eigen::VectorXd g(kSensorCount * 21);
  std::array<Eigen::Matrix<double, 7, 1>, kSensorCount> scale;
  Calibration cal;
  cal.kind = CalibrationKind::SensorLevel;
  cal.parameter_count = kSensorCount * 21;
  std::string missing;
  for (int i = 0; i < kSensorCount; ++i) {
    scale[i] = d.normal[i].diagonal().cwiseSqrt().cwiseInverse();
    const Mat7 H = scale[i].asDiagonal() * d.normal[i] * scale[i].asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Mat7> eig(H);
    int r = 0;
    for (int k = 0; k < 7; ++k)
      if (eig.eigenvalues()[k] > kRankRelativeTolerance * kRankRelativeTolerance * eig.eigenvalues().maxCoeff()) ++r;
    if (r < 7) missing += (missing.empty() ? "" : ", ") + std::string("sensor ") + std::to_string(i + 1);
    cal.rank += 3 * r;
    for (int row = 0; row < 3; ++row) {
      blocks.push_back(H);
      g.segment<7>(21 * i + 7 * row) = scale[i].asDiagonal() * d.rhs[i].col(row);
    }
  }
  if (!missing.empty())
    throw IdentificationError(method + ": the manoeuvre does not separate field, offset and rate for " + missing +
                              " (vary heading, pitch and roll, with changing turn rates)");
  const QuadraticSolution sol = solveBlockQuadratic(blocks, g);
  double sum = 0.0;
  for (int i = 0; i < kSensorCount; ++i) {
    Mat3 A, E;
    Vec3 a;
    for (int row = 0; row < 3; ++row) {
      const Eigen::Matrix<double, 7, 1> th = scale[i].cwiseProduct(sol.x.segment<7>(21 * i + 7 * row));
      A.row(row) = th.head<3>().transpose();
      a[row] = th[3];
      E.row(row) = th.tail<3>().transpose();
    }
    cal.sensors[i].M = A;
    cal.sensors[i].offset = A.partialPivLu().solve(a);
    cal.eddy[i] = E;
    for (std::size_t s = 0; s < in.manoeuvre.size(); ++s)
      if (d.used[s]) sum += (A * in.manoeuvre[s][i] - a - E * d.rate[s] - d.field[s]).squaredNorm();
  }
  cal.eddy_sample_period_s = d.sample_period_s;
  cal.residual_rms = std::sqrt(sum / static_cast<double>(kSensorCount * d.rows));
  cal.samples_used = d.rows;
  cal.iterations = sol.iterations;
  cal.pinning = "none needed: the frame is the navigation frame (vector fit against attitude and Earth field)";
  cal.solver_status = "Ipopt " + sol.status + " (84-parameter quadratic, exact Hessian); residual is the vector misfit in nT";
  return cal;
}

}  // namespace detail
}  // namespace magtensor
