#include "magtensor/dds/convert.hpp"

#include <chrono>
#include <stdexcept>

namespace magtensor::dds {

msg::Vector3 toMsg(const Vec3& v) {
  msg::Vector3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}
Vec3 fromMsg(const msg::Vector3& v) { return Vec3(v.x(), v.y(), v.z()); }

msg::Matrix3 toMsg(const Mat3& m) {
  msg::Matrix3 r;
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) r.m()[3 * j + k] = m(j, k);
  return r;
}
Mat3 fromMsg(const msg::Matrix3& m) {
  Mat3 r;
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) r(j, k) = m.m()[3 * j + k];
  return r;
}

msg::Quaternion toMsg(const Quat& q) {
  msg::Quaternion m;
  m.w(q.w());
  m.x(q.x());
  m.y(q.y());
  m.z(q.z());
  return m;
}
Quat fromMsg(const msg::Quaternion& q) { return Quat(q.w(), q.x(), q.y(), q.z()); }

msg::Phase toMsg(Phase p) {
  switch (p) {
    case Phase::Unspecified: return msg::PHASE_UNSPECIFIED;
    case Phase::CalibrationManoeuvre: return msg::PHASE_CALIBRATION_MANOEUVRE;
    case Phase::TargetWindow: return msg::PHASE_TARGET_WINDOW;
    case Phase::Survey: return msg::PHASE_SURVEY;
  }
  return msg::PHASE_UNSPECIFIED;
}
Phase fromMsg(msg::Phase p) {
  switch (p) {
    case msg::PHASE_CALIBRATION_MANOEUVRE: return Phase::CalibrationManoeuvre;
    case msg::PHASE_TARGET_WINDOW: return Phase::TargetWindow;
    case msg::PHASE_SURVEY: return Phase::Survey;
    default: return Phase::Unspecified;
  }
}

msg::RawArraySample toRawMsg(const RawSample& s) {
  msg::RawArraySample m;
  m.array_id(s.array_id);
  m.sequence_number(s.sequence);
  m.timestamp_ns(s.timestamp_ns);
  for (int i = 0; i < kSensorCount; ++i) m.raw()[i] = toMsg(s.raw[i]);
  m.phase(toMsg(s.phase));
  return m;
}

msg::NavigationState toNavigationMsg(const RawSample& s) {
  msg::NavigationState m;
  m.array_id(s.array_id);
  m.sequence_number(s.sequence);
  m.timestamp_ns(s.timestamp_ns);
  m.position(toMsg(s.pose.position));
  m.attitude(toMsg(s.pose.attitude));
  return m;
}

RawSample fromMsg(const msg::RawArraySample& m) {
  RawSample s;
  s.array_id = m.array_id();
  s.sequence = m.sequence_number();
  s.timestamp_ns = m.timestamp_ns();
  for (int i = 0; i < kSensorCount; ++i) s.raw[i] = fromMsg(m.raw()[i]);
  s.phase = fromMsg(m.phase());
  return s;
}

msg::SampleTruth toTruthMsg(const RawSample& s, const SampleTruth& t) {
  msg::SampleTruth m;
  m.array_id(s.array_id);
  m.sequence_number(s.sequence);
  m.timestamp_ns(s.timestamp_ns);
  m.gradient_centroid(toMsg(t.gradient_centroid));
  m.gradient_ideal(toMsg(t.gradient_ideal));
  for (int i = 0; i < kSensorCount; ++i) m.fields()[i] = toMsg(t.fields[i]);
  m.centroid_world(toMsg(t.centroid_world));
  for (const auto& d : t.targets) {
    if (m.targets().size() >= 16) break;  // bounded sequence in the IDL
    msg::DipoleTruth dt;
    dt.position(toMsg(d.position));
    dt.moment(toMsg(d.moment));
    m.targets().push_back(dt);
  }
  return m;
}

SampleTruth fromMsg(const msg::SampleTruth& m) {
  SampleTruth t;
  t.gradient_centroid = fromMsg(m.gradient_centroid());
  t.gradient_ideal = fromMsg(m.gradient_ideal());
  for (int i = 0; i < kSensorCount; ++i) t.fields[i] = fromMsg(m.fields()[i]);
  t.centroid_world = fromMsg(m.centroid_world());
  for (const auto& d : m.targets()) t.targets.push_back(Dipole{fromMsg(d.position()), fromMsg(d.moment())});
  return t;
}

