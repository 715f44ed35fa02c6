#pragma once
// magtensor-identification: collects tagged segments, runs the configured method, publishes
// the calibration. Swapping the method = starting another process with another config.
#include <memory>
#include <optional>

#include "identification.hpp"
#include "magtensor/dds/config.hpp"

namespace magtensor {

struct IdentificationConfig {
  dds::ComponentConfig common;
  IdentifierSettings settings;
  int idle_ms = 2000;                 // no raw sample this long ends an open segment
  CalibrationLimits calibration_limits;  // own and observed calibrations are checked against it
  bool observe_tensor_versions = true;
  std::string state_file;  // last published calibration (<state file=""/>, --state-file); "" = off  // number versions above those the compensator uses
};

std::optional<IdentificationConfig> identificationConfigFromCommandLine(int argc, char** argv);

class IdentificationNode {
 public:
  explicit IdentificationNode(IdentificationConfig config);
  ~IdentificationNode();
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace magtensor
