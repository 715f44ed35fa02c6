// Compensation logic without DDS.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "compensation.hpp"
#include "magtensor/core/ef_model.hpp"

namespace magtensor {
namespace {

SensorVectors rightAngle() { return {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}; }

RawSample sample(std::uint64_t seq, std::uint32_t array = 1) {
  RawSample s;
  s.array_id = array;
  s.sequence = seq;
  s.timestamp_ns = 77 + static_cast<std::int64_t>(seq);
  s.raw = {Vec3(20000, 1000, 45000), Vec3(20012, 1003, 44990), Vec3(19995, 1021, 45004),
           Vec3(20004, 996, 45030)};
  return s;
}

Calibration linearised(std::uint64_t version) {
  Calibration c;
  c.method = "test";
  c.kind = CalibrationKind::Linearised;
  for (int i = 0; i < 27; ++i) c.ef.E(i / 9, i % 9) = 1e-4 * std::sin(1.0 + i);
  for (int i = 0; i < 9; ++i) c.ef.F(i / 3, i % 3) = 0.3 * std::cos(2.0 + i);
  c.version = version;
  c.rank = 36;
  c.parameter_count = 36;
  return c;
}

TEST(TensorInvariantsTest, HandWorked) {
  Mat3 g;
  g << 1, 2, 3, 4, 5, 6, 7, 8, -6;
  const auto inv = tensorInvariants(g);
  EXPECT_DOUBLE_EQ(inv.trace, 0.0);
  // (G - G^T)/2 has off-diagonal entries ±1, ±2, ±1: norm sqrt(2·(1+4+1)) = sqrt(12).
  EXPECT_NEAR(inv.asymmetry_norm, std::sqrt(12.0), 1e-12);
  EXPECT_NEAR(inv.contraction, std::sqrt(1 + 4 + 9 + 16 + 25 + 36 + 49 + 64 + 36.0), 1e-12);
}

TEST(CompensatorTest, BeforeAnyCalibrationCompensatedFieldsAreInvalid) {
  const Tetrahedron geo(rightAngle());
  Compensator c(1, geo);
  auto out = c.process(sample(3));
  ASSERT_TRUE(std::holds_alternative<TensorResult>(out));
  const auto& r = std::get<TensorResult>(out);
  EXPECT_FALSE(r.compensated_valid);
  EXPECT_EQ(r.compensated, Mat3::Zero());
  EXPECT_EQ(r.calibration_version, 0u);
  EXPECT_EQ(r.raw_gradient, geo.gradient(sample(3).raw));
  EXPECT_EQ(r.calibrated_field, sample(3).raw[0]);
  EXPECT_EQ(r.sequence, 3u);
  EXPECT_EQ(r.source_timestamp_ns, 80);
}

TEST(CompensatorTest, UsesTheCoreCompensationOfTheNewestCalibration) {
  const Tetrahedron geo(rightAngle());
  Compensator c(1, geo);
  const Calibration cal = linearised(4);
  EXPECT_FALSE(c.offer(cal, 1));
  const auto r = std::get<TensorResult>(c.process(sample(5)));
  EXPECT_TRUE(r.compensated_valid);
  EXPECT_EQ(r.compensated, compensatedTensor(cal, geo, sample(5).raw));
  EXPECT_EQ(r.calibrated_field, calibratedField(cal, sample(5).raw));
  EXPECT_EQ(r.calibration_version, 4u);
  EXPECT_EQ(r.calibration_method, "test");
  // The linearised compensation really changes the tensor (§4).
  EXPECT_GT((r.compensated - r.raw_gradient).norm(), 1e-3);
  EXPECT_NEAR((r.compensated - compensateEf(r.raw_gradient, sample(5).raw[0], cal.ef)).norm(), 0.0, 1e-9);
}

TEST(CompensatorTest, RefusesStaleForeignAndNonFiniteCalibrations) {
  Compensator c(1, Tetrahedron(rightAngle()));
  EXPECT_FALSE(c.offer(linearised(2), 1));
  auto stale = c.offer(linearised(2), 1);
  ASSERT_TRUE(stale);
  EXPECT_EQ(stale->reason, "calibration_stale");
  auto foreign = c.offer(linearised(9), 3);
  ASSERT_TRUE(foreign);
  EXPECT_EQ(foreign->reason, "calibration_other_array");
  Calibration bad = linearised(10);
  bad.ef.F(1, 1) = std::nan("");
  auto nf = c.offer(bad, 1);
  ASSERT_TRUE(nf);
  EXPECT_EQ(nf->reason, "calibration_not_finite");
  EXPECT_EQ(c.current()->version, 2u);  // still the good one
  EXPECT_FALSE(c.offer(linearised(3), 1));
  EXPECT_EQ(c.current()->version, 3u);
}

TEST(CompensatorTest, RefusesBadSamplesNamingThem) {
  Compensator c(1, Tetrahedron(rightAngle()));
  RawSample s = sample(8);
  s.raw[2].y() = std::numeric_limits<double>::infinity();
  auto out = c.process(s);
  ASSERT_TRUE(std::holds_alternative<Rejection>(out));
  EXPECT_EQ(std::get<Rejection>(out).reason, "sample_not_finite");
  EXPECT_NE(std::get<Rejection>(out).message.find("raw sample 8"), std::string::npos);
  EXPECT_NE(std::get<Rejection>(out).message.find("sensor 3"), std::string::npos);
  auto other = c.process(sample(9, 2));
  ASSERT_TRUE(std::holds_alternative<Rejection>(other));
  EXPECT_EQ(std::get<Rejection>(other).reason, "sample_other_array");
}

// A saturated sensor: every refused sample is reported, but only the first of a run opens an
// episode (the node's one warning) and the next valid sample ends it with the count (its one
// end line). Another array's samples are their own stream; the good samples around are kept.
TEST(CompensatorTest, RefusalsComeInEpisodesAndTheGoodSamplesAroundThemAreKept) {
  Compensator c(1, Tetrahedron(rightAngle()), FullScale{}, 10);  // ended by 10 valid samples in a row
  c.offer(linearised(5), 1);
  std::vector<std::uint64_t> tensors;
  std::vector<std::size_t> ended;
  std::vector<std::string> warnings;  // what the node logs as a warning: one per episode
  std::size_t refused = 0;
  auto feed = [&](const RawSample& s) {
    auto out = c.process(s);
    if (auto* rej = std::get_if<Rejection>(&out)) {
      ++refused;
      if (rej->episode_start) warnings.push_back(rej->reason + " " + (rej->what ? rej->what->describe() : ""));
      return;
    }
    const auto& t = std::get<TensorResult>(out);
    if (t.episode_ended) ended.push_back(t.episode_ended->refused);
    EXPECT_TRUE(t.compensated_valid);
    EXPECT_TRUE(t.compensated.allFinite());
    tensors.push_back(t.sequence);
  };
  std::uint64_t seq = 0;
  for (int i = 0; i < 10; ++i) feed(sample(seq++));
  for (int i = 0; i < 1000; ++i) {
    RawSample s = sample(seq++);
    s.raw[2].y() = 2.0e6;  // beyond the 1e6 nT field full scale
    feed(s);
    if (i % 100 == 0) feed(sample(7, 2));  // another array: its own episode, never ended
  }
  for (int i = 0; i < 10; ++i) feed(sample(seq++));
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0], "sample_out_of_range raw[2].y = 2e+06 outside [-1e+06, 1e+06]");
  EXPECT_EQ(warnings[1], "sample_other_array ");
  EXPECT_EQ(ended, std::vector<std::size_t>{1000});  // not ended by array 2's refusals either
  EXPECT_EQ(refused, 1010u);
  std::vector<std::uint64_t> want;
  for (std::uint64_t k = 0; k < 10; ++k) want.push_back(k);
  for (std::uint64_t k = 1010; k < 1020; ++k) want.push_back(k);
  EXPECT_EQ(tensors, want);
  EXPECT_EQ(c.openRefusals(), (std::map<std::uint64_t, dds::RefusalEpisodes::Episode>{{2, {10, 0, 0}}}));

