// magtensor-eval: simulate, identify, compensate and score in one process (no DDS).
#include <algorithm>
#include <iostream>
#include <sstream>

#include "eval_options.hpp"
#include "eval_report.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

int main(int argc, char** argv) {
  using namespace magtensor;
  try {
    const EvalOptions opt = parseEvalOptions({argv + 1, argv + argc});
    if (opt.help) {
      std::cout << evalUsage();
      return 0;
    }
    const std::vector<std::string> known = evaluationMethods();
    std::vector<std::string> wanted = opt.methods;
    if (!opt.localisation_compensation.empty()) wanted.push_back(opt.localisation_compensation);
    for (const auto& m : wanted)
      if (std::find(known.begin(), known.end(), m) == known.end()) {
        std::string list;
        for (const auto& k : known) list += " " + k;
        throw UsageError("unknown method '" + m + "'; known:" + list);
      }
    const Scenario scenario = loadScenarioFile(opt.scenario);
    const auto samples = Simulator(scenario).run();
    EvalReport report;
    report.scenario_name = scenario.name;
    report.scenario_file = opt.scenario;
    report.samples = samples.size();
    IdentificationOptions id_options;
    id_options.seed = opt.seed;
    for (const auto& m : opt.methods.empty() ? known : opt.methods)
      report.methods.push_back(evaluateMethod(m, scenario, samples, id_options));
    if (!opt.localisation_compensation.empty()) {
      try {
        std::optional<RangeModel> range;
        if (opt.range_model) {
          if (!scenario.vehicle) throw UsageError("--range-model: the scenario has no <vehicle>");
          range = simulatedRangeModel(*scenario.vehicle, opt.range_induced_relative_sd,
                                      opt.range_position_sd_m, opt.range_seed);
        }
        report.localisation = evaluateLocalisationFor(opt.localisation_compensation, scenario,
                                                      samples, id_options, range);
      } catch (const IdentificationError& e) {
        report.localisation_error = e.what();
      }
    }
    // Every figure is counted as the JSON form is written (even for the table): one that is
    // not finite (inf/nan from an absurd scenario) makes the run a failure, never a result.
    std::ostringstream json;
    const std::size_t non_finite = writeJson(report, json);
    if (opt.json)
      std::cout << json.str();
    else
      writeTable(report, std::cout);
    if (non_finite > 0) {
      std::cerr << "magtensor-eval: " << non_finite << " figure(s) are not finite (null in --json); "
                << "the scenario '" << opt.scenario << "' produced no usable result\n";
      return 3;
    }
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "magtensor-eval: " << e.what() << "\n" << evalUsage();
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "magtensor-eval: " << e.what() << "\n";
    return 1;
  }
}
