// The calibration check (core checkCalibration) and the message intake every component uses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "magtensor/core/calibration_check.hpp"
#include "magtensor/dds/calibration_intake.hpp"
#include "magtensor/identification/calibration_limits.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

constexpr std::int64_t kNow = 1'800'000'000'000;  // Unix ms

Calibration linearised() {
  Calibration c;
  c.method = "uniform-field";
  c.kind = CalibrationKind::Linearised;
  for (int i = 0; i < 27; ++i) c.ef.E(i / 9, i % 9) = 1e-4 * std::sin(1.0 + i);
  for (int i = 0; i < 9; ++i) c.ef.F(i / 3, i % 3) = 0.3 * std::cos(2.0 + i);
  c.version = calibrationVersion(kNow - 5000, 1);
  return c;
}

Calibration sensorLevel() {
  Calibration c = linearised();
  c.kind = CalibrationKind::SensorLevel;
  c.method = "sensor-level";
  for (auto& s : c.sensors) {
    s.M = Mat3::Identity() + 0.01 * Mat3::Ones();
    s.offset = Vec3(10, -20, 5);
  }
  return c;
}

std::string reasonOf(const Calibration& c, const CalibrationLimits& L = {}, const std::string& id = "identification") {
  auto p = checkCalibration(c, id, L, kNow);
  return p ? p->reason : "";
}

TEST(CalibrationCheck, AcceptsPlausibleCalibrations) {
  EXPECT_EQ(reasonOf(linearised()), "");
  EXPECT_EQ(reasonOf(sensorLevel()), "");
}

TEST(CalibrationCheck, RefusesTheAttacksOfIssue10) {
  Calibration huge = linearised();
  huge.ef.E(1, 4) = 1e300;  // gave Ĝ = −6.7e304 flagged valid
  auto p = checkCalibration(huge, "identification", {}, kNow);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->reason, "calibration_out_of_bounds");
  EXPECT_NE(p->message.find("E(2,5)"), std::string::npos) << p->message;

  Calibration zero_m = sensorLevel();
  zero_m.sensors[2].M.setZero();  // gave Ĝ = 0
  p = checkCalibration(zero_m, "identification", {}, kNow);
  ASSERT_TRUE(p);
  EXPECT_NE(p->message.find("sensor 3"), std::string::npos) << p->message;

  Calibration none = linearised();
  none.kind = CalibrationKind::None;
  EXPECT_EQ(reasonOf(none), "calibration_kind");

  Calibration locker = linearised();
  locker.version = std::numeric_limits<std::uint64_t>::max();  // locked out every later one
  EXPECT_EQ(reasonOf(locker), "calibration_version");
  locker.version = calibrationVersion(kNow + 61000, 0);  // a minute ahead: beyond the skew limit
  EXPECT_EQ(reasonOf(locker), "calibration_version");
  locker.version = calibrationVersion(kNow + 1000, 0);  // a second ahead: clock skew, fine
  EXPECT_EQ(reasonOf(locker), "");
  locker.version = 0;
  EXPECT_EQ(reasonOf(locker), "calibration_version");
}

TEST(CalibrationCheck, RefusesNonFiniteAndUnnamed) {
  Calibration c = linearised();
  c.ef.F(2, 0) = std::nan("");
  EXPECT_EQ(reasonOf(c), "calibration_not_finite");
  c = sensorLevel();
  c.sensors[1].offset.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(reasonOf(c), "calibration_not_finite");
  c = linearised();
  c.residual_rms = std::nan("");
  EXPECT_EQ(reasonOf(c), "calibration_out_of_bounds");
  c = linearised();
  c.method = "";
  EXPECT_EQ(reasonOf(c), "calibration_unnamed");
  c.method = std::string("bad\nname");
  EXPECT_EQ(reasonOf(c), "calibration_unnamed");
  EXPECT_EQ(reasonOf(linearised(), {}, ""), "calibration_unnamed");
  EXPECT_EQ(reasonOf(linearised(), {}, std::string(65, 'x')), "calibration_unnamed");
}

TEST(CalibrationCheck, SensorMatricesMustBeWellConditionedWithPositiveDeterminant) {
  CalibrationLimits wide;
  wide.m_deviation_max = 10;  // so the determinant and conditioning rules are what refuses
  Calibration c = sensorLevel();
  c.sensors[0].M = Mat3(Eigen::Vector3d(1, 1, -1).asDiagonal());  // a reflection
  auto p = checkCalibration(c, "id", wide, kNow);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->reason, "calibration_ill_conditioned");
  EXPECT_NE(p->message.find("det M"), std::string::npos);
  c.sensors[0].M = Mat3(Eigen::Vector3d(1, 1, 1e-3).asDiagonal());  // det > 0, cond 1000
  p = checkCalibration(c, "id", wide, kNow);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->reason, "calibration_ill_conditioned");
  EXPECT_NE(p->message.find("condition number"), std::string::npos);
}