msg::Calibration toMsg(const Calibration& c, std::uint32_t array_id, const std::string& identifier,
                       std::int64_t timestamp_ns) {
  msg::Calibration m;
  m.array_id(array_id);
  m.version(c.version);
  m.timestamp_ns(timestamp_ns);
  m.method(c.method.substr(0, 63));
  m.identifier(identifier.substr(0, 63));
  switch (c.kind) {
    case CalibrationKind::None: m.kind(msg::CALIBRATION_NONE); break;
    case CalibrationKind::Linearised: m.kind(msg::CALIBRATION_LINEARISED); break;
    case CalibrationKind::SensorLevel: m.kind(msg::CALIBRATION_SENSOR_LEVEL); break;
  }
  for (int j = 0; j < 3; ++j)
    for (int col = 0; col < 9; ++col) m.e()[9 * j + col] = c.ef.E(j, col);
  m.f(toMsg(c.ef.F));
  for (int i = 0; i < kSensorCount; ++i) {
    m.sensors()[i].m(toMsg(c.sensors[i].M));
    m.sensors()[i].offset(toMsg(c.sensors[i].offset));
  }
  m.rank(c.rank);
  m.parameter_count(c.parameter_count);
  for (const auto& u : c.undetermined) {
    msg::UndeterminedCombination uc;
    uc.coefficients(u);
    m.undetermined().push_back(uc);
  }
  m.pinning(c.pinning.substr(0, 511));
  m.residual_rms(c.residual_rms);
  m.samples_used(c.samples_used);
  m.segment_gaps(static_cast<std::uint32_t>(c.segment_gaps));
  m.segment_samples_missing(c.segment_samples_missing);
  m.solver_status(c.solver_status.substr(0, 511));
  m.iterations(c.iterations);
  m.wall_ms(c.wall_ms);
  for (int i = 0; i < kSensorCount; ++i) m.eddy()[i] = toMsg(c.eddy[i]);  // §10
  m.eddy_sample_period_s(c.eddy_sample_period_s);
  return m;
}

Calibration fromMsg(const msg::Calibration& m) {
  Calibration c;
  c.method = m.method().to_string();
  switch (m.kind()) {
    case msg::CALIBRATION_NONE: c.kind = CalibrationKind::None; break;
    case msg::CALIBRATION_LINEARISED: c.kind = CalibrationKind::Linearised; break;
    case msg::CALIBRATION_SENSOR_LEVEL: c.kind = CalibrationKind::SensorLevel; break;
    default: throw std::invalid_argument("calibration kind " + std::to_string(m.kind()) + " unknown");
  }
  for (int j = 0; j < 3; ++j)
    for (int col = 0; col < 9; ++col) c.ef.E(j, col) = m.e()[9 * j + col];
  c.ef.F = fromMsg(m.f());
  for (int i = 0; i < kSensorCount; ++i) {
    c.sensors[i].M = fromMsg(m.sensors()[i].m());
    c.sensors[i].offset = fromMsg(m.sensors()[i].offset());
  }
  c.rank = m.rank();
  c.parameter_count = m.parameter_count();
  for (const auto& u : m.undetermined()) c.undetermined.push_back(u.coefficients());
  c.pinning = m.pinning().to_string();
  c.residual_rms = m.residual_rms();
  c.samples_used = m.samples_used();
  c.segment_gaps = m.segment_gaps();
  c.segment_samples_missing = m.segment_samples_missing();
  c.solver_status = m.solver_status().to_string();
  c.iterations = m.iterations();
  c.wall_ms = m.wall_ms();
  c.version = m.version();
  for (int i = 0; i < kSensorCount; ++i) c.eddy[i] = fromMsg(m.eddy()[i]);  // §10
  c.eddy_sample_period_s = m.eddy_sample_period_s();  // checked, with the rest, by checkCalibration()
  return c;
}

std::int64_t wallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace magtensor::dds
