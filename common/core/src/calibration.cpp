#include "magtensor/core/calibration.hpp"

#include <stdexcept>
#include <string>

namespace magtensor {

Mat3 compensatedTensor(const Calibration& cal, const Tetrahedron& geometry,
                       const SensorVectors& raw) {
  if (cal.hasEddy())
    throw std::invalid_argument("calibration '" + cal.method + "' has eddy terms (METHOD §10): "
                                "compensating it needs the sample history (EddyFilter)");
  switch (cal.kind) {
    case CalibrationKind::Linearised:
      return compensateEf(geometry.gradient(raw), raw[0], cal.ef);  // §4 eq. (27)
    case CalibrationKind::SensorLevel: {
      SensorVectors corrected;  // §6: correct every sensor, then difference
      for (int i = 0; i < kSensorCount; ++i) corrected[i] = cal.sensors[i].apply(raw[i]);
      return geometry.gradient(corrected);
    }
    case CalibrationKind::None: break;
  }
  return geometry.gradient(raw);
}

const std::vector<double>& backwardDifferenceWeights(int order) {
  static const std::vector<std::vector<double>> w = {
      {0.0},
      {1.0, -1.0},
      {1.5, -2.0, 0.5},
      {11.0 / 6.0, -3.0, 1.5, -1.0 / 3.0},
      {25.0 / 12.0, -4.0, 3.0, -4.0 / 3.0, 0.25},
  };
  if (order < 0 || order > kEddyDerivativeOrder)
    throw std::invalid_argument("backward difference order " + std::to_string(order) + " not in 0..4");
  return w[static_cast<std::size_t>(order)];
}

void EddyFilter::reset() {
  history_.clear();
  started_ = false;
  calibration_method_.clear();
  derivative_.setZero();
}

SensorVectors EddyFilter::correct(const Calibration& cal, const SensorVectors& raw, std::uint64_t sequence) {
  SensorVectors out;
  if (cal.kind != CalibrationKind::SensorLevel) {
    for (int i = 0; i < kSensorCount; ++i) out[i] = raw[i];
    return out;
  }
  for (int i = 0; i < kSensorCount; ++i) out[i] = cal.sensors[i].apply(raw[i]);
  if (!cal.hasEddy()) return out;
  if (!started_ || sequence != last_sequence_ + 1 || calibration_method_ != cal.method ||
      calibration_version_ != cal.version) {
    history_.clear();
    calibration_method_ = cal.method;
    calibration_version_ = cal.version;
  }
  started_ = true;
  last_sequence_ = sequence;
  const int order = static_cast<int>(history_.size());
  const std::vector<double>& w = backwardDifferenceWeights(order);
  const double dt = cal.eddy_sample_period_s;
  Vec3 h = Vec3::Zero();
  for (int j = 1; j <= order; ++j) h += w[static_cast<std::size_t>(j)] * history_[static_cast<std::size_t>(j - 1)];
  const Mat3& E1 = cal.eddy[0];
  const Vec3 c = (Mat3::Identity() + (w[0] / dt) * E1).partialPivLu().solve(out[0] - E1 * h / dt);
  derivative_ = order == 0 ? Vec3::Zero() : Vec3((w[0] * c + h) / dt);
  for (int i = 0; i < kSensorCount; ++i) out[i] -= cal.eddy[i] * derivative_;
  history_.insert(history_.begin(), c);
  if (history_.size() > static_cast<std::size_t>(kEddyDerivativeOrder)) history_.pop_back();
  return out;
}

Mat3 compensatedTensor(const Calibration& cal, const Tetrahedron& geometry, const SensorVectors& raw,
                       EddyFilter& filter, std::uint64_t sequence, Vec3* calibrated_field) {
  if (!cal.hasEddy()) {
    if (calibrated_field) *calibrated_field = calibratedField(cal, raw);
    return compensatedTensor(cal, geometry, raw);
  }
  const SensorVectors corrected = filter.correct(cal, raw, sequence);
  if (calibrated_field) *calibrated_field = corrected[0];
  return geometry.gradient(corrected);
}

Vec3 calibratedField(const Calibration& cal, const SensorVectors& raw) {
  if (cal.kind == CalibrationKind::SensorLevel) return cal.sensors[0].apply(raw[0]);
  return raw[0];
}

const char* toString(CalibrationKind k) {
  switch (k) {
    case CalibrationKind::Linearised: return "linearised";
    case CalibrationKind::SensorLevel: return "sensor_level";
    case CalibrationKind::None: break;
  }
  return "none";
}

}  // namespace magtensor
