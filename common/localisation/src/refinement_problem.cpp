#include "magtensor/localisation/refinement_problem.hpp"

#include <cmath>

namespace magtensor {
namespace {

constexpr double kUnbounded = 1e20;  // beyond Ipopt's ±1e19 "infinity"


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
    : points_(std::move(points)), position_box_m_(position_box_m) {
  setReference(reference);
}

void DipoleFitProblem::setReference(const FitVector& reference) {
  reference_ = reference;
  scale_.reset();
}

const FitVector& DipoleFitProblem::scale() const {
  if (!scale_) {
    const FitJacobian j = jacobian(reference_);
    FitVector s;
    for (int c = 0; c < kFitParameterCount; ++c) {
      const double n = j.col(c).norm();
      s[c] = (std::isfinite(n) && n > 0.0) ? 1.0 / n : 1.0;
    }
    scale_ = s;
  }
  return *scale_;
}

DipoleFitProblem::PointTerms DipoleFitProblem::pointTerms(std::size_t i, const FitVector& theta,
                                                          bool derivatives) const {
  const Vec3 x0 = theta.segment<3>(0);
  const Vec3 m = theta.segment<3>(3);
  const Vec3 r = points_[i].position_world - x0;
  const double r2 = r.squaredNorm();
  const double inv_r = 1.0 / std::sqrt(r2);
  const double inv_r3 = inv_r / r2;
  const Vec3 u = r * inv_r;
  // Φ = (μ0/4π)(3 r̂r̂ᵀ − I)/r³, so B_dip = Φ m (core/dipole.hpp's formula).
  const Mat3 phi = (kMu0Over4Pi_nT_m_per_A * inv_r3) * (3.0 * u * u.transpose() - Mat3::Identity());
  const Vec3 b = phi * m;
  PointTerms t;
  t.residual = points_[i].field_world - theta.segment<3>(6) - b;
  if (derivatives) {
    // ∂ρ/∂x0 = −∂B/∂x0 = +∂B/∂x = G (core dipoleGradient, written with r̂ and B):
    // G = (3μ0/4π r⁴)[m r̂ᵀ + r̂ mᵀ + (m·r̂)(I − 5 r̂r̂ᵀ)].
    const double mu = m.dot(u);
    t.d_position = (3.0 * kMu0Over4Pi_nT_m_per_A * inv_r3 * inv_r) *
                   (m * u.transpose() + u * m.transpose() +
                    mu * (Mat3::Identity() - 5.0 * u * u.transpose()));
    t.d_moment = -phi;
  }
  return t;
}

Eigen::VectorXd DipoleFitProblem::residuals(const FitVector& theta) const {
  Eigen::VectorXd rho(residualCount());
  for (std::size_t i = 0; i < points_.size(); ++i)
    rho.segment<3>(3 * i) = pointTerms(i, theta, false).residual;
  return rho;
}

FitJacobian DipoleFitProblem::jacobian(const FitVector& theta) const {
  Eigen::VectorXd unused;
  return jacobian(theta, unused);
}

FitJacobian DipoleFitProblem::jacobian(const FitVector& theta, Eigen::VectorXd& residuals) const {
  FitJacobian j(residualCount(), kFitParameterCount);
  residuals.resize(static_cast<Eigen::Index>(residualCount()));
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const PointTerms t = pointTerms(i, theta, true);
    residuals.segment<3>(3 * i) = t.residual;
    j.block<3, 3>(3 * i, 0) = t.d_position;
    j.block<3, 3>(3 * i, 3) = t.d_moment;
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
