#include "magtensor/scenario/trajectory.hpp"

#include "magtensor/scenario/simulator.hpp"

namespace magtensor {
namespace {

double fraction(std::size_t i, std::size_t n) {
  return n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
}

std::vector<Pose> poses(const StraightPass& p, std::size_t n, Random&) {
  std::vector<Pose> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = Pose{p.start + fraction(i, n) * (p.end - p.start), p.attitude};
  return out;
}

std::vector<Pose> poses(const UniformFieldManoeuvre& m, std::size_t n, Random& rng) {
  std::vector<Pose> out(n);
  for (auto& pose : out) {
    const double heading = rng.uniform(m.heading_min, m.heading_max);
    const double pitch = rng.uniform(m.pitch_min, m.pitch_max);
    const double roll = rng.uniform(m.roll_min, m.roll_max);
    pose = Pose{m.centre, attitudeFromEuler(heading, pitch, roll)};
  }
  return out;
}

// Samples evenly spaced by arc length along the polyline; attitude slerped within each leg.
std::vector<Pose> poses(const WaypointPath& w, std::size_t n, Random&) {
  const auto& wp = w.waypoints;
  std::vector<double> cumulative{0.0};
  for (std::size_t k = 1; k < wp.size(); ++k)
    cumulative.push_back(cumulative.back() + (wp[k].position - wp[k - 1].position).norm());
  std::vector<Pose> out(n);
  std::size_t leg = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = fraction(i, n) * cumulative.back();
    while (leg + 2 < wp.size() && s > cumulative[leg + 1]) ++leg;
    const double length = cumulative[leg + 1] - cumulative[leg];
    const double t = length > 0.0 ? (s - cumulative[leg]) / length : 0.0;
    out[i] = Pose{wp[leg].position + t * (wp[leg + 1].position - wp[leg].position),
                  wp[leg].attitude.slerp(t, wp[leg + 1].attitude)};
  }
  return out;
}

}  // namespace

std::vector<Pose> segmentPoses(const Segment& segment, Random& rng) {
  return std::visit([&](const auto& path) { return poses(path, segment.samples, rng); },
                    segment.path);
}

}  // namespace magtensor
