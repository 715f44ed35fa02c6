#include "magtensor/core/calibration_check.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/SVD>

namespace magtensor {

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::optional<CalibrationProblem> problem(std::string reason, std::string message) {
  return CalibrationProblem{std::move(reason), std::move(message)};
}

bool printableName(const std::string& s, std::size_t max) {
  if (s.empty() || s.size() > max) return false;
  for (unsigned char ch : s)
    if (ch < 0x20 || ch == 0x7f) return false;
  return true;
}

// First entry of `m` that is non-finite or whose |m − reference| exceeds `max`, as text.
template <typename M, typename R>
std::optional<std::string> firstOutside(const M& m, const R& reference, double max, const std::string& what) {
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) {
      const double v = m(r, c);
      if (!std::isfinite(v) || std::abs(v - reference(r, c)) > max)
        return what + "(" + std::to_string(r + 1) + "," + std::to_string(c + 1) + ") = " + num(v);
    }
  return std::nullopt;
}

double conditionNumber(const Mat3& m) {
  const auto sv = Eigen::JacobiSVD<Mat3>(m).singularValues();
  return sv(0) / sv(2);
}

// §10 eddy terms: B̂_i = M_i(B'_i − o_i) − eddy[i]·d̂, d̂ the causal difference of sensor 1's
// eddy-corrected field over samples eddy_sample_period_s apart, solved per sample from
// (I + (w0/Δt)·eddy[0]) c_k = ... (EddyFilter), so that matrix must be well conditioned too.
std::optional<CalibrationProblem> checkEddy(const Calibration& c, const std::string& name, const CalibrationLimits& L) {
  const double dt = c.eddy_sample_period_s;
  if (!std::isfinite(dt)) return problem("calibration_not_finite", name + ": eddy_sample_period_s = " + num(dt));
  bool any = false;
  for (int i = 0; i < kSensorCount; ++i) {
    if (auto w = firstOutside(c.eddy[i], Mat3::Zero(), INFINITY, "eddy"))
      return problem("calibration_not_finite", name + ": sensor " + std::to_string(i + 1) + " " + *w);
    any = any || !c.eddy[i].isZero(0.0);
  }
  if (dt < 0) return problem("calibration_bad_eddy", name + ": eddy_sample_period_s = " + num(dt) + " s is negative");
  if (c.kind != CalibrationKind::SensorLevel && (any || dt != 0))
    return problem("calibration_bad_eddy", name + " (" + toString(c.kind) +
                                               "): eddy terms belong to sensor_level calibrations only");
  if (dt == 0) {
    if (any) return problem("calibration_bad_eddy", name + ": eddy terms without a sample period (eddy_sample_period_s 0)");
    return std::nullopt;
  }
  if (dt < L.eddy_period_min_s || dt > L.eddy_period_max_s)
    return problem("calibration_out_of_bounds", name + ": eddy_sample_period_s = " + num(dt) + " s outside " +
                                                    num(L.eddy_period_min_s) + ".." + num(L.eddy_period_max_s) + " s");
  for (int i = 0; i < kSensorCount; ++i)
    if (auto w = firstOutside(c.eddy[i], Mat3::Zero(), L.eddy_max_s, "eddy"))
      return problem("calibration_out_of_bounds", name + ": sensor " + std::to_string(i + 1) + " " + *w +
                                                      " s outside ±" + num(L.eddy_max_s) + " s");
  for (int order = 1; order <= kEddyDerivativeOrder; ++order) {
    const Mat3 a = Mat3::Identity() + (backwardDifferenceWeights(order)[0] / dt) * c.eddy[0];
    const double det = a.determinant(), cond = conditionNumber(a);
    if (!(det > 0) || !(cond <= L.eddy_filter_condition_max))
      return problem("calibration_ill_conditioned",
                     name + ": the eddy filter's matrix I + (w0/dt)·eddy of sensor 1 (order " + std::to_string(order) +
                         ") has det " + num(det) + ", condition number " + num(cond) + " (limit " +
                         num(L.eddy_filter_condition_max) + ")");
  }
  return std::nullopt;
}

}  // namespace

bool calibrationKindKnown(std::int64_t raw_kind) { return raw_kind >= 0 && raw_kind <= 2; }

