// The JSON form of every topic type: IDL member names, exact round trip of every value, clear
// errors naming the member, table rows; no DDS traffic.
#include <gtest/gtest.h>

#include <cmath>

#include "topic_json.hpp"

namespace m = magtensor::msg;
using nlohmann::json;

namespace {
m::Vector3 v3(double x, double y, double z) {
  m::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}
m::RawArraySample raw() {
  m::RawArraySample r;
  r.array_id(3);
  r.sequence_number(18446744073709551615ull);
  r.timestamp_ns(-5);
  for (int k = 0; k < 4; ++k) r.raw()[k] = v3(0.1 * k + 1e-300, -20000.123456789012345, std::nextafter(1.0, 2.0));
  r.phase(m::PHASE_TARGET_WINDOW);
  return r;
}
}  // namespace

TEST(TopicJson, RawSampleRoundTripsExactly) {
  const auto r = raw();
  const json j = r;
  EXPECT_EQ(j["phase"], "PHASE_TARGET_WINDOW");
  EXPECT_EQ(j["raw"].size(), 4u);
  EXPECT_EQ(j["raw"][2]["y"].get<double>(), -20000.123456789012345);
  const json parsed = json::parse(j.dump());  // through text, as in a recording
  EXPECT_EQ(parsed.get<m::RawArraySample>(), r);
}

TEST(TopicJson, EveryTypeRoundTrips) {
  m::Calibration c;
  c.version(7);
  c.method("uniform-field");
  c.kind(m::CALIBRATION_SENSOR_LEVEL);
  c.e()[26] = 1.0 / 3.0;
  c.undetermined().resize(2);
  c.undetermined()[1].coefficients({0.5, -0.25});
  c.sensors()[3].offset(v3(1, 2, 3));
  EXPECT_EQ(json::parse(json(c).dump()).get<m::Calibration>(), c);
  m::ComponentStatus s;
  s.component_name("compensation");
  s.state(m::STATE_ERROR);
  m::RejectCount rc;
  rc.reason("wrong_field_count");
  rc.count(2);
  s.reject_reasons().push_back(rc);
  m::QosEventCount qe;
  qe.topic("magtensor/tensor");
  qe.kind("sample_lost");
  qe.count(3);
  s.qos_events().push_back(qe);
  s.sample_lost(3);
  EXPECT_EQ(json::parse(json(s).dump()).get<m::ComponentStatus>(), s);
  m::TargetEstimate e;
  e.quality(0.75);
  e.position_covariance().m()[4] = 2.5e-3;
  EXPECT_EQ(json::parse(json(e).dump()).get<m::TargetEstimate>(), e);
  m::Target g;
  g.target_id(4);
  g.state(m::TARGET_CLOSED);
  g.overlapping(true);
  g.overlap_reasons(m::OVERLAP_RESIDUAL | m::OVERLAP_DISAGREEMENT);
  g.quality_detail("overlapping fields: ...");
  g.position().z(-2.5);
  const json gj = json(g);
  EXPECT_EQ(gj["state"], "TARGET_CLOSED");
  EXPECT_EQ(gj["overlap_reasons"], 3);
  EXPECT_EQ(json::parse(gj.dump()).get<m::Target>(), g);
  m::TensorSample t;
  t.compensated_valid(true);
  t.calibration_method("joint");
  t.raw_invariants().contraction(123.25);
  EXPECT_EQ(json::parse(json(t).dump()).get<m::TensorSample>(), t);
  m::SampleTruth tr;
  tr.targets().resize(2);
  tr.targets()[1].moment(v3(0, 0, 1e4));
  EXPECT_EQ(json::parse(json(tr).dump()).get<m::SampleTruth>(), tr);
  m::CalibrationRequest rq;
  rq.kind(m::REQUEST_RESET);
  rq.requester("cyclone");
  EXPECT_EQ(json::parse(json(rq).dump()).get<m::CalibrationRequest>(), rq);
  m::NavigationState n;
  n.attitude().w(0.5);
  n.attitude().z(-0.5);
  EXPECT_EQ(json::parse(json(n).dump()).get<m::NavigationState>(), n);
}

TEST(TopicJson, ErrorsNameTheMember) {
  json j = raw();
  j.erase("raw");
  try {
    j.get<m::RawArraySample>();
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_STREQ(e.what(), "missing member 'raw'");
  }
  j = raw();
  j["phase"] = "PHASE_BOGUS";
  try {
    j.get<m::RawArraySample>();
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("member 'phase': Phase 'PHASE_BOGUS' unknown; known: PHASE_UNSPECIFIED"),
              std::string::npos) << e.what();
  }
  json s = m::ComponentStatus();
  s["component_name"] = std::string(65, 'x');
  EXPECT_THROW(s.get<m::ComponentStatus>(), std::invalid_argument);
}

TEST(TopicJson, TopicsByRoleOrName) {
  EXPECT_EQ(magtensor::tools::topicInfo("magtensor/raw_array_sample").role, "raw_sample");
  EXPECT_EQ(magtensor::tools::topicInfo("target_estimate").units["residual_rms"], "nT");
  EXPECT_THROW(magtensor::tools::topicInfo("tensors"), std::invalid_argument);
  EXPECT_EQ(magtensor::tools::topicInfo("magtensor/target").type_name, "magtensor::msg::Target");
  EXPECT_EQ(magtensor::tools::topicInfo("target").units["closest_range"], "m");
  EXPECT_EQ(magtensor::tools::topicInfos().size(), 9u);
}

TEST(TopicJson, TableHeaderAndRowAlign) {
  const json j = raw();
  const auto h = magtensor::tools::tableHeader(j);
  const auto r = magtensor::tools::tableRow(j);
  EXPECT_EQ(std::count(h.begin(), h.end(), '\t'), std::count(r.begin(), r.end(), '\t'));
  EXPECT_NE(h.find("/raw/3/z"), std::string::npos);
  EXPECT_NE(r.find("PHASE_TARGET_WINDOW"), std::string::npos);
}
