#include "magtensor/core/metrics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace magtensor {
namespace {

void checkSizes(std::size_t a, std::size_t b, const char* what) {
  if (a != b)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(a) + " tensors against " +
                                std::to_string(b) + " references");
  if (a == 0) throw std::invalid_argument(std::string(what) + ": no samples");
}

}  // namespace

TensorRms tensorRms(const std::vector<Mat3>& g, const std::vector<Mat3>& ref) {
  checkSizes(g.size(), ref.size(), "tensorRms");
  TensorRms out;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Mat3 d = g[i] - ref[i];
    out.per_component += d.cwiseAbs2();
    out.total += d.squaredNorm();
  }
  const double n = static_cast<double>(g.size());
  out.per_component = (out.per_component / n).cwiseSqrt();
  out.total = std::sqrt(out.total / n);
  return out;
}

double compensationRateEq32(const std::vector<Mat3>& before, const std::vector<Mat3>& after,
                            const std::vector<Mat3>& ref) {
  checkSizes(before.size(), ref.size(), "eq. (32)");
  checkSizes(after.size(), ref.size(), "eq. (32)");
  double eps = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double t = ref[i].norm();
    const double denom = before[i].norm() - t;
    if (denom == 0.0)
      throw std::invalid_argument("eq. (32): sample " + std::to_string(i) +
                                  " has no error before compensation (‖G_b‖ = ‖G_t‖)");
    eps += std::abs((after[i].norm() - t) / denom);
  }
  return 1.0 - eps / static_cast<double>(ref.size());
}

CompensationScore scoreCompensation(const std::vector<Mat3>& before,
                                    const std::vector<Mat3>& after,
                                    const std::vector<Mat3>& ref) {
  CompensationScore s;
  s.before = tensorRms(before, ref);
  s.after = tensorRms(after, ref);
  s.residual_percent = 100.0 * s.after.total / s.before.total;
  s.compensated_eq32_percent = 100.0 * compensationRateEq32(before, after, ref);
  s.samples = ref.size();
  return s;
}

}  // namespace magtensor