std::optional<CalibrationProblem> checkCalibration(const Calibration& c, const std::string& identifier,
                                                   const CalibrationLimits& L, std::int64_t now_ms) {
  const std::string name = "calibration version " + std::to_string(c.version);
  if (!printableName(c.method, L.name_max))
    return problem("calibration_unnamed", name + ": method name empty, too long or not printable");
  if (!printableName(identifier, L.name_max))
    return problem("calibration_unnamed", name + ": identifier name empty, too long or not printable");
  if (c.kind == CalibrationKind::None)
    return problem("calibration_kind", name + " (" + c.method + "): kind none is not a calibration");
  if (c.kind != CalibrationKind::Linearised && c.kind != CalibrationKind::SensorLevel)
    return problem("calibration_kind", name + " (" + c.method + "): kind unknown");
  if (c.version == 0) return problem("calibration_version", name + ": version 0 is never issued");
  const std::int64_t t = calibrationVersionTimeMs(c.version);
  if (t > now_ms + L.version_future_ms)
    return problem("calibration_version", name + " (" + c.method + ") is dated " + std::to_string(t - now_ms) +
                                              " ms in the future (limit " + std::to_string(L.version_future_ms) +
                                              " ms): refused so it cannot lock out later calibrations");
  if (!std::isfinite(c.residual_rms) || c.residual_rms < 0 || c.residual_rms > L.residual_max)
    return problem("calibration_out_of_bounds", name + ": residual_rms = " + num(c.residual_rms));

  const Eigen::Matrix<double, 3, 9> zero_e = Eigen::Matrix<double, 3, 9>::Zero();
  const Mat3 zero3 = Mat3::Zero(), eye3 = Mat3::Identity();
  if (auto p = checkEddy(c, name, L)) return p;
  if (c.kind == CalibrationKind::Linearised) {
    if (auto w = firstOutside(c.ef.E, zero_e, INFINITY, "E")) return problem("calibration_not_finite", name + ": " + *w);
    if (auto w = firstOutside(c.ef.F, zero3, INFINITY, "F")) return problem("calibration_not_finite", name + ": " + *w);
    if (auto w = firstOutside(c.ef.E, zero_e, L.e_max, "E"))
      return problem("calibration_out_of_bounds", name + ": " + *w + " outside ±" + num(L.e_max) + " 1/m");
    if (auto w = firstOutside(c.ef.F, zero3, L.f_max, "F"))
      return problem("calibration_out_of_bounds", name + ": " + *w + " outside ±" + num(L.f_max) + " nT/m");
  }
  if (c.kind == CalibrationKind::SensorLevel) {
    for (int i = 0; i < kSensorCount; ++i) {
      const auto& s = c.sensors[i];
      const std::string who = name + ": sensor " + std::to_string(i + 1) + " ";
      if (!s.M.allFinite() || !s.offset.allFinite())
        return problem("calibration_not_finite", who + "has a non-finite M or offset");
      if (auto w = firstOutside(s.M, eye3, L.m_deviation_max, "M"))
        return problem("calibration_out_of_bounds", who + *w + " deviates from identity by more than " +
                                                        num(L.m_deviation_max));
      for (int a = 0; a < 3; ++a)
        if (std::abs(s.offset[a]) > L.offset_max)
          return problem("calibration_out_of_bounds", who + "offset[" + std::to_string(a + 1) + "] = " +
                                                          num(s.offset[a]) + " nT outside ±" + num(L.offset_max));
      const double det = s.M.determinant();
      if (!(det > 0)) return problem("calibration_ill_conditioned", who + "det M = " + num(det) + " (must be > 0)");
      const double cond = conditionNumber(s.M);
      if (!(cond <= L.condition_max))
        return problem("calibration_ill_conditioned", who + "condition number of M = " + num(cond) +
                                                          " above " + num(L.condition_max));
    }
  }
  return std::nullopt;
}

std::uint64_t calibrationVersion(std::int64_t unix_ms, std::uint32_t counter) {
  const std::uint64_t t = unix_ms < 0 ? 0 : static_cast<std::uint64_t>(unix_ms);
  const std::uint64_t mask = (std::uint64_t{1} << kVersionCounterBits) - 1;
  return (t << kVersionCounterBits) | (counter & mask);
}

std::int64_t calibrationVersionTimeMs(std::uint64_t version) {
  return static_cast<std::int64_t>(version >> kVersionCounterBits);
}

std::uint64_t nextCalibrationVersion(std::uint64_t last, std::int64_t now_ms) {
  const std::uint64_t floor = calibrationVersion(now_ms, 1);
  return last >= floor ? last + 1 : floor;
}

}  // namespace magtensor
