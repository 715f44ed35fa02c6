#include "magtensor/localisation/targets.hpp"

#include "magtensor/localisation/pair_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace magtensor {
namespace {

Vec3 positionOf(const FitVector& theta) { return theta.segment<3>(0); }

// Componentwise median of the positions of the last `k` members of a cluster.
template <class Get>
Vec3 recentMedian(const std::vector<std::size_t>& cluster, std::size_t k, Get position) {
  const std::size_t n = std::min(k, cluster.size());
  Vec3 m;
  std::vector<double> v(n);
  for (int a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < n; ++i) v[i] = position(cluster[cluster.size() - n + i])[a];
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n / 2), v.end());
    m[a] = v[n / 2];
  }
  return m;
}

}  // namespace

TargetSeparator::TargetSeparator(Tetrahedron geometry, TargetSeparationOptions options)
    : geometry_(std::move(geometry)), options_(options), refiner_([&] {
        RefinementOptions r = options.refinement;
        r.noise_nT = 0.0;  // σ from the residuals; the overlap test below replaces the noise check
        return r;
      }()) {}

std::vector<SurveyTarget> TargetSeparator::add(std::uint64_t index, const LocalisationOutput& out) {
  if (out.closed_form && out.background_world) {
    Member m;
    m.index = index;
    m.timestamp_ns = out.observation.timestamp_ns;
    m.obs = out.observation;
    m.background = *out.background_world;
    m.estimate = out.refined && out.refined->quality.usable()
                     ? packFit(out.refined->dipole, out.refined->background_world)
                     : packFit(out.closed_form->dipole, *out.background_world);
    m.range_m = (centroidWorld(out.observation, geometry_) - positionOf(m.estimate)).norm();
    m.track_m = out.track_m;
    std::vector<SurveyTarget> done;
    // The anomaly also ends when the vehicle jumped (a new segment): track beyond the gap.
    if (!anomaly_.empty() && out.track_m - last_estimate_track_m_ > options_.max_gap_m)
      done = closeAnomaly();
    anomaly_.push_back(std::move(m));
    last_estimate_track_m_ = out.track_m;
    return done;
  }
  if (!anomaly_.empty() && out.track_m - last_estimate_track_m_ > options_.max_gap_m)
    return closeAnomaly();
  return {};
}

std::vector<SurveyTarget> TargetSeparator::finish() { return closeAnomaly(); }

std::optional<OpenAnomaly> TargetSeparator::openAnomaly() const {
  if (anomaly_.empty()) return std::nullopt;
  OpenAnomaly a;
  a.id = next_id_;
  a.first_index = anomaly_.front().index;
  a.last_index = anomaly_.back().index;
  a.first_timestamp_ns = anomaly_.front().timestamp_ns;
  a.last_timestamp_ns = anomaly_.back().timestamp_ns;
  a.samples = anomaly_.size();
  return a;
}

