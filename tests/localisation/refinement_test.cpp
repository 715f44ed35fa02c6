#include "magtensor/localisation/refinement.hpp"

#include <gtest/gtest.h>

#include <random>

#include "magtensor/localisation/closed_form.hpp"
#include "test_support.hpp"

namespace magtensor {
namespace {

using test::randomUnit;

const Vec3 kEarth(20000, 1000, 45000);

// A straight track of n samples past a dipole, at a random constant attitude.
std::vector<ArrayObservation> track(const Tetrahedron& g, const Dipole& d, const Vec3& start,
                                    const Vec3& step, int n, double noise, std::mt19937_64& rng,
                                    const Quat& attitude) {
  std::vector<ArrayObservation> w;
  for (int k = 0; k < n; ++k) {
    Pose pose;
    pose.position = start + k * step;
    pose.attitude = attitude;
    w.push_back(test::observe(g, pose, d, kEarth, noise, rng));
  }
  return w;
}

TEST(RefinementProblem, FieldHessianMatchesFiniteDifferencesOfTheGradient) {
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Dipole d{Vec3(1, -2, 3), 1e6 * randomUnit(rng)};
    const Vec3 x = d.position + 30.0 * randomUnit(rng);
    const auto h = dipoleFieldHessian(d, x);
    const double step = 1e-4;
    for (int l = 0; l < 3; ++l) {
      const Mat3 dg = (dipoleGradient(d, x + step * Vec3::Unit(l)) -
                       dipoleGradient(d, x - step * Vec3::Unit(l))) / (2 * step);
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(h[j](k, l), dg(j, k), 1e-6 * dg.norm() + 1e-12) << j << k << l;
    }
    // Fully symmetric and traceless.
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR((h[j] - h[j].transpose()).norm(), 0.0, 1e-12 * h[j].norm());
      EXPECT_NEAR(h[j].trace(), 0.0, 1e-12 * h[j].norm());
    }
  }
}

TEST(RefinementProblem, GradientAndExactHessianMatchFiniteDifferences) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(4);
  const Dipole d{Vec3::Zero(), Vec3(4e6, 1e6, -2e6)};
  const auto w = track(g, d, Vec3(-10, 30, 20), Vec3(1, 0, 0), 8, 0.5, rng, Quat::Identity());
  // Off the solution, so the residual-curvature part of the Hessian matters.
  FitVector theta = packFit(Dipole{Vec3(2, -1, 1), Vec3(3.5e6, 1.5e6, -2e6)}, kEarth + Vec3(50, -30, 20));
  const DipoleFitProblem p(fitPoints(w, g), theta, 500.0);
  const FitVector grad = p.gradient(theta);
  const FitMatrix hess = p.hessian(theta);
  for (int i = 0; i < kFitParameterCount; ++i) {
    const double h = 1e-3 * p.scale()[i];  // moves the residuals by ~1e-3 nT
    FitVector e = FitVector::Zero();
    e[i] = h;
    const double fd = (p.objective(theta + e) - p.objective(theta - e)) / (2 * h);
    EXPECT_NEAR(grad[i], fd, 1e-5 * std::abs(grad[i]) + 1e-6) << "gradient " << i;
    const FitVector dg = (p.gradient(theta + e) - p.gradient(theta - e)) / (2 * h);
    for (int j = 0; j < kFitParameterCount; ++j)
      EXPECT_NEAR(hess(j, i), dg[j], 1e-5 * hess.col(i).norm() + 1e-9) << "hessian " << j << "," << i;
  }
  EXPECT_LT((hess - hess.transpose()).norm(), 1e-9 * hess.norm());
}

TEST(Refinement, RecoversPositionMomentAndBackgroundExactlyFromNoiseFreeSensorVectors) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> range(25.0, 80.0), logm(5.5, 7.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Dipole d{10.0 * randomUnit(rng), std::pow(10.0, logm(rng)) * randomUnit(rng)};
    const Vec3 start = d.position + range(rng) * randomUnit(rng);
    const Vec3 step = 0.8 * randomUnit(rng);
    const auto w = track(g, d, start, step, 20, 0.0, rng, test::randomAttitude(rng));
    // Start from the closed form of the newest sample (what the Localiser does).
    const auto cf = closedFormEstimate(w.back(), g, kEarth + Vec3(5, -5, 5));
    ASSERT_TRUE(cf) << cf.reason();
    const auto est = refineDipole(w, g, cf->dipole, kEarth + Vec3(5, -5, 5));
    ASSERT_TRUE(est) << est.reason();
    EXPECT_TRUE(est->quality.good()) << est->quality.describe() << " " << est->solver_status;
    const double r = (w.back().pose.toWorld(g.centroid()) - d.position).norm();
    EXPECT_LT((est->dipole.position - d.position).norm() / r, 1e-6) << "trial " << trial;
    EXPECT_LT((est->dipole.moment - d.moment).norm() / d.moment.norm(), 1e-6) << "trial " << trial;
    EXPECT_LT((est->background_world - kEarth).norm(), 1e-6 * kEarth.norm()) << "trial " << trial;
    EXPECT_NEAR(est->range_m, r, 1e-6 * r);
    EXPECT_EQ(est->window_samples, 20u);
  }
}

