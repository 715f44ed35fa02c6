// Tolles–Lawson-style per-sensor baseline (tolles_lawson.hpp, METHOD §10).
#include "magtensor/evaluation/tolles_lawson.hpp"

#include <cmath>

#include "magtensor/core/calibration.hpp"

namespace magtensor {
namespace {

using Vec7 = Eigen::Matrix<double, 7, 1>;

// Backward difference of a sequence at index k, order min(k, 4).
Vec3 rateAt(const std::vector<Vec3>& x, std::size_t k, double dt) {
  const int order = static_cast<int>(std::min<std::size_t>(k, kEddyDerivativeOrder));
  const auto& w = backwardDifferenceWeights(order);
  Vec3 v = Vec3::Zero();
  for (int j = 0; j <= order; ++j) v += w[static_cast<std::size_t>(j)] * x[k - static_cast<std::size_t>(j)];
  return v / dt;
}

Vec7 regressor(const Vec3& b, const Vec3& rate) {
  Vec7 x;
  x << 1.0, b, rate;
  return x;
}

}  // namespace

TollesLawsonFit fitTollesLawson(const IdentificationInput& in, double ridge) {
  const std::string what = "tolles-lawson";
  if (in.manoeuvre.size() < 30)
    throw IdentificationError(what + ": too few manoeuvre samples: " + std::to_string(in.manoeuvre.size()) + " (need 30)");
  if (in.manoeuvre_attitude.size() != in.manoeuvre.size() || !in.earth_field_world)
    throw IdentificationError(what + ": needs the navigation attitude of every manoeuvre sample and the Earth-field vector");
  if (!(in.sample_period_s > 0.0))
    throw IdentificationError(what + ": needs the sample period of the manoeuvre");
  TollesLawsonFit fit;
  fit.sample_period_s = in.sample_period_s;
  fit.ridge = ridge;
  const std::size_t n = in.manoeuvre.size();
  double sum = 0.0;
  for (int i = 0; i < kSensorCount; ++i) {
    std::vector<Vec3> b;
    for (const auto& s : in.manoeuvre) b.push_back(s[i]);
    Eigen::Matrix<double, 7, 7> N = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 3> R = Eigen::Matrix<double, 7, 3>::Zero();
    std::vector<Vec7> xs(n);
    std::vector<Vec3> ys(n);
    for (std::size_t s = kEddyDerivativeOrder; s < n; ++s) {
      xs[s] = regressor(b[s], rateAt(b, s, in.sample_period_s));
      ys[s] = b[s] - in.manoeuvre_attitude[s].conjugate() * *in.earth_field_world;
      N += xs[s] * xs[s].transpose();
      R += xs[s] * ys[s].transpose();
    }
    const Vec7 scale = N.diagonal().cwiseSqrt().cwiseInverse();
    Eigen::Matrix<double, 7, 7> H = scale.asDiagonal() * N * scale.asDiagonal();
    H.diagonal().array() += ridge;
    const auto ldlt = H.ldlt();
    fit.coefficients[i] = scale.asDiagonal() * ldlt.solve(scale.asDiagonal() * R);
    const Eigen::Matrix<double, 7, 7> Hinv = ldlt.solve(Eigen::Matrix<double, 7, 7>::Identity());
    Eigen::Matrix<double, 7, 7> unridged = H;
    unridged.diagonal().array() -= ridge;
    fit.unit_covariance[i] = scale.asDiagonal() * Hinv * unridged * Hinv * scale.asDiagonal();
    for (std::size_t s = kEddyDerivativeOrder; s < n; ++s)
      sum += (ys[s] - fit.coefficients[i].transpose() * xs[s]).squaredNorm();
  }
  fit.samples_used = n - kEddyDerivativeOrder;
  fit.residual_rms = std::sqrt(sum / static_cast<double>(kSensorCount * fit.samples_used));
  return fit;
}

std::vector<std::array<TollesLawsonRegressor, kSensorCount>> tollesLawsonRegressors(
    const std::vector<SensorVectors>& raw, double sample_period_s) {
  std::array<std::vector<Vec3>, kSensorCount> b;
  for (const auto& s : raw)
    for (int i = 0; i < kSensorCount; ++i) b[i].push_back(s[i]);
  std::vector<std::array<TollesLawsonRegressor, kSensorCount>> out(raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k)
    for (int i = 0; i < kSensorCount; ++i) out[k][i] = regressor(b[i][k], rateAt(b[i], k, sample_period_s));
  return out;
}

std::vector<Mat3> compensateTollesLawson(const TollesLawsonFit& fit, const Tetrahedron& geometry,
                                         const std::vector<SensorVectors>& raw) {
  const auto x = tollesLawsonRegressors(raw, fit.sample_period_s);
  std::vector<Mat3> out;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    SensorVectors corrected;
    for (int i = 0; i < kSensorCount; ++i) corrected[i] = raw[k][i] - fit.coefficients[i].transpose() * x[k][i];
    out.push_back(geometry.gradient(corrected));
  }
  return out;
}

}  // namespace magtensor