std::vector<SurveyTarget> TargetSeparator::closeAnomaly() {
  std::vector<Member> members;
  members.swap(anomaly_);
  if (members.empty() || members.back().track_m - members.front().track_m < options_.min_anomaly_m)
    return {};

  // Clusters of consistent estimates along the track.
  const auto pos = [&](std::size_t i) { return positionOf(members[i].estimate); };
  std::vector<std::vector<std::size_t>> clusters;
  for (std::size_t i = 0; i < members.size(); ++i) {
    if (!clusters.empty()) {
      const Vec3 ref = recentMedian(clusters.back(), options_.cluster_median_samples, pos);
      if ((pos(i) - ref).norm() <= options_.jump_fraction * members[i].range_m) {
        clusters.back().push_back(i);
        continue;
      }
    }
    clusters.push_back({i});
  }
  const auto span = [&](const std::vector<std::size_t>& c) {
    return members[c.back()].track_m - members[c.front()].track_m;
  };
  // A target's cluster holds the track's closest approach to where it puts the target; a
  // cluster whose position the track passes closest to elsewhere is the fringe of another
  // cluster's target (the ends of an anomaly, where the range is large and the estimates
  // scatter), or a transition.
  const auto holdsClosestApproach = [&](const std::vector<std::size_t>& c) {
    const Vec3 x = recentMedian(c, c.size(), pos);
    std::size_t best = 0;
    double best_r = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < members.size(); ++i) {
      const double r = (centroidWorld(members[i].obs, geometry_) - x).norm();
      if (r < best_r) {
        best_r = r;
        best = i;
      }
    }
    return best >= c.front() && best <= c.back();
  };
  std::vector<std::vector<std::size_t>> kept;
  for (auto& c : clusters) {
    if (span(c) < options_.min_cluster_m || !holdsClosestApproach(c)) continue;
    if (!kept.empty()) {
      // The same target on both sides of a disturbance: one cluster.
      const Vec3 a = recentMedian(kept.back(), kept.back().size(), pos);
      const Vec3 b = recentMedian(c, c.size(), pos);
      double range = 0.0;
      for (const auto i : c) range = std::max(range, members[i].range_m);
      if ((a - b).norm() <= options_.jump_fraction * range) {
        kept.back().insert(kept.back().end(), c.begin(), c.end());
        continue;
      }
    }
    kept.push_back(std::move(c));
  }

  std::vector<SurveyTarget> targets;
  std::vector<std::vector<const Member*>> fitted;
  if (kept.empty()) {
    std::vector<const Member*> all;
    for (const auto& m : members) all.push_back(&m);
    std::ostringstream why;
    why << "overlapping fields: no stable single-dipole solution over " << members.size()
        << " samples (" << members.back().track_m - members.front().track_m << " m of track)";
    targets.push_back(fitCluster(all, members, why.str().c_str()));
    return targets;
  }
  for (const auto& c : kept) {
    std::vector<const Member*> ms;
    for (const auto i : c) ms.push_back(&members[i]);
    targets.push_back(fitCluster(ms, members, nullptr));
  }
  // Another target of the same anomaly contributing to this one's samples.
  for (std::size_t a = 0; a < targets.size() && targets.size() > 1; ++a) {
    double worst = 0.0;
    std::size_t worst_b = a, others = 0;
    for (std::size_t b = 0; b < targets.size(); ++b) {
      if (a == b) continue;
      double sum = 0.0;
      std::size_t n = 0;
      for (const auto i : kept[a]) {
        for (int s = 0; s < kSensorCount; ++s) {
          sum += dipoleField(targets[b].dipole,
                             members[i].obs.pose.toWorld(geometry_.positions()[s])).squaredNorm();
          n += 3;
        }
      }
      const double other = std::sqrt(sum / static_cast<double>(n)) / targets[a].signal_rms_nT;
      if (other > options_.max_residual_fraction) {
        ++others;
        if (other > worst) {
          worst = other;
          worst_b = b;
        }
      }
    }
    if (others > 0) {
      std::ostringstream why;
      why << "overlapping fields: target " << targets[worst_b].id << " contributes "
          << static_cast<int>(std::lround(100.0 * worst)) << " % of this one's field here";
      if (others > 1) why << " (and " << others - 1 << " more)";
      targets[a].overlapping = true;
      targets[a].overlap_reasons |= kOverlapNeighbour;
      targets[a].quality = targets[a].quality == "good" ? why.str() : targets[a].quality + "; " + why.str();
      records_[targets[a].id].cross = why.str();
    }
  }
  if (options_.pair_fit)
    for (std::size_t k = targets.size(); k-- > 0;)
      if (targets[k].overlap_reasons & kOverlapResidual) tryPair(targets, k);
  return targets;
}