TEST(Refinement, OneSampleOfFourSensorsIsEnoughWithoutNoise) {
  // 12 readings, 9 unknowns: a single sample determines the dipole and the background.
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(9);
  const Dipole d{Vec3::Zero(), Vec3(4e6, 0, 0)};
  const auto w = track(g, d, Vec3(5, 30, 20), Vec3::Zero(), 1, 0.0, rng, Quat::Identity());
  const auto cf = closedFormEstimate(w.back(), g, kEarth);
  ASSERT_TRUE(cf) << cf.reason();
  const auto est = refineDipole(w, g, cf->dipole, kEarth);
  ASSERT_TRUE(est) << est.reason();
  EXPECT_TRUE(est->quality.converged) << est->solver_status;
  EXPECT_LT((est->dipole.position - d.position).norm(), 1e-6 * 36.0);
}

TEST(Refinement, CovarianceMatchesTheScatterOfNoisyEstimates) {
  // 40 noisy windows: the normalised position error e·Σ⁻¹·e is χ²(3), mean 3.
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(10);
  const Dipole d{Vec3::Zero(), Vec3(4e6, 0, 0)};
  RefinementOptions opt;
  opt.noise_nT = 0.05;
  double chi2 = 0.0, sigma_ratio = 0.0;
  const int n = 40;
  for (int trial = 0; trial < n; ++trial) {
    const auto w = track(g, d, Vec3(-8, 30, 20), Vec3(0.8, 0, 0), 20, 0.05, rng, Quat::Identity());
    const auto cf = closedFormEstimate(w.back(), g, kEarth);
    ASSERT_TRUE(cf) << cf.reason();
    const auto est = refineDipole(w, g, cf->dipole, kEarth, opt);
    ASSERT_TRUE(est) << est.reason();
    ASSERT_TRUE(est->quality.good()) << est->quality.describe();
    const Vec3 e = est->dipole.position - d.position;
    chi2 += e.dot(est->covariance.block<3, 3>(0, 0).inverse() * e);
    sigma_ratio += est->residual_rms_nT / opt.noise_nT;
  }
  chi2 /= n;
  sigma_ratio /= n;
  EXPECT_GT(chi2, 3.0 * 0.6);  // mean of 40 χ²(3): 3 ± 0.4 (1σ)
  EXPECT_LT(chi2, 3.0 * 1.5);
  EXPECT_NEAR(sigma_ratio, 1.0, 0.1);
}

TEST(Refinement, QualityFlagsRangeAndResidualProblems) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(12);
  const Dipole d{Vec3::Zero(), Vec3(4e6, 0, 0)};
  const auto w = track(g, d, Vec3(-8, 30, 20), Vec3(0.8, 0, 0), 20, 0.5, rng, Quat::Identity());
  const auto cf = closedFormEstimate(w.back(), g, kEarth);
  ASSERT_TRUE(cf) << cf.reason();
  RefinementOptions opt;
  opt.noise_nT = 0.05;  // the data carry 0.5 nT: residual 10× the configured noise
  opt.max_range_m = 20.0;
  const auto est = refineDipole(w, g, cf->dipole, kEarth, opt);
  ASSERT_TRUE(est) << est.reason();
  EXPECT_TRUE(est->quality.converged);
  EXPECT_FALSE(est->quality.in_range);
  EXPECT_FALSE(est->quality.residual_consistent);
  EXPECT_FALSE(est->quality.usable());
  EXPECT_EQ(est->quality.describe(), "out of range; residual above noise");
}

TEST(Refinement, RefusesWhatCannotBePosed) {
  const Tetrahedron g = test::rightAngle();
  EXPECT_FALSE(refineDipole({}, g, Dipole{}, kEarth));
  std::mt19937_64 rng(1);
  auto w = track(g, Dipole{Vec3::Zero(), Vec3(4e6, 0, 0)}, Vec3(0, 30, 20), Vec3(1, 0, 0), 3,
                 0.0, rng, Quat::Identity());
  w[1].fields_body[2].x() = std::nan("");
  const auto est = refineDipole(w, g, Dipole{Vec3::Zero(), Vec3(4e6, 0, 0)}, kEarth);
  ASSERT_FALSE(est);
  EXPECT_NE(est.reason().find("non-finite"), std::string::npos) << est.reason();
}

}  // namespace
}  // namespace magtensor
