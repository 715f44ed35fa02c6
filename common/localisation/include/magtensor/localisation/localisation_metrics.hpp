#pragma once
// Localisation accuracy on simulated data (issue 5): the figures magtensor-eval reports in its
// JSON `localisation` object. Truth is used only to score, never to estimate.
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "magtensor/localisation/localiser.hpp"
#include "magtensor/localisation/targets.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

struct LocalisationFigures {
  std::size_t candidates = 0;  // samples within max_range_m of the target (truth)
  std::size_t samples = 0;     // of those, samples with an estimate (closed form: not refused;
                               // refined: quality usable())
  double position_error_median_percent = 0.0;  // |x0 − x0_true| / range · 100 (NaN if none)
  double position_error_p90_percent = 0.0;
  double moment_error_median_percent = 0.0;    // |m − m_true| / |m_true| · 100
  std::string refusals;  // most frequent refusal reason with its count, empty if none
};

// One true target (issue 12): the per-sample figures of the samples it is the nearest target
// of, and whether the target list found it.
struct TrueTargetFigures {
  Dipole truth;
  double closest_range_m = 0.0;  // closest approach of the array centroid (truth)
  LocalisationFigures refined;   // per-sample refined estimates, samples within max_range_m
  bool found = false;            // a confident list entry within found_fraction of the range
  std::uint32_t entry = 0;       // id of the nearest list entry (0: none)
  double entry_error_percent = std::numeric_limits<double>::quiet_NaN();  // its |Δx0| / range
  bool entry_overlapping = false;
};

struct LocalisationEvaluation {
  LocalisationFigures closed_form;
  LocalisationFigures refined;
  std::optional<BackgroundEstimate> background;  // what was used
  std::string background_error;                  // why there was none
  std::vector<SurveyTarget> targets;             // the target list (targets.hpp)
  std::vector<TrueTargetFigures> true_targets;   // per true target, scenario order
  // Confident list entries farther than found_fraction of the range from every true target.
  std::size_t confident_wrong = 0;
  // Every refinement the Localiser ran (all samples, not only the scored ones).
  std::size_t refinements = 0;
  std::size_t refinements_converged = 0;  // within the iteration limit
  double refinement_iterations_median = std::numeric_limits<double>::quiet_NaN();
  int refinement_iterations_max = 0;
};

struct LocalisationEvaluationOptions {
  double max_range_m = 60.0;  // score samples whose array centroid is within this of the target
  double found_fraction = 0.01;  // a list entry within 1 % of the closest range finds a target
  LocaliserOptions localiser = defaultLocaliser();
  TargetSeparationOptions targets;
  static LocaliserOptions defaultLocaliser() {
    LocaliserOptions o;
    o.background.fallback_quietest = 50;  // uncompensated data has no near-zero tensor
    return o;
  }
  // The closed form's consistency gates (asymmetric/trace part, field off the dipole plane)
  // switched off: uncompensated tensors then give error figures instead of refusals (reference
  // scenario: 119/119 closed-form estimates, median 62 % of range, instead of 35/119 at 58 %).
  static LocalisationEvaluationOptions withoutConsistencyGates() {
    LocalisationEvaluationOptions o;
    o.localiser.closed_form.max_inconsistency = std::numeric_limits<double>::infinity();
    o.localiser.closed_form.max_field_off_plane = std::numeric_limits<double>::infinity();
    return o;
  }
};

// Over a full simulated run (all segments, in order):
//  1. builds every sample's observation under `calibration` (makeObservation);
//  2. estimates the background from all of them (estimateBackground; fallback to the quietest
//     samples allowed, reported in `background`);
//  3. runs a Localiser with that background over the samples in order (window reset at each
//     segment change), and scores the samples whose centroid (truth) is within max_range_m of
//     the nearest target (truth): closed form and refined estimates separately, and per target;
//  4. separates the anomalies into a target list (TargetSeparator; noise from the background's
//     quiet samples unless options.targets.noise_nT is set) and matches it with the truth.
// Time and memory are linear in the number of samples (bounded windows).
// Call it once with the default compensation (→ closed_form, refined) and once with
// Calibration{} (kind None → uncompensated_closed_form, uncompensated_refined).
LocalisationEvaluation evaluateLocalisation(const std::vector<SimulatedSample>& samples,
                                            const Tetrahedron& geometry,
                                            const Calibration& calibration,
                                            const LocalisationEvaluationOptions& options = {});

// Median and p-quantile (linear interpolation) of a set; NaN when empty.
double quantile(std::vector<double> values, double p);

}  // namespace magtensor
