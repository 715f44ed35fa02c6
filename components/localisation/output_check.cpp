#include "output_check.hpp"

namespace magtensor {

const char* toString(OutputGate::Topic t) { return t == OutputGate::Topic::Estimate ? "target_estimate" : "target"; }

namespace {
// Keeps the first value outside its interval; `!(lo <= v && v <= hi)` also catches NaN.
struct Checker {
  std::optional<OutOfScale> bad;
  void value(const std::string& field, double v, double lo, double hi) {
    if (!bad && !(lo <= v && v <= hi)) bad = OutOfScale{field, v, lo, hi};
  }
  void vec(const std::string& field, const Vec3& v, double limit) {
    static const char* axis[] = {".x", ".y", ".z"};
    for (int i = 0; i < 3; ++i) value(field + axis[i], v[i], -limit, limit);
  }
  // A covariance: variances in [0, σ²]; off-diagonal entries within ±σ² (|c_ij| ≤ √(c_ii c_jj)).
  void covariance(const std::string& field, const Mat3& c, double sigma) {
    const double var = sigma * sigma;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        value(field + "(" + std::to_string(r + 1) + "," + std::to_string(k + 1) + ")", c(r, k), r == k ? 0.0 : -var,
              var);
  }
};
}  // namespace

std::optional<OutOfScale> checkEstimate(const TargetEstimateOutput& e, const OutputFullScale& fs) {
  Checker c;
  c.vec("position", e.dipole.position, fs.position_m);
  c.vec("moment", e.dipole.moment, fs.moment_Am2);
  c.value("range", e.range_m, 0.0, fs.range_m);  // of position from the array (not a message field)
  c.covariance("position_covariance", e.position_covariance, fs.position_sigma_m);
  c.covariance("moment_covariance", e.moment_covariance, fs.moment_sigma_Am2);
  c.value("quality", e.quality, 0.0, 1.0);
  c.value("residual_rms", e.residual_rms_nT, 0.0, fs.field_nT);
  return c.bad;
}

std::optional<OutOfScale> checkTarget(const SurveyTarget& t, const OutputFullScale& fs) {
  Checker c;
  c.vec("position", t.dipole.position, fs.position_m);
  c.vec("moment", t.dipole.moment, fs.moment_Am2);
  c.value("closest_range", t.closest_range_m, 0.0, fs.range_m);
  c.covariance("position_covariance", t.covariance.block<3, 3>(0, 0), fs.position_sigma_m);
  c.covariance("moment_covariance", t.covariance.block<3, 3>(3, 3), fs.moment_sigma_Am2);
  c.value("residual_rms", t.residual_rms_nT, 0.0, fs.field_nT);
  c.value("signal_rms", t.signal_rms_nT, 0.0, fs.field_nT);
  c.value("noise", t.noise_nT, 0.0, fs.field_nT);
  return c.bad;
}

void OutputGate::refuse(Step& s, Topic topic, std::uint32_t id, std::uint64_t seq, OutOfScale what) {
  const bool start = episodes_.refuse(static_cast<std::uint64_t>(topic));
  s.refused.push_back(Refusal{topic, id, seq, std::move(what), start});
}

void OutputGate::accept(Step& s, Topic topic) {
  if (const auto e = episodes_.accept(static_cast<std::uint64_t>(topic))) s.ended.push_back(EpisodeEnd{topic, e->refused});
}

std::map<OutputGate::Topic, std::size_t> OutputGate::openEpisodes() const {
  std::map<Topic, std::size_t> out;
  for (const auto& [topic, e] : episodes_.open()) out[static_cast<Topic>(topic)] = e.refused;
  return out;
}

OutputGate::Step OutputGate::estimate(const TargetEstimateOutput& e) {
  Step s;
  if (auto bad = checkEstimate(e, fs_)) {
    refuse(s, Topic::Estimate, e.target_id, e.last_sequence, std::move(*bad));
    return s;
  }
  accept(s, Topic::Estimate);
  s.publish = true;
  return s;
}

OutputGate::Step OutputGate::targets(const std::vector<TargetListEntry>& entries) {
  Step s;
  for (const auto& e : entries) {
    const std::uint32_t id = e.target.id;
    const bool held_open = open_written_.count(id) != 0;
    if (e.state == TargetListEntry::State::Withdrawn) {
      if (held_open) s.writes.push_back(e);  // nothing to dispose if its open entries were all refused
      open_written_.erase(id);
      continue;
    }
    if (auto bad = checkTarget(e.target, fs_)) {
      refuse(s, Topic::Target, id, e.target.last_index, std::move(*bad));
      if (e.state == TargetListEntry::State::Closed && held_open) {
        TargetListEntry w;  // readers hold an open entry that closed to no valid target
        w.state = TargetListEntry::State::Withdrawn;
        w.array_id = e.array_id;
        w.target.id = id;
        s.writes.push_back(std::move(w));
        open_written_.erase(id);
      }
      continue;
    }
    accept(s, Topic::Target);
    s.writes.push_back(e);
    if (e.state == TargetListEntry::State::Open) open_written_.insert(id);
    else open_written_.erase(id);
  }
  return s;
}

}  // namespace magtensor
