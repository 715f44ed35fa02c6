#pragma once
// Two dipoles fitted jointly (issue 12): inside an anomaly flagged as overlapping fields, the
// readings may be explained by two dipoles where one cannot. Problem definition here, the
// solver call (Eigen's Levenberg–Marquardt) in src/pair_fit.cpp.
//
// Unknowns θ (15, world frame NED): x1, m1, x2, m2 (m, A·m²) and one background b (nT).
// Residual of one reading: ρ = B_meas − b − B_dip(p; x1, m1) − B_dip(p; x2, m2). Each dipole's
// terms are DipoleFitProblem::pointTerms() (refinement_problem.hpp, the one place the dipole
// model and its derivatives G, −Φ are written): with θ_k = (x_k, m_k, 0),
//     ρ = ρ_1 + ρ_2 − B_meas,   ∂ρ/∂x_k = G_k,   ∂ρ/∂m_k = −Φ_k,   ∂ρ/∂b = −I.
#include <string>
#include <vector>

#include "magtensor/localisation/refinement_problem.hpp"

namespace magtensor {

constexpr int kPairParameterCount = 15;
using PairVector = Eigen::Matrix<double, kPairParameterCount, 1>;

class DipolePairProblem {
 public:
  explicit DipolePairProblem(std::vector<FitPoint> points);
  std::size_t residualCount() const { return 3 * single_.points().size(); }
  // Residuals ρ (3N) and, if j is not null, the Jacobian ∂ρ/∂θ (3N × 15).
  void evaluate(const PairVector& theta, Eigen::VectorXd& rho, Eigen::MatrixXd* j) const;

 private:
  DipoleFitProblem single_;  // holds the points; its pointTerms() is the model
};

struct DipolePairFit {
  Dipole first, second;
  Vec3 background_world = Vec3::Zero();
  double residual_rms_nT = 0.0;  // √(Σρ²/(3N − 15))
  int iterations = 0;
  bool converged = false;
  std::string status;
};

// Least squares from each start (the best residual wins); windows of observations as for the
// single-dipole refinement.
DipolePairFit fitDipolePair(const std::vector<ArrayObservation>& window, const Tetrahedron& geometry,
                            const std::vector<PairVector>& starts, int max_iterations = 200);

}  // namespace magtensor
