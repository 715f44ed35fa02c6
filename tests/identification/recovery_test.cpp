// Each method recovers known parameters on noise-free data where its model is exact (issue 3).
#include <gtest/gtest.h>

#include <cmath>

#include "magtensor/identification/bounded_least_squares.hpp"
#include "magtensor/identification/bounds.hpp"
#include "magtensor/identification/identify.hpp"
#include "magtensor/identification/linear_problem.hpp"
#include "magtensor/identification/sensor_level.hpp"
#include "test_support.hpp"

namespace magtensor::test {
namespace {

constexpr double kTol = 1e-6;

// A tetrahedron that is not right-angled, to show nothing depends on that geometry.
SensorVectors skewTetrahedron() {
  return {Vec3(0.1, -0.05, 0.0), Vec3(0.9, 0.1, 0.05), Vec3(0.2, 0.7, -0.1), Vec3(0.3, 0.25, 0.8)};
}

class UniformFieldRecovery : public ::testing::TestWithParam<int> {};

// In a uniform field B'_i1 = k_i1 (B'_1 − C_1) + C_i1 exactly, so G' = D exactly (§4, §6).
TEST_P(UniformFieldRecovery, RecoversEAndFExactly) {
  Random rng(100 + GetParam());
  const Array array(GetParam() == 0 ? rightAngle(1.0) : skewTetrahedron(), rng, paperRanges());
  const IdentificationInput in = manoeuvreInput(array, rng, 60);
  const Calibration cal = identify("uniform-field", in);
  const EfParameters truth = array.trueEf();
  EXPECT_EQ(cal.kind, CalibrationKind::Linearised);
  EXPECT_EQ(cal.rank, 36);
  EXPECT_EQ(cal.parameter_count, 36);
  EXPECT_TRUE(cal.undetermined.empty());
  EXPECT_LT(relativeError(cal.ef.E, truth.E), kTol);
  EXPECT_LT(relativeError(cal.ef.F, truth.F), kTol);
  EXPECT_EQ(cal.samples_used, 60u);
  EXPECT_EQ(cal.method, "uniform-field");
}
INSTANTIATE_TEST_SUITE_P(Geometries, UniformFieldRecovery, ::testing::Values(0, 1));

// Window samples that follow the E/F model exactly (G symmetric traceless + D(B'_1)).
std::vector<SensorVectors> modelWindow(const Tetrahedron& geometry, const EfParameters& ef, Random& rng,
                                       std::size_t n, bool planar) {
  std::vector<SensorVectors> w;
  for (std::size_t s = 0; s < n; ++s) {
    Vec3 anomaly(rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4));
    if (planar) anomaly[2] = 0.3 * anomaly[0] - 0.2 * anomaly[1];  // B'_1 in an affine plane
    w.push_back(efModelSample(geometry, ef, kEarth + anomaly, randomSymmetricTraceless(rng, 1000.0)));
  }
  return w;
}

TEST(JointRecovery, RecoversEAndFExactlyOnModelData) {
  Random rng(7);
  const Array array(rightAngle(1.0), rng, paperRanges());
  IdentificationInput in = manoeuvreInput(array, rng, 40);
  in.target_window = modelWindow(array.geometry, array.trueEf(), rng, 50, false);
  const Calibration cal = identify("joint", in);
  EXPECT_EQ(cal.rank, 36);
  EXPECT_LT(relativeError(cal.ef.E, array.trueEf().E), kTol);
  EXPECT_LT(relativeError(cal.ef.F, array.trueEf().F), kTol);
  EXPECT_EQ(cal.samples_used, 90u);
}

// Ψ is exact on model data, so seed-constraints recovers exactly the determined combinations:
// with B'_1 varying in 3-D its result is the true θ projected onto them (minimum norm), and
// nothing along the others. With B'_1 in a plane (rank 12) the minimum-norm completion of the
// true values leaves the box here, so a bound binds; the undetermined combinations still stay
// exactly zero and the result stays in the box.
TEST(SeedConstraintsRecovery, RecoversTheDeterminedCombinations) {
  for (const bool planar : {false, true}) {
    Random rng(planar ? 11 : 12);
    const Array array(rightAngle(1.0), rng, paperRanges());
    IdentificationInput in{array.geometry, {}, {}, {}, kEarth, paperRanges(), 0.0, {}};
    in.target_window = modelWindow(array.geometry, array.trueEf(), rng, 50, planar);
    const Calibration cal = identify("seed-constraints", in);
    const LinearProblem rows = seedConstraintRows(array.geometry, in.target_window);
    const RankAnalysis analysis = analyseRank(rows);
    EXPECT_EQ(cal.rank, planar ? 12 : 16) << (planar ? "planar" : "3-D") << " B'_1";
    EXPECT_EQ(cal.undetermined.size(), static_cast<std::size_t>(36 - cal.rank));
    const EfVector theta = cal.ef.toVector();
    const EfVector expected = analysis.projectDetermined(array.trueEf().toVector());
    const EfBounds b = efBounds(paperRanges(), array.geometry);
    const bool inside = (expected.array() > b.lo.array()).all() && (expected.array() < b.hi.array()).all();
    EXPECT_EQ(inside, !planar);
    if (inside) EXPECT_LT((theta - expected).norm() / expected.norm(), kTol);
    else EXPECT_EQ(cal.solver_status.find(" 0 bounds active"), std::string::npos) << cal.solver_status;
    const Eigen::ArrayXd slack = 1e-9 * (b.hi - b.lo).array();  // rounding at an active bound
    EXPECT_TRUE((theta.array() >= b.lo.array() - slack).all() && (theta.array() <= b.hi.array() + slack).all());
    EXPECT_LT(rows.residualRms(theta), 0.5 * rows.residualRms(EfVector::Zero()));
    // Undetermined combinations are zero in the result, not fitted.
    const EfVector x = theta.cwiseQuotient(analysis.column_scale);
    for (int c = 0; c < analysis.undetermined.cols(); ++c) {
      const Eigen::VectorXd n = analysis.undetermined.col(c).cwiseQuotient(analysis.column_scale).normalized();
      EXPECT_LT(std::abs(n.dot(x)), 1e-9 * x.norm());
    }
    EXPECT_NE(cal.pinning.find("minimum norm"), std::string::npos);
  }
}

// Bounds that are too tight for the truth: the result lies in the box and satisfies the KKT
// conditions of the bounded problem (full rank, so θ itself is the variable): zero gradient of Ψ
// on free parameters, gradient pointing out of the box on those at a bound.
TEST(BoundedSolution, SatisfiesKktWhenBoundsBind) {
  Random rng(61);
  const Array array(rightAngle(1.0), rng, paperRanges());
  IdentificationInput in = manoeuvreInput(array, rng, 60);
  ErrorRanges tight = paperRanges();
  tight.scale *= 0.2;
  tight.nonorthogonality *= 0.2;
  tight.misalignment *= 0.2;
  tight.offset *= 0.2;
  in.ranges = tight;
  const Calibration cal = identify("uniform-field", in);
  const EfBounds b = efBounds(tight, array.geometry);
  const LinearProblem rows = uniformFieldRows(array.geometry, in.manoeuvre);
  const EfVector theta = cal.ef.toVector();
  const EfVector grad = 2.0 * rows.J.transpose() * (rows.J * theta - rows.y);
  int at_bound = 0;
  for (int i = 0; i < kEfParameterCount; ++i) {
    const double w = b.hi[i] - b.lo[i];
    const double scale = rows.J.col(i).norm() * rows.y.norm();  // gradient scale of parameter i
    ASSERT_GE(theta[i], b.lo[i] - 1e-9 * w) << efParameterName(i);
    ASSERT_LE(theta[i], b.hi[i] + 1e-9 * w) << efParameterName(i);
    if (theta[i] - b.lo[i] < 1e-7 * w) {
      ++at_bound;
      EXPECT_GT(grad[i], -1e-9 * scale) << efParameterName(i) << " at its lower bound";
    } else if (b.hi[i] - theta[i] < 1e-7 * w) {
      ++at_bound;
      EXPECT_LT(grad[i], 1e-9 * scale) << efParameterName(i) << " at its upper bound";
    } else {
      EXPECT_LT(std::abs(grad[i]), 1e-9 * scale) << efParameterName(i) << " free";
    }
  }
  EXPECT_GT(at_bound, 0);
  EXPECT_EQ(cal.solver_status.find(" 0 bounds active"), std::string::npos) << cal.solver_status;
}

// The bounds derived from the error ranges contain the true E/F of arrays within those ranges.
TEST(Bounds, ContainTheTrueParametersOfRandomArrays) {
  Random rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const SensorVectors pos = trial % 2 ? rightAngle(rng.uniform(0.3, 2.0)) : skewTetrahedron();
    const Array array(pos, rng, paperRanges());
    const EfBounds b = efBounds(paperRanges(), array.geometry);
    const EfVector theta = array.trueEf().toVector();
    for (int i = 0; i < kEfParameterCount; ++i) {
      ASSERT_LE(theta[i], b.hi[i]) << efParameterName(i) << " trial " << trial;
      ASSERT_GE(theta[i], b.lo[i]) << efParameterName(i) << " trial " << trial;
    }
  }
}

