// sensor-level: per-sensor calibration from the uniform-field manoeuvre (METHOD §6).
//  1. Linear initialisation per sensor: vector fit B'_s = M R_sᵀB_e + c when the Earth field and
//     the navigation attitude are known, else the algebraic ellipsoid fit.
//  2. Scalar calibration with Ipopt: |T_i(B'_i − o_i)| = |B_e| (9 parameters, T upper triangular).
//  3. Inter-sensor alignment: the rotation R_i (i = 2..4) taking T_i(B'_i − o_i) onto sensor 1's.
//  4. The array's common rotation Q against the navigation attitude and the Earth field.
// Result: B̂_i = Q R_i T_i (B'_i − o_i). Differencing corrected sensors has no §4 linearisation
// term. Parameters: 12 per sensor (M row-major, then offset), 48 in all.
#include <cmath>
#include <cstdio>

#include "../methods.hpp"
#include "magtensor/identification/sensor_level.hpp"

namespace magtensor {
namespace {

// Column-scaled SVD rank of a design matrix.
int designRank(const Eigen::MatrixXd& X) {
  Eigen::VectorXd scale(X.cols());
  for (Eigen::Index c = 0; c < X.cols(); ++c) scale[c] = X.col(c).norm() > 0 ? 1.0 / X.col(c).norm() : 1.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(X * scale.asDiagonal());
  const Eigen::VectorXd sv = svd.singularValues();
  int r = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv[i] > kRankRelativeTolerance * sv[0]) ++r;
  return r;
}

}  // namespace

void rotationTriangular(const Mat3& M, Mat3& Q, Mat3& T) {
  const Eigen::HouseholderQR<Mat3> qr(M);
  Q = qr.householderQ();
  T = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int i = 0; i < 3; ++i)
    if (T(i, i) < 0.0) {  // make the diagonal positive: M = (Q D)(D T), D = diag(±1)
      T.row(i) *= -1.0;
      Q.col(i) *= -1.0;
    }
}

