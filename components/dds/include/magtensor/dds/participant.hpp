#pragma once
// The one small DDS interface the components use: a participant created from a named XML
// profile, typed publishers and subscribers created from named profiles, nothing else.
// Ownership fixes the deletion order: declare the Participant before its Publishers and
// Subscribers so they are destroyed first (writers/readers -> publisher/subscriber -> topics
// -> participant).
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "magtensor/dds/config.hpp"

namespace magtensor::dds {

namespace fdds = eprosima::fastdds::dds;

// Raised when a DDS entity cannot be created; the message names the topic and profile.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads a Fast DDS XML profile file with Fast DDS's own parser. Throws DdsError naming the
// file when the parser refuses it. Loading the same file twice is harmless.
void loadQosProfiles(const std::string& path);

// DDS Security properties (PKI-DH, Access-Permissions, AES-GCM-GMAC) for a component whose
// config names a security directory; empty when security is off. Throws DdsError naming a
// missing file. Layout: deploy/security/make-security.sh.
std::vector<std::pair<std::string, std::string>> securityProperties(const ComponentConfig& common);

class Participant {
 public:
  // `properties` are added to the profile's (e.g. securityProperties()).
  Participant(int domain_id, const std::string& profile, const std::string& component_name,
              const std::vector<std::pair<std::string, std::string>>& properties = {});
  // A component's participant: loads its QoS file, then creates the participant from its
  // participant profile in its domain.
  explicit Participant(const ComponentConfig& common);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domainId() const { return domain_id_; }
  const std::string& componentName() const { return component_; }

  // Topic of a registered type, created on first use (TOPIC_QOS_DEFAULT: the endpoint
  // profiles carry the QoS).
  fdds::Topic* topic(const std::string& name, fdds::TypeSupport type);
  fdds::Publisher* publisher() { return publisher_; }
  fdds::Subscriber* subscriber() { return subscriber_; }

 private:
  int domain_id_;
  std::string component_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::mutex mutex_;
};

// Typed writer created from a data_writer profile.
template <class T, class PubSubType>
class Publisher {
 public:
  Publisher(Participant& p, const TopicSettings& topic)
      : Publisher(p, topic.name, topic.profile) {}
  Publisher(Participant& p, const std::string& topic_name, const std::string& profile)
      : participant_(p), topic_name_(topic_name), profile_(profile) {
    fdds::Topic* topic = p.topic(topic_name, fdds::TypeSupport(new PubSubType()));
    writer_ = p.publisher()->create_datawriter_with_profile(topic, profile, &listener_,
                                                            fdds::StatusMask::all());
    if (writer_ == nullptr)
      throw DdsError("cannot create a DataWriter on topic '" + topic_name + "' from profile '" +
                     profile + "' (is the profile in the loaded QoS file?)");
  }
  ~Publisher() {
    if (writer_ != nullptr) participant_.publisher()->delete_datawriter(writer_);
  }
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  bool write(const T& sample) {
    return writer_->write(const_cast<T*>(&sample));  // the bool overload
  }
  int matched() const { return listener_.matched.load(); }
  std::uint64_t deadlinesMissed() const { return listener_.deadline_missed.load(); }
  // Blocks until every matched reliable reader acknowledged what was written, or timeout.
  bool waitForAcknowledgments(std::chrono::milliseconds timeout) {
    eprosima::fastrtps::Duration_t d(static_cast<std::int32_t>(timeout.count() / 1000),
                                     static_cast<std::uint32_t>((timeout.count() % 1000) * 1000000));
    return writer_->wait_for_acknowledgments(d) == ReturnCodeOk();
  }
  const std::string& topicName() const { return topic_name_; }
  const std::string& profile() const { return profile_; }
  fdds::DataWriter* writer() { return writer_; }

 private:
  static eprosima::fastrtps::types::ReturnCode_t ReturnCodeOk() { return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK; }
  struct Listener : fdds::DataWriterListener {
    void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
      matched = s.current_count;
    }
    void on_offered_deadline_missed(fdds::DataWriter*, const fdds::OfferedDeadlineMissedStatus&) override {
      ++deadline_missed;
    }
    std::atomic<int> matched{0};
    std::atomic<std::uint64_t> deadline_missed{0};
  };
  Participant& participant_;
  std::string topic_name_;
  std::string profile_;
  Listener listener_;
  fdds::DataWriter* writer_ = nullptr;
};

// Typed reader created from a data_reader profile. The callback runs on a DDS thread for
// every valid sample taken; keep it short (queue the sample for the component's own thread).
template <class T, class PubSubType>
class Subscriber {
 public:
  using Callback = std::function<void(const T&, const fdds::SampleInfo&)>;
  using LivelinessCallback = std::function<void(const fdds::LivelinessChangedStatus&)>;

  Subscriber(Participant& p, const TopicSettings& topic, Callback cb,
             LivelinessCallback on_liveliness = {})
      : Subscriber(p, topic.name, topic.profile, std::move(cb), std::move(on_liveliness)) {}
  Subscriber(Participant& p, const std::string& topic_name, const std::string& profile, Callback cb,
             LivelinessCallback on_liveliness = {})
      : participant_(p), topic_name_(topic_name), profile_(profile) {
    listener_.callback = std::move(cb);
    listener_.on_liveliness = std::move(on_liveliness);
    fdds::Topic* topic = p.topic(topic_name, fdds::TypeSupport(new PubSubType()));
    reader_ = p.subscriber()->create_datareader_with_profile(topic, profile, &listener_,
                                                             fdds::StatusMask::all());
    if (reader_ == nullptr)
      throw DdsError("cannot create a DataReader on topic '" + topic_name + "' from profile '" +
                     profile + "' (is the profile in the loaded QoS file?)");
  }
  ~Subscriber() {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      participant_.subscriber()->delete_datareader(reader_);
    }
  }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  int matched() const { return listener_.matched.load(); }
  std::uint64_t deadlinesMissed() const { return listener_.deadline_missed.load(); }
  const std::string& topicName() const { return topic_name_; }

 private:
  struct Listener : fdds::DataReaderListener {
    void on_data_available(fdds::DataReader* reader) override {
      T sample;
      fdds::SampleInfo info;
      while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && callback) callback(sample, info);
      }
    }
    void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
      matched = s.current_count;
    }
    void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus&) override {
      ++deadline_missed;
    }
    void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
      if (on_liveliness) on_liveliness(s);
    }
    Callback callback;
    LivelinessCallback on_liveliness;
    std::atomic<int> matched{0};
    std::atomic<std::uint64_t> deadline_missed{0};
  };
  Participant& participant_;
  std::string topic_name_;
  std::string profile_;
  Listener listener_;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace magtensor::dds
