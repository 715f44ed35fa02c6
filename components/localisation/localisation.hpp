#pragma once
// Localisation logic of magtensor-localisation, DDS-free (issue 5): pairs tensors with
// navigation by sequence number, keeps the background estimate current, runs the Localiser
// (common/localisation) and decides what to publish at the configured rate.
//
// Background after a (new) calibration: the manoeuvre usually happens before any calibration
// exists, so its tensors arrive uncompensated. Every paired sample is therefore kept (bounded
// history) as raw readings, recovered losslessly from the tensor topic: B'_1 is the published
// field (raw when uncompensated, or undone through sensor 1's correction) and
// B'_i = B'_1 + G'·(r_i − r_1). When a calibration arrives the history is compensated with it
// and the quiet samples (‖Ĝ‖_F ≤ threshold) give the background (background.hpp).
//
// Published quality: 1.0 refined and residual-consistent, 0.75 refined (usable, residual above
// the configured noise), 0.5 closed form only (no covariance: zero matrices).
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "magtensor/localisation/localiser.hpp"
#include "magtensor/localisation/targets.hpp"

namespace magtensor {

struct LocalisationSettings {
  std::uint32_t array_id = 1;
  SensorVectors positions{};          // nominal sensor positions (body frame, m)
  LocaliserOptions localiser;
  double publish_period_s = 1.0;      // at most one estimate per period (source clock); 0: every sample
  double background_refresh_s = 10.0; // background re-estimated at most this often (source clock)
  bool publish_closed_form = true;    // publish the closed form when no usable refinement
  std::size_t history_samples = 6000; // paired samples kept for re-estimating the background
  // Unpaired tensors / navigation states kept. Navigation comes straight from the acquisition,
  // tensors through the compensator: at "fast" pace the lag can be hundreds of samples.
  std::size_t max_pending = 4096;
  // Target list (issue 12, targets.hpp): anomalies separated along the track. Needs a
  // refinement at every sample (not only when an estimate is due), at most a fraction of a ms.
  bool target_list = true;
  TargetSeparationOptions targets;
  double target_open_period_s = 1.0;  // an open entry is rewritten at most this often (source clock)
  // On closing, listed targets within this distance of a new one are refitted jointly with
  // it (each with the others' fields subtracted, TargetSeparator::refineJointly).
  double joint_radius_m = 500.0;
};

// What the tensor topic carries, in core types (idl/tensor.idl).
struct TensorInput {
  std::uint32_t array_id = 0;
  std::uint64_t sequence = 0;
  std::int64_t source_timestamp_ns = 0;
  Mat3 raw_gradient = Mat3::Zero();
  bool compensated_valid = false;
  Mat3 compensated = Mat3::Zero();
  Vec3 calibrated_field = Vec3::Zero();  // sensor 1, body frame
  std::uint64_t calibration_version = 0;
};

struct NavigationInput {
  std::uint32_t array_id = 0;
  std::uint64_t sequence = 0;
  std::int64_t timestamp_ns = 0;
  Pose pose;
};

struct TargetEstimateOutput {
  std::uint32_t array_id = 0;
  std::uint32_t target_id = 0;
  std::uint64_t first_sequence = 0, last_sequence = 0;
  std::int64_t first_timestamp_ns = 0, last_timestamp_ns = 0;
  Dipole dipole;                                // world frame (NED)
  Mat3 position_covariance = Mat3::Zero();      // m²
  Mat3 moment_covariance = Mat3::Zero();        // (A·m²)²
  double quality = 0.0;
  double residual_rms_nT = 0.0;                 // refinement's field residual (nT)
  double range_m = 0.0;                         // estimated range from the newest sample's centroid
  std::uint64_t calibration_version = 0;
  std::string kind;                             // "refined" or "closed_form"
  std::string detail;                           // quality description or refinement refusal
};

// One write (or withdrawal) of the target list (idl/target.idl Target).
struct TargetListEntry {
  enum class State { Open, Closed, Withdrawn };  // Withdrawn: an open entry that gave no target
  State state = State::Open;
  std::uint32_t array_id = 0;
  SurveyTarget target;  // Open: id, sample range, the latest estimate (refined if usable)
  std::uint64_t calibration_version = 0;
};

struct LocalisationRejection {
  std::string reason;   // short code for the status counters
  std::string message;  // names the sample and the problem
};

// Outcome of one input: at most one of publish / rejected / no_estimate is set; target list
// entries come beside any of them.
struct LocalisationStep {
  std::optional<TargetEstimateOutput> publish;
  std::optional<LocalisationRejection> rejected;  // input refused (wrong array, not finite, ...)
  std::optional<std::string> no_estimate;         // sample processed, no estimate (reason)
  std::optional<std::string> source_restarted;    // the source started again (what was reset)
  std::vector<TargetListEntry> targets;           // target list writes, in order
  bool processed = false;                         // the input completed a pair, which was processed
};

class TargetLocaliser {
 public:
  explicit TargetLocaliser(LocalisationSettings settings);

