#include "eval_options.hpp"

namespace magtensor {

std::string evalUsage() {
  return "usage: magtensor-eval --scenario FILE [--method NAME]... [--json] [--seed N]\n"
         "                      [--localisation-compensation NAME | --no-localisation]\n"
         "  Simulates the scenario, identifies with each method, compensates the scored samples\n"
         "  and prints the figures of METHOD §7 (RMS of |G - G_ideal|_F before/after, eq. (32)).\n"
         "  --method NAME  none, truth, or an identification method (repeatable; default: all)\n"
         "  --json         one JSON object with a \"methods\" array instead of a table\n"
         "  --seed N       seed of stochastic identification methods (default 1)\n"
         "  --localisation-compensation NAME\n"
         "                 calibration applied before dipole localisation (default sensor-level);\n"
         "                 the figures without compensation are always printed beside it\n"
         "  --no-localisation  skip the localisation figures\n";
}

EvalOptions parseEvalOptions(const std::vector<std::string>& args) {
  EvalOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto next = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "--scenario") {
      o.scenario = next();
    } else if (a == "--method") {
      o.methods.push_back(next());
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--seed") {
      const std::string& v = next();
      try {
        std::size_t used = 0;
        if (v.empty() || v[0] == '-') throw std::invalid_argument(v);  // stoull would wrap "-1"
        o.seed = std::stoull(v, &used);
        if (used != v.size()) throw std::invalid_argument(v);
      } catch (const std::exception&) {
        throw UsageError("--seed: '" + v + "' is not a non-negative integer");
      }
    } else if (a == "--localisation-compensation") {
      o.localisation_compensation = next();
      if (o.localisation_compensation.empty()) throw UsageError(a + " needs a method name");
    } else if (a == "--no-localisation") {
      o.localisation_compensation.clear();
    } else if (a == "--help" || a == "-h") {
      o.help = true;
    } else {
      throw UsageError("unknown argument '" + a + "'");
    }
  }
  if (!o.help && o.scenario.empty()) throw UsageError("--scenario FILE is required");
  return o;
}

}  // namespace magtensor
