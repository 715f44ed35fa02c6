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

Compensator::Compensator(std::uint32_t array_id, const Tetrahedron& geometry, FullScale full_scale,
                         std::size_t refusal_quiet_samples)
    : array_id_(array_id), geometry_(geometry), full_scale_(full_scale), episodes_(refusal_quiet_samples) {}

namespace {
// The first entry of `m` that is non-finite or beyond ±limit, named as its IDL field:
// "field(r,c)" for a matrix, "field.x" for a vector (r, c from 1 as in the localiser's names).
template <typename M>
std::optional<dds::OutOfScale> outOfScale(const char* field, const M& m, double limit) {
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c)
      if (!(std::abs(m(r, c)) <= limit)) {
        const std::string at = m.cols() == 1 ? std::string(".") + "xyz"[r]
                                             : "(" + std::to_string(r + 1) + "," + std::to_string(c + 1) + ")";
        return dds::OutOfScale{field + at, m(r, c), -limit, limit};
      }
  return std::nullopt;
}
}  // namespace

std::optional<Rejection> Compensator::offer(const Calibration& c, std::uint32_t array_id) {
  const std::string name = "calibration version " + std::to_string(c.version) + " (" + c.method + ")";
  if (array_id != array_id_)
    return Rejection{"calibration_other_array", name + " is for array " + std::to_string(array_id) +
                                                    ", this compensator serves array " + std::to_string(array_id_)};
  if (current_ && c.version <= current_->version)
    return Rejection{"calibration_stale", name + " is not newer than version " + std::to_string(current_->version) +
                                              " in use"};
  // Defence in depth: the intake ran checkCalibration(); never apply a non-finite one anyway.
  bool finite = c.ef.E.allFinite() && c.ef.F.allFinite();
  for (const auto& s : c.sensors) finite = finite && s.M.allFinite() && s.offset.allFinite();
  for (const auto& e : c.eddy) finite = finite && e.allFinite();
  finite = finite && std::isfinite(c.eddy_sample_period_s);
  if (!finite) return Rejection{"calibration_not_finite", name + " has non-finite parameters"};
  current_ = c;
  return std::nullopt;
}

std::variant<TensorResult, Rejection> Compensator::process(const RawSample& s) {
  auto out = compute(s);
  if (auto* r = std::get_if<Rejection>(&out)) r->episode_start = episodes_.refuse(s.array_id);
  else std::get<TensorResult>(out).episode_ended = episodes_.accept(s.array_id);
  return out;
}

std::variant<TensorResult, Rejection> Compensator::compute(const RawSample& s) {
  // Names are built only for a refusal: this runs for every sample (1 kHz).
  auto name = [&] { return "raw sample " + std::to_string(s.sequence) + " of array " + std::to_string(s.array_id); };
  if (s.array_id != array_id_)
    return Rejection{"sample_other_array", name() + ": this compensator serves array " + std::to_string(array_id_)};
  static const char* const kRaw[kSensorCount] = {"raw[0]", "raw[1]", "raw[2]", "raw[3]"};  // IDL: index 0 = sensor 1
  for (int i = 0; i < kSensorCount; ++i)
    if (!s.raw[i].allFinite())
      return Rejection{"sample_not_finite", name() + ": sensor " + std::to_string(i + 1) + " reading is not finite",
                       outOfScale(kRaw[i], s.raw[i], full_scale_.field_nT)};
  for (int i = 0; i < kSensorCount; ++i)
    if (auto w = outOfScale(kRaw[i], s.raw[i], full_scale_.field_nT))
      return Rejection{"sample_out_of_range",
                       name() + ": sensor " + std::to_string(i + 1) + " reading " + w->describe() + " nT (field full scale)", w};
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
  // Outputs are checked too: finite inputs can still overflow (e.g. G' of ±1.7e308 readings).
  auto output = [&](std::optional<dds::OutOfScale> w, const char* unit) -> std::optional<Rejection> {
    if (!w) return std::nullopt;
    return Rejection{"output_out_of_range", name() + ": " + w->describe() + " " + unit + " (non-finite or beyond full scale)", w};
  };
  const double g = full_scale_.gradient_nT_per_m;
  if (auto rej = output(outOfScale("raw_gradient", r.raw_gradient, g), "nT/m")) return *rej;
  if (auto rej = output(outOfScale("compensated_gradient", r.compensated, g), "nT/m")) return *rej;
  if (auto rej = output(outOfScale("calibrated_field", r.calibrated_field, full_scale_.field_nT), "nT")) return *rej;
  const TensorInvariants* inv[] = {&r.raw_invariants, &r.compensated_invariants};
  for (const auto* t : inv)
    if (!std::isfinite(t->trace) || !std::isfinite(t->asymmetry_norm) || !std::isfinite(t->contraction))
      return Rejection{"output_out_of_range", name() + ": tensor invariants not finite"};
  return r;
}

}  // namespace magtensor
