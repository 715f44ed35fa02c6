// Identification logic without DDS: segment collection, triggers, versions, and a real
// identification on the reference scenario's manoeuvre.
#include <gtest/gtest.h>

#include "acquisition.hpp"
#include "identification.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

const std::string kPaper = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/paper.xml";
constexpr std::int64_t kNowMs = 1'800'000'000'000;  // a fixed "now" (Unix ms) for version numbers

IdentifierSettings settings(bool manoeuvre, bool window, std::size_t min = 3) {
  IdentifierSettings s;
  s.method = "uniform-field";
  s.array_id = 1;
  s.use_manoeuvre = manoeuvre;
  s.use_target_window = window;
  s.min_manoeuvre_samples = min;
  s.min_window_samples = min;
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  return s;
}

RawSample tagged(std::uint64_t seq, Phase p, std::uint32_t array = 1) {
  RawSample s;
  s.array_id = array;
  s.sequence = seq;
  s.phase = p;
  for (int i = 0; i < kSensorCount; ++i) s.raw[i] = Vec3(20000 + seq, 1000 + i, 45000);
  return s;
}

void feed(Identifier& id, Phase p, int n, std::uint64_t& seq) {
  for (int i = 0; i < n; ++i) id.onSample(tagged(seq++, p));
}

TEST(IdentifierTest, UnknownMethodIsRefusedListingTheKnownOnes) {
  auto s = settings(true, false);
  s.method = "magic";
  try {
    Identifier id(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'magic'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("uniform-field"), std::string::npos);
  }
}

TEST(IdentifierTest, IdentifiesWhenTheManoeuvreSegmentEnds) {
  Identifier id(settings(true, false));
  std::uint64_t seq = 0;
  feed(id, Phase::Survey, 2, seq);
  feed(id, Phase::CalibrationManoeuvre, 5, seq);
  EXPECT_FALSE(id.shouldIdentify()) << "segment still open";
  feed(id, Phase::Survey, 1, seq);
  EXPECT_TRUE(id.shouldIdentify());
  EXPECT_EQ(id.manoeuvreSamples(), 5u);
  EXPECT_EQ(id.windowSamples(), 0u) << "target window not configured";
}

TEST(IdentifierTest, IdleEndsAnOpenSegmentAsBroken) {
  // The stream went quiet inside the manoeuvre (a link cut, a stall): not a complete segment.
  Identifier id(settings(true, false));
  std::uint64_t seq = 0;
  feed(id, Phase::CalibrationManoeuvre, 4, seq);
  EXPECT_FALSE(id.shouldIdentify());
  id.onIdle();
  EXPECT_FALSE(id.shouldIdentify());
  EXPECT_EQ(id.manoeuvreHealth().gaps, 1u);
  const auto refusals = id.takeRefusals();
  ASSERT_EQ(refusals.size(), 1u);
  EXPECT_NE(refusals[0].find("manoeuvre: broken segment (4 samples, 1 gaps, 0 missing"), std::string::npos) << refusals[0];
  EXPECT_TRUE(id.takeRefusals().empty()) << "reported once";
  // With a minimum of contiguous samples configured and met, the run is used.
  auto st = settings(true, false);
  st.min_contiguous_samples = 4;
  Identifier ok(st);
  seq = 0;
  feed(ok, Phase::CalibrationManoeuvre, 4, seq);
  ok.onIdle();
  EXPECT_TRUE(ok.shouldIdentify());
}