void TargetSeparator::tryPair(std::vector<SurveyTarget>& targets, std::size_t k) {
  SurveyTarget& t = targets[k];
  FitRecord& rec = records_[t.id];
  if (rec.window.size() < 10 || !t.converged) return;
  // Starts: the one-dipole solution split along the track, half the moment each.
  const Vec3 c0 = centroidWorld(rec.window.front(), geometry_), c1 = centroidWorld(rec.window.back(), geometry_);
  const Vec3 along = (c1 - c0).norm() > 0 ? Vec3((c1 - c0).normalized()) : Vec3::UnitX();
  const Vec3 across = along.cross(Vec3::UnitZ()).norm() > 0.1 ? Vec3(along.cross(Vec3::UnitZ()).normalized()) : Vec3::UnitY();
  std::vector<PairVector> starts;
  for (const double d : {4.0, 8.0, 16.0})
    for (const Vec3& dir : {along, Vec3((along + across).normalized()), Vec3((along - across).normalized())}) {
      PairVector s;
      s << t.dipole.position - 0.5 * d * dir, 0.5 * t.dipole.moment, t.dipole.position + 0.5 * d * dir,
          0.5 * t.dipole.moment, fitBackground(rec.theta);
      starts.push_back(s);
    }
  const DipolePairFit fit = fitDipolePair(rec.window, geometry_, starts);
  if (!fit.converged || !std::isfinite(fit.residual_rms_nT)) return;
  const double separation = (fit.first.position - fit.second.position).norm();
  double range1 = std::numeric_limits<double>::infinity(), range2 = range1;
  for (const auto& obs : rec.window) {
    const Vec3 c = centroidWorld(obs, geometry_);
    range1 = std::min(range1, (c - fit.first.position).norm());
    range2 = std::min(range2, (c - fit.second.position).norm());
  }
  const double max_range = options_.refinement.max_range_m;
  const bool residual_ok = fit.residual_rms_nT <= options_.max_residual_ratio * t.noise_nT ||
                           fit.residual_rms_nT <= options_.max_residual_fraction * t.signal_rms_nT;
  if (!(fit.residual_rms_nT * options_.pair_improvement <= t.residual_rms_nT) || !residual_ok ||
      separation < options_.pair_min_separation_m || range1 > max_range || range2 > max_range)
    return;
  std::ostringstream why;
  why.precision(3);
  why << "resolved into two dipoles " << separation << " m apart by a joint fit (residual "
      << fit.residual_rms_nT << " nT against " << t.residual_rms_nT << " nT for one)";
  SurveyTarget a = t, b = t;
  b.id = next_id_++;
  for (SurveyTarget* e : {&a, &b}) {
    e->single_residual_rms_nT = t.residual_rms_nT;
    e->residual_rms_nT = fit.residual_rms_nT;
    e->covariance = FitMatrix::Zero();  // not computed for a pair
    e->position_sigma_m = e->moment_sigma = Vec3::Zero();
    e->iterations = fit.iterations;
    e->quality = why.str() + "; " + t.quality;
  }
  a.dipole = fit.first;
  a.closest_range_m = range1;
  a.pair_with = b.id;
  b.dipole = fit.second;
  b.closest_range_m = range2;
  b.pair_with = a.id;
  rec.pair = true;
  records_[b.id].pair = true;
  targets[k] = a;
  targets.insert(targets.begin() + static_cast<std::ptrdiff_t>(k) + 1, b);
}

SurveyTarget TargetSeparator::fitCluster(const std::vector<const Member*>& cluster,
                                         const std::vector<Member>& anomaly,
                                         const char* unresolved) {
  SurveyTarget t;
  t.id = next_id_++;
  t.first_index = cluster.front()->index;
  t.last_index = cluster.back()->index;
  t.first_timestamp_ns = cluster.front()->timestamp_ns;
  t.last_timestamp_ns = cluster.back()->timestamp_ns;
  t.samples = cluster.size();

  // The cluster's position (componentwise median) and the anomaly's samples near it.
  Vec3 x;
  {
    std::vector<double> v(cluster.size());
    for (int a = 0; a < 3; ++a) {
      for (std::size_t i = 0; i < cluster.size(); ++i) v[i] = positionOf(cluster[i]->estimate)[a];
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      x[a] = v[v.size() / 2];
    }
  }
  const Member* closest = cluster.front();  // the cluster's estimate nearest to the track
  for (const Member* m : cluster)
    if (m->range_m < closest->range_m) closest = m;
  double cpa = std::numeric_limits<double>::infinity();
  for (const auto& m : anomaly) cpa = std::min(cpa, (centroidWorld(m.obs, geometry_) - x).norm());
  std::vector<const Member*> near;
  std::size_t agreeing = 0;
  for (const auto& m : anomaly) {
    if ((centroidWorld(m.obs, geometry_) - x).norm() > options_.fit_range_factor * cpa) continue;
    near.push_back(&m);
    agreeing += m.index >= t.first_index && m.index <= t.last_index;
  }
  t.agreeing = near.empty() ? 0.0 : static_cast<double>(agreeing) / static_cast<double>(near.size());
  std::vector<ArrayObservation> window;
  const std::size_t n = near.size();
  const std::size_t cap = std::max<std::size_t>(options_.max_fit_samples, 2);
  if (n <= cap) {
    for (const Member* m : near) window.push_back(m->obs);
  } else {
    for (std::size_t k = 0; k < cap; ++k) window.push_back(near[(k * (n - 1) + (cap - 1) / 2) / (cap - 1)]->obs);
  }
  t.fit_samples = window.size();
  const Member* middle = cluster[cluster.size() / 2];
  FitRecord& rec = records_[t.id];
  rec.unresolved = unresolved ? unresolved : "";
  rec.near = n;
  rec.theta = closest->estimate;
  assess(t, window, {closest->estimate, middle->estimate}, rec);
  rec.window = std::move(window);
  return t;
}

