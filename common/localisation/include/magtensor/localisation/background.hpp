#pragma once
// Background (Earth) field at the array, estimated from the data (METHOD §9), never from
// simulation truth: samples whose compensated tensor is near zero are far from any target, so
// there the calibrated field is the background. Each is rotated to the world frame with the
// navigation attitude (the background is constant in the world, not in the body) and averaged.
//
// Attitude model (beyond METHOD): with an E/F calibration (§4) sensor 1's own errors stay in the
// absolute field, B'_1 = (I + K_1) Rᵀ B_e + C_1, so the background seen in the body frame is
// not Rᵀ·(world mean) but an affine function of the attitude: b_body(R) = W·vec(Rᵀ) + c
// (W 3×9, c 3; the same form as a vehicle's hard/soft-iron field). K_1 B_e is ≈ 500 nT on the
// reference scenario: far more than the target-field accuracy the closed form needs. When the
// quiet samples span enough attitudes (a manoeuvre) the 30 coefficients are fitted by linear
// least squares and the background at a sample is predicted at its attitude; otherwise the
// world mean is used (attitude_model == false). For error-free or sensor-level-calibrated
// readings both agree to the noise.
//
// The same fit recovers sensor 1's response: W(:, a + 3b) = M_1(:, a)·B_e(b), so
// M ∝ Σ_b W(:, 3b..3b+2)·B̄(b) with B̄ the world mean, normalised to det M = 1 (a uniform field
// of unknown magnitude cannot fix the common scale). correctAbsoluteField() applies
// B̂ = M⁻¹(B'_1 − c) to sensor 1 and shifts the other three by the same amount (their
// differences to sensor 1 are what the tensor calibration already corrected). On sensor-level
// calibrated data M ≈ I, c ≈ 0 and nothing changes.
#include <cstddef>
#include <string>
#include <vector>

#include "magtensor/localisation/observation.hpp"
#include "magtensor/localisation/result.hpp"

namespace magtensor {

struct BackgroundOptions {
  // "Near zero": ‖Ĝ‖_F at or below this (nT/m). Earth's own gradient is 0.01–0.05 nT/m and the
  // noise floor of a 1 m difference tensor with 0.05 nT sensors is ≈ 0.2 nT/m; the reference
  // dipole (4e6 A·m²) still gives ≈ 1 nT/m at 230 m, so 0.5 nT/m means "target ≳ 300 m away".
  double max_gradient_norm_nT_per_m = 0.5;
  std::size_t min_samples = 10;  // fewer quiet samples than this: no estimate
  // When fewer than min_samples are quiet, use the `fallback_quietest` samples of smallest
  // ‖Ĝ‖_F instead and say so (BackgroundEstimate::fallback). 0 disables it. Meant for
  // uncompensated data, whose tensor is never near zero (the instrument's own error).
  std::size_t fallback_quietest = 0;
  // Fit the attitude model when the quiet samples determine it (full rank, at least
  // `attitude_model_min_samples`); false: world mean only.
  bool attitude_model = true;
  std::size_t attitude_model_min_samples = 60;
};

struct BackgroundEstimate {
  Vec3 field_world = Vec3::Zero();     // nT, world frame (NED)
  Vec3 standard_error = Vec3::Zero();  // nT, per axis: sample σ / √n
  Vec3 spread = Vec3::Zero();          // nT, per axis: sample σ of the selected samples
  std::size_t samples = 0;
  double max_gradient_norm_used = 0.0;  // largest ‖Ĝ‖_F among the samples used (nT/m)
  bool fallback = false;                // true: quietest samples, not the threshold, chose them
  std::string note;                     // how the samples were chosen, for logs and reports

  bool attitude_model = false;           // W, c fitted (else the world mean is the model)
  Mat39 attitude_coefficients = Mat39::Zero();  // W of b_body(R) = W·vec(Rᵀ) + c
  Vec3 body_offset = Vec3::Zero();              // c
  double attitude_model_rms_nT = 0.0;           // fit residual RMS per axis
  Mat3 sensor_response = Mat3::Identity();      // M (det 1), from W; identity without the model

  // Background at a sample of this attitude, body frame and world frame.
  Vec3 bodyField(const Quat& attitude) const;
  Vec3 worldField(const Quat& attitude) const { return attitude * bodyField(attitude); }
  // The observation with its absolute field corrected (see above); unchanged without the model.
  ArrayObservation correctAbsoluteField(const ArrayObservation& obs) const;
  // Background at this attitude after that correction, world frame.
  Vec3 correctedWorldField(const Quat& attitude) const;
};

// vec(Rᵀ) as used by the attitude model (column-major).
Eigen::Matrix<double, 9, 1> attitudeRegressor(const Quat& attitude);

// Pure batch estimate over a set of observations. Refused (with the smallest ‖Ĝ‖_F seen) when
// too few samples qualify and no fallback is allowed.
Result<BackgroundEstimate> estimateBackground(const std::vector<ArrayObservation>& observations,
                                              const BackgroundOptions& options = {});

// Running version for a stream (the localisation process): feed every observation, quiet ones
// are accumulated (world mean only; the attitude model needs the batch estimate). No fallback
// here: a stream has no "quietest so far" that is safe to use.
class BackgroundAccumulator {
 public:
  explicit BackgroundAccumulator(BackgroundOptions options = {}) : options_(options) {}
  // Returns true when the observation was quiet and was accumulated.
  bool add(const ArrayObservation& obs);
  Result<BackgroundEstimate> estimate() const;
  std::size_t samples() const { return n_; }
  void reset();

 private:
  BackgroundOptions options_;
  std::size_t n_ = 0;
  Vec3 mean_ = Vec3::Zero();  // Welford running mean and sum of squared deviations
  Vec3 m2_ = Vec3::Zero();
  double max_norm_ = 0.0;
};

}  // namespace magtensor
