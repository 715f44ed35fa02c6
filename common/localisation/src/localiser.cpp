#include "magtensor/localisation/localiser.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace magtensor {

Localiser::Localiser(Tetrahedron geometry, LocaliserOptions options)
    : geometry_(std::move(geometry)),
      options_(options),
      accumulator_(options.background),
      refiner_(options.refinement) {}

void Localiser::setBackground(const BackgroundEstimate& background) {
  fixed_background_ = background;
}

std::optional<BackgroundEstimate> Localiser::background() const {
  if (fixed_background_) return fixed_background_;
  const auto e = accumulator_.estimate();
  if (e) return *e;
  return std::nullopt;
}

double Localiser::windowLength() const {
  return window_.empty() ? 0.0 : window_.back().track_m - window_.front().track_m;
}

std::vector<ArrayObservation> Localiser::refinementWindow() const {
  const std::size_t n = window_.size();
  const std::size_t m = std::max<std::size_t>(options_.refinement.max_window_samples, 1);
  std::vector<ArrayObservation> w;
  if (n <= m) {
    w.reserve(n);
    for (const auto& e : window_) w.push_back(e.obs);
    return w;
  }
  w.reserve(m);
  if (m == 1) {
    w.push_back(window_.back().obs);
    return w;
  }
  // Evenly spaced indices 0 … n−1: the same track, fewer samples.
  for (std::size_t k = 0; k < m; ++k)
    w.push_back(window_[(k * (n - 1) + (m - 1) / 2) / (m - 1)].obs);
  return w;
}

LocalisationOutput Localiser::process(const ArrayObservation& in, bool refine) {
  LocalisationOutput out;
  if (!fixed_background_) out.background_sample = accumulator_.add(in);

  // Track length over every sample, so that a gap in the estimates is still measured.
  const Vec3 centroid = centroidWorld(in, geometry_);
  if (last_centroid_) track_m_ += (centroid - *last_centroid_).norm();
  last_centroid_ = centroid;
  out.track_m = track_m_;
  out.observation = in;

  std::optional<BackgroundEstimate> bg = background();
  if (!bg) {
    out.closed_form = Result<ClosedFormEstimate>::refused(accumulator_.estimate().reason());
    out.refined = Result<RefinedEstimate>::refused("no closed form to start from");
    resetWindow();
    return out;
  }
  const bool correct = options_.correct_absolute_field && bg->attitude_model;
  const ArrayObservation o = correct ? bg->correctAbsoluteField(in) : in;
  const Vec3 background = correct ? bg->correctedWorldField(o.pose.attitude) : bg->worldField(o.pose.attitude);
  out.observation = o;
  out.background_world = background;
  out.closed_form = closedFormEstimate(o, geometry_, background, options_.closed_form);
  if (!out.closed_form) {
    resetWindow();  // target lost: windows hold consecutive usable samples only
    out.refined = Result<RefinedEstimate>::refused("no closed form to start from");
    return out;
  }
  window_.push_back(Entry{o, track_m_});
  const RefinementOptions& ro = options_.refinement;
  // Strictly less than window_m of track behind the newest (16 m at 0.8 m spacing: 20 samples),
  // never fewer than min_window_samples; the hard cap bounds memory when the vehicle stands.
  const double span = ro.window_m * (1.0 - 1e-9);
  const std::size_t keep_min = std::max<std::size_t>(ro.min_window_samples, 1);
  const std::size_t hard_cap = std::max<std::size_t>(16 * ro.max_window_samples, keep_min);
  while (window_.size() > keep_min &&
         (window_.back().track_m - window_.front().track_m >= span || window_.size() > hard_cap))
    window_.pop_front();
  if (!options_.refine || !refine) {
    out.refined = Result<RefinedEstimate>::refused("refinement disabled");
    return out;
  }
  if (window_.size() < keep_min || windowLength() < ro.min_window_m * (1.0 - 1e-9)) {
    out.refined = Result<RefinedEstimate>::refused(
        "window too short: " + std::to_string(window_.size()) + " samples over " +
        std::to_string(windowLength()) + " m (needs " + std::to_string(keep_min) + " and " +
        std::to_string(ro.min_window_m) + " m)");
    return out;
  }
  std::vector<FitVector> starts{packFit(out.closed_form->dipole, background)};
  if (previous_) starts.push_back(*previous_);
  out.refined = refiner_.refine(refinementWindow(), geometry_, starts);
  if (out.refined && out.refined->quality.usable())
    previous_ = packFit(out.refined->dipole, out.refined->background_world);
  else
    previous_.reset();
  return out;
}

}  // namespace magtensor
