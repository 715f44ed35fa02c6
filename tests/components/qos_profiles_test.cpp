// Every deploy/qos/*.xml file is loaded with Fast DDS's own XML parser, and every named
// profile in it resolves (through the DDS API the components use) to the QoS the file states.
// The expected values are read from the file independently with tinyxml2.
#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "magtensor/dds/participant.hpp"

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;
using magtensor::dds::DdsError;
using magtensor::dds::loadQosProfiles;

namespace {

std::vector<std::string> qosFiles() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(MAGTENSOR_SOURCE_DIR) / "deploy" / "qos"))
    if (e.path().extension() == ".xml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// What a profile in the file states, read with tinyxml2 (absent = Fast DDS default).
struct Stated {
  std::string name, kind;  // kind: data_writer / data_reader
  std::string reliability, durability, history_kind, liveliness_kind;
  int depth = -1;
  double deadline_s = -1, lease_s = -1, announce_s = -1;
};

const char* text(const tinyxml2::XMLElement* e, const char* path1, const char* path2 = nullptr) {
  if (!e) return nullptr;
  e = e->FirstChildElement(path1);
  if (e && path2) e = e->FirstChildElement(path2);
  return e ? e->GetText() : nullptr;
}
double duration(const tinyxml2::XMLElement* d) {
  if (!d) return -1;
  const char* s = text(d, "sec");
  const char* ns = text(d, "nanosec");
  return (s ? std::stod(s) : 0.0) + (ns ? std::stod(ns) * 1e-9 : 0.0);
}

std::vector<Stated> statedProfiles(const std::string& file) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(file.c_str()), tinyxml2::XML_SUCCESS) << file;
  std::vector<Stated> out;
  const auto* profiles = doc.RootElement()->FirstChildElement("profiles");
  for (const char* kind : {"data_writer", "data_reader"}) {
    for (const auto* p = profiles->FirstChildElement(kind); p; p = p->NextSiblingElement(kind)) {
      Stated s;
      s.name = p->Attribute("profile_name");
      s.kind = kind;
      const auto* topic = p->FirstChildElement("topic");
      const auto* qos = p->FirstChildElement("qos");
      if (const char* t = text(topic, "historyQos", "kind")) s.history_kind = t;
      if (const char* t = text(topic, "historyQos", "depth")) s.depth = std::stoi(t);
      if (const char* t = text(qos, "reliability", "kind")) s.reliability = t;
      if (const char* t = text(qos, "durability", "kind")) s.durability = t;
      if (qos && qos->FirstChildElement("deadline"))
        s.deadline_s = duration(qos->FirstChildElement("deadline")->FirstChildElement("period"));
      if (qos && qos->FirstChildElement("liveliness")) {
        const auto* l = qos->FirstChildElement("liveliness");
        if (const char* t = text(l, "kind")) s.liveliness_kind = t;
        s.lease_s = duration(l->FirstChildElement("lease_duration"));
        s.announce_s = duration(l->FirstChildElement("announcement_period"));
      }
      out.push_back(s);
    }
  }
  return out;
}

double seconds(const eprosima::fastrtps::Duration_t& d) { return d.seconds + d.nanosec * 1e-9; }

// The resolved QoS, in the file's vocabulary.
struct Resolved {
  std::string reliability, durability, history_kind, liveliness_kind;
  int depth;
  double deadline_s, lease_s, announce_s;
  int max_instances = 0, max_samples_per_instance = 0, max_samples = 0;
};

