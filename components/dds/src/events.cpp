#include "magtensor/dds/events.hpp"

#include "magtensor/dds/log.hpp"

namespace magtensor::dds {

const char* toString(QosEvent e) {
  switch (e) {
    case QosEvent::OfferedDeadlineMissed: return "offered_deadline_missed";
    case QosEvent::RequestedDeadlineMissed: return "requested_deadline_missed";
    case QosEvent::LivelinessLost: return "liveliness_lost";
    case QosEvent::LivelinessChanged: return "liveliness_changed";
    case QosEvent::OfferedIncompatibleQos: return "offered_incompatible_qos";
    case QosEvent::RequestedIncompatibleQos: return "requested_incompatible_qos";
    case QosEvent::SampleLost: return "sample_lost";
    case QosEvent::SampleRejected: return "sample_rejected";
    case QosEvent::QueueDropped: return "queue_dropped";
    case QosEvent::AckTimeout: return "ack_timeout";
  }
  return "?";
}

std::string qosPolicyName(int id) {
  // Fast DDS QosPolicyId_t (fastdds/dds/core/policy/QosPolicies.hpp), DDS spec names.
  static const char* names[] = {"INVALID", "USER_DATA", "DURABILITY", "PRESENTATION", "DEADLINE",
                                "LATENCY_BUDGET", "OWNERSHIP", "OWNERSHIP_STRENGTH", "LIVELINESS",
                                "TIME_BASED_FILTER", "PARTITION", "RELIABILITY", "DESTINATION_ORDER",
                                "HISTORY", "RESOURCE_LIMITS", "ENTITY_FACTORY", "WRITER_DATA_LIFECYCLE",
                                "READER_DATA_LIFECYCLE", "TOPIC_DATA", "GROUP_DATA", "TRANSPORT_PRIORITY",
                                "LIFESPAN", "DURABILITY_SERVICE", "DATA_REPRESENTATION",
                                "TYPE_CONSISTENCY_ENFORCEMENT", "DISABLE_POSITIVE_ACKS"};
  if (id >= 0 && id < static_cast<int>(sizeof names / sizeof names[0])) return names[id];
  return "POLICY_" + std::to_string(id);
}

void EventCounters::add(QosEvent kind, const std::string& topic, std::uint64_t n) {
  std::lock_guard<std::mutex> l(mutex_);
  s_.totals[static_cast<std::size_t>(kind)] += n;
  s_.by_topic[{topic, kind}] += n;
}

EventCounters::Snapshot EventCounters::snapshot() const {
  std::lock_guard<std::mutex> l(mutex_);
  return s_;
}

Episode::Episode(QosEvent kind, std::string topic, std::chrono::milliseconds quiet)
    : kind_(kind), topic_(std::move(topic)), quiet_(quiet) {}

void Episode::event(EventCounters& counters, std::uint64_t n,
                    const std::vector<std::pair<std::string, std::string>>& detail) {
  if (n == 0) return;
  counters.add(kind_, topic_, n);
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> l(mutex_);
  const bool expired = open_ && quiet_.count() > 0 && now - last_ > quiet_;
  if (expired) {
    infoLog(std::string(toString(kind_)) + "_ended").kv("topic", topic_).kv("count", count_);
    open_ = false;
  }
  last_ = now;
  if (open_) {
    count_ += n;
    return;
  }
  open_ = true;
  count_ = n;
  auto line = warnLog(toString(kind_));
  line.kv("topic", topic_).kv("count", n);
  for (const auto& [k, v] : detail) line.kv(k, v);
}

void Episode::end() {
  if (!open_.load(std::memory_order_relaxed)) return;
  std::lock_guard<std::mutex> l(mutex_);
  if (!open_) return;
  open_ = false;
  infoLog(std::string(toString(kind_)) + "_ended").kv("topic", topic_).kv("count", count_);
}

}  // namespace magtensor::dds
