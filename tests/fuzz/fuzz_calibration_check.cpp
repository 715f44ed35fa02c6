// libFuzzer: the calibration check on arbitrary parameter values (raw doubles from the input),
// and that a calibration it accepts compensates to finite values.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "magtensor/core/calibration_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace magtensor;
  Calibration c;
  c.method = "fuzz";
  if (size < 2) return 0;
  c.kind = data[0] % 2 ? CalibrationKind::Linearised : CalibrationKind::SensorLevel;
  data += 1;
  size -= 1;
  auto next = [&](double fallback) {
    if (size < 8) return fallback;
    double v;
    std::memcpy(&v, data, 8);
    data += 8;
    size -= 8;
    return v;
  };
  std::uint64_t version = 1;  // the raw 64 bits: any version, 0 and 2^64-1 included
  if (size >= 8) {
    std::memcpy(&version, data, 8);
    data += 8;
    size -= 8;
  }
  c.version = version;
  for (int i = 0; i < 27; ++i) c.ef.E(i / 9, i % 9) = next(0.0);
  for (int i = 0; i < 9; ++i) c.ef.F(i / 3, i % 3) = next(0.0);
  for (auto& s : c.sensors) {
    for (int i = 0; i < 9; ++i) s.M(i / 3, i % 3) = next(i % 4 == 0 ? 1.0 : 0.0);
    for (int i = 0; i < 3; ++i) s.offset[i] = next(0.0);
  }
  c.residual_rms = next(0.0);
  // §10 eddy terms (appended, so older inputs keep their meaning): period, then 4 × 9 entries.
  c.eddy_sample_period_s = next(0.0);
  for (auto& e : c.eddy)
    for (int i = 0; i < 9; ++i) e(i / 3, i % 3) = next(0.0);
  const CalibrationLimits limits;
  if (!checkCalibration(c, "fuzz-identifier", limits, 1'800'000'000'000)) {
    // Accepted => finite output, through the stateful eddy filter over a turning field (the
    // derivative of every order 1..4 is exercised).
    const Tetrahedron geo({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)});
    EddyFilter filter;
    for (std::uint64_t k = 0; k < 6; ++k) {
      SensorVectors raw;
      const double a = 0.1 * static_cast<double>(k);
      for (int i = 0; i < kSensorCount; ++i) raw[i] = Vec3(20000 * std::cos(a) + i, 20000 * std::sin(a), 45000);
      if (!compensatedTensor(c, geo, raw, filter, k).allFinite()) __builtin_trap();
    }
  }
  return 0;
}
