#pragma once
// Internal: the solver calls of the refinement, one source file each (refinement_ceres.cpp,
// refinement_eigen.cpp, refinement_ipopt.cpp). They see the model only through
// DipoleFitProblem (refinement_problem.hpp).
#include <memory>
#include <string>

#include "magtensor/localisation/refinement.hpp"

namespace magtensor::detail {

struct SolverOutcome {
  FitVector theta = FitVector::Zero();  // solution (the start if the solver produced nothing)
  bool converged = false;               // the solver's own test, within max_iterations
  int iterations = 0;
  int evaluations = 0;
  std::string status;
};

// Each starts from problem.reference().
SolverOutcome solveWithCeres(const DipoleFitProblem& problem, const RefinementOptions& options);
SolverOutcome solveWithEigenLevenbergMarquardt(const DipoleFitProblem& problem,
                                               const RefinementOptions& options);
// `persistent` null: a new Ipopt application for this solve; else the refiner's own, created
// (into *persistent) and initialised on first use.
SolverOutcome solveWithIpopt(const DipoleFitProblem& problem, const RefinementOptions& options,
                             std::unique_ptr<DipoleRefiner::PersistentState>* persistent);

}  // namespace magtensor::detail
