#pragma once
// magtensor-localisation: compensated tensors + navigation (+ calibration, for the background
// after a new calibration) -> dipole target estimates in the world frame (issue 5).
#include <memory>
#include <optional>

#include "localisation.hpp"
#include "output_check.hpp"
#include "magtensor/dds/config.hpp"

namespace magtensor {

struct LocalisationConfig {
  dds::ComponentConfig common;
  LocalisationSettings settings;
  CalibrationLimits calibration_limits;  // what a received calibration is checked against
  OutputFullScale full_scale;            // estimates / list entries beyond it are refused (<full_scale>)
};

std::optional<LocalisationConfig> localisationConfigFromCommandLine(int argc, char** argv);

class LocalisationNode {
 public:
  explicit LocalisationNode(LocalisationConfig config);
  ~LocalisationNode();
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace magtensor
