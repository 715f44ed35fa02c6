#include "magtensor/localisation/closed_form.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"

namespace magtensor {
namespace {

using test::randomUnit;

// Random dipole at 20–100 m from x with |m| 1e5–1e7 A·m².
Dipole randomDipoleNear(const Vec3& x, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> range(20.0, 100.0), logm(5.0, 7.0);
  return Dipole{x - range(rng) * randomUnit(rng), std::pow(10.0, logm(rng)) * randomUnit(rng)};
}

TEST(ClosedForm, ExactOnAnalyticTensorAtRandomPositionsAndMoments) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 x = 50.0 * randomUnit(rng);
    const Dipole d = randomDipoleNear(x, rng);
    ClosedFormOptions exact;  // noise-free: no noise gate
    exact.min_gradient_norm_nT_per_m = 0.0;
    const auto sol = solveEuler(dipoleGradient(d, x), dipoleField(d, x), exact);
    ASSERT_TRUE(sol) << sol.reason();
    const double range = (x - d.position).norm();
    EXPECT_LT((x - sol->offset - d.position).norm() / range, 1e-6) << "trial " << trial;
    EXPECT_LT((sol->moment - d.moment).norm() / d.moment.norm(), 1e-6) << "trial " << trial;
  }
}

TEST(ClosedForm, ExactWhenMomentIsPerpendicularToRangeWhereTheTensorIsSingular) {
  // m ⊥ r: the eigenvalue of m × r vanishes (cond → ∞), the position is still determined.
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 r = 40.0 * randomUnit(rng);
    const Vec3 m = 3e6 * r.cross(randomUnit(rng)).normalized();
    const Dipole d{Vec3(1, 2, 3), m};
    const Vec3 x = d.position + r;
    const auto sol = solveEuler(dipoleGradient(d, x), dipoleField(d, x));
    ASSERT_TRUE(sol) << sol.reason();
    EXPECT_GT(sol->condition, 1e6);
    EXPECT_LT((x - sol->offset - d.position).norm() / r.norm(), 1e-6);
    EXPECT_LT((sol->moment - m).norm() / m.norm(), 1e-6);
  }
}

TEST(ClosedForm, DipoleFieldLiesInTheTensorsDominantEigenplane) {
  std::mt19937_64 rng(11);
  double largest = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const Dipole d{Vec3::Zero(), 1e6 * randomUnit(rng)};
    const Vec3 x = 30.0 * randomUnit(rng);
    const auto sol = solveEuler(dipoleGradient(d, x), dipoleField(d, x));
    ASSERT_TRUE(sol) << sol.reason();
    largest = std::max(largest, sol->field_off_plane);
  }
  EXPECT_LT(largest, 1e-9);
}

TEST(ClosedForm, MomentFromFieldInvertsTheDipoleFormula) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Dipole d{Vec3::Zero(), 1e6 * randomUnit(rng)};
    const Vec3 r = 25.0 * randomUnit(rng);
    EXPECT_LT((momentFromField(r, dipoleField(d, r)) - d.moment).norm(), 1e-9 * 1e6);
  }
}

TEST(ClosedForm, RefusesTensorBelowNoise) {
  Mat3 g = Mat3::Zero();
  g(0, 1) = g(1, 0) = 0.3;
  const auto sol = solveEuler(g, Vec3(10, 0, 0));
  ASSERT_FALSE(sol);
  EXPECT_NE(sol.reason().find("below noise"), std::string::npos) << sol.reason();
  EXPECT_THROW(sol.value(), std::logic_error);
}

TEST(ClosedForm, RefusesAFieldThatIsNotADipoles) {
  // Smallest-|λ| eigenvector is z; a dipole's field has no z component here.
  const Mat3 g = Vec3(100.0, -90.0, -10.0).asDiagonal();
  EXPECT_TRUE(solveEuler(g, Vec3(100, 50, 5)));
  const auto sol = solveEuler(g, Vec3(10, 5, 50));
  ASSERT_FALSE(sol);
  EXPECT_NE(sol.reason().find("not a dipole"), std::string::npos) << sol.reason();
}

TEST(ClosedForm, RefusesInconsistentTensorAndNonFiniteInput) {
  Mat3 g = Mat3::Zero();
  g(0, 1) = 100.0;  // purely asymmetric + nothing else: inconsistency 1/√2 · … > 0.5
  auto sol = solveEuler(g, Vec3(10, 0, 0));
  ASSERT_FALSE(sol);
  EXPECT_NE(sol.reason().find("inconsistent"), std::string::npos) << sol.reason();
  g = Mat3::Identity() * std::nan("");
  sol = solveEuler(g, Vec3(10, 0, 0));
  ASSERT_FALSE(sol);
  EXPECT_NE(sol.reason().find("not finite"), std::string::npos) << sol.reason();
}

