#include "identification.hpp"

#include <algorithm>

namespace magtensor {

Identifier::Identifier(IdentifierSettings settings)
    : settings_(std::move(settings)), geometry_(settings_.positions) {
  const auto known = identificationMethods();
  if (std::find(known.begin(), known.end(), settings_.method) == known.end()) {
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw std::invalid_argument("identification method '" + settings_.method + "' unknown; known: " + list);
  }
  if (!settings_.use_manoeuvre && !settings_.use_target_window)
    throw std::invalid_argument("identifier uses neither the manoeuvre nor the target window");
}

SegmentKind Identifier::kindOf(const RawSample& s) const {
  if (forced_manoeuvre_) return settings_.use_manoeuvre ? SegmentKind::Manoeuvre : SegmentKind::None;
  if (forced_window_) return settings_.use_target_window ? SegmentKind::TargetWindow : SegmentKind::None;
  if (s.phase == Phase::CalibrationManoeuvre && settings_.use_manoeuvre) return SegmentKind::Manoeuvre;
  if (s.phase == Phase::TargetWindow && settings_.use_target_window) return SegmentKind::TargetWindow;
  return SegmentKind::None;
}

void Identifier::endSegment() {
  if (open_ != SegmentKind::None) segment_ended_ = true;
  open_ = SegmentKind::None;
}

bool Identifier::onSample(const RawSample& s) {
  if (s.array_id != settings_.array_id) return false;
  const SegmentKind k = kindOf(s);
  if (k != open_) {
    endSegment();
    if (k == SegmentKind::Manoeuvre) manoeuvre_.clear();  // a new segment replaces the old one
    if (k == SegmentKind::TargetWindow) window_.clear();
    open_ = k;
  }
  auto keep = [&](std::deque<RawSample>& segment) {
    segment.push_back(s);
    while (segment.size() > settings_.max_segment_samples) segment.pop_front();
  };
  if (k == SegmentKind::Manoeuvre) keep(manoeuvre_);
  if (k == SegmentKind::TargetWindow) keep(window_);
  return true;
}

void Identifier::onNavigation(std::uint64_t sequence, const Quat& attitude) {
  attitude_[sequence] = attitude;
  // Memory stays bounded on an unbounded stream: an attitude is kept only while its raw
  // sample is in the collected manoeuvre, or for the last kRecentAttitudes sequences (the
  // raw sample may arrive after its navigation). A numbering that restarts (a new source)
  // moves the window back.
  if (sequence + kRecentAttitudes < latest_nav_) latest_nav_ = sequence;
  latest_nav_ = std::max(latest_nav_, sequence);
  const std::uint64_t lo = latest_nav_ > kRecentAttitudes ? latest_nav_ - kRecentAttitudes : 0;
  const std::uint64_t hi = latest_nav_ + kRecentAttitudes;
  auto drop = [&](std::uint64_t from, std::uint64_t to) {  // erase keys in [from, to)
    if (from < to) attitude_.erase(attitude_.lower_bound(from), attitude_.lower_bound(to));
  };
  if (manoeuvre_.empty()) {
    drop(0, lo);
  } else {
    const std::uint64_t a = std::min(manoeuvre_.front().sequence, manoeuvre_.back().sequence);
    const std::uint64_t b = std::max(manoeuvre_.front().sequence, manoeuvre_.back().sequence) + 1;
    drop(0, std::min(a, lo));
    drop(std::max(b, std::min(a, lo)), lo);
  }
  attitude_.erase(attitude_.upper_bound(hi), attitude_.end());
}

void Identifier::onRequest(Request r) {
  switch (r) {
    case Request::StartManoeuvre:
      endSegment();
      forced_manoeuvre_ = true;
      forced_window_ = false;
      break;
    case Request::StopManoeuvre:
      if (forced_manoeuvre_) endSegment();
      forced_manoeuvre_ = false;
      break;
    case Request::StartTargetWindow:
      endSegment();
      forced_window_ = true;
      forced_manoeuvre_ = false;
      break;
    case Request::StopTargetWindow:
      if (forced_window_) endSegment();
      forced_window_ = false;
      break;
    case Request::IdentifyNow:
      endSegment();
      identify_requested_ = true;
      break;
    case Request::Reset:
      manoeuvre_.clear();
      window_.clear();
      open_ = SegmentKind::None;
      segment_ended_ = identify_requested_ = false;
      break;
  }
}

void Identifier::onIdle() {
  // A segment opened by a request lasts until its stop request, however long the pause.
  if (forced_manoeuvre_ || forced_window_) return;
  endSegment();
}

bool Identifier::observeVersion(std::uint64_t v, std::int64_t now_ms, std::int64_t future_ms) {
  if (calibrationVersionTimeMs(v) > now_ms + future_ms) return false;
  version_ = std::max(version_, v);
  return true;
}

bool Identifier::shouldIdentify() const {
  if (identify_requested_) return true;
  if (!segment_ended_ || open_ != SegmentKind::None) return false;
  if (settings_.use_manoeuvre && manoeuvre_.size() < settings_.min_manoeuvre_samples) return false;
  if (settings_.use_target_window && window_.size() < settings_.min_window_samples) return false;
  return true;
}

IdentificationInput Identifier::input() const {
  IdentificationInput in{geometry_, {}, {}, {}, settings_.earth_field_world, settings_.ranges, 0.0, {}};
  bool all_attitudes = true;
  for (const auto& s : manoeuvre_) {
    in.manoeuvre.push_back(s.raw);
    auto it = attitude_.find(s.sequence);
    if (it == attitude_.end()) all_attitudes = false;
    else in.manoeuvre_attitude.push_back(it->second);
  }
  // Attitudes only when every manoeuvre sample has one (the methods take all or none).
  if (!all_attitudes) in.manoeuvre_attitude.clear();
  // §10: sequence numbers (a gap restarts the rate estimate) and the sample period, the median
  // time step between consecutive samples.
  std::vector<double> steps;
  for (std::size_t k = 0; k < manoeuvre_.size(); ++k) {
    in.manoeuvre_sequence.push_back(manoeuvre_[k].sequence);
    if (k > 0 && manoeuvre_[k].sequence == manoeuvre_[k - 1].sequence + 1)
      steps.push_back(1e-9 * static_cast<double>(manoeuvre_[k].timestamp_ns - manoeuvre_[k - 1].timestamp_ns));
  }
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
    in.sample_period_s = steps[steps.size() / 2];
  }
  for (const auto& s : window_) in.target_window.push_back(s.raw);
  return in;
}

Calibration Identifier::identifyNow(std::int64_t now_ms) {
  segment_ended_ = identify_requested_ = false;
  Calibration c = identify(settings_.method, input(), settings_.options);
  c.version = version_ = nextCalibrationVersion(version_, now_ms);
  return c;
}

}  // namespace magtensor
