// magtensor-echo TOPIC: prints the samples of one suite topic as they arrive, as JSON lines
// (one sample per line, IDL member names) or a tab-separated table (header once).
// Exit codes: 0 (count reached, or stopped by a signal / --duration-ms), 2 command line or
// unknown topic, 3 --count not reached within --timeout-ms.
#include <cstdio>
#include <iostream>
#include <mutex>

#include "magtensor/dds/config.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/process.hpp"
#include "magtensor/dds/shutdown.hpp"
#include "tool_cli.hpp"
#include "topic_json.hpp"

namespace magtensor {
namespace {
using namespace std::chrono;

int run(int argc_in, char** argv_in) {
  auto args = tools::splitArgs(argc_in, argv_in, "echo.xml");
  std::string known;
  for (const auto& i : tools::topicInfos()) known += " " + i.role;
  dds::CommandLine cli("magtensor-echo",
                       "usage: magtensor-echo TOPIC [options]\n"
                       "Prints every sample of TOPIC (a role or a topic name; roles:" + known + ")\n"
                       "as JSON lines (IDL member names) or a table. Default config: deploy/config/echo.xml.");
  std::string format = "json";
  std::optional<double> count, rate, array_id, timeout_ms, duration_ms;
  cli.add("--format", "F", "json (default) or table", [&](const std::string& v) { format = v; });
  cli.add("--count", "N", "exit after printing N samples", [&](const std::string& v) { count = dds::parseNumber(v, "--count"); });
  cli.add("--rate", "HZ", "print at most HZ samples per second (others are dropped)",
          [&](const std::string& v) { rate = dds::parseNumber(v, "--rate"); });
  cli.add("--array-id", "N", "only samples of array N (topics keyed by array_id)",
          [&](const std::string& v) { array_id = dds::parseNumber(v, "--array-id"); });
  cli.add("--timeout-ms", "T", "with --count: give up (exit 3) after T ms",
          [&](const std::string& v) { timeout_ms = dds::parseNumber(v, "--timeout-ms"); });
  cli.add("--duration-ms", "T", "exit after T ms", [&](const std::string& v) { duration_ms = dds::parseNumber(v, "--duration-ms"); });
  if (!cli.parse(args.argc(), args.argv.data())) return 0;
  if (args.positional.size() != 1) throw dds::ConfigError("expected one TOPIC before the options (see --help)");
  if (format != "json" && format != "table") throw dds::ConfigError("--format '" + format + "': expected json or table");
  if (count && (*count < 1 || *count != std::floor(*count))) throw dds::ConfigError("--count must be a positive integer");
  if (rate && !(*rate > 0)) throw dds::ConfigError("--rate must be positive");
  const tools::TopicInfo* info;
  try {
    info = &tools::topicInfo(args.positional[0]);
  } catch (const std::invalid_argument& e) {
    throw dds::ConfigError(e.what());
  }
  if (array_id && !info->keyed_by_array) throw dds::ConfigError("--array-id: topic '" + info->role + "' has no array_id key");
  dds::XmlConfig xml(cli.config_file, "echo");
  auto common = xml.common();
  cli.applyCommon(common);
  xml.refuseUnread();
  dds::setLogComponent(common.name);
  dds::setLogLevel(dds::parseLogLevel(common.log_level));

  std::mutex mutex;
  std::uint64_t printed = 0;
  bool header_done = false;
  auto last_print = steady_clock::now() - hours(1);
  const auto period = rate ? duration_cast<steady_clock::duration>(duration<double>(1.0 / *rate)) : steady_clock::duration(0);
  const std::uint64_t wanted = count ? static_cast<std::uint64_t>(*count) : 0;
  auto print = [&](const nlohmann::json& j) {
    std::lock_guard<std::mutex> l(mutex);
    if (wanted && printed >= wanted) return;
    if (array_id && j.value("array_id", 0u) != static_cast<std::uint32_t>(*array_id)) return;
    const auto now = steady_clock::now();
    if (rate && now - last_print < period) return;
    last_print = now;
    if (format == "table") {
      if (!header_done) std::cout << tools::tableHeader(j) << "\n";
      header_done = true;
      std::cout << tools::tableRow(j) << "\n";
    } else {
      std::cout << j.dump() << "\n";
    }
    std::cout.flush();
    if (++printed == wanted) dds::Shutdown::request("count reached");
  };

  int rc = 0;
  tools::withTopicType(info->role, [&](auto sample_type, auto pubsub_type) {
    using T = decltype(sample_type);
    using P = decltype(pubsub_type);
    dds::Participant participant(common);
    dds::Subscriber<T, P> reader(participant, common.topic(info->role),
                                 [&](const T& s, const auto&) { print(nlohmann::json(s)); });
    dds::infoLog("echo_started").kv("topic", common.topic(info->role).name).kv("profile", common.topic(info->role).profile);
    const auto start = steady_clock::now();
    int matched_logged = 0;
    while (!dds::Shutdown::waitFor(milliseconds(20))) {
      if (const int m = reader.matched(); m != matched_logged) {
        dds::infoLog("matched").kv("writers", m);
        matched_logged = m;
      }
      const double ms = duration<double, std::milli>(steady_clock::now() - start).count();
      if (duration_ms && ms > *duration_ms) break;
      if (timeout_ms && ms > *timeout_ms) {
        std::lock_guard<std::mutex> l(mutex);
        dds::warnLog("echo_timeout").kv("printed", printed).kv("wanted", wanted);
        rc = 3;
        break;
      }
    }
  });
  return rc;
}
}  // namespace
}  // namespace magtensor

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("echo", [&] { return magtensor::run(argc, argv); });
}
