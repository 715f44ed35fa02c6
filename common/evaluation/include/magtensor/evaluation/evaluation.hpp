#pragma once
// The offline chain in one process: simulate, identify, compensate, score (issue 2/3).
// Shared by magtensor-eval and the accuracy tests so both measure the same thing.
#include <optional>
#include <string>
#include <vector>

#include "magtensor/core/calibration.hpp"
#include "magtensor/core/metrics.hpp"
#include "magtensor/evaluation/floor.hpp"
#include "magtensor/evaluation/reradiation.hpp"
#include "magtensor/identification/identify.hpp"
#include "magtensor/localisation/localisation_metrics.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

struct MethodEvaluation {
  std::string name;
  bool ok = false;
  std::string error;  // why the method could not run, when !ok
  Calibration calibration;
  CompensationScore score;
  double identify_ms = 0.0;
  std::optional<CramerRaoFloor> floor;  // §10, for the methods cramerRaoFloor() covers
};

// Identification input of a simulated run, following the scenario's evaluation plan.
IdentificationInput identificationInput(const Scenario& scenario,
                                        const std::vector<SimulatedSample>& samples);

// The calibration a method yields: "none" (no correction), "truth" (true sensor errors
// converted to E, F by §4) or any name of identificationMethods().
Calibration calibrationFor(const std::string& method, const Scenario& scenario,
                           const std::vector<SimulatedSample>& samples,
                           const IdentificationOptions& options = {});

// Scores a calibration on the scenario's score range against G_ideal (§7).
CompensationScore scoreCalibration(const Calibration& calibration, const Scenario& scenario,
                                   const std::vector<SimulatedSample>& samples);

// calibrationFor + scoreCalibration, catching identification errors into `error`.
MethodEvaluation evaluateMethod(const std::string& method, const Scenario& scenario,
                                const std::vector<SimulatedSample>& samples,
                                const IdentificationOptions& options = {});

// Issue 5: localisation figures after the given compensation and without any.
struct LocalisationReport {
  std::string compensation;  // method whose calibration was applied
  std::optional<RangeModel> range_model;  // §10 re-radiation correction applied after it, if any
  LocalisationEvaluation compensated;
  LocalisationEvaluation uncompensated;
};
// The calibration comes from calibrationFor(compensation_method, ...). With a range model
// (sensor-level calibrations only) the corrected readings also get correctReRadiation.
LocalisationReport evaluateLocalisationFor(const std::string& compensation_method,
                                           const Scenario& scenario,
                                           const std::vector<SimulatedSample>& samples,
                                           const IdentificationOptions& options = {},
                                           const std::optional<RangeModel>& range_model = {});

// "none", "truth", identificationMethods(), then the §10 baseline "tolles-lawson".
std::vector<std::string> evaluationMethods();

}  // namespace magtensor
