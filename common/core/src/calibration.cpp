#include "magtensor/core/calibration.hpp"

namespace magtensor {

Mat3 compensatedTensor(const Calibration& cal, const Tetrahedron& geometry,
                       const SensorVectors& raw) {
  switch (cal.kind) {
    case CalibrationKind::Linearised:
      return compensateEf(geometry.gradient(raw), raw[0], cal.ef);  // §4 eq. (27)
    case CalibrationKind::SensorLevel: {
      SensorVectors corrected;  // §6: correct every sensor, then difference
      for (int i = 0; i < kSensorCount; ++i) corrected[i] = cal.sensors[i].apply(raw[i]);
      return geometry.gradient(corrected);
    }
    case CalibrationKind::None: break;
  }
  return geometry.gradient(raw);
}

Vec3 calibratedField(const Calibration& cal, const SensorVectors& raw) {
  if (cal.kind == CalibrationKind::SensorLevel) return cal.sensors[0].apply(raw[0]);
  return raw[0];
}

const char* toString(CalibrationKind k) {
  switch (k) {
    case CalibrationKind::Linearised: return "linearised";
    case CalibrationKind::SensorLevel: return "sensor_level";
    case CalibrationKind::None: break;
  }
  return "none";
}

}  // namespace magtensor
