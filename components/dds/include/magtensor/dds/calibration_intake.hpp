#pragma once
// Taking a calibration off the calibration topic, shared by every component that applies one:
// decode it, offer it to the component's logic, count and log a refusal.
#include <optional>
#include <string>

#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/status.hpp"

namespace magtensor::dds {

// `offer(const Calibration&, std::uint32_t array_id)` returns an optional rejection with
// `reason` (counter code) and `message`. Returns the calibration when the logic took it.
template <typename Offer>
std::optional<Calibration> takeCalibration(const msg::Calibration& message, Counters& counters,
                                           Offer&& offer) {
  auto refuse = [&](const std::string& reason, const std::string& detail) {
    counters.rejected(reason);
    warnLog("calibration_rejected").kv("reason", reason).kv("detail", detail);
    return std::nullopt;
  };
  Calibration calibration;
  try {
    calibration = fromMsg(message);
  } catch (const std::exception& e) {
    return refuse("calibration_invalid", e.what());
  }
  if (auto rejection = offer(calibration, message.array_id()))
    return refuse(rejection->reason, rejection->message);
  return calibration;
}

}  // namespace magtensor::dds
