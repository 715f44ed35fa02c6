#include "magtensor/localisation/localiser.hpp"

#include <vector>

namespace magtensor {

Localiser::Localiser(Tetrahedron geometry, LocaliserOptions options)
    : geometry_(std::move(geometry)), options_(options), accumulator_(options.background) {}

void Localiser::setBackground(const BackgroundEstimate& background) {
  fixed_background_ = background;
}

std::optional<BackgroundEstimate> Localiser::background() const {
  if (fixed_background_) return fixed_background_;
  const auto e = accumulator_.estimate();
  if (e) return *e;
  return std::nullopt;
}

LocalisationOutput Localiser::process(const ArrayObservation& in, bool refine) {
  LocalisationOutput out;
  if (!fixed_background_) out.background_sample = accumulator_.add(in);

  std::optional<BackgroundEstimate> bg = background();
  if (!bg) {
    out.closed_form = Result<ClosedFormEstimate>::refused(accumulator_.estimate().reason());
    out.refined = Result<RefinedEstimate>::refused("no closed form to start from");
    window_.clear();
    return out;
  }
  const bool correct = options_.correct_absolute_field && bg->attitude_model;
  const ArrayObservation o = correct ? bg->correctAbsoluteField(in) : in;
  const Vec3 background = correct ? bg->correctedWorldField(o.pose.attitude) : bg->worldField(o.pose.attitude);
  out.closed_form = closedFormEstimate(o, geometry_, background, options_.closed_form);
  if (!out.closed_form) {
    window_.clear();  // target lost: windows hold consecutive usable samples only
    out.refined = Result<RefinedEstimate>::refused("no closed form to start from");
    return out;
  }
  window_.push_back(o);
  while (window_.size() > std::max<std::size_t>(options_.refinement.window, 1)) window_.pop_front();
  if (!options_.refine || !refine) {
    out.refined = Result<RefinedEstimate>::refused("refinement disabled");
    return out;
  }
  const std::vector<ArrayObservation> window(window_.begin(), window_.end());
  out.refined = refineDipole(window, geometry_, out.closed_form->dipole, background,
                             options_.refinement);
  return out;
}

}  // namespace magtensor