  // Used when for our array, finite, and newer than the one in use; the history is
  // re-compensated with it and the background re-estimated.
  std::optional<LocalisationRejection> offerCalibration(const Calibration& c, std::uint32_t array_id);
  LocalisationStep offerTensor(const TensorInput& t);
  LocalisationStep offerNavigation(const NavigationInput& n);

  // End of the stream (shutdown): the open anomaly's targets, closed.
  std::vector<TargetListEntry> finishTargets();
  // Every closed target so far, latest values.
  const std::vector<SurveyTarget>& targetList() const { return list_; }

  const std::optional<Calibration>& calibration() const { return calibration_; }
  std::optional<BackgroundEstimate> background() const { return background_; }
  std::size_t historySize() const { return history_.size(); }
  std::size_t quietSamples() const { return quiet_.size(); }

 private:
  struct Stored {
    std::uint64_t sequence;
    std::int64_t timestamp_ns;
    Pose pose;
    SensorVectors raw;
  };
  LocalisationStep pairIfComplete(std::uint64_t sequence);
  LocalisationStep process(const TensorInput& t, const NavigationInput& n);
  std::optional<SensorVectors> rawReadings(const TensorInput& t) const;
  void refreshBackground(std::int64_t now_ns);
  void listSample(LocalisationStep& step, const TensorInput& t, const LocalisationOutput& out);
  void closeTargets(std::vector<TargetListEntry>& entries, std::vector<SurveyTarget> closed);

  LocalisationSettings settings_;
  Tetrahedron geometry_;
  Localiser localiser_;
  std::optional<Calibration> calibration_;
  std::map<std::uint64_t, TensorInput> pending_tensors_;
  std::map<std::uint64_t, NavigationInput> pending_navigation_;
  std::deque<Stored> history_;
  std::vector<ArrayObservation> quiet_;  // quiet samples under the current calibration (≤ history)
  bool background_dirty_ = false;
  std::optional<BackgroundEstimate> background_;
  std::optional<std::int64_t> last_refresh_ns_;
  std::deque<std::pair<std::uint64_t, std::int64_t>> window_ids_;  // sequence, timestamp
  std::uint32_t target_id_ = 1;
  bool had_estimate_ = false;
  std::optional<std::int64_t> last_published_ns_;
  // Last tensor processed: a sequence or source time going backwards is a restarted source
  // (acquisition restarted, file replayed), not an old sample.
  std::optional<std::pair<std::uint64_t, std::int64_t>> last_processed_;
  TargetSeparator separator_;
  std::vector<SurveyTarget> list_;              // closed targets
  std::optional<std::uint32_t> open_id_;        // open entry written and not yet closed
  std::optional<std::int64_t> open_written_ns_;
  std::uint64_t list_calibration_version_ = 0;
  std::map<std::uint32_t, std::uint64_t> list_versions_;  // target id -> calibration it was closed under
};

}  // namespace magtensor
