#include <gtest/gtest.h>

#include "magtensor/core/metrics.hpp"

namespace magtensor {
namespace {

Mat3 diag(double a, double b, double c) { return Vec3(a, b, c).asDiagonal(); }

// Hand-made: two samples with reference norm 5; the ratios in eq. (32) are exact to rounding.
TEST(Metrics, Eq32OnHandMadeCase) {
  const std::vector<Mat3> ref{diag(3, 4, 0), diag(3, 4, 0)};
  const std::vector<Mat3> before{diag(3, 4, 12), diag(6, 8, 0)};  // norms 13 and 10
  const std::vector<Mat3> after{diag(3, 4, 0) * 1.1, diag(3, 4, 0) * 0.8};  // norms 5.5 and 4
  // ε = ½(|5.5−5|/|13−5| + |4−5|/|10−5|) = ½(0.0625 + 0.2) = 0.13125
  EXPECT_NEAR(compensationRateEq32(before, after, ref), 1.0 - 0.13125, 1e-14);
}

TEST(Metrics, RmsPerComponentAndTotal) {
  const std::vector<Mat3> ref{Mat3::Zero(), Mat3::Zero()};
  Mat3 a = Mat3::Zero(), b = Mat3::Zero();
  a(0, 1) = 3.0;
  b(0, 1) = 4.0;
  b(2, 2) = 2.0;
  const TensorRms r = tensorRms({a, b}, ref);
  EXPECT_NEAR(r.per_component(0, 1), std::sqrt((9.0 + 16.0) / 2.0), 1e-15);
  EXPECT_NEAR(r.per_component(2, 2), std::sqrt(4.0 / 2.0), 1e-15);
  EXPECT_EQ(r.per_component(1, 1), 0.0);
  EXPECT_NEAR(r.total, std::sqrt((9.0 + 16.0 + 4.0) / 2.0), 1e-15);
}

TEST(Metrics, ScoreCombinesBeforeAndAfter) {
  const std::vector<Mat3> ref{diag(3, 4, 0)};
  const std::vector<Mat3> before{diag(3, 4, 12)};
  const std::vector<Mat3> after{diag(3, 4, 3)};
  const CompensationScore s = scoreCompensation(before, after, ref);
  EXPECT_NEAR(s.residual_percent, 100.0 * 3.0 / 12.0, 1e-12);
  EXPECT_NEAR(s.compensated_eq32_percent, 100.0 * (1.0 - (std::sqrt(34.0) - 5.0) / 8.0), 1e-12);
  EXPECT_EQ(s.samples, 1u);
}

TEST(Metrics, RefusesMismatchedOrEmptyInput) {
  EXPECT_THROW(tensorRms({Mat3::Zero()}, {}), std::invalid_argument);
  EXPECT_THROW(tensorRms({}, {}), std::invalid_argument);
  EXPECT_THROW(compensationRateEq32({diag(1, 0, 0)}, {diag(1, 0, 0)}, {diag(1, 0, 0)}),
               std::invalid_argument);  // no error before: eq. (32) undefined
}

}  // namespace
}  // namespace magtensor
