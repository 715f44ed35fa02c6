#pragma once
// magtensor-compensation: raw samples + calibration -> tensors.
#include <memory>
#include <optional>

#include "compensation.hpp"
#include "magtensor/dds/config.hpp"

namespace magtensor {

struct CompensationConfig {
  dds::ComponentConfig common;
  dds::ArraySettings array;
  CalibrationLimits calibration_limits;  // what a received calibration is checked against
  FullScale full_scale;                  // readings/outputs beyond it are refused
  std::string state_file;  // calibration in use kept here (<state file=""/>, --state-file); "" = off
};

std::optional<CompensationConfig> compensationConfigFromCommandLine(int argc, char** argv);

class CompensationNode {
 public:
  explicit CompensationNode(CompensationConfig config);
  ~CompensationNode();
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace magtensor
