// Issue 12: several targets along a survey (deploy/scenarios/targets.xml) and the 100 Hz
// reference pass. Truth scores the estimates, never feeds them.
#include <gtest/gtest.h>

#include <algorithm>

#include <cstdio>

#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/localisation/localisation_metrics.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

struct SurveyRun {
  Scenario scenario;
  std::vector<SimulatedSample> samples;
  LocalisationEvaluation ev;
};

// What magtensor-eval reports for the scenario: identified sensor-level compensation.
SurveyRun evaluate(Scenario scenario) {
  SurveyRun r{std::move(scenario), {}, {}};
  r.samples = Simulator(r.scenario).run();
  r.ev = evaluateLocalisationFor("sensor-level", r.scenario, r.samples).compensated;
  return r;
}

const SurveyRun& targets() {
  static const SurveyRun r = evaluate(loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/targets.xml"));
  return r;
}

void printTargets(const LocalisationEvaluation& ev) {
  for (const auto& t : ev.targets)
    std::printf("entry %u samples %llu-%llu at (%.2f %.2f %.2f) range %.1f m: %s\n", t.id,
                static_cast<unsigned long long>(t.first_index), static_cast<unsigned long long>(t.last_index),
                t.dipole.position.x(), t.dipole.position.y(), t.dipole.position.z(), t.closest_range_m,
                t.quality.c_str());
}

TEST(MultiTargetSurvey, EveryStandaloneTargetIsFoundWithinOnePercentOfRange) {
  const SurveyRun& r = targets();
  printTargets(r.ev);
  ASSERT_EQ(r.ev.true_targets.size(), 5u);
  // T1–T3 stand alone (scenario file): each found by a confident entry within 1 % of range,
  // with its own samples, a covariance and a per-sample median well inside 1 %.
  for (std::size_t k = 0; k < 3; ++k) {
    const TrueTargetFigures& f = r.ev.true_targets[k];
    SCOPED_TRACE("true target " + std::to_string(k + 1));
    EXPECT_TRUE(f.found);
    EXPECT_LE(f.entry_error_percent, 1.0);
    // With the other entries' fields subtracted (refineJointly) far better than that.
    EXPECT_LE(f.entry_error_percent, 0.1);
    EXPECT_LE(f.refined.position_error_median_percent, 0.2);
    ASSERT_GE(f.entry, 1u);
    const SurveyTarget& t = r.ev.targets[f.entry - 1];
    EXPECT_TRUE(t.confident()) << t.quality;
    EXPECT_FALSE(t.overlapping);
    EXPECT_GT(t.samples, 100u);
    EXPECT_LE(t.first_index, t.last_index);
    EXPECT_GT(t.position_sigma_m.minCoeff(), 0.0);
    EXPECT_LT(t.position_sigma_m.maxCoeff(), 0.01 * t.closest_range_m);
    // The entry's samples are the ones passing this target (its closest approach inside).
    const auto& cpa = r.samples[t.first_index + (t.last_index - t.first_index) / 2];
    EXPECT_LT((cpa.truth.centroid_world - f.truth.position).norm(), 3 * f.closest_range_m);
  }
  // Three different entries.
  EXPECT_NE(r.ev.true_targets[0].entry, r.ev.true_targets[1].entry);
  EXPECT_NE(r.ev.true_targets[1].entry, r.ev.true_targets[2].entry);
}

TEST(MultiTargetSurvey, OverlappingTargetsAreFlaggedNeverOneConfidentWrongPosition) {
  const SurveyRun& r = targets();
  // No confident entry anywhere that is not within 1 % of a true target.
  EXPECT_EQ(r.ev.confident_wrong, 0u);
  // T4 and T5 are 15 m apart: whatever entries cover them are flagged, with the reason.
  const Vec3 pair = 0.5 * (r.ev.true_targets[3].truth.position + r.ev.true_targets[4].truth.position);
  std::size_t flagged = 0;
  for (const auto& t : r.ev.targets) {
    if ((t.dipole.position - pair).norm() > 60.0) continue;
    EXPECT_FALSE(t.confident()) << "entry " << t.id << " confident near the overlapping pair";
    EXPECT_TRUE(t.overlapping) << t.quality;
    EXPECT_NE(t.quality.find("overlapping fields"), std::string::npos) << t.quality;
    ++flagged;
  }
  EXPECT_GE(flagged, 1u);
  EXPECT_FALSE(r.ev.true_targets[3].found);
  EXPECT_FALSE(r.ev.true_targets[4].found);
  EXPECT_TRUE(r.ev.true_targets[3].entry_overlapping);
  EXPECT_TRUE(r.ev.true_targets[4].entry_overlapping);
}

// Inside the flagged anomaly a joint two-dipole fit explains the readings where one dipole
// cannot (issue 12): the pair is listed as two entries, each within 1 % of its true target's
// closest range, still flagged (never confident), naming each other.
TEST(MultiTargetSurvey, TheOverlappingPairIsResolvedIntoTwoFlaggedEntriesByAJointFit) {
  const SurveyRun& r = targets();
  for (const std::size_t k : {std::size_t{3}, std::size_t{4}}) {
    const TrueTargetFigures& f = r.ev.true_targets[k];
    SCOPED_TRACE("true target " + std::to_string(k + 1));
    const auto e = std::find_if(r.ev.targets.begin(), r.ev.targets.end(),
                                [&](const SurveyTarget& t) { return t.id == f.entry; });
    ASSERT_NE(e, r.ev.targets.end());
    EXPECT_LE(f.entry_error_percent, 1.0);
    EXPECT_NE(e->pair_with, 0u) << e->quality;
    EXPECT_TRUE(e->overlapping);
    EXPECT_FALSE(e->confident());
    EXPECT_NE(e->quality.find("resolved into two dipoles"), std::string::npos) << e->quality;
    // Clearly better than one dipole: the residual the pair replaced is ≥ 5× larger.
    EXPECT_GE(e->single_residual_rms_nT, 5.0 * e->residual_rms_nT);
  }
  EXPECT_NE(r.ev.true_targets[3].entry, r.ev.true_targets[4].entry);
}

TEST(MultiTargetSurvey, TheReferencePassIsOneConfidentTarget) {
  static const SurveyRun r = evaluate(loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml"));
  printTargets(r.ev);
  ASSERT_EQ(r.ev.targets.size(), 1u);
  EXPECT_TRUE(r.ev.targets[0].confident()) << r.ev.targets[0].quality;
  EXPECT_TRUE(r.ev.true_targets[0].found);
  EXPECT_LE(r.ev.true_targets[0].entry_error_percent, 0.05);
}

// The reference pass at 100 Hz: same track (0.08 m per sample instead of 0.8 m).
Scenario reference100Hz() {
  Scenario s = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml");
  s.sample_rate_hz = 100.0;
  for (auto& seg : s.segments)
    if (seg.name == "pass") seg.samples = 2501;
  return s;
}

void expectConvergedAndAccurate(const LocalisationEvaluation& ev, const char* name) {
  std::printf("%s: %zu refinements, %zu converged, median %.1f iterations (max %d); closed form "
              "median %.4f %%, refined median %.4f %% (%zu/%zu)\n",
              name, ev.refinements, ev.refinements_converged, ev.refinement_iterations_median,
              ev.refinement_iterations_max, ev.closed_form.position_error_median_percent,
              ev.refined.position_error_median_percent, ev.refined.samples, ev.refined.candidates);
  ASSERT_GT(ev.refinements, 100u);
  EXPECT_GE(static_cast<double>(ev.refinements_converged), 0.99 * static_cast<double>(ev.refinements));
  EXPECT_EQ(ev.refined.samples, ev.refined.candidates);
  EXPECT_LE(ev.closed_form.position_error_median_percent, 0.15);
  EXPECT_LE(ev.refined.position_error_median_percent, 0.03);
}

TEST(SensorRate, RefinementConvergesInAtLeast99PercentOfSolvesAt10And100Hz) {
  const SurveyRun r10 = evaluate(loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml"));
  expectConvergedAndAccurate(r10.ev, "10 Hz");
  const SurveyRun r100 = evaluate(reference100Hz());
  expectConvergedAndAccurate(r100.ev, "100 Hz");
  // The same geometry: at 100 Hz ten times the samples score.
  EXPECT_GT(r100.ev.refined.candidates, 9 * r10.ev.refined.candidates);
}

}  // namespace
}  // namespace magtensor
