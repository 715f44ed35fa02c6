// magtensor-monitor: watches the status topic. Logs every component's status and every
// liveliness change and the QoS-event counters each component reports (the status profile's 3 s lease: a dead component is reported within it).
// Runs until SIGINT/SIGTERM, or --duration-ms.
#include "magtensor/dds/config.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/process.hpp"
#include "magtensor/dds/shutdown.hpp"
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
  cli.add("--duration-ms", "T", "exit after T ms (default: run until a signal)",
          [&](const std::string& v) { duration = dds::parseNumber(v, "--duration-ms"); });
  if (!cli.parse(argc, argv)) return 0;
  dds::XmlConfig xml(cli.config_file, "monitor");
  auto common = xml.common();
  cli.applyCommon(common);
  xml.refuseUnread();
  dds::setLogComponent(common.name);
  dds::Participant participant(common);
  dds::Subscriber<msg::ComponentStatus, msg::ComponentStatusPubSubType> reader(
      participant, common.topic("status"),
      [](const msg::ComponentStatus& s, const auto&) {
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
  while (!dds::Shutdown::waitFor(std::chrono::milliseconds(100)))
    if (std::chrono::steady_clock::now() > until) break;
  return 0;
}
}  // namespace
}  // namespace magtensor

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("monitor", [&] { return magtensor::run(argc, argv); });
}
