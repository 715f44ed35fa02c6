#include "eval_options.hpp"

namespace magtensor {

std::string evalUsage() {
  return "usage: magtensor-eval --scenario FILE [--method NAME]... [--json] [--seed N]\n"
         "                      [--localisation-compensation NAME | --no-localisation]\n"
         "                      [--range-model CHI_SD,POS_SD_M,SEED]\n"
         "  Simulates the scenario, identifies with each method, compensates the scored samples\n"
         "  and prints the figures of METHOD §7 (RMS of |G - G_ideal|_F before/after, eq. (32)).\n"
         "  --method NAME  none, truth, or an identification method (repeatable; default: all)\n"
         "  --json         one JSON object with a \"methods\" array instead of a table\n"
         "  --seed N       seed of stochastic identification methods (default 1)\n"
         "  --localisation-compensation NAME\n"
         "                 calibration applied before dipole localisation (default sensor-level);\n"
         "                 the figures without compensation are always printed beside it\n"
         "  --no-localisation  skip the localisation figures\n"
         "  --range-model CHI_SD,POS_SD_M,SEED\n"
         "                 before localisation, correct the hull's response to the targets' field\n"
         "                 (METHOD §10) with a range model of the scenario's vehicle simulated at\n"
         "                 this uncertainty: relative sd of every susceptibility entry, sd of\n"
         "                 every source coordinate (m), seed of the draw\n";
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
    } else if (a == "--range-model") {
      const std::string& v = next();
      const auto c1 = v.find(','), c2 = c1 == std::string::npos ? c1 : v.find(',', c1 + 1);
      try {
        if (c2 == std::string::npos || v.find(',', c2 + 1) != std::string::npos)
          throw std::invalid_argument(v);
        std::size_t u1 = 0, u2 = 0, u3 = 0;
        const std::string a1 = v.substr(0, c1), a2 = v.substr(c1 + 1, c2 - c1 - 1), a3 = v.substr(c2 + 1);
        o.range_induced_relative_sd = std::stod(a1, &u1);
        o.range_position_sd_m = std::stod(a2, &u2);
        if (a3.empty() || a3[0] == '-') throw std::invalid_argument(v);
        o.range_seed = std::stoull(a3, &u3);
        if (u1 != a1.size() || u2 != a2.size() || u3 != a3.size() ||
            !(o.range_induced_relative_sd >= 0.0) || !(o.range_position_sd_m >= 0.0))
          throw std::invalid_argument(v);
      } catch (const std::exception&) {
        throw UsageError("--range-model: '" + v +
                         "' is not CHI_SD,POS_SD_M,SEED (two non-negative numbers and a seed)");
      }
      o.range_model = true;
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
