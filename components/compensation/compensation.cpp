#include "compensation.hpp"

#include <cmath>

namespace magtensor {

TensorInvariants tensorInvariants(const Mat3& g) {
  TensorInvariants r;
  r.trace = g.trace();
  r.asymmetry_norm = (0.5 * (g - g.transpose())).norm();
  r.contraction = g.norm();
  return r;
}

Compensator::Compensator(std::uint32_t array_id, const Tetrahedron& geometry)
    : array_id_(array_id), geometry_(geometry) {}

std::optional<Rejection> Compensator::offer(const Calibration& c, std::uint32_t array_id) {
  const std::string name = "calibration version " + std::to_string(c.version) + " (" + c.method + ")";
  if (array_id != array_id_)
    return Rejection{"calibration_other_array", name + " is for array " + std::to_string(array_id) +
                                                    ", this compensator serves array " + std::to_string(array_id_)};
  if (current_ && c.version <= current_->version)
    return Rejection{"calibration_stale", name + " is not newer than version " + std::to_string(current_->version) +
                                              " in use"};
  bool finite = c.ef.E.allFinite() && c.ef.F.allFinite();
  for (const auto& s : c.sensors) finite = finite && s.M.allFinite() && s.offset.allFinite();
  for (const auto& e : c.eddy) finite = finite && e.allFinite();
  finite = finite && std::isfinite(c.eddy_sample_period_s);
  if (!finite) return Rejection{"calibration_not_finite", name + " has non-finite parameters"};
  if (c.eddy_sample_period_s < 0.0 || (c.hasEddy() && c.kind != CalibrationKind::SensorLevel))
    return Rejection{"calibration_bad_eddy", name + " has eddy terms with a negative sample period or on a "
                                                    "calibration kind other than sensor_level"};
  current_ = c;
  return std::nullopt;
}

std::variant<TensorResult, Rejection> Compensator::process(const RawSample& s) {
  const std::string name = "raw sample " + std::to_string(s.sequence) + " of array " + std::to_string(s.array_id);
  if (s.array_id != array_id_)
    return Rejection{"sample_other_array", name + ": this compensator serves array " + std::to_string(array_id_)};
  for (int i = 0; i < kSensorCount; ++i)
    if (!s.raw[i].allFinite())
      return Rejection{"sample_not_finite", name + ": sensor " + std::to_string(i + 1) + " reading is not finite"};
  TensorResult r;
  r.array_id = s.array_id;
  r.sequence = s.sequence;
  r.source_timestamp_ns = s.timestamp_ns;
  r.raw_gradient = geometry_.gradient(s.raw);
  r.raw_invariants = tensorInvariants(r.raw_gradient);
  if (current_) {
    r.compensated_valid = true;
    r.compensated = compensatedTensor(*current_, geometry_, s.raw, eddy_filter_, s.sequence, &r.calibrated_field);
    r.compensated_invariants = tensorInvariants(r.compensated);
    r.calibration_version = current_->version;
    r.calibration_method = current_->method;
  } else {
    r.calibrated_field = s.raw[0];  // no sensor-level correction known: the raw B'_1
  }
  return r;
}

}  // namespace magtensor
