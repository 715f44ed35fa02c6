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
};

class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

EvalOptions parseEvalOptions(const std::vector<std::string>& args);
std::string evalUsage();

}  // namespace magtensor
