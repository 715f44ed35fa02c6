#include "magtensor/core/sensor_error.hpp"

namespace magtensor {

Mat3 errorMatrixK(const SensorErrors& e) {
  const double psi = e.nonorthogonality.x(), theta = e.nonorthogonality.y(),
               phi = e.nonorthogonality.z();
  const double alpha = e.misalignment.x(), beta = e.misalignment.y(), gamma = e.misalignment.z();
  Mat3 K;  // §3
  K << e.scale.x(), phi + alpha, theta - gamma,  //
      -alpha, e.scale.y(), beta + psi,           //
      gamma, -beta, e.scale.z();
  return K;
}

Mat3 misalignmentMatrix(const Vec3& m) {
  const double alpha = m.x(), beta = m.y(), gamma = m.z();
  Mat3 R;  // §3, with the paper's "−g" read as −γ
  R << 1.0, alpha, -gamma,  //
      -alpha, 1.0, beta,    //
      gamma, -beta, 1.0;
  return R;
}

Vec3 errorOffsetC(const SensorErrors& e) { return misalignmentMatrix(e.misalignment) * e.offset; }

SensorResponse SensorResponse::fromErrors(const SensorErrors& e) {
  return SensorResponse{Mat3::Identity() + errorMatrixK(e), errorOffsetC(e)};
}

SensorCorrection SensorCorrection::inverseOf(const SensorResponse& r) {
  // B' = M B + c  ⇒  B = M⁻¹ (B' − c)
  return SensorCorrection{r.M.inverse(), r.c};
}

}  // namespace magtensor
