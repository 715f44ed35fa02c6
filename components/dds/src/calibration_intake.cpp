#include "magtensor/dds/calibration_intake.hpp"

#include "magtensor/identification/calibration_limits.hpp"

namespace magtensor::dds {

CheckedCalibration checkCalibrationMessage(const msg::Calibration& message, const CalibrationLimits& limits) noexcept {
  CheckedCalibration r;
  try {
    if (!calibrationKindKnown(static_cast<std::int64_t>(message.kind()))) {
      r.problem = {"calibration_kind", "calibration version " + std::to_string(message.version()) + ": kind " +
                                           std::to_string(static_cast<std::int64_t>(message.kind())) + " unknown"};
      return r;
    }
    Calibration c = fromMsg(message);
    if (auto p = checkCalibration(c, message.identifier().to_string(), limits, wallClockNs() / 1000000)) {
      r.problem = *p;
      return r;
    }
    r.calibration = std::move(c);
  } catch (const std::exception& e) {
    r.problem = {"calibration_invalid", e.what()};
  } catch (...) {
    r.problem = {"calibration_invalid", "unknown error decoding the calibration"};
  }
  return r;
}

void refuseCalibration(Counters& counters, const msg::Calibration& message, const CalibrationProblem& problem) {
  counters.rejected(problem.reason);
  warnLog("calibration_rejected")
      .kv("reason", problem.reason)
      .kv("version", message.version())
      .kv("identifier", message.identifier().to_string())
      .kv("detail", problem.message);
}

CalibrationLimits readCalibrationLimits(const XmlConfig& xml, const tinyxml2::XMLElement* component,
                                        const SensorVectors& positions, const std::optional<ErrorRanges>& ranges) {
  const auto* e = xml.child(component, "calibration_check", false);
  const double margin = e ? xml.number(e, "margin", 3.0) : 3.0;
  if (!(margin >= 1.0)) xml.fail(e, "margin must be at least 1");
  CalibrationLimits L = ranges ? calibrationLimitsFor(*ranges, Tetrahedron(positions), margin) : CalibrationLimits{};
  if (!e) return L;
  auto positive = [&](const char* name, double& field) { field = xml.positive(e, name, field); };
  positive("e_max", L.e_max);
  positive("f_max_nT_per_m", L.f_max);
  positive("m_deviation_max", L.m_deviation_max);
  positive("offset_max_nT", L.offset_max);
  positive("condition_max", L.condition_max);
  positive("residual_max", L.residual_max);
  positive("eddy_max_s", L.eddy_max_s);
  positive("eddy_period_min_s", L.eddy_period_min_s);
  positive("eddy_period_max_s", L.eddy_period_max_s);
  positive("eddy_filter_condition_max", L.eddy_filter_condition_max);
  if (L.eddy_period_max_s < L.eddy_period_min_s) xml.fail(e, "eddy_period_max_s must not be below eddy_period_min_s");
  const long future = xml.integer(e, "version_future_ms", L.version_future_ms, 0, 86400000L);
  if (future < 0 || future > 86400000L) xml.fail(e, "version_future_ms must be in 0..86400000");
  L.version_future_ms = future;
  if (L.condition_max < 1) xml.fail(e, "condition_max must be at least 1");
  return L;
}

}  // namespace magtensor::dds
