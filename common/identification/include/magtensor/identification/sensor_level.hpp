#pragma once
// Sensor-level calibration from a uniform-field manoeuvre (METHOD §6) and the
// reference-magnetometer baseline (Pei & Yeo). Building blocks exposed for tests.
#include <string>
#include <vector>

#include "magtensor/core/sensor_error.hpp"
#include "magtensor/core/types.hpp"

namespace magtensor {

// Scalar calibration of one sensor: the upper-triangular T (positive diagonal) and offset o with
// |T (B'_s − o)| = h for every sample, i.e. the ellipsoid fit (9 parameters; the correction is
// known up to a rotation, which T's triangular form pins). Solved with Ipopt on
//   min Σ_s r_s²,  r_s = (|T u_s − p|² − 1)/2,  u_s = B'_s / h,  p = T o / h
// (r_s ≈ |T(B'_s − o)|/h − 1; quadratic in (T, p), so gradient and Hessian are exact).
struct ScalarFit {
  Mat3 T = Mat3::Identity();
  Vec3 offset = Vec3::Zero();
  double residual_rms = 0.0;  // nT, RMS of |T(B' − o)| − h
  int rank = 0;               // of the 9-parameter Gauss-Newton Jacobian at the solution
  std::string status;
  int iterations = 0;
};
ScalarFit scalarCalibration(const std::vector<Vec3>& readings, double magnitude, const Mat3& T0,
                            const Vec3& offset0);

// Linear initialisations of the scalar fit.
// With the field vector known in the sensor frame per sample (u_s = R_sᵀ B_e):
//   B'_s = M u_s + c  (12 unknowns, linear least squares); returns the exact inverse correction.
// Throws IdentificationError if the design [u_s 1] has rank < 4 (`what` names the data).
SensorCorrection vectorFit(const std::vector<Vec3>& readings, const std::vector<Vec3>& field,
                           const std::string& what);
// Without it: algebraic ellipsoid fit (10 quadric coefficients, smallest right singular vector),
// scaled so that |T(B' − o)| = h. Throws IdentificationError if the quadric is not an ellipsoid.
SensorCorrection ellipsoidFit(const std::vector<Vec3>& readings, double magnitude,
                              const std::string& what);

// The rotation R minimising Σ |R from_s − to_s|² (Kabsch, via SVD; det R = +1), and the rank of
// the cross-covariance (≥ 2 means the rotation is determined).
Mat3 bestRotation(const std::vector<Vec3>& from, const std::vector<Vec3>& to, int* rank = nullptr);

// Upper-triangular T with positive diagonal and rotation Q such that M = Q T.
void rotationTriangular(const Mat3& M, Mat3& Q, Mat3& T);

}  // namespace magtensor
