#include "topic_json.hpp"

#include <sstream>
#include <stdexcept>

namespace magtensor::msg {
using nlohmann::json;

namespace {
// Reads member `name` of object j into out, naming the member when it is missing or wrong.
template <class T>
void field(const json& j, const char* name, T& out) {
  if (!j.is_object()) throw std::invalid_argument("expected a JSON object");
  auto it = j.find(name);
  if (it == j.end()) throw std::invalid_argument(std::string("missing member '") + name + "'");
  try {
    out = it->get<T>();
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("member '") + name + "': " + e.what());
  }
}

template <class E, size_t N>
void enumFrom(const json& j, E& out, const char* const (&names)[N], const char* type) {
  if (!j.is_string()) throw std::invalid_argument(std::string(type) + " must be a string such as '" + names[0] + "'");
  const auto s = j.get<std::string>();
  for (size_t i = 0; i < N; ++i)
    if (s == names[i]) {
      out = static_cast<E>(i);
      return;
    }
  std::string known;
  for (size_t i = 0; i < N; ++i) known += (i ? ", " : "") + std::string(names[i]);
  throw std::invalid_argument(std::string(type) + " '" + s + "' unknown; known: " + known);
}
template <class E, size_t N>
void enumTo(json& j, E v, const char* const (&names)[N]) {
  const auto i = static_cast<size_t>(v);
  j = i < N ? json(names[i]) : json(i);  // a value outside the IDL enum is shown as its number
}

const char* const kPhase[] = {"PHASE_UNSPECIFIED", "PHASE_CALIBRATION_MANOEUVRE", "PHASE_TARGET_WINDOW",
                              "PHASE_SURVEY"};
const char* const kCalibrationKind[] = {"CALIBRATION_NONE", "CALIBRATION_LINEARISED", "CALIBRATION_SENSOR_LEVEL"};
const char* const kRequestKind[] = {"REQUEST_START_MANOEUVRE",     "REQUEST_STOP_MANOEUVRE", "REQUEST_START_TARGET_WINDOW",
                                    "REQUEST_STOP_TARGET_WINDOW", "REQUEST_IDENTIFY_NOW",   "REQUEST_RESET"};
const char* const kTargetState[] = {"TARGET_OPEN", "TARGET_CLOSED"};
const char* const kState[] = {"STATE_STARTING", "STATE_RUNNING", "STATE_IDLE", "STATE_ERROR", "STATE_STOPPING"};
}  // namespace

#define TO(f) j[#f] = v.f();
#define FROM(f) field(j, #f, v.f());

void to_json(json& j, const Vector3& v) { TO(x) TO(y) TO(z) }
void from_json(const json& j, Vector3& v) { FROM(x) FROM(y) FROM(z) }
void to_json(json& j, const Quaternion& v) { TO(w) TO(x) TO(y) TO(z) }
void from_json(const json& j, Quaternion& v) { FROM(w) FROM(x) FROM(y) FROM(z) }
void to_json(json& j, const Matrix3& v) { TO(m) }
void from_json(const json& j, Matrix3& v) { FROM(m) }
void to_json(json& j, const Phase& v) { enumTo(j, v, kPhase); }
void from_json(const json& j, Phase& v) { enumFrom(j, v, kPhase, "Phase"); }
void to_json(json& j, const CalibrationKind& v) { enumTo(j, v, kCalibrationKind); }
void from_json(const json& j, CalibrationKind& v) { enumFrom(j, v, kCalibrationKind, "CalibrationKind"); }
void to_json(json& j, const RequestKind& v) { enumTo(j, v, kRequestKind); }
void from_json(const json& j, RequestKind& v) { enumFrom(j, v, kRequestKind, "RequestKind"); }
void to_json(json& j, const TargetState& v) { enumTo(j, v, kTargetState); }
void from_json(const json& j, TargetState& v) { enumFrom(j, v, kTargetState, "TargetState"); }
void to_json(json& j, const ComponentState& v) { enumTo(j, v, kState); }
void from_json(const json& j, ComponentState& v) { enumFrom(j, v, kState, "ComponentState"); }

#define RAW(X) X(array_id) X(sequence_number) X(timestamp_ns) X(raw) X(phase)
void to_json(json& j, const RawArraySample& v) { RAW(TO) }
void from_json(const json& j, RawArraySample& v) { RAW(FROM) }
#define NAV(X) X(array_id) X(sequence_number) X(timestamp_ns) X(position) X(attitude)
void to_json(json& j, const NavigationState& v) { NAV(TO) }
void from_json(const json& j, NavigationState& v) { NAV(FROM) }
#define DIPOLE(X) X(position) X(moment)
void to_json(json& j, const DipoleTruth& v) { DIPOLE(TO) }
void from_json(const json& j, DipoleTruth& v) { DIPOLE(FROM) }
#define TRUTH(X) \
  X(array_id) X(sequence_number) X(timestamp_ns) X(gradient_centroid) X(gradient_ideal) X(fields) X(centroid_world) X(targets)
