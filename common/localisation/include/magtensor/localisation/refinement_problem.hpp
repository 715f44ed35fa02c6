#pragma once
// The refinement's problem definition (METHOD §9): residuals, Jacobian, objective, gradient,
// exact Hessian, bounds and variable scaling. The solver calls (Ceres, Eigen's
// Levenberg–Marquardt, Ipopt) are in refinement.hpp and src/refinement_*.cpp; they all
// evaluate the model through pointTerms().
//
// Unknowns θ (9, world frame NED): dipole position x0 (m), moment m (A·m²), background b (nT).
// Data: every sensor's calibrated vector reading at its own world position, over a window of
// samples (four points a sample, not only the difference tensor, whose finite-baseline error is
// O(L/R)). Residual of one reading: ρ = B_meas − b − B_dip(p; x0, m).
//     f(θ) = ½ Σ ‖ρ‖²   (nT²)
// ∂ρ/∂x0 = G(p),  ∂ρ/∂m_c = −B_dip(p; x0, e_c),  ∂ρ/∂b = −I.
// Hessian, exact: JᵀJ + Σ ρ_j ∇²ρ_j with ∂²ρ_j/∂x0_k∂x0_l = −∂²B_j/∂x_k∂x_l and
// ∂²ρ_j/∂x0_k∂m_c = ∂_k B_j(p; x0, e_c); the rest of ∇²ρ is zero (ρ is affine in m and b).
//
// Scaling: the solver works on u with θ = θ_ref + diag(s) u, s_j = 1/‖column j of J(θ_ref)‖,
// so all nine unknowns (metres, 10⁶ A·m², 10⁴ nT) look alike to it.
// Bounds: position within a box of half-width `position_box_m` around θ_ref's position (keeps
// a diverging iterate away from the sensors); moment and background free.
#include <array>
#include <optional>
#include <vector>

#include "magtensor/core/dipole.hpp"
#include "magtensor/localisation/observation.hpp"

namespace magtensor {

constexpr int kFitParameterCount = 9;
using FitVector = Eigen::Matrix<double, kFitParameterCount, 1>;
using FitMatrix = Eigen::Matrix<double, kFitParameterCount, kFitParameterCount>;
using FitJacobian = Eigen::Matrix<double, Eigen::Dynamic, kFitParameterCount>;

FitVector packFit(const Dipole& dipole, const Vec3& background_world);
Dipole fitDipole(const FitVector& theta);
Vec3 fitBackground(const FitVector& theta);

// Second spatial derivatives of a dipole's field: result[j](k, l) = ∂²B_j/∂x_k∂x_l (nT/m²),
// fully symmetric in (j, k, l) and traceless in any pair.
std::array<Mat3, 3> dipoleFieldHessian(const Dipole& d, const Vec3& x);

// One sensor reading: world position and calibrated field, world frame.
struct FitPoint {
  Vec3 position_world = Vec3::Zero();
  Vec3 field_world = Vec3::Zero();
};
// Four points per observation: sensor positions pose.toWorld(r_i), fields rotated to the world.
std::vector<FitPoint> fitPoints(const std::vector<ArrayObservation>& window,
                                const Tetrahedron& geometry);

class DipoleFitProblem {
 public:
  DipoleFitProblem(std::vector<FitPoint> points, const FitVector& reference,
                   double position_box_m);

  std::size_t residualCount() const { return 3 * points_.size(); }

  // One reading's residual ρ_i = B_meas − b − Φ m and, if asked, its derivative blocks
  // ∂ρ_i/∂x0 = G(p_i) and ∂ρ_i/∂m = −Φ(p_i) (∂ρ_i/∂b = −I), with Φ = (μ0/4π)(3r̂r̂ᵀ − I)/r³
  // the field per unit moment. The only place the model is evaluated.
  struct PointTerms {
    Vec3 residual = Vec3::Zero();
    Mat3 d_position = Mat3::Zero();
    Mat3 d_moment = Mat3::Zero();
  };
  PointTerms pointTerms(std::size_t i, const FitVector& theta, bool derivatives) const;
  const std::vector<FitPoint>& points() const { return points_; }

  Eigen::VectorXd residuals(const FitVector& theta) const;  // B_meas − b − B_dip
  FitJacobian jacobian(const FitVector& theta) const;       // ∂ρ/∂θ, 3N × 9
  // Both in one pass over the readings.
  FitJacobian jacobian(const FitVector& theta, Eigen::VectorXd& residuals) const;
  double objective(const FitVector& theta) const;           // ½ Σ ρ²
  FitVector gradient(const FitVector& theta) const;         // Jᵀ ρ
  FitMatrix hessian(const FitVector& theta) const;          // exact, see above

  // Moves the reference (start and box centre); the scaling follows it.
  void setReference(const FitVector& reference);

  // Scaled variables (computed on first use: only the Ipopt solver needs them).
  const FitVector& reference() const { return reference_; }
  const FitVector& scale() const;
  FitVector theta(const FitVector& u) const { return reference_ + scale().cwiseProduct(u); }
  FitVector scaled(const FitVector& theta) const {
    return (theta - reference_).cwiseQuotient(scale());
  }
  // Bounds on θ (±infinity where free).
  FitVector lowerBounds() const;
  FitVector upperBounds() const;

 private:
  std::vector<FitPoint> points_;
  FitVector reference_;
  mutable std::optional<FitVector> scale_;
  double position_box_m_;
};

}  // namespace magtensor
