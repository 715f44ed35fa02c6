// Registry of the identification methods (issue 3).
#include "magtensor/identification/identify.hpp"

#include <chrono>

#include "methods.hpp"

namespace magtensor {

std::vector<std::string> identificationMethods() {
  return {"seed-constraints", "uniform-field", "joint", "sensor-level", "reference-magnetometer", "ga",
          "sensor-level-eddy"};
}

Calibration identify(const std::string& method, const IdentificationInput& input,
                     const IdentificationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Calibration cal;
  if (method == "seed-constraints") cal = detail::seedConstraints(input);
  else if (method == "uniform-field") cal = detail::uniformField(input);
  else if (method == "joint") cal = detail::joint(input);
  else if (method == "sensor-level") cal = detail::sensorLevel(input);
  else if (method == "reference-magnetometer") cal = detail::referenceMagnetometer(input);
  else if (method == "ga") cal = detail::genetic(input, options);
  else if (method == "sensor-level-eddy") cal = detail::sensorLevelEddy(input);
  else {
    std::string known;
    for (const auto& m : identificationMethods()) known += (known.empty() ? "" : ", ") + m;
    throw std::invalid_argument("unknown identification method '" + method + "' (known: " + known + ")");
  }
  cal.method = method;
  cal.version = 0;
  cal.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return cal;
}

}  // namespace magtensor
