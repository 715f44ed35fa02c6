#pragma once
// Cramér–Rao floor of a calibration (METHOD §10): the Fisher information of the method's
// identification problem (Jacobian at the estimate, noise σ) → predicted standard deviation of
// every parameter, propagated to the compensated tensors of the scored samples, plus their own
// per-sample noise.
#include <optional>
#include <string>
#include <vector>

#include "magtensor/core/calibration.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {

struct CramerRaoFloor {
  double noise_nT_per_m = 0.0;        // RMS over scored samples of the per-sample noise of Ĝ
  double calibration_nT_per_m = 0.0;  // RMS of the propagated Cramér–Rao term
  double floor_nT_per_m = 0.0;        // √(noise² + calibration²)
  // Per sensor i, per field row r: A_i(r,:), a_i(r) [, E_i(r,:)] of the vector model (eddy.hpp);
  // empty for methods with no identification (none, truth).
  std::vector<double> parameter_std;
  std::string model;  // which Fisher information was used
};

// For "none" and "truth" (noise only), "sensor-level" (the vector model u = A B' − a: the
// information its input holds given attitude and Earth field) and "sensor-level-eddy" (the same
// with the eddy columns). Nothing for the other methods (not computed).
std::optional<CramerRaoFloor> cramerRaoFloor(const std::string& method, const Calibration& calibration,
                                             const Scenario& scenario,
                                             const std::vector<SimulatedSample>& samples);

}  // namespace magtensor
