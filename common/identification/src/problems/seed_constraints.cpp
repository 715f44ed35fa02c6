// seed-constraints: the paper's identification (METHOD §5, eq. 28-31) with Ipopt.
#include "../methods.hpp"
#include "magtensor/identification/bounded_least_squares.hpp"
#include "magtensor/identification/bounds.hpp"

namespace magtensor {

LinearProblem seedConstraintRows(const Tetrahedron& geometry, const std::vector<SensorVectors>& window) {
  static constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  LinearProblem p;
  const auto n = static_cast<Eigen::Index>(window.size());
  p.J.resize(4 * n, kEfParameterCount);
  p.y.resize(4 * n);
  for (Eigen::Index s = 0; s < n; ++s) {
    const SensorVectors& raw = window[static_cast<std::size_t>(s)];
    const Mat3 g = geometry.gradient(raw);
    const Vec3& b1 = raw[0];
    for (int r = 0; r < 3; ++r) {  // G'_jk − G'_kj = D_jk − D_kj (true G symmetric)
      const int j = kPairs[r][0], k = kPairs[r][1];
      p.J.row(4 * s + r) = errorEntryRow(j, k, b1) - errorEntryRow(k, j, b1);
      p.y[4 * s + r] = g(j, k) - g(k, j);
    }
    // tr G' = tr D (true G traceless)
    p.J.row(4 * s + 3) = errorEntryRow(0, 0, b1) + errorEntryRow(1, 1, b1) + errorEntryRow(2, 2, b1);
    p.y[4 * s + 3] = g.trace();
  }
  return p;
}

namespace detail {

Calibration seedConstraints(const IdentificationInput& in) {
  const std::string method = "seed-constraints";
  // 4 rows a sample and at most 16 determined combinations: 4 samples are the least that can
  // reach the structural rank.
  requireSamples(in.target_window, 4, method, "target-window");
  requireFinite(in.target_window, "target window");
  const EfBounds bounds = efBounds(in.ranges, in.geometry);
  const LinearProblem problem = seedConstraintRows(in.geometry, in.target_window);
  Calibration cal = solveLinearised(problem, bounds);
  cal.samples_used = in.target_window.size();
  return cal;
}

}  // namespace detail
}  // namespace magtensor
