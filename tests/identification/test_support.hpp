#pragma once
// Noise-free identification data built directly from the core forward functions.
#include <cmath>
#include <vector>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/core/pose.hpp"
#include "magtensor/core/sensor_error.hpp"
#include "magtensor/identification/identify.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor::test {

constexpr double kDeg = M_PI / 180.0;

inline ErrorRanges paperRanges() {  // METHOD §8
  ErrorRanges r;
  r.nonorthogonality = 1.0 * kDeg;
  r.scale = 0.02;
  r.offset = 0.5;
  r.misalignment = 1.0 * kDeg;
  r.installation = 0.5e-3;
  return r;
}

inline SensorVectors rightAngle(double L) {
  return {Vec3::Zero(), Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(0, 0, L)};
}

inline SensorErrors randomErrors(Random& rng, const ErrorRanges& r) {
  SensorErrors e;
  for (int c = 0; c < 3; ++c) {
    e.nonorthogonality[c] = rng.uniform(-r.nonorthogonality, r.nonorthogonality);
    e.scale[c] = rng.uniform(-r.scale, r.scale);
    e.offset[c] = rng.uniform(-r.offset, r.offset);
    e.misalignment[c] = rng.uniform(-r.misalignment, r.misalignment);
  }
  return e;
}

struct Array {
  Tetrahedron geometry;
  std::array<SensorErrors, kSensorCount> errors;
  std::array<SensorResponse, kSensorCount> response;

  Array(const SensorVectors& positions, Random& rng, const ErrorRanges& ranges) : geometry(positions) {
    for (int i = 0; i < kSensorCount; ++i) {
      errors[i] = randomErrors(rng, ranges);
      response[i] = SensorResponse::fromErrors(errors[i]);
    }
  }
  // The exact E/F of §4 with the nominal A⁻¹ (what a uniform-field manoeuvre sees).
  EfParameters trueEf() const {
    std::array<Mat3, kSensorCount> K;
    SensorVectors C;
    for (int i = 0; i < kSensorCount; ++i) {
      K[i] = errorMatrixK(errors[i]);
      C[i] = errorOffsetC(errors[i]);
    }
    return efFromSensorErrors(K, C, geometry.edgesInverse());
  }
  // Readings of all four sensors in a uniform body-frame field.
  SensorVectors readUniform(const Vec3& body_field) const {
    SensorVectors raw;
    for (int i = 0; i < kSensorCount; ++i) raw[i] = response[i].measure(body_field);
    return raw;
  }
};

inline std::vector<Quat> randomAttitudes(Random& rng, std::size_t n, double tilt) {
  std::vector<Quat> q;
  for (std::size_t s = 0; s < n; ++s)
    q.push_back(attitudeFromEuler(rng.uniform(-M_PI, M_PI), rng.uniform(-tilt, tilt), rng.uniform(-tilt, tilt)));
  return q;
}

const Vec3 kEarth(20000.0, 1000.0, 45000.0);  // METHOD §8, world frame (nT)

// A noise-free manoeuvre in the uniform Earth field at random attitudes.
inline IdentificationInput manoeuvreInput(const Array& array, Random& rng, std::size_t n, double tilt = 30 * kDeg) {
  IdentificationInput in{array.geometry, {}, {}, {}, kEarth, paperRanges(), 0.0, {}};
  in.manoeuvre_attitude = randomAttitudes(rng, n, tilt);
  for (const Quat& q : in.manoeuvre_attitude) in.manoeuvre.push_back(array.readUniform(q.conjugate() * kEarth));
  return in;
}

// A window sample that follows the E/F model exactly: G' = G + D(B'_1) with G symmetric and
// traceless; the raw readings are built so that the difference algorithm returns G'.
inline SensorVectors efModelSample(const Tetrahedron& geometry, const EfParameters& ef, const Vec3& b1, const Mat3& g_true) {
  const Mat3 g_measured = g_true + modelError(ef, b1);
  const Mat3 diffs = g_measured * geometry.edges();  // (B'21 B'31 B'41)
  SensorVectors raw;
  raw[0] = b1;
  for (int i = 1; i < kSensorCount; ++i) raw[i] = b1 + diffs.col(i - 1);
  return raw;
}

inline Mat3 randomSymmetricTraceless(Random& rng, double scale) {
  Mat3 m;
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) m(j, k) = rng.uniform(-scale, scale);
  m = 0.5 * (m + m.transpose()).eval();
  m -= (m.trace() / 3.0) * Mat3::Identity();
  return m;
}

inline double relativeError(const Eigen::MatrixXd& estimate, const Eigen::MatrixXd& truth) {
  return (estimate - truth).norm() / truth.norm();
}

}  // namespace magtensor::test
