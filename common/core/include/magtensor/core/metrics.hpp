#pragma once
// Compensation metrics (METHOD §7): eq. (32) and the RMS of ‖G − G_ref‖_F.
#include <vector>

#include "magtensor/core/types.hpp"

namespace magtensor {

// RMS over samples of the tensor error, per component (3×3) and of the Frobenius norm.
struct TensorRms {
  Mat3 per_component = Mat3::Zero();
  double total = 0.0;  // sqrt(mean ‖G − G_ref‖_F²)
};
TensorRms tensorRms(const std::vector<Mat3>& g, const std::vector<Mat3>& reference);

// Eq. (32): 1 − (1/n) Σ |(‖G_a‖_F − ‖G_t‖_F)/(‖G_b‖_F − ‖G_t‖_F)|, as a fraction.
double compensationRateEq32(const std::vector<Mat3>& before, const std::vector<Mat3>& after,
                            const std::vector<Mat3>& reference);

struct CompensationScore {
  TensorRms before;
  TensorRms after;
  double residual_percent = 0.0;          // 100 · after.total / before.total
  double compensated_eq32_percent = 0.0;  // 100 · eq. (32)
  std::size_t samples = 0;
};
CompensationScore scoreCompensation(const std::vector<Mat3>& before,
                                    const std::vector<Mat3>& after,
                                    const std::vector<Mat3>& reference);

}  // namespace magtensor
