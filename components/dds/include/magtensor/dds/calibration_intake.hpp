#pragma once
// Taking a calibration off the calibration topic, shared by every component that applies one:
// decode it, check it (core checkCalibration(): kind, finiteness, bounds, conditioning, names,
// version plausibility), offer it to the component's logic, count and log a refusal. Nothing
// here throws: a bad message is a counted refusal, never an exception in a listener or loop.
#include <optional>
#include <string>

#include "magtensor/core/calibration_check.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/status.hpp"

namespace magtensor::dds {

// A calibration message decoded and checked, or the reason it is refused.
struct CheckedCalibration {
  std::optional<Calibration> calibration;
  CalibrationProblem problem;
};
CheckedCalibration checkCalibrationMessage(const msg::Calibration& message, const CalibrationLimits& limits) noexcept;

// Logs and counts a refused calibration (reason is the counter code).
void refuseCalibration(Counters& counters, const msg::Calibration& message, const CalibrationProblem& problem);

// `offer(const Calibration&, std::uint32_t array_id)` returns an optional rejection with
// `reason` (counter code) and `message`. Returns the calibration when the logic took it.
template <typename Offer>
std::optional<Calibration> takeCalibration(const msg::Calibration& message, const CalibrationLimits& limits,
                                           Counters& counters, Offer&& offer) {
  CheckedCalibration checked = checkCalibrationMessage(message, limits);
  if (!checked.calibration) {
    refuseCalibration(counters, message, checked.problem);
    return std::nullopt;
  }
  if (auto rejection = offer(*checked.calibration, message.array_id())) {
    refuseCalibration(counters, message, CalibrationProblem{rejection->reason, rejection->message});
    return std::nullopt;
  }
  return checked.calibration;
}

}  // namespace magtensor::dds
