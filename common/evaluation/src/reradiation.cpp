#include "magtensor/evaluation/reradiation.hpp"

#include <Eigen/LU>

#include "magtensor/core/dipole.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

RangeModel simulatedRangeModel(const Vehicle& vehicle, double induced_relative_sd,
                               double position_sd_m, std::uint64_t seed) {
  Random rng(seed);
  RangeModel m;
  m.induced_relative_sd = induced_relative_sd;
  m.position_sd_m = position_sd_m;
  for (const auto& src : vehicle.sources) {
    Mat3 chi = src.induced;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) chi(r, c) *= 1.0 + induced_relative_sd * rng.normal();
    Vec3 p = src.position;
    for (int c = 0; c < 3; ++c) p[c] += position_sd_m * rng.normal();
    m.induced.push_back(chi);
    m.positions.push_back(p);
  }
  return m;
}

SensorVectors correctReRadiation(const RangeModel& model, const Tetrahedron& geometry,
                                 const SensorVectors& corrected) {
  const Mat3 g = geometry.gradient(corrected);
  SensorVectors out = corrected;
  for (int i = 0; i < kSensorCount; ++i) {
    const Vec3 r = geometry.positions()[i];
    Vec3 e = Vec3::Zero();
    Mat3 p = Mat3::Zero();
    for (std::size_t s = 0; s < model.positions.size(); ++s) {
      const Vec3& ps = model.positions[s];
      // First order: B_t(p_s) − B_t(r_i) ≈ Ĝ (p_s − r_i).
      e += dipoleField(Dipole{ps, model.induced[s] * (g * (ps - r))}, r);
      for (int c = 0; c < 3; ++c) p.col(c) += dipoleField(Dipole{ps, model.induced[s].col(c)}, r);
    }
    out[i] -= (Mat3::Identity() + p).partialPivLu().solve(e);
  }
  return out;
}

}  // namespace magtensor
