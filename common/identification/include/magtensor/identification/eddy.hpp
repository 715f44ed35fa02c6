#pragma once
// The eddy method (METHOD §10): per-sensor affine correction plus eddy terms, identified from a
// continuous uniform-field manoeuvre jointly for all sensors. Its design is exposed for the
// Cramér–Rao floor (evaluation) and for tests.
//
// Model, per sensor i and manoeuvre sample s:
//   u_s = A_i B'_(i,s) − a_i − E_i d_s          (offset o_i = A_i⁻¹ a_i)
// u_s = R_sᵀ B_e the body-frame Earth field from the navigation attitude, d_s the backward
// difference (calibration.hpp, order growing to 4) of u over the sample period. Regressors
// x_s = (B'_(i,s), −1, −d_s); one row per field component r, unknowns θ_(i,r) = (A_i row r,
// a_i[r], E_i row r): 7 per row, 21 per sensor, 84 in all. Compensation uses the same difference
// of the corrected field itself (EddyFilter), so it needs only the raw stream.
#include <array>
#include <vector>

#include <Eigen/Dense>

#include "magtensor/identification/identify.hpp"

namespace magtensor {

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Mat73 = Eigen::Matrix<double, 7, 3>;

struct EddyDesign {
  double sample_period_s = 0.0;
  std::vector<Vec3> field;      // u_s per manoeuvre sample
  std::vector<Vec3> rate;       // d_s per manoeuvre sample
  std::vector<bool> used;       // rows entering the fit (full-order derivative, no gap behind)
  std::array<Mat7, kSensorCount> normal;  // Σ_s x xᵀ over used samples
  std::array<Mat73, kSensorCount> rhs;    // Σ_s x u_sᵀ
  std::size_t rows = 0;                   // used samples
  Eigen::Matrix<double, 7, 1> regressor(int sensor, std::size_t s, const IdentificationInput& in) const;
};

// Throws IdentificationError naming what is missing (attitudes, Earth field, sample period, a
// continuous manoeuvre: attitude steps above 10° between samples are not rates).
EddyDesign eddyDesign(const IdentificationInput& input, const std::string& method);

}  // namespace magtensor