void to_json(json& j, const SampleTruth& v) { TRUTH(TO) }
void from_json(const json& j, SampleTruth& v) {
  TRUTH(FROM)
  if (v.targets().size() > 16) throw std::invalid_argument("member 'targets': more than 16 (the IDL bound)");
}
#define INV(X) X(trace) X(asymmetry_norm) X(contraction)
void to_json(json& j, const TensorInvariants& v) { INV(TO) }
void from_json(const json& j, TensorInvariants& v) { INV(FROM) }
#define TENSOR(X)                                                                                             \
  X(array_id) X(sequence_number) X(source_timestamp_ns) X(compensation_timestamp_ns) X(raw_gradient)         \
  X(raw_invariants) X(compensated_valid) X(compensated_gradient) X(compensated_invariants) X(calibrated_field) \
  X(calibration_version) X(calibration_method)
void to_json(json& j, const TensorSample& v) { TENSOR(TO) }
void from_json(const json& j, TensorSample& v) { TENSOR(FROM) }
#define CORR(X) X(m) X(offset)
void to_json(json& j, const SensorCorrection& v) { CORR(TO) }
void from_json(const json& j, SensorCorrection& v) { CORR(FROM) }
void to_json(json& j, const UndeterminedCombination& v) { TO(coefficients) }
void from_json(const json& j, UndeterminedCombination& v) { FROM(coefficients) }
#define CAL(X)                                                                                                     \
  X(array_id) X(version) X(timestamp_ns) X(method) X(identifier) X(kind) X(e) X(f) X(sensors) X(rank)             \
  X(parameter_count) X(undetermined) X(pinning) X(residual_rms) X(samples_used) X(solver_status) X(iterations) \
  X(wall_ms) X(eddy) X(eddy_sample_period_s)
void to_json(json& j, const Calibration& v) { CAL(TO) }
void from_json(const json& j, Calibration& v) { CAL(FROM) }
#define REQ(X) X(array_id) X(request_id) X(timestamp_ns) X(kind) X(requester)
void to_json(json& j, const CalibrationRequest& v) { REQ(TO) }
void from_json(const json& j, CalibrationRequest& v) { REQ(FROM) }
#define EST(X)                                                                                                   \
  X(array_id) X(target_id) X(first_sequence) X(last_sequence) X(first_timestamp_ns) X(last_timestamp_ns)        \
  X(estimate_timestamp_ns) X(position) X(moment) X(position_covariance) X(moment_covariance) X(quality)        \
  X(residual_rms) X(calibration_version)
void to_json(json& j, const TargetEstimate& v) { EST(TO) }
void from_json(const json& j, TargetEstimate& v) { EST(FROM) }
#define TGT(X)                                                                                                   \
  X(array_id) X(target_id) X(state) X(first_sequence) X(last_sequence) X(first_timestamp_ns) X(last_timestamp_ns) \
  X(update_timestamp_ns) X(position) X(moment) X(position_covariance) X(moment_covariance) X(closest_range)   \
  X(samples) X(fit_samples) X(residual_rms) X(signal_rms) X(noise) X(confident) X(overlapping)               \
  X(overlap_reasons) X(quality_detail) X(calibration_version) X(pair_target_id)
void to_json(json& j, const Target& v) { TGT(TO) }
void from_json(const json& j, Target& v) { TGT(FROM) }
#define REJ(X) X(reason) X(count)
void to_json(json& j, const RejectCount& v) { REJ(TO) }
void from_json(const json& j, RejectCount& v) { REJ(FROM) }
#define QOSEV(X) X(topic) X(kind) X(count)
void to_json(json& j, const QosEventCount& v) { QOSEV(TO) }
void from_json(const json& j, QosEventCount& v) { QOSEV(FROM) }
#define STATUS(X)                                                                                               \
  X(component_name) X(host) X(process_id) X(timestamp_ns) X(state) X(detail) X(received) X(published) \
  X(rejected) X(reject_reasons) X(deadline_missed) X(liveliness_changed) X(incompatible_qos) X(sample_lost)  \
  X(sample_rejected) X(queue_dropped) X(qos_events)