TEST(IdentifierTest, LostSamplesBreakASegmentAndOnlyTheLongestRunIsUsed) {
  auto st = settings(true, false);
  st.min_contiguous_samples = 6;
  Identifier id(st);
  std::uint64_t seq = 0;
  feed(id, Phase::CalibrationManoeuvre, 5, seq);
  seq += 7;  // seven samples lost on the way
  feed(id, Phase::CalibrationManoeuvre, 8, seq);
  id.onIdle();  // the cut also stalled the stream...
  seq += 3;
  feed(id, Phase::CalibrationManoeuvre, 4, seq);  // ...which resumes in the same manoeuvre
  feed(id, Phase::Survey, 1, seq);
  const SegmentHealth h = id.manoeuvreHealth();
  EXPECT_EQ(h.samples, 17u);
  EXPECT_EQ(h.gaps, 2u);
  EXPECT_EQ(h.missing, 10u);
  EXPECT_EQ(h.longest_run, 8u);
  ASSERT_TRUE(id.shouldIdentify());
  const auto in = id.input();
  ASSERT_EQ(in.manoeuvre.size(), 8u);
  EXPECT_EQ(in.manoeuvre.front()[0].x(), 20000 + 12);  // the run after the first loss
  // Below the minimum: nothing is identified from it, and the identifier says why.
  st.min_contiguous_samples = 9;
  Identifier strict(st);
  seq = 0;
  feed(strict, Phase::CalibrationManoeuvre, 5, seq);
  seq += 7;
  feed(strict, Phase::CalibrationManoeuvre, 8, seq);
  feed(strict, Phase::Survey, 1, seq);
  EXPECT_FALSE(strict.shouldIdentify());
  EXPECT_EQ(strict.takeRefusals().size(), 1u);
}

TEST(IdentifierTest, ACalibrationCarriesItsSegmentsGaps) {
  const Scenario sc = loadScenarioFile(kPaper);
  auto st = settings(true, false);
  st.positions = sc.nominalPositions();
  st.ranges = sc.error_ranges;
  st.earth_field_world = sc.environment.earth_field;
  st.min_contiguous_samples = 100;
  Identifier id(st);
  ScenarioSource src(sc);
  for (std::size_t k = 1;; ++k) {
    auto r = src.next(std::chrono::milliseconds(0));
    if (r.status == SampleSource::Status::End) break;
    if (k > 150 && k <= 160) continue;  // ten manoeuvre samples lost
    id.onSample(r.sample.sample);
    if (id.shouldIdentify()) break;
  }
  ASSERT_TRUE(id.shouldIdentify());
  const Calibration c = id.identifyNow(kNowMs);
  EXPECT_EQ(c.segment_gaps, 1u);
  EXPECT_EQ(c.segment_samples_missing, 10u);
  EXPECT_EQ(c.samples_used, 240u);  // the longest run: samples 161..400
}

TEST(IdentifierTest, WaitsForEveryConfiguredInputAndTheMinimumCounts) {
  Identifier id(settings(true, true, 3));
  std::uint64_t seq = 0;
  feed(id, Phase::CalibrationManoeuvre, 5, seq);
  feed(id, Phase::Survey, 1, seq);
  EXPECT_FALSE(id.shouldIdentify()) << "no target window yet";
  feed(id, Phase::TargetWindow, 2, seq);
  feed(id, Phase::Survey, 1, seq);
  EXPECT_FALSE(id.shouldIdentify()) << "window below the minimum";
  feed(id, Phase::TargetWindow, 4, seq);
  feed(id, Phase::Survey, 1, seq);
  EXPECT_TRUE(id.shouldIdentify());
  EXPECT_EQ(id.windowSamples(), 4u) << "a new window replaces the previous one";
  EXPECT_EQ(id.manoeuvreSamples(), 5u);
}

