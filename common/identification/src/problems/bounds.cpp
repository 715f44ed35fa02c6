// Parameter bounds from the error ranges (derivation in bounds.hpp).
#include "magtensor/identification/bounds.hpp"

#include <cmath>
#include <cstdio>

#include "magtensor/identification/identify.hpp"

namespace magtensor {
namespace {

void requireRange(double value, const char* field) {
  if (!std::isfinite(value) || value < 0.0)
    throw IdentificationError(std::string("error ranges: ") + field + " = " + std::to_string(value) +
                              " is not a finite non-negative bound");
}

}  // namespace

EfBounds efBounds(const ErrorRanges& r, const Tetrahedron& geometry) {
  requireRange(r.nonorthogonality, "nonorthogonality");
  requireRange(r.scale, "scale");
  requireRange(r.offset, "offset");
  requireRange(r.misalignment, "misalignment");
  if (r.nonorthogonality == 0.0 && r.scale == 0.0 && r.misalignment == 0.0 && r.offset == 0.0)
    throw IdentificationError(
        "error ranges are all zero (nonorthogonality, scale, offset, misalignment): the E/F "
        "bounds derive from them, so there is nothing to identify");

  Mat3 Kmax;  // bound on |K(r,c)|, §3
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 3; ++c) Kmax(row, c) = row == c ? r.scale : r.nonorthogonality + r.misalignment;
  const Vec3 rowsum = Kmax.rowwise().sum();
  const double kappa = rowsum.maxCoeff();
  if (kappa >= 0.5)
    throw IdentificationError("error ranges: |K| row sum bound " + std::to_string(kappa) +
                              " >= 0.5; the linearised model (§4) needs small errors");
  Mat3 kmax;  // bound on |k_i1(r,c)|
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 3; ++c) kmax(row, c) = 2.0 * Kmax(row, c) + 2.0 * rowsum[row] * kappa / (1.0 - kappa);
  const double cmax = r.offset * (1.0 + 2.0 * r.misalignment);
  const Mat3 a = geometry.edgesInverse().cwiseAbs();

  EfBounds b;
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) {
      const double acol = a.col(k).sum();  // Σ_m |a_mk|
      for (int c = 0; c < 3; ++c) b.hi[efIndexE(j, k, c)] = acol * kmax(j, c);
      b.hi[efIndexF(j, k)] = acol * (2.0 * cmax + cmax * kmax.row(j).sum());
    }
  b.lo = -b.hi;
  // A zero F bound (offset range 0) or E bound would leave an empty interval: keep a tiny
  // width relative to the other bounds of the same kind so the interior-point solver can run.
  for (int i = 0; i < kEfParameterCount; ++i)
    if (b.hi[i] == 0.0) {
      const double ref = i < 27 ? b.hi.head(27).maxCoeff() : b.hi.tail(9).maxCoeff();
      b.hi[i] = 1e-9 * (ref > 0.0 ? ref : 1.0);
      b.lo[i] = -b.hi[i];
    }
  return b;
}

void checkBounds(const EfBounds& b) {
  for (int i = 0; i < kEfParameterCount; ++i) {
    if (!std::isfinite(b.lo[i]) || !std::isfinite(b.hi[i]))
      throw IdentificationError("bounds: " + efParameterName(i) + " has a non-finite bound");
    if (b.lo[i] >= b.hi[i]) {
      char msg[160];
      std::snprintf(msg, sizeof msg, "bounds: %s has lo = %.6g %s hi = %.6g", efParameterName(i).c_str(),
                    b.lo[i], b.lo[i] > b.hi[i] ? ">" : "=", b.hi[i]);
      throw IdentificationError(msg);
    }
  }
}

}  // namespace magtensor
