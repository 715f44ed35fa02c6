#include "magtensor/dds/status.hpp"

#include <unistd.h>

#include "magtensor/dds/events.hpp"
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
std::string hostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}
std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

struct StatusReporter::Impl {
  Impl(Participant& p, const ComponentConfig& c, Counters& k)
      : config(c), counters(k), events(p.events()), writer(p, c.topic("status")),
        host(hostName()) {}
  ComponentConfig config;
  Counters& counters;
  EventCounters& events;
  Publisher<magtensor::msg::ComponentStatus, magtensor::msg::ComponentStatusPubSubType> writer;
  std::string host;
  mutable std::mutex mutex;
  ComponentState state = ComponentState::Starting;
  std::string detail;
  std::chrono::steady_clock::time_point last{};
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
