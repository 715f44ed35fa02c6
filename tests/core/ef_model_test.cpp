#include <gtest/gtest.h>

#include <random>

#include "magtensor/core/dipole.hpp"
#include "magtensor/core/ef_model.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/core/sensor_error.hpp"

namespace magtensor {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Sensor errors of §8 Table 1 (a right-angle tetrahedron, L = 1 m).
std::array<SensorErrors, 4> paperErrors() {
  std::array<SensorErrors, 4> e;
  e[0] = {Vec3(0.174, -0.280, 0.542) * kDeg, Vec3(0.001, -0.011, 0.010), Vec3(0.081, -0.268, 0.478),
          Vec3(0.081, 0.268, -0.478) * kDeg};
  e[1] = {Vec3(-0.234, 0.382, 0.232) * kDeg, Vec3(-0.013, 0.001, 0.009), Vec3(-0.356, 0.129, 0.357),
          Vec3(0.159, -0.684, -0.456) * kDeg};
  e[2] = {Vec3(0.294, -0.186, -0.732) * kDeg, Vec3(0.010, -0.013, -0.008), Vec3(0.278, -0.482, -0.314),
          Vec3(-0.239, -0.474, 0.116) * kDeg};
  e[3] = {Vec3(0.114, 0.375, 0.382) * kDeg, Vec3(-0.012, -0.010, 0.006), Vec3(0.463, 0.265, 0.105),
          Vec3(-0.126, 0.364, 0.260) * kDeg};
  return e;
}

struct Instrument {
  Tetrahedron geometry{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}};
  std::array<SensorResponse, 4> response;
  EfParameters ef;
  Instrument() {
    const auto errors = paperErrors();
    std::array<Mat3, 4> K;
    SensorVectors C;
    for (int i = 0; i < 4; ++i) {
      response[i] = SensorResponse::fromErrors(errors[i]);
      K[i] = errorMatrixK(errors[i]);
      C[i] = errorOffsetC(errors[i]);
    }
    ef = efFromSensorErrors(K, C, geometry.edgesInverse());
  }
  SensorVectors read(const SensorVectors& fields) const {
    SensorVectors out;
    for (int i = 0; i < 4; ++i) out[i] = response[i].measure(fields[i]);
    return out;
  }
};

TEST(EfModel, VectorLayoutRoundTripsAndMatchesTheDocumentedIndices) {
  EfVector theta;
  for (int i = 0; i < kEfParameterCount; ++i) theta[i] = i + 1.0;
  const EfParameters p = EfParameters::fromVector(theta);
  EXPECT_EQ(p.toVector(), theta);
  EXPECT_EQ(p.E(1, 3 * 2 + 0), theta[efIndexE(1, 2, 0)]);
  EXPECT_EQ(p.F(2, 1), theta[efIndexF(2, 1)]);
  EXPECT_EQ(efParameterName(efIndexE(0, 0, 0)), "E(1,1)");
  EXPECT_EQ(efParameterName(efIndexF(2, 2)), "F(3,3)");
}

TEST(EfModel, ErrorEntryRowsReproduceModelError) {
  const EfParameters p = EfParameters::fromVector(EfVector::Random());
  const Vec3 b1(20000, 1000, 45000);
  const Mat3 D = modelError(p, b1);
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(errorEntryRow(j, k, b1).dot(p.toVector()), D(j, k), 1e-9 * D.norm());
  EXPECT_TRUE(compensateEf(D, b1, p).isZero(1e-9));
}

// In a uniform field (G = 0, ΔB_i = 0) the neglected term of §4 vanishes, so the model is exact:
// G' = E·B1m + F at any attitude.
TEST(EfModel, ExactInAUniformField) {
  const Instrument inst;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 3e4);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 b(n(rng), n(rng), n(rng));
    const SensorVectors raw = inst.read({b, b, b, b});
    const Mat3 g_measured = inst.geometry.gradient(raw);
    const Mat3 D = modelError(inst.ef, raw[0]);
    EXPECT_LE((g_measured - D).norm(), 1e-9 * D.norm()) << "trial " << trial;
  }
}

// Near a dipole the full forward model differs from the linear model by exactly the neglected
// term [K_(j+1) ΔB_(j+1)] A⁻¹ of §4, and that term is a small fraction of G (§4: ~2 %).
TEST(EfModel, FullModelDiffersOnlyByTheNeglectedTermNearADipole) {
  const Instrument inst;
  const auto errors = paperErrors();
  const Dipole target{Vec3::Zero(), Vec3(4e6, 0, 0)};
  const Vec3 earth(20000, 1000, 45000);
  double worst_fraction = 0.0;
  for (double x = -100.0; x <= 100.0; x += 5.0) {
    SensorVectors fields;
    for (int i = 0; i < 4; ++i)
      fields[i] = earth + dipoleField(target, Vec3(x, 30, 20) + inst.geometry.positions()[i]);
    const SensorVectors raw = inst.read(fields);
    const Mat3 g_ideal = inst.geometry.gradient(fields);
    const Mat3 error = inst.geometry.gradient(raw) - g_ideal;
    Mat3 neglected;
    for (int j = 0; j < 3; ++j) neglected.col(j) = errorMatrixK(errors[j + 1]) * (fields[j + 1] - fields[0]);
    neglected = neglected * inst.geometry.edgesInverse();
    EXPECT_LE((error - modelError(inst.ef, raw[0]) - neglected).norm(), 1e-9 * error.norm())
        << "x = " << x;
    worst_fraction = std::max(worst_fraction, neglected.norm() / g_ideal.norm());
  }
  EXPECT_GT(worst_fraction, 0.0);
  EXPECT_LT(worst_fraction, 0.04) << "neglected term larger than §4 predicts";
  RecordProperty("neglected_term_max_fraction_of_G", std::to_string(worst_fraction));
}

}  // namespace
}  // namespace magtensor
