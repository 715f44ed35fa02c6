#pragma once
// The Ipopt call for every E/F method: min ‖J θ − y‖² subject to lo ≤ θ ≤ hi, solved in the
// reduced coordinates of a RankAnalysis (θ = T w, T = determined, ‖J θ − y‖² = ‖w − b‖² + c),
// so the undetermined combinations are exactly zero in the column-scaled parameters (minimum
// norm) and the box becomes 36 linear constraints lo ≤ T w ≤ hi. Pinning them at zero, rather
// than letting a bound move them, keeps what the data cannot see out of the correction: for
// seed-constraints the correction then has no symmetric-traceless part at all (§5). The price:
// if the minimum-norm completion of the determined combinations leaves the box, the bound
// binds on the determined combinations (reported as active bounds).
// Objective, gradient and Hessian are exact (the problem is quadratic).
// The interior-point result is then polished on its active set (exact solve of the equality-
// constrained QP, kept only if it is feasible and its multipliers have the right signs), which
// removes the O(μ) barrier bias.
#include <string>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/identification/bounds.hpp"
#include "magtensor/identification/linear_problem.hpp"

namespace magtensor {

struct BoundedSolution {
  EfVector theta = EfVector::Zero();
  std::string status;  // Ipopt's return status
  int iterations = 0;
  int active_bounds = 0;  // parameters at a bound (within 1e-7 of the interval width)
  bool polished = false;  // the active-set polish was accepted
};

// Throws IdentificationError if Ipopt does not converge (the status is in the message).
BoundedSolution solveBoundedLeastSquares(const RankAnalysis& analysis, const EfBounds& bounds);

}  // namespace magtensor