void TargetSeparator::assess(SurveyTarget& t, const std::vector<ArrayObservation>& window,
                             const std::vector<FitVector>& starts, FitRecord& rec) {
  const char* unresolved = rec.unresolved.empty() ? nullptr : rec.unresolved.c_str();
  const std::size_t n = rec.near;
  t.quality.clear();
  t.overlapping = false;
  t.overlap_reasons = 0;
  const auto fit = refiner_.refine(window, geometry_, starts);
  t.noise_nT = options_.noise_nT > 0.0 ? options_.noise_nT : noise_nT_;
  if (!fit) {
    const FitVector& closest_estimate = starts.front();
    t.dipole = fitDipole(closest_estimate);
    t.quality = "final fit refused: " + fit.reason();
    t.overlapping = unresolved != nullptr;
    if (unresolved) t.overlap_reasons |= kOverlapUnresolved;
    if (unresolved) t.quality = std::string(unresolved) + "; " + t.quality;
    return;
  }
  const RefinedEstimate& e = *fit;
  rec.theta = packFit(e.dipole, e.background_world);
  t.dipole = e.dipole;
  t.covariance = e.covariance;
  t.position_sigma_m = e.position_sigma_m;
  t.moment_sigma = e.moment_sigma;
  t.residual_rms_nT = e.residual_rms_nT;
  t.iterations = e.iterations;
  t.converged = e.quality.converged;
  t.closest_range_m = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const auto& obs : window) {
    t.closest_range_m = std::min(t.closest_range_m, (centroidWorld(obs, geometry_) - e.dipole.position).norm());
    for (int s = 0; s < kSensorCount; ++s)
      sum += dipoleField(e.dipole, obs.pose.toWorld(geometry_.positions()[s])).squaredNorm();
  }
  t.signal_rms_nT = std::sqrt(sum / (3.0 * kSensorCount * static_cast<double>(window.size())));

  std::vector<std::string> problems;
  if (unresolved) problems.emplace_back(unresolved);
  if (!e.quality.converged) problems.emplace_back("final fit not converged (" + e.solver_status + ")");
  if (!e.quality.well_conditioned) problems.emplace_back("final fit ill-conditioned");
  if (!e.quality.in_range) problems.emplace_back("out of range");
  const bool above_noise = t.noise_nT <= 0.0 || t.residual_rms_nT > options_.max_residual_ratio * t.noise_nT;
  if (above_noise && t.residual_rms_nT > options_.max_residual_fraction * t.signal_rms_nT) {
    std::ostringstream why;
    why.precision(3);
    why << "overlapping fields: one dipole leaves a residual of " << t.residual_rms_nT << " nT ("
        << 100.0 * t.residual_rms_nT / t.signal_rms_nT << " % of the target's field, noise "
        << t.noise_nT << " nT)";
    problems.push_back(why.str());
    t.overlapping = true;
    t.overlap_reasons |= kOverlapResidual;
  }
  if (t.agreeing < options_.min_agreeing) {
    std::ostringstream why;
    why << "overlapping fields: only " << static_cast<int>(std::lround(100.0 * t.agreeing))
        << " % of the " << n << " samples near it agree on one position";
    problems.push_back(why.str());
    t.overlapping = true;
    t.overlap_reasons |= kOverlapDisagreement;
  }
  if (unresolved) {
    t.overlapping = true;
    t.overlap_reasons |= kOverlapUnresolved;
  }
  if (!rec.cross.empty()) {
    problems.push_back(rec.cross);
    t.overlapping = true;
    t.overlap_reasons |= kOverlapNeighbour;
  }
  if (problems.empty()) {
    t.quality = "good";
  } else {
    for (std::size_t i = 0; i < problems.size(); ++i) t.quality += (i ? "; " : "") + problems[i];
  }
}

std::vector<SurveyTarget> TargetSeparator::refineJointly(std::vector<SurveyTarget> targets, int passes,
                                                         const std::vector<SurveyTarget>& context) {
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<SurveyTarget> previous;
    for (const auto& u : targets)
      if (u.converged) previous.push_back(u);
    for (const auto& u : context) {
      const bool refitted = std::any_of(targets.begin(), targets.end(), [&](const SurveyTarget& t) { return t.id == u.id; });
      if (u.converged && !refitted) previous.push_back(u);
    }
    for (auto& t : targets) {
      const auto rec = records_.find(t.id);
      if (rec == records_.end() || rec->second.window.empty() || rec->second.pair) continue;
      std::vector<ArrayObservation> window = rec->second.window;
      for (auto& obs : window)
        for (int s = 0; s < kSensorCount; ++s) {
          const Vec3 p = obs.pose.toWorld(geometry_.positions()[s]);
          Vec3 others = Vec3::Zero();
          for (const auto& u : previous)
            if (u.id != t.id) others += dipoleField(u.dipole, p);
          obs.fields_body[s] -= obs.pose.vectorToBody(others);
        }
      assess(t, window, {rec->second.theta}, rec->second);
    }
  }
  return targets;
}

}  // namespace magtensor
