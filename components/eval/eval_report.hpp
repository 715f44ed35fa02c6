#pragma once
// Formats evaluation results as JSON (machine-readable) or a table (people).
#include <optional>
#include <ostream>
#include <vector>

#include "magtensor/evaluation/evaluation.hpp"

namespace magtensor {

struct EvalReport {
  std::string scenario_name;
  std::string scenario_file;
  std::size_t samples = 0;
  std::vector<MethodEvaluation> methods;
  std::optional<LocalisationReport> localisation;
  std::string localisation_error;  // why there are no localisation figures
};

// Returns how many figures are not finite (written as null): any in the compensation results,
// infinities in the localisation section (where NaN stands for "no estimate").
std::size_t writeJson(const EvalReport& report, std::ostream& out);
void writeTable(const EvalReport& report, std::ostream& out);

}  // namespace magtensor
