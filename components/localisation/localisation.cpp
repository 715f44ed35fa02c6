#include "localisation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace magtensor {

TargetLocaliser::TargetLocaliser(LocalisationSettings settings)
    : settings_(std::move(settings)),
      geometry_(settings_.positions),
      localiser_(geometry_, settings_.localiser),
      separator_(geometry_, settings_.targets) {}

std::optional<LocalisationRejection> TargetLocaliser::offerCalibration(const Calibration& c,
                                                                       std::uint32_t array_id) {
  if (array_id != settings_.array_id)
    return LocalisationRejection{"calibration_other_array",
                                 "calibration for array " + std::to_string(array_id) + ", serving " +
                                     std::to_string(settings_.array_id)};
  if (calibration_ && c.version <= calibration_->version)
    return LocalisationRejection{"calibration_not_newer",
                                 "calibration version " + std::to_string(c.version) + " not above " +
                                     std::to_string(calibration_->version)};
  const bool finite = c.ef.E.allFinite() && c.ef.F.allFinite() &&
                      std::all_of(c.sensors.begin(), c.sensors.end(), [](const SensorCorrection& s) {
                        return s.M.allFinite() && s.offset.allFinite() && std::abs(s.M.determinant()) > 0;
                      });
  if (!finite)
    return LocalisationRejection{"calibration_invalid", "calibration version " +
                                                            std::to_string(c.version) +
                                                            " has non-finite or singular parameters"};
  calibration_ = c;
  // Re-compensate the history with the new calibration: its quiet samples are the background.
  quiet_.clear();
  const double threshold = settings_.localiser.background.max_gradient_norm_nT_per_m;
  for (const auto& s : history_) {
    ArrayObservation obs = makeObservation(c, geometry_, s.pose, s.raw, s.timestamp_ns);
    if (obs.tensor_body.norm() <= threshold) quiet_.push_back(std::move(obs));
  }
  background_dirty_ = true;
  background_.reset();
  last_refresh_ns_.reset();
  localiser_.resetWindow();
  window_ids_.clear();
  return std::nullopt;
}

LocalisationStep TargetLocaliser::offerTensor(const TensorInput& t) {
  LocalisationStep step;
  if (t.array_id != settings_.array_id) {
    step.rejected = LocalisationRejection{"tensor_other_array", "tensor " + std::to_string(t.sequence) +
                                                                    " for array " + std::to_string(t.array_id)};
    return step;
  }
  if (!t.raw_gradient.allFinite() || !t.calibrated_field.allFinite() ||
      (t.compensated_valid && !t.compensated.allFinite())) {
    step.rejected = LocalisationRejection{"tensor_not_finite", "tensor " + std::to_string(t.sequence) +
                                                                   " holds a non-finite value"};
    return step;
  }
  pending_tensors_[t.sequence] = t;
  while (pending_tensors_.size() > settings_.max_pending) pending_tensors_.erase(pending_tensors_.begin());
  return pairIfComplete(t.sequence);
}

LocalisationStep TargetLocaliser::offerNavigation(const NavigationInput& n) {
  LocalisationStep step;
  if (n.array_id != settings_.array_id) {
    step.rejected = LocalisationRejection{"navigation_other_array", "navigation " + std::to_string(n.sequence) +
                                                                        " for array " + std::to_string(n.array_id)};
    return step;
  }
  if (!n.pose.position.allFinite() || !n.pose.attitude.coeffs().allFinite() ||
      std::abs(n.pose.attitude.norm() - 1.0) > 1e-6) {
    step.rejected = LocalisationRejection{"navigation_invalid", "navigation " + std::to_string(n.sequence) +
                                                                    ": non-finite position or non-unit attitude"};
    return step;
  }
  pending_navigation_[n.sequence] = n;
  while (pending_navigation_.size() > settings_.max_pending)
    pending_navigation_.erase(pending_navigation_.begin());
  return pairIfComplete(n.sequence);
}

