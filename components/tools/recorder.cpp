#include "recorder.hpp"

#include <algorithm>
#include <set>
#include <unordered_set>
#include <sstream>

namespace magtensor {

std::optional<SequenceGap> Recorder::addTensor(const RecordedTensor& t) {
  tensors_.push_back(t);
  if (!seen_.insert(t.sequence).second) ++duplicates_;
  if (min_version_ > 0 && t.valid && t.version >= min_version_) counted_.insert(t.sequence);
  std::optional<SequenceGap> gap;
  if (next_ && t.sequence > *next_) {
    gap = SequenceGap{*next_, t.sequence - *next_};
    ++gaps_;
    missing_in_gaps_ += gap->missing;
  }
  if (!next_ || t.sequence >= *next_) next_ = t.sequence + 1;
  if (t.sequence + 1 < *next_ && t.sequence == 0) next_ = 1;  // a new source restarts at 0
  return gap;
}

void Recorder::addCalibration(const Calibration& c, const std::string& identifier) {
  calibrations_[c.version] = RecordedCalibration{c, identifier};
}

SequenceReport Recorder::sequences(std::size_t expected) const {
  SequenceReport r;
  std::set<std::uint64_t> s;
  for (const auto& t : tensors_)
    if (!s.insert(t.sequence).second) ++r.duplicates;
  r.distinct = s.size();
  for (std::size_t i = 0; i < expected; ++i)
    if (!s.count(i)) ++r.missing;
  return r;
}

std::map<std::uint64_t, std::size_t> Recorder::versions() const {
  std::map<std::uint64_t, std::size_t> v;
  for (const auto& t : tensors_) ++v[t.valid ? t.version : 0];
  return v;
}

VerifyReport Recorder::verify(const Scenario& scenario, const std::vector<SimulatedSample>& samples) const {
  VerifyReport r;
  const Tetrahedron geometry(scenario.nominalPositions());
  // §10: eddy terms need the stream; one filter per calibration version, fed in sequence order
  // (tensors_ arrive in order; a missing sample restarts the filter as in the compensator).
  std::map<std::uint64_t, EddyFilter> filters;
  for (const auto& t : tensors_) {
    if (t.sequence >= samples.size()) continue;
    const auto& raw = samples[t.sequence].sample.raw;
    r.max_abs_diff_raw = std::max(r.max_abs_diff_raw, (t.raw - geometry.gradient(raw)).cwiseAbs().maxCoeff());
    if (!t.valid) continue;
    auto it = calibrations_.find(t.version);
    if (it == calibrations_.end()) {
      ++r.unverifiable;
      continue;
    }
    const Mat3 offline = compensatedTensor(it->second.calibration, geometry, raw, filters[t.version], t.sequence);
    r.max_abs_diff_compensated = std::max(r.max_abs_diff_compensated, (t.compensated - offline).cwiseAbs().maxCoeff());
    ++r.checked;
  }
  return r;
}

CompensationScore Recorder::score(const Scenario& scenario, const std::vector<SimulatedSample>& samples,
                                  std::uint64_t version, std::size_t& scored) const {
  const auto& range = scenario.evaluation.score;
  const std::size_t first = scenario.globalIndex(range.segment, range.first);
  std::map<std::uint64_t, const RecordedTensor*> by_seq;
  for (const auto& t : tensors_)
    if (t.valid && t.version == version) by_seq[t.sequence] = &t;
  std::vector<Mat3> before, after, reference;
  for (std::size_t i = first; i < first + range.count && i < samples.size(); ++i) {
    auto it = by_seq.find(i);
    if (it == by_seq.end()) continue;
    before.push_back(it->second->raw);
    after.push_back(it->second->compensated);
    reference.push_back(samples[i].truth.gradient_ideal);  // §2, §7: score against G_ideal
  }
  scored = before.size();
  if (before.empty()) return {};
  return scoreCompensation(before, after, reference);
}

std::string csvField(const std::string& v) {
  // RFC 4180: a field holding a comma, quote, CR or LF is quoted, its quotes doubled.
  if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string Recorder::csvHeader() {
  std::string h = "sequence,source_timestamp_ns,valid,calibration_version,calibration_method";
  for (const char* p : {"raw", "comp"})
    for (int j = 1; j <= 3; ++j)
      for (int k = 1; k <= 3; ++k) h += "," + std::string(p) + "_g" + std::to_string(j) + std::to_string(k);
  return h + ",field_x,field_y,field_z,received_ns";
}

std::string Recorder::csvLine(const RecordedTensor& t) {
  std::ostringstream o;
  o.precision(17);
  o << t.sequence << ',' << t.source_timestamp_ns << ',' << (t.valid ? 1 : 0) << ',' << t.version << ','
    << csvField(t.method);
  for (const Mat3* m : {&t.raw, &t.compensated})
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) o << ',' << (*m)(j, k);
  o << ',' << t.field.x() << ',' << t.field.y() << ',' << t.field.z() << ',' << t.received_ns;
  return o.str();
}

}  // namespace magtensor
