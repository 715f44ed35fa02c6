// A writer from "another application": plain Fast DDS, the suite's raw-sample type, but the
// Fast DDS default DataWriter QoS (no deadline) instead of a magtensor profile. A magtensor
// reader requesting a deadline must refuse it and say so (requested_incompatible_qos naming
// DEADLINE). Loopback transports only (the QoS file's loopback participant profile).
// usage: magtensor-test-foreign-writer QOS_FILE DOMAIN TOPIC DURATION_MS
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "sensorPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  // SIGTERM ends the loop so the participant is deleted (no shared memory left behind).
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s QOS_FILE DOMAIN TOPIC DURATION_MS\n", argv[0]);
    return 2;
  }
  auto* f = fdds::DomainParticipantFactory::get_instance();
  if (f->load_XML_profiles_file(argv[1]) != ReturnCode_t::RETCODE_OK) return 1;
  fdds::DomainParticipantQos pq;
  if (f->get_participant_qos_from_profile("magtensor_participant_loopback", pq) != ReturnCode_t::RETCODE_OK) return 1;
  pq.name("foreign-writer");
  auto* p = f->create_participant(std::atoi(argv[2]), pq);
  if (!p) return 1;
  fdds::TypeSupport type(new magtensor::msg::RawArraySamplePubSubType());
  type.register_type(p);
  auto* topic = p->create_topic(argv[3], type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;  // RELIABLE, no deadline
  auto* w = pub->create_datawriter(topic, wq);
  if (!topic || !pub || !w) return 1;
  std::fprintf(stderr, "event=foreign_writer_ready topic=%s\n", argv[3]);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::atol(argv[4]));
  magtensor::msg::RawArraySample s;
  s.array_id(99);
  for (std::uint64_t i = 0; !g_stop && std::chrono::steady_clock::now() < until; ++i) {
    s.sequence_number(i);
    w->write(&s);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  p->delete_contained_entities();
  f->delete_participant(p);
  return 0;
}
