#include "magtensor/evaluation/evaluation.hpp"

#include <chrono>

namespace magtensor {

IdentificationInput identificationInput(const Scenario& scenario,
                                        const std::vector<SimulatedSample>& samples) {
  IdentificationInput in{Tetrahedron(scenario.nominalPositions()), {}, {}, {}, {}, {}};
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
  return identify(method, identificationInput(scenario, samples), options);
}

CompensationScore scoreCalibration(const Calibration& calibration, const Scenario& scenario,
                                   const std::vector<SimulatedSample>& samples) {
  const Tetrahedron geometry(scenario.nominalPositions());
  std::vector<Mat3> before, after, reference;
  for (const auto& x : selectRange(scenario, samples, scenario.evaluation.score)) {
    before.push_back(geometry.gradient(x.sample.raw));
    after.push_back(compensatedTensor(calibration, geometry, x.sample.raw));
    reference.push_back(x.truth.gradient_ideal);  // §2, §7: score against G_ideal
  }
  return scoreCompensation(before, after, reference);
}

MethodEvaluation evaluateMethod(const std::string& method, const Scenario& scenario,
                                const std::vector<SimulatedSample>& samples,
                                const IdentificationOptions& options) {
  MethodEvaluation out;
  out.name = method;
  try {
    const auto start = std::chrono::steady_clock::now();
    out.calibration = calibrationFor(method, scenario, samples, options);
    out.identify_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    out.score = scoreCalibration(out.calibration, scenario, samples);
    out.ok = true;
  } catch (const IdentificationError& e) {
    out.error = e.what();
  }
  return out;
}

LocalisationReport evaluateLocalisationFor(const std::string& compensation_method,
                                           const Scenario& scenario,
                                           const std::vector<SimulatedSample>& samples,
                                           const IdentificationOptions& options) {
  const Tetrahedron geometry(scenario.nominalPositions());
  LocalisationReport report;
  report.compensation = compensation_method;
  report.compensated = evaluateLocalisation(
      samples, geometry, calibrationFor(compensation_method, scenario, samples, options));
  report.uncompensated = evaluateLocalisation(samples, geometry, Calibration{});
  return report;
}

std::vector<std::string> evaluationMethods() {
  std::vector<std::string> names{"none", "truth"};
  for (const auto& m : identificationMethods()) names.push_back(m);
  return names;
}

}  // namespace magtensor
