#pragma once
// Command line of magtensor-eval.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace magtensor {

struct EvalOptions {
  std::string scenario;
  std::vector<std::string> methods;  // empty: all
  bool json = false;
  bool help = false;
  std::uint64_t seed = 1;
  // Issue 5: compensation applied before localisation; empty string: skip localisation.
  std::string localisation_compensation = "sensor-level";
  // Issue 13 (METHOD §10): a simulated range model of the vehicle at this stated uncertainty
  // (relative sd of χ, sd of positions in m, seed of the draw) corrects the re-radiation.
  bool range_model = false;
  double range_induced_relative_sd = 0.0, range_position_sd_m = 0.0;
  std::uint64_t range_seed = 1;
};

class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

EvalOptions parseEvalOptions(const std::vector<std::string>& args);
std::string evalUsage();

}  // namespace magtensor