template <class Qos>
Resolved resolved(const Qos& q) {
  Resolved r;
  r.reliability = q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS ? "RELIABLE" : "BEST_EFFORT";
  switch (q.durability().kind) {
    case fdds::VOLATILE_DURABILITY_QOS: r.durability = "VOLATILE"; break;
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS: r.durability = "TRANSIENT_LOCAL"; break;
    case fdds::TRANSIENT_DURABILITY_QOS: r.durability = "TRANSIENT"; break;
    default: r.durability = "PERSISTENT";
  }
  r.history_kind = q.history().kind == fdds::KEEP_LAST_HISTORY_QOS ? "KEEP_LAST" : "KEEP_ALL";
  r.depth = q.history().depth;
  r.max_instances = q.resource_limits().max_instances;
  r.max_samples_per_instance = q.resource_limits().max_samples_per_instance;
  r.max_samples = q.resource_limits().max_samples;
  r.deadline_s = q.deadline().period == eprosima::fastrtps::c_TimeInfinite ? -1 : seconds(q.deadline().period);
  switch (q.liveliness().kind) {
    case fdds::AUTOMATIC_LIVELINESS_QOS: r.liveliness_kind = "AUTOMATIC"; break;
    case fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS: r.liveliness_kind = "MANUAL_BY_PARTICIPANT"; break;
    default: r.liveliness_kind = "MANUAL_BY_TOPIC";
  }
  r.lease_s = q.liveliness().lease_duration == eprosima::fastrtps::c_TimeInfinite ? -1 : seconds(q.liveliness().lease_duration);
  r.announce_s = q.liveliness().announcement_period == eprosima::fastrtps::c_TimeInfinite
                     ? -1 : seconds(q.liveliness().announcement_period);
  return r;
}

class QosProfiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const auto& f : qosFiles()) loadQosProfiles(f);
    // Domain reserved for this test; the participant only hosts the profile look-ups, on
    // loopback transports like every test participant.
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant_with_profile(
        201, "magtensor_participant_loopback");
    ASSERT_NE(participant_, nullptr);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  static void TearDownTestSuite() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  static Resolved resolve(const Stated& s) {
    if (s.kind == "data_writer") {
      fdds::DataWriterQos q;
      EXPECT_EQ(publisher_->get_datawriter_qos_from_profile(s.name, q), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) << s.name;
      return resolved(q);
    }
    fdds::DataReaderQos q;
    EXPECT_EQ(subscriber_->get_datareader_qos_from_profile(s.name, q), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) << s.name;
    return resolved(q);
  }
  static Resolved find(const std::string& kind, const std::string& name) {
    for (const auto& f : qosFiles())
      for (const auto& s : statedProfiles(f))
        if (s.kind == kind && s.name == name) return resolve(s);
    ADD_FAILURE() << kind << " profile '" << name << "' not in any deploy/qos file";
    return {};
  }
  static inline fdds::DomainParticipant* participant_ = nullptr;
  static inline fdds::Publisher* publisher_ = nullptr;
  static inline fdds::Subscriber* subscriber_ = nullptr;
};

