#include <gtest/gtest.h>

#include "magtensor/core/sensor_error.hpp"

namespace magtensor {
namespace {

// One test per parameter of §3: set one, check exactly which entries of K (and C) it moves.
constexpr double kAngle = 0.01;

Mat3 withEntries(std::initializer_list<std::tuple<int, int, double>> entries) {
  Mat3 m = Mat3::Zero();
  for (const auto& [r, c, v] : entries) m(r, c) = v;
  return m;
}

TEST(SensorErrorK, PsiIsAddedToK23) {
  SensorErrors e;
  e.nonorthogonality = Vec3(kAngle, 0, 0);
  EXPECT_EQ(errorMatrixK(e), withEntries({{1, 2, kAngle}}));
}
TEST(SensorErrorK, ThetaIsAddedToK13) {
  SensorErrors e;
  e.nonorthogonality = Vec3(0, kAngle, 0);
  EXPECT_EQ(errorMatrixK(e), withEntries({{0, 2, kAngle}}));
}
TEST(SensorErrorK, PhiIsAddedToK12) {
  SensorErrors e;
  e.nonorthogonality = Vec3(0, 0, kAngle);
  EXPECT_EQ(errorMatrixK(e), withEntries({{0, 1, kAngle}}));
}
TEST(SensorErrorK, AlphaEntersK12PlusAndK21Minus) {
  SensorErrors e;
  e.misalignment = Vec3(kAngle, 0, 0);
  EXPECT_EQ(errorMatrixK(e), withEntries({{0, 1, kAngle}, {1, 0, -kAngle}}));
}
TEST(SensorErrorK, BetaEntersK23PlusAndK32Minus) {
  SensorErrors e;
  e.misalignment = Vec3(0, kAngle, 0);
  EXPECT_EQ(errorMatrixK(e), withEntries({{1, 2, kAngle}, {2, 1, -kAngle}}));
}
TEST(SensorErrorK, GammaEntersK13MinusAndK31Plus) {
  SensorErrors e;
  e.misalignment = Vec3(0, 0, kAngle);
  EXPECT_EQ(errorMatrixK(e), withEntries({{0, 2, -kAngle}, {2, 0, kAngle}}));
}
TEST(SensorErrorK, ScaleFactorsAreTheDiagonal) {
  SensorErrors e;
  e.scale = Vec3(0.01, -0.02, 0.03);
  EXPECT_EQ(errorMatrixK(e), withEntries({{0, 0, 0.01}, {1, 1, -0.02}, {2, 2, 0.03}}));
}

TEST(SensorErrorC, OffsetsPassThroughTheMisalignmentMatrixWithMinusGamma) {
  SensorErrors e;
  e.offset = Vec3(1.0, 2.0, 3.0);
  e.misalignment = Vec3(0.1, 0.2, 0.3);  // α, β, γ
  // C = [[1, α, −γ], [−α, 1, β], [γ, −β, 1]] · (C_x, C_y, C_z)
  const Vec3 expected(1.0 + 0.1 * 2.0 - 0.3 * 3.0, -0.1 * 1.0 + 2.0 + 0.2 * 3.0,
                      0.3 * 1.0 - 0.2 * 2.0 + 3.0);
  EXPECT_TRUE(errorOffsetC(e).isApprox(expected, 1e-15));
}

TEST(SensorResponse, CorrectionInvertsTheResponse) {
  SensorErrors e;
  e.nonorthogonality = Vec3(0.003, -0.005, 0.009);
  e.scale = Vec3(0.001, -0.011, 0.010);
  e.offset = Vec3(0.081, -0.268, 0.478);
  e.misalignment = Vec3(0.0014, 0.0047, -0.0083);
  const SensorResponse r = SensorResponse::fromErrors(e);
  const Vec3 b(20000, 1000, 45000);
  EXPECT_TRUE(SensorCorrection::inverseOf(r).apply(r.measure(b)).isApprox(b, 1e-14));
}

}  // namespace
}  // namespace magtensor
