#include <cmath>
#include <cstdio>

#include "methods.hpp"

namespace magtensor::detail {

void requireFinite(const std::vector<SensorVectors>& samples, const std::string& what) {
  static const char* kAxis = "xyz";
  for (std::size_t s = 0; s < samples.size(); ++s)
    for (int i = 0; i < kSensorCount; ++i)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(samples[s][i][c]))
          throw IdentificationError(what + " sample " + std::to_string(s) + ", sensor " +
                                    std::to_string(i + 1) + ", component " + kAxis[c] + " is " +
                                    (std::isnan(samples[s][i][c]) ? "NaN" : "infinite"));
}

void requireSamples(const std::vector<SensorVectors>& samples, std::size_t minimum,
                    const std::string& method, const std::string& what) {
  if (samples.empty())
    throw IdentificationError(method + ": no " + what + " samples in the input (needs at least " +
                              std::to_string(minimum) + ")");
  if (samples.size() < minimum)
    throw IdentificationError(method + ": too few " + what + " samples: " +
                              std::to_string(samples.size()) + ", needs at least " +
                              std::to_string(minimum));
}

void requireAttitudeVariation(const std::vector<SensorVectors>& manoeuvre, const std::string& method) {
  Eigen::MatrixXd design(static_cast<Eigen::Index>(manoeuvre.size()), 4);
  for (std::size_t s = 0; s < manoeuvre.size(); ++s) {
    const Vec3& b = manoeuvre[s][0];
    const double n = b.norm();
    if (!(n > 0.0))
      throw IdentificationError(method + ": manoeuvre sample " + std::to_string(s) +
                                " has a zero sensor-1 reading");
    design.row(static_cast<Eigen::Index>(s)) << b.transpose() / n, 1.0;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(design);
  const Eigen::VectorXd sv = svd.singularValues();
  if (sv.size() < 2 || sv[1] <= kRankRelativeTolerance * sv[0])
    throw IdentificationError(
        method + ": all " + std::to_string(manoeuvre.size()) +
        " manoeuvre samples are at one attitude (sensor-1 field direction does not vary): "
        "E cannot be separated from F; vary heading, pitch and roll");
}

void checkAttitudes(const IdentificationInput& input, const std::string& method) {
  if (input.manoeuvre_attitude.empty()) return;
  if (input.manoeuvre_attitude.size() != input.manoeuvre.size())
    throw IdentificationError(method + ": " + std::to_string(input.manoeuvre_attitude.size()) +
                              " manoeuvre attitudes for " + std::to_string(input.manoeuvre.size()) +
                              " manoeuvre samples");
  for (std::size_t s = 0; s < input.manoeuvre_attitude.size(); ++s) {
    const Quat& q = input.manoeuvre_attitude[s];
    if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6)
      throw IdentificationError(method + ": manoeuvre attitude " + std::to_string(s) +
                                " is not a finite unit quaternion");
  }
}

std::string describe(const BoundedSolution& sol) {
  char text[200];
  std::snprintf(text, sizeof text, "Ipopt %s, %d bounds active%s", sol.status.c_str(),
                sol.active_bounds, sol.polished ? ", active-set polished" : "");
  return text;
}

void fillRank(Calibration& cal, const RankAnalysis& analysis) {
  cal.rank = analysis.rank;
  cal.parameter_count = analysis.parameter_count;
  cal.undetermined = analysis.undeterminedList();
  cal.pinning = minimumNormPinning(analysis);
}

}  // namespace magtensor::detail
