#pragma once
// Identification of compensation parameters (METHOD §5, §6). One entry point for every
// method, used by magtensor-eval and by the identifier process alike. No DDS, no I/O.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "magtensor/core/calibration.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/scenario/scenario.hpp"  // ErrorRanges

namespace magtensor {

// Raised when the data cannot determine a method (too few samples, no manoeuvre, a single
// attitude, NaN in a window, inconsistent bounds); the message names what is missing.
class IdentificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct IdentificationInput {
  Tetrahedron geometry;                          // nominal sensor positions
  std::vector<SensorVectors> manoeuvre;          // raw readings in a uniform field (§6)
  std::vector<Quat> manoeuvre_attitude;          // navigation attitude (body→world) per manoeuvre sample
  std::vector<SensorVectors> target_window;      // raw readings of the target-pass window (§5)
  std::optional<Vec3> earth_field_world;         // background field if known (nT, world frame)
  ErrorRanges ranges;                            // error bounds the parameter bounds derive from
  // §10 (appended): time between manoeuvre samples (s), needed by methods with eddy terms, and
  // the samples' sequence numbers (empty: contiguous) so a gap restarts the derivative.
  double sample_period_s = 0.0;
  std::vector<std::uint64_t> manoeuvre_sequence;
};

struct IdentificationOptions {
  std::uint64_t seed = 1;  // for stochastic methods (ga)
};

// Names accepted by identify(), in a stable order.
std::vector<std::string> identificationMethods();

// Runs one method. Throws IdentificationError (data) or std::invalid_argument (unknown name,
// listing the known ones). The returned Calibration has version 0: the caller numbers versions.
Calibration identify(const std::string& method, const IdentificationInput& input,
                     const IdentificationOptions& options = {});

}  // namespace magtensor