TEST(SensorLevelRecovery, RecoversEverySensorsCorrection) {
  Random rng(21);
  const Array array(rightAngle(1.0), rng, paperRanges());
  const IdentificationInput in = manoeuvreInput(array, rng, 80);
  const Calibration cal = identify("sensor-level", in);
  EXPECT_EQ(cal.kind, CalibrationKind::SensorLevel);
  EXPECT_EQ(cal.rank, 48);
  EXPECT_EQ(cal.parameter_count, 48);
  for (int i = 0; i < kSensorCount; ++i) {
    const SensorCorrection truth = SensorCorrection::inverseOf(array.response[i]);
    EXPECT_LT(relativeError(cal.sensors[i].M, truth.M), kTol) << "sensor " << i + 1;
    EXPECT_LT(relativeError(cal.sensors[i].offset, truth.offset), kTol) << "sensor " << i + 1;
  }
  EXPECT_LT(cal.residual_rms, 1e-6);
}

// Without the Earth-field vector: scalar calibration and alignment still make the four sensors
// agree (one common scale and rotation remain), so the gradient is still free of sensor errors
// up to that common factor.
TEST(SensorLevelRecovery, WithoutEarthFieldAlignsTheSensorsAndSaysWhatIsMissing) {
  Random rng(22);
  const Array array(skewTetrahedron(), rng, paperRanges());
  IdentificationInput in = manoeuvreInput(array, rng, 80);
  in.earth_field_world.reset();
  const Calibration cal = identify("sensor-level", in);
  EXPECT_EQ(cal.rank, 45);
  ASSERT_EQ(cal.undetermined.size(), 3u);
  EXPECT_NE(cal.pinning.find("no Earth-field vector"), std::string::npos) << cal.pinning;
  const Mat3 common = cal.sensors[0].M * array.response[0].M;  // scale·rotation left over
  for (int i = 0; i < kSensorCount; ++i) {
    EXPECT_LT(relativeError(cal.sensors[i].M * array.response[i].M, common), kTol) << "sensor " << i + 1;
    EXPECT_LT(relativeError(cal.sensors[i].offset, array.response[i].c), kTol) << "sensor " << i + 1;
  }
}

