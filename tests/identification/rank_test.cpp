// seed-constraints observability (METHOD §5): rank ≤ 16 on any data, 12 on a pass whose
// B'_1 stays in a plane, and its compensation leaves the symmetric-traceless part of the error
// unchanged.
#include <gtest/gtest.h>

#include "magtensor/identification/identify.hpp"
#include "test_support.hpp"

namespace magtensor::test {
namespace {

Mat3 symmetricTraceless(const Mat3& m) {
  const Mat3 s = 0.5 * (m + m.transpose());
  return s - (s.trace() / 3.0) * Mat3::Identity();
}

SensorVectors randomTetrahedron(Random& rng) {
  for (;;) {
    SensorVectors p;
    for (auto& v : p) v = Vec3(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
    try {
      const Tetrahedron t(p);
      if (std::abs(t.edges().determinant()) > 0.02) return p;  // keep it well shaped
    } catch (const GeometryError&) {
    }
  }
}

// A random scenario: geometry, errors, installation errors, Earth field, 1-3 dipoles, and a
// target pass that is either straight at a fixed attitude or a waypoint path that turns.
Scenario randomScenario(std::uint64_t seed) {
  Random rng(seed);
  Scenario s;
  s.name = "random-" + std::to_string(seed);
  s.source = "rank_test";
  const SensorVectors pos = randomTetrahedron(rng);
  for (int i = 0; i < kSensorCount; ++i) {
    s.sensors[i].position = pos[i];
    s.sensors[i].errors = randomErrors(rng, paperRanges());
    for (int c = 0; c < 3; ++c) s.sensors[i].installation_error[c] = rng.uniform(-0.5e-3, 0.5e-3);
  }
  s.error_ranges = paperRanges();
  s.environment.earth_field = Vec3(rng.uniform(-3e4, 3e4), rng.uniform(-3e4, 3e4), rng.uniform(2e4, 6e4));
  const int dipoles = 1 + static_cast<int>(rng.uniform(0, 3));
  for (int d = 0; d < dipoles; ++d)
    s.environment.dipoles.push_back(
        {Vec3(rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-5, 5)),
         Vec3(rng.uniform(-5e6, 5e6), rng.uniform(-5e6, 5e6), rng.uniform(-5e6, 5e6))});
  s.noise_nT = 0.05;
  s.seed = seed;
  s.sample_rate_hz = 1.0;
  Segment pass;
  pass.name = "pass";
  pass.phase = Phase::TargetWindow;
  pass.samples = 50;
  const Vec3 offset(0.0, rng.uniform(20, 40), rng.uniform(10, 30));
  if (seed % 2) {
    pass.path = StraightPass{Vec3(-100, 0, 0) + offset, Vec3(100, 0, 0) + offset,
                             attitudeFromEuler(rng.uniform(-M_PI, M_PI), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))};
  } else {
    WaypointPath path;
    for (int w = 0; w < 4; ++w)
      path.waypoints.push_back({Vec3(-100 + 66.7 * w, rng.uniform(-20, 20), rng.uniform(-5, 5)) + offset,
                                attitudeFromEuler(rng.uniform(-M_PI, M_PI), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5))});
    pass.path = path;
  }
  s.segments.push_back(pass);
  s.evaluation.target_window = SampleRange{"pass", 0, 50};
  s.evaluation.score = SampleRange{"pass", 0, 50};
  return s;
}

TEST(SeedConstraintsRank, AtMost16AndSymmetricTracelessPartUntouchedOnRandomScenarios) {
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const Scenario s = randomScenario(seed);
    const std::vector<SimulatedSample> samples = Simulator(s).run();
    IdentificationInput in{Tetrahedron(s.nominalPositions()), {}, {}, {}, s.environment.earth_field, s.error_ranges, 0.0, {}};
    for (const auto& x : samples) in.target_window.push_back(x.sample.raw);
    const Calibration cal = identify("seed-constraints", in);
    EXPECT_LE(cal.rank, 16) << s.name;
    EXPECT_GE(cal.rank, 1) << s.name;
    EXPECT_EQ(cal.undetermined.size(), static_cast<std::size_t>(36 - cal.rank)) << s.name;

    // §5: the compensation only acts on the antisymmetric part and the trace of the error.
    double changed = 0.0, error = 0.0;
    for (const auto& x : samples) {
      const Mat3 before = in.geometry.gradient(x.sample.raw) - x.truth.gradient_ideal;
      const Mat3 correction = modelError(cal.ef, x.sample.raw[0]);
      changed += symmetricTraceless(correction).squaredNorm();
      error += symmetricTraceless(before).squaredNorm();
    }
    EXPECT_LT(std::sqrt(changed / error), 0.01) << s.name << " rank " << cal.rank;
  }
}

// The reference pass of §8 built by hand: the dipole moment lies in the plane of the pass, so
// B'_1 varies in an affine plane and only 12 combinations are determined, with noise or without.
TEST(SeedConstraintsRank, TwelveOnAPassInThePlaneOfTheMoment) {
  for (const double noise : {0.0, 0.05}) {
    Random rng(5);
    Scenario s;
    s.name = "planar-pass";
    const SensorVectors pos = rightAngle(1.0);
    for (int i = 0; i < kSensorCount; ++i) {
      s.sensors[i].position = pos[i];
      s.sensors[i].errors = randomErrors(rng, paperRanges());
      for (int c = 0; c < 3; ++c) s.sensors[i].installation_error[c] = rng.uniform(-0.5e-3, 0.5e-3);
    }
    s.error_ranges = paperRanges();
    s.environment.earth_field = kEarth;
    s.environment.dipoles.push_back({Vec3::Zero(), Vec3(4e6, 0, 0)});
    s.noise_nT = noise;
    s.seed = 9;
    s.sample_rate_hz = 1.0;
    Segment pass;
    pass.name = "pass";
    pass.phase = Phase::TargetWindow;
    pass.samples = 250;
    pass.path = StraightPass{Vec3(-100, 30, 20), Vec3(100, 30, 20), Quat::Identity()};
    s.segments.push_back(pass);
    s.evaluation.score = SampleRange{"pass", 50, 200};
    const std::vector<SimulatedSample> samples = Simulator(s).run();
    IdentificationInput in{Tetrahedron(pos), {}, {}, {}, kEarth, paperRanges(), 0.0, {}};
    for (std::size_t k = 0; k < 50; ++k) in.target_window.push_back(samples[k].sample.raw);
    const Calibration cal = identify("seed-constraints", in);
    EXPECT_EQ(cal.rank, 12) << "noise " << noise;
  }
}

}  // namespace
}  // namespace magtensor::test
