#include "magtensor/dds/heartbeat.hpp"

#include <cmath>

namespace magtensor::dds {

const char* toString(HeartbeatEvent::Kind k) {
  switch (k) {
    case HeartbeatEvent::Kind::Appeared: return "appeared";
    case HeartbeatEvent::Kind::Gone: return "gone";
    case HeartbeatEvent::Kind::Returned: return "returned";
    case HeartbeatEvent::Kind::Restarted: return "restarted";
    case HeartbeatEvent::Kind::Stopped: return "stopped";
    case HeartbeatEvent::Kind::State: return "state";
  }
  return "?";
}

HeartbeatTracker::HeartbeatTracker(double periods_to_gone, int period_floor_ms)
    : periods_(periods_to_gone), floor_ms_(period_floor_ms) {}

namespace {
std::int64_t msBetween(HeartbeatTracker::Clock::time_point a, HeartbeatTracker::Clock::time_point b) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(b - a).count();
}
}  // namespace

std::vector<HeartbeatEvent> HeartbeatTracker::onStatus(const std::string& name, const std::string& host,
                                                       std::int64_t pid, const std::string& state,
                                                       const std::string& detail, int period_ms,
                                                       Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<HeartbeatEvent> out;
  auto make = [&](HeartbeatEvent::Kind k, std::int64_t silent) {
    return HeartbeatEvent{k, name, host, state, detail, pid, silent};
  };
  auto it = entries_.find(name);
  if (it == entries_.end()) {
    out.push_back(make(HeartbeatEvent::Kind::Appeared, 0));
    Entry e;
    e.host = host;
    e.state = state;
    e.detail = detail;
    e.pid = pid;
    e.period_ms = period_ms > 0 ? period_ms : floor_ms_;
    e.last = now;
    entries_[name] = e;
    return out;
  }
  Entry& e = it->second;
  const std::int64_t silent = msBetween(e.last, now);
  if (e.pid != pid || e.host != host)
    out.push_back(make(HeartbeatEvent::Kind::Restarted, silent));
  else if (e.gone)
    out.push_back(make(HeartbeatEvent::Kind::Returned, silent));
  else if (e.state != state)
    out.push_back(make(HeartbeatEvent::Kind::State, 0));
  e.host = host;
  e.state = state;
  e.detail = detail;
  e.pid = pid;
  e.period_ms = period_ms > 0 ? period_ms : floor_ms_;
  e.last = now;
  e.gone = false;
  return out;
}

std::vector<HeartbeatEvent> HeartbeatTracker::check(Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<HeartbeatEvent> out;
  for (auto& [name, e] : entries_) {
    if (e.gone) continue;
    const std::int64_t silent = msBetween(e.last, now);
    if (silent < static_cast<std::int64_t>(periods_ * e.period_ms)) continue;
    e.gone = true;
    const auto kind = e.state == "stopping" ? HeartbeatEvent::Kind::Stopped : HeartbeatEvent::Kind::Gone;
    out.push_back(HeartbeatEvent{kind, name, e.host, e.state, e.detail, e.pid, silent});
  }
  return out;
}

std::vector<std::string> HeartbeatTracker::alive() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, e] : entries_)
    if (!e.gone) out.push_back(name);
  return out;
}

ClockOffsetCheck::Result ClockOffsetCheck::observe(const std::string& host, double offset_ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  Result r;
  Host& h = hosts_[host];
  h.recent.push_back(offset_ms);
  if (h.recent.size() > kWindow) h.recent.erase(h.recent.begin());
  r.offset_ms = h.recent.front();
  for (double o : h.recent)
    if (std::abs(o) < std::abs(r.offset_ms)) r.offset_ms = o;
  if (h.recent.size() < kMinSamples) return r;
  const bool above = std::abs(r.offset_ms) > bound_ms_;
  if (!h.above) {
    r.first = true;
    r.exceeded = above;
  } else {
    r.exceeded = above && !*h.above;
    r.recovered = !above && *h.above;
  }
  h.above = above;
  return r;
}

}  // namespace magtensor::dds
