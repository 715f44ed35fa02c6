#include <gtest/gtest.h>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/scenario/scenario_xml.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {
namespace {

Scenario paper() { return loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml"); }

TEST(Simulator, SameSeedSameDataOtherSeedOtherData) {
  Scenario s = paper();
  const auto a = Simulator(s).run();
  const auto b = Simulator(s).run();
  ASSERT_EQ(a.size(), s.totalSamples());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 4; ++k) ASSERT_EQ(a[i].sample.raw[k], b[i].sample.raw[k]) << i;
  s.seed += 1;
  const auto c = Simulator(s).run();
  EXPECT_NE(a.back().sample.raw[0], c.back().sample.raw[0]);
}

TEST(Simulator, SamplesCarrySequenceTimestampAndPhaseOfThePlan) {
  const Scenario s = paper();
  const auto run = Simulator(s).run();
  const std::size_t window = s.globalIndex(s.evaluation.target_window->segment, 0);
  for (std::size_t i = 0; i < run.size(); ++i) {
    EXPECT_EQ(run[i].sample.sequence, i);
    EXPECT_EQ(run[i].sample.timestamp_ns,
              std::llround(static_cast<double>(i) * 1e9 / s.sample_rate_hz));
  }
  EXPECT_EQ(run.front().sample.phase, Phase::CalibrationManoeuvre);
  EXPECT_EQ(run[window].sample.phase, Phase::TargetWindow);
  EXPECT_EQ(run[window + s.evaluation.target_window->count].sample.phase, Phase::Survey);
}

// Truth: noise-free readings are exactly (I+K)B + C of the true fields; the analytic tensor is
// symmetric and traceless; G_ideal is close to it (the difference tensor's O(L/R) error, §2).
TEST(Simulator, TruthIsConsistentWithTheReadings) {
  Scenario s = paper();
  s.noise_nT = 0.0;
  const Simulator sim(s);
  const auto run = sim.run();
  for (const auto& x : run) {
    for (int i = 0; i < 4; ++i)
      ASSERT_TRUE(x.sample.raw[i].isApprox(sim.responses()[i].measure(x.truth.fields[i]), 1e-14));
    const Mat3& g = x.truth.gradient_centroid;
    EXPECT_LE((g - g.transpose()).norm(), 1e-12 * std::max(1.0, g.norm()));
    EXPECT_LE(std::abs(g.trace()), 1e-12 * std::max(1.0, g.norm()));
  }
  // Closest point of the pass: |G_ideal − G| is a few % of |G| (L/R ≈ 1/36).
  double worst = 0.0;
  for (const auto& x : selectRange(s, run, s.evaluation.score))
    worst = std::max(worst, (x.truth.gradient_ideal - x.truth.gradient_centroid).norm() /
                                x.truth.gradient_centroid.norm());
  EXPECT_GT(worst, 0.005);
  EXPECT_LT(worst, 0.15);
}

// §4 on the reference scenario: the full forward model's error G' − G_ideal equals the E/F
// model (true parameters) plus the neglected term [K_(j+1) ΔB_(j+1)] A⁻¹, to rounding.
TEST(Simulator, EfModelReproducesForwardModelToTheNeglectedTermOnReferenceScenario) {
  Scenario s = paper();
  s.noise_nT = 0.0;
  const Simulator sim(s);
  std::array<Mat3, 4> K;
  SensorVectors C;
  for (int i = 0; i < 4; ++i) {
    K[i] = errorMatrixK(s.sensors[i].errors);
    C[i] = errorOffsetC(s.sensors[i].errors);
  }
  const Tetrahedron& geo = sim.geometry();
  const EfParameters ef = efFromSensorErrors(K, C, geo.edgesInverse());
  double worst_neglected = 0.0, worst_error = 0.0;
  for (const auto& x : sim.run()) {
    const Mat3 error = geo.gradient(x.sample.raw) - x.truth.gradient_ideal;
    Mat3 neglected;
    for (int j = 0; j < 3; ++j)
      neglected.col(j) = K[j + 1] * (x.truth.fields[j + 1] - x.truth.fields[0]);
    neglected *= geo.edgesInverse();
    ASSERT_LE((error - modelError(ef, x.sample.raw[0]) - neglected).norm(), 1e-9 * error.norm());
    worst_neglected = std::max(worst_neglected, neglected.norm());
    worst_error = std::max(worst_error, error.norm());
  }
  EXPECT_LT(worst_neglected, 0.05 * worst_error);
}

}  // namespace
}  // namespace magtensor