LocalisationStep TargetLocaliser::pairIfComplete(std::uint64_t sequence) {
  const auto t = pending_tensors_.find(sequence);
  const auto n = pending_navigation_.find(sequence);
  if (t == pending_tensors_.end() || n == pending_navigation_.end()) return {};
  const TensorInput tensor = t->second;
  const NavigationInput nav = n->second;
  if (tensor.source_timestamp_ns != nav.timestamp_ns) {
    // Same sequence, different acquisition time: one of them is left over from an earlier run
    // (sequences restart). Keep the newer one and wait for its partner.
    if (tensor.source_timestamp_ns < nav.timestamp_ns) pending_tensors_.erase(t);
    else pending_navigation_.erase(n);
    return {};
  }
  pending_tensors_.erase(t);
  pending_navigation_.erase(n);
  // Both streams arrive in sequence order: older unpaired entries will never pair.
  pending_tensors_.erase(pending_tensors_.begin(), pending_tensors_.lower_bound(sequence));
  pending_navigation_.erase(pending_navigation_.begin(), pending_navigation_.lower_bound(sequence));
  return process(tensor, nav);
}

std::optional<SensorVectors> TargetLocaliser::rawReadings(const TensorInput& t) const {
  Vec3 b1 = t.calibrated_field;  // raw B'_1 unless a sensor-level correction was applied
  if (t.compensated_valid) {
    if (!calibration_ || calibration_->version != t.calibration_version) return std::nullopt;
    if (calibration_->kind == CalibrationKind::SensorLevel) {
      const SensorCorrection& c = calibration_->sensors[0];
      b1 = c.M.inverse() * t.calibrated_field + c.offset;
    }
  }
  SensorVectors raw;
  const Mat3 diffs = t.raw_gradient * geometry_.edges();
  raw[0] = b1;
  for (int i = 1; i < kSensorCount; ++i) raw[i] = b1 + diffs.col(i - 1);
  return raw;
}

void TargetLocaliser::refreshBackground(std::int64_t now_ns) {
  if (!background_dirty_) return;
  // Re-estimating is linear in the quiet samples kept: once there is a background, at most once
  // per background_refresh_s of source time (a survey alternating quiet and target samples
  // would otherwise re-fit thousands of samples per sample).
  if (background_ && last_refresh_ns_ &&
      static_cast<double>(now_ns - *last_refresh_ns_) * 1e-9 < settings_.background_refresh_s)
    return;
  background_dirty_ = false;
  last_refresh_ns_ = now_ns;
  BackgroundOptions opt = settings_.localiser.background;
  opt.fallback_quietest = 0;  // a stream only uses samples that really are quiet
  const auto bg = estimateBackground(quiet_, opt);
  if (bg) {
    background_ = *bg;
    localiser_.setBackground(*bg);
    // The quiet samples' scatter about the background model is the overlap test's noise (as
    // the offline evaluation, localisation_metrics.cpp).
    separator_.setNoise(bg->attitude_model ? bg->attitude_model_rms_nT : bg->spread.mean());
  }
}

