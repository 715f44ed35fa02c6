#include "magtensor/localisation/localisation_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace magtensor {
namespace {

struct Scores {
  std::vector<double> position;
  std::vector<double> moment;
  std::map<std::string, std::size_t> refusals;
};

LocalisationFigures figures(const Scores& s, std::size_t candidates) {
  LocalisationFigures f;
  f.candidates = candidates;
  f.samples = s.position.size();
  f.position_error_median_percent = quantile(s.position, 0.5);
  f.position_error_p90_percent = quantile(s.position, 0.9);
  f.moment_error_median_percent = quantile(s.moment, 0.5);
  if (!s.refusals.empty()) {
    const auto most = std::max_element(
        s.refusals.begin(), s.refusals.end(),
        [](const auto& a, const auto& b) { return a.second < b.second; });
    std::ostringstream r;
    r << most->second << "x " << most->first;
    if (s.refusals.size() > 1) r << " (+" << s.refusals.size() - 1 << " other reasons)";
    f.refusals = r.str();
  }
  return f;
}

void score(Scores& s, const Dipole& est, const Dipole& truth, double range) {
  s.position.push_back(100.0 * (est.position - truth.position).norm() / range);
  s.moment.push_back(100.0 * (est.moment - truth.moment).norm() / truth.moment.norm());
}

// Refusal reasons carry numbers; count them by their text before the first ':' .
std::string reasonKind(const std::string& r) { return r.substr(0, r.find(':')); }

}  // namespace

double quantile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = p * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

LocalisationEvaluation evaluateLocalisation(const std::vector<SimulatedSample>& samples,
                                            const Tetrahedron& geometry,
                                            const Calibration& calibration,
                                            const LocalisationEvaluationOptions& options) {
  LocalisationEvaluation ev;
  std::vector<ArrayObservation> obs;
  obs.reserve(samples.size());
  for (const auto& s : samples)
    obs.push_back(makeObservation(calibration, geometry, s.sample.pose, s.sample.raw,
                                  s.sample.timestamp_ns));

  const auto bg = estimateBackground(obs, options.localiser.background);
  if (!bg) {
    ev.background_error = bg.reason();
  } else {
    ev.background = *bg;
  }

  Localiser loc(geometry, options.localiser);
  if (ev.background) loc.setBackground(*ev.background);
  TargetSeparator separator(geometry, options.targets);
  if (ev.background) {
    // The quiet samples' scatter about the background model is the sensor noise.
    const double noise = ev.background->attitude_model ? ev.background->attitude_model_rms_nT
                                                       : ev.background->spread.mean();
    separator.setNoise(noise);
  }
  const auto keep = [&](std::vector<SurveyTarget> t) {
    ev.targets.insert(ev.targets.end(), t.begin(), t.end());
  };
  // Per true target: its index in the truth list of every sample (targets are fixed).
  const std::vector<Dipole> truths = samples.empty() ? std::vector<Dipole>{} : samples.front().truth.targets;
  std::vector<Scores> per_target(truths.size());
  std::vector<std::size_t> per_target_candidates(truths.size(), 0);
  std::vector<double> closest(truths.size(), std::numeric_limits<double>::infinity());
  Scores closed, refined;
  std::size_t candidates = 0;
  std::vector<double> iterations;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const SampleTruth& truth = samples[i].truth;
    if (i > 0 && samples[i].segment_index != samples[i - 1].segment_index) loc.resetWindow();
    // Nearest target (truth) scores the sample; one target at a time.
    const Dipole* target = nullptr;
    std::size_t target_index = 0;
    double range = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < truth.targets.size(); ++k) {
      const double r = (truth.centroid_world - truth.targets[k].position).norm();
      if (k < closest.size()) closest[k] = std::min(closest[k], r);
      if (r < range) {
        range = r;
        target = &truth.targets[k];
        target_index = k;
      }
    }
    const bool scored = target != nullptr && range <= options.max_range_m;
    if (!ev.background) {
      if (scored) {
        ++candidates;
        ++closed.refusals[ev.background_error];
        ++refined.refusals[ev.background_error];
      }
      continue;
    }
    // Samples far from the target still feed the window (as the process would).
    const LocalisationOutput out = loc.process(obs[i]);
    keep(separator.add(i, out));
    if (out.refined) {
      ++ev.refinements;
      ev.refinements_converged += out.refined->quality.converged;
      iterations.push_back(out.refined->iterations);
      ev.refinement_iterations_max = std::max(ev.refinement_iterations_max, out.refined->iterations);
    }
    if (!scored) continue;
    ++candidates;
    const bool per = target_index < per_target.size();
    if (per) ++per_target_candidates[target_index];
    if (out.closed_form) {
      score(closed, out.closed_form->dipole, *target, range);
    } else {
      ++closed.refusals[reasonKind(out.closed_form.reason())];
    }
    if (out.refined && out.refined->quality.usable()) {
      score(refined, out.refined->dipole, *target, range);
      if (per) score(per_target[target_index], out.refined->dipole, *target, range);
    } else {
      ++refined.refusals[out.refined ? out.refined->quality.describe()
                                     : reasonKind(out.refined.reason())];
    }
  }
  keep(separator.finish());
  ev.targets = separator.refineJointly(std::move(ev.targets));
  ev.refinement_iterations_median = quantile(iterations, 0.5);
  ev.closed_form = figures(closed, candidates);
  ev.refined = figures(refined, candidates);

  // The target list against the truth.
  for (std::size_t k = 0; k < truths.size(); ++k) {
    TrueTargetFigures f;
    f.truth = truths[k];
    f.closest_range_m = closest[k];
    f.refined = figures(per_target[k], per_target_candidates[k]);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : ev.targets) {
      const double e = 100.0 * (t.dipole.position - f.truth.position).norm() / f.closest_range_m;
      if (e < best) {
        best = e;
        f.entry = t.id;
        f.entry_error_percent = e;
        f.entry_overlapping = t.overlapping;
      }
      if (t.confident() && e <= 100.0 * options.found_fraction) f.found = true;
    }
    ev.true_targets.push_back(f);
  }
  for (const auto& t : ev.targets) {
    if (!t.confident()) continue;
    bool near = false;
    for (const auto& f : ev.true_targets)
      near = near || (t.dipole.position - f.truth.position).norm() <= options.found_fraction * f.closest_range_m;
    if (!near) ++ev.confident_wrong;
  }
  return ev;
}

}  // namespace magtensor
