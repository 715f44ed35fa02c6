// libFuzzer: CDR bytes off the wire -> msg::Calibration / msg::RawArraySample -> fromMsg and
// the calibration intake (checkCalibrationMessage): never an exception, never a crash.
#include <cstdint>
#include <cstring>

#include "calibrationPubSubTypes.h"
#include "magtensor/dds/calibration_intake.hpp"
#include "sensorPubSubTypes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace magtensor;
  if (size > 1 << 16) return 0;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  {
    msg::CalibrationPubSubType type;
    msg::Calibration c;
    bool ok = false;
    try {
      ok = type.deserialize(&payload, &c);
    } catch (...) {  // Fast CDR throws on short input: the reader drops such a sample
    }
    if (ok) (void)dds::checkCalibrationMessage(c, CalibrationLimits{});  // noexcept
  }
  {
    msg::RawArraySamplePubSubType type;
    msg::RawArraySample s;
    bool ok = false;
    try {
      ok = type.deserialize(&payload, &s);
    } catch (...) {
    }
    if (ok) (void)dds::fromMsg(s);
  }
  return 0;
}