Mat3 bestRotation(const std::vector<Vec3>& from, const std::vector<Vec3>& to, int* rank) {
  Mat3 H = Mat3::Zero();
  for (std::size_t s = 0; s < from.size(); ++s) H += to[s] * from[s].transpose();
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (rank) {
    const Vec3 sv = svd.singularValues();
    *rank = 0;
    for (int i = 0; i < 3; ++i)
      if (sv[i] > kRankRelativeTolerance * sv[0]) ++*rank;
  }
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

SensorCorrection vectorFit(const std::vector<Vec3>& readings, const std::vector<Vec3>& field,
                           const std::string& what) {
  const auto n = static_cast<Eigen::Index>(readings.size());
  Eigen::MatrixXd X(n, 4), Y(n, 3);
  for (Eigen::Index s = 0; s < n; ++s) {
    X.row(s) << field[static_cast<std::size_t>(s)].transpose(), 1.0;
    Y.row(s) = readings[static_cast<std::size_t>(s)].transpose();
  }
  const int r = designRank(X);
  if (r < 4)
    throw IdentificationError(what + ": the manoeuvre's field vectors and 1 span rank " +
                              std::to_string(r) + " of 4 (" +
                              (r <= 1 ? "a single attitude" : "the field stays in a plane: rotation about one axis only") +
                              "); vary heading, pitch and roll");
  const Eigen::MatrixXd W = X.colPivHouseholderQr().solve(Y);  // X [Mᵀ; cᵀ] = Y
  const Mat3 M = W.topRows(3).transpose();
  SensorCorrection c;
  c.M = M.inverse();
  c.offset = W.row(3).transpose();
  return c;
}

SensorCorrection ellipsoidFit(const std::vector<Vec3>& readings, double h, const std::string& what) {
  const auto n = static_cast<Eigen::Index>(readings.size());
  Eigen::MatrixXd X(n, 10);
  for (Eigen::Index s = 0; s < n; ++s) {
    const Vec3 u = readings[static_cast<std::size_t>(s)] / h;
    X.row(s) << u[0] * u[0], u[1] * u[1], u[2] * u[2], 2 * u[0] * u[1], 2 * u[0] * u[2],
        2 * u[1] * u[2], u[0], u[1], u[2], 1.0;
  }
  Eigen::VectorXd scale(10);
  for (int c = 0; c < 10; ++c) scale[c] = 1.0 / X.col(c).norm();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(X * scale.asDiagonal(), Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (sv.size() < 10 || sv[8] <= kRankRelativeTolerance * sv[0])
    throw IdentificationError(what + ": the manoeuvre does not determine the ellipsoid (the "
                              "readings lie on a lower-dimensional set; vary heading, pitch and roll)");
  const Eigen::VectorXd xi = scale.cwiseProduct(svd.matrixV().col(9));
  Mat3 A;
  A << xi[0], xi[3], xi[4], xi[3], xi[1], xi[5], xi[4], xi[5], xi[2];
  const Vec3 beta(xi[6], xi[7], xi[8]);
  const Vec3 o = -0.5 * A.ldlt().solve(beta);  // uᵀAu + βᵀu + δ = (u−o)ᵀA(u−o) − κ
  const double kappa = o.dot(A * o) - xi[9];
  const Mat3 Aunit = A / kappa;
  const Eigen::LLT<Mat3> llt(Aunit);
  if (!std::isfinite(kappa) || llt.info() != Eigen::Success)
    throw IdentificationError(what + ": the algebraic fit is not an ellipsoid");
  SensorCorrection c;
  c.M = llt.matrixU();
  c.offset = h * o;
  return c;
}

namespace detail {

Calibration sensorLevel(const IdentificationInput& in) {
  const std::string method = "sensor-level";
  requireSamples(in.manoeuvre, 10, method, "manoeuvre");  // 10 quadric coefficients
  requireFinite(in.manoeuvre, "manoeuvre");
  requireAttitudeVariation(in.manoeuvre, method);
  checkAttitudes(in, method);
  const std::size_t n = in.manoeuvre.size();
  const bool vector_known = in.earth_field_world.has_value() && !in.manoeuvre_attitude.empty();

  std::vector<Vec3> field;  // R_sᵀ B_e, the true field in the body frame
  double h = 0.0;
  if (in.earth_field_world) {
    if (!in.earth_field_world->allFinite() || !(in.earth_field_world->norm() > 0.0))
      throw IdentificationError(method + ": the Earth field vector is not finite and non-zero");
    h = in.earth_field_world->norm();
  } else {
    for (const auto& s : in.manoeuvre) h += s[0].norm();
    h /= static_cast<double>(n);
  }
  if (vector_known)
    for (std::size_t s = 0; s < n; ++s)
      field.push_back(in.manoeuvre_attitude[s].conjugate() * *in.earth_field_world);

  std::array<std::vector<Vec3>, kSensorCount> readings;
  for (int i = 0; i < kSensorCount; ++i)
    for (const auto& s : in.manoeuvre) readings[i].push_back(s[i]);

  Calibration cal;
  cal.kind = CalibrationKind::SensorLevel;
  cal.parameter_count = 12 * kSensorCount;
  std::array<ScalarFit, kSensorCount> fits;
  std::array<std::vector<Vec3>, kSensorCount> scalar_corrected;
  for (int i = 0; i < kSensorCount; ++i) {
    const std::string what = method + " sensor " + std::to_string(i + 1);
    const SensorCorrection init = vector_known ? vectorFit(readings[i], field, what)
                                               : ellipsoidFit(readings[i], h, what);
    Mat3 Q0, T0;
    rotationTriangular(init.M, Q0, T0);
    fits[i] = scalarCalibration(readings[i], h, T0, init.offset);
    if (fits[i].rank < 9)
      throw IdentificationError(what + ": the manoeuvre determines only " + std::to_string(fits[i].rank) +
                                " of the 9 scalar-calibration parameters; vary heading, pitch and roll");
    cal.rank += 9;
    cal.iterations += fits[i].iterations;
    for (const Vec3& b : readings[i]) scalar_corrected[i].push_back(fits[i].T * (b - fits[i].offset));
  }
  std::array<Mat3, kSensorCount> R;
  R[0] = Mat3::Identity();
  for (int i = 1; i < kSensorCount; ++i) {  // inter-sensor alignment onto sensor 1
    int r = 0;
    R[i] = bestRotation(scalar_corrected[i], scalar_corrected[0], &r);
    if (r < 2)
      throw IdentificationError(method + ": the manoeuvre does not determine the alignment of sensor " +
                                std::to_string(i + 1) + " (field directions span rank " + std::to_string(r) + ")");
    cal.rank += 3;
  }
  Mat3 Q = Mat3::Identity();
  std::string frame;
  if (vector_known) {  // the array's common rotation against navigation attitude and Earth field
    int r = 0;
    Q = bestRotation(scalar_corrected[0], field, &r);
    if (r >= 2) cal.rank += 3;
    frame = "common rotation solved against the navigation attitude and the Earth field";
  } else {
    frame = std::string("common rotation not solved (") +
            (in.earth_field_world ? "no navigation attitude" : "no Earth-field vector") +
            "): the array frame is sensor 1's triangular frame";
  }
  for (int i = 0; i < kSensorCount; ++i) {
    cal.sensors[i].M = Q * R[i] * fits[i].T;
    cal.sensors[i].offset = fits[i].offset;
  }
  if (cal.rank < cal.parameter_count) {  // infinitesimal common rotations δM_i = [e_a]× M_i
    for (int axis = 0; axis < 3; ++axis) {
      Mat3 cross = Mat3::Zero();
      cross((axis + 1) % 3, (axis + 2) % 3) = -1.0;
      cross((axis + 2) % 3, (axis + 1) % 3) = 1.0;
      Eigen::VectorXd v = Eigen::VectorXd::Zero(cal.parameter_count);
      for (int i = 0; i < kSensorCount; ++i) {
        const Mat3 dM = cross * cal.sensors[i].M;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) v[12 * i + 3 * r + c] = dM(r, c);
      }
      v.normalize();
      cal.undetermined.emplace_back(v.data(), v.data() + v.size());
    }
    cal.pinning = frame + (in.earth_field_world ? "" : "; field magnitude taken as sensor 1's mean raw magnitude, so the array's common scale is not identified either") +
                  "; the 3 undetermined combinations are infinitesimal common rotations of all "
                  "sensors (layout per sensor: M row-major, then offset)";
  } else {
    cal.pinning = "none needed: " + frame;
  }

  double sum = 0.0;
  for (int i = 0; i < kSensorCount; ++i)
    for (std::size_t s = 0; s < n; ++s) {
      const Vec3 b = cal.sensors[i].apply(readings[i][s]);
      const double e = vector_known ? (b - field[s]).norm() : b.norm() - h;
      sum += e * e;
    }
  cal.residual_rms = std::sqrt(sum / static_cast<double>(kSensorCount * n));
  cal.samples_used = n;
  cal.solver_status = "Ipopt scalar fits " + fits[0].status + ", " + fits[1].status + ", " +
                      fits[2].status + ", " + fits[3].status + " (initialised from the " +
                      (vector_known ? "vector" : "ellipsoid") + " fit); alignment and common rotation by SVD; residual is the " +
                      (vector_known ? "vector" : "magnitude") + " misfit in nT";
  return cal;
}

}  // namespace detail
}  // namespace magtensor
