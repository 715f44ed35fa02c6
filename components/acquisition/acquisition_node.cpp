#include "acquisition_node.hpp"

#include <cmath>
#include <cstdlib>
#include <map>

#include <fstream>

#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/safe_file.hpp"
#include "magtensor/dds/shutdown.hpp"
#include "magtensor/dds/status.hpp"
#include "magtensor/scenario/scenario_xml.hpp"
#include "sensorPubSubTypes.h"

namespace magtensor {

using namespace std::chrono_literals;
namespace m = magtensor::msg;

std::map<std::string, int> parseReaderWait(const std::string& text) {
  std::map<std::string, int> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto eq = item.find('=');
    const std::string role = eq == std::string::npos ? "raw_sample" : item.substr(0, eq);
    const std::string n = eq == std::string::npos ? item : item.substr(eq + 1);
    if (role != "raw_sample" && role != "navigation" && role != "truth")
      throw dds::ConfigError("'" + item + "': unknown topic '" + role + "' (raw_sample, navigation, truth)");
    if (out.count(role)) throw dds::ConfigError("'" + item + "': topic '" + role + "' given twice");
    char* end = nullptr;
    const long v = std::strtol(n.c_str(), &end, 10);
    if (n.empty() || *end != '\0' || v < 0 || v > 1000)
      throw dds::ConfigError("'" + item + "': reader count must be an integer in 0..1000");
    out[role] = static_cast<int>(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::optional<AcquisitionConfig> acquisitionConfigFromCommandLine(int argc, char** argv) {
  dds::CommandLine cli("magtensor-acquisition",
                       "Publishes raw array samples, navigation and truth from a scenario simulation,\n"
                       "a CSV replay or a line-oriented text stream (components/acquisition/FORMAT.md).");
  std::optional<std::string> source, scenario, csv, stream, pace, wait_readers, exit_at_end, truth, record,
      reader_wait;
  cli.add("--source", "KIND", "scenario, csv or stream", [&](const std::string& v) { source = v; });
  cli.add("--scenario", "FILE", "scenario XML (source=scenario)", [&](const std::string& v) { scenario = v; });
  cli.add("--csv", "FILE", "recorded CSV to replay (source=csv)", [&](const std::string& v) { csv = v; });
  cli.add("--stream", "SPEC", "stdin, tcp://HOST:PORT or a device/FIFO path (source=stream)",
          [&](const std::string& v) { stream = v; });
  cli.add("--pace", "MODE", "real-time (by sample timestamps) or fast", [&](const std::string& v) { pace = v; });
  cli.add("--wait-readers", "[ROLE=]N[,...]",
          "readers to wait for before publishing, per topic (raw_sample, navigation,\n"
          "truth; a bare N counts raw-sample readers), e.g. raw_sample=2,truth=1",
          [&](const std::string& v) { wait_readers = v; });
  cli.add("--reader-wait-ms", "MS", "how long to wait for them (default 10000)",
          [&](const std::string& v) { reader_wait = v; });
  cli.add("--exit-at-end", "BOOL", "exit when the source is exhausted (true/false)",
          [&](const std::string& v) { exit_at_end = v; });
  cli.add("--truth", "BOOL", "publish the truth topic when simulating (true/false)",
          [&](const std::string& v) { truth = v; });
  cli.add("--record", "FILE", "also write every published sample to FILE (CSV, FORMAT.md)",
          [&](const std::string& v) { record = v; });
  if (!cli.parse(argc, argv)) return std::nullopt;

  dds::XmlConfig xml(cli.config_file, "acquisition");
  AcquisitionConfig c;
  c.common = xml.common();
  cli.applyCommon(c.common);
  const auto* a = xml.child(xml.root(), "acquisition", true);
  const auto* s = xml.child(a, "source", true);
  c.source = xml.requireAttr(s, "kind");
  if (auto v = xml.attr(s, "scenario")) c.scenario_file = c.common.resolvePath(*v);
  if (auto v = xml.attr(s, "file")) c.csv_file = c.common.resolvePath(*v);
  if (auto v = xml.attr(s, "stream")) c.stream = *v;
  if (const auto* rec = xml.child(a, "record", false)) c.record_file = c.common.resolvePath(xml.requireAttr(rec, "file"));
  const std::string pace_text = xml.attr(s, "pace").value_or("real-time");
  c.tag_from_evaluation_plan = xml.boolean(s, "tag_from_evaluation_plan", true);
  if (const auto* p = xml.child(a, "publish", false)) {
    c.publish_truth = xml.boolean(p, "truth", true);
    if (auto v = xml.attr(p, "wait_for_readers")) {
      try {
        c.wait_for_readers = parseReaderWait(*v);
      } catch (const dds::ConfigError& e) {
        xml.fail(p, std::string("wait_for_readers ") + e.what());
      }
    }
    c.reader_wait_ms = static_cast<int>(xml.integer(p, "reader_wait_ms", 10000, 0, 3600000));
    c.ack_wait_ms = static_cast<int>(xml.integer(p, "ack_wait_ms", 2000, 0, 3600000));
  }
  if (const auto* l = xml.child(a, "limits", false)) {
    c.sample_limits.field_full_scale_nT = xml.positive(l, "field_full_scale_nT", c.sample_limits.field_full_scale_nT);
    c.sample_limits.position_max_m = xml.positive(l, "position_max_m", c.sample_limits.position_max_m);
    const double jump = xml.positive(l, "max_timestamp_jump_s", 10.0, 86400);
    c.max_timestamp_jump_ns = static_cast<std::int64_t>(jump * 1e9);
  }
  if (const auto* r = xml.child(a, "refusal_log", false))
    c.refusal_quiet_samples =
        static_cast<std::size_t>(xml.integer(r, "quiet_samples", static_cast<long>(c.refusal_quiet_samples), 1, 1000000));
  if (const auto* e = xml.child(a, "at_end", false)) {
    c.exit_at_end = xml.boolean(e, "exit", true);
    c.drain_ms = static_cast<int>(xml.integer(e, "drain_ms", 5000, 0, 3600000));
  }
  auto boolArg = [](const std::string& flag, const std::string& v) {
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    throw dds::ConfigError(flag + " must be true or false, not '" + v + "'");
  };
  if (source) c.source = *source;
  if (scenario) c.scenario_file = *scenario;
  if (csv) c.csv_file = *csv;
  if (stream) c.stream = *stream;
  const std::string pm = pace.value_or(pace_text);
  if (pm == "real-time") c.real_time = true;
  else if (pm == "fast") c.real_time = false;
  else throw dds::ConfigError("pace must be real-time or fast, not '" + pm + "'");
  auto count = [](const std::string& text, const char* flag, double max) {
    const double v = dds::parseNumber(text, flag);
    if (v < 0 || v > max || v != std::floor(v))
      throw dds::ConfigError(std::string(flag) + " must be an integer in 0.." + std::to_string(static_cast<long>(max)));
    return static_cast<int>(v);
  };
  if (wait_readers) {
    try {
      c.wait_for_readers = parseReaderWait(*wait_readers);
    } catch (const dds::ConfigError& e) {
      throw dds::ConfigError(std::string("--wait-readers ") + e.what());
    }
  }
  if (reader_wait) c.reader_wait_ms = count(*reader_wait, "--reader-wait-ms", 3600000);
  if (exit_at_end) c.exit_at_end = boolArg("--exit-at-end", *exit_at_end);
  if (truth) c.publish_truth = boolArg("--truth", *truth);
  if (record) c.record_file = *record;
  if (c.source != "scenario" && c.source != "csv" && c.source != "stream")
    throw dds::ConfigError("source kind must be scenario, csv or stream, not '" + c.source + "'");
  if (c.source == "scenario" && c.scenario_file.empty()) throw dds::ConfigError("source=scenario needs a scenario file");
  if (c.source == "csv" && c.csv_file.empty()) throw dds::ConfigError("source=csv needs a file");
  if (c.ack_wait_ms < 1) throw dds::ConfigError("ack_wait_ms must be at least 1");
  if (c.wait_for_readers.count("truth") && c.wait_for_readers.at("truth") > 0 &&
      !(c.publish_truth && c.source == "scenario"))
    throw dds::ConfigError("wait for truth readers: the truth topic is published only by source=scenario "
                           "with truth=true");
  xml.refuseUnread();
  return c;
}

namespace {
std::unique_ptr<SampleSource> openSource(const AcquisitionConfig& c, double& rate_hz) {
  rate_hz = 0.0;  // unknown for replays and streams
  if (c.source == "scenario") {
    ScenarioSourceOptions o;
    o.tag_from_evaluation_plan = c.tag_from_evaluation_plan;
    const Scenario sc = loadScenarioFile(c.scenario_file);
    rate_hz = sc.sample_rate_hz;
    return std::make_unique<ScenarioSource>(sc, o);
  }
  if (c.source == "csv") return LineSource::openFile(c.csv_file);
  if (c.stream == "stdin" || c.stream == "-") return LineSource::openStdin();
  if (c.stream.rfind("tcp://", 0) == 0) {
    const std::string hp = c.stream.substr(6);
    const auto colon = hp.rfind(':');
    if (colon == std::string::npos) throw dds::ConfigError("stream '" + c.stream + "' needs tcp://HOST:PORT");
    const double port = dds::parseNumber(hp.substr(colon + 1), "stream port");
    if (port < 1 || port > 65535 || port != std::floor(port))
      throw dds::ConfigError("stream '" + c.stream + "': port must be an integer in 1..65535");
    return LineSource::connectTcp(hp.substr(0, colon), static_cast<int>(port));
  }
  return LineSource::openFile(c.stream);
}
}  // namespace

struct AcquisitionNode::Impl {
  explicit Impl(AcquisitionConfig c)
      : config(std::move(c)),
        participant(config.common),
        raw(participant, config.common.topic("raw_sample")),
        nav(participant, config.common.topic("navigation")),
        status(participant, config.common, counters) {
    if (config.publish_truth && config.source == "scenario")
      truth = std::make_unique<dds::Publisher<m::SampleTruth, m::SampleTruthPubSubType>>(
          participant, config.common.topic("truth"));
  }
  AcquisitionConfig config;
  dds::Participant participant;
  dds::Publisher<m::RawArraySample, m::RawArraySamplePubSubType> raw;
  dds::Publisher<m::NavigationState, m::NavigationStatePubSubType> nav;
  std::unique_ptr<dds::Publisher<m::SampleTruth, m::SampleTruthPubSubType>> truth;
  dds::Counters counters;
  dds::StatusReporter status;

  // The stream profiles are sized for a rate (deploy/qos/magtensor.xml): a deadline at or below
  // the sample period would fire on every sample, one above three periods would notice a
  // stalled source late, and the history must hold at least a second of samples.
  void checkProfileFitsRate(double rate_hz) {
    const double period = 1.0 / rate_hz;
    for (auto* w : {raw.writer(), nav.writer()}) {
      const auto q = w->get_qos();
      const auto& d = q.deadline().period;
      const double deadline = d == eprosima::fastrtps::c_TimeInfinite ? -1.0 : d.seconds + d.nanosec * 1e-9;
      const std::string what = "topic '" + w->get_topic()->get_name() + "': QoS profile of a " +
                               std::to_string(rate_hz) + " Hz source";
      if (deadline <= period || deadline > 3 * period)
        throw dds::ConfigError(what + " needs a deadline in (" + std::to_string(period) + ", " +
                               std::to_string(3 * period) + "] s, the profile gives " +
                               (deadline < 0 ? std::string("none") : std::to_string(deadline) + " s"));
      if (q.history().kind == eprosima::fastdds::dds::KEEP_LAST_HISTORY_QOS && q.history().depth < rate_hz)
        throw dds::ConfigError(what + " needs a KEEP_LAST depth of at least " + std::to_string(rate_hz) +
                               " (1 s of samples), the profile gives " + std::to_string(q.history().depth));
    }
    dds::infoLog("qos_fits_rate").kv("rate_hz", rate_hz).kv("profile", raw.profile());
  }

  // Fast pace only: bounded waits for the readers' acknowledgments (Publisher::paceToReaders).
  void paceToReaders() {
    const std::chrono::milliseconds w(config.ack_wait_ms);
    raw.paceToReaders(w);
    nav.paceToReaders(w);
    if (truth) truth->paceToReaders(w);
  }

  void waitAcks(std::chrono::milliseconds t) {
    raw.waitForAcknowledgments(t);
    nav.waitForAcknowledgments(t);
    if (truth) truth->waitForAcknowledgments(t);
  }
};

AcquisitionNode::AcquisitionNode(AcquisitionConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
AcquisitionNode::~AcquisitionNode() {
  if (impl_) impl_->status.setState(dds::ComponentState::Stopping, "shutting down");
}

int AcquisitionNode::run() {
  auto& I = *impl_;
  const auto& c = I.config;
  double rate_hz = 0.0;
  std::unique_ptr<SampleSource> source = openSource(c, rate_hz);
  if (rate_hz > 0) I.checkProfileFitsRate(rate_hz);
  dds::infoLog("source_opened").kv("source", source->describe()).kv("pace", c.real_time ? "real-time" : "fast");

  if (!c.wait_for_readers.empty()) {
    auto matched = [&I](const std::string& role) {
      if (role == "raw_sample") return I.raw.matched();
      if (role == "navigation") return I.nav.matched();
      return I.truth ? I.truth->matched() : 0;
    };
    auto all = [&] {
      for (const auto& [role, n] : c.wait_for_readers)
        if (matched(role) < n) return false;
      return true;
    };
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(c.reader_wait_ms);
    while (!all() && std::chrono::steady_clock::now() < until)
      if (dds::Shutdown::waitFor(20ms)) return 0;
    const bool ok = all();
    auto log = ok ? dds::infoLog("readers_matched") : dds::warnLog("readers_missing");
    for (const auto& [role, n] : c.wait_for_readers) {
      log.kv(role, matched(role));
      if (!ok) log.kv(role + "_wanted", n);
    }
  }
  I.status.setState(dds::ComponentState::Running, source->describe());

  dds::OutputFile record;  // no symlink followed, only our own file replaced (safe_file.hpp)
  if (!c.record_file.empty()) {
    record.open(c.record_file);
    record << "# recorded by " << c.common.name << " from " << source->describe() << "\n" << sampleCsvHeader() << "\n";
  }
  // A live stream brings its own pace; only the simulator and replays are paced.
  Pacer pacer(c.real_time && c.source != "stream", c.max_timestamp_jump_ns);
  StreamOrder stream_order(c.max_timestamp_jump_ns);
  std::map<std::string, std::uint64_t> warnings;
  std::uint64_t slips = 0;
  bool ended = false;
  // Every refusal (a bad line, a sample beyond its limits, out of order) is counted and logged at
  // debug level; the first of an episode (refusals until quiet_samples valid samples in a row,
  // dds::RefusalEpisodes: the source is one stream) is a warning naming the source and the
  // problem (line, field, value, limits), samples_resumed ends it: a stuck or flapping sensor
  // cannot flood the log. The valid samples inside an episode are published as any other.
  dds::RefusalEpisodes refusals(c.refusal_quiet_samples);
  auto refuse = [&](const SampleRejection& rej, const std::string& detail) {
    I.counters.rejected(rej.reason);
    const bool start = refusals.refuse(0);
    auto log = start ? dds::warnLog("sample_rejected") : dds::debugLog("sample_refused");
    log.kv("source", source->describe()).kv("reason", rej.reason);
    if (rej.what) log.kv("field", rej.what->field).kv("value", rej.what->value).kv("min", rej.what->min).kv("max", rej.what->max);
    log.kv("detail", start ? detail + "; further refusals are counted, not logged, until " +
                                   std::to_string(c.refusal_quiet_samples) + " valid samples in a row"
                             : detail);
  };
  while (!dds::Shutdown::requested()) {
    auto r = source->next(100ms);
    for (const auto& rej : source->takeRejections()) refuse(rej, rej.message);  // names source and line
    I.status.tick();
    if (r.status == SampleSource::Status::Pending) continue;
    if (r.status == SampleSource::Status::End) {
      ended = true;
      break;
    }
    I.counters.received();
    const RawSample& s = r.sample.sample;
    // Nothing non-finite or beyond full scale is published, whatever the source (an absurd
    // scenario simulates inf/NaN readings); sequence order and timestamp jumps are checked.
    if (auto rej = checkSampleRange(s, c.sample_limits)) {
      refuse(*rej, source->describe() + ": " + rej->message);
      continue;
    }
    const auto order = stream_order.offer(s.sequence, s.timestamp_ns);
    if (order.rejection) {
      refuse(*order.rejection, source->describe() + ": " + order.rejection->message);
      continue;
    }
    if (const auto e = refusals.accept(0))  // sequence: the last of the quiet run that ended it
      dds::infoLog("samples_resumed").kv("source", source->describe()).kv("sequence", s.sequence)
          .kv("refused", e->refused).kv("interleaved_valid", e->interleaved);
    if (order.warning) {
      warnings[order.warning->reason]++;
      dds::warnLog("sample_warning").kv("reason", order.warning->reason).kv("detail", order.warning->message);
    }
    const auto now = std::chrono::steady_clock::now();
    const auto due = pacer.dueAt(s.timestamp_ns, now);
    if (pacer.jumped()) dds::warnLog("pacing_reanchored").kv("sequence", s.sequence)
                            .kv("detail", "timestamp step beyond the jump bound: released without waiting");
    if (pacer.slips() != slips) {
      slips = pacer.slips();
      if (slips == 1 || slips % 100 == 0)
        dds::warnLog("pacing_slip").kv("slips", slips).kv("sequence", s.sequence);
    }
    if (due > now && dds::Shutdown::waitUntil(due)) break;
    bool ok = I.raw.write(dds::toRawMsg(s));
    ok = I.nav.write(dds::toNavigationMsg(s)) && ok;
    if (I.truth && r.sample.truth) ok = I.truth->write(dds::toTruthMsg(s, *r.sample.truth)) && ok;
    if (!ok) {
      I.counters.rejected("write_failed");
      dds::warnLog("write_failed").kv("sequence", s.sequence);
      continue;
    }
    I.counters.published();
    if (record.is_open()) record << formatSampleLine(s) << "\n";
    // Real time: never wait for a reader (a slow one loses the oldest samples of its
    // history and reports the gap). Fast replays wait, bounded, so that readers keep up.
    if (!c.real_time) I.paceToReaders();
  }
  I.waitAcks(std::chrono::milliseconds(c.drain_ms));
  if (record.is_open()) {
    record.close();
    dds::infoLog("recorded").kv("file", c.record_file);
  }
  for (const auto& [stream, e] : refusals.open())  // an episode no quiet run ended
    dds::infoLog("samples_still_refused").kv("source", source->describe()).kv("refused", e.refused)
        .kv("interleaved_valid", e.interleaved);
  const auto snap = I.counters.snapshot();
  {
    auto log = dds::infoLog(ended ? "source_exhausted" : "source_stopped");
    log.kv("published", snap.published).kv("rejected", snap.rejected).kv("source", source->describe());
    for (const auto& [reason, n] : warnings) log.kv(reason, n);  // kept samples with warnings
  }
  I.status.setState(dds::ComponentState::Idle, ended ? "source exhausted" : "stopped");
  if (ended && snap.published == 0) {
    // An empty file, a directory, or input whose every line was refused is an error.
    dds::errorLog("no_samples").kv("source", source->describe()).kv("rejected", snap.rejected)
        .kv("detail", "the source ended without one usable sample");
    return 1;
  }
  if (ended && c.exit_at_end) return 0;
  while (!dds::Shutdown::waitFor(200ms)) I.status.tick();
  return 0;
}

}  // namespace magtensor
