// Accuracy on the reference scenario (deploy/scenarios/paper.xml, METHOD §8; issue 5): samples
// within 60 m of the target, after compensation and before it.
#include <gtest/gtest.h>

#include <cstdio>

#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/localisation/localisation_metrics.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

struct Reference {
  Scenario scenario;
  Simulator simulator;
  std::vector<SimulatedSample> samples;
  Reference()
      : scenario(loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml")),
        simulator(scenario),
        samples(simulator.run()) {}
};
const Reference& reference() {
  static const Reference r;
  return r;
}

// What a perfect sensor-level calibration finds (§6).
Calibration exactSensorLevel() {
  Calibration cal;
  cal.method = "exact_sensor_level";
  cal.kind = CalibrationKind::SensorLevel;
  for (int i = 0; i < kSensorCount; ++i)
    cal.sensors[i] = SensorCorrection::inverseOf(reference().simulator.responses()[i]);
  return cal;
}

// The true sensor errors as E, F (§4).
Calibration trueLinearised() {
  std::array<Mat3, kSensorCount> K;
  SensorVectors C;
  for (int i = 0; i < kSensorCount; ++i) {
    K[i] = reference().simulator.responses()[i].M - Mat3::Identity();
    C[i] = reference().simulator.responses()[i].c;
  }
  Calibration cal;
  cal.method = "true_linearised";
  cal.kind = CalibrationKind::Linearised;
  cal.ef = efFromSensorErrors(K, C, reference().simulator.geometry().edgesInverse());
  return cal;
}

void print(const char* name, const LocalisationFigures& f) {
  std::printf("%-34s samples %3zu/%3zu  position median %8.4f %%  p90 %8.4f %%  moment median %8.4f %%  %s\n",
              name, f.samples, f.candidates, f.position_error_median_percent,
              f.position_error_p90_percent, f.moment_error_median_percent, f.refusals.c_str());
}

LocalisationEvaluation evaluate(const Calibration& cal) {
  return evaluateLocalisation(reference().samples, reference().simulator.geometry(), cal);
}

TEST(ReferenceScenario, CompensatedAccuracyMeetsIssueFive) {
  const LocalisationEvaluation ev = evaluate(exactSensorLevel());
  print("sensor-level closed form", ev.closed_form);
  print("sensor-level refined", ev.refined);
  ASSERT_TRUE(ev.background) << ev.background_error;
  std::printf("background %s: (%.3f %.3f %.3f) nT\n", ev.background->note.c_str(),
              ev.background->field_world.x(), ev.background->field_world.y(),
              ev.background->field_world.z());
  // The background comes from the manoeuvre's quiet samples and is within noise of the truth.
  EXPECT_FALSE(ev.background->fallback);
  EXPECT_EQ(ev.background->samples, 400u);
  // Within noise of the truth at the manoeuvre, which includes the target's 0.03 nT there.
  const auto& man = reference().samples.front();
  ASSERT_EQ(man.sample.phase, Phase::CalibrationManoeuvre);
  const Vec3 truth = reference().scenario.environment.field(man.truth.centroid_world);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(std::abs(ev.background->field_world[a] - truth[a]),
              4 * ev.background->standard_error[a]) << "axis " << a;
  }
  // The attitude model agrees (sensor-level calibrated readings: world-constant background).
  EXPECT_TRUE(ev.background->attitude_model);
  const Quat pass_attitude = reference().samples.back().sample.pose.attitude;
  EXPECT_LT((ev.background->worldField(pass_attitude) - truth).norm(), 0.02);

  // Sensor 1 passes (x, 30, 20), x ∈ [−100, 100] m, 250 samples: |x| ≤ ~48 m is within 60 m.
  EXPECT_GT(ev.closed_form.candidates, 100u);
  EXPECT_EQ(ev.closed_form.samples, ev.closed_form.candidates);
  EXPECT_EQ(ev.refined.samples, ev.refined.candidates);
  // Issue 12: no worse than issue 5's figures (closed form 0.078 %, refined 0.017 %).
  EXPECT_LE(ev.closed_form.position_error_median_percent, 0.15);
  EXPECT_LE(ev.refined.position_error_median_percent, 0.03);
  EXPECT_LE(ev.refined.moment_error_median_percent, 0.1);
}

