#include "magtensor/core/dipole.hpp"

namespace magtensor {

Vec3 dipoleField(const Dipole& d, const Vec3& x) {
  const Vec3 r = x - d.position;
  const double r2 = r.squaredNorm();
  const double r3 = r2 * std::sqrt(r2);
  const double r5 = r3 * r2;
  // B = (μ0/4π) (3 (m·r) r / r⁵ − m / r³)
  return kMu0Over4Pi_nT_m_per_A * (3.0 * d.moment.dot(r) * r / r5 - d.moment / r3);
}

Mat3 dipoleGradient(const Dipole& d, const Vec3& x) {
  const Vec3 r = x - d.position;
  const Vec3& m = d.moment;
  const double r2 = r.squaredNorm();
  const double r5 = r2 * r2 * std::sqrt(r2);
  const double mr = m.dot(r);
  // ∂B_j/∂x_k = (μ0/4π)(3/r⁵)[m_j r_k + m_k r_j + (m·r) δ_jk − 5 (m·r) r_j r_k / r²]:
  // symmetric and traceless (§1).
  const Mat3 g = m * r.transpose() + r * m.transpose() + mr * Mat3::Identity() -
                 (5.0 * mr / r2) * (r * r.transpose());
  return (3.0 * kMu0Over4Pi_nT_m_per_A / r5) * g;
}

Vec3 MagneticEnvironment::anomalyField(const Vec3& x) const {
  Vec3 b = Vec3::Zero();
  for (const auto& d : dipoles) b += dipoleField(d, x);
  return b;
}

Vec3 MagneticEnvironment::field(const Vec3& x) const { return earth_field + anomalyField(x); }

Mat3 MagneticEnvironment::gradient(const Vec3& x) const {
  Mat3 g = Mat3::Zero();
  for (const auto& d : dipoles) g += dipoleGradient(d, x);
  return g;
}

}  // namespace magtensor