void to_json(json& j, const ComponentStatus& v) { STATUS(TO) }
void from_json(const json& j, ComponentStatus& v) {
  STATUS(FROM)
  if (v.reject_reasons().size() > 16) throw std::invalid_argument("member 'reject_reasons': more than 16 (the IDL bound)");
  if (v.qos_events().size() > 32) throw std::invalid_argument("member 'qos_events': more than 32 (the IDL bound)");
}
#undef TO
#undef FROM
}  // namespace magtensor::msg

namespace magtensor::tools {
using nlohmann::json;

const std::vector<TopicInfo>& topicInfos() {
  // Units as in idl/TOPICS.md; members not listed are counts, ids, flags, names or enums.
  static const std::vector<TopicInfo> infos = {
      {"raw_sample", "magtensor::msg::RawArraySample", {{"timestamp_ns", "ns"}, {"raw", "nT (body frame)"}}},
      {"navigation", "magtensor::msg::NavigationState",
       {{"timestamp_ns", "ns"}, {"position", "m (world NED)"}, {"attitude", "unit quaternion body->world"}}},
      {"truth", "magtensor::msg::SampleTruth",
       {{"timestamp_ns", "ns"}, {"gradient_centroid", "nT/m (body)"}, {"gradient_ideal", "nT/m (body)"},
        {"fields", "nT (body)"}, {"centroid_world", "m (world NED)"},
        {"targets", "position m, moment A*m^2 (world NED)"}}},
      {"tensor", "magtensor::msg::TensorSample",
       {{"source_timestamp_ns", "ns"}, {"compensation_timestamp_ns", "ns since the Unix epoch"},
        {"raw_gradient", "nT/m (body, row-major)"}, {"raw_invariants", "nT/m"},
        {"compensated_gradient", "nT/m (body, row-major)"}, {"compensated_invariants", "nT/m"},
        {"calibrated_field", "nT (body)"}}},
      {"calibration", "magtensor::msg::Calibration",
       {{"timestamp_ns", "ns since the Unix epoch"}, {"e", "1/m"}, {"f", "nT/m"},
        {"sensors", "m dimensionless, offset nT"}, {"residual_rms", "nT/m or nT, per method"}, {"wall_ms", "ms"}}},
      {"calibration_request", "magtensor::msg::CalibrationRequest", {{"timestamp_ns", "ns"}}},
      {"target_estimate", "magtensor::msg::TargetEstimate",
       {{"first_timestamp_ns", "ns"}, {"last_timestamp_ns", "ns"}, {"estimate_timestamp_ns", "ns since the Unix epoch"},
        {"position", "m (world NED)"}, {"moment", "A*m^2 (world NED)"}, {"position_covariance", "m^2"},
        {"moment_covariance", "(A*m^2)^2"}, {"quality", "0..1"}, {"residual_rms", "nT"}}},
      {"target", "magtensor::msg::Target",
       {{"first_timestamp_ns", "ns"}, {"last_timestamp_ns", "ns"}, {"update_timestamp_ns", "ns since the Unix epoch"},
        {"position", "m (world NED)"}, {"moment", "A*m^2 (world NED)"}, {"position_covariance", "m^2"},
        {"moment_covariance", "(A*m^2)^2"}, {"closest_range", "m"}, {"residual_rms", "nT"}, {"signal_rms", "nT"},
        {"noise", "nT"}, {"overlap_reasons", "bits: 1 residual, 2 disagreement, 4 neighbour, 8 unresolved"}}},
      {"status", "magtensor::msg::ComponentStatus", {{"timestamp_ns", "ns since the Unix epoch"}}, false},
  };
  return infos;
}

const TopicInfo& topicInfo(const std::string& role_or_name) {
  std::string role = role_or_name;
  const std::string prefix = "magtensor/";
  if (role.rfind(prefix, 0) == 0) role = role.substr(prefix.size());
  if (role == "raw_array_sample") role = "raw_sample";  // the raw role's default topic name
  std::string known;
  for (const auto& i : topicInfos()) {
    if (i.role == role) return i;
    known += (known.empty() ? "" : ", ") + i.role;
  }
  throw std::invalid_argument("unknown topic '" + role_or_name + "'; known: " + known +
                              " (or their names magtensor/...)");
}

std::string tableHeader(const json& sample) {
  std::string out;
  const json flat = sample.flatten();  // kept alive: items() refers to it
  for (const auto& [k, v] : flat.items()) out += (out.empty() ? "" : "\t") + k;
  return out;
}
std::string tableRow(const json& sample) {
  std::string out;
  bool first = true;
  const json flat = sample.flatten();
  for (const auto& [k, v] : flat.items()) {
    out += first ? "" : "\t";
    out += v.is_string() ? v.get<std::string>() : v.dump();
    first = false;
  }
  return out;
}

}  // namespace magtensor::tools
