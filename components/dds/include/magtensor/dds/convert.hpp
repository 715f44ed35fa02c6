#pragma once
// Conversions between the core value types and the generated IDL types (idl/*.idl). Lossless:
// doubles are copied, so a value that crossed DDS equals the value that was sent.
#include <cstdint>
#include <string>

#include "calibration.h"
#include "sensor.h"
#include "tensor.h"
#include "magtensor/core/calibration.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor::dds {

msg::Vector3 toMsg(const Vec3& v);
Vec3 fromMsg(const msg::Vector3& v);
msg::Matrix3 toMsg(const Mat3& m);
Mat3 fromMsg(const msg::Matrix3& m);
msg::Quaternion toMsg(const Quat& q);
Quat fromMsg(const msg::Quaternion& q);
msg::Phase toMsg(Phase p);
Phase fromMsg(msg::Phase p);

msg::RawArraySample toRawMsg(const RawSample& s);
msg::NavigationState toNavigationMsg(const RawSample& s);
// Raw part only; the pose stays at its default (navigation is a separate topic).
RawSample fromMsg(const msg::RawArraySample& m);
msg::SampleTruth toTruthMsg(const RawSample& s, const SampleTruth& t);
SampleTruth fromMsg(const msg::SampleTruth& m);

msg::Calibration toMsg(const Calibration& c, std::uint32_t array_id, const std::string& identifier,
                       std::int64_t timestamp_ns);
Calibration fromMsg(const msg::Calibration& m);

std::int64_t wallClockNs();

}  // namespace magtensor::dds
