#include "magtensor/dds/status.hpp"

#include <unistd.h>

#include "magtensor/dds/events.hpp"
#include "magtensor/dds/heartbeat.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "statusPubSubTypes.h"

namespace magtensor::dds {

const char* toString(ComponentState s) {
  switch (s) {
    case ComponentState::Starting: return "starting";
    case ComponentState::Running: return "running";
    case ComponentState::Idle: return "idle";
    case ComponentState::Error: return "error";
    case ComponentState::Stopping: return "stopping";
  }
  return "?";
}

void Counters::received(std::uint64_t n) {
  std::lock_guard<std::mutex> l(mutex_);
  s_.received += n;
}
void Counters::published(std::uint64_t n) {
  std::lock_guard<std::mutex> l(mutex_);
  s_.published += n;
}
void Counters::rejected(const std::string& reason, std::uint64_t n) {
  std::lock_guard<std::mutex> l(mutex_);
  s_.rejected += n;
  s_.reasons[reason] += n;
}
Counters::Snapshot Counters::snapshot() const {
  std::lock_guard<std::mutex> l(mutex_);
  return s_;
}

namespace {
std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch()).count();
}

const char* stateText(magtensor::msg::ComponentState s) {
  namespace m = magtensor::msg;
  switch (s) {
    case m::STATE_STARTING: return "starting";
    case m::STATE_RUNNING: return "running";
    case m::STATE_IDLE: return "idle";
    case m::STATE_ERROR: return "error";
    case m::STATE_STOPPING: return "stopping";
  }
  return "?";
}

void logPeerEvent(const HeartbeatEvent& e) {
  // A component depends on the others of its domain: it names the one it lost (and the host).
  using K = HeartbeatEvent::Kind;
  if (e.kind == K::Appeared || e.kind == K::State) return;
  auto line = e.kind == K::Gone ? warnLog(std::string("peer_") + toString(e.kind))
                                : infoLog(std::string("peer_") + toString(e.kind));
  line.kv("name", e.name).kv("host", e.host).kv("pid", e.pid).kv("silent_ms", e.silent_ms);
}

std::int64_t sourceTimestampNs(const eprosima::fastdds::dds::SampleInfo& info) {
  return static_cast<std::int64_t>(info.source_timestamp.seconds()) * 1000000000LL + info.source_timestamp.nanosec();
}
}  // namespace

void reportClockOffset(ClockOffsetCheck& clock, const std::string& host, const std::string& via,
                       std::int64_t source_ns) {
  if (source_ns <= 0) return;
  const double offset_ms = static_cast<double>(nowNs() - source_ns) * 1e-6;
  const auto r = clock.observe(host, offset_ms);
  if (r.exceeded)
    warnLog("clock_offset_high").kv("host", host).kv("via", via).kv("offset_ms", r.offset_ms)
        .kv("bound_ms", clock.bound_ms()).kv("advice", "synchronise the hosts' clocks (PTP or chrony)");
  else if (r.first)
    infoLog("clock_offset").kv("host", host).kv("via", via).kv("offset_ms", r.offset_ms).kv("bound_ms", clock.bound_ms());
  else if (r.recovered)
    infoLog("clock_offset_ok").kv("host", host).kv("via", via).kv("offset_ms", r.offset_ms).kv("bound_ms", clock.bound_ms());
}

std::optional<std::string> statusImpersonation(const Participant& p, const std::string& claimed,
                                               const fdds::InstanceHandle_t& publication_handle) {
  if (!p.statusPartitioned()) return std::nullopt;
  const auto writer = p.statusWriterName(publication_handle);
  if (!writer) return "status naming '" + claimed + "' from a writer in no status partition";
  if (*writer != claimed)
    return "status naming '" + claimed + "' written in the status partition of '" + *writer + "'";
  return std::nullopt;
}

