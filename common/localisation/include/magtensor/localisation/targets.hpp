#pragma once
// Several targets along a survey (issue 12): the Localiser's per-sample output separated along
// the track into a target list, instead of one running estimate that jumps between targets.
//
// Anomaly: a run of samples with a closed form (the tensor is above the noise gate and looks
// like a dipole's), continued across refused samples for at most `max_gap_m` of track.
// Within an anomaly the per-sample estimates (the window's refinement where usable, else the
// closed form) are clustered along the track: an estimate farther than `jump_fraction` of its
// range from the median of its cluster's recent estimates starts a new cluster; clusters that
// span less than `min_cluster_m` of track are the transitions between targets and are dropped;
// neighbouring clusters at the same place are merged, and a cluster must hold the track's
// closest approach to its own position (else it is the fringe of another). Each remaining
// cluster is one target, fitted once more (refinement_problem.hpp) over the anomaly's samples
// within `fit_range_factor` × the closest range of its position — chosen by geometry, not by
// the clustering — thinned to `max_fit_samples`.
//
// Overlapping fields: one dipole cannot explain two. A target is flagged `overlapping` (with
// the reason) when the fit's residual RMS exceeds both max_residual_ratio × noise and
// max_residual_fraction of the target's own field there; when fewer than min_agreeing of the
// fit's samples gave estimates in its cluster (the estimate wanders: more than one source);
// when another target of the same anomaly contributes more than max_residual_fraction of its
// field over its samples; or when an anomaly has no stable cluster at all (then one flagged
// entry covers the whole anomaly).
// A flagged target is never "confident": its position is the best single-dipole guess only.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "magtensor/localisation/localiser.hpp"

namespace magtensor {

struct TargetSeparationOptions {
  double max_gap_m = 8.0;            // refused samples an anomaly bridges (track, m)
  double min_anomaly_m = 4.0;        // shorter anomalies are noise, not targets
  double jump_fraction = 0.05;       // of the range: a new cluster starts beyond this
  std::size_t cluster_median_samples = 200;  // recent estimates the cluster median is over
  double min_cluster_m = 6.0;        // clusters over less track are transitions
  double fit_range_factor = 2.0;     // final fit: samples within this × the closest range
  std::size_t max_fit_samples = 400;
  double noise_nT = 0.0;             // sensor σ; 0: the background's quiet-sample spread
  double max_residual_ratio = 3.0;   // residual RMS / noise above this …
  double max_residual_fraction = 0.01;  // … and above this fraction of the field: overlapping
  double min_agreeing = 0.5;         // of the fit's samples, the fraction in the cluster
  // Two dipoles fitted jointly (pair_fit.hpp) where one leaves a residual: reported as two
  // entries (still flagged) when the pair's residual is at least pair_improvement times smaller
  // and passes the residual test, both dipoles in range and at least pair_min_separation_m apart.
  bool pair_fit = true;
  double pair_improvement = 5.0;
  double pair_min_separation_m = 1.0;
  RefinementOptions refinement;      // the final fit's solver and gates (window limits unused)
};

// Why a target is flagged overlapping (bits of SurveyTarget::overlap_reasons; the same values
// as the OVERLAP_* constants of idl/target.idl).
enum OverlapReason : std::uint32_t {
  kOverlapResidual = 1,      // one dipole leaves a residual above noise and the field fraction
  kOverlapDisagreement = 2,  // fewer than min_agreeing of the nearby samples agree on one position
  kOverlapNeighbour = 4,     // another target of the same anomaly contributes to its samples
  kOverlapUnresolved = 8,    // the anomaly had no stable cluster at all
};

// The anomaly still being collected (what a streaming caller can report before it closes).
struct OpenAnomaly {
  std::uint32_t id = 0;      // the id its first target will get
  std::uint64_t first_index = 0, last_index = 0;
  std::int64_t first_timestamp_ns = 0, last_timestamp_ns = 0;
  std::size_t samples = 0;
};

struct SurveyTarget {
  std::uint32_t id = 0;              // 1, 2, … in the order the targets were passed
  Dipole dipole;                     // world frame (NED)
  FitMatrix covariance = FitMatrix::Zero();  // of θ = (x0, m, b), original units
  Vec3 position_sigma_m = Vec3::Zero();
  Vec3 moment_sigma = Vec3::Zero();
  double closest_range_m = 0.0;      // smallest centroid range over the samples it came from
  // The samples it came from (the caller's sample indices and timestamps), and how many of
  // them the final fit used.
  std::uint64_t first_index = 0, last_index = 0;
  std::int64_t first_timestamp_ns = 0, last_timestamp_ns = 0;
  std::size_t samples = 0;
  std::size_t fit_samples = 0;
  double agreeing = 0.0;             // fraction of the fit's samples whose estimate is in the cluster
  double residual_rms_nT = 0.0;      // final fit
  double signal_rms_nT = 0.0;        // RMS of the target's field over the fit's readings
  double noise_nT = 0.0;             // the noise the residual was compared with
  int iterations = 0;
  bool converged = false;
  bool overlapping = false;          // fields of more than one target (see above)
  std::uint32_t overlap_reasons = 0; // OverlapReason bits
  std::uint32_t pair_with = 0;       // the other entry of a jointly fitted pair (0: none)
  double single_residual_rms_nT = 0.0;  // a pair entry: the one-dipole fit's residual it replaced
  std::string quality;               // "good" or why not (names the quantities)
  bool confident() const { return quality == "good"; }
};

class TargetSeparator {
 public:
  TargetSeparator(Tetrahedron geometry, TargetSeparationOptions options = {});

