#pragma once
// Nonlinear least-squares refinement of one dipole over a window of calibrated samples
// (METHOD §9), solved with Ipopt 3.11 (problem: refinement_problem.hpp; exact Hessian).
//
// Window: the caller passes the samples (Localiser keeps the last `window` samples whose closed
// form succeeded, consecutive: a refused sample empties it). 20 samples at the reference
// scenario's 10 Hz and 0.8 m spacing are 16 m of track: enough aperture to separate position,
// moment and background, short enough for the target to be "one target at a time".
// Initialised from the closed form and the background estimate.
//
// Uncertainty: covariance σ² (JᵀJ)⁻¹ at the solution (J of the residuals, original units), with
// σ the configured sensor noise if given, else the residual RMS √(Σρ²/(3N − 9)).
// Quality: converged (Ipopt success or acceptable level), well-conditioned (cond of the scaled
// JᵀJ), in range (range gate), residual-consistent (σ̂ ≤ max_residual_ratio · noise; only when
// the noise is configured). usable() = the first three; good() = all four.
#include <cstddef>
#include <string>
#include <vector>

#include "magtensor/localisation/refinement_problem.hpp"
#include "magtensor/localisation/result.hpp"

namespace magtensor {

struct RefinementOptions {
  std::size_t window = 20;         // samples (used by Localiser; refineDipole takes what it gets)
  double noise_nT = 0.0;           // configured σ per axis; 0: estimate σ from the residuals
  double max_residual_ratio = 3.0;  // σ̂ / noise_nT above this: residual-inconsistent
  double max_condition = 1e12;     // of the scaled JᵀJ
  double max_range_m = 150.0;      // range gate, from the newest sample's centroid
  double position_box_m = 500.0;   // half-width of the position bounds around the initial value
  int max_iterations = 50;        // good windows converge in 11–25 (reference scenario)
  double tolerance = 1e-10;        // Ipopt tol (scaled problem)
  int print_level = 0;             // Ipopt print_level
};

struct RefinementQuality {
  bool converged = false;
  bool well_conditioned = false;
  bool in_range = false;
  bool residual_consistent = false;
  bool usable() const { return converged && well_conditioned && in_range; }
  bool good() const { return usable() && residual_consistent; }
  std::string describe() const;  // e.g. "good" or "not converged; out of range"
};

struct RefinedEstimate {
  Dipole dipole;                      // world frame (NED)
  Vec3 background_world = Vec3::Zero();
  FitMatrix covariance = FitMatrix::Zero();  // of θ = (x0, m, b), original units
  Vec3 position_sigma_m = Vec3::Zero();      // √diag of the covariance
  Vec3 moment_sigma = Vec3::Zero();
  Vec3 background_sigma_nT = Vec3::Zero();
  double sigma_nT = 0.0;          // σ used for the covariance
  double residual_rms_nT = 0.0;   // √(Σρ²/(3N − 9))
  double condition = 0.0;         // of the scaled JᵀJ
  double range_m = 0.0;
  int iterations = 0;
  std::string solver_status;
  std::size_t window_samples = 0;
  RefinementQuality quality;
};

// Refused (with the reason) only when the fit cannot be posed: fewer than 1 sample or not
// finite data. A fit that ran always returns an estimate with its quality flags.
Result<RefinedEstimate> refineDipole(const std::vector<ArrayObservation>& window,
                                     const Tetrahedron& geometry, const Dipole& initial,
                                     const Vec3& background_initial,
                                     const RefinementOptions& options = {});

}  // namespace magtensor
