#pragma once
// The result of an identification and how it is applied to raw readings. The same structure
// is produced by every identification method, published on the calibration topic and used by
// the compensator and the offline evaluator.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "magtensor/core/ef_model.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/core/sensor_error.hpp"

namespace magtensor {

enum class CalibrationKind {
  None,         // no correction: Ĝ = G'
  Linearised,   // §4: Ĝ = G' − Ê·B1m − F̂
  SensorLevel,  // §6: correct each sensor, then difference
};

struct Calibration {
  std::string method;
  CalibrationKind kind = CalibrationKind::None;
  EfParameters ef;                                  // used when kind == Linearised
  std::array<SensorCorrection, kSensorCount> sensors;  // used when kind == SensorLevel
  int rank = 0;                                     // determined combinations of the problem
  int parameter_count = 0;                          // size of the problem (36 for E/F)
  std::vector<std::vector<double>> undetermined;    // null-space basis, one vector per combination
  std::string pinning;                              // how undetermined combinations were fixed
  double residual_rms = 0.0;                        // RMS of the fit residual (nT/m or nT)
  std::size_t samples_used = 0;
  std::size_t segment_gaps = 0;             // gaps inside the segments it came from (0: complete)
  std::size_t segment_samples_missing = 0;  // sequence numbers lost inside them
  std::string solver_status;
  int iterations = 0;
  double wall_ms = 0.0;
  std::uint64_t version = 0;
};

// Ĝ for one raw sample (four body-frame readings) under a calibration.
Mat3 compensatedTensor(const Calibration& cal, const Tetrahedron& geometry, const SensorVectors& raw);
// Calibrated field at sensor 1 (the array's field estimate used downstream): corrected for
// sensor-level calibrations, the raw sensor-1 reading otherwise.
Vec3 calibratedField(const Calibration& cal, const SensorVectors& raw);

const char* toString(CalibrationKind k);

}  // namespace magtensor
