#include "magtensor/evaluation/evaluation.hpp"

#include <chrono>
#include <stdexcept>

#include "magtensor/evaluation/tolles_lawson.hpp"

namespace magtensor {

IdentificationInput identificationInput(const Scenario& scenario,
                                        const std::vector<SimulatedSample>& samples) {
  IdentificationInput in{Tetrahedron(scenario.nominalPositions()), {}, {}, {}, {}, {}, 0.0, {}};
  const auto& plan = scenario.evaluation;
  if (plan.manoeuvre_segment) {
    const Segment& seg = scenario.segment(*plan.manoeuvre_segment);
    for (const auto& x : selectRange(scenario, samples, {seg.name, 0, seg.samples})) {
      in.manoeuvre.push_back(x.sample.raw);
      in.manoeuvre_attitude.push_back(x.sample.pose.attitude);
    }
  }
  if (plan.target_window)
    for (const auto& x : selectRange(scenario, samples, *plan.target_window))
      in.target_window.push_back(x.sample.raw);
  // Every scenario states its background field; a survey would take it from a geomagnetic model.
  in.earth_field_world = scenario.environment.earth_field;
  in.ranges = scenario.error_ranges;
  in.sample_period_s = 1.0 / scenario.sample_rate_hz;  // §10: the manoeuvre is one contiguous segment
  return in;
}

namespace {

// "truth": the scenario's true sensor errors converted to E, F by §4 (with the instrument's
// nominal A⁻¹, the same matrix the difference algorithm uses; see the core issue's notes).
Calibration truthCalibration(const Scenario& scenario) {
  std::array<Mat3, kSensorCount> K;
  SensorVectors C;
  for (int i = 0; i < kSensorCount; ++i) {
    K[i] = errorMatrixK(scenario.sensors[i].errors);
    C[i] = errorOffsetC(scenario.sensors[i].errors);
  }
  Calibration cal;
  cal.method = "truth";
  cal.kind = CalibrationKind::Linearised;
  cal.ef = efFromSensorErrors(K, C, Tetrahedron(scenario.nominalPositions()).edgesInverse());
  cal.rank = kEfParameterCount;
  cal.parameter_count = kEfParameterCount;
  cal.solver_status = "not identified: true parameters of the scenario";
  return cal;
}

}  // namespace

Calibration calibrationFor(const std::string& method, const Scenario& scenario,
                           const std::vector<SimulatedSample>& samples,
                           const IdentificationOptions& options) {
  if (method == "none") {
    Calibration cal;
    cal.method = "none";
    cal.solver_status = "no correction";
    return cal;
  }
  if (method == "truth") return truthCalibration(scenario);
  if (method == "tolles-lawson")
    throw IdentificationError("tolles-lawson is an evaluator baseline, not a calibration: it cannot be applied elsewhere");
  return identify(method, identificationInput(scenario, samples), options);
}

CompensationScore scoreCalibration(const Calibration& calibration, const Scenario& scenario,
                                   const std::vector<SimulatedSample>& samples) {
  const Tetrahedron geometry(scenario.nominalPositions());
  std::vector<Mat3> before, after, reference;
  const SampleRange& score = scenario.evaluation.score;
  // §10: eddy terms need the stream: run the filter from the start of the scored segment.
  EddyFilter filter;
  const std::size_t warm_up = calibration.hasEddy() ? score.first : 0;
  const auto range = selectRange(scenario, samples, {score.segment, score.first - warm_up, score.count + warm_up});
  for (std::size_t k = 0; k < range.size(); ++k) {
    const auto& x = range[k];
    const Mat3 g = compensatedTensor(calibration, geometry, x.sample.raw, filter, x.sample.sequence);
    if (k < warm_up) continue;
    before.push_back(geometry.gradient(x.sample.raw));
    after.push_back(g);
    reference.push_back(x.truth.gradient_ideal);  // §2, §7: score against G_ideal
  }
  return scoreCompensation(before, after, reference);
}

namespace {

// §10 baseline: fitted and applied here (not a Calibration); scored like the others.
MethodEvaluation evaluateTollesLawson(const Scenario& scenario, const std::vector<SimulatedSample>& samples) {
  MethodEvaluation out;
  out.name = "tolles-lawson";
  try {
    const auto start = std::chrono::steady_clock::now();
    const TollesLawsonFit fit = fitTollesLawson(identificationInput(scenario, samples));
    out.identify_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    Calibration& c = out.calibration;
    c.method = out.name;
    c.rank = c.parameter_count = kSensorCount * 21;
    c.residual_rms = fit.residual_rms;
    c.samples_used = fit.samples_used;
    c.solver_status = "ridge least squares (lambda " + std::to_string(fit.ridge) +
                      " on the unit-diagonal normal matrix); residual is the vector misfit in nT";
    const Tetrahedron geometry(scenario.nominalPositions());
    const SampleRange& score = scenario.evaluation.score;
    const auto range = selectRange(scenario, samples, {score.segment, 0, score.first + score.count});
    std::vector<SensorVectors> raw;
    for (const auto& x : range) raw.push_back(x.sample.raw);
    const std::vector<Mat3> g = compensateTollesLawson(fit, geometry, raw);
    std::vector<Mat3> before, after, reference;
    for (std::size_t k = score.first; k < range.size(); ++k) {
      before.push_back(geometry.gradient(range[k].sample.raw));
      after.push_back(g[k]);
      reference.push_back(range[k].truth.gradient_ideal);
    }
    out.score = scoreCompensation(before, after, reference);
    out.floor = tollesLawsonFloor(fit, scenario, samples);  // §10 closed-form covariance
    out.ok = true;
  } catch (const IdentificationError& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace

MethodEvaluation evaluateMethod(const std::string& method, const Scenario& scenario,
                                const std::vector<SimulatedSample>& samples,
                                const IdentificationOptions& options) {
  if (method == "tolles-lawson") return evaluateTollesLawson(scenario, samples);
  MethodEvaluation out;
  out.name = method;
  try {
    const auto start = std::chrono::steady_clock::now();
    out.calibration = calibrationFor(method, scenario, samples, options);
    out.identify_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    out.score = scoreCalibration(out.calibration, scenario, samples);
    out.floor = cramerRaoFloor(method, out.calibration, scenario, samples);
    out.ok = true;
  } catch (const IdentificationError& e) {
    out.error = e.what();
  }
  return out;
}

LocalisationReport evaluateLocalisationFor(const std::string& compensation_method,
                                           const Scenario& scenario,
                                           const std::vector<SimulatedSample>& samples,
                                           const IdentificationOptions& options,
                                           const std::optional<RangeModel>& range_model) {
  const Tetrahedron geometry(scenario.nominalPositions());
  LocalisationReport report;
  report.compensation = compensation_method;
  report.range_model = range_model;
  Calibration cal = calibrationFor(compensation_method, scenario, samples, options);
  if (range_model && cal.kind != CalibrationKind::SensorLevel)
    throw std::invalid_argument("a range model corrects sensor-level readings; '" +
                                compensation_method + "' does not correct each sensor");
  if (cal.hasEddy() || range_model) {
    // §10: the eddy terms need the stream. Run the filter over every segment in order (restarted
    // at segment boundaries, where the pose jumps) and hand localisation readings that the static
    // part of the calibration maps exactly onto the eddy-corrected fields:
    // raw'_i = o_i + M_i⁻¹ B̂_i, so M_i (raw'_i − o_i) = B̂_i. The range model's re-radiation
    // correction is applied to B̂ the same way.
    std::vector<SimulatedSample> streamed = samples;
    EddyFilter filter;
    for (std::size_t k = 0; k < streamed.size(); ++k) {
      if (k > 0 && streamed[k].segment_index != streamed[k - 1].segment_index) filter.reset();
      SensorVectors b = filter.correct(cal, samples[k].sample.raw, samples[k].sample.sequence);
      if (range_model) b = correctReRadiation(*range_model, geometry, b);
      for (int i = 0; i < kSensorCount; ++i)
        streamed[k].sample.raw[i] = cal.sensors[i].offset + cal.sensors[i].M.partialPivLu().solve(b[i]);
    }
    cal.eddy_sample_period_s = 0.0;
    report.compensated = evaluateLocalisation(streamed, geometry, cal);
  } else {
    report.compensated = evaluateLocalisation(samples, geometry, cal);
  }
  report.uncompensated = evaluateLocalisation(samples, geometry, Calibration{});
  return report;
}

std::vector<std::string> evaluationMethods() {
  std::vector<std::string> names{"none", "truth"};
  for (const auto& m : identificationMethods()) names.push_back(m);
  names.push_back("tolles-lawson");  // §10 baseline (evaluator only)
  return names;
}

}  // namespace magtensor
