#pragma once
// METHOD §10: the hull's induced response to the non-uniform part of an external (target) field,
// which no uniform-field calibration can identify, corrected to first order from a vehicle model
// (source positions and induced susceptibilities, as a magnetic range would measure them) and
// the array's own measured gradient. Pure functions; no I/O.
#include <cstdint>
#include <string>
#include <vector>

#include "magtensor/core/geometry.hpp"
#include "magtensor/core/types.hpp"
#include "magtensor/scenario/scenario.hpp"

namespace magtensor {

struct RangeModel {
  std::vector<Vec3> positions;  // p̃_s, body frame (m)
  std::vector<Mat3> induced;    // χ̃_s, A·m²/nT
  double induced_relative_sd = 0.0;  // stated uncertainty the model was drawn with
  double position_sd_m = 0.0;
};

// A range measurement simulated from the scenario's vehicle at a stated uncertainty: every χ
// entry scaled by (1 + induced_relative_sd·N(0,1)), every position coordinate moved by
// position_sd_m·N(0,1), N drawn from `seed`. (The estimator gets this model, never the vehicle.)
RangeModel simulatedRangeModel(const Vehicle& vehicle, double induced_relative_sd,
                               double position_sd_m, std::uint64_t seed);

// B̂_i − (I + P̃_i)⁻¹ Σ_s D̃_is χ̃_s Ĝ (p̃_s − r_i), Ĝ the tensor of the corrected readings (§2),
// P̃_i = Σ_s D̃_is χ̃_s, r_i the nominal sensor positions; D̃_is the §9 dipole field matrix.
SensorVectors correctReRadiation(const RangeModel& model, const Tetrahedron& geometry,
                                 const SensorVectors& corrected);

}  // namespace magtensor
