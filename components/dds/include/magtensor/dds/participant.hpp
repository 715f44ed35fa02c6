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
#include <optional>
#include <set>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/IncompatibleQosStatus.hpp>
#include <fastdds/dds/core/status/SampleRejectedStatus.hpp>
#include <fastdds/rtps/common/Guid.h>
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
#include "magtensor/dds/events.hpp"

namespace magtensor::dds {

namespace fdds = eprosima::fastdds::dds;

// Status partition of a component in the security mode: prefix + component name
// (deploy/security/make-security.sh grants each identity only its own).
constexpr const char* kStatusPartitionPrefix = "magtensor_status_";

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
  // The publisher/subscriber an endpoint of `topic` uses. In the security mode the status
  // topic has its own: the writer in partition kStatusPartitionPrefix + this component's name
  // (its permissions grant only that one), readers in every partition ("*").
  fdds::Publisher* publisherFor(const std::string& topic) {
    return topic == status_topic_ && status_publisher_ ? status_publisher_ : publisher_;
  }
  fdds::Subscriber* subscriberFor(const std::string& topic) {
    return topic == status_topic_ && status_subscriber_ ? status_subscriber_ : subscriber_;
  }
  // Security mode: the component name of the status partition of the remote writer behind
  // `publication_handle` (SampleInfo), as discovered; nullopt when the writer is unknown or not
  // in a status partition. Discovery reports a writer before it is matched, so before any sample.
  std::optional<std::string> statusWriterName(const fdds::InstanceHandle_t& publication_handle) const;
  bool statusPartitioned() const { return status_publisher_ != nullptr; }

  // QoS events of every endpoint of this participant (the status topic publishes them).
  EventCounters& events() { return events_; }
  // "GUID (participant name)" of a remote endpoint or participant, as discovered.
  std::string describeRemote(const eprosima::fastrtps::rtps::GUID_t& guid) const;
  // Remote endpoints discovered on a topic (writers when `writers`, else readers) that are
  // not in `matched`: the candidates of an incompatible-QoS refusal.
  std::string unmatchedRemotes(const std::string& topic, bool writers,
                               const std::set<eprosima::fastrtps::rtps::GUID_t>& matched) const;
  // History depth (KEEP_LAST) of a data_reader profile: bounded queues are sized by it.
  int readerHistoryDepth(const std::string& profile);

 private:
  struct Discovery;
  int domain_id_;
  std::string component_;
  EventCounters events_;
  std::unique_ptr<Discovery> discovery_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::string status_topic_;
  fdds::Publisher* status_publisher_ = nullptr;    // security mode only
  fdds::Subscriber* status_subscriber_ = nullptr;  // security mode only
  std::map<std::string, fdds::Topic*> topics_;
  std::mutex mutex_;
};

namespace detail {
// The QoS-event side of an endpoint's listener (non-template: participant.cpp).
class EndpointEvents {
 public:
  EndpointEvents(Participant& p, std::string topic, bool writer);
  void matched(const fdds::InstanceHandle_t& remote, int current_count_change);
  int matchedCount() const;
  std::string matchedRemotes() const;
  void deadlineMissed(std::uint32_t n);
  void flowed() { deadline_.end(); }  // a sample was written / received
  void incompatible(const fdds::IncompatibleQosStatus& s);
  void livelinessLost(std::uint32_t n);
  void livelinessChanged(const fdds::LivelinessChangedStatus& s);
  void sampleLost(std::uint32_t n);
  void sampleRejected(const fdds::SampleRejectedStatus& s);
  void ackTimeout(std::uint64_t n, std::chrono::milliseconds waited);
  void acked() { ack_.end(); }

 private:
  Participant& participant_;
  std::string topic_;
  bool writer_;
  mutable std::mutex mutex_;
  std::set<eprosima::fastrtps::rtps::GUID_t> matched_;
  Episode deadline_, liveliness_lost_, lost_, rejected_, ack_;
};
}  // namespace detail

