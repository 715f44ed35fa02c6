// magtensor-replay RECORDING: publishes the samples of a recording (magtensor-record's
// directory) into a running suite, at the recorded rate, a scaled rate (--rate 2 = twice as
// fast) or as fast as the readers acknowledge (--rate 0); progress on a terminal.
// Bad sample lines are reported (file:line: problem) and skipped; the good ones are replayed.
// Exit codes: 0 done, 1 failure, 2 command line / unreadable recording, 3 readers missing,
// 4 replayed but some lines were bad.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <thread>

#include "magtensor/dds/config.hpp"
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

// One writer per role, type-erased: write(json) converts and publishes.
struct AnyWriter {
  std::function<bool(const nlohmann::json&)> write;
  std::function<int()> matched;
  std::function<bool(milliseconds)> wait_acks;
  std::shared_ptr<void> keep;
};

int run(int argc_in, char** argv_in) {
  auto args = tools::splitArgs(argc_in, argv_in, "replay.xml");
  dds::CommandLine cli("magtensor-replay",
                       "usage: magtensor-replay RECORDING [options]\n"
                       "Publishes a magtensor-record recording (a directory of ROLE.jsonl files) at the\n"
                       "recorded rate times --rate. Default config: deploy/config/replay.xml.");
  std::string topics_text;
  double rate = 1.0, timeout_ms = 20000;
  std::map<std::string, double> wait_readers;  // role ("" = every writer) -> readers
  cli.add("--topics", "LIST", "roles to replay (default: every file in RECORDING)", [&](const std::string& v) { topics_text = v; });
  cli.add("--rate", "X", "speed factor: 1 recorded rate (default), 2 twice as fast, 0 as fast as acknowledged",
          [&](const std::string& v) { rate = dds::parseNumber(v, "--rate"); });
  cli.add("--wait-readers", "[ROLE=]N", "before starting, wait until every writer (or ROLE's) has N matched readers;\n"
          "      repeatable", [&](const std::string& v) {
            const auto eq = v.find('=');
            std::string role;
            if (eq != std::string::npos) {
              try {
                role = tools::topicInfo(v.substr(0, eq)).role;
              } catch (const std::invalid_argument& e) {
                throw dds::ConfigError(std::string("--wait-readers: ") + e.what());
              }
            }
            wait_readers[role] = dds::parseNumber(eq == std::string::npos ? v : v.substr(eq + 1), "--wait-readers");
          });
  cli.add("--timeout-ms", "T", "for --wait-readers and the final acknowledgments (default 20000)",
          [&](const std::string& v) { timeout_ms = dds::parseNumber(v, "--timeout-ms"); });
  if (!cli.parse(args.argc(), args.argv.data())) return 0;
  if (args.positional.size() != 1) throw dds::ConfigError("expected one RECORDING directory before the options (see --help)");
  if (!(rate >= 0)) throw dds::ConfigError("--rate must be >= 0");
  std::vector<std::string> roles;
  try {
    if (!topics_text.empty())
      for (const auto& t : tools::splitList(topics_text, "--topics")) roles.push_back(tools::topicInfo(t).role);
  } catch (const std::invalid_argument& e) {
    throw dds::ConfigError(std::string("--topics: ") + e.what());
  }
  // Every line is converted once here, so a bad one is reported before anything is sent.
  auto check = [](const std::string& role, const nlohmann::json& j) {
    tools::withTopicType(role, [&](auto sample_type, auto) {
      auto s = sample_type;
      s = j.get<decltype(sample_type)>();
    });
  };
  tools::RecordingContents rec;
  try {
    rec = tools::readRecording(args.positional[0], roles, check);
  } catch (const std::exception& e) {
    throw dds::ConfigError(e.what());
  }
  for (const auto& e : rec.errors) dds::errorLog("bad_line").kv("error", e);
  if (roles.empty())
    for (const auto& [r, n] : rec.topic_names) roles.push_back(r);

  dds::XmlConfig xml(cli.config_file, "replay");
  auto common = xml.common();
  cli.applyCommon(common);
  xml.refuseUnread();
  dds::setLogComponent(common.name);
  dds::setLogLevel(dds::parseLogLevel(common.log_level));

  dds::Participant participant(common);
  std::map<std::string, AnyWriter> writers;
  for (const auto& role : roles) {
    tools::withTopicType(role, [&](auto sample_type, auto pubsub_type) {
      using T = decltype(sample_type);
      using P = decltype(pubsub_type);
      auto w = std::make_shared<dds::Publisher<T, P>>(participant, common.topic(role));
      writers[role] = AnyWriter{[w](const nlohmann::json& j) { return w->write(j.get<T>()); },
                                [w] { return w->matched(); },
                                [w](milliseconds t) { return w->waitForAcknowledgments(t); }, w};
    });
  }
  const auto until = steady_clock::now() + milliseconds(static_cast<long>(timeout_ms));
  for (const auto& [role, n] : wait_readers)
    if (!role.empty() && !writers.count(role)) throw dds::ConfigError("--wait-readers: topic '" + role + "' is not replayed");
  for (auto& [role, w] : writers) {
    const double wanted = wait_readers.count(role) ? wait_readers[role] : wait_readers.count("") ? wait_readers[""] : 0;
    while (w.matched() < wanted) {
      if (dds::Shutdown::waitFor(milliseconds(20))) return 0;
      if (steady_clock::now() > until) {
        dds::errorLog("readers_missing").kv("topic", role).kv("matched", w.matched()).kv("wanted", wanted);
        return 3;
      }
    }
  }
  dds::infoLog("replay_started").kv("samples", rec.samples.size()).kv("rate", rate).kv("bad_lines", rec.errors.size());
  const bool tty = isatty(STDERR_FILENO);
  const auto start = steady_clock::now();
  std::size_t sent = 0;
  std::map<std::string, std::uint64_t> unacked;
  auto last_progress = start;
  for (const auto& s : rec.samples) {
    if (rate > 0) {
      const auto due = start + duration_cast<steady_clock::duration>(
                                   duration<double, std::nano>((s.t_ns - rec.samples.front().t_ns) / rate));
      const auto wait = due - steady_clock::now();
      if (wait > steady_clock::duration::zero() && dds::Shutdown::waitFor(duration_cast<milliseconds>(wait))) break;
      std::this_thread::sleep_until(due);
    } else if (dds::Shutdown::requested()) {
      break;
    }
    if (!writers.at(s.role).write(s.sample)) throw std::runtime_error("cannot write a '" + s.role + "' sample");
    // As fast as acknowledged: never run further ahead of the readers than half the 10 Hz
    // profiles' history (like the acquisition's flow_window), per writer.
    if (rate == 0 && ++unacked[s.role] % 50 == 0) writers.at(s.role).wait_acks(milliseconds(static_cast<long>(timeout_ms)));
    ++sent;
    if (tty && steady_clock::now() - last_progress > milliseconds(200)) {
      last_progress = steady_clock::now();
      std::fprintf(stderr, "\rreplay %zu/%zu (%zu %%)", sent, rec.samples.size(), 100 * sent / rec.samples.size());
    }
  }
  if (tty) std::fprintf(stderr, "\rreplay %zu/%zu (100 %%)\n", sent, rec.samples.size());
  bool acked = true;
  for (auto& [role, w] : writers) acked = w.wait_acks(milliseconds(static_cast<long>(timeout_ms))) && acked;
  dds::infoLog("replay_done").kv("sent", sent).kv("acknowledged", acked).kv("bad_lines", rec.errors.size());
  if (!acked) return 3;
  return rec.errors.empty() ? 0 : 4;
}
}  // namespace
}  // namespace magtensor

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("replay", [&] { return magtensor::run(argc, argv); });
}
