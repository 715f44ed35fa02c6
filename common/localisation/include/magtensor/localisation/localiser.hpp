#pragma once
// Streaming localisation of one target at a time: the logic of the localisation process and
// of the offline evaluation. Per observation: closed form (closed_form.hpp); if it succeeds the
// observation joins the sliding window and the window is refined (refinement.hpp). The window
// is measured in metres of track (RefinementOptions::window_m, min/max samples), so every
// sample rate sees the same geometry; the refinement starts from the closed form or from the
// previous window's solution, whichever fits the new window better (warm start).
// Background: fixed with setBackground(), or accumulated from the stream's quiet samples
// (background.hpp) until one is set.
#include <deque>
#include <optional>

#include "magtensor/localisation/background.hpp"
#include "magtensor/localisation/closed_form.hpp"
#include "magtensor/localisation/refinement.hpp"

namespace magtensor {

struct LocaliserOptions {
  BackgroundOptions background;
  ClosedFormOptions closed_form;
  RefinementOptions refinement;
  bool refine = true;
  // Correct the absolute field with the background's sensor-1 response (background.hpp) before
  // localising; matters for E/F calibrations, a no-op for sensor-level ones.
  bool correct_absolute_field = true;
};

struct LocalisationOutput {
  Result<ClosedFormEstimate> closed_form = Result<ClosedFormEstimate>::refused("not run");
  Result<RefinedEstimate> refined = Result<RefinedEstimate>::refused("not run");
  bool background_sample = false;  // the observation was quiet and fed the background
  // The observation as localised (absolute field corrected when the background says so) and
  // the background there (world frame); for the target list (targets.hpp).
  ArrayObservation observation;
  std::optional<Vec3> background_world;
  double track_m = 0.0;  // centroid path length from the stream's start
};

class Localiser {
 public:
  Localiser(Tetrahedron geometry, LocaliserOptions options = {});

  // Fixes the background (e.g. from a batch estimate); the stream no longer updates it.
  void setBackground(const BackgroundEstimate& background);
  std::optional<BackgroundEstimate> background() const;

  // `refine` false skips the Ipopt fit for this sample (the window is still updated), e.g. when
  // a rate-limited publisher has nothing to send.
  LocalisationOutput process(const ArrayObservation& obs, bool refine = true);

  // Drops the window (e.g. between passes); keeps the background.
  void resetWindow() {
    window_.clear();
    previous_.reset();
  }
  // Samples in the window (the refinement uses at most max_window_samples of them).
  std::size_t windowSize() const { return window_.size(); }
  // Track length the window spans (m), newest centroid back to the oldest.
  double windowLength() const;
  const LocaliserOptions& options() const { return options_; }

  // The samples the refinement is given: the window, thinned evenly to max_window_samples
  // (oldest and newest kept).
  std::vector<ArrayObservation> refinementWindow() const;

 private:
  struct Entry {
    ArrayObservation obs;
    double track_m;  // centroid path length from the stream's start
  };
  Tetrahedron geometry_;
  LocaliserOptions options_;
  BackgroundAccumulator accumulator_;
  std::optional<BackgroundEstimate> fixed_background_;
  std::deque<Entry> window_;
  double track_m_ = 0.0;
  std::optional<Vec3> last_centroid_;
  DipoleRefiner refiner_;
  std::optional<FitVector> previous_;  // last usable refinement of this window
};

}  // namespace magtensor
