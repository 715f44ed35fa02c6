#pragma once
// Refused input or output, DDS-free (library magtensor_refusals; the components' DDS-free logic
// uses it too). Every refusal is counted by its caller (ComponentStatus reject_reasons), but the
// log gets one warning per episode, not one per item: a stuck or saturated sensor at 1 kHz would
// otherwise flood it and spend the CPU on log lines.
//
// An episode is a run of consecutive refusals on one stream: an output topic (the localiser's
// target_estimate and target), one instance of a keyed input topic (the compensator's raw
// samples of one array_id), one input source (the acquisition). It ends after `quiet_run`
// consecutive valid items on the same stream (hysteresis): a refusal inside that run continues
// the episode, so a flapping input (one flaky bit, a sensor hovering at full scale) is one
// episode, not two lines per bad item. The valid items inside an episode are the caller's to use
// as always (they flow); the caller logs one end line with the counts.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace magtensor::dds {

// The first value of an item outside [min, max] (or non-finite), named by its IDL field.
struct OutOfScale {
  std::string field;  // e.g. "raw[2].y", "compensated_gradient(1,3)", "moment_covariance(1,2)"
  double value = 0.0;
  double min = 0.0, max = 0.0;
  std::string describe() const;  // "raw[2].y = 2e+06 outside [-1e+06, 1e+06]"
};

// Quiet run for raw-sample streams (compensator per array, acquisition per source; both
// configurable, <refusal_log quiet_samples=""/>): 0.1 s at 1 kHz, 10 s at the reference 10 Hz.
// A bad sample every < 100 is one episode; the worst flapping left (one bad in 101) logs 2 lines
// per 101 samples, ~20 lines/s at 1 kHz instead of 1000. Longer would hold the end line back
// (not the data) for too long at 10 Hz.
constexpr std::size_t kRawSampleQuietRun = 100;

class RefusalEpisodes {
 public:
  struct Episode {
    std::size_t refused = 0;      // refusals so far
    std::size_t interleaved = 0;  // valid items between its first and its last refusal
    std::size_t quiet = 0;        // valid items since its last refusal (it ends at quiet_run)
    bool operator==(const Episode& o) const {
      return refused == o.refused && interleaved == o.interleaved && quiet == o.quiet;
    }
  };
  // quiet_run >= 1 (0 is taken as 1): 1 = the next valid item ends an episode.
  explicit RefusalEpisodes(std::size_t quiet_run = 1) : quiet_run_(quiet_run ? quiet_run : 1) {}
  // A refused item on `stream`: true when it opens an episode (the one to log as a warning).
  bool refuse(std::uint64_t stream);
  // A valid item on `stream`: the episode it ends (its quiet_run-th consecutive valid item),
  // nullopt when none ends (none open, or the quiet run not complete yet).
  std::optional<Episode> accept(std::uint64_t stream);
  // Episodes still open (stream -> counts so far), e.g. for a summary at stop.
  const std::map<std::uint64_t, Episode>& open() const { return open_; }
  std::size_t quietRun() const { return quiet_run_; }

 private:
  std::size_t quiet_run_;
  std::map<std::uint64_t, Episode> open_;  // only streams with an open episode (few)
};

}  // namespace magtensor::dds
