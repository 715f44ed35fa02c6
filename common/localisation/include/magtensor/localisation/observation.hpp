#pragma once
// One calibrated array sample as the localisation sees it: navigation pose, compensated tensor
// and the calibrated field at each of the four sensors (body frame), plus world-frame views.
#include <cstdint>

#include "magtensor/core/calibration.hpp"
#include "magtensor/core/geometry.hpp"
#include "magtensor/core/pose.hpp"
#include "magtensor/core/types.hpp"

namespace magtensor {

struct ArrayObservation {
  std::int64_t timestamp_ns = 0;
  Pose pose;                  // navigation state, attitude body→world
  Mat3 tensor_body = Mat3::Zero();  // compensated Ĝ (nT/m), body frame
  SensorVectors fields_body;  // calibrated field at each sensor (nT), body frame
};

// The calibrated vector reading of every sensor (body frame, nT):
//  - SensorLevel: each sensor's own correction (§6);
//  - Linearised: sensor 1 as read, sensors 2..4 as B'_1 plus the compensated differences
//    Ĝ·(r_i − r_1), which is what eq. (27) corrects (the E/F model carries no per-sensor
//    correction, so sensor 1's own K_1, C_1 stay in all four);
//  - None: the raw readings.
SensorVectors calibratedSensorFields(const Calibration& cal, const Tetrahedron& geometry,
                                     const SensorVectors& raw);

// Builds the observation of one raw sample under a calibration (tensor by compensatedTensor()).
ArrayObservation makeObservation(const Calibration& cal, const Tetrahedron& geometry,
                                 const Pose& pose, const SensorVectors& raw,
                                 std::int64_t timestamp_ns = 0);

// From what the tensor topic carries (compensated Ĝ and the calibrated field at sensor 1, body
// frame): B̂_i = B̂_1 + Ĝ·(r_i − r_1), lossless since Ĝ·A is the three corrected differences.
ArrayObservation observationFromTensor(const Tetrahedron& geometry, const Pose& pose,
                                       const Mat3& tensor_body, const Vec3& sensor1_field_body,
                                       std::int64_t timestamp_ns = 0);

// World-frame views (NED): R Ĝ Rᵀ, the mean of the four sensor fields rotated to the world
// (the field at the array centroid to second order), and the centroid's world position.
Mat3 tensorWorld(const ArrayObservation& obs);
Vec3 meanFieldWorld(const ArrayObservation& obs);
Vec3 centroidWorld(const ArrayObservation& obs, const Tetrahedron& geometry);

}  // namespace magtensor
