// The localiser's output full scale (issue 10), without DDS: checkEstimate / checkTarget name the
// first value outside its bound; OutputGate decides what is written and when an episode of
// refusals starts and ends.
#include "output_check.hpp"

#include <cmath>
#include <limits>
#include <map>

#include <gtest/gtest.h>

namespace magtensor {
namespace {

TargetEstimateOutput refined() {
  TargetEstimateOutput e;
  e.array_id = 1;
  e.target_id = 3;
  e.last_sequence = 400;
  e.dipole.position = Vec3(10.0, -20.0, 5.0);
  e.dipole.moment = Vec3(4e6, 0.0, -1e5);
  e.position_covariance << 0.04, 0.01, -0.02, 0.01, 0.09, 0.0, -0.02, 0.0, 0.25;
  e.moment_covariance = Mat3::Identity() * 1e8;
  e.quality = 1.0;
  e.residual_rms_nT = 0.05;
  e.range_m = 30.0;
  e.kind = "refined";
  return e;
}

SurveyTarget closedTarget(std::uint32_t id) {
  SurveyTarget t;
  t.id = id;
  t.dipole.position = Vec3(100.0, 0.0, 20.0);
  t.dipole.moment = Vec3(0.0, 2e6, 0.0);
  t.covariance.setIdentity();
  t.covariance *= 0.01;
  t.closest_range_m = 25.0;
  t.residual_rms_nT = 0.06;
  t.signal_rms_nT = 300.0;
  t.noise_nT = 0.05;
  t.first_index = 10;
  t.last_index = 90;
  t.quality = "good";
  return t;
}

TargetListEntry entry(TargetListEntry::State s, SurveyTarget t) {
  TargetListEntry e;
  e.state = s;
  e.array_id = 1;
  e.target = std::move(t);
  return e;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(OutputFullScale, PlausibleEstimatesAndTargetsPass) {
  const OutputFullScale fs;
  EXPECT_FALSE(checkEstimate(refined(), fs));
  TargetEstimateOutput closed_form = refined();  // no covariance (zeros), no residual
  closed_form.kind = "closed_form";
  closed_form.quality = 0.5;
  closed_form.position_covariance.setZero();
  closed_form.moment_covariance.setZero();
  closed_form.residual_rms_nT = 0.0;
  EXPECT_FALSE(checkEstimate(closed_form, fs));
  EXPECT_FALSE(checkTarget(closedTarget(1), fs));
  // The bounds are inclusive: a value at full scale is published.
  TargetEstimateOutput edge = refined();
  edge.dipole.position.x() = -fs.position_m;
  edge.range_m = fs.range_m;
  EXPECT_FALSE(checkEstimate(edge, fs));
}

TEST(OutputFullScale, TheFirstValueBeyondItsBoundIsNamedByItsField) {
  OutputFullScale fs;
  fs.range_m = 100.0;
  struct Case {
    const char* field;
    void (*spoil)(TargetEstimateOutput&);
  };
  const Case cases[] = {
      {"position.y", [](TargetEstimateOutput& e) { e.dipole.position.y() = 2e7; }},
      {"position.z", [](TargetEstimateOutput& e) { e.dipole.position.z() = kNaN; }},
      {"moment.x", [](TargetEstimateOutput& e) { e.dipole.moment.x() = -1e300; }},
      {"moment.z", [](TargetEstimateOutput& e) { e.dipole.moment.z() = kInf; }},
      {"range", [](TargetEstimateOutput& e) { e.range_m = 100.5; }},
      {"range", [](TargetEstimateOutput& e) { e.range_m = -1.0; }},
      {"position_covariance(2,2)", [](TargetEstimateOutput& e) { e.position_covariance(1, 1) = -1e-3; }},
      {"position_covariance(1,3)", [](TargetEstimateOutput& e) { e.position_covariance(0, 2) = -1.1e6; }},
      {"moment_covariance(3,3)", [](TargetEstimateOutput& e) { e.moment_covariance(2, 2) = 1.01e20; }},
      {"moment_covariance(2,1)", [](TargetEstimateOutput& e) { e.moment_covariance(1, 0) = kNaN; }},
      {"quality", [](TargetEstimateOutput& e) { e.quality = 1.5; }},
      {"residual_rms", [](TargetEstimateOutput& e) { e.residual_rms_nT = 2e6; }},
      {"residual_rms", [](TargetEstimateOutput& e) { e.residual_rms_nT = kNaN; }},
  };
  for (const auto& c : cases) {
    TargetEstimateOutput e = refined();
    c.spoil(e);
    const auto bad = checkEstimate(e, fs);
    ASSERT_TRUE(bad) << c.field;
    EXPECT_EQ(bad->field, c.field);
  }
  // Two problems: the first in message order (position before residual) is named.
  TargetEstimateOutput e = refined();
  e.residual_rms_nT = -1.0;
  e.dipole.position.x() = 1e8;
  const auto bad = checkEstimate(e, fs);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->describe(), "position.x = 1e+08 outside [-1e+07, 1e+07]");
  EXPECT_EQ(bad->min, -1e7);
  EXPECT_EQ(bad->max, 1e7);
}

TEST(OutputFullScale, TargetListValuesAreCheckedToo) {
  OutputFullScale fs;
  fs.field_nT = 1e5;
  fs.position_sigma_m = 10.0;
  struct Case {
    const char* field;
    void (*spoil)(SurveyTarget&);
  };
  const Case cases[] = {
      {"position.x", [](SurveyTarget& t) { t.dipole.position.x() = -kInf; }},
      {"moment.y", [](SurveyTarget& t) { t.dipole.moment.y() = 1.0001e10; }},
      {"closest_range", [](SurveyTarget& t) { t.closest_range_m = 1500.0; }},
      // Position block of the 9×9 fit covariance: σ ≤ 10 m, so variances ≤ 100 m².
      {"position_covariance(3,3)", [](SurveyTarget& t) { t.covariance(2, 2) = 101.0; }},
      {"position_covariance(1,2)", [](SurveyTarget& t) { t.covariance(0, 1) = kNaN; }},
      {"moment_covariance(1,1)", [](SurveyTarget& t) { t.covariance(3, 3) = -5.0; }},
      {"residual_rms", [](SurveyTarget& t) { t.residual_rms_nT = 1.5e5; }},
      {"signal_rms", [](SurveyTarget& t) { t.signal_rms_nT = -0.1; }},
      {"noise", [](SurveyTarget& t) { t.noise_nT = kInf; }},
  };
  for (const auto& c : cases) {
    SurveyTarget t = closedTarget(1);
    c.spoil(t);
    const auto bad = checkTarget(t, fs);
    ASSERT_TRUE(bad) << c.field;
    EXPECT_EQ(bad->field, c.field);
  }
  // Outside the two 3×3 blocks the topic carries (the background terms): not published, not checked.
  SurveyTarget t = closedTarget(1);
  t.covariance(7, 7) = 1e9;
  EXPECT_FALSE(checkTarget(t, fs));
}

TEST(OutputGate, EstimatesOutOfScaleAreRefusedAndEachEpisodeReportedOnce) {
  OutputFullScale fs;
  fs.range_m = 50.0;
  OutputGate gate(fs);
  const double ranges[] = {10, 60, 70, 20, 30, 55, 40};
  std::vector<std::uint64_t> published;
  std::vector<std::pair<std::uint64_t, bool>> refused;  // sequence, episode start
  std::vector<std::size_t> ended;
  for (std::uint64_t k = 0; k < 7; ++k) {
    TargetEstimateOutput e = refined();
    e.last_sequence = 100 + k;
    e.range_m = ranges[k];
    const auto s = gate.estimate(e);
    EXPECT_EQ(s.publish, s.refused.empty());
    if (s.publish) published.push_back(e.last_sequence);
    for (const auto& r : s.refused) {
      EXPECT_EQ(r.topic, OutputGate::Topic::Estimate);
      EXPECT_EQ(r.what.field, "range");
      EXPECT_EQ(r.what.value, ranges[k]);
      EXPECT_EQ(r.target_id, 3u);
      refused.emplace_back(r.last_sequence, r.episode_start);
    }
    for (const auto& x : s.ended) ended.push_back(x.refused);
  }
  EXPECT_EQ(published, (std::vector<std::uint64_t>{100, 103, 104, 106}));
  EXPECT_EQ(refused, (std::vector<std::pair<std::uint64_t, bool>>{{101, true}, {102, false}, {105, true}}));
  EXPECT_EQ(ended, (std::vector<std::size_t>{2, 1}));
  EXPECT_TRUE(gate.openEpisodes().empty());
  TargetEstimateOutput far = refined();
  far.range_m = 80;
  gate.estimate(far);
  gate.estimate(far);  // an episode no valid estimate ends: summed up at stop
  EXPECT_EQ(gate.openEpisodes(), (std::map<OutputGate::Topic, std::size_t>{{OutputGate::Topic::Estimate, 2}}));
  EXPECT_STREQ(toString(OutputGate::Topic::Estimate), "target_estimate");
}

TEST(OutputGate, TargetListKeepsTheValidEntriesAroundARefusedOne) {
  OutputFullScale fs;
  fs.range_m = 100.0;
  OutputGate gate(fs);
  SurveyTarget far = closedTarget(2);
  far.closest_range_m = 400.0;
  // One step closing three targets, the middle one out of scale: the other two are written.
  auto s = gate.targets({entry(TargetListEntry::State::Closed, closedTarget(1)),
                         entry(TargetListEntry::State::Closed, far),
                         entry(TargetListEntry::State::Closed, closedTarget(3))});
  ASSERT_EQ(s.writes.size(), 2u);
  EXPECT_EQ(s.writes[0].target.id, 1u);
  EXPECT_EQ(s.writes[1].target.id, 3u);
  ASSERT_EQ(s.refused.size(), 1u);
  EXPECT_EQ(s.refused[0].topic, OutputGate::Topic::Target);
  EXPECT_EQ(s.refused[0].target_id, 2u);
  EXPECT_EQ(s.refused[0].what.field, "closest_range");
  EXPECT_TRUE(s.refused[0].episode_start);
  ASSERT_EQ(s.ended.size(), 1u);  // target 3 ended the episode target 2 started
  EXPECT_EQ(s.ended[0].refused, 1u);

  // A refit of target 1 gone out of scale: nothing written (readers keep its last valid values).
  SurveyTarget refit = closedTarget(1);
  refit.dipole.moment.x() = kNaN;
  s = gate.targets({entry(TargetListEntry::State::Closed, refit)});
  EXPECT_TRUE(s.writes.empty());
  ASSERT_EQ(s.refused.size(), 1u);
  EXPECT_EQ(s.refused[0].what.field, "moment.x");
}

TEST(OutputGate, AnOpenEntryClosingOutOfScaleIsWithdrawnAndOneNeverWrittenIsNotDisposed) {
  OutputFullScale fs;
  fs.range_m = 100.0;
  OutputGate gate(fs);
  SurveyTarget open = closedTarget(5);
  open.quality = "open: latest refined estimate";
  SurveyTarget far = open;
  far.closest_range_m = 150.0;

  // Open entries: the far one is refused, the near one written (readers now hold it open).
  auto s = gate.targets({entry(TargetListEntry::State::Open, far)});
  EXPECT_TRUE(s.writes.empty());
  EXPECT_EQ(s.refused.size(), 1u);
  s = gate.targets({entry(TargetListEntry::State::Open, open)});
  ASSERT_EQ(s.writes.size(), 1u);
  EXPECT_EQ(s.writes[0].state, TargetListEntry::State::Open);
  // It closes to an out-of-scale fit: the open entry is disposed rather than left standing.
  SurveyTarget bad = closedTarget(5);
  bad.residual_rms_nT = 1e7;
  s = gate.targets({entry(TargetListEntry::State::Closed, bad)});
  ASSERT_EQ(s.writes.size(), 1u);
  EXPECT_EQ(s.writes[0].state, TargetListEntry::State::Withdrawn);
  EXPECT_EQ(s.writes[0].target.id, 5u);
  EXPECT_EQ(s.writes[0].array_id, 1u);
  EXPECT_EQ(s.refused[0].what.field, "residual_rms");

  // Target 6: every open entry refused, then the localiser withdraws it: nothing to dispose.
  SurveyTarget far6 = far;
  far6.id = 6;
  EXPECT_TRUE(gate.targets({entry(TargetListEntry::State::Open, far6)}).writes.empty());
  TargetListEntry w;
  w.state = TargetListEntry::State::Withdrawn;
  w.target.id = 6;
  s = gate.targets({w});
  EXPECT_TRUE(s.writes.empty());
  EXPECT_TRUE(s.refused.empty());
  // Target 7 written open, then withdrawn by the localiser: the withdrawal passes.
  SurveyTarget open7 = open;
  open7.id = 7;
  EXPECT_EQ(gate.targets({entry(TargetListEntry::State::Open, open7)}).writes.size(), 1u);
  w.target.id = 7;
  s = gate.targets({w});
  ASSERT_EQ(s.writes.size(), 1u);
  EXPECT_EQ(s.writes[0].state, TargetListEntry::State::Withdrawn);
  // ... and a valid close of a held open entry is written as it is.
  SurveyTarget open8 = open;
  open8.id = 8;
  gate.targets({entry(TargetListEntry::State::Open, open8)});
  s = gate.targets({entry(TargetListEntry::State::Closed, closedTarget(8))});
  ASSERT_EQ(s.writes.size(), 1u);
  EXPECT_EQ(s.writes[0].state, TargetListEntry::State::Closed);
  EXPECT_STREQ(toString(OutputGate::Topic::Target), "target");
}

}  // namespace
}  // namespace magtensor
