// Cramér–Rao floor (METHOD §10). With Ĝ = Σ_i B̂_i c_iᵀ (c_(j+1) = row j of A⁻¹,
// c_1 = −Σ_j row j), B̂_i[r] = x_iᵀ θ_(i,r) and the identification rows u_s[r] = x_(i,s)ᵀ θ_(i,r)
// + noise of variance σ², the Fisher information of θ_(i,r) is N_i/σ² (N_i = Σ_s x xᵀ) for every
// r, sensors and rows independent. At a scored sample k:
//   E‖δĜ_k‖² (calibration) = 3 σ² Σ_i ‖c_i‖² x_(i,k)ᵀ N_i⁻¹ x_(i,k)
//   E‖δĜ_k‖² (its own noise) = σ² Σ_i ‖A_i‖_F² ‖c_i‖²
// (the eddy filter's own noise, ~|E|/Δt ≈ 1 % of it, is left out).
#include "magtensor/evaluation/floor.hpp"

#include <cmath>

#include "magtensor/core/geometry.hpp"
#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/identification/eddy.hpp"

namespace magtensor {

std::optional<CramerRaoFloor> cramerRaoFloor(const std::string& method, const Calibration& cal,
                                             const Scenario& scenario,
                                             const std::vector<SimulatedSample>& samples) {
  const bool eddy = method == "sensor-level-eddy";
  const bool affine = method == "sensor-level" || eddy;
  if (!affine && method != "none" && method != "truth") return std::nullopt;
  const double sigma = scenario.noise_nT;
  const Tetrahedron geo(scenario.nominalPositions());
  const Mat3& ainv = geo.edgesInverse();
  std::array<double, kSensorCount> c2{};
  Vec3 c1 = Vec3::Zero();
  for (int j = 0; j < 3; ++j) {
    c2[static_cast<std::size_t>(j + 1)] = ainv.row(j).squaredNorm();
    c1 -= ainv.row(j).transpose();
  }
  c2[0] = c1.squaredNorm();

  CramerRaoFloor f;
  double noise2 = 0.0;
  for (int i = 0; i < kSensorCount; ++i)
    noise2 += (affine ? cal.sensors[i].M.squaredNorm() : 3.0) * c2[static_cast<std::size_t>(i)];
  noise2 *= sigma * sigma;
  f.noise_nT_per_m = std::sqrt(noise2);
  if (!affine) {
    f.model = "per-sample noise only (no identification)";
    f.floor_nT_per_m = f.noise_nT_per_m;
    return f;
  }

  // Normal matrices of the identification rows (the eddy design has them; for sensor-level the
  // (B', −1) block of the same sums over every manoeuvre sample).
  const IdentificationInput in = identificationInput(scenario, samples);
  const int p = eddy ? 7 : 4;
  std::array<Eigen::MatrixXd, kSensorCount> inv;
  if (eddy) {
    const EddyDesign d = eddyDesign(in, method);
    for (int i = 0; i < kSensorCount; ++i) inv[i] = Eigen::MatrixXd(d.normal[i]).inverse();
  } else {
    for (int i = 0; i < kSensorCount; ++i) {
      Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
      for (const auto& s : in.manoeuvre) {
        Eigen::Vector4d x;
        x << s[i], -1.0;
        N += x * x.transpose();
      }
      inv[i] = Eigen::MatrixXd(N).inverse();
    }
  }
  for (int i = 0; i < kSensorCount; ++i)
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < p; ++k) f.parameter_std.push_back(sigma * std::sqrt(inv[i](k, k)));

  // Scored samples, with the rate estimate the compensation itself uses.
  const SampleRange& score = scenario.evaluation.score;
  const std::size_t warm_up = cal.hasEddy() ? score.first : 0;
  const auto range = selectRange(scenario, samples, {score.segment, score.first - warm_up, score.count + warm_up});
  EddyFilter filter;
  double cal2 = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < range.size(); ++k) {
    const auto& raw = range[k].sample.raw;
    if (cal.hasEddy()) filter.correct(cal, raw, range[k].sample.sequence);
    if (k < warm_up) continue;
    double v = 0.0;
    for (int i = 0; i < kSensorCount; ++i) {
      Eigen::VectorXd x(p);
      x.head<3>() = raw[i];
      x[3] = -1.0;
      if (eddy) x.tail<3>() = -filter.lastDerivative();
      v += c2[static_cast<std::size_t>(i)] * x.dot(inv[i] * x);
    }
    cal2 += 3.0 * sigma * sigma * v;
    ++n;
  }
  f.calibration_nT_per_m = std::sqrt(cal2 / static_cast<double>(std::max<std::size_t>(n, 1)));
  f.floor_nT_per_m = std::sqrt(noise2 + f.calibration_nT_per_m * f.calibration_nT_per_m);
  f.model = eddy ? "vector model with eddy terms: u = A B' - a - E d (7 parameters a field row)"
                 : "vector model u = A B' - a (4 parameters a field row), attitude and Earth field known";
  return f;
}

}  // namespace magtensor
