#pragma once
// Point-dipole forward model and a uniform background (METHOD §8, §9).
#include <vector>

#include "magtensor/core/types.hpp"

namespace magtensor {

// μ0/4π = 1e-7 T·m/A = 100 nT·m/A: B [nT] = 100 · (3(m·r̂)r̂ − m)/r³ with m in A·m², r in m.
constexpr double kMu0Over4Pi_nT_m_per_A = 100.0;

struct Dipole {
  Vec3 position = Vec3::Zero();  // world frame (m)
  Vec3 moment = Vec3::Zero();    // world frame (A·m²)
};

Vec3 dipoleField(const Dipole& d, const Vec3& x);     // nT, world frame
Mat3 dipoleGradient(const Dipole& d, const Vec3& x);  // nT/m, G_jk = ∂B_j/∂x_k

// Uniform Earth field plus any number of dipoles (fields superpose), all in the world frame.
struct MagneticEnvironment {
  Vec3 earth_field = Vec3::Zero();  // nT, world frame
  std::vector<Dipole> dipoles;

  Vec3 field(const Vec3& x) const;
  Mat3 gradient(const Vec3& x) const;
  Vec3 anomalyField(const Vec3& x) const;  // dipoles only
};

}  // namespace magtensor
