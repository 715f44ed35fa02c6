#pragma once
// JSON form of every magtensor topic type (nlohmann-json), used by magtensor-echo,
// magtensor-record and magtensor-replay. The JSON mirrors the IDL exactly: a struct is an
// object with the IDL member names, an array or sequence is a JSON array, an enum is its IDL
// name ("PHASE_SURVEY"), a bounded string a string. Doubles round-trip exactly (nlohmann
// prints the shortest text that parses back to the same double). Format: components/tools/RECORDING.md.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrationPubSubTypes.h"
#include "sensorPubSubTypes.h"
#include "statusPubSubTypes.h"
#include "targetPubSubTypes.h"
#include "tensorPubSubTypes.h"

namespace eprosima::fastrtps {
template <size_t N>
void to_json(nlohmann::json& j, const fixed_string<N>& s) {
  j = s.to_string();
}
template <size_t N>
void from_json(const nlohmann::json& j, fixed_string<N>& s) {
  const auto text = j.get<std::string>();
  // fixed_string<N> holds N characters; the IDL bound string<N> allows the same.
  if (text.size() > N)
    throw std::invalid_argument("string of " + std::to_string(text.size()) + " characters exceeds its bound " +
                                std::to_string(N));
  s = text;
}
}  // namespace eprosima::fastrtps

namespace magtensor::msg {
#define MAGTENSOR_JSON_DECLARE(T)                  \
  void to_json(nlohmann::json& j, const T& v);     \
  void from_json(const nlohmann::json& j, T& v);
MAGTENSOR_JSON_DECLARE(Vector3)
MAGTENSOR_JSON_DECLARE(Quaternion)
MAGTENSOR_JSON_DECLARE(Matrix3)
MAGTENSOR_JSON_DECLARE(Phase)
MAGTENSOR_JSON_DECLARE(RawArraySample)
MAGTENSOR_JSON_DECLARE(NavigationState)
MAGTENSOR_JSON_DECLARE(DipoleTruth)
MAGTENSOR_JSON_DECLARE(SampleTruth)
MAGTENSOR_JSON_DECLARE(TensorInvariants)
MAGTENSOR_JSON_DECLARE(TensorSample)
MAGTENSOR_JSON_DECLARE(CalibrationKind)
MAGTENSOR_JSON_DECLARE(SensorCorrection)
MAGTENSOR_JSON_DECLARE(UndeterminedCombination)
MAGTENSOR_JSON_DECLARE(Calibration)
MAGTENSOR_JSON_DECLARE(RequestKind)
MAGTENSOR_JSON_DECLARE(CalibrationRequest)
MAGTENSOR_JSON_DECLARE(TargetEstimate)
MAGTENSOR_JSON_DECLARE(TargetState)
MAGTENSOR_JSON_DECLARE(Target)
MAGTENSOR_JSON_DECLARE(ComponentState)
MAGTENSOR_JSON_DECLARE(RejectCount)
MAGTENSOR_JSON_DECLARE(QosEventCount)
MAGTENSOR_JSON_DECLARE(ComponentStatus)
#undef MAGTENSOR_JSON_DECLARE
}  // namespace magtensor::msg

namespace magtensor::tools {

// What a tool needs to know about one topic role (the roles of dds::topicRoles()).
struct TopicInfo {
  std::string role;           // "tensor"
  std::string type_name;      // "magtensor::msg::TensorSample"
  nlohmann::json units;       // member path -> unit ("raw_gradient": "nT/m")
  bool keyed_by_array = true; // false for status (key component_name)
};
const std::vector<TopicInfo>& topicInfos();
// By role ("tensor") or default topic name ("magtensor/tensor"). Throws std::invalid_argument
// naming the known roles when there is no such topic.
const TopicInfo& topicInfo(const std::string& role_or_name);

// Calls f(T{}, PubSubType{}) with the IDL type and Fast DDS type support of a role.
template <class F>
void withTopicType(const std::string& role, F&& f) {
  namespace m = magtensor::msg;
  if (role == "raw_sample") f(m::RawArraySample{}, m::RawArraySamplePubSubType{});
  else if (role == "navigation") f(m::NavigationState{}, m::NavigationStatePubSubType{});
  else if (role == "truth") f(m::SampleTruth{}, m::SampleTruthPubSubType{});
  else if (role == "tensor") f(m::TensorSample{}, m::TensorSamplePubSubType{});
  else if (role == "calibration") f(m::Calibration{}, m::CalibrationPubSubType{});
  else if (role == "calibration_request") f(m::CalibrationRequest{}, m::CalibrationRequestPubSubType{});
  else if (role == "target_estimate") f(m::TargetEstimate{}, m::TargetEstimatePubSubType{});
  else if (role == "target") f(m::Target{}, m::TargetPubSubType{});
  else if (role == "status") f(m::ComponentStatus{}, m::ComponentStatusPubSubType{});
  else throw std::invalid_argument("no topic role '" + role + "'");
}

// One line of a table: the leaf values of a sample's JSON in flattened-key order, and the
// header naming them ("/raw/0/x"), tab-separated.
std::string tableHeader(const nlohmann::json& sample);
std::string tableRow(const nlohmann::json& sample);

}  // namespace magtensor::tools
