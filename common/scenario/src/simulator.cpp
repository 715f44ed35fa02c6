#include "magtensor/scenario/simulator.hpp"

#include <cmath>
#include <stdexcept>

#include "magtensor/scenario/trajectory.hpp"

namespace magtensor {

double Random::uniform(double lo, double hi) {
  // 53 random bits → [0, 1): the same on every platform (std::uniform_real_distribution is not).
  const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

double Random::normal() {
  if (has_spare) {
    has_spare = false;
    return spare;
  }
  double u1 = 0.0;
  while (u1 <= 0.0) u1 = uniform(0.0, 1.0);
  const double u2 = uniform(0.0, 1.0);
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * M_PI * u2;
  spare = radius * std::sin(angle);
  has_spare = true;
  return radius * std::cos(angle);
}

namespace {

// Ambient field at each source (body frame) for a pose; with `at`, the field at that body point
// for every source (the response="uniform" attribution experiment, METHOD §10).
std::vector<Vec3> ambientAtSources(const Vehicle& v, const MagneticEnvironment& env, const Pose& pose,
                                   const Vec3* at = nullptr) {
  std::vector<Vec3> out;
  for (const auto& s : v.sources)
    out.push_back(pose.vectorToBody(env.field(pose.toWorld(at ? *at : s.position))));
  return out;
}

// d/dt of each source's body-frame ambient field at sample k: central difference over ±1e-3
// sample of the continuous pose (truncation ~1e-9 relative on the shipped trajectories); zero
// where attitudes are held (random uniform-field manoeuvre).
std::vector<Vec3> ambientRates(const Vehicle& v, const MagneticEnvironment& env, const Segment& seg,
                               std::size_t k, double rate, const Vec3* at = nullptr) {
  constexpr double kStep = 1e-3;  // samples
  const double u = static_cast<double>(k);
  const auto a = poseAt(seg, u - kStep, rate);
  const auto b = poseAt(seg, u + kStep, rate);
  std::vector<Vec3> out(v.sources.size(), Vec3::Zero());
  if (!a || !b) return out;
  const auto fa = ambientAtSources(v, env, *a, at);
  const auto fb = ambientAtSources(v, env, *b, at);
  for (std::size_t s = 0; s < out.size(); ++s) out[s] = (fb[s] - fa[s]) * (rate / (2.0 * kStep));
  return out;
}

}  // namespace

Simulator::Simulator(const Scenario& scenario)
    : scenario_(scenario), geometry_(scenario.nominalPositions()) {
  for (int i = 0; i < kSensorCount; ++i)
    responses_[i] = SensorResponse::fromErrors(scenario_.sensors[i].errors);
}

std::vector<SimulatedSample> Simulator::run() const {
  const auto& sc = scenario_;
  Random rng(sc.seed);
  std::vector<SimulatedSample> out;
  out.reserve(sc.totalSamples());

  std::size_t window_begin = 0, window_end = 0;  // global indices of the target window
  if (sc.evaluation.target_window && sc.evaluation.target_window->count > 0) {
    const auto& w = *sc.evaluation.target_window;
    window_begin = sc.globalIndex(w.segment, w.first);
    window_end = sc.globalIndex(w.segment, w.first + w.count - 1) + 1;
  }

  SensorVectors actual;  // r_i + d_i (body frame)
  for (int i = 0; i < kSensorCount; ++i)
    actual[i] = sc.sensors[i].position + sc.sensors[i].installation_error;
  const Vec3 centroid = geometry_.centroid();

  for (std::size_t s = 0; s < sc.segments.size(); ++s) {
    const Segment& seg = sc.segments[s];
    const std::vector<Pose> poses = segmentPoses(seg, rng, sc.sample_rate_hz);
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const std::size_t index = out.size();
      SimulatedSample sim;
      sim.segment_index = s;
      sim.index_in_segment = k;
      RawSample& raw = sim.sample;
      raw.array_id = sc.array_id;
      raw.sequence = index;
      raw.timestamp_ns = static_cast<std::int64_t>(
          std::llround(static_cast<double>(index) * 1e9 / sc.sample_rate_hz));
      raw.phase = (index >= window_begin && index < window_end) ? Phase::TargetWindow : seg.phase;
      raw.pose = poses[k];

      SampleTruth& truth = sim.truth;
      if (sc.vehicle) {  // §10: the sources respond to their ambient field and its rate
        truth.source_ambient = ambientAtSources(*sc.vehicle, sc.environment, raw.pose);
        truth.source_rates = ambientRates(*sc.vehicle, sc.environment, seg, k, sc.sample_rate_hz);
        for (int i = 0; i < kSensorCount; ++i)
          truth.vehicle_fields[i] = sc.vehicle->field(actual[i], truth.source_ambient, truth.source_rates);
        if (!sc.vehicle->responds_at_sources)  // attribution: each sensor's own ambient field
          for (int i = 0; i < kSensorCount; ++i)
            truth.vehicle_fields[i] = sc.vehicle->field(
                actual[i], ambientAtSources(*sc.vehicle, sc.environment, raw.pose, &actual[i]),
                ambientRates(*sc.vehicle, sc.environment, seg, k, sc.sample_rate_hz, &actual[i]));
      }
      for (int i = 0; i < kSensorCount; ++i) {
        const Vec3 world_field = sc.environment.field(raw.pose.toWorld(actual[i]));
        truth.fields[i] = raw.pose.vectorToBody(world_field);
        Vec3 noise;
        for (int c = 0; c < 3; ++c) noise[c] = sc.noise_nT * rng.normal();
        // §3 on the total field; truth.fields (and G_ideal) stay those without the vehicle.
        raw.raw[i] = responses_[i].measure(sc.vehicle ? Vec3(truth.fields[i] + truth.vehicle_fields[i])
                                                      : truth.fields[i]) + noise;
      }
      truth.gradient_ideal = geometry_.gradient(truth.fields);  // §2: true fields, nominal A
      truth.centroid_world = raw.pose.toWorld(centroid);
      truth.gradient_centroid =
          raw.pose.tensorToBody(sc.environment.gradient(truth.centroid_world));
      truth.targets = sc.environment.dipoles;
      out.push_back(std::move(sim));
    }
  }
  return out;
}

std::vector<SimulatedSample> selectRange(const Scenario& scenario,
                                         const std::vector<SimulatedSample>& all,
                                         const SampleRange& range) {
  std::vector<SimulatedSample> out;
  if (range.count == 0) return out;
  const std::size_t begin = scenario.globalIndex(range.segment, range.first);
  const std::size_t last = scenario.globalIndex(range.segment, range.first + range.count - 1);
  if (last >= all.size())
    throw std::out_of_range("selectRange: run has " + std::to_string(all.size()) +
                            " samples, range ends at " + std::to_string(last));
  out.assign(all.begin() + static_cast<std::ptrdiff_t>(begin),
             all.begin() + static_cast<std::ptrdiff_t>(last + 1));
  return out;
}

}  // namespace magtensor
