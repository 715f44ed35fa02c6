// Minimal Fast DDS 2.9 subscriber of the suite's gradient tensors: what a sonar or mission
// program needs, nothing more. Types from idl/*.idl (fastddsgen), QoS from the suite's own
// profile file (idl/TOPICS.md: use the reader profile of the topic's name).
//   fastdds_subscriber QOS_FILE PARTICIPANT_PROFILE DOMAIN COUNT
// Prints "sequence_number compensated_valid contraction_of_G'" per tensor, exits after COUNT.
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "tensorPubSubTypes.h"

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

struct Listener : DataReaderListener {
  void on_data_available(DataReader* reader) override {
    magtensor::msg::TensorSample t;
    SampleInfo info;
    while (reader->take_next_sample(&t, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::printf("%llu %d %.17g\n", static_cast<unsigned long long>(t.sequence_number()), t.compensated_valid() ? 1 : 0,
                  t.raw_invariants().contraction());
      std::fflush(stdout);
      std::lock_guard<std::mutex> l(m);
      ++received;
      cv.notify_all();
    }
  }
  void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& s) override {
    if (s.current_count_change > 0) std::fprintf(stderr, "event=tensor_writer_matched\n");
  }
  std::mutex m;
  std::condition_variable cv;
  unsigned long received = 0;
};

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s QOS_FILE PARTICIPANT_PROFILE DOMAIN COUNT\n", argv[0]);
    return 2;
  }
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(argv[1]) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "cannot load QoS profiles from %s\n", argv[1]);
    return 2;
  }
  DomainParticipant* p = factory->create_participant_with_profile(std::atoi(argv[3]), argv[2]);
  if (!p) return 1;
  TypeSupport type(new magtensor::msg::TensorSamplePubSubType());
  type.register_type(p);  // registers "magtensor::msg::TensorSample"
  Topic* topic = p->create_topic("magtensor/tensor", type.get_type_name(), TOPIC_QOS_DEFAULT);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  Listener listener;
  DataReader* reader = sub->create_datareader_with_profile(topic, "tensor_10hz", &listener);
  if (!topic || !sub || !reader) return 1;
  const unsigned long count = std::strtoul(argv[4], nullptr, 10);
  bool done;
  {
    std::unique_lock<std::mutex> l(listener.m);
    done = listener.cv.wait_for(l, std::chrono::seconds(120), [&] { return listener.received >= count; });
  }
  p->delete_contained_entities();
  factory->delete_participant(p);
  return done ? 0 : 3;
}