struct StatusReporter::Impl {
  Impl(Participant& p, const ComponentConfig& c, Counters& k)
      : participant(p), config(c), counters(k), events(p.events()), writer(p, c.topic("status")),
        host(c.host),
        clock(c.clock_max_offset_ms),
        peers_reader(p, c.topic("status"), [this](const magtensor::msg::ComponentStatus& s, const fdds::SampleInfo& info) {
          if (s.component_name().to_string() == config.name) return;
          if (statusImpersonation(participant, s.component_name().to_string(), info.publication_handle)) return;
          reportClockOffset(clock, s.host().to_string(), s.component_name().to_string(), sourceTimestampNs(info));
          for (const auto& e : peers.onStatus(s.component_name().to_string(), s.host().to_string(), s.process_id(),
                                              stateText(s.state()), s.detail().to_string(),
                                              static_cast<int>(s.status_period_ms()),
                                              HeartbeatTracker::Clock::now()))
            logPeerEvent(e);
        }) {}
  Participant& participant;
  ComponentConfig config;
  Counters& counters;
  EventCounters& events;
  Publisher<magtensor::msg::ComponentStatus, magtensor::msg::ComponentStatusPubSubType> writer;
  std::string host;
  mutable std::mutex mutex;
  ComponentState state = ComponentState::Starting;
  std::string detail;
  std::chrono::steady_clock::time_point last{};
  HeartbeatTracker peers;
  ClockOffsetCheck clock;
  Subscriber<magtensor::msg::ComponentStatus, magtensor::msg::ComponentStatusPubSubType> peers_reader;
};

StatusReporter::StatusReporter(Participant& p, const ComponentConfig& config, Counters& counters)
    : impl_(std::make_unique<Impl>(p, config, counters)) {
  publishNow();
}
StatusReporter::~StatusReporter() = default;

void StatusReporter::setState(ComponentState state, const std::string& detail) {
  {
    std::lock_guard<std::mutex> l(impl_->mutex);
    if (state == impl_->state && detail == impl_->detail) return;
    impl_->state = state;
    impl_->detail = detail;
  }
  infoLog("state").kv("state", toString(state)).kv("detail", detail);
  publishNow();
}

ComponentState StatusReporter::state() const {
  std::lock_guard<std::mutex> l(impl_->mutex);
  return impl_->state;
}

void StatusReporter::tick() {
  for (const auto& e : impl_->peers.check(HeartbeatTracker::Clock::now())) logPeerEvent(e);
  if (std::chrono::steady_clock::now() - impl_->last >= std::chrono::milliseconds(impl_->config.status_period_ms))
    publishNow();
}

void StatusReporter::publishNow() {
  namespace m = magtensor::msg;
  m::ComponentStatus s;
  const auto snap = impl_->counters.snapshot();
  {
    std::lock_guard<std::mutex> l(impl_->mutex);
    s.component_name(impl_->config.name);
    s.detail(impl_->detail.substr(0, 255));
    switch (impl_->state) {
      case ComponentState::Starting: s.state(m::STATE_STARTING); break;
      case ComponentState::Running: s.state(m::STATE_RUNNING); break;
      case ComponentState::Idle: s.state(m::STATE_IDLE); break;
      case ComponentState::Error: s.state(m::STATE_ERROR); break;
      case ComponentState::Stopping: s.state(m::STATE_STOPPING); break;
    }
    impl_->last = std::chrono::steady_clock::now();
  }
  s.host(impl_->host.substr(0, 63));
  s.process_id(static_cast<std::int32_t>(getpid()));
  s.timestamp_ns(nowNs());
  s.status_period_ms(static_cast<std::uint32_t>(impl_->config.status_period_ms));
  s.received(snap.received);
  s.published(snap.published);
  s.rejected(snap.rejected);
  for (const auto& [reason, n] : snap.reasons) {
    if (s.reject_reasons().size() >= 16) break;
    m::RejectCount r;
    r.reason(reason.substr(0, 63));
    r.count(n);
    s.reject_reasons().push_back(r);
  }
  const auto ev = impl_->events.snapshot();
  s.deadline_missed(ev.total(QosEvent::OfferedDeadlineMissed) + ev.total(QosEvent::RequestedDeadlineMissed));
  s.liveliness_changed(ev.total(QosEvent::LivelinessLost) + ev.total(QosEvent::LivelinessChanged));
  s.incompatible_qos(ev.total(QosEvent::OfferedIncompatibleQos) + ev.total(QosEvent::RequestedIncompatibleQos));
  s.sample_lost(ev.total(QosEvent::SampleLost));
  s.sample_rejected(ev.total(QosEvent::SampleRejected));
  s.queue_dropped(ev.total(QosEvent::QueueDropped));
  for (const auto& [key, n] : ev.by_topic) {
    if (s.qos_events().size() >= 32) break;
    m::QosEventCount e;
    e.topic(key.first.substr(0, 127));
    e.kind(toString(key.second));
    e.count(n);
    s.qos_events().push_back(e);
  }
  impl_->writer.write(s);
}

}  // namespace magtensor::dds
