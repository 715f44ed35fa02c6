// magtensor-localisation's logic without DDS: the stream the compensator and the acquisition
// publish for the reference scenario (manoeuvre before any calibration, then the pass).
#include "localisation.hpp"
#include "output_check.hpp"

#include <cstdio>

#include <gtest/gtest.h>

#include "magtensor/scenario/scenario_xml.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {
namespace {

struct Stream {
  Scenario scenario = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml");
  Simulator simulator{scenario};
  std::vector<SimulatedSample> samples = simulator.run();
  Calibration calibration;  // exact sensor-level (what a perfect §6 calibration finds)
  Stream() {
    calibration.method = "exact";
    calibration.kind = CalibrationKind::SensorLevel;
    calibration.version = 1;
    for (int i = 0; i < kSensorCount; ++i)
      calibration.sensors[i] = SensorCorrection::inverseOf(simulator.responses()[i]);
  }
  // What the compensator publishes for sample k (compensation.cpp does the same).
  TensorInput tensor(std::size_t k, const Calibration* cal) const {
    const RawSample& s = samples[k].sample;
    TensorInput t;
    t.array_id = s.array_id;
    t.sequence = s.sequence;
    t.source_timestamp_ns = s.timestamp_ns;
    t.raw_gradient = simulator.geometry().gradient(s.raw);
    t.compensated_valid = cal != nullptr;
    if (cal) {
      t.compensated = compensatedTensor(*cal, simulator.geometry(), s.raw);
      t.calibrated_field = calibratedField(*cal, s.raw);
      t.calibration_version = cal->version;
    } else {
      t.calibrated_field = s.raw[0];
    }
    return t;
  }
  NavigationInput navigation(std::size_t k) const {
    const RawSample& s = samples[k].sample;
    return NavigationInput{s.array_id, s.sequence, s.timestamp_ns, s.pose};
  }
};
const Stream& stream() {
  static const Stream s;
  return s;
}

LocalisationSettings settings() {
  LocalisationSettings s;
  s.array_id = stream().scenario.array_id;
  s.positions = stream().scenario.nominalPositions();
  s.localiser.refinement.noise_nT = stream().scenario.noise_nT;
  return s;
}

TEST(LocalisationComponent, LearnsTheBackgroundAfterTheCalibrationAndPublishesAtTheRate) {
  const Stream& st = stream();
  TargetLocaliser loc(settings());
  std::vector<TargetEstimateOutput> published;
  std::size_t uncompensated = 0;
  const std::size_t manoeuvre = st.scenario.segment("manoeuvre").samples;
  for (std::size_t k = 0; k < st.samples.size(); ++k) {
    if (k == manoeuvre) {
      // The identifier publishes after the manoeuvre: the history is compensated with it.
      ASSERT_FALSE(loc.offerCalibration(st.calibration, st.scenario.array_id));
      EXPECT_EQ(loc.quietSamples(), manoeuvre);
    }
    const Calibration* cal = k < manoeuvre ? nullptr : &st.calibration;
    // Navigation before the tensor for even samples, after it for odd ones.
    LocalisationStep a = k % 2 ? loc.offerTensor(st.tensor(k, cal)) : loc.offerNavigation(st.navigation(k));
    EXPECT_FALSE(a.publish || a.no_estimate || a.rejected) << "sample " << k << " processed unpaired";
    LocalisationStep b = k % 2 ? loc.offerNavigation(st.navigation(k)) : loc.offerTensor(st.tensor(k, cal));
    EXPECT_FALSE(b.rejected) << b.rejected->message;
    if (b.no_estimate && b.no_estimate->find("uncompensated") == 0) ++uncompensated;
    if (b.publish) published.push_back(*b.publish);
  }
  EXPECT_EQ(uncompensated, manoeuvre);
  ASSERT_TRUE(loc.background());
  EXPECT_EQ(loc.background()->samples, manoeuvre);

  // 10 Hz, one estimate a second while the target is within the 150 m gate.
  ASSERT_GE(published.size(), 10u);
  for (std::size_t i = 1; i < published.size(); ++i)
    EXPECT_GE(published[i].last_timestamp_ns - published[i - 1].last_timestamp_ns, 1'000'000'000);
  std::size_t refined_near = 0;
  for (const auto& e : published) {
    const auto& s = st.samples[e.last_sequence];  // sequence = global sample index
    ASSERT_EQ(s.sample.sequence, e.last_sequence);
    const double range = (s.truth.centroid_world - s.truth.targets[0].position).norm();
    EXPECT_EQ(e.calibration_version, 1u);
    EXPECT_EQ(e.target_id, published.front().target_id);  // one pass, one target
    if (e.kind == "refined" && range <= 60.0) {
      ++refined_near;
      EXPECT_LT((e.dipole.position - s.truth.targets[0].position).norm() / range, 0.005);
      EXPECT_GT(e.quality, 0.7);
      EXPECT_GT(e.position_covariance.trace(), 0.0);
      EXPECT_LE(e.first_sequence, e.last_sequence);
      // 16 m of track at the reference 0.8 m spacing: 20 samples.
      EXPECT_EQ(e.last_sequence - e.first_sequence + 1, 20u);
    }
  }
  EXPECT_GE(refined_near, 8u);
}

// The target list (issue 12): the reference pass is one anomaly, written open while it lasts
// and closed once the track has left it, as one confident target at the true position.
TEST(LocalisationComponent, TheReferencePassGivesOneOpenThenClosedConfidentTarget) {
  const Stream& st = stream();
  TargetLocaliser loc(settings());
  std::vector<TargetListEntry> entries;
  const std::size_t manoeuvre = st.scenario.segment("manoeuvre").samples;
  for (std::size_t k = 0; k < st.samples.size(); ++k) {
    if (k == manoeuvre) ASSERT_FALSE(loc.offerCalibration(st.calibration, st.scenario.array_id));
    const Calibration* cal = k < manoeuvre ? nullptr : &st.calibration;
    loc.offerNavigation(st.navigation(k));
    const LocalisationStep step = loc.offerTensor(st.tensor(k, cal));
    entries.insert(entries.end(), step.targets.begin(), step.targets.end());
  }
  const auto at_end = loc.finishTargets();  // the pass may end inside the anomaly
  entries.insert(entries.end(), at_end.begin(), at_end.end());

  std::size_t open = 0, closed = 0;
  std::uint64_t last_open = 0;
  for (const auto& e : entries) {
    ASSERT_NE(e.state, TargetListEntry::State::Withdrawn) << "target " << e.target.id;
    EXPECT_EQ(e.target.id, 1u);
    if (e.state == TargetListEntry::State::Open) {
      EXPECT_EQ(closed, 0u) << "open entry after the close";
      EXPECT_GE(e.target.last_index, last_open);
      last_open = e.target.last_index;
      ++open;
      continue;
    }
    ++closed;
    const SurveyTarget& t = e.target;
    const Dipole& truth = st.samples.front().truth.targets[0];
    EXPECT_TRUE(t.confident()) << t.quality;
    EXPECT_FALSE(t.overlapping);
    EXPECT_EQ(t.overlap_reasons, 0u);
    EXPECT_LT((t.dipole.position - truth.position).norm() / t.closest_range_m, 0.001);
    EXPECT_GT((t.covariance.block<3, 3>(0, 0).trace()), 0.0);
    EXPECT_LE(t.first_index, t.last_index);
    EXPECT_EQ(e.calibration_version, 1u);
  }
  // Open entries at most once a second of the ~20 s anomaly; one close.
  EXPECT_GE(open, 5u);
  EXPECT_LE(open, 40u);
  EXPECT_EQ(closed, 1u);
  ASSERT_EQ(loc.targetList().size(), 1u);
}

TEST(LocalisationComponent, PairsByTimestampAcrossLagsAndRestartedSequences) {
  const Stream& st = stream();
  TargetLocaliser loc(settings());
  // All navigation of 300 samples before any tensor (fast pace, compensator lagging): every
  // sample still pairs.
  std::size_t paired = 0;
  for (std::size_t k = 0; k < 300; ++k) EXPECT_FALSE(loc.offerNavigation(st.navigation(k)).no_estimate);
  for (std::size_t k = 0; k < 300; ++k) paired += loc.offerTensor(st.tensor(k, nullptr)).no_estimate.has_value();
  EXPECT_EQ(paired, 300u);
  EXPECT_EQ(loc.historySize(), 300u);
  // A left-over navigation state of the same sequence but another time does not pair.
  NavigationInput stale = st.navigation(5);
  stale.timestamp_ns -= 1'000'000'000;
  loc.offerNavigation(stale);
  EXPECT_FALSE(loc.offerTensor(st.tensor(5, nullptr)).no_estimate);  // waits for its partner
  EXPECT_TRUE(loc.offerNavigation(st.navigation(5)).no_estimate);
  EXPECT_EQ(loc.historySize(), 301u);
}

TEST(LocalisationComponent, ASourceRestartIsNotMistakenForOldSamples) {
  // The acquisition restarts (or a recording is replayed): sequences and source times start
  // again. The second run must be localised like the first, not ignored until its times pass
  // the first run's last publication.
  const Stream& st = stream();
  TargetLocaliser loc(settings());
  const std::size_t manoeuvre = st.scenario.segment("manoeuvre").samples;
  std::size_t published[2] = {0, 0}, restarts[2] = {0, 0};
  for (int run = 0; run < 2; ++run)
    for (std::size_t k = 0; k < st.samples.size(); ++k) {
      if (run == 0 && k == manoeuvre) {
        ASSERT_FALSE(loc.offerCalibration(st.calibration, st.scenario.array_id));
      }
      const Calibration* cal = run == 0 && k < manoeuvre ? nullptr : &st.calibration;
      loc.offerNavigation(st.navigation(k));
      const LocalisationStep step = loc.offerTensor(st.tensor(k, cal));
      published[run] += step.publish.has_value();
      restarts[run] += step.source_restarted.has_value();
    }
  EXPECT_EQ(restarts[0], 0u);
  EXPECT_EQ(restarts[1], 1u);  // reported once, at the first sample of the second run
  ASSERT_GE(published[0], 10u);
  EXPECT_EQ(published[1], published[0]);
}

TEST(LocalisationComponent, RefusesOtherArraysStaleCalibrationsAndBadInput) {
  const Stream& st = stream();
  TargetLocaliser loc(settings());
  auto rej = loc.offerCalibration(st.calibration, st.scenario.array_id + 1);
  ASSERT_TRUE(rej);
  EXPECT_EQ(rej->reason, "calibration_other_array");
  ASSERT_FALSE(loc.offerCalibration(st.calibration, st.scenario.array_id));
  rej = loc.offerCalibration(st.calibration, st.scenario.array_id);
  ASSERT_TRUE(rej);
  EXPECT_EQ(rej->reason, "calibration_not_newer");

  TensorInput t = st.tensor(500, &st.calibration);
  t.array_id += 1;
  auto step = loc.offerTensor(t);
  ASSERT_TRUE(step.rejected);
  EXPECT_EQ(step.rejected->reason, "tensor_other_array");
  t = st.tensor(500, &st.calibration);
  t.compensated(0, 0) = std::nan("");
  step = loc.offerTensor(t);
  ASSERT_TRUE(step.rejected);
  EXPECT_EQ(step.rejected->reason, "tensor_not_finite");
  NavigationInput n = st.navigation(500);
  n.pose.attitude.coeffs() *= 2.0;
  step = loc.offerNavigation(n);
  ASSERT_TRUE(step.rejected);
  EXPECT_EQ(step.rejected->reason, "navigation_invalid");

  // A compensated pass sample without any quiet sample seen: no estimate, and why.
  loc.offerNavigation(st.navigation(500));
  step = loc.offerTensor(st.tensor(500, &st.calibration));
  ASSERT_TRUE(step.no_estimate);
  EXPECT_NE(step.no_estimate->find("no background"), std::string::npos) << *step.no_estimate;
}


// The output full scale (issue 10) on the reference pass: with the range full scale at 60 m the
// estimates made farther out are refused, every one within it is published exactly as made, and
// the target closes as usual; with the shipped defaults nothing is refused.
struct PassOutputs {
  std::vector<TargetEstimateOutput> estimates;
  std::vector<std::vector<TargetListEntry>> target_steps;
};
PassOutputs runPass() {
  const Stream& st = stream();
  TargetLocaliser loc(settings());
  PassOutputs out;
  const std::size_t manoeuvre = st.scenario.segment("manoeuvre").samples;
  for (std::size_t k = 0; k < st.samples.size(); ++k) {
    if (k == manoeuvre) {
      EXPECT_FALSE(loc.offerCalibration(st.calibration, st.scenario.array_id));
    }
    loc.offerNavigation(st.navigation(k));
    const LocalisationStep step = loc.offerTensor(st.tensor(k, k < manoeuvre ? nullptr : &st.calibration));
    if (step.publish) out.estimates.push_back(*step.publish);
    if (!step.targets.empty()) out.target_steps.push_back(step.targets);
  }
  out.target_steps.push_back(loc.finishTargets());
  return out;
}

TEST(LocalisationComponent, EstimatesBeyondTheFullScaleAreRefusedAndTheValidOnesAroundThemPublished) {
  const PassOutputs pass = runPass();
  OutputGate defaults{OutputFullScale{}};
  for (const auto& e : pass.estimates) EXPECT_TRUE(defaults.estimate(e).publish) << e.last_sequence;
  for (const auto& step : pass.target_steps) {
    const auto s = defaults.targets(step);
    EXPECT_TRUE(s.refused.empty());
    EXPECT_EQ(s.writes.size(), step.size());
  }

  OutputFullScale small;
  small.range_m = 60.0;
  OutputGate gate(small);
  std::size_t refused = 0, published = 0, episodes = 0, ended = 0;
  for (const auto& e : pass.estimates) {
    const auto s = gate.estimate(e);
    if (e.range_m > small.range_m) {
      ASSERT_FALSE(s.publish) << "estimate at " << e.range_m << " m published";
      ASSERT_EQ(s.refused.size(), 1u);
      EXPECT_EQ(s.refused[0].what.field, "range");
      EXPECT_EQ(s.refused[0].last_sequence, e.last_sequence);
      episodes += s.refused[0].episode_start;
      ++refused;
    } else {
      EXPECT_TRUE(s.publish) << "estimate at " << e.range_m << " m refused";
      ++published;
    }
    for (const auto& x : s.ended) ended += x.refused;
  }
  // The pass comes in from beyond 40 m and leaves again: refusals on both sides of the valid ones.
  EXPECT_GE(published, 5u);
  EXPECT_GE(refused, 4u);
  EXPECT_EQ(episodes, 2u);
  EXPECT_GT(pass.estimates.front().range_m, small.range_m);
  EXPECT_GT(pass.estimates.back().range_m, small.range_m);
  EXPECT_GT(ended, 0u);

  std::size_t open_refused = 0, open_written = 0;
  std::vector<TargetListEntry> closed;
  for (const auto& step : pass.target_steps) {
    const auto s = gate.targets(step);
    for (const auto& r : s.refused) {
      EXPECT_EQ(r.what.field, "closest_range");
      ++open_refused;
    }
    for (const auto& w : s.writes) {
      ASSERT_NE(w.state, TargetListEntry::State::Withdrawn);
      if (w.state == TargetListEntry::State::Open) {
        EXPECT_LE(w.target.closest_range_m, small.range_m);
        ++open_written;
      } else {
        closed.push_back(w);
      }
    }
  }
  EXPECT_GT(open_refused, 0u);
  EXPECT_GT(open_written, 0u);
  ASSERT_EQ(closed.size(), 1u);
  EXPECT_TRUE(closed[0].target.confident()) << closed[0].target.quality;
  std::printf("range full scale %.0f m: %zu estimates published, %zu refused in %zu episodes; target list: %zu open "
              "entries written, %zu refused, closed at %.1f m\n",
              small.range_m, published, refused, episodes, open_written, open_refused,
              closed[0].target.closest_range_m);
}

}  // namespace
}  // namespace magtensor
