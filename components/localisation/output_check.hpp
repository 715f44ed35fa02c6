#pragma once
// Outputs checked against a configured full scale (issue 10), DDS-free. As the compensator
// refuses a tensor beyond its full scale, the localiser never publishes an estimate or a
// target-list entry holding a value beyond these (or a non-finite one): it is refused, counted
// and its episode logged once, and the outputs around it go on as before.
//
// The limits are absurdity bounds, above the localiser's own quality gates (closed_form and
// refinement max_range_m = 150 m): values no measurement of this instrument can give.
// Defaults and why: deploy/config/localisation.xml <full_scale>, components/README.md.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "localisation.hpp"
#include "magtensor/dds/refusals.hpp"

namespace magtensor {

struct OutputFullScale {
  // Range from the array centroid (TargetEstimate: its newest sample; Target: closest_range).
  // A dipole's gradient falls as 3·10² |m|/r⁴ nT/m (m in A·m², r in m): at 1 km even a 10⁷ A·m²
  // source gives 3·10⁻³ nT/m, far below the closed form's 2 nT/m detection gate.
  double range_m = 1000.0;
  double position_m = 1.0e7;        // each world NED coordinate (the acquisition's position bound)
  double moment_Am2 = 1.0e10;       // each moment component (the scenario bound; a ship is ~10⁶)
  double field_nT = 1.0e6;          // residual_rms, signal_rms, noise (the magnetometers' full scale)
  double position_sigma_m = 1000.0; // √ of each position variance; |covariance entry| ≤ its square
  double moment_sigma_Am2 = 1.0e10; // the same for the moment covariance (A·m²)
};

// The first value outside [min, max] (or non-finite), named by its IDL field, e.g. "position.y",
// "moment_covariance(1,2)", "residual_rms" (shared with the compensator and the acquisition).
using dds::OutOfScale;

// TargetEstimate (topic magtensor/target_estimate) and Target (magtensor/target) values.
std::optional<OutOfScale> checkEstimate(const TargetEstimateOutput& e, const OutputFullScale& fs);
std::optional<OutOfScale> checkTarget(const SurveyTarget& t, const OutputFullScale& fs);

// The node's output stage: what is written, what is refused, when an episode (consecutive
// refusals on one topic, dds::RefusalEpisodes) starts and ends, so the log has one line per episode.
class OutputGate {
 public:
  explicit OutputGate(OutputFullScale fs) : fs_(fs) {}

  enum class Topic { Estimate, Target };
  struct Refusal {
    Topic topic;
    std::uint32_t target_id = 0;
    std::uint64_t last_sequence = 0;
    OutOfScale what;
    bool episode_start = false;  // first refusal on this topic since its last valid output
  };
  struct EpisodeEnd {
    Topic topic;
    std::size_t refused = 0;  // refusals in the episode a valid output just ended
  };
  struct Step {
    bool publish = false;                 // estimate(): write it
    std::vector<TargetListEntry> writes;  // targets(): the list writes to make, in order
    std::vector<Refusal> refused;
    std::vector<EpisodeEnd> ended;
  };

  Step estimate(const TargetEstimateOutput& e);
  // Out-of-scale entries are not written. An open entry readers hold whose closing fit is out of
  // scale is withdrawn (disposed: the anomaly gave no valid target); a refit of a closed target
  // that is out of scale is dropped (readers keep its last valid values); a withdrawal of an
  // entry never written is dropped (nothing to dispose).
  Step targets(const std::vector<TargetListEntry>& entries);

  const OutputFullScale& fullScale() const { return fs_; }
  // Episodes no valid output ended yet (topic -> refusals so far), for a summary at stop.
  std::map<Topic, std::size_t> openEpisodes() const;

 private:
  void refuse(Step& s, Topic topic, std::uint32_t id, std::uint64_t seq, OutOfScale what);
  void accept(Step& s, Topic topic);

  OutputFullScale fs_;
  // Streams: the two topics. Quiet run 1 (the next valid output ends an episode): outputs are
  // rare (a few per pass), a flapping one cannot flood the log.
  dds::RefusalEpisodes episodes_{1};
  std::set<std::uint32_t> open_written_;  // ids whose latest write is an open entry (≤ a few)
};

const char* toString(OutputGate::Topic t);  // "target_estimate" or "target" (topic roles)

}  // namespace magtensor
