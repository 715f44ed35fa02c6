#pragma once
// Internal: one function per identification method (src/problems/*.cpp) and the input checks
// they share (input_checks.cpp). identify.cpp is the registry.
#include <string>
#include <vector>

#include "magtensor/identification/identify.hpp"
#include "magtensor/identification/bounded_least_squares.hpp"
#include "magtensor/identification/bounds.hpp"
#include "magtensor/identification/linear_problem.hpp"

namespace magtensor::detail {

Calibration seedConstraints(const IdentificationInput& input);
Calibration uniformField(const IdentificationInput& input);
Calibration joint(const IdentificationInput& input);
Calibration sensorLevel(const IdentificationInput& input);
Calibration referenceMagnetometer(const IdentificationInput& input);
Calibration genetic(const IdentificationInput& input, const IdentificationOptions& options);
Calibration sensorLevelEddy(const IdentificationInput& input);  // §10

// Throws IdentificationError naming the first non-finite reading ("<what> sample 12, sensor 3,
// component y is NaN").
void requireFinite(const std::vector<SensorVectors>& samples, const std::string& what);
// Throws if fewer than `minimum` samples ("<method>: too few <what> samples: ...").
void requireSamples(const std::vector<SensorVectors>& samples, std::size_t minimum,
                    const std::string& method, const std::string& what);
// Throws if the manoeuvre's sensor-1 readings do not vary in direction (one attitude): the
// design [B'_1/|B'_1|, 1] must have rank ≥ 2 at kRankRelativeTolerance.
void requireAttitudeVariation(const std::vector<SensorVectors>& manoeuvre, const std::string& method);
// Attitudes, if given, must match the manoeuvre in number and be finite unit quaternions.
void checkAttitudes(const IdentificationInput& input, const std::string& method);

// min ½ xᵀ H x − gᵀ x with H block-diagonal (the blocks in order), solved with Ipopt (exact
// Hessian). Throws IdentificationError if Ipopt does not converge.
struct QuadraticSolution {
  Eigen::VectorXd x;
  std::string status;
  int iterations = 0;
};
QuadraticSolution solveBlockQuadratic(const std::vector<Eigen::MatrixXd>& blocks, const Eigen::VectorXd& g);

// "Ipopt Solve_Succeeded, 12 iterations, 0 bounds active, ..." for Calibration::solver_status.
std::string describe(const BoundedSolution& solution);

// Fills the rank fields of a Linearised calibration from an analysis.
void fillRank(Calibration& cal, const RankAnalysis& analysis);

// The E/F methods' common tail: rank analysis, bounded minimum-norm solve (Ipopt), and a
// Linearised calibration with rank, residual of `problem`, solver status and iterations.
// The caller sets samples_used.
Calibration solveLinearised(const LinearProblem& problem, const EfBounds& bounds);

}  // namespace magtensor::detail
