#pragma once
// Who is alive, from the status heartbeats themselves (DDS-free, so it is tested without DDS).
// Fast DDS 2.9.1's liveliness QoS does not report a killed participant while any other
// participant is alive (upstream #4373); a component that published no status for
// `periods_to_gone` of its own announced periods is gone, whatever the middleware says.
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace magtensor::dds {

struct HeartbeatEvent {
  // appeared: first status; gone: silent too long; returned: status again after gone;
  // restarted: same name, new process id; stopped: silent after announcing "stopping";
  // state: state changed (running -> idle ...).
  enum class Kind { Appeared, Gone, Returned, Restarted, Stopped, State };
  Kind kind;
  std::string name, host, state, detail;
  std::int64_t pid = 0;
  std::int64_t silent_ms = 0;  // gone/stopped/returned: time without a status
};
const char* toString(HeartbeatEvent::Kind k);

class HeartbeatTracker {
 public:
  using Clock = std::chrono::steady_clock;
  // period_floor_ms: used when a status announces no period (older publishers).
  explicit HeartbeatTracker(double periods_to_gone = 2.5, int period_floor_ms = 1000);

  std::vector<HeartbeatEvent> onStatus(const std::string& name, const std::string& host, std::int64_t pid,
                                       const std::string& state, const std::string& detail,
                                       int period_ms, Clock::time_point now);
  // Components silent for too long (call every ~100 ms).
  std::vector<HeartbeatEvent> check(Clock::time_point now);
  // Names currently considered alive.
  std::vector<std::string> alive() const;

 private:
  struct Entry {
    std::string host, state, detail;
    std::int64_t pid = 0;
    int period_ms = 1000;
    Clock::time_point last;
    bool gone = false;
  };
  double periods_;
  int floor_ms_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

// Clock agreement between hosts (README "Clocks"): the offset of a sample's source timestamp
// (the writer's clock, DDS SampleInfo) from this host's clock on reception, per peer host.
// It includes the network latency (well under a millisecond on a vehicle LAN) and, for a
// history sample delivered late or a busy host, more: a host is judged on the offset of least
// magnitude among its last kWindow samples (latency only adds), from kMinSamples on, so a
// bound of tens of milliseconds flags unsynchronised clocks, not the transport.
class ClockOffsetCheck {
 public:
  static constexpr std::size_t kWindow = 5, kMinSamples = 3;
  explicit ClockOffsetCheck(double bound_ms) : bound_ms_(bound_ms) {}
  struct Result {
    bool first = false;      // first judgement of this host: report it
    bool exceeded = false;   // went above the bound (reported once until back under)
    bool recovered = false;  // back under the bound
    double offset_ms = 0.0;  // the judged offset (least magnitude in the window)
  };
  Result observe(const std::string& host, double offset_ms);
  double bound_ms() const { return bound_ms_; }

 private:
  double bound_ms_;
  std::mutex mutex_;
  struct Host {
    std::vector<double> recent;  // last kWindow offsets
    std::optional<bool> above;   // judged above the bound (unset: not judged yet)
  };
  std::map<std::string, Host> hosts_;
};

}  // namespace magtensor::dds
