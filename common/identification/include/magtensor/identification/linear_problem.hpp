#pragma once
// Linear least-squares problems in the 36 E/F parameters θ (layout: ef_model.hpp):
//   Ψ(θ) = ‖J θ − y‖²
// and the rank analysis every E/F method reports (METHOD §5 "Observability").
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/core/geometry.hpp"

namespace magtensor {

struct LinearProblem {
  Eigen::MatrixXd J;  // rows × 36
  Eigen::VectorXd y;  // rows

  Eigen::Index rows() const { return J.rows(); }
  // Stacks `other` below this problem, its rows multiplied by `weight`.
  void append(const LinearProblem& other, double weight = 1.0);
  double residualRms(const EfVector& theta) const;
  // The triangular factor of the rows' QR (R, Qᵀy): at most 36 rows with the same normal
  // equations JᵀJ, Jᵀy, hence the same least-squares solutions, column norms and singular
  // values (residuals differ by a constant). Used to stack a large block cheaply.
  LinearProblem compressed() const;
};

// §5 eq. (28)-(31): 4 rows per target-window sample (3 antisymmetric differences, the trace):
//   (D_jk − D_kj)(θ) = G'_jk − G'_kj  for (j,k) = (1,2), (1,3), (2,3);   tr D(θ) = tr G'.
LinearProblem seedConstraintRows(const Tetrahedron& geometry,
                                 const std::vector<SensorVectors>& window);

// §6: in a uniform field G' = D, 9 rows per manoeuvre sample: D_jk(θ) = G'_jk.
LinearProblem uniformFieldRows(const Tetrahedron& geometry,
                               const std::vector<SensorVectors>& manoeuvre);

// Relative tolerance on the singular values of the column-scaled rows: σ_i > tol·σ_max counts
// as determined. Why 1e-4: on a target pass whose B'_1 stays in an affine plane, the singular
// values that only the noise lifts are ≈ σ_noise/ΔB (0.05 nT against field changes of
// 1e3-1e4 nT: 1e-5-1e-6 relative), whereas excited combinations sit well above. Measured on
// deploy/scenarios: paper.xml pass, 12th value 4.8e-4, 13th (noise only) 4.4e-7, structural
// zeros ~1e-16; equilateral.xml (curved pass) 16th value 8.0e-4; manoeuvres ≥ 0.07. 1e-4 sits
// 5× below the weakest excited value of the reference pass and 200× above the noise-only ones
// (so noise up to ~1 nT would still read as undetermined); those are treated as undetermined
// rather than fitted to noise.
constexpr double kRankRelativeTolerance = 1e-4;

// SVD of the column-scaled rows J S (S = diag(1/‖J_:,i‖), so E columns ~B'_1 and F columns ~1
// weigh alike): J S = U Σ Vᵀ. The determined combinations are the first `rank` right singular
// vectors. Reduced coordinates w: θ = determined · w with determined = S V_r Σ_r⁻¹, in which
//   ‖J θ − y‖² = ‖w − b‖² + ‖y‖² − ‖b‖²,  b = U_rᵀ y,
// so θ = determined · b is the minimum-norm (in x = S⁻¹θ) unbounded least-squares solution,
// with exactly zero undetermined components.
struct RankAnalysis {
  int rank = 0;
  int parameter_count = 0;
  Eigen::VectorXd singular_values;  // of J S, descending (min(rows, 36) values)
  Eigen::VectorXd column_scale;     // S
  Eigen::MatrixXd determined;       // 36 × rank
  Eigen::MatrixXd v_determined;     // V_r (36 × rank), orthonormal in the scaled coordinates x
  Eigen::VectorXd b;                // rank
  Eigen::MatrixXd undetermined;     // 36 × (36 − rank): null-space basis S V_null, unit columns
  Eigen::MatrixXd null_space;       // S V_null unnormalised: θ = null_space·ν has ‖x‖ = ‖ν‖
  Eigen::MatrixXd r_factor;         // min(rows,36) × 36 and q: ‖J S x − y‖² = ‖R x − q‖² + const
  Eigen::VectorXd q_factor;

  EfVector minimumNorm() const;
  // Removes the undetermined components (in the scaled metric) from θ.
  EfVector projectDetermined(const EfVector& theta) const;
  // The null-space basis as the Calibration field wants it.
  std::vector<std::vector<double>> undeterminedList() const;
};

// Throws IdentificationError when the problem has no rows or non-finite entries.
RankAnalysis analyseRank(const LinearProblem& problem, double relative_tolerance = kRankRelativeTolerance);

// The joint method's block weighting (joint.cpp): block sigmas from an unweighted first pass,
// window rows weighted sigma_manoeuvre / sigma_window. Public so the Cramér–Rao floor uses the
// same weights (floor.hpp).
struct JointWeights {
  double sigma_manoeuvre = 0.0, sigma_window = 0.0, window_weight = 1.0;
};
JointWeights jointWeights(const LinearProblem& manoeuvre, const LinearProblem& window);

// Text for Calibration::pinning.
std::string minimumNormPinning(const RankAnalysis& analysis);

}  // namespace magtensor
