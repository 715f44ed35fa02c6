// uniform-field: E and F from a uniform-field manoeuvre, where G' = D (METHOD §6).
#include "../methods.hpp"
#include "magtensor/identification/bounded_least_squares.hpp"
#include "magtensor/identification/bounds.hpp"

namespace magtensor {

LinearProblem uniformFieldRows(const Tetrahedron& geometry, const std::vector<SensorVectors>& manoeuvre) {
  LinearProblem p;
  const auto n = static_cast<Eigen::Index>(manoeuvre.size());
  p.J.resize(9 * n, kEfParameterCount);
  p.y.resize(9 * n);
  for (Eigen::Index s = 0; s < n; ++s) {
    const SensorVectors& raw = manoeuvre[static_cast<std::size_t>(s)];
    const Mat3 g = geometry.gradient(raw);
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        p.J.row(9 * s + 3 * j + k) = errorEntryRow(j, k, raw[0]);
        p.y[9 * s + 3 * j + k] = g(j, k);
      }
  }
  return p;
}

namespace detail {

Calibration uniformField(const IdentificationInput& in) {
  const std::string method = "uniform-field";
  // Each D_jk is affine in B'_1 with 4 constants: 4 samples are the least that determine it.
  requireSamples(in.manoeuvre, 4, method, "manoeuvre");
  requireFinite(in.manoeuvre, "manoeuvre");
  requireAttitudeVariation(in.manoeuvre, method);
  const EfBounds bounds = efBounds(in.ranges, in.geometry);
  const LinearProblem problem = uniformFieldRows(in.geometry, in.manoeuvre);
  Calibration cal = solveLinearised(problem, bounds);
  cal.samples_used = in.manoeuvre.size();
  return cal;
}

}  // namespace detail
}  // namespace magtensor
