#include "magtensor/localisation/background.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"

namespace magtensor {
namespace {

const Vec3 kEarth(20000, 1000, 45000);
const Dipole kTarget{Vec3::Zero(), Vec3(4e6, 0, 0)};

std::vector<ArrayObservation> manoeuvre(const Tetrahedron& g, const Vec3& centre, int n,
                                        double noise, std::mt19937_64& rng) {
  std::vector<ArrayObservation> out;
  for (int k = 0; k < n; ++k) {
    Pose pose;
    pose.position = centre;
    pose.attitude = test::randomAttitude(rng);
    out.push_back(test::observe(g, pose, kTarget, kEarth, noise, rng));
  }
  return out;
}

TEST(Background, WithinNoiseFromQuietSamplesAtRandomAttitudes) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(31);
  const double noise = 0.05;
  auto obs = manoeuvre(g, Vec3(3000, 30, 20), 400, noise, rng);
  // A pass near the target: large tensors, must not enter the estimate.
  for (int k = 0; k < 50; ++k) {
    Pose pose;
    pose.position = Vec3(-20 + k, 30, 20);
    obs.push_back(test::observe(g, pose, kTarget, kEarth, noise, rng));
  }
  const auto bg = estimateBackground(obs);
  ASSERT_TRUE(bg) << bg.reason();
  EXPECT_EQ(bg->samples, 400u);
  EXPECT_FALSE(bg->fallback);
  // Mean of 4 sensors: σ/2 per sample and axis, σ/(2√n) for the mean; the target adds < 0.03 nT.
  const double se = noise / 2 / std::sqrt(400.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(bg->field_world[a], kEarth[a], 4 * se + 0.03) << "axis " << a;
    EXPECT_NEAR(bg->standard_error[a], se, 0.2 * se) << "axis " << a;
  }
  EXPECT_LE(bg->max_gradient_norm_used, BackgroundOptions{}.max_gradient_norm_nT_per_m);
}

TEST(Background, RefusedWithoutQuietSamplesUnlessFallbackIsAllowed) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(32);
  std::vector<ArrayObservation> obs;
  for (int k = 0; k < 60; ++k) {
    Pose pose;
    pose.position = Vec3(-100 + 2 * k, 30, 20);
    obs.push_back(test::observe(g, pose, kTarget, kEarth, 0.05, rng));
  }
  auto bg = estimateBackground(obs);
  ASSERT_FALSE(bg);
  EXPECT_NE(bg.reason().find("no background"), std::string::npos) << bg.reason();
  EXPECT_NE(bg.reason().find("smallest |G|"), std::string::npos) << bg.reason();
  BackgroundOptions opt;
  opt.fallback_quietest = 10;
  bg = estimateBackground(obs, opt);
  ASSERT_TRUE(bg) << bg.reason();
  EXPECT_TRUE(bg->fallback);
  EXPECT_EQ(bg->samples, 10u);
  EXPECT_NE(bg->note.find("fallback"), std::string::npos);
  EXPECT_FALSE(estimateBackground({}));
}

TEST(Background, AccumulatorAgreesWithTheBatchEstimate) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(33);
  auto obs = manoeuvre(g, Vec3(3000, 30, 20), 100, 0.05, rng);
  Pose near;
  near.position = Vec3(0, 30, 20);
  obs.push_back(test::observe(g, near, kTarget, kEarth, 0.05, rng));
  BackgroundAccumulator acc;
  EXPECT_FALSE(acc.estimate());
  std::size_t quiet = 0;
  for (const auto& o : obs) quiet += acc.add(o);
  EXPECT_EQ(quiet, 100u);
  const auto a = acc.estimate();
  const auto b = estimateBackground(obs);
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  EXPECT_LT((a->field_world - b->field_world).norm(), 1e-9);
  EXPECT_LT((a->spread - b->spread).norm(), 1e-9);
  acc.reset();
  EXPECT_EQ(acc.samples(), 0u);
}

TEST(Background, AttitudeModelRecoversSensorOnesResponseAndCorrectsTheAbsoluteField) {
  // Sensor 1 (and, as with an E/F calibration, the whole absolute field) reads M_1 B + c.
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(34);
  Mat3 m1;
  m1 << 1.001, 0.012, -0.004, -0.002, 0.989, 0.009, 0.008, -0.005, 1.010;
  const Vec3 c1(0.3, -0.2, 0.5);
  std::vector<ArrayObservation> obs = manoeuvre(g, Vec3(3000, 30, 20), 400, 0.05, rng);
  for (auto& o : obs)
    for (auto& f : o.fields_body) f = m1 * f + c1;
  const auto bg = estimateBackground(obs);
  ASSERT_TRUE(bg) << bg.reason();
  ASSERT_TRUE(bg->attitude_model);
  EXPECT_LT(bg->attitude_model_rms_nT, 0.05);
  const Mat3 expected = m1 / std::cbrt(m1.determinant());
  EXPECT_LT((bg->sensor_response - expected).norm(), 1e-5) << bg->sensor_response;
  // At any attitude the body-frame background is predicted to the noise plus the target's
  // 0.03 nT at the manoeuvre, 3 km away (≈ 500 nT off with the world mean alone).
  const double tol = 0.02 + dipoleField(kTarget, Vec3(3000, 30, 20)).norm();
  Pose level;
  level.position = Vec3(0, 30, 20);
  ArrayObservation pass = test::observe(g, level, Dipole{Vec3::Zero(), Vec3::Zero()}, kEarth, 0, rng);
  for (auto& f : pass.fields_body) f = m1 * f + c1;
  EXPECT_LT((bg->bodyField(level.attitude) - pass.fields_body[0]).norm(), tol);
  EXPECT_GT((level.attitude.conjugate() * bg->field_world - pass.fields_body[0]).norm(), 100.0);
  // After the correction the field is the true one up to the common scale det(M_1)^(1/3).
  const ArrayObservation fixed = bg->correctAbsoluteField(pass);
  const double scale = std::cbrt(m1.determinant());
  EXPECT_LT((fixed.fields_body[0] - scale * kEarth).norm(), tol);
  EXPECT_LT((bg->correctedWorldField(level.attitude) - fixed.fields_body[0]).norm(), tol);
}

TEST(Background, SingleAttitudeFallsBackToTheWorldMean) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(35);
  std::vector<ArrayObservation> obs;
  for (int k = 0; k < 100; ++k) {
    Pose pose;
    pose.position = Vec3(3000 + k, 30, 20);
    obs.push_back(test::observe(g, pose, kTarget, kEarth, 0.05, rng));
  }
  const auto bg = estimateBackground(obs);
  ASSERT_TRUE(bg) << bg.reason();
  EXPECT_FALSE(bg->attitude_model);
  EXPECT_NE(bg->note.find("world mean"), std::string::npos);
  EXPECT_LT((bg->worldField(Quat::Identity()) - kEarth).norm(), 0.05);
}

}  // namespace
}  // namespace magtensor

#include "magtensor/localisation/localisation_metrics.hpp"

namespace magtensor {
namespace {

TEST(LocalisationMetrics, QuantileInterpolatesAndIsNaNWhenEmpty) {
  EXPECT_DOUBLE_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(quantile({7.0}, 0.9), 7.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

}  // namespace
}  // namespace magtensor
