#include "compensation_node.hpp"

#include <cmath>
#include <atomic>
#include <mutex>
#include <thread>
#include <variant>

#include "calibrationPubSubTypes.h"
#include "magtensor/dds/calibration_intake.hpp"
#include "magtensor/dds/calibration_store.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/queue.hpp"
#include "magtensor/dds/shutdown.hpp"
#include "magtensor/dds/status.hpp"
#include "sensorPubSubTypes.h"
#include "tensorPubSubTypes.h"

namespace magtensor {

using namespace std::chrono_literals;
namespace m = magtensor::msg;

std::optional<CompensationConfig> compensationConfigFromCommandLine(int argc, char** argv) {
  dds::CommandLine cli("magtensor-compensation",
                       "Computes G' (METHOD §2) and the compensated tensor (§4 or sensor-level, §6) of\n"
                       "every raw sample with the newest calibration; publishes tensors.");
  std::optional<std::string> array_id;
  cli.add("--array-id", "N", "array served (overrides <array id>)", [&](const std::string& v) { array_id = v; });
  std::optional<std::string> state_file;
  cli.add("--state-file", "FILE", "keep the calibration in use in FILE and resume with it at start",
          [&](const std::string& v) { state_file = v; });
  std::optional<std::string> pace, ack_wait;
  cli.add("--pace", "MODE", "real-time (never waits for a tensor reader) or fast (a replay: bounded waits)",
          [&](const std::string& v) { pace = v; });
  cli.add("--ack-wait-ms", "MS", "with --pace fast: longest wait for the tensor readers (default 2000)",
          [&](const std::string& v) { ack_wait = v; });
  if (!cli.parse(argc, argv)) return std::nullopt;
  dds::XmlConfig xml(cli.config_file, "compensation");
  CompensationConfig c;
  c.common = xml.common();
  cli.applyCommon(c.common);
  const auto* e = xml.child(xml.root(), "compensation", true);
  c.array = dds::readArray(xml, xml.child(e, "array", true), c.common);
  c.calibration_limits = dds::readCalibrationLimits(
      xml, e, c.array.positions,
      c.array.scenario ? std::optional<ErrorRanges>(c.array.scenario->error_ranges) : std::nullopt);
  if (const auto* st = xml.child(e, "state", false)) c.state_file = c.common.resolvePath(xml.requireAttr(st, "file"));
  if (state_file) c.state_file = *state_file;
  if (const auto* f = xml.child(e, "full_scale", false)) {
    c.full_scale.field_nT = xml.positive(f, "field_nT", c.full_scale.field_nT);
    c.full_scale.gradient_nT_per_m = xml.positive(f, "gradient_nT_per_m", c.full_scale.gradient_nT_per_m);
  }
  if (const auto* r = xml.child(e, "refusal_log", false))
    c.refusal_quiet_samples =
        static_cast<std::size_t>(xml.integer(r, "quiet_samples", static_cast<long>(c.refusal_quiet_samples), 1, 1000000));
  if (const auto* f = xml.child(e, "flow", false)) {
    const std::string p = xml.attr(f, "pace").value_or("real-time");
    if (p != "real-time" && p != "fast") xml.fail(f, "pace must be real-time or fast, not '" + p + "'");
    c.fast = p == "fast";
    c.ack_wait_ms = static_cast<int>(xml.integer(f, "ack_wait_ms", c.ack_wait_ms, 1, 3600000));
    c.queue_histories = static_cast<int>(xml.integer(f, "queue_histories", c.queue_histories, 1, 1000));
  }
  if (pace) {
    if (*pace != "real-time" && *pace != "fast")
      throw dds::ConfigError("--pace must be real-time or fast, not '" + *pace + "'");
    c.fast = *pace == "fast";
  }
  if (ack_wait) {
    const double v = dds::parseNumber(*ack_wait, "--ack-wait-ms");
    if (v < 1 || v > 3600000 || v != std::floor(v))
      throw dds::ConfigError("--ack-wait-ms must be an integer in 1..3600000, not '" + *ack_wait + "'");
    c.ack_wait_ms = static_cast<int>(v);
  }
  if (array_id) {
    const double id = dds::parseNumber(*array_id, "--array-id");
    if (id < 0 || id > UINT32_MAX || id != std::floor(id))
      throw dds::ConfigError("--array-id must be an integer in 0..4294967295, not '" + *array_id + "'");
    c.array.id = static_cast<std::uint32_t>(id);
  }
  xml.refuseUnread();
  return c;
}

namespace {
m::TensorInvariants toMsg(const TensorInvariants& t) {
  m::TensorInvariants r;
  r.trace(t.trace);
  r.asymmetry_norm(t.asymmetry_norm);
  r.contraction(t.contraction);
  return r;
}
m::TensorSample toMsg(const TensorResult& r) {
  m::TensorSample t;
  t.array_id(r.array_id);
  t.sequence_number(r.sequence);
  t.source_timestamp_ns(r.source_timestamp_ns);
  t.compensation_timestamp_ns(dds::wallClockNs());
  t.raw_gradient(dds::toMsg(r.raw_gradient));
  t.raw_invariants(toMsg(r.raw_invariants));
  t.compensated_valid(r.compensated_valid);
  t.compensated_gradient(dds::toMsg(r.compensated));
  t.compensated_invariants(toMsg(r.compensated_invariants));
  t.calibrated_field(dds::toMsg(r.calibrated_field));
  t.calibration_version(r.calibration_version);
  t.calibration_method(r.calibration_method.substr(0, 63));
  return t;
}
}  // namespace

// Samples are compensated on the DDS thread that delivers them, under one mutex with the
// calibration intake: no hand-off queue and no thread switch per sample (half the latency
// and CPU of the hop, magtensor-bench-pipeline), and nothing to overflow but the raw
// reader's own KEEP_LAST history (its seconds of data, deploy/qos/magtensor.xml). The work
// per sample is a few microseconds of arithmetic and a write that never waits for a reader.
// Fast replays only (<flow pace="fast"/>, --pace fast) add a bounded queue and a worker thread
// that waits, bounded, for the tensor readers (work()): a reader slower than the replay then
// gets every tensor instead of losing what exceeds its history.
struct CompensationNode::Impl {
  explicit Impl(CompensationConfig c)
      : config(std::move(c)),
        logic(config.array.id, Tetrahedron(config.array.positions), config.full_scale, config.refusal_quiet_samples),
        participant(config.common),
        tensors(participant, config.common.topic("tensor")),
        status(participant, config.common, counters) {}

