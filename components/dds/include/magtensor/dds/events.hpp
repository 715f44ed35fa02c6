#pragma once
// QoS events of a process's DDS endpoints (and its bounded queues' overflow): counted per
// kind and topic for the status topic, logged once per episode with the topic and the remote
// endpoint(s). DDS-free apart from the names handed in, so the logic is testable alone.
//
// An episode starts with the first event and ends when the condition clears: a deadline
// episode ends with the next sample written/received, a sample-lost, sample-rejected or
// queue-overflow episode after one quiet second, a liveliness or incompatible-QoS event is
// an episode of its own (one per remote endpoint and change). The first event of an episode
// is logged (warn); the end of a counted episode is logged (info) with how many it had.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace magtensor::dds {

enum class QosEvent {
  OfferedDeadlineMissed,
  RequestedDeadlineMissed,
  LivelinessLost,         // our writer failed to assert its liveliness
  LivelinessChanged,      // a matched remote writer became not alive
  OfferedIncompatibleQos,
  RequestedIncompatibleQos,
  SampleLost,
  SampleRejected,
  QueueDropped,           // a bounded hand-off queue dropped its oldest item
  AckTimeout,             // a fast-pace replay stopped waiting for a reader's acknowledgment
};
constexpr std::size_t kQosEventKinds = 10;
const char* toString(QosEvent e);

// Name of a Fast DDS QoS policy id (QosPolicyId_t as an int), e.g. 4 -> "DEADLINE".
std::string qosPolicyName(int policy_id);

class EventCounters {
 public:
  void add(QosEvent kind, const std::string& topic, std::uint64_t n = 1);
  struct Snapshot {
    std::array<std::uint64_t, kQosEventKinds> totals{};
    std::map<std::pair<std::string, QosEvent>, std::uint64_t> by_topic;  // (topic, kind) -> count
    std::uint64_t total(QosEvent k) const { return totals[static_cast<std::size_t>(k)]; }
  };
  Snapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  Snapshot s_;
};

// Once-per-episode logging of one kind of event on one endpoint (thread-safe).
class Episode {
 public:
  // quiet: an episode without an explicit end ends after this long without events (0 = only
  // end() ends it).
  Episode(QosEvent kind, std::string topic, std::chrono::milliseconds quiet = std::chrono::milliseconds(0));
  // n events happened; logs when they open an episode. `detail` adds key=value pairs.
  void event(EventCounters& counters, std::uint64_t n, const std::vector<std::pair<std::string, std::string>>& detail);
  // The condition cleared (a sample flowed): logs the episode's end when one was open.
  void end();
  bool open() const { return open_.load(std::memory_order_relaxed); }

 private:
  QosEvent kind_;
  std::string topic_;
  std::chrono::milliseconds quiet_;
  mutable std::mutex mutex_;
  std::atomic<bool> open_{false};  // read without the mutex on every sample
  std::uint64_t count_ = 0;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace magtensor::dds
