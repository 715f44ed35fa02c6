#pragma once
// Streaming localisation of one target at a time: the logic of the localisation process and
// of the offline evaluation. Per observation: closed form (closed_form.hpp); if it succeeds the
// observation joins the sliding window and the window is refined (refinement.hpp).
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
  void resetWindow() { window_.clear(); }
  std::size_t windowSize() const { return window_.size(); }
  const LocaliserOptions& options() const { return options_; }

 private:
  Tetrahedron geometry_;
  LocaliserOptions options_;
  BackgroundAccumulator accumulator_;
  std::optional<BackgroundEstimate> fixed_background_;
  std::deque<ArrayObservation> window_;
};

}  // namespace magtensor