  void onCalibration(const m::Calibration& cal) {
    std::lock_guard<std::mutex> l(mutex);
    const auto taken = dds::takeCalibration(
        cal, config.calibration_limits, counters, [&](const Calibration& x, std::uint32_t id) { return logic.offer(x, id); });
    if (!taken) return;
    const Calibration& c = *taken;
    dds::infoLog("calibration_applied").kv("version", c.version).kv("method", c.method)
        .kv("kind", toString(c.kind)).kv("identifier", cal.identifier().to_string()).kv("rank", c.rank)
        .kv("samples_used", c.samples_used).kv("segment_gaps", c.segment_gaps)
        .kv("segment_samples_missing", c.segment_samples_missing);
    status.setState(dds::ComponentState::Running, "calibration " + std::to_string(c.version) + " (" + c.method + ")");
    persist(cal);
  }

  void onRaw(const m::RawArraySample& raw) {
    std::lock_guard<std::mutex> l(mutex);
    compensate(raw);
  }
  // With the mutex held. Returns whether a tensor was written.
  bool compensate(const m::RawArraySample& raw) {
    counters.received();
    auto out = logic.process(dds::fromMsg(raw));
    if (auto* rej = std::get_if<Rejection>(&out)) {
      reportRefusal(raw, *rej);
      return false;
    }
    const auto& result = std::get<TensorResult>(out);
    if (const auto& e = result.episode_ended)  // sequence: the last of the quiet run that ended it
      dds::infoLog("samples_resumed").kv("topic", config.common.topic("raw_sample").name).kv("array_id", raw.array_id())
          .kv("sequence", raw.sequence_number()).kv("refused", e->refused).kv("interleaved_valid", e->interleaved);
    if (!tensors.write(toMsg(result))) {
      counters.rejected("write_failed");
      dds::warnLog("write_failed").kv("sequence", raw.sequence_number());
      return false;
    }
    counters.published();  // never waits for a tensor reader: a slow one costs only itself
    return true;
  }

