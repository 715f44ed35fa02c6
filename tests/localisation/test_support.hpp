#pragma once
// Test helpers: error-free observations of a dipole in a uniform field.
#include <random>

#include "magtensor/core/dipole.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/localisation/observation.hpp"

namespace magtensor::test {

inline Tetrahedron rightAngle(double L = 1.0) {
  return Tetrahedron({Vec3(0, 0, 0), Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(0, 0, L)});
}

inline Vec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

inline Quat randomAttitude(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-3.14159, 3.14159);
  return attitudeFromEuler(u(rng), 0.5 * u(rng) / 2, u(rng) / 4);
}

// Calibrated observation of the true field (Earth + dipole) with optional white noise per axis.
inline ArrayObservation observe(const Tetrahedron& g, const Pose& pose, const Dipole& d,
                                const Vec3& earth, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  ArrayObservation obs;
  obs.pose = pose;
  for (int i = 0; i < kSensorCount; ++i) {
    const Vec3 b = earth + dipoleField(d, pose.toWorld(g.positions()[i]));
    obs.fields_body[i] = pose.vectorToBody(b);
    if (noise > 0) obs.fields_body[i] += noise * Vec3(n(rng), n(rng), n(rng));
  }
  obs.tensor_body = g.gradient(obs.fields_body);
  return obs;
}

}  // namespace magtensor::test
