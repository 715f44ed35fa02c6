#include "magtensor/scenario/trajectory.hpp"

#include <algorithm>

#include "magtensor/scenario/simulator.hpp"

namespace magtensor {
namespace {

double fraction(std::size_t i, std::size_t n) {
  return n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
}

std::vector<Pose> poses(const StraightPass& p, std::size_t n, Random&, double) {
  std::vector<Pose> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = Pose{p.start + fraction(i, n) * (p.end - p.start), p.attitude};
  return out;
}

std::vector<Pose> poses(const UniformFieldManoeuvre& m, std::size_t n, Random& rng, double) {
  std::vector<Pose> out(n);
  for (auto& pose : out) {
    const double heading = rng.uniform(m.heading_min, m.heading_max);
    const double pitch = rng.uniform(m.pitch_min, m.pitch_max);
    const double roll = rng.uniform(m.roll_min, m.roll_max);
    pose = Pose{m.centre, attitudeFromEuler(heading, pitch, roll)};
  }
  return out;
}

std::vector<double> cumulativeLength(const WaypointPath& w) {
  const auto& wp = w.waypoints;
  std::vector<double> cumulative{0.0};
  for (std::size_t k = 1; k < wp.size(); ++k)
    cumulative.push_back(cumulative.back() + (wp[k].position - wp[k - 1].position).norm());
  return cumulative;
}

// Pose at arc length s; `leg` is a search hint that only moves forward.
Pose waypointPose(const WaypointPath& w, const std::vector<double>& cumulative, double s, std::size_t& leg) {
  const auto& wp = w.waypoints;
  while (leg + 2 < wp.size() && s > cumulative[leg + 1]) ++leg;
  const double length = cumulative[leg + 1] - cumulative[leg];
  const double t = length > 0.0 ? (s - cumulative[leg]) / length : 0.0;
  return Pose{wp[leg].position + t * (wp[leg + 1].position - wp[leg].position),
              wp[leg].attitude.slerp(t, wp[leg + 1].attitude)};
}

// Samples evenly spaced by arc length along the polyline; attitude slerped within each leg.
std::vector<Pose> poses(const WaypointPath& w, std::size_t n, Random&, double) {
  const std::vector<double> cumulative = cumulativeLength(w);
  std::vector<Pose> out(n);
  std::size_t leg = 0;
  for (std::size_t i = 0; i < n; ++i) out[i] = waypointPose(w, cumulative, fraction(i, n) * cumulative.back(), leg);
  return out;
}

std::vector<Pose> poses(const ContinuousManoeuvre& m, std::size_t n, Random&, double rate) {
  std::vector<Pose> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = Pose{m.centre, m.attitudeAt(static_cast<double>(i) / rate)};
  return out;
}

}  // namespace

std::vector<Pose> segmentPoses(const Segment& segment, Random& rng, double sample_rate_hz) {
  return std::visit([&](const auto& path) { return poses(path, segment.samples, rng, sample_rate_hz); },
                    segment.path);
}

std::optional<Pose> poseAt(const Segment& segment, double u, double sample_rate_hz) {
  const double n = static_cast<double>(segment.samples);
  const double f = n > 1 ? std::clamp(u / (n - 1.0), 0.0, 1.0) : 0.0;
  if (const auto* p = std::get_if<StraightPass>(&segment.path))
    return Pose{p->start + f * (p->end - p->start), p->attitude};
  if (const auto* m = std::get_if<ContinuousManoeuvre>(&segment.path))
    return Pose{m->centre, m->attitudeAt(u / sample_rate_hz)};
  if (const auto* w = std::get_if<WaypointPath>(&segment.path)) {
    const std::vector<double> cumulative = cumulativeLength(*w);
    std::size_t leg = 0;
    return waypointPose(*w, cumulative, f * cumulative.back(), leg);
  }
  return std::nullopt;  // random attitudes, held: no rate
}

}  // namespace magtensor