// Typed writer created from a data_writer profile. write() never waits for a reader: with
// KEEP_LAST history a reader that falls behind by more than the history loses the oldest
// samples (it reports them as lost), the writer goes on at the source's pace.
template <class T, class PubSubType>
class Publisher {
 public:
  Publisher(Participant& p, const TopicSettings& topic)
      : Publisher(p, topic.name, topic.profile) {}
  Publisher(Participant& p, const std::string& topic_name, const std::string& profile)
      : participant_(p), topic_name_(topic_name), profile_(profile), listener_(p, topic_name) {
    fdds::Topic* topic = p.topic(topic_name, fdds::TypeSupport(new PubSubType()));
    writer_ = p.publisherFor(topic_name)->create_datawriter_with_profile(topic, profile, &listener_,
                                                            fdds::StatusMask::all());
    if (writer_ == nullptr)
      throw DdsError("cannot create a DataWriter on topic '" + topic_name + "' from profile '" +
                     profile + "' (is the profile in the loaded QoS file? with DDS Security: do this identity's "
                     "permissions allow it, and is the component's name its identity?)");
    const auto q = writer_->get_qos();
    if (q.history().kind == fdds::KEEP_LAST_HISTORY_QOS) depth_ = q.history().depth;
  }
  ~Publisher() {
    if (writer_ != nullptr) {
      writer_->set_listener(nullptr);
      participant_.publisherFor(topic_name_)->delete_datawriter(writer_);
    }
  }
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  bool write(const T& sample) {
    const bool ok = writer_->write(const_cast<T*>(&sample));  // the bool overload
    if (ok) listener_.events.flowed();
    return ok;
  }
  int matched() const { return listener_.events.matchedCount(); }
  // Blocks until every matched reliable reader acknowledged what was written, or timeout.
  // Only for the end of a run and for one-off messages, never on a real-time data path.
  bool waitForAcknowledgments(std::chrono::milliseconds timeout) {
    return writer_->wait_for_acknowledgments(duration(timeout)) == ReturnCodeOk();
  }
  // Flow control of a fast-pace replay (never called in real-time runs): every half history
  // of samples, waits for the readers' acknowledgments so that none is overwritten unread,
  // but at most `max_wait`. A reader that does not acknowledge in time is counted and logged
  // (ack_timeout) and not waited for again until every reader has caught up: a stuck reader
  // costs the replay one bounded wait per episode, not one per window.
  void paceToReaders(std::chrono::milliseconds max_wait) {
    if (++since_wait_ < std::max(1, depth_ / 2)) return;
    since_wait_ = 0;
    if (lagging_) {
      if (writer_->wait_for_acknowledgments(duration(std::chrono::milliseconds(0))) != ReturnCodeOk()) return;
      lagging_ = false;
      listener_.events.acked();
      return;
    }
    if (waitForAcknowledgments(max_wait)) return;
    lagging_ = true;
    listener_.events.ackTimeout(1, max_wait);
  }
  int historyDepth() const { return depth_; }
  const std::string& topicName() const { return topic_name_; }
  const std::string& profile() const { return profile_; }
  fdds::DataWriter* writer() { return writer_; }

 private:
  static eprosima::fastrtps::Duration_t duration(std::chrono::milliseconds t) {
    return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(t.count() / 1000),
                                          static_cast<std::uint32_t>((t.count() % 1000) * 1000000));
  }
  static eprosima::fastrtps::types::ReturnCode_t ReturnCodeOk() { return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK; }
  struct Listener : fdds::DataWriterListener {
    Listener(Participant& p, const std::string& topic) : events(p, topic, true) {}
    void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
      events.matched(s.last_subscription_handle, s.current_count_change);
    }
    void on_offered_deadline_missed(fdds::DataWriter*, const fdds::OfferedDeadlineMissedStatus& s) override {
      events.deadlineMissed(s.total_count_change);
    }
    void on_offered_incompatible_qos(fdds::DataWriter*, const fdds::OfferedIncompatibleQosStatus& s) override {
      events.incompatible(s);
    }
    void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& s) override {
      events.livelinessLost(static_cast<std::uint32_t>(s.total_count_change));
    }
    detail::EndpointEvents events;
  };
  Participant& participant_;
  std::string topic_name_;
  std::string profile_;
  Listener listener_;
  fdds::DataWriter* writer_ = nullptr;
  int depth_ = 1;
  int since_wait_ = 0;
  bool lagging_ = false;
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
      : participant_(p), topic_name_(topic_name), profile_(profile), listener_(p, topic_name) {
    listener_.callback = std::move(cb);
    listener_.on_liveliness = std::move(on_liveliness);
    fdds::Topic* topic = p.topic(topic_name, fdds::TypeSupport(new PubSubType()));
    reader_ = p.subscriberFor(topic_name)->create_datareader_with_profile(topic, profile, &listener_,
                                                             fdds::StatusMask::all());
    if (reader_ == nullptr)
      throw DdsError("cannot create a DataReader on topic '" + topic_name + "' from profile '" +
                     profile + "' (is the profile in the loaded QoS file?)");
  }
  ~Subscriber() {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      participant_.subscriberFor(topic_name_)->delete_datareader(reader_);
    }
  }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  int matched() const { return listener_.events.matchedCount(); }
  const std::string& topicName() const { return topic_name_; }
  fdds::DataReader* reader() { return reader_; }

 private:
  struct Listener : fdds::DataReaderListener {
    Listener(Participant& p, const std::string& topic) : events(p, topic, false) {}
    void on_data_available(fdds::DataReader* reader) override {
      T sample;
      fdds::SampleInfo info;
      bool any = false;
      while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        any = true;
        if (callback) callback(sample, info);
      }
      if (any) events.flowed();
    }
    void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
      events.matched(s.last_publication_handle, s.current_count_change);
    }
    void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus& s) override {
      events.deadlineMissed(s.total_count_change);
    }
    void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
      events.livelinessChanged(s);
      if (on_liveliness) on_liveliness(s);
    }
    void on_requested_incompatible_qos(fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus& s) override {
      events.incompatible(s);
    }
    void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
      events.sampleLost(static_cast<std::uint32_t>(s.total_count_change));
    }
    void on_sample_rejected(fdds::DataReader*, const fdds::SampleRejectedStatus& s) override {
      events.sampleRejected(s);
    }
    Callback callback;
    LivelinessCallback on_liveliness;
    detail::EndpointEvents events;
  };
  Participant& participant_;
  std::string topic_name_;
  std::string profile_;
  Listener listener_;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace magtensor::dds