TEST_F(QosProfiles, EveryFileLoadsAndEveryProfileResolvesToWhatTheFileStates) {
  const auto files = qosFiles();
  ASSERT_FALSE(files.empty());
  int checked = 0;
  for (const auto& f : files) {
    for (const auto& s : statedProfiles(f)) {
      SCOPED_TRACE(f + ": " + s.kind + " " + s.name);
      const Resolved r = resolve(s);
      if (!s.reliability.empty()) {
        EXPECT_EQ(r.reliability, s.reliability);
      }
      if (!s.durability.empty()) {
        EXPECT_EQ(r.durability, s.durability);
      }
      if (!s.history_kind.empty()) {
        EXPECT_EQ(r.history_kind, s.history_kind);
      }
      if (s.depth >= 0) {
        EXPECT_EQ(r.depth, s.depth);
      }
      if (s.deadline_s >= 0) {
        EXPECT_NEAR(r.deadline_s, s.deadline_s, 1e-9);
      }
      if (!s.liveliness_kind.empty()) {
        EXPECT_EQ(r.liveliness_kind, s.liveliness_kind);
      }
      if (s.lease_s >= 0) {
        EXPECT_NEAR(r.lease_s, s.lease_s, 1e-9);
      }
      if (s.announce_s >= 0) {
        EXPECT_NEAR(r.announce_s, s.announce_s, 1e-9);
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 2);
}

TEST_F(QosProfiles, ParticipantProfileResolves) {
  fdds::DomainParticipantQos q;
  ASSERT_EQ(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                "magtensor_participant", q),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(std::string(q.name().c_str()), "magtensor");
}

// Tests and the demo use this profile: built-in transports off, shared memory and UDPv4 bound to
// 127.0.0.1 only, so nothing they send can leave the host.
TEST_F(QosProfiles, LoopbackParticipantProfileUsesOnlyLoopbackTransports) {
  fdds::DomainParticipantQos q;
  ASSERT_EQ(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                "magtensor_participant_loopback", q),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(q.transport().use_builtin_transports);
  ASSERT_EQ(q.transport().user_transports.size(), 2u);
  int udp = 0, shm = 0;
  for (const auto& t : q.transport().user_transports) {
    if (auto* u = dynamic_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(t.get())) {
      ++udp;
      EXPECT_EQ(u->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
    } else if (dynamic_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get())) {
      ++shm;
    }
  }
  EXPECT_EQ(udp, 1);
  EXPECT_EQ(shm, 1);
}

// A frozen reader holds a shared-memory writer for healthy_check_timeout_ms per re-check
// (deploy/qos/magtensor.xml): every participant profile of the file that uses shared memory
// must use the short explicit check, and none the built-in transports (whose SHM has 1 s).
// (The deployment profiles use UDPv4 only; the loopback ones shared memory.)
TEST_F(QosProfiles, EveryParticipantProfileHasTheShortSharedMemoryHealthyCheck) {
  tinyxml2::XMLDocument doc;
  const std::string file = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/qos/magtensor.xml";
  ASSERT_EQ(doc.LoadFile(file.c_str()), tinyxml2::XML_SUCCESS);
  std::vector<std::string> names;
  for (auto* e = doc.RootElement()->FirstChildElement("profiles")->FirstChildElement("participant"); e;
       e = e->NextSiblingElement("participant"))
    names.push_back(e->Attribute("profile_name"));
  ASSERT_GE(names.size(), 5u);
  int with_shm = 0;
  for (const auto& name : names) {
    fdds::DomainParticipantQos q;
    ASSERT_EQ(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(name, q),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) << name;
    EXPECT_FALSE(q.transport().use_builtin_transports) << name << ": built-in SHM has the 1 s healthy check";
    for (const auto& t : q.transport().user_transports)
      if (auto* m = dynamic_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get())) {
        ++with_shm;
        EXPECT_EQ(m->healthy_check_timeout_ms(), 50u) << name;
      }
  }
  EXPECT_GE(with_shm, 2) << "magtensor_participant_loopback and _loopback_shm use SHM";
}

// The requirements on the streams, for every rate the file offers.
TEST_F(QosProfiles, StreamsAreReliableKeepLastWithDeadlineFromTheRate) {
  int streams = 0;
  for (const auto& f : qosFiles())
    for (const auto& s : statedProfiles(f)) {
      std::smatch m;
      if (!std::regex_match(s.name, m, std::regex("(sensor|tensor)_([0-9]+)(k?)hz"))) continue;
      SCOPED_TRACE(s.kind + " " + s.name);
      const double period = 1.0 / (std::stod(m[2]) * (m[3] == "k" ? 1000.0 : 1.0));
      ++streams;
      const Resolved r = resolve(s);
      EXPECT_EQ(r.reliability, "RELIABLE");
      EXPECT_EQ(r.history_kind, "KEEP_LAST");
      EXPECT_GE(r.depth, 1.0 / period) << "depth must hold at least 1 s of samples";
      EXPECT_GT(r.deadline_s, period) << "a deadline at or below the sample period would always fire";
      EXPECT_LE(r.deadline_s, 3 * period) << "a stalled stream must be noticed within three samples";
    }
  EXPECT_GE(streams, 12) << "sensor and tensor, writer and reader, at 10 Hz, 100 Hz and 1 kHz at least";
}

// Real-time streams: a writer's heartbeat repairs a loss within at most ten sample periods and
// at most 0.1 s, and the history holds at least 100 heartbeats (a repair never finds the
// sample gone in normal operation).
TEST_F(QosProfiles, StreamHeartbeatFitsTheRate) {
  for (const auto& f : qosFiles())
    for (const auto& s : statedProfiles(f)) {
      std::smatch m;
      if (s.kind != "data_writer" || !std::regex_match(s.name, m, std::regex("(sensor|tensor)_([0-9]+)(k?)hz")))
        continue;
      SCOPED_TRACE(s.name);
      const double period = 1.0 / (std::stod(m[2]) * (m[3] == "k" ? 1000.0 : 1.0));
      fdds::DataWriterQos q;
      ASSERT_EQ(publisher_->get_datawriter_qos_from_profile(s.name, q), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
      const double hb = seconds(q.reliable_writer_qos().times.heartbeatPeriod);
      EXPECT_LE(hb, 10 * period + 1e-12);
      EXPECT_LE(hb, 0.1 + 1e-12);
      EXPECT_GE(q.history().depth * period, 100 * hb - 1e-9);
    }
}

TEST_F(QosProfiles, CalibrationIsReliableTransientLocalKeepLastOne) {
  for (const char* kind : {"data_writer", "data_reader"}) {
    const Resolved r = find(kind, "calibration");
    EXPECT_EQ(r.reliability, "RELIABLE");
    EXPECT_EQ(r.durability, "TRANSIENT_LOCAL");
    EXPECT_EQ(r.history_kind, "KEEP_LAST");
    EXPECT_EQ(r.depth, 1);
  }
}

// The target list is one instance per target: Fast DDS's default of 10 instances would refuse
// the 11th target of a survey (issue 12).
TEST_F(QosProfiles, TargetListHoldsOneSampleOfEachOfThousandsOfTargets) {
  for (const char* kind : {"data_writer", "data_reader"}) {
    SCOPED_TRACE(kind);
    const Resolved r = find(kind, "target");
    EXPECT_EQ(r.reliability, "RELIABLE");
    EXPECT_EQ(r.durability, "TRANSIENT_LOCAL");
    EXPECT_EQ(r.history_kind, "KEEP_LAST");
    EXPECT_EQ(r.depth, 1);
    EXPECT_GE(r.max_instances, 4096);
    EXPECT_EQ(r.max_samples_per_instance, 1);
    EXPECT_GE(r.max_samples, r.max_instances * r.max_samples_per_instance);
  }
}

TEST_F(QosProfiles, StatusHasAFiniteLivelinessLease) {
  for (const char* kind : {"data_writer", "data_reader"}) {
    const Resolved r = find(kind, "status");
    EXPECT_EQ(r.liveliness_kind, "AUTOMATIC");
    EXPECT_GT(r.lease_s, 0);
    EXPECT_GT(r.announce_s, 0);
    EXPECT_LT(r.announce_s, r.lease_s);
  }
}

std::string writeTemp(const std::string& name, const std::string& body) {
  const fs::path p = fs::temp_directory_path() / (std::to_string(getpid()) + "_" + name);
  std::ofstream(p) << body;
  return p.string();
}

TEST(QosFileErrors, MalformedXmlIsRefusedWithTheFileName) {
  const std::string f = writeTemp("truncated_qos.xml",
      "<?xml version=\"1.0\"?><dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
      "<profiles><data_writer profile_name=\"x\"><qos>");
  EXPECT_NE(fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(f),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  try {
    loadQosProfiles(f);
    ADD_FAILURE() << "accepted";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
  fs::remove(f);
}

TEST(QosFileErrors, BadValueIsRefusedWithTheFileName) {
  const std::string f = writeTemp("bad_value_qos.xml",
      "<?xml version=\"1.0\"?><dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
      "<profiles><data_writer profile_name=\"bad_value_profile\"><qos><reliability><kind>SOMETIMES</kind>"
      "</reliability></qos></data_writer></profiles></dds>");
  try {
    loadQosProfiles(f);
    ADD_FAILURE() << "accepted";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
  fs::remove(f);
}

TEST(QosFileErrors, MissingFileIsRefusedWithItsName) {
  const std::string f = "/nonexistent/magtensor_qos.xml";
  try {
    loadQosProfiles(f);
    ADD_FAILURE() << "accepted";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

}  // namespace
