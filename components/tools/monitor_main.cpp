// magtensor-monitor: watches the status topic. Logs every component's status, the QoS-event
// counters each component reports, every state change, and a component gone/returned/restarted
// from the status heartbeats themselves (gone after 2.5 of the component's own status periods
// without a status: within 3 s of a kill at the default 1 s period, also on Fast DDS 2.9.1
// where liveliness misses it while other participants are alive, #4373). Liveliness changes
// are logged too. Every line names the component and its host. Runs until SIGINT/SIGTERM, or
// --duration-ms.
#include <map>
#include <mutex>

#include "magtensor/dds/config.hpp"
#include "magtensor/dds/heartbeat.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/process.hpp"
#include "magtensor/dds/shutdown.hpp"
#include "magtensor/dds/status.hpp"
#include "statusPubSubTypes.h"

namespace magtensor {
namespace {
const char* stateName(msg::ComponentState s) {
  switch (s) {
    case msg::STATE_STARTING: return "starting";
    case msg::STATE_RUNNING: return "running";
    case msg::STATE_IDLE: return "idle";
    case msg::STATE_ERROR: return "error";
    case msg::STATE_STOPPING: return "stopping";
  }
  return "?";
}

int run(int argc, char** argv) {
  dds::CommandLine cli("magtensor-monitor",
                       "Logs the status of every magtensor component and notices dead ones (liveliness).");
  std::optional<double> duration;
  double periods = 2.5;
  cli.add("--gone-after-periods", "K", "a component is gone after K of its status periods without a status (default 2.5)",
          [&](const std::string& v) {
            periods = dds::parseNumber(v, "--gone-after-periods");
            if (periods < 1.5) throw dds::ConfigError("--gone-after-periods must be at least 1.5");
          });
  cli.add("--duration-ms", "T", "exit after T ms (default: run until a signal)",
          [&](const std::string& v) { duration = dds::parseNumber(v, "--duration-ms"); });
  if (!cli.parse(argc, argv)) return 0;
  dds::XmlConfig xml(cli.config_file, "monitor");
  auto common = xml.common();
  cli.applyCommon(common);
  xml.refuseUnread();
  dds::setLogComponent(common.name);
  dds::Participant participant(common);
  dds::HeartbeatTracker tracker(periods);
  dds::ClockOffsetCheck clock(common.clock_max_offset_ms);
  std::map<std::string, std::uint64_t> refused;  // impersonating statuses, by the name they claim
  std::mutex refused_mutex;
  auto report = [](const dds::HeartbeatEvent& e) {
    using K = dds::HeartbeatEvent::Kind;
    auto line = e.kind == K::Gone ? dds::warnLog(std::string("component_") + dds::toString(e.kind))
                                  : dds::infoLog(std::string("component_") + dds::toString(e.kind));
    line.kv("name", e.name).kv("host", e.host).kv("pid", e.pid).kv("state", e.state);
    if (e.kind != K::Appeared && e.kind != K::State) line.kv("silent_ms", e.silent_ms);
    line.kv("detail", e.detail);
  };
  dds::Subscriber<msg::ComponentStatus, msg::ComponentStatusPubSubType> reader(
      participant, common.topic("status"),
      [&](const msg::ComponentStatus& s, const eprosima::fastdds::dds::SampleInfo& info) {
        // Security mode: a status counts only from the writer of that component's own partition.
        if (const auto why = dds::statusImpersonation(participant, s.component_name().to_string(),
                                                      info.publication_handle)) {
          std::lock_guard<std::mutex> l(refused_mutex);
          if (++refused[s.component_name().to_string()] == 1)  // then counted, not logged per sample
            dds::warnLog("status_refused").kv("claimed", s.component_name().to_string())
                .kv("host", s.host().to_string()).kv("state", stateName(s.state())).kv("detail", *why);
          return;
        }
        dds::reportClockOffset(clock, s.host().to_string(), s.component_name().to_string(),
                               static_cast<std::int64_t>(info.source_timestamp.seconds()) * 1000000000LL +
                                   info.source_timestamp.nanosec());
        for (const auto& e : tracker.onStatus(s.component_name().to_string(), s.host().to_string(), s.process_id(),
                                              stateName(s.state()), s.detail().to_string(),
                                              static_cast<int>(s.status_period_ms()),
                                              dds::HeartbeatTracker::Clock::now()))
          report(e);
        auto line = dds::infoLog("component_status");
        line.kv("name", s.component_name().to_string()).kv("host", s.host().to_string()).kv("pid", s.process_id())
            .kv("state", stateName(s.state())).kv("received", s.received()).kv("published", s.published())
            .kv("rejected", s.rejected()).kv("detail", s.detail().to_string());
        for (const auto& r : s.reject_reasons()) line.kv("rejected." + r.reason().to_string(), r.count());
        line.kv("deadline_missed", s.deadline_missed()).kv("liveliness_changed", s.liveliness_changed())
            .kv("incompatible_qos", s.incompatible_qos()).kv("sample_lost", s.sample_lost())
            .kv("sample_rejected", s.sample_rejected()).kv("queue_dropped", s.queue_dropped());
        for (const auto& e : s.qos_events())
          line.kv("qos." + e.kind().to_string() + "[" + e.topic().to_string() + "]", e.count());
      },
      [](const eprosima::fastdds::dds::LivelinessChangedStatus& l) {
        dds::infoLog("liveliness_changed").kv("alive", l.alive_count).kv("not_alive", l.not_alive_count)
            .kv("alive_change", l.alive_count_change).kv("not_alive_change", l.not_alive_count_change);
      });
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(duration.value_or(1e12)));
  while (!dds::Shutdown::waitFor(std::chrono::milliseconds(100))) {
    for (const auto& e : tracker.check(dds::HeartbeatTracker::Clock::now())) report(e);
    if (std::chrono::steady_clock::now() > until) break;
  }
  std::lock_guard<std::mutex> l(refused_mutex);
  for (const auto& [name, n] : refused) dds::warnLog("status_refused_total").kv("claimed", name).kv("count", n);
  return 0;
}
}  // namespace
}  // namespace magtensor

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("monitor", [&] { return magtensor::run(argc, argv); });
}