TEST(ReferenceScenario, LinearisedCompensationMeetsIssueFiveWithTheAbsoluteFieldCorrected) {
  // E/F leaves sensor 1's own K_1, C_1 in the absolute field; the background's attitude model
  // removes them (background.hpp). Without that step the same calibration is clearly worse.
  const LocalisationEvaluation ev = evaluate(trueLinearised());
  print("true E/F closed form", ev.closed_form);
  print("true E/F refined", ev.refined);
  ASSERT_TRUE(ev.background) << ev.background_error;
  EXPECT_TRUE(ev.background->attitude_model);
  EXPECT_EQ(ev.closed_form.samples, ev.closed_form.candidates);
  EXPECT_EQ(ev.refined.samples, ev.refined.candidates);
  EXPECT_LE(ev.closed_form.position_error_median_percent, 2.0);
  EXPECT_LE(ev.refined.position_error_median_percent, 0.5);
  EXPECT_LE(ev.refined.moment_error_median_percent, 2.0);

  LocalisationEvaluationOptions plain;
  plain.localiser.correct_absolute_field = false;
  const LocalisationEvaluation uncorrected = evaluateLocalisation(
      reference().samples, reference().simulator.geometry(), trueLinearised(), plain);
  print("true E/F refined, no |B| correction", uncorrected.refined);
  EXPECT_GT(uncorrected.refined.moment_error_median_percent,
            2 * ev.refined.moment_error_median_percent);
}

// The identified calibrations of §6 (identification library), as magtensor-eval applies them.
class IdentifiedCalibration : public ::testing::TestWithParam<const char*> {};

