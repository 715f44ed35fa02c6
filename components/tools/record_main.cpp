// magtensor-record: records chosen topics into a directory, one JSON-lines file per topic with
// a header naming type and units (components/tools/RECORDING.md). Runs until SIGINT/SIGTERM,
// --duration-ms, or --until ROLE=N; shows progress on a terminal.
// Exit codes: 0 done, 2 command line / unknown topic, 3 --until not met within --timeout-ms.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>

#include "magtensor/dds/config.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/process.hpp"
#include "magtensor/dds/shutdown.hpp"
#include "recording.hpp"
#include "tool_cli.hpp"
#include "topic_json.hpp"

namespace magtensor {
namespace {
using namespace std::chrono;

int run(int argc_in, char** argv_in) {
  auto args = tools::splitArgs(argc_in, argv_in, "record.xml");
  dds::CommandLine cli("magtensor-record",
                       "usage: magtensor-record --out DIR [--topics ROLE,ROLE,...] [options]\n"
                       "Records topics into DIR/ROLE.jsonl (components/tools/RECORDING.md); replay with\n"
                       "magtensor-replay. Default config: deploy/config/record.xml.");
  std::string out_dir, topics_text = "tensor,calibration,target_estimate,target,status";
  std::optional<std::string> until;
  std::optional<double> duration_ms, timeout_ms, linger_ms;
  cli.add("--out", "DIR", "recording directory (required)", [&](const std::string& v) { out_dir = v; });
  cli.add("--topics", "LIST", "roles to record, or 'all' (default tensor,calibration,target_estimate,target,status)",
          [&](const std::string& v) { topics_text = v; });
  cli.add("--until", "ROLE=N", "stop once N samples of ROLE are recorded", [&](const std::string& v) { until = v; });
  cli.add("--linger-ms", "T", "with --until: keep recording T ms more", [&](const std::string& v) { linger_ms = dds::parseNumber(v, "--linger-ms"); });
  cli.add("--timeout-ms", "T", "with --until: give up (exit 3) after T ms", [&](const std::string& v) { timeout_ms = dds::parseNumber(v, "--timeout-ms"); });
  cli.add("--duration-ms", "T", "stop after T ms", [&](const std::string& v) { duration_ms = dds::parseNumber(v, "--duration-ms"); });
  if (!cli.parse(args.argc(), args.argv.data())) return 0;
  if (!args.positional.empty()) throw dds::ConfigError("unexpected argument '" + args.positional[0] + "' (see --help)");
  if (out_dir.empty()) throw dds::ConfigError("--out DIR is required (see --help)");
  std::vector<std::string> roles;
  try {
    if (topics_text == "all")
      for (const auto& i : tools::topicInfos()) roles.push_back(i.role);
    else
      for (const auto& t : tools::splitList(topics_text, "--topics")) roles.push_back(tools::topicInfo(t).role);
  } catch (const std::invalid_argument& e) {
    throw dds::ConfigError(std::string("--topics: ") + e.what());
  }
  std::string until_role;
  std::uint64_t until_n = 0;
  if (until) {
    const auto eq = until->find('=');
    if (eq == std::string::npos) throw dds::ConfigError("--until '" + *until + "': expected ROLE=N");
    try {
      until_role = tools::topicInfo(until->substr(0, eq)).role;
    } catch (const std::invalid_argument& e) {
      throw dds::ConfigError(std::string("--until: ") + e.what());
    }
    if (std::find(roles.begin(), roles.end(), until_role) == roles.end())
      throw dds::ConfigError("--until: topic '" + until_role + "' is not recorded (--topics)");
    until_n = static_cast<std::uint64_t>(dds::parseNumber(until->substr(eq + 1), "--until count"));
  }
  dds::XmlConfig xml(cli.config_file, "record");
  auto common = xml.common();
  cli.applyCommon(common);
  xml.refuseUnread();
  dds::setLogComponent(common.name);
  dds::setLogLevel(dds::parseLogLevel(common.log_level));

  std::map<std::string, std::string> names;
  for (const auto& r : roles) names[r] = common.topic(r).name;
  tools::RecordingWriter writer(out_dir, roles, names);
  std::mutex mutex;
  const bool tty = isatty(STDERR_FILENO);
  int rc = 0;
  {
    dds::Participant participant(common);
    std::vector<std::shared_ptr<void>> readers;
    std::vector<std::function<int()>> matched;  // per role, for the "matched" log lines
    for (const auto& role : roles) {
      tools::withTopicType(role, [&](auto sample_type, auto pubsub_type) {
        using T = decltype(sample_type);
        using P = decltype(pubsub_type);
        auto r = std::make_shared<dds::Subscriber<T, P>>(
            participant, common.topic(role), [&, role](const T& s, const auto&) {
              nlohmann::json j = s;
              std::lock_guard<std::mutex> l(mutex);
              writer.append(role, dds::wallClockNs(), j);
            });
        matched.push_back([r] { return r->matched(); });
        readers.push_back(r);
      });
    }
    dds::infoLog("record_started").kv("out", out_dir).kv("topics", topics_text);
    const auto start = steady_clock::now();
    std::optional<steady_clock::time_point> met_at;
    auto last_flush = start;
    std::vector<int> matched_logged(roles.size(), 0);
    while (!dds::Shutdown::waitFor(milliseconds(20))) {
      const auto now = steady_clock::now();
      for (std::size_t i = 0; i < roles.size(); ++i)
        if (const int m = matched[i](); m != matched_logged[i]) {
          dds::infoLog("matched").kv("topic", roles[i]).kv("writers", m);
          matched_logged[i] = m;
        }
      const double ms = duration<double, std::milli>(now - start).count();
      std::lock_guard<std::mutex> l(mutex);
      if (now - last_flush > milliseconds(500)) {
        writer.flush();
        last_flush = now;
        if (tty) {
          std::string line = "\rrecording " + std::to_string(static_cast<long>(ms / 1000)) + " s:";
          for (const auto& r : roles) line += " " + r + "=" + std::to_string(writer.count(r));
          std::fputs(line.c_str(), stderr);
        }
      }
      if (duration_ms && ms > *duration_ms) break;
      if (until && !met_at && writer.count(until_role) >= until_n) met_at = now;
      if (met_at && now - *met_at >= milliseconds(static_cast<long>(linger_ms.value_or(0)))) break;
      if (until && !met_at && timeout_ms && ms > *timeout_ms) {
        dds::warnLog("record_timeout").kv("topic", until_role).kv("recorded", writer.count(until_role)).kv("wanted", until_n);
        rc = 3;
        break;
      }
    }
    readers.clear();
  }
  writer.flush();
  if (tty) std::fputs("\n", stderr);
  auto done = dds::infoLog("record_done");
  done.kv("out", out_dir);
  for (const auto& r : roles) done.kv(r, writer.count(r));
  return rc;
}
}  // namespace
}  // namespace magtensor

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("record", [&] { return magtensor::run(argc, argv); });
}
