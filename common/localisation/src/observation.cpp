#include "magtensor/localisation/observation.hpp"

namespace magtensor {

SensorVectors calibratedSensorFields(const Calibration& cal, const Tetrahedron& geometry,
                                     const SensorVectors& raw) {
  SensorVectors out = raw;
  switch (cal.kind) {
    case CalibrationKind::SensorLevel:
      for (int i = 0; i < kSensorCount; ++i) out[i] = cal.sensors[i].apply(raw[i]);
      break;
    case CalibrationKind::Linearised: {
      // Ĝ A = compensated (B21 B31 B41): the differences eq. (27) corrects, added to B'_1.
      const Mat3 diffs = compensatedTensor(cal, geometry, raw) * geometry.edges();
      for (int i = 1; i < kSensorCount; ++i) out[i] = raw[0] + diffs.col(i - 1);
      break;
    }
    case CalibrationKind::None: break;
  }
  return out;
}

ArrayObservation makeObservation(const Calibration& cal, const Tetrahedron& geometry,
                                 const Pose& pose, const SensorVectors& raw,
                                 std::int64_t timestamp_ns) {
  ArrayObservation obs;
  obs.timestamp_ns = timestamp_ns;
  obs.pose = pose;
  obs.tensor_body = compensatedTensor(cal, geometry, raw);
  obs.fields_body = calibratedSensorFields(cal, geometry, raw);
  return obs;
}

ArrayObservation observationFromTensor(const Tetrahedron& geometry, const Pose& pose,
                                       const Mat3& tensor_body, const Vec3& sensor1_field_body,
                                       std::int64_t timestamp_ns) {
  ArrayObservation obs;
  obs.timestamp_ns = timestamp_ns;
  obs.pose = pose;
  obs.tensor_body = tensor_body;
  const Mat3 diffs = tensor_body * geometry.edges();
  obs.fields_body[0] = sensor1_field_body;
  for (int i = 1; i < kSensorCount; ++i) obs.fields_body[i] = sensor1_field_body + diffs.col(i - 1);
  return obs;
}

Mat3 tensorWorld(const ArrayObservation& obs) {
  const Mat3 R = obs.pose.attitude.toRotationMatrix();
  return R * obs.tensor_body * R.transpose();
}

Vec3 meanFieldWorld(const ArrayObservation& obs) {
  Vec3 sum = Vec3::Zero();
  for (const auto& b : obs.fields_body) sum += b;
  return obs.pose.attitude * (sum / kSensorCount);
}

Vec3 centroidWorld(const ArrayObservation& obs, const Tetrahedron& geometry) {
  return obs.pose.toWorld(geometry.centroid());
}

}  // namespace magtensor