TEST(CalibrationCheck, BoundsFromErrorRanges) {
  const Scenario sc = loadScenarioFile(std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/paper.xml");
  const CalibrationLimits L = calibrationLimitsFor(sc.error_ranges, Tetrahedron(sc.nominalPositions()), 3.0);
  EXPECT_LT(L.e_max, CalibrationLimits{}.e_max);
  EXPECT_LT(L.m_deviation_max, 0.5);
  EXPECT_GE(L.offset_max, 3.0 * sc.error_ranges.offset);
  Calibration c = linearised();
  c.ef.F(0, 0) = 1.01 * L.f_max;
  EXPECT_EQ(reasonOf(c, L), "calibration_out_of_bounds");
  c = sensorLevel();
  c.sensors[3].offset.z() = -1.01 * L.offset_max;
  EXPECT_EQ(reasonOf(c, L), "calibration_out_of_bounds");
}

// §10 eddy terms (issue 13): one more rule in the same check, for every consumer.
Calibration withEddy() {
  Calibration c = sensorLevel();
  c.method = "sensor-level-eddy";
  c.eddy_sample_period_s = 0.1;
  for (int i = 0; i < kSensorCount; ++i)
    for (int k = 0; k < 9; ++k) c.eddy[i](k / 3, k % 3) = 5e-4 * std::sin(1.0 + i + 0.7 * k);  // s, as vehicle.xml
  return c;
}

std::string messageOf(const Calibration& c, const CalibrationLimits& L = {}) {
  auto p = checkCalibration(c, "identification", L, kNow);
  return p ? p->message : "";
}

TEST(CalibrationCheck, EddyTermsAreFiniteOnlyOnSensorLevelWithAPlausiblePeriod) {
  EXPECT_EQ(reasonOf(withEddy()), "");
  Calibration c = withEddy();
  c.eddy[2](1, 0) = std::nan("");
  EXPECT_EQ(reasonOf(c), "calibration_not_finite");
  EXPECT_NE(messageOf(c).find("sensor 3 eddy(2,1)"), std::string::npos) << messageOf(c);
  c = withEddy();
  c.eddy_sample_period_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(reasonOf(c), "calibration_not_finite");
  c.eddy_sample_period_s = std::nan("");
  EXPECT_EQ(reasonOf(c), "calibration_not_finite");
  c.eddy_sample_period_s = -0.1;
  EXPECT_EQ(reasonOf(c), "calibration_bad_eddy");
  EXPECT_NE(messageOf(c).find("negative"), std::string::npos);
  c.eddy_sample_period_s = 0.0;  // terms the compensator would silently ignore
  EXPECT_EQ(reasonOf(c), "calibration_bad_eddy");
  EXPECT_NE(messageOf(c).find("without a sample period"), std::string::npos);
  c.eddy = {Mat3::Zero(), Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};
  EXPECT_EQ(reasonOf(c), "") << "no eddy terms at all: a plain sensor-level calibration";
  // Only sensor-level calibrations have eddy terms (a linearised one never applies them).
  Calibration lin = linearised();
  lin.eddy = withEddy().eddy;
  lin.eddy_sample_period_s = 0.1;
  EXPECT_EQ(reasonOf(lin), "calibration_bad_eddy");
  EXPECT_NE(messageOf(lin).find("sensor_level calibrations only"), std::string::npos) << messageOf(lin);
  lin.eddy = c.eddy;  // zero terms, but a period
  EXPECT_EQ(reasonOf(lin), "calibration_bad_eddy");
  // Sampling intervals outside 10 kHz .. 0.1 Hz.
  c = withEddy();
  c.eddy_sample_period_s = 1e-6;
  EXPECT_EQ(reasonOf(c), "calibration_out_of_bounds");
  c.eddy_sample_period_s = 100;
  EXPECT_EQ(reasonOf(c), "calibration_out_of_bounds");
  EXPECT_NE(messageOf(c).find("eddy_sample_period_s = 100 s"), std::string::npos) << messageOf(c);
}

TEST(CalibrationCheck, EddyMagnitudeBoundFollowsTheMatrixBound) {
  Calibration c = withEddy();
  c.eddy[3](2, 2) = 1.01 * CalibrationLimits{}.eddy_max_s;
  EXPECT_EQ(reasonOf(c), "calibration_out_of_bounds");
  EXPECT_NE(messageOf(c).find("sensor 4 eddy(3,3)"), std::string::npos) << messageOf(c);
  // Derived limits: the eddy field of a 1 rad/s turn within the share of the field M may correct.
  const Scenario sc = loadScenarioFile(std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/vehicle.xml");
  const CalibrationLimits L = calibrationLimitsFor(sc.error_ranges, Tetrahedron(sc.nominalPositions()), 3.0);
  EXPECT_DOUBLE_EQ(L.eddy_max_s, L.m_deviation_max * 1.0);
  EXPECT_EQ(reasonOf(withEddy(), L), "");
  c = withEddy();
  c.eddy[0](0, 1) = -1.01 * L.eddy_max_s;
  EXPECT_EQ(reasonOf(c, L), "calibration_out_of_bounds");
  c.eddy[0](0, 1) = 0.99 * L.eddy_max_s;
  EXPECT_EQ(reasonOf(c, L), "");
}

TEST(CalibrationCheck, EddyFilterMatrixMustBeWellConditioned) {
  // The filter solves (I + (w0/Δt)·eddy[0]) c = ... per sample (w0 = 25/12 at order 4):
  // eddy[0] = −0.0479·e1e1ᵀ s at Δt = 0.1 s leaves 1 − 0.998 on one axis (cond ≈ 500).
  CalibrationLimits wide;
  wide.eddy_max_s = 1.0;
  EXPECT_EQ(wide.eddy_filter_condition_max, 100.0);
  Calibration c = withEddy();
  c.eddy[0] = Mat3(Eigen::Vector3d(-0.0479, 0, 0).asDiagonal());
  auto p = checkCalibration(c, "id", wide, kNow);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->reason, "calibration_ill_conditioned");
  EXPECT_NE(p->message.find("order 4"), std::string::npos) << p->message;
  c.eddy[0] = Mat3(Eigen::Vector3d(-0.3, 0, 0).asDiagonal());  // det < 0 already at order 1
  p = checkCalibration(c, "id", wide, kNow);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->reason, "calibration_ill_conditioned");
  EXPECT_NE(p->message.find("order 1"), std::string::npos) << p->message;
  // Accepted ones compensate to finite values through the stateful filter.
  const Tetrahedron geo({Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0, 0.5, 0), Vec3(0, 0, 0.5)});
  c = withEddy();
  ASSERT_EQ(reasonOf(c), "");
  EddyFilter filter;
  for (std::uint64_t k = 0; k < 10; ++k) {
    SensorVectors raw;
    for (int i = 0; i < kSensorCount; ++i) raw[i] = Vec3(20000 * std::cos(0.05 * k), 20000 * std::sin(0.05 * k), 45000);
    EXPECT_TRUE(compensatedTensor(c, geo, raw, filter, k).allFinite()) << k;
  }
}