  // Every sample in order, after Localiser::process (index: the caller's sample number).
  // Returns the targets of an anomaly that ended before this sample (usually none).
  std::vector<SurveyTarget> add(std::uint64_t index, const LocalisationOutput& out);
  // End of the survey: the targets of the anomaly still open.
  std::vector<SurveyTarget> finish();

  // Offline, after finish(): each target refitted on its samples with the fields of all the
  // other listed targets subtracted (`passes` times), so that neighbours' far fields no longer
  // bias it; the quality checks are redone on the new fit.
  // `context`: further listed targets whose fields are subtracted but which are not refitted
  // (a streaming caller refits only the neighbourhood of a newly closed target). Targets whose
  // own fit did not converge are never subtracted: their dipole explains nothing reliably.
  std::vector<SurveyTarget> refineJointly(std::vector<SurveyTarget> targets, int passes = 2,
                                          const std::vector<SurveyTarget>& context = {});

  // Drops what refineJointly keeps of a target (its fit window): a streaming caller bounds
  // memory by forgetting targets far from where the vehicle is; they are not refitted again.
  void forget(std::uint32_t id) { records_.erase(id); }

  // The anomaly being collected, if any (streaming: an "open" entry of the list).
  std::optional<OpenAnomaly> openAnomaly() const;

  // Noise for the overlap test when options.noise_nT is 0 (e.g. the background's spread).
  void setNoise(double noise_nT) { noise_nT_ = noise_nT; }

 private:
  struct Member {
    std::uint64_t index;
    std::int64_t timestamp_ns;
    ArrayObservation obs;
    Vec3 background;
    FitVector estimate;  // θ of the sample's estimate (refined if usable, else closed form)
    double range_m;
    double track_m;
  };
  struct FitRecord {  // what a target's final fit used, for refineJointly()
    std::vector<ArrayObservation> window;
    FitVector theta = FitVector::Zero();
    std::string unresolved;  // reason when the anomaly had no stable cluster
    std::string cross;       // another target of its anomaly contributing (closeAnomaly)
    std::size_t near = 0;    // samples near it (before thinning)
    bool pair = false;       // one of a jointly fitted pair: not refitted alone
  };
  // Replaces targets[k] by the two dipoles of a joint fit when it is clearly better.
  void tryPair(std::vector<SurveyTarget>& targets, std::size_t k);
  std::vector<SurveyTarget> closeAnomaly();
  void assess(SurveyTarget& t, const std::vector<ArrayObservation>& window,
              const std::vector<FitVector>& starts, FitRecord& record);
  SurveyTarget fitCluster(const std::vector<const Member*>& cluster,
                          const std::vector<Member>& anomaly, const char* unresolved);

  Tetrahedron geometry_;
  TargetSeparationOptions options_;
  DipoleRefiner refiner_;
  double noise_nT_ = 0.0;
  std::vector<Member> anomaly_;
  double last_estimate_track_m_ = 0.0;
  std::uint32_t next_id_ = 1;
  std::map<std::uint32_t, FitRecord> records_;
};

}  // namespace magtensor
