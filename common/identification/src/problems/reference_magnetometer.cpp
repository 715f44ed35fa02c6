// reference-magnetometer: the paper's baseline (Pei & Yeo, METHOD §6). Affine maps of sensors
// 2-4 onto sensor 1 from the manoeuvre, B'_1 ≈ P_i B'_i + q_i (linear least squares, 12 unknowns
// each); sensor 1 stays uncorrected, so its own errors remain. As a SensorCorrection:
// M = P_i, offset = −P_i⁻¹ q_i.
#include <cmath>

#include "../methods.hpp"

namespace magtensor::detail {

Calibration referenceMagnetometer(const IdentificationInput& in) {
  const std::string method = "reference-magnetometer";
  requireSamples(in.manoeuvre, 4, method, "manoeuvre");
  requireFinite(in.manoeuvre, "manoeuvre");
  requireAttitudeVariation(in.manoeuvre, method);
  const auto n = static_cast<Eigen::Index>(in.manoeuvre.size());

  Calibration cal;
  cal.kind = CalibrationKind::SensorLevel;
  cal.parameter_count = 12 * (kSensorCount - 1);
  Eigen::MatrixXd Y(n, 3);
  for (Eigen::Index s = 0; s < n; ++s) Y.row(s) = in.manoeuvre[static_cast<std::size_t>(s)][0].transpose();
  double sum = 0.0;
  for (int i = 1; i < kSensorCount; ++i) {
    Eigen::MatrixXd X(n, 4);
    for (Eigen::Index s = 0; s < n; ++s) X.row(s) << in.manoeuvre[static_cast<std::size_t>(s)][i].transpose(), 1.0;
    Eigen::VectorXd scale(4);
    for (int c = 0; c < 4; ++c) scale[c] = 1.0 / X.col(c).norm();
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X * scale.asDiagonal());
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(X * scale.asDiagonal());
    const Eigen::VectorXd sv = svd.singularValues();
    int r = 0;
    for (Eigen::Index k = 0; k < sv.size(); ++k)
      if (sv[k] > kRankRelativeTolerance * sv[0]) ++r;
    if (r < 4)
      throw IdentificationError(method + ": sensor " + std::to_string(i + 1) +
                                " readings and 1 span rank " + std::to_string(r) + " of 4 (" +
                                (r <= 1 ? "a single attitude" : "the field stays in a plane: rotation about one axis only") +
                                "); vary heading, pitch and roll");
    cal.rank += 3 * r;
    const Eigen::MatrixXd W = scale.asDiagonal() * qr.solve(Y);  // X [Pᵀ; qᵀ] = Y
    const Mat3 P = W.topRows(3).transpose();
    const Vec3 q = W.row(3).transpose();
    cal.sensors[i].M = P;
    cal.sensors[i].offset = -P.inverse() * q;
    sum += (X * W - Y).squaredNorm();
  }
  cal.residual_rms = std::sqrt(sum / static_cast<double>((kSensorCount - 1) * n));
  cal.samples_used = in.manoeuvre.size();
  cal.pinning = "none needed; sensor 1 is the reference and is not corrected (its own errors remain)";
  cal.solver_status = "linear least squares (column-pivoted Householder QR)";
  return cal;
}

}  // namespace magtensor::detail