  // A single refusal between valid samples is an episode of one; output refusals count too.
  Compensator d(1, Tetrahedron(rightAngle()), FullScale{1e6, 1.0});  // |G'| entries here are ~10 nT/m
  auto out = d.process(sample(0));
  ASSERT_TRUE(std::holds_alternative<Rejection>(out));
  const auto& rej = std::get<Rejection>(out);
  EXPECT_EQ(rej.reason, "output_out_of_range");
  EXPECT_TRUE(rej.episode_start);
  ASSERT_TRUE(rej.what);
  EXPECT_EQ(rej.what->field.rfind("raw_gradient(", 0), 0u) << rej.what->field;
  EXPECT_EQ(rej.what->max, 1.0);
  EXPECT_FALSE(std::get<Rejection>(d.process(sample(1))).episode_start);
  EXPECT_EQ(d.openRefusals().at(1).refused, 2u);
}

// A flapping sensor (one flaky bit at 1 kHz: good, bad, good, bad...) with the default quiet run
// (100): one warning for the whole run, every good sample compensated and published, and the
// episode ends only after 100 valid samples in a row, counting the good ones between the bad.
TEST(CompensatorTest, AFlappingSensorGivesOneWarningAndEveryGoodSampleIsKept) {
  Compensator c(1, Tetrahedron(rightAngle()));
  c.offer(linearised(5), 1);
  std::vector<std::uint64_t> tensors, want;
  std::size_t warnings = 0, refused = 0;
  std::vector<dds::RefusalEpisodes::Episode> ended;
  std::vector<std::uint64_t> ended_at;
  auto feed = [&](const RawSample& s) {
    auto out = c.process(s);
    if (auto* rej = std::get_if<Rejection>(&out)) {
      ++refused;
      warnings += rej->episode_start;
      return;
    }
    const auto& t = std::get<TensorResult>(out);
    if (t.episode_ended) {
      ended.push_back(*t.episode_ended);
      ended_at.push_back(t.sequence);
    }
    EXPECT_TRUE(t.compensated_valid && t.compensated.allFinite());
    tensors.push_back(t.sequence);
  };
  std::uint64_t seq = 0;
  for (; seq < 1000; ++seq) {
    RawSample s = sample(seq);
    if (seq % 2) s.raw[1].z() = 1.5e6;  // every odd sample beyond the 1e6 nT field full scale
    else want.push_back(seq);
    feed(s);
  }
  EXPECT_EQ(warnings, 1u);
  EXPECT_TRUE(ended.empty());
  for (; seq < 1150; ++seq) {  // 150 good in a row: the 100th ends the episode
    want.push_back(seq);
    feed(sample(seq));
  }
  EXPECT_EQ(refused, 500u);
  EXPECT_EQ(tensors, want);  // all 650 good samples, in order
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].refused, 500u);
  EXPECT_EQ(ended[0].interleaved, 499u);  // the good samples between the first (1) and last (999) bad: 2, 4 … 998
  EXPECT_EQ(ended_at[0], 1099u);          // the 100th valid sample after the last bad one
  EXPECT_TRUE(c.openRefusals().empty());
}