TEST(IdentifierTest, RequestsOverrideTheTagsAndIgnoreOtherArrays) {
  Identifier id(settings(true, false));
  std::uint64_t seq = 0;
  id.onRequest(Request::StartManoeuvre);
  feed(id, Phase::Survey, 6, seq);
  id.onIdle();
  EXPECT_FALSE(id.shouldIdentify()) << "a requested segment lasts until its stop request";
  EXPECT_FALSE(id.onSample(tagged(seq++, Phase::CalibrationManoeuvre, 2)));
  EXPECT_FALSE(id.shouldIdentify());
  id.onRequest(Request::StopManoeuvre);
  EXPECT_EQ(id.manoeuvreSamples(), 6u);
  EXPECT_TRUE(id.shouldIdentify());
  id.onRequest(Request::Reset);
  EXPECT_EQ(id.manoeuvreSamples(), 0u);
  EXPECT_FALSE(id.shouldIdentify());
  id.onRequest(Request::IdentifyNow);
  EXPECT_TRUE(id.shouldIdentify()) << "identify-now is attempted even without data";
  EXPECT_THROW(id.identifyNow(kNowMs), IdentificationError);
  EXPECT_FALSE(id.shouldIdentify()) << "the attempt is consumed";
}

TEST(IdentifierTest, AttitudesAreGivenOnlyWhenEveryManoeuvreSampleHasOne) {
  Identifier id(settings(true, false));
  std::uint64_t seq = 0;
  feed(id, Phase::CalibrationManoeuvre, 3, seq);
  id.onNavigation(0, Quat::Identity());
  id.onNavigation(1, Quat::Identity());
  EXPECT_TRUE(id.input().manoeuvre_attitude.empty());
  id.onNavigation(2, Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ())));
  const auto in = id.input();
  ASSERT_EQ(in.manoeuvre_attitude.size(), 3u);
  EXPECT_NEAR(in.manoeuvre_attitude[2].angularDistance(Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()))), 0.0, 1e-12);
}

TEST(IdentifierTest, IdentifiesTheReferenceManoeuvreWithVersionsAboveAnySeen) {
  const Scenario sc = loadScenarioFile(kPaper);
  auto s = settings(true, false, 10);
  s.positions = sc.nominalPositions();
  s.ranges = sc.error_ranges;
  s.earth_field_world = sc.environment.earth_field;
  Identifier id(s);
  // A version of a stopped identifier dated 1 s ahead of our clock (its clock ran ahead):
  // ours goes above it. One dated a day ahead is implausible and ignored.
  const std::uint64_t seen = calibrationVersion(kNowMs + 1000, 6);
  EXPECT_TRUE(id.observeVersion(seen, kNowMs, 60000));
  EXPECT_FALSE(id.observeVersion(~std::uint64_t{0}, kNowMs, 60000));
  EXPECT_FALSE(id.observeVersion(calibrationVersion(kNowMs + 86400000, 0), kNowMs, 60000));
  ScenarioSource src(sc);
  for (;;) {
    auto r = src.next(std::chrono::milliseconds(0));
    if (r.status == SampleSource::Status::End) break;
    id.onSample(r.sample.sample);
    id.onNavigation(r.sample.sample.sequence, r.sample.sample.pose.attitude);
    if (id.shouldIdentify()) break;
  }
  ASSERT_TRUE(id.shouldIdentify());
  EXPECT_EQ(id.manoeuvreSamples(), sc.segment(*sc.evaluation.manoeuvre_segment).samples);
  const Calibration c = id.identifyNow(kNowMs);
  EXPECT_EQ(c.version, seen + 1);
  EXPECT_EQ(c.method, "uniform-field");
  EXPECT_EQ(c.kind, CalibrationKind::Linearised);
  EXPECT_EQ(c.rank, 36) << "full rank from a manoeuvre of varied attitude (METHOD §6)";
  EXPECT_EQ(c.samples_used, id.manoeuvreSamples());
  id.onRequest(Request::IdentifyNow);
  EXPECT_EQ(id.identifyNow(kNowMs).version, seen + 2);
  // Later, the clock has passed every number used: the version is that time's first one.
  id.onRequest(Request::IdentifyNow);
  EXPECT_EQ(id.identifyNow(kNowMs + 5000).version, calibrationVersion(kNowMs + 5000, 1));
}

}  // namespace
}  // namespace magtensor
