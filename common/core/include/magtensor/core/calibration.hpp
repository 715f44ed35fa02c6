#pragma once
// The result of an identification and how it is applied to raw readings. The same structure
// is produced by every identification method, published on the calibration topic and used by
// the compensator and the offline evaluator.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/core/sensor_error.hpp"

namespace magtensor {

enum class CalibrationKind {
  None,         // no correction: Ĝ = G'
  Linearised,   // §4: Ĝ = G' − Ê·B1m − F̂
  SensorLevel,  // §6: correct each sensor, then difference
};

struct Calibration {
  std::string method;
  CalibrationKind kind = CalibrationKind::None;
  EfParameters ef;                                  // used when kind == Linearised
  std::array<SensorCorrection, kSensorCount> sensors;  // used when kind == SensorLevel
  int rank = 0;                                     // determined combinations of the problem
  int parameter_count = 0;                          // size of the problem (36 for E/F)
  std::vector<std::vector<double>> undetermined;    // null-space basis, one vector per combination
  std::string pinning;                              // how undetermined combinations were fixed
  double residual_rms = 0.0;                        // RMS of the fit residual (nT/m or nT)
  std::size_t samples_used = 0;
  std::string solver_status;
  int iterations = 0;
  double wall_ms = 0.0;
  std::uint64_t version = 0;
  // §10 eddy terms (appended; sensor-level calibrations only): B̂_i = M_i(B'_i − o_i) − eddy[i]·d̂
  // with d̂ the causal derivative (EddyFilter) of sensor 1's corrected field over samples
  // eddy_sample_period_s apart. eddy_sample_period_s == 0: no eddy terms.
  std::array<Mat3, kSensorCount> eddy{Mat3::Zero(), Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};  // s
  double eddy_sample_period_s = 0.0;
  bool hasEddy() const { return eddy_sample_period_s > 0.0; }
};

// §10: backward-difference weights of order n (1..4) for the derivative at the newest sample,
// w[0] on the newest: d̂ = Σ_j w[j] x_(k−j) / Δt. Order 4 (5 samples) is exact for quartics.
const std::vector<double>& backwardDifferenceWeights(int order);
constexpr int kEddyDerivativeOrder = 4;

// §10: the stateful part of compensating with eddy terms. c_k, the eddy-corrected sensor-1 field,
// enters its own derivative: (I + w0 E_1/Δt) c_k = M_1(B'_1 − o_1) − E_1 Σ_(j≥1) w_j c_(k−j)/Δt,
// solved per sample. Feed samples in order; the first sample, a gap in the sequence numbers or
// another calibration (method or version differs) restarts it (order grows 1..4 as history builds; d̂ = 0 on the first).
class EddyFilter {
 public:
  // Corrected readings of all four sensors for this sample (static correction when the
  // calibration has no eddy terms).
  SensorVectors correct(const Calibration& cal, const SensorVectors& raw, std::uint64_t sequence);
  void reset();
  const Vec3& lastDerivative() const { return derivative_; }  // d̂ of the last sample (nT/s)

 private:
  std::vector<Vec3> history_;  // c_(k−1), c_(k−2), ... newest first, at most 4
  bool started_ = false;
  std::uint64_t last_sequence_ = 0;
  std::string calibration_method_;
  std::uint64_t calibration_version_ = 0;
  Vec3 derivative_ = Vec3::Zero();
};

// Ĝ with the filter's state (any calibration kind; eddy terms applied when present). Sets
// *calibrated_field (sensor 1, corrected) if given.
Mat3 compensatedTensor(const Calibration& cal, const Tetrahedron& geometry, const SensorVectors& raw,
                       EddyFilter& filter, std::uint64_t sequence, Vec3* calibrated_field = nullptr);

// Ĝ for one raw sample (four body-frame readings) under a calibration. A calibration with eddy
// terms needs the sample history: this overload throws std::invalid_argument for one (use the
// EddyFilter overload below).
Mat3 compensatedTensor(const Calibration& cal, const Tetrahedron& geometry, const SensorVectors& raw);
// Calibrated field at sensor 1 (the array's field estimate used downstream): corrected for
// sensor-level calibrations, the raw sensor-1 reading otherwise.
Vec3 calibratedField(const Calibration& cal, const SensorVectors& raw);

const char* toString(CalibrationKind k);

}  // namespace magtensor
