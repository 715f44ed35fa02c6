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

std::string describe(const SegmentHealth& h) {
  return std::to_string(h.samples) + " samples, " + std::to_string(h.gaps) + " gaps, " + std::to_string(h.missing) +
         " missing, longest contiguous run " + std::to_string(h.longest_run);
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

void Identifier::add(std::deque<RawSample>& v, Track& t, const RawSample& s) {
  if (t.last_sequence && (s.sequence != *t.last_sequence + 1 || t.interrupted)) {
    // A gap: samples lost (sequence jump) or the stream stalled (idle, counted by onIdle).
    if (!t.interrupted) ++t.health.gaps;
    if (s.sequence > *t.last_sequence + 1) t.health.missing += s.sequence - *t.last_sequence - 1;
    t.run_start = v.size();
  }
  t.interrupted = false;
  v.push_back(s);
  t.last_sequence = s.sequence;
  t.health.samples = v.size();
  if (v.size() - t.run_start > t.health.longest_run) {
    t.health.longest_run = v.size() - t.run_start;
    t.longest_begin = t.run_start;
  }
  if (v.size() > settings_.max_segment_samples) {  // bounded: the oldest sample goes
    v.pop_front();
    if (t.run_start > 0) --t.run_start;
    if (t.longest_begin > 0) --t.longest_begin;
    else if (t.health.longest_run > 0) --t.health.longest_run;
    t.health.samples = v.size();
  }
}

bool Identifier::onSample(const RawSample& s) {
  if (s.array_id != settings_.array_id) return false;
  const SegmentKind k = kindOf(s);
  Track* track = k == SegmentKind::Manoeuvre ? &manoeuvre_track_ : k == SegmentKind::TargetWindow ? &window_track_ : nullptr;
  // The source restarted (sequence went back): whatever is open is not continued.
  const bool restarted = track && track->last_sequence && s.sequence <= *track->last_sequence;
  if (k != open_ || restarted) {
    const bool resume = k != SegmentKind::None && k == resumable_ && !restarted;
    if (k != open_) endSegment();
    if (!resume) {
      // A new segment replaces the old one of its kind.
      if (k == SegmentKind::Manoeuvre) manoeuvre_.clear(), manoeuvre_track_ = Track{};
      if (k == SegmentKind::TargetWindow) window_.clear(), window_track_ = Track{};
    }
    open_ = k;
  }
  resumable_ = SegmentKind::None;
  if (k == SegmentKind::Manoeuvre) add(manoeuvre_, manoeuvre_track_, s);
  if (k == SegmentKind::TargetWindow) add(window_, window_track_, s);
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
      manoeuvre_track_ = Track{};
      window_track_ = Track{};
      resumable_ = SegmentKind::None;
      open_ = SegmentKind::None;
      segment_ended_ = identify_requested_ = false;
      break;
  }
}

void Identifier::onIdle() {
  // A segment opened by a request lasts until its stop request, however long the pause.
  if (forced_manoeuvre_ || forced_window_) return;
  // The gap is counted now (the segment may never continue); the next sample of the same
  // segment starts a new run (and adds the sequence numbers skipped meanwhile).
  Track* t = open_ == SegmentKind::Manoeuvre ? &manoeuvre_track_ : open_ == SegmentKind::TargetWindow ? &window_track_ : nullptr;
  if (t && !t->interrupted) {
    ++t->health.gaps;
    t->interrupted = true;
    t->refusal_reported = false;
  }
  resumable_ = open_;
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
  if (settings_.use_manoeuvre && !usable(manoeuvre_, manoeuvre_track_, settings_.min_manoeuvre_samples)) return false;
  if (settings_.use_target_window && !usable(window_, window_track_, settings_.min_window_samples)) return false;
  return true;
}

bool Identifier::usable(const std::deque<RawSample>& v, const Track& t, std::size_t minimum) const {
  if (!t.health.broken()) return v.size() >= minimum;
  return settings_.min_contiguous_samples > 0 && t.health.longest_run >= settings_.min_contiguous_samples &&
         t.health.longest_run >= minimum;
}

std::vector<RawSample> Identifier::usedSamples(const std::deque<RawSample>& v, const Track& t) const {
  if (!t.health.broken()) return std::vector<RawSample>(v.begin(), v.end());
  return std::vector<RawSample>(v.begin() + static_cast<std::ptrdiff_t>(t.longest_begin),
                                v.begin() + static_cast<std::ptrdiff_t>(t.longest_begin + t.health.longest_run));
}

std::vector<std::string> Identifier::takeRefusals() {
  std::vector<std::string> out;
  if (open_ != SegmentKind::None || !segment_ended_) return out;
  auto check = [&](bool used, const std::deque<RawSample>& v, Track& t, std::size_t minimum, const char* what) {
    if (!used || !t.health.broken() || t.refusal_reported || usable(v, t, minimum)) return;
    t.refusal_reported = true;
    out.push_back(std::string(what) + ": broken segment (" + describe(t.health) + "), below the " +
                  std::to_string(settings_.min_contiguous_samples) + " contiguous samples required: not used");
  };
  check(settings_.use_manoeuvre, manoeuvre_, manoeuvre_track_, settings_.min_manoeuvre_samples, "manoeuvre");
  check(settings_.use_target_window, window_, window_track_, settings_.min_window_samples, "target window");
  return out;
}

IdentificationInput Identifier::input() const {
  IdentificationInput in{geometry_, {}, {}, {}, settings_.earth_field_world, settings_.ranges, 0.0, {}};
  bool all_attitudes = true;
  for (const auto& s : usedSamples(manoeuvre_, manoeuvre_track_)) {
    in.manoeuvre.push_back(s.raw);
    auto it = attitude_.find(s.sequence);
    if (it == attitude_.end()) all_attitudes = false;
    else in.manoeuvre_attitude.push_back(it->second);
  }
  // Attitudes only when every manoeuvre sample has one (the methods take all or none).
  if (!all_attitudes) in.manoeuvre_attitude.clear();
  // §10: sequence numbers (a gap restarts the rate estimate) and the sample period, the median
  // time step between consecutive samples.
  // (the samples identification uses: a broken segment's longest run)
  const std::vector<RawSample> used = usedSamples(manoeuvre_, manoeuvre_track_);
  std::vector<double> steps;
  for (std::size_t k = 0; k < used.size(); ++k) {
    in.manoeuvre_sequence.push_back(used[k].sequence);
    if (k > 0 && used[k].sequence == used[k - 1].sequence + 1)
      steps.push_back(1e-9 * static_cast<double>(used[k].timestamp_ns - used[k - 1].timestamp_ns));
  }
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
    in.sample_period_s = steps[steps.size() / 2];
  }
  for (const auto& s : usedSamples(window_, window_track_)) in.target_window.push_back(s.raw);
  return in;
}

Calibration Identifier::identifyNow(std::int64_t now_ms) {
  segment_ended_ = identify_requested_ = false;
  Calibration c = identify(settings_.method, input(), settings_.options);
  c.version = version_ = nextCalibrationVersion(version_, now_ms);
  // What the calibration was identified from, for its users to judge.
  for (const auto& [used, t] : {std::pair{settings_.use_manoeuvre, &manoeuvre_track_},
                                std::pair{settings_.use_target_window, &window_track_}})
    if (used) {
      c.segment_gaps += t->health.gaps;
      c.segment_samples_missing += t->health.missing;
    }
  return c;
}

}  // namespace magtensor
