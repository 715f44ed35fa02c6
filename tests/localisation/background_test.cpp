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

}  // namespace
}  // namespace magtensor
