#include "magtensor/localisation/refinement_problem.hpp"

#include <cmath>

namespace magtensor {
namespace {

constexpr double kUnbounded = 1e20;  // beyond Ipopt's ±1e19 "infinity"

// Φ(:, c) = B_dip(p; x0, e_c): the field per unit moment component.
Mat3 fieldPerMoment(const Vec3& x0, const Vec3& p) {
  Mat3 phi;
  for (int c = 0; c < 3; ++c) phi.col(c) = dipoleField(Dipole{x0, Vec3::Unit(c)}, p);
  return phi;
}

}  // namespace

FitVector packFit(const Dipole& dipole, const Vec3& background_world) {
  FitVector t;
  t << dipole.position, dipole.moment, background_world;
  return t;
}
Dipole fitDipole(const FitVector& t) { return Dipole{t.segment<3>(0), t.segment<3>(3)}; }
Vec3 fitBackground(const FitVector& t) { return t.segment<3>(6); }

std::array<Mat3, 3> dipoleFieldHessian(const Dipole& d, const Vec3& x) {
  const Vec3 r = x - d.position;
  const Vec3& m = d.moment;
  const double r2 = r.squaredNorm();
  const double rn = std::sqrt(r2);
  const double inv5 = 1.0 / (r2 * r2 * rn);
  const double inv7 = inv5 / r2;
  const double inv9 = inv7 / r2;
  const double mr = m.dot(r);
  const double k = kMu0Over4Pi_nT_m_per_A;
  std::array<Mat3, 3> h;
  // ∂²B_j/∂x_k∂x_l = (μ0/4π)[3(m_k δ_jl + m_l δ_jk + m_j δ_kl)/r⁵
  //   − 15(m_k r_j r_l + m_l r_j r_k + m_j r_k r_l + (m·r)(δ_jk r_l + δ_jl r_k + δ_kl r_j))/r⁷
  //   + 105 (m·r) r_j r_k r_l / r⁹]
  for (int j = 0; j < 3; ++j)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double djk = j == a, djl = j == b, dkl = a == b;
        h[j](a, b) =
            k * (3.0 * (m[a] * djl + m[b] * djk + m[j] * dkl) * inv5 -
                 15.0 * (m[a] * r[j] * r[b] + m[b] * r[j] * r[a] + m[j] * r[a] * r[b] +
                         mr * (djk * r[b] + djl * r[a] + dkl * r[j])) * inv7 +
                 105.0 * mr * r[j] * r[a] * r[b] * inv9);
      }
  return h;
}

std::vector<FitPoint> fitPoints(const std::vector<ArrayObservation>& window,
                                const Tetrahedron& geometry) {
  std::vector<FitPoint> pts;
  pts.reserve(window.size() * kSensorCount);
  for (const auto& obs : window)
    for (int i = 0; i < kSensorCount; ++i)
      pts.push_back(FitPoint{obs.pose.toWorld(geometry.positions()[i]),
                             obs.pose.attitude * obs.fields_body[i]});
  return pts;
}

DipoleFitProblem::DipoleFitProblem(std::vector<FitPoint> points, const FitVector& reference,
                                   double position_box_m)
    : points_(std::move(points)), reference_(reference), position_box_m_(position_box_m) {
  const FitJacobian j = jacobian(reference_);
  for (int c = 0; c < kFitParameterCount; ++c) {
    const double n = j.col(c).norm();
    scale_[c] = (std::isfinite(n) && n > 0.0) ? 1.0 / n : 1.0;
  }
}

Eigen::VectorXd DipoleFitProblem::residuals(const FitVector& theta) const {
  const Dipole d = fitDipole(theta);
  const Vec3 b = fitBackground(theta);
  Eigen::VectorXd rho(residualCount());
  for (std::size_t i = 0; i < points_.size(); ++i)
    rho.segment<3>(3 * i) = points_[i].field_world - b - dipoleField(d, points_[i].position_world);
  return rho;
}

FitJacobian DipoleFitProblem::jacobian(const FitVector& theta) const {
  const Dipole d = fitDipole(theta);
  FitJacobian j(residualCount(), kFitParameterCount);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Vec3& p = points_[i].position_world;
    j.block<3, 3>(3 * i, 0) = dipoleGradient(d, p);  // ∂ρ/∂x0 = −∂B/∂x0 = G
    j.block<3, 3>(3 * i, 3) = -fieldPerMoment(d.position, p);
    j.block<3, 3>(3 * i, 6) = -Mat3::Identity();
  }
  return j;
}

double DipoleFitProblem::objective(const FitVector& theta) const {
  return 0.5 * residuals(theta).squaredNorm();
}

FitVector DipoleFitProblem::gradient(const FitVector& theta) const {
  return jacobian(theta).transpose() * residuals(theta);
}

FitMatrix DipoleFitProblem::hessian(const FitVector& theta) const {
  const FitJacobian j = jacobian(theta);
  const Eigen::VectorXd rho = residuals(theta);
  FitMatrix h = j.transpose() * j;
  const Dipole d = fitDipole(theta);
  Mat3 hxx = Mat3::Zero();
  Mat3 hxm = Mat3::Zero();  // (k, c): ∂²/∂x0_k∂m_c
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Vec3& p = points_[i].position_world;
    const Vec3 r = rho.segment<3>(3 * i);
    const auto t = dipoleFieldHessian(d, p);
    for (int jj = 0; jj < 3; ++jj) hxx -= r[jj] * t[jj];  // ∂²ρ_j/∂x0² = −∂²B_j/∂x²
    for (int c = 0; c < 3; ++c) {
      const Mat3 gc = dipoleGradient(Dipole{d.position, Vec3::Unit(c)}, p);
      hxm.col(c) += gc.transpose() * r;  // Σ_j ρ_j ∂_k B_j(e_c)
    }
  }
  h.block<3, 3>(0, 0) += hxx;
  h.block<3, 3>(0, 3) += hxm;
  h.block<3, 3>(3, 0) += hxm.transpose();
  return h;
}

FitVector DipoleFitProblem::lowerBounds() const {
  FitVector lo = FitVector::Constant(-kUnbounded);
  lo.segment<3>(0) = reference_.segment<3>(0).array() - position_box_m_;
  return lo;
}

FitVector DipoleFitProblem::upperBounds() const {
  FitVector hi = FitVector::Constant(kUnbounded);
  hi.segment<3>(0) = reference_.segment<3>(0).array() + position_box_m_;
  return hi;
}

}  // namespace magtensor