  // Every refusal is counted (ComponentStatus reject_reasons) and logged at debug level; the first
  // of an episode (one array's refused samples until quiet_samples valid ones in a row,
  // dds::RefusalEpisodes) is a warning naming topic, field, value and limits, and samples_resumed
  // ends it: a saturated or flapping sensor at 1 kHz gives two lines, not a thousand a second.
  void reportRefusal(const m::RawArraySample& raw, const Rejection& rej) {
    counters.rejected(rej.reason);
    const std::string& topic = config.common.topic("raw_sample").name;
    auto log = rej.episode_start ? dds::warnLog("sample_rejected") : dds::debugLog("sample_refused");
    log.kv("topic", topic).kv("array_id", raw.array_id()).kv("sequence", raw.sequence_number()).kv("reason", rej.reason);
    if (rej.what) log.kv("field", rej.what->field).kv("value", rej.what->value).kv("min", rej.what->min).kv("max", rej.what->max);
    log.kv("detail", rej.episode_start ? rej.message + "; further refusals of this array's samples are counted, not "
                                                       "logged, until " + std::to_string(config.refusal_quiet_samples) +
                                                       " valid ones in a row"
                                       : rej.message);
  }

  // Fast pace only: the worker thread. The wait for the tensor readers happens here, never on
  // the DDS thread (which must go on taking raw samples and the tensor readers' ACKNACKs) and
  // outside the mutex (calibrations still apply meanwhile).
  void work() {
    const std::chrono::milliseconds ack_wait(config.ack_wait_ms);
    for (;;) {
      auto raw = input->popFor(100ms);
      if (!raw) {
        if (stop_worker) return;
        continue;
      }
      bool written;
      {
        std::lock_guard<std::mutex> l(mutex);
        written = compensate(*raw);
      }
      if (written) tensors.paceToReaders(ack_wait);
    }
  }
  std::unique_ptr<dds::BoundedQueue<m::RawArraySample>> input;  // fast pace only
  std::atomic<bool> stop_worker{false};