// The Ipopt stage on its own: from a perturbed start it converges to the exact ellipsoid.
TEST(ScalarCalibration, ConvergesFromAPerturbedStart) {
  Random rng(23);
  const Array array(rightAngle(1.0), rng, paperRanges());
  std::vector<Vec3> readings;
  for (const Quat& q : randomAttitudes(rng, 60, 30 * kDeg)) readings.push_back(array.response[1].measure(q.conjugate() * kEarth));
  Mat3 Q, T;
  rotationTriangular(array.response[1].M.inverse(), Q, T);
  Mat3 T0 = T;
  T0(0, 1) += 0.01;
  T0(1, 1) *= 1.02;
  T0(2, 2) *= 0.98;
  const ScalarFit fit = scalarCalibration(readings, kEarth.norm(), T0, Vec3::Zero());
  EXPECT_GT(fit.iterations, 1);
  EXPECT_EQ(fit.rank, 9);
  EXPECT_LT(relativeError(fit.T, T), kTol);
  EXPECT_LT(relativeError(fit.offset, array.response[1].c), kTol);
}

TEST(ReferenceMagnetometerRecovery, MapsSensors2To4OntoSensor1) {
  Random rng(31);
  const Array array(rightAngle(1.0), rng, paperRanges());
  const IdentificationInput in = manoeuvreInput(array, rng, 30);
  const Calibration cal = identify("reference-magnetometer", in);
  EXPECT_EQ(cal.kind, CalibrationKind::SensorLevel);
  EXPECT_EQ(cal.rank, 36);
  EXPECT_TRUE(cal.sensors[0].M.isIdentity(0.0));
  EXPECT_TRUE(cal.sensors[0].offset.isZero(0.0));
  const Mat3& M1 = array.response[0].M;
  for (int i = 1; i < kSensorCount; ++i) {
    const Mat3 P = M1 * array.response[i].M.inverse();  // B'_1 = P B'_i + q
    const Vec3 q = array.response[0].c - P * array.response[i].c;
    EXPECT_LT(relativeError(cal.sensors[i].M, P), kTol) << "sensor " << i + 1;
    EXPECT_LT(relativeError(cal.sensors[i].offset, -P.inverse() * q), kTol) << "sensor " << i + 1;
  }
}

TEST(Registry, ListsTheMethodsAndStampsTheResult) {
  const std::vector<std::string> expected = {"seed-constraints", "uniform-field", "joint",
                                             "sensor-level", "reference-magnetometer", "ga",
                                             "sensor-level-eddy"};
  EXPECT_EQ(identificationMethods(), expected);
  Random rng(41);
  const Array array(rightAngle(1.0), rng, paperRanges());
  IdentificationInput in = manoeuvreInput(array, rng, 30);
  in.target_window = modelWindow(array.geometry, array.trueEf(), rng, 20, false);
  for (const auto& m : expected) {
    if (m == "sensor-level-eddy") {  // needs a continuous manoeuvre (vehicle_test.cpp covers it)
      EXPECT_THROW(identify(m, in), IdentificationError);
      continue;
    }
    const Calibration cal = identify(m, in);
    EXPECT_EQ(cal.method, m);
    EXPECT_EQ(cal.version, 0u);
    EXPECT_TRUE(std::isfinite(cal.wall_ms) && cal.wall_ms >= 0.0) << cal.wall_ms;  // no timing asserted
    EXPECT_FALSE(cal.solver_status.empty());
    EXPECT_EQ(static_cast<int>(cal.undetermined.size()), cal.parameter_count - cal.rank) << m;
  }
}

}  // namespace
}  // namespace magtensor::test
