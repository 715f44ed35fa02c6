#include "magtensor/identification/calibration_limits.hpp"

#include <algorithm>
#include <cmath>

#include "magtensor/identification/bounds.hpp"

namespace magtensor {

CalibrationLimits calibrationLimitsFor(const ErrorRanges& r, const Tetrahedron& geometry, double margin) {
  CalibrationLimits L;
  EfBounds b;
  try {
    b = efBounds(r, geometry);
  } catch (const std::exception&) {
    return L;  // no error to identify: keep the generous defaults
  }
  double e = 0, f = 0;
  for (int i = 0; i < 27; ++i) e = std::max(e, b.hi[i]);
  for (int i = 27; i < 36; ++i) f = std::max(f, b.hi[i]);
  const double k_entry = std::max(r.scale, r.nonorthogonality + r.misalignment);
  const double kappa = r.scale + 2 * (r.nonorthogonality + r.misalignment);  // row sum of |K| bounds
  L.e_max = std::max(margin * e, 0.05);
  L.f_max = std::max(margin * f, 1000.0);
  // M = (I + K)^-1: |M − I| ≤ |K| / (1 − κ) entrywise (Neumann series), κ < 1.
  const double m = margin * kappa < 0.9 ? margin * k_entry / (1 - margin * kappa) : 0.5;
  L.m_deviation_max = std::clamp(m, 0.05, 0.5);
  L.eddy_max_s = L.m_deviation_max * 1.0;  // 1 rad/s turn (CalibrationLimits::eddy_max_s)
  L.offset_max = std::max(margin * r.offset * (1 + 2 * r.misalignment), 1000.0);
  // cond(I + K) ≤ (1 + κ) / (1 − κ).
  L.condition_max = margin * kappa < 0.9 ? std::max((1 + margin * kappa) / (1 - margin * kappa), 1.5) : 100.0;
  return L;
}

}  // namespace magtensor
