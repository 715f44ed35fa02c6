#pragma once
// The Ipopt call for every E/F method: min ‖J θ − y‖² subject to lo ≤ θ ≤ hi, solved in the
// reduced coordinates of a RankAnalysis (θ = T w, T = determined), so that undetermined
// combinations stay exactly at zero (minimum norm) and the box becomes 36 linear constraints
// lo ≤ T w ≤ hi. Objective, gradient and Hessian are exact (the problem is quadratic).
#include <string>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/identification/bounds.hpp"
#include "magtensor/identification/linear_problem.hpp"

namespace magtensor {

struct BoundedSolution {
  EfVector theta = EfVector::Zero();
  std::string status;  // Ipopt's return status
  int iterations = 0;
  int active_bounds = 0;  // parameters at a bound (within 1e-6 of the interval width)
};

// Throws IdentificationError if Ipopt does not converge (the status is in the message).
BoundedSolution solveBoundedLeastSquares(const RankAnalysis& analysis, const EfBounds& bounds);

}  // namespace magtensor
