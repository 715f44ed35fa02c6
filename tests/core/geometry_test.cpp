#include <gtest/gtest.h>

#include <random>

#include "magtensor/core/geometry.hpp"

namespace magtensor {
namespace {

Vec3 randomVec(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}

// §2: for a linear field B(x) = B0 + G x the difference algorithm is exact for any solid
// tetrahedron (G need not be symmetric here: the algebra does not use it).
TEST(Geometry, DifferenceAlgorithmExactOnLinearFieldsForRandomTetrahedra) {
  std::mt19937_64 rng(7);
  int tested = 0;
  while (tested < 200) {
    SensorVectors r;
    for (auto& p : r) p = randomVec(rng, 2.0);
    std::unique_ptr<Tetrahedron> t;
    try {
      t = std::make_unique<Tetrahedron>(r);
    } catch (const GeometryError&) {
      continue;  // a random draw can be nearly flat; those are covered below
    }
    const Mat3 G = Mat3::Random() * 500.0;
    const Vec3 B0 = randomVec(rng, 5e4);
    SensorVectors b;
    for (int i = 0; i < 4; ++i) b[i] = B0 + G * r[i];
    const Mat3 estimate = t->gradient(b);
    EXPECT_LE((estimate - G).norm(), 1e-9 * G.norm()) << "tetrahedron " << tested;
    ++tested;
  }
}

TEST(Geometry, RightAngleTetrahedronHasEdgeMatrixLTimesIdentity) {
  const double L = 1.0;
  Tetrahedron t({Vec3(0, 0, 0), Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(0, 0, L)});
  EXPECT_TRUE(t.edges().isApprox(L * Mat3::Identity()));
  EXPECT_TRUE(t.centroid().isApprox(Vec3(0.25, 0.25, 0.25)));
}

void expectRefused(const SensorVectors& r, const std::vector<std::string>& fragments) {
  try {
    Tetrahedron t(r);
    FAIL() << "geometry was accepted";
  } catch (const GeometryError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what() << " lacks " << f;
  }
}

TEST(Geometry, RefusesRepeatedPointNamingTheSensors) {
  expectRefused({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)},
                {"sensors 2, 3", "same position"});
}

TEST(Geometry, RefusesCollinearTripleNamingTheSensors) {
  expectRefused({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(2, 0, 0)},
                {"sensors 1, 2, 4", "collinear"});
}

TEST(Geometry, RefusesCoplanarSensors) {
  expectRefused({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)},
                {"sensors 1, 2, 3, 4", "coplanar"});
}

TEST(Geometry, RefusesNonFinitePosition) {
  expectRefused({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, NAN, 0), Vec3(0, 0, 1)},
                {"sensor 3", "not finite"});
}

}  // namespace
}  // namespace magtensor
