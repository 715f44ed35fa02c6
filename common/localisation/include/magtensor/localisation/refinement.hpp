#pragma once
// Nonlinear least-squares refinement of one dipole over a window of calibrated samples
// (METHOD §9). Problem: refinement_problem.hpp (residuals, Jacobian, exact Hessian). Solvers
// (common/localisation/README.md has the measured comparison): Ceres' Levenberg–Marquardt
// (default), Eigen's unsupported LevenbergMarquardt (MINPACK), and Ipopt 3.11 with the exact
// Hessian, either a new application per solve (the issue-5 implementation) or one kept by the
// DipoleRefiner.
//
// Window: the caller passes the samples (Localiser keeps those within `window_m` metres of
// track of the newest, between `min_window_samples` and `max_window_samples`; more than the
// maximum are thinned evenly, so 10 Hz and 100 Hz data see the same geometry). 16 m of track is
// 20 samples at the reference scenario's 10 Hz and 0.8 m spacing: enough aperture to separate
// position, moment and background, short enough for one target at a time.
// Initialised from the closed form or the previous estimate (Localiser picks the start with
// the smaller residual) and the background estimate.
//
// Uncertainty: covariance σ² (JᵀJ)⁻¹ at the solution (J of the residuals, original units), with
// σ the configured sensor noise if given, else the residual RMS √(Σρ²/(3N − 9)).
// Quality: converged (the solver's own convergence test within max_iterations), well-conditioned
// (cond of the column-scaled JᵀJ), in range (range gate), residual-consistent
// (σ̂ ≤ max_residual_ratio · noise; only when the noise is configured). usable() = the first
// three; good() = all four.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "magtensor/localisation/refinement_problem.hpp"
#include "magtensor/localisation/result.hpp"

namespace magtensor {

enum class RefinementSolver { Ceres, EigenLevenbergMarquardt, Ipopt, IpoptPersistent };
const char* toString(RefinementSolver s);
// "ceres", "eigen-lm", "ipopt", "ipopt-persistent"; false if the name is unknown.
bool parseRefinementSolver(const std::string& name, RefinementSolver& out);

struct RefinementOptions {
  RefinementSolver solver = RefinementSolver::EigenLevenbergMarquardt;
  // Window (used by Localiser; refineDipole takes what it gets): the samples within window_m of
  // track (centroid path length) of the newest, at least min_window_samples even when they span
  // more, at most max_window_samples (more are thinned evenly, newest kept).
  double window_m = 16.0;
  // No refinement before the window spans min_window_m with min_window_samples (a window of a
  // few decimetres is the ill-conditioned problem of issue 5's 100 Hz runs).
  double min_window_m = 8.0;
  std::size_t min_window_samples = 10;
  std::size_t max_window_samples = 64;
  double noise_nT = 0.0;           // configured σ per axis; 0: estimate σ from the residuals
  double max_residual_ratio = 3.0;  // σ̂ / noise_nT above this: residual-inconsistent
  double max_condition = 1e12;     // of the scaled JᵀJ
  double max_range_m = 150.0;      // range gate, from the newest sample's centroid
  double position_box_m = 500.0;   // half-width of the position bounds around the initial value
  int max_iterations = 50;         // solver iterations (Eigen LM: Jacobian evaluations)
  double tolerance = 1e-10;        // Ipopt tol (scaled problem); relative cost change for LM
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
  int evaluations = 0;            // residual evaluations (Ceres, Eigen LM; Ipopt: f evaluations)
  std::string solver_status;
  std::size_t window_samples = 0;
  std::size_t start_used = 0;     // index into the starts given to DipoleRefiner::refine
  RefinementQuality quality;
};

// The solver, with what it keeps between solves (a persistent Ipopt application). One per
// stream; not thread-safe.
class DipoleRefiner {
 public:
  explicit DipoleRefiner(RefinementOptions options = {});
  ~DipoleRefiner();
  DipoleRefiner(DipoleRefiner&&) noexcept;
  DipoleRefiner& operator=(DipoleRefiner&&) noexcept;

  // Refused (with the reason) only when the fit cannot be posed: no sample or not finite data.
  // A fit that ran always returns an estimate with its quality flags.
  Result<RefinedEstimate> refine(const std::vector<ArrayObservation>& window,
                                 const Tetrahedron& geometry, const Dipole& initial,
                                 const Vec3& background_initial);
  // Starts from whichever of `starts` (θ = x0, m, b; packFit) has the smallest residual on
  // this window, e.g. the closed form and the previous window's solution (warm start).
  Result<RefinedEstimate> refine(const std::vector<ArrayObservation>& window,
                                 const Tetrahedron& geometry, const std::vector<FitVector>& starts);
  const RefinementOptions& options() const { return options_; }

  struct PersistentState;  // solver-specific, defined in the solver sources

 private:
  RefinementOptions options_;
  std::unique_ptr<PersistentState> state_;
};

// One-off refinement with a fresh DipoleRefiner.
Result<RefinedEstimate> refineDipole(const std::vector<ArrayObservation>& window,
                                     const Tetrahedron& geometry, const Dipole& initial,
                                     const Vec3& background_initial,
                                     const RefinementOptions& options = {});

}  // namespace magtensor
