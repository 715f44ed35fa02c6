#pragma once
// Component status: counters (received, published, rejected with reasons) and state, published
// on the status topic (one instance per component, key = component name) every period and on
// every state change.
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <fastdds/rtps/common/InstanceHandle.h>

#include "magtensor/dds/config.hpp"

namespace magtensor::dds {

enum class ComponentState { Starting, Running, Idle, Error, Stopping };
const char* toString(ComponentState s);

// Thread-safe counters, DDS-free (the logic classes and tests use them directly).
class Counters {
 public:
  void received(std::uint64_t n = 1);
  void published(std::uint64_t n = 1);
  void rejected(const std::string& reason, std::uint64_t n = 1);
  struct Snapshot {
    std::uint64_t received = 0, published = 0, rejected = 0;
    std::map<std::string, std::uint64_t> reasons;
  };
  Snapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  Snapshot s_;
};

class Participant;
class ClockOffsetCheck;

// Clock check on a received sample: `source_ns` is its source timestamp (the writer's clock,
// DDS SampleInfo), compared with this host's clock; logs clock_offset (first sample of a
// host), clock_offset_high (above the bound: warn), clock_offset_ok (back under it).
void reportClockOffset(ClockOffsetCheck& clock, const std::string& host, const std::string& via,
                       std::int64_t source_ns);

// Security mode: why a received status must not be believed — the component it names is not the
// one whose partition (and so permissions) its writer has; nullopt when it may be (always, when
// security is off: then anyone on the domain can write any status).
std::optional<std::string> statusImpersonation(const Participant& p, const std::string& claimed_name,
                                               const eprosima::fastrtps::rtps::InstanceHandle_t& publication_handle);

class StatusReporter {
 public:
  StatusReporter(Participant& p, const ComponentConfig& config, Counters& counters);
  ~StatusReporter();
  void setState(ComponentState state, const std::string& detail = "");
  ComponentState state() const;
  // Publishes when the period has elapsed since the last publication (call from the main loop).
  void tick();
  void publishNow();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace magtensor::dds
