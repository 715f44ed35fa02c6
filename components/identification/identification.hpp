#pragma once
// Identification logic, DDS-free: collects the tagged segments of the raw stream (phase tags
// and calibration requests), decides when to identify, runs the configured method through
// identify() of the identification library and numbers the calibrations it produces.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "magtensor/core/calibration_check.hpp"
#include "magtensor/identification/identify.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

enum class SegmentKind { None, Manoeuvre, TargetWindow };

// How complete a collected segment is.
struct SegmentHealth {
  std::size_t samples = 0;       // collected
  std::size_t gaps = 0;          // sequence jumps and idle periods inside the segment
  std::size_t missing = 0;       // sequence numbers skipped inside it
  std::size_t longest_run = 0;   // longest run without a gap
  bool broken() const { return gaps > 0; }
};
std::string describe(const SegmentHealth& h);

enum class Request { StartManoeuvre, StopManoeuvre, StartTargetWindow, StopTargetWindow, IdentifyNow, Reset };

struct IdentifierSettings {
  std::string method;                // a name of identificationMethods()
  std::uint32_t array_id = 1;
  bool use_manoeuvre = true;         // which segments the method is given (and waits for)
  bool use_target_window = false;
  std::size_t min_manoeuvre_samples = 10;
  // Bound on each collected segment (memory ~200 B a sample): beyond it the oldest samples of
  // the segment are dropped, so an endless manoeuvre keeps the most recent ones.
  std::size_t max_segment_samples = 20000;
  std::size_t min_window_samples = 10;
  // A segment with a sequence gap or an idle period inside is broken (a link cut, a stall):
  // it is used only when its longest contiguous run has at least this many samples, and then
  // only that run. 0: a broken segment is never used.
  std::size_t min_contiguous_samples = 0;
  SensorVectors positions{};        // nominal sensor positions (body frame, m)
  ErrorRanges ranges;
  std::optional<Vec3> earth_field_world;
  IdentificationOptions options;
};

class Identifier {
 public:
  explicit Identifier(IdentifierSettings settings);

  // A raw sample of our array (others are ignored: returns false). Samples of a collected
  // segment kind are kept; a change of segment kind ends the open segment. A new segment of
  // a kind replaces the previous one of that kind.
  bool onSample(const RawSample& s);
  void onNavigation(std::uint64_t sequence, const Quat& attitude);
  void onRequest(Request r);
  // No sample for a while: the open segment (if any) has ended, unless a request opened it;
  // it counts as broken (the stream stopped inside it). Samples of the same kind that follow
  // without another phase in between continue it (after a link cut).
  void onIdle();
  // A calibration version seen anywhere (calibration topic, tensors): ours will be above it,
  // unless it is dated more than `future_ms` after `now_ms` (calibrationVersion() scheme), which
  // an honest identifier never issues: then it is ignored (returns false), so one injected
  // 2^64−1 cannot push our numbers into wrapping.
  bool observeVersion(std::uint64_t version, std::int64_t now_ms, std::int64_t future_ms);

  // True when a segment ended (or identify-now was requested) since the last attempt and the
  // collected data satisfies the configured inputs (always true after identify-now).
  bool shouldIdentify() const;
  // Runs the method on what is collected. Returns the calibration with the next version
  // (nextCalibrationVersion() at `now_ms`, Unix ms), or throws IdentificationError /
  // std::invalid_argument (the attempt is consumed either way).
  Calibration identifyNow(std::int64_t now_ms);

  std::size_t manoeuvreSamples() const { return manoeuvre_.size(); }
  std::size_t attitudesKept() const { return attitude_.size(); }
  // Attitudes kept for raw samples not (yet) collected: 10 s at 1 kHz.
  static constexpr std::uint64_t kRecentAttitudes = 10000;
  std::size_t windowSamples() const { return window_.size(); }
  SegmentHealth manoeuvreHealth() const { return manoeuvre_track_.health; }
  SegmentHealth windowHealth() const { return window_track_.health; }
  // A broken segment that ended and cannot be used, once per segment ("manoeuvre: ..."), for
  // the component to report; empty when there is none.
  std::vector<std::string> takeRefusals();
  std::uint64_t lastVersion() const { return version_; }
  const IdentifierSettings& settings() const { return settings_; }
  IdentificationInput input() const;  // what identifyNow() hands to identify()

 private:
  struct Track {
    SegmentHealth health;
    std::optional<std::uint64_t> last_sequence;
    std::size_t run_start = 0, longest_begin = 0;
    bool interrupted = false;  // idle since the last sample
    bool refusal_reported = false;
  };
  SegmentKind kindOf(const RawSample& s) const;
  void endSegment();
  void add(std::deque<RawSample>& v, Track& t, const RawSample& s);
  bool usable(const std::deque<RawSample>& v, const Track& t, std::size_t minimum) const;
  // The samples identification uses: all, or the longest contiguous run of a broken segment.
  std::vector<RawSample> usedSamples(const std::deque<RawSample>& v, const Track& t) const;

  IdentifierSettings settings_;
  Tetrahedron geometry_;
  std::deque<RawSample> manoeuvre_, window_;  // each at most max_segment_samples
  std::map<std::uint64_t, Quat> attitude_;  // by raw-sample sequence (navigation topic)
  Track manoeuvre_track_, window_track_;
  std::uint64_t latest_nav_ = 0;
  SegmentKind open_ = SegmentKind::None;
  SegmentKind resumable_ = SegmentKind::None;  // ended by idle: the same kind continues it
  bool forced_manoeuvre_ = false, forced_window_ = false;
  bool segment_ended_ = false, identify_requested_ = false;
  std::uint64_t version_ = 0;
};

}  // namespace magtensor
