// magtensor-test-inject: what an attacker on the domain does (issue 10), for the security and
// calibration-check tests. Publishes calibrations (or raw samples) built from the project's IDL
// with chosen values, waits for readers to match, and reports how many matched.
//   --what calibration|raw|status   --version V|max   --e VALUE   --kind N   --identifier NAME
//   --claim NAME (status: the component it claims to be, state error)
//   --every-other X (raw: odd samples read X)   --count N   --match-wait-ms MS
//   plus the common options (--security-dir, --domain, ...)
#include <chrono>
#include <iostream>
#include <limits>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "calibrationPubSubTypes.h"
#include "magtensor/core/calibration_check.hpp"
#include "magtensor/dds/config.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/process.hpp"
#include "sensorPubSubTypes.h"
#include "statusPubSubTypes.h"

namespace magtensor {
int injectMain(int argc, char** argv) {
  return dds::runProcess("inject", [&] {
    dds::CommandLine cli("magtensor-test-inject", "Injects calibrations or raw samples (tests only).");
    std::string what = "calibration", version = "now", identifier = "intruder", claim = "compensation";
    double e = 1e-4, count = 3, wait_ms = 10000, kind = 1, readers = 1;
    std::optional<double> every_other;  // raw: odd samples read this instead of --e (a flapping sensor)
    cli.add("--what", "W", "calibration or raw", [&](const std::string& v) { what = v; });
    cli.add("--version", "V", "calibration version, 'max' or 'now'", [&](const std::string& v) { version = v; });
    cli.add("--e", "X", "value of every E entry", [&](const std::string& v) { e = dds::parseNumber(v, "--e"); });
    cli.add("--every-other", "X", "raw: every second sample reads X", [&](const std::string& v) {
      every_other = dds::parseNumber(v, "--every-other");
    });
    cli.add("--kind", "N", "raw kind value", [&](const std::string& v) { kind = dds::parseNumber(v, "--kind"); });
    cli.add("--identifier", "NAME", "identifier field", [&](const std::string& v) { identifier = v; });
    cli.add("--claim", "NAME", "status: component name it claims", [&](const std::string& v) { claim = v; });
    cli.add("--readers", "N", "readers to wait for", [&](const std::string& v) { readers = dds::parseNumber(v, "--readers"); });
    cli.add("--count", "N", "messages", [&](const std::string& v) { count = dds::parseNumber(v, "--count"); });
    cli.add("--match-wait-ms", "MS", "wait for readers", [&](const std::string& v) { wait_ms = dds::parseNumber(v, "--match-wait-ms"); });
    if (!cli.parse(argc, argv)) return 0;
    dds::XmlConfig xml(cli.config_file, "inject");
    dds::ComponentConfig common = xml.common();
    cli.applyCommon(common);
    xml.refuseUnread();
    dds::Participant participant(common);
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(wait_ms));
    auto wait_match = [&](auto& writer) {
      while (writer.matched() < static_cast<int>(readers) && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      return writer.matched();
    };
    int matched = 0;
    bool acked = true;  // raw: every sample acknowledged by the readers
    if (what == "calibration") {
      dds::Publisher<msg::Calibration, msg::CalibrationPubSubType> w(participant, common.topic("calibration"));
      matched = wait_match(w);
      Calibration c;
      c.method = "injected";
      c.kind = CalibrationKind::Linearised;
      c.ef.E.setConstant(e);
      c.version = version == "max"   ? std::numeric_limits<std::uint64_t>::max()
                  : version == "now" ? calibrationVersion(dds::wallClockNs() / 1000000 + 30000, 7)
                                     : static_cast<std::uint64_t>(dds::parseNumber(version, "--version"));
      msg::Calibration m = dds::toMsg(c, 1, identifier, dds::wallClockNs());
      m.kind(static_cast<msg::CalibrationKind>(static_cast<int>(kind)));
      for (int i = 0; i < static_cast<int>(count); ++i) w.write(m);
      w.waitForAcknowledgments(std::chrono::milliseconds(3000));
    } else if (what == "status") {
      // A status claiming to be another component, in error (the monitor showed it, issue 10).
      dds::Publisher<msg::ComponentStatus, msg::ComponentStatusPubSubType> w(participant, common.topic("status"));
      matched = wait_match(w);
      msg::ComponentStatus st;
      st.component_name(claim);
      st.host(common.host);
      st.state(msg::STATE_ERROR);
      st.detail("injected");
      st.status_period_ms(1000);
      for (int i = 0; i < static_cast<int>(count); ++i) {
        st.timestamp_ns(dds::wallClockNs());
        w.write(st);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
      w.waitForAcknowledgments(std::chrono::milliseconds(3000));
    } else {
      dds::Publisher<msg::RawArraySample, msg::RawArraySamplePubSubType> w(participant, common.topic("raw_sample"));
      matched = wait_match(w);
      RawSample s;
      s.array_id = 1;
      for (int i = 0; i < static_cast<int>(count); ++i) {
        s.sequence = 1000000 + i;
        const double v = every_other && i % 2 ? *every_other : e;
        for (auto& b : s.raw) b = Vec3(v, v, v);
        w.write(dds::toRawMsg(s));
        w.paceToReaders(std::chrono::milliseconds(5000));  // none overwritten unread: tests count them
      }
      acked = w.waitForAcknowledgments(std::chrono::milliseconds(5000));
    }
    dds::infoLog("injected").kv("what", what).kv("matched", matched).kv("count", count);
    std::cout << nlohmann::json{{"matched", matched}, {"acked", acked}}.dump() << std::endl;
    return 0;
  });
}
}  // namespace magtensor

int main(int argc, char** argv) { return magtensor::injectMain(argc, argv); }