TEST(ClosedForm, ArrayEstimateRefusesOutOfRangeAndNearField) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(1);
  const Vec3 earth(20000, 1000, 45000);
  Pose pose;
  pose.position = Vec3(0, 30, 20);
  const Dipole d{Vec3::Zero(), Vec3(4e6, 0, 0)};
  const ArrayObservation obs = test::observe(g, pose, d, earth, 0.0, rng);
  ClosedFormOptions opt;
  opt.max_range_m = 20.0;
  auto est = closedFormEstimate(obs, g, earth, opt);
  ASSERT_FALSE(est);
  EXPECT_NE(est.reason().find("out of range"), std::string::npos) << est.reason();
  opt = ClosedFormOptions{};
  opt.min_range_baselines = 50.0;
  est = closedFormEstimate(obs, g, earth, opt);
  ASSERT_FALSE(est);
  EXPECT_NE(est.reason().find("near field"), std::string::npos) << est.reason();
  // Far from the target the tensor is at the noise level: no estimate, never a wild position.
  pose.position = Vec3(3000, 30, 20);
  const ArrayObservation far = test::observe(g, pose, d, earth, 0.05, rng);
  est = closedFormEstimate(far, g, earth);
  ASSERT_FALSE(est);
  EXPECT_NE(est.reason().find("below noise"), std::string::npos) << est.reason();
}

TEST(ClosedForm, WithoutBackgroundRemovalTheEstimateIsWrong) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(1);
  const Vec3 earth(20000, 1000, 45000);
  Pose pose;
  pose.position = Vec3(10, 30, 20);
  const Dipole d{Vec3::Zero(), Vec3(4e6, 0, 0)};
  const ArrayObservation obs = test::observe(g, pose, d, earth, 0.0, rng);
  const auto good = closedFormEstimate(obs, g, earth);
  ASSERT_TRUE(good) << good.reason();
  EXPECT_LT(good->dipole.position.norm(), 0.01 * good->range_m);
  const auto bad = closedFormEstimate(obs, g, Vec3::Zero());
  if (bad) {
    EXPECT_GT(bad->dipole.position.norm(), 0.5 * good->range_m);
  }
}

TEST(ClosedForm, FiniteBaselineCorrectionRemovesTheDifferenceTensorError) {
  // Error-free readings at random attitudes 30–60 m away: plain Nara is off by O(L/R),
  // the corrected estimate by O((L/R)²).
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(21);
  const Vec3 earth(20000, 1000, 45000);
  double worst_plain = 0, worst_corrected = 0;
  for (int trial = 0; trial < 100; ++trial) {
    Pose pose;
    pose.attitude = test::randomAttitude(rng);
    pose.position = std::uniform_real_distribution<double>(30, 60)(rng) * randomUnit(rng);
    const Dipole d{Vec3::Zero(), 4e6 * randomUnit(rng)};
    const auto est = closedFormEstimate(test::observe(g, pose, d, earth, 0.0, rng), g, earth);
    ASSERT_TRUE(est) << est.reason();
    EXPECT_EQ(est->corrections, 1);
    const double range = (pose.toWorld(g.centroid()) - d.position).norm();
    worst_plain = std::max(worst_plain, est->uncorrected.position.norm() / range);
    worst_corrected = std::max(worst_corrected, est->dipole.position.norm() / range);
  }
  EXPECT_GT(worst_plain, 0.01);       // the O(L/R) error is real (L/R = 1.7–3.3 %)
  EXPECT_LT(worst_corrected, 0.0025);  // and mostly removed
  EXPECT_LT(worst_corrected, worst_plain / 5);
}

TEST(Observation, FromTensorReproducesTheFourSensorFields) {
  const Tetrahedron g(SensorVectors{Vec3(0, 0, 0), Vec3(1.1, 0.1, 0), Vec3(0.2, 0.9, 0.1), Vec3(0.1, 0.2, 1.2)});
  std::mt19937_64 rng(6);
  Pose pose;
  pose.position = Vec3(5, 30, 20);
  pose.attitude = test::randomAttitude(rng);
  const ArrayObservation obs = test::observe(g, pose, Dipole{Vec3::Zero(), Vec3(4e6, 0, 0)},
                                             Vec3(20000, 1000, 45000), 0.05, rng);
  const ArrayObservation back = observationFromTensor(g, pose, obs.tensor_body, obs.fields_body[0]);
  for (int i = 0; i < kSensorCount; ++i)
    EXPECT_LT((back.fields_body[i] - obs.fields_body[i]).norm(), 1e-9) << "sensor " << i + 1;
}

}  // namespace
}  // namespace magtensor