TEST(CalibrationIntake, EddyTermsOfAMessageAreCheckedNotThrown) {
  Calibration c = withEddy();
  c.version = calibrationVersion(dds::wallClockNs() / 1000000 - 5000, 1);  // the intake checks against the wall clock
  c.eddy_sample_period_s = -0.1;
  dds::CheckedCalibration r;
  EXPECT_NO_THROW(r = dds::checkCalibrationMessage(dds::toMsg(c, 1, "identification", 0), {}));
  EXPECT_FALSE(r.calibration);
  EXPECT_EQ(r.problem.reason, "calibration_bad_eddy");
  c.eddy_sample_period_s = 0.1;
  r = dds::checkCalibrationMessage(dds::toMsg(c, 1, "identification", 0), {});
  ASSERT_TRUE(r.calibration) << r.problem.message;
  EXPECT_EQ(r.calibration->eddy[1], withEddy().eddy[1]);
}

TEST(CalibrationCheck, VersionsAreTimeBasedAndNeverReused) {
  const std::uint64_t a = nextCalibrationVersion(0, kNow);
  EXPECT_EQ(calibrationVersionTimeMs(a), kNow);
  EXPECT_EQ(nextCalibrationVersion(a, kNow), a + 1);  // same millisecond: the counter
  // A restarted identifier (no memory of `a`) one second later still numbers above it.
  EXPECT_GT(nextCalibrationVersion(0, kNow + 1000), a + 1);
  // A clock that went back does not make numbers go back.
  EXPECT_EQ(nextCalibrationVersion(a, kNow - 3600000), a + 1);
}

TEST(CalibrationIntake, UnknownKindIsACountedRefusalNotAnException) {
  msg::Calibration m = dds::toMsg(linearised(), 1, "identification", 0);
  m.kind(static_cast<msg::CalibrationKind>(7));
  dds::CheckedCalibration r;
  EXPECT_NO_THROW(r = dds::checkCalibrationMessage(m, {}));
  EXPECT_FALSE(r.calibration);
  EXPECT_EQ(r.problem.reason, "calibration_kind");
  dds::Counters counters;
  int offered = 0;
  const auto taken = dds::takeCalibration(m, {}, counters, [&](const Calibration&, std::uint32_t) {
    ++offered;
    return std::optional<CalibrationProblem>();
  });
  EXPECT_FALSE(taken);
  EXPECT_EQ(offered, 0);
  EXPECT_EQ(counters.snapshot().reasons.at("calibration_kind"), 1u);
}

}  // namespace
}  // namespace magtensor