LocalisationStep TargetLocaliser::process(const TensorInput& t, const NavigationInput& n) {
  LocalisationStep step;
  step.processed = true;
  if (last_processed_ && (t.sequence <= last_processed_->first || t.source_timestamp_ns <= last_processed_->second)) {
    // The source started again: its times no longer follow ours. Forget the publication time
    // (else nothing is due until the new times pass the old ones), the window and the target;
    // keep the calibration and the background (same instrument, same place).
    step.source_restarted = "sequence " + std::to_string(last_processed_->first) + " -> " +
                            std::to_string(t.sequence) + ", source time went back " +
                            std::to_string((last_processed_->second - t.source_timestamp_ns) / 1000000) + " ms";
    last_published_ns_.reset();
    window_ids_.clear();
    localiser_.resetWindow();
    if (had_estimate_) {
      ++target_id_;
      had_estimate_ = false;
    }
    if (settings_.target_list) closeTargets(step.targets, separator_.finish());
  }
  last_processed_ = {t.sequence, t.source_timestamp_ns};
  if (const auto raw = rawReadings(t)) {
    history_.push_back(Stored{t.sequence, t.source_timestamp_ns, n.pose, *raw});
    while (history_.size() > settings_.history_samples) history_.pop_front();
  }
  if (!t.compensated_valid) {
    step.no_estimate = "uncompensated tensor (no calibration yet)";
    return step;
  }
  if (!calibration_ || calibration_->version != t.calibration_version) {
    step.no_estimate = "tensor of calibration version " + std::to_string(t.calibration_version) +
                       ", calibration in use " +
                       (calibration_ ? std::to_string(calibration_->version) : std::string("none"));
    return step;
  }
  const ArrayObservation obs =
      observationFromTensor(geometry_, n.pose, t.compensated, t.calibrated_field, t.source_timestamp_ns);
  if (obs.tensor_body.norm() <= settings_.localiser.background.max_gradient_norm_nT_per_m) {
    quiet_.push_back(obs);
    // Drop the oldest in chunks of a tenth: amortised O(1) per sample.
    if (quiet_.size() > settings_.history_samples + settings_.history_samples / 10)
      quiet_.erase(quiet_.begin(), quiet_.begin() + static_cast<std::ptrdiff_t>(quiet_.size() - settings_.history_samples));
    background_dirty_ = true;
    step.no_estimate = "quiet sample (background)";
    // The target list measures track over quiet samples too: that is how an anomaly ends.
    if (settings_.target_list && background_) listSample(step, t, localiser_.process(obs, false));
    return step;
  }
  refreshBackground(t.source_timestamp_ns);
  if (!background_) {
    step.no_estimate = "no background: " + std::to_string(quiet_.size()) + " quiet samples";
    return step;
  }
  const bool due = !last_published_ns_ ||
                   static_cast<double>(t.source_timestamp_ns - *last_published_ns_) * 1e-9 >=
                       settings_.publish_period_s;
  const LocalisationOutput out = localiser_.process(obs, due || settings_.target_list);
  if (settings_.target_list) listSample(step, t, out);
  if (!out.closed_form) {
    window_ids_.clear();
    if (had_estimate_) {
      ++target_id_;  // the target was lost: the next one is a new target
      had_estimate_ = false;
    }
    step.no_estimate = out.closed_form.reason();
    return step;
  }
  window_ids_.emplace_back(t.sequence, t.source_timestamp_ns);
  while (window_ids_.size() > localiser_.windowSize()) window_ids_.pop_front();
  had_estimate_ = true;
  if (!due) return step;

  TargetEstimateOutput e;
  e.array_id = settings_.array_id;
  e.target_id = target_id_;
  e.calibration_version = t.calibration_version;
  if (out.refined && out.refined->quality.usable()) {
    const RefinedEstimate& r = *out.refined;
    e.kind = "refined";
    e.dipole = r.dipole;
    e.position_covariance = r.covariance.block<3, 3>(0, 0);
    e.moment_covariance = r.covariance.block<3, 3>(3, 3);
    e.quality = r.quality.good() ? 1.0 : 0.75;
    e.residual_rms_nT = r.residual_rms_nT;
    e.range_m = r.range_m;
    e.detail = r.quality.describe();
    e.first_sequence = window_ids_.front().first;
    e.first_timestamp_ns = window_ids_.front().second;
  } else {
    if (!settings_.publish_closed_form) {
      step.no_estimate = out.refined ? out.refined->quality.describe() : out.refined.reason();
      return step;
    }
    e.kind = "closed_form";
    e.dipole = out.closed_form->dipole;
    e.range_m = out.closed_form->range_m;
    e.quality = 0.5;
    e.detail = out.refined ? out.refined->quality.describe() : out.refined.reason();
    e.first_sequence = t.sequence;
    e.first_timestamp_ns = t.source_timestamp_ns;
  }
  e.last_sequence = t.sequence;
  e.last_timestamp_ns = t.source_timestamp_ns;
  last_published_ns_ = t.source_timestamp_ns;
  step.publish = e;
  return step;
}