TEST_P(IdentifiedCalibration, MeetsIssueFive) {
  const Calibration cal = calibrationFor(GetParam(), reference().scenario, reference().samples);
  const LocalisationEvaluation ev = evaluate(cal);
  print((std::string(GetParam()) + " closed form").c_str(), ev.closed_form);
  print((std::string(GetParam()) + " refined").c_str(), ev.refined);
  ASSERT_TRUE(ev.background) << ev.background_error;
  EXPECT_FALSE(ev.background->fallback);
  EXPECT_EQ(ev.closed_form.samples, ev.closed_form.candidates);
  EXPECT_EQ(ev.refined.samples, ev.refined.candidates);
  EXPECT_LE(ev.closed_form.position_error_median_percent, 2.0);
  EXPECT_LE(ev.refined.position_error_median_percent, 0.5);
  EXPECT_LE(ev.refined.moment_error_median_percent, 2.0);
  if (std::string(GetParam()) == "sensor-level") {
    // Issue 12: what magtensor-eval reports by default, no worse than issue 5 (0.105 / 0.019 %).
    EXPECT_LE(ev.closed_form.position_error_median_percent, 0.15);
    EXPECT_LE(ev.refined.position_error_median_percent, 0.03);
  }
}
INSTANTIATE_TEST_SUITE_P(ReferenceScenario, IdentifiedCalibration,
                         ::testing::Values("sensor-level", "uniform-field"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (auto& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(ReferenceScenario, UncompensatedIsReportedAndWorse) {
  const LocalisationEvaluation comp = evaluate(exactSensorLevel());
  const LocalisationEvaluation raw = evaluate(Calibration{});
  print("uncompensated closed form", raw.closed_form);
  print("uncompensated refined", raw.refined);
  ASSERT_TRUE(raw.background) << raw.background_error;
  std::printf("uncompensated background %s\n", raw.background->note.c_str());
  // A raw tensor is never near zero (the instrument's own error): the fallback is flagged.
  EXPECT_TRUE(raw.background->fallback);
  EXPECT_EQ(raw.closed_form.candidates, comp.closed_form.candidates);
  // Worse means refused more often, and less accurate where it still answers.
  EXPECT_LT(raw.closed_form.samples, comp.closed_form.samples);
  EXPECT_LT(raw.refined.samples, comp.refined.samples);
  if (raw.closed_form.samples > 0) {
    EXPECT_GT(raw.closed_form.position_error_median_percent,
              comp.closed_form.position_error_median_percent);
  }
  if (raw.refined.samples > 0) {
    EXPECT_GT(raw.refined.position_error_median_percent,
              comp.refined.position_error_median_percent);
  }
  // Without the consistency gates every candidate gets a (bad) closed-form estimate.
  const LocalisationEvaluation ungated =
      evaluateLocalisation(reference().samples, reference().simulator.geometry(), Calibration{},
                           LocalisationEvaluationOptions::withoutConsistencyGates());
  print("uncompensated closed form, ungated", ungated.closed_form);
  print("uncompensated refined, ungated", ungated.refined);
  EXPECT_EQ(ungated.closed_form.samples, ungated.closed_form.candidates);
  EXPECT_GT(ungated.closed_form.position_error_median_percent,
            10 * comp.closed_form.position_error_median_percent);
}

TEST(ReferenceScenario, StreamingLocaliserLearnsTheBackgroundFromTheManoeuvre) {
  // The process's path: no batch background, quiet manoeuvre samples feed the accumulator.
  const Calibration cal = exactSensorLevel();
  const Tetrahedron& g = reference().simulator.geometry();
  LocaliserOptions opt;
  opt.refine = false;
  Localiser loc(g, opt);
  std::size_t quiet = 0, estimates = 0;
  std::vector<double> errors;
  for (const auto& s : reference().samples) {
    const auto out = loc.process(makeObservation(cal, g, s.sample.pose, s.sample.raw));
    quiet += out.background_sample;
    if (out.closed_form) {
      ++estimates;
      const double range = (s.truth.centroid_world - s.truth.targets[0].position).norm();
      if (range <= 60.0)
        errors.push_back((out.closed_form->dipole.position - s.truth.targets[0].position).norm() /
                         range * 100);
    }
  }
  EXPECT_EQ(quiet, 400u);
  ASSERT_TRUE(loc.background());
  EXPECT_GT(estimates, errors.size());  // also beyond 60 m, within the 150 m gate
  EXPECT_LE(quantile(errors, 0.5), 2.0);
}

}  // namespace
}  // namespace magtensor

namespace magtensor {
namespace {

// Issue 12: every refinement solver reaches the same accuracy on the reference pass (the
// comparison in common/localisation/README.md).
class EverySolver : public ::testing::TestWithParam<RefinementSolver> {};

TEST_P(EverySolver, MeetsTheReferenceAccuracy) {
  LocalisationEvaluationOptions opt;
  opt.localiser.refinement.solver = GetParam();
  const LocalisationEvaluation ev = evaluateLocalisation(
      reference().samples, reference().simulator.geometry(), exactSensorLevel(), opt);
  print((std::string(toString(GetParam())) + " refined").c_str(), ev.refined);
  std::printf("%s: %zu of %zu refinements converged, median %.1f iterations\n", toString(GetParam()),
              ev.refinements_converged, ev.refinements, ev.refinement_iterations_median);
  EXPECT_EQ(ev.refined.samples, ev.refined.candidates);
  EXPECT_LE(ev.refined.position_error_median_percent, 0.03);
  EXPECT_EQ(ev.refinements_converged, ev.refinements);
}
INSTANTIATE_TEST_SUITE_P(ReferenceScenario, EverySolver,
                         ::testing::Values(RefinementSolver::EigenLevenbergMarquardt,
                                           RefinementSolver::Ceres, RefinementSolver::Ipopt),
                         [](const auto& info) {
                           std::string n = toString(info.param);
                           for (auto& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace magtensor