// §10: with eddy terms the compensator keeps the derivative filter's state across samples and
// gives exactly the offline streamed computation (core EddyFilter); a gap restarts the filter.
TEST(CompensatorTest, EddyTermsAreAppliedStatefullyAsOffline) {
  const Tetrahedron geo(rightAngle());
  Calibration cal;
  cal.method = "sensor-level-eddy";
  cal.kind = CalibrationKind::SensorLevel;
  cal.version = 3;
  cal.eddy_sample_period_s = 0.1;
  for (int i = 0; i < 4; ++i) {
    cal.sensors[i].M = Mat3::Identity() * (1.0 + 0.01 * i);
    cal.sensors[i].offset = Vec3(1.0 * i, -2.0, 0.5);
    cal.eddy[i] = Mat3::Identity() * 1e-3 * (i + 1);
  }
  Compensator c(1, geo);
  ASSERT_FALSE(c.offer(cal, 1).has_value());
  EddyFilter offline;
  auto turning = [](std::uint64_t k) {  // a field turning in the body frame, 0.05 rad a sample
    RawSample s = sample(k);
    for (int i = 0; i < 4; ++i) {
      const double a = 0.05 * static_cast<double>(k);
      s.raw[i] = Vec3(20000 * std::cos(a), 20000 * std::sin(a), 45000) + Vec3(3.0 * i, -1.0 * i, 2.0 * i);
    }
    return s;
  };
  const std::vector<std::uint64_t> sequence = {0, 1, 2, 3, 4, 5, 6, 9, 10, 11};  // gap after 6
  for (std::uint64_t k : sequence) {
    const RawSample s = turning(k);
    const auto out = c.process(s);
    ASSERT_TRUE(std::holds_alternative<TensorResult>(out));
    const TensorResult& r = std::get<TensorResult>(out);
    Vec3 field;
    const Mat3 expected = compensatedTensor(cal, geo, s.raw, offline, k, &field);
    EXPECT_EQ(r.compensated, expected) << k;
    EXPECT_EQ(r.calibrated_field, field) << k;
    // The eddy term is active once a rate exists: differs from the static correction.
    Calibration no_eddy = cal;
    no_eddy.eddy_sample_period_s = 0.0;
    if (k == 0 || k == 9) EXPECT_LT((r.compensated - compensatedTensor(no_eddy, geo, s.raw)).norm(), 1e-9) << k;
    else EXPECT_GT((r.compensated - compensatedTensor(no_eddy, geo, s.raw)).norm(), 1e-3) << k;
  }
  // Eddy rules live in the one check every consumer runs first (checkCalibration(),
  // tests/security/calibration_check_test.cpp); the compensator still never applies
  // non-finite terms whatever it is offered.
  Calibration bad = cal;
  bad.version = 4;
  bad.eddy[2](0, 1) = std::nan("");
  ASSERT_TRUE(c.offer(bad, 1).has_value());
  EXPECT_EQ(c.offer(bad, 1)->reason, "calibration_not_finite");
}

}  // namespace
}  // namespace magtensor
