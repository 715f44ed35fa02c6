#pragma once
// Refused input or output, DDS-free (library magtensor_refusals; the components' DDS-free logic
// uses it too). Every refusal is counted by its caller (ComponentStatus reject_reasons), but the
// log gets one warning per episode, not one per item: a stuck or saturated sensor at 1 kHz would
// otherwise flood it and spend the CPU on log lines.
//
// An episode is a run of consecutive refusals on one stream: an output topic (the localiser's
// target_estimate and target), one instance of a keyed input topic (the compensator's raw
// samples of one array_id), one input source (the acquisition). The next valid item on the same
// stream ends it; the caller logs one line with how many were refused.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

namespace magtensor::dds {

// The first value of an item outside [min, max] (or non-finite), named by its IDL field.
struct OutOfScale {
  std::string field;  // e.g. "raw[2].y", "compensated_gradient(1,3)", "moment_covariance(1,2)"
  double value = 0.0;
  double min = 0.0, max = 0.0;
  std::string describe() const;  // "raw[2].y = 2e+06 outside [-1e+06, 1e+06]"
};

class RefusalEpisodes {
 public:
  // A refused item on `stream`: true when it opens an episode (the one to log as a warning).
  bool refuse(std::uint64_t stream);
  // A valid item on `stream`: how many refusals the episode it ends held (0: none was open).
  std::size_t accept(std::uint64_t stream);
  // Episodes still open (stream -> refusals so far), e.g. for a summary at stop.
  const std::map<std::uint64_t, std::size_t>& open() const { return open_; }

 private:
  std::map<std::uint64_t, std::size_t> open_;  // only streams with an open episode (few)
};

}  // namespace magtensor::dds
