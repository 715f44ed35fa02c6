#pragma once
// Tolles–Lawson-style per-sensor baseline (METHOD §10), as done for aeromagnetic compensation but
// on each vector sensor: the interference of sensor i is modelled from that sensor's own reading,
//   B'_i − u = c_i + P_i B'_i + Q_i Ḃ'_i     (permanent, induced, eddy terms)
// with Ḃ'_i the backward difference (order 4, calibration.hpp) of its raw reading, fitted on the
// manoeuvre against u = Rᵀ B_e (navigation) by ridge-regularised least squares, and removed:
//   B̂_i = B'_i − (c_i + P_i B'_i + Q_i Ḃ'_i).
// It needs no separate sensor-error model (the affine part absorbs it, §10). An evaluator
// baseline, not a Calibration: it does not go over DDS.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "magtensor/core/geometry.hpp"
#include "magtensor/identification/identify.hpp"

namespace magtensor {

using TollesLawsonRegressor = Eigen::Matrix<double, 7, 1>;  // (1, B'_i, Ḃ'_i)

struct TollesLawsonFit {
  std::array<Eigen::Matrix<double, 7, 3>, kSensorCount> coefficients;  // rows: 1, B'(3), Ḃ'(3)
  // Closed-form covariance of each column of coefficients[i] per unit residual variance (the
  // ridge estimate θ = S H⁻¹ S Xᵀy, H = S XᵀX S + λI: Cov = σ² S H⁻¹ (H − λI) H⁻¹ S); floor.hpp.
  std::array<Eigen::Matrix<double, 7, 7>, kSensorCount> unit_covariance;
  double sample_period_s = 0.0;
  double ridge = 0.0;          // λ, relative to the unit diagonal of the column-scaled normal matrix
  double residual_rms = 0.0;   // nT, on the manoeuvre
  std::size_t samples_used = 0;
};

// λ = 1e-6: ridge in the column-scaled coordinates (unit diagonal); see METHOD §10 for its effect.
constexpr double kTollesLawsonRidge = 1e-6;

// Throws IdentificationError naming what is missing (attitudes, Earth field, sample period).
TollesLawsonFit fitTollesLawson(const IdentificationInput& input, double ridge = kTollesLawsonRidge);

// Regressors of every sensor at every sample of a contiguous run of raw samples (the first
// samples use lower-order differences), as the fit and the compensation use them.
std::vector<std::array<TollesLawsonRegressor, kSensorCount>> tollesLawsonRegressors(
    const std::vector<SensorVectors>& raw, double sample_period_s);

// Compensates a contiguous run of raw samples (the first samples use lower-order differences).
std::vector<Mat3> compensateTollesLawson(const TollesLawsonFit& fit, const Tetrahedron& geometry,
                                         const std::vector<SensorVectors>& raw);

}  // namespace magtensor