void TargetLocaliser::listSample(LocalisationStep& step, const TensorInput& t, const LocalisationOutput& out) {
  list_calibration_version_ = t.calibration_version;
  auto closed = separator_.add(t.sequence, out);
  const auto open = separator_.openAnomaly();
  if (!closed.empty() || (open_id_ && (!open || open->id != *open_id_)))
    closeTargets(step.targets, std::move(closed));
  if (!open || !out.closed_form) return;
  const bool fresh = !open_id_;
  if (!fresh && open_written_ns_ &&
      static_cast<double>(t.source_timestamp_ns - *open_written_ns_) * 1e-9 < settings_.target_open_period_s)
    return;
  TargetListEntry e;
  e.state = TargetListEntry::State::Open;
  e.array_id = settings_.array_id;
  e.calibration_version = t.calibration_version;
  SurveyTarget& g = e.target;
  g.id = open->id;
  g.first_index = open->first_index;
  g.last_index = open->last_index;
  g.first_timestamp_ns = open->first_timestamp_ns;
  g.last_timestamp_ns = open->last_timestamp_ns;
  g.samples = open->samples;
  if (out.refined && out.refined->quality.usable()) {
    g.dipole = out.refined->dipole;
    g.covariance = out.refined->covariance;
    g.residual_rms_nT = out.refined->residual_rms_nT;
    g.closest_range_m = out.refined->range_m;
    g.quality = "open: latest refined estimate";
  } else {
    g.dipole = out.closed_form->dipole;
    g.closest_range_m = out.closed_form->range_m;
    g.quality = "open: latest closed-form estimate";
  }
  open_id_ = open->id;
  open_written_ns_ = t.source_timestamp_ns;
  step.targets.push_back(std::move(e));
}

void TargetLocaliser::closeTargets(std::vector<TargetListEntry>& entries, std::vector<SurveyTarget> closed) {
  bool open_closed = false;
  std::vector<std::size_t> fresh;
  for (auto& c : closed) {
    open_closed = open_closed || (open_id_ && c.id == *open_id_);
    list_versions_[c.id] = list_calibration_version_;
    fresh.push_back(list_.size());
    list_.push_back(std::move(c));
  }
  if (open_id_ && !open_closed) {
    TargetListEntry w;
    w.state = TargetListEntry::State::Withdrawn;
    w.array_id = settings_.array_id;
    w.target.id = *open_id_;
    entries.push_back(std::move(w));
  }
  open_id_.reset();
  open_written_ns_.reset();
  if (fresh.empty()) return;
  // The new targets and their listed neighbours, refitted jointly (as the offline list is).
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < list_.size(); ++i) {
    bool close = false;
    for (const auto f : fresh)
      close = close || (list_[i].dipole.position - list_[f].dipole.position).norm() <= settings_.joint_radius_m;
    if (close) near.push_back(i);
  }
  // Fields subtracted: every listed target within twice the radius (they reach the refitted ones).
  std::vector<SurveyTarget> subset, context;
  for (const auto i : near) subset.push_back(list_[i]);
  for (const auto& u : list_) {
    bool close = false;
    for (const auto f : fresh)
      close = close || (u.dipole.position - list_[f].dipole.position).norm() <= 2.0 * settings_.joint_radius_m;
    if (close) context.push_back(u);
    // Out of reach of the new targets: its fit window is no longer kept (bounded memory over
    // a long survey); its listed values stay and it is still subtracted from neighbours.
    else separator_.forget(u.id);
  }
  subset = separator_.refineJointly(std::move(subset), 2, context);
  for (std::size_t k = 0; k < near.size(); ++k) {
    list_[near[k]] = subset[k];
    TargetListEntry e;
    e.state = TargetListEntry::State::Closed;
    e.array_id = settings_.array_id;
    e.target = subset[k];
    e.calibration_version = list_versions_[e.target.id];
    entries.push_back(std::move(e));
  }
}

std::vector<TargetListEntry> TargetLocaliser::finishTargets() {
  std::vector<TargetListEntry> entries;
  if (settings_.target_list) closeTargets(entries, separator_.finish());
  return entries;
}

}  // namespace magtensor
