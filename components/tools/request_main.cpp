// magtensor-request: sends one calibration request (segment start/stop, identify now, reset)
// to the identifiers of an array, after waiting for them to match, and waits until they have
// acknowledged it.
#include "calibrationPubSubTypes.h"
#include "magtensor/dds/config.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/process.hpp"
#include "magtensor/dds/shutdown.hpp"

namespace magtensor {
namespace {
int run(int argc, char** argv) {
  dds::CommandLine cli("magtensor-request",
                       "Sends a calibration request: start-manoeuvre, stop-manoeuvre, start-target-window,\n"
                       "stop-target-window, identify-now or reset.");
  std::string kind_text;
  double array_id = 1, request_id = 1, wait_readers = 1, timeout = 10000;
  cli.add("--kind", "KIND", "the request (required)", [&](const std::string& v) { kind_text = v; });
  cli.add("--array-id", "N", "array (default 1)", [&](const std::string& v) { array_id = dds::parseNumber(v, "--array-id"); });
  cli.add("--request-id", "N", "echoed in the identifier's log (default 1)",
          [&](const std::string& v) { request_id = dds::parseNumber(v, "--request-id"); });
  cli.add("--wait-readers", "N", "identifiers to wait for (default 1)",
          [&](const std::string& v) { wait_readers = dds::parseNumber(v, "--wait-readers"); });
  cli.add("--timeout-ms", "T", "for matching and acknowledgment (default 10000)",
          [&](const std::string& v) { timeout = dds::parseNumber(v, "--timeout-ms"); });
  if (!cli.parse(argc, argv)) return 0;
  static const std::map<std::string, msg::RequestKind> kinds = {
      {"start-manoeuvre", msg::REQUEST_START_MANOEUVRE},       {"stop-manoeuvre", msg::REQUEST_STOP_MANOEUVRE},
      {"start-target-window", msg::REQUEST_START_TARGET_WINDOW}, {"stop-target-window", msg::REQUEST_STOP_TARGET_WINDOW},
      {"identify-now", msg::REQUEST_IDENTIFY_NOW},             {"reset", msg::REQUEST_RESET}};
  auto it = kinds.find(kind_text);
  if (it == kinds.end()) throw dds::ConfigError("--kind '" + kind_text + "' unknown (see --help)");
  dds::XmlConfig xml(cli.config_file, "request");
  auto common = xml.common();
  cli.applyCommon(common);
  xml.refuseUnread();
  dds::setLogComponent(common.name);
  dds::Participant participant(common);
  dds::Publisher<msg::CalibrationRequest, msg::CalibrationRequestPubSubType> writer(
      participant, common.topic("calibration_request"));
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(timeout));
  while (writer.matched() < wait_readers) {
    if (dds::Shutdown::waitFor(std::chrono::milliseconds(20)) || std::chrono::steady_clock::now() > until) {
      dds::errorLog("no_identifier").kv("matched", writer.matched()).kv("wanted", wait_readers);
      return 3;
    }
  }
  msg::CalibrationRequest r;
  r.array_id(static_cast<std::uint32_t>(array_id));
  r.request_id(static_cast<std::uint64_t>(request_id));
  r.timestamp_ns(dds::wallClockNs());
  r.kind(it->second);
  r.requester(common.name.substr(0, 63));
  if (!writer.write(r)) throw std::runtime_error("cannot write the request");
  const bool acked = writer.waitForAcknowledgments(std::chrono::milliseconds(static_cast<long>(timeout)));
  dds::infoLog("request_sent").kv("kind", kind_text).kv("request_id", r.request_id()).kv("acknowledged", acked);
  return acked ? 0 : 3;
}
}  // namespace
}  // namespace magtensor

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("request", [&] { return magtensor::run(argc, argv); });
}
