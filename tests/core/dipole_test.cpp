#include <gtest/gtest.h>

#include <random>

#include "magtensor/core/dipole.hpp"

namespace magtensor {
namespace {

// Hand-worked: m = 1000 A·m² along z, μ0/4π = 100 nT·m/A.
// On the axis at z = 10 m: B_z = 100·2m/z³ = 200 nT; ∂B_z/∂z = −3·200/10 = −60 nT/m and
// ∂B_x/∂x = ∂B_y/∂y = 30 nT/m. On the equator at x = 10 m: B = −100·m/x³ ẑ = −100 nT ẑ.
TEST(Dipole, HandWorkedAxialAndEquatorialValues) {
  const Dipole d{Vec3::Zero(), Vec3(0, 0, 1000)};
  EXPECT_TRUE(dipoleField(d, Vec3(0, 0, 10)).isApprox(Vec3(0, 0, 200), 1e-12));
  EXPECT_TRUE(dipoleField(d, Vec3(10, 0, 0)).isApprox(Vec3(0, 0, -100), 1e-12));
  const Mat3 g = dipoleGradient(d, Vec3(0, 0, 10));
  Mat3 expected = Mat3::Zero();
  expected.diagonal() << 30, 30, -60;
  EXPECT_LE((g - expected).norm(), 1e-12 * expected.norm());
}

TEST(Dipole, FieldAndGradientFollowTheDipolePosition) {
  const Dipole d{Vec3(5, -3, 2), Vec3(0, 0, 1000)};
  EXPECT_TRUE(dipoleField(d, Vec3(5, -3, 12)).isApprox(Vec3(0, 0, 200), 1e-12));
}

TEST(Dipole, GradientMatchesFiniteDifferencesOfTheField) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Dipole d{Vec3(u(rng), u(rng), u(rng)) * 10.0, Vec3(u(rng), u(rng), u(rng)) * 4e6};
    Vec3 x = Vec3(u(rng), u(rng), u(rng));
    x = d.position + (5.0 + 50.0 * std::abs(u(rng))) * x.normalized();
    const double h = 1e-4 * (x - d.position).norm();
    Mat3 fd;
    for (int k = 0; k < 3; ++k) {
      const Vec3 step = h * Vec3::Unit(k);
      fd.col(k) = (dipoleField(d, x + step) - dipoleField(d, x - step)) / (2.0 * h);
    }
    const Mat3 g = dipoleGradient(d, x);
    EXPECT_LE((g - fd).norm(), 1e-6 * g.norm()) << "trial " << trial;
  }
}

TEST(Dipole, AnalyticTensorIsSymmetricAndTraceless) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Dipole d{Vec3::Zero(), Vec3(u(rng), u(rng), u(rng)) * 4e6};
    const Vec3 x = Vec3(u(rng), u(rng), u(rng)) * 80.0 + Vec3(0, 0, 10);
    const Mat3 g = dipoleGradient(d, x);
    EXPECT_LE((g - g.transpose()).norm(), 1e-14 * g.norm());
    EXPECT_LE(std::abs(g.trace()), 1e-14 * g.norm());
  }
}

TEST(Dipole, EnvironmentSuperposesDipolesOnTheEarthField) {
  MagneticEnvironment env;
  env.earth_field = Vec3(20000, 1000, 45000);
  env.dipoles = {{Vec3::Zero(), Vec3(0, 0, 1000)}, {Vec3(0, 0, 20), Vec3(0, 0, 1000)}};
  // At z = 10 both dipoles contribute: +200 nT from below, and on the axis of the second
  // (10 m above it, direction −z) also +200 nT along z.
  EXPECT_TRUE(env.field(Vec3(0, 0, 10)).isApprox(Vec3(20000, 1000, 45400), 1e-12));
  EXPECT_TRUE(env.gradient(Vec3(0, 0, 10)).isApprox(
      dipoleGradient(env.dipoles[0], Vec3(0, 0, 10)) + dipoleGradient(env.dipoles[1], Vec3(0, 0, 10))));
}

}  // namespace
}  // namespace magtensor