  CompensationConfig config;
  Compensator logic;
  std::mutex mutex;  // logic and the tensor writer: the calibration and raw readers' threads
  dds::Counters counters;
  dds::Participant participant;
  dds::Publisher<m::TensorSample, m::TensorSamplePubSubType> tensors;
  dds::StatusReporter status;
  // The calibration kept on disk: checked like one from the topic; a refused file means
  // starting uncalibrated, with the reason logged.
  void restore() {
    auto loaded = dds::loadCalibrationFile(config.state_file);
    if (!loaded) {
      dds::infoLog("calibration_state_absent").kv("file", config.state_file);
      return;
    }
    if (auto* why = std::get_if<std::string>(&*loaded)) {
      counters.rejected("calibration_state_refused");
      dds::warnLog("calibration_state_refused").kv("file", config.state_file).kv("detail", *why);
      return;
    }
    const auto& message = std::get<m::Calibration>(*loaded);
    const auto taken = dds::takeCalibration(message, config.calibration_limits, counters,
                                            [&](const Calibration& x, std::uint32_t id) { return logic.offer(x, id); });
    if (!taken) {
      dds::warnLog("calibration_state_refused").kv("file", config.state_file).kv("detail", "failed the calibration check");
      return;
    }
    dds::infoLog("calibration_restored").kv("version", taken->version).kv("method", taken->method)
        .kv("identifier", message.identifier().to_string()).kv("file", config.state_file);
    status.setState(dds::ComponentState::Running,
                    "calibration " + std::to_string(taken->version) + " (" + taken->method + ", restored)");
  }
  void persist(const m::Calibration& message) {
    if (config.state_file.empty()) return;
    try {
      dds::saveCalibrationFile(config.state_file, message);
    } catch (const std::exception& e) {
      counters.rejected("calibration_state_write_failed");
      dds::errorLog("calibration_state_write_failed").kv("detail", e.what());
    }
  }
  // Created by run(), destroyed first (their callbacks use everything above).
  std::unique_ptr<dds::Subscriber<m::Calibration, m::CalibrationPubSubType>> calibration_reader;
  std::unique_ptr<dds::Subscriber<m::RawArraySample, m::RawArraySamplePubSubType>> raw_reader;
};

CompensationNode::CompensationNode(CompensationConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
CompensationNode::~CompensationNode() {
  if (!impl_) return;
  impl_->raw_reader.reset();
  impl_->calibration_reader.reset();
  impl_->status.setState(dds::ComponentState::Stopping, "shutting down");
}

int CompensationNode::run() {
  auto& I = *impl_;
  I.status.setState(dds::ComponentState::Running, "waiting for calibration");
  if (!I.config.state_file.empty()) I.restore();  // before any reader: the kept calibration first
  I.calibration_reader = std::make_unique<dds::Subscriber<m::Calibration, m::CalibrationPubSubType>>(
      I.participant, I.config.common.topic("calibration"), [&I](const m::Calibration& c, const auto&) { I.onCalibration(c); });
  std::thread worker;
  if (I.config.fast) {
    const auto& raw = I.config.common.topic("raw_sample");
    const std::size_t capacity =
        static_cast<std::size_t>(I.config.queue_histories) * I.participant.readerHistoryDepth(raw.profile);
    I.input = std::make_unique<dds::BoundedQueue<m::RawArraySample>>("compensation_input", capacity,
                                                                     I.participant.events());
    dds::infoLog("pace").kv("mode", "fast").kv("queue", capacity).kv("ack_wait_ms", I.config.ack_wait_ms);
    worker = std::thread([&I] { I.work(); });
    I.raw_reader = std::make_unique<dds::Subscriber<m::RawArraySample, m::RawArraySamplePubSubType>>(
        I.participant, raw, [&I](const m::RawArraySample& s, const auto&) { I.input->push(s); });
  } else {
    I.raw_reader = std::make_unique<dds::Subscriber<m::RawArraySample, m::RawArraySamplePubSubType>>(
        I.participant, I.config.common.topic("raw_sample"), [&I](const m::RawArraySample& s, const auto&) { I.onRaw(s); });
  }
  while (!dds::Shutdown::waitFor(100ms)) I.status.tick();
  I.raw_reader.reset();
  if (worker.joinable()) {  // publishes what is queued, then stops
    I.stop_worker = true;
    worker.join();
  }
  I.calibration_reader.reset();
  I.tensors.waitForAcknowledgments(2000ms);
  for (const auto& [array_id, e] : I.logic.openRefusals())  // episodes no quiet run ended
    dds::infoLog("samples_still_refused").kv("topic", I.config.common.topic("raw_sample").name)
        .kv("array_id", array_id).kv("refused", e.refused).kv("interleaved_valid", e.interleaved);
  const auto snap = I.counters.snapshot();
  dds::infoLog("compensation_stopped").kv("received", snap.received).kv("published", snap.published)
      .kv("rejected", snap.rejected);
  return 0;
}

}  // namespace magtensor
