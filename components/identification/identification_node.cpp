#include "identification_node.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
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

std::optional<IdentificationConfig> identificationConfigFromCommandLine(int argc, char** argv) {
  dds::CommandLine cli("magtensor-identification",
                       "Collects the tagged segments of the raw stream (phase tags, calibration requests),\n"
                       "identifies the compensation parameters with the configured method and publishes them.");
  std::optional<std::string> method, inputs, state_file;
  cli.add("--state-file", "FILE", "keep the last published calibration in FILE; republish it at start",
          [&](const std::string& v) { state_file = v; });
  cli.add("--method", "NAME", "identification method (overrides <method name>)", [&](const std::string& v) { method = v; });
  cli.add("--inputs", "LIST", "segments used: manoeuvre, target_window or manoeuvre,target_window",
          [&](const std::string& v) { inputs = v; });
  if (!cli.parse(argc, argv)) return std::nullopt;
  dds::XmlConfig xml(cli.config_file, "identification");
  IdentificationConfig c;
  c.common = xml.common();
  cli.applyCommon(c.common);
  const auto* e = xml.child(xml.root(), "identification", true);
  const auto* arr = xml.child(e, "array", true);
  const auto array = dds::readArray(xml, arr, c.common);
  auto& s = c.settings;
  s.array_id = array.id;
  s.positions = array.positions;
  if (array.scenario) {
    s.ranges = array.scenario->error_ranges;
    s.earth_field_world = array.scenario->environment.earth_field;
  }
  if (const auto* r = xml.child(e, "error_ranges", false)) {
    constexpr double deg = M_PI / 180.0;
    s.ranges.nonorthogonality = xml.number(r, "nonorthogonality_deg") * deg;
    s.ranges.scale = xml.number(r, "scale");
    s.ranges.offset = xml.number(r, "offset_nT");
    s.ranges.misalignment = xml.number(r, "misalignment_deg") * deg;
    s.ranges.installation = xml.number(r, "installation_m");
  } else if (!array.scenario) {
    xml.fail(e, "needs <error_ranges> (bounds of the identification) when <array> names no scenario");
  }
  c.calibration_limits = dds::readCalibrationLimits(xml, e, s.positions, s.ranges);
  if (const auto* b = xml.child(e, "earth_field", false))
    s.earth_field_world = Vec3(xml.number(b, "x_nT"), xml.number(b, "y_nT"), xml.number(b, "z_nT"));
  const auto* me = xml.child(e, "method", true);
  s.method = xml.requireAttr(me, "name");
  const long seed = xml.integer(me, "seed", 1, 0, 9007199254740992L);
  if (seed < 0) xml.fail(me, "seed must be a non-negative integer");
  s.options.seed = static_cast<std::uint64_t>(seed);
  const auto* in = xml.child(e, "inputs", true);
  s.use_manoeuvre = xml.boolean(in, "manoeuvre", true);
  s.use_target_window = xml.boolean(in, "target_window", false);
  s.min_manoeuvre_samples = static_cast<std::size_t>(xml.integer(in, "min_manoeuvre_samples", 10, 1, 10000000));
  s.min_window_samples = static_cast<std::size_t>(xml.integer(in, "min_window_samples", 10, 1, 10000000));
  s.max_segment_samples = static_cast<std::size_t>(xml.integer(in, "max_segment_samples", 20000, 1, 10000000));
  if (s.max_segment_samples < std::max(s.min_manoeuvre_samples, s.min_window_samples))
    xml.fail(in, "max_segment_samples must be at least min_manoeuvre_samples and min_window_samples");
  if (const auto* seg = xml.child(e, "segments", false)) {
    c.idle_ms = static_cast<int>(xml.integer(seg, "idle_ms", 2000, 1, 3600000));
    s.min_contiguous_samples = static_cast<std::size_t>(xml.integer(seg, "min_contiguous_samples", 0, 0, 10000000));
  }
  if (const auto* v = xml.child(e, "versions", false))
    c.observe_tensor_versions = xml.boolean(v, "observe_tensors", true);
  if (method) s.method = *method;
  if (inputs) {
    s.use_manoeuvre = inputs->find("manoeuvre") != std::string::npos;
    s.use_target_window = inputs->find("target_window") != std::string::npos;
    if (!s.use_manoeuvre && !s.use_target_window)
      throw dds::ConfigError("--inputs '" + *inputs + "' names neither manoeuvre nor target_window");
  }
  if (c.idle_ms <= 0) throw dds::ConfigError("idle_ms must be positive");
  if (const auto* stf = xml.child(e, "state", false)) c.state_file = c.common.resolvePath(xml.requireAttr(stf, "file"));
  if (state_file) c.state_file = *state_file;
  xml.refuseUnread();
  return c;
}

namespace {
std::optional<Request> requestOf(m::RequestKind k) {
  switch (k) {
    case m::REQUEST_START_MANOEUVRE: return Request::StartManoeuvre;
    case m::REQUEST_STOP_MANOEUVRE: return Request::StopManoeuvre;
    case m::REQUEST_START_TARGET_WINDOW: return Request::StartTargetWindow;
    case m::REQUEST_STOP_TARGET_WINDOW: return Request::StopTargetWindow;
    case m::REQUEST_IDENTIFY_NOW: return Request::IdentifyNow;
    case m::REQUEST_RESET: return Request::Reset;
  }
  return std::nullopt;
}
struct VersionSeen {
  std::uint32_t array_id;
  std::uint64_t version;
  std::string from;
};
}  // namespace

struct IdentificationNode::Impl {
  using Item = std::variant<m::RawArraySample, m::NavigationState, m::CalibrationRequest, VersionSeen>;
  explicit Impl(IdentificationConfig c)
      : config(std::move(c)),
        logic(config.settings),
        participant(config.common),
        // Raw samples, navigation and tensor versions: three streams of the raw reader's
        // history depth (its seconds of data) while an identification runs.
        queue("identification_input", 3 * participant.readerHistoryDepth(config.common.topic("raw_sample").profile),
              participant.events(),
              [](const Item& i) {
                if (const auto* v = std::get_if<VersionSeen>(&i)) return v->from == "tensor";
                return !std::holds_alternative<m::CalibrationRequest>(i);
              }),
        calibration_writer(participant, config.common.topic("calibration")),
        status(participant, config.common, counters),
        calibration_reader(participant, config.common.topic("calibration"),
                           [this](const m::Calibration& cal, const auto&) {
                             // Only a calibration that passes the check counts (a refused one
                             // must not steer our numbering).
                             auto checked = dds::checkCalibrationMessage(cal, config.calibration_limits);
                             if (checked.calibration)
                               queue.push(Item(VersionSeen{cal.array_id(), cal.version(), "calibration"}));
                             else
                               dds::refuseCalibration(counters, cal, checked.problem);
                           }),
        request_reader(participant, config.common.topic("calibration_request"),
                       [this](const m::CalibrationRequest& r, const auto&) { queue.push(Item(r)); }),
        nav_reader(participant, config.common.topic("navigation"),
                   [this](const m::NavigationState& n, const auto&) { queue.push(Item(n)); }),
        raw_reader(participant, config.common.topic("raw_sample"),
                   [this](const m::RawArraySample& s, const auto&) { queue.push(Item(s)); }) {
    if (config.observe_tensor_versions)
      tensor_reader = std::make_unique<dds::Subscriber<m::TensorSample, m::TensorSamplePubSubType>>(
          participant, config.common.topic("tensor"),
          [this](const m::TensorSample& t, const auto&) {
            if (t.compensated_valid()) queue.push(Item(VersionSeen{t.array_id(), t.calibration_version(), "tensor"}));
          });
  }
  IdentificationConfig config;
  Identifier logic;
  dds::Participant participant;
  dds::BoundedQueue<Item> queue;
  dds::Counters counters;
  dds::Publisher<m::Calibration, m::CalibrationPubSubType> calibration_writer;
  dds::StatusReporter status;
  dds::Subscriber<m::Calibration, m::CalibrationPubSubType> calibration_reader;
  dds::Subscriber<m::CalibrationRequest, m::CalibrationRequestPubSubType> request_reader;
  dds::Subscriber<m::NavigationState, m::NavigationStatePubSubType> nav_reader;
  dds::Subscriber<m::RawArraySample, m::RawArraySamplePubSubType> raw_reader;
  std::unique_ptr<dds::Subscriber<m::TensorSample, m::TensorSamplePubSubType>> tensor_reader;

  void attempt() {
    const auto& st = config.settings;
    dds::infoLog("identification_started").kv("method", st.method)
        .kv("manoeuvre_samples", logic.manoeuvreSamples()).kv("window_samples", logic.windowSamples())
        .kv("manoeuvre", describe(logic.manoeuvreHealth())).kv("window", describe(logic.windowHealth()));
    I_state(dds::ComponentState::Running, "identifying with " + st.method);
    try {
      const Calibration c = logic.identifyNow(dds::wallClockNs() / 1000000);
      // Never publish what the compensators would refuse.
      if (auto p = checkCalibration(c, config.common.name, config.calibration_limits, dds::wallClockNs() / 1000000)) {
        counters.rejected(p->reason);
        dds::warnLog("calibration_not_published").kv("reason", p->reason).kv("detail", p->message);
        I_state(dds::ComponentState::Running, "identified calibration refused by the check: " + p->message);
        return;
      }
      const m::Calibration message = dds::toMsg(c, st.array_id, config.common.name, dds::wallClockNs());
      if (!calibration_writer.write(message)) {
        counters.rejected("write_failed");
        dds::errorLog("calibration_write_failed").kv("version", c.version);
        return;
      }
      counters.published();
      if (!config.state_file.empty()) {
        try {
          dds::saveCalibrationFile(config.state_file, message);
        } catch (const std::exception& e) {
          counters.rejected("calibration_state_write_failed");
          dds::errorLog("calibration_state_write_failed").kv("detail", e.what());
        }
      }
      dds::infoLog("calibration_published").kv("version", c.version).kv("method", c.method)
          .kv("kind", toString(c.kind)).kv("rank", c.rank).kv("parameter_count", c.parameter_count)
          .kv("undetermined", c.undetermined.size()).kv("residual_rms", c.residual_rms)
          .kv("samples_used", c.samples_used).kv("segment_gaps", c.segment_gaps)
          .kv("segment_samples_missing", c.segment_samples_missing).kv("solver_status", c.solver_status)
          .kv("iterations", c.iterations).kv("wall_ms", c.wall_ms);
      I_state(dds::ComponentState::Running,
              "published calibration " + std::to_string(c.version) + " (" + c.method + ", rank " +
                  std::to_string(c.rank) + "/" + std::to_string(c.parameter_count) + ")");
    } catch (const std::exception& e) {
      counters.rejected("identification_failed");
      dds::warnLog("identification_failed").kv("method", st.method).kv("error", e.what());
      I_state(dds::ComponentState::Running, std::string("identification failed: ") + e.what());
    }
  }
  void I_state(dds::ComponentState s, const std::string& d) { status.setState(s, d); }

  // The last calibration this identifier published, kept on disk: checked, its version
  // observed (numbering continues above it) and published again for late compensators.
  void restore() {
    auto loaded = dds::loadCalibrationFile(config.state_file);
    if (!loaded) return;
    if (auto* why = std::get_if<std::string>(&*loaded)) {
      counters.rejected("calibration_state_refused");
      dds::warnLog("calibration_state_refused").kv("file", config.state_file).kv("detail", *why);
      return;
    }
    const auto& message = std::get<m::Calibration>(*loaded);
    auto checked = dds::checkCalibrationMessage(message, config.calibration_limits);
    if (!checked.calibration || message.array_id() != config.settings.array_id) {
      counters.rejected("calibration_state_refused");
      dds::warnLog("calibration_state_refused").kv("file", config.state_file)
          .kv("detail", checked.calibration ? "another array" : checked.problem.message);
      return;
    }
    logic.observeVersion(message.version(), dds::wallClockNs() / 1000000, config.calibration_limits.version_future_ms);
    if (calibration_writer.write(message))
      dds::infoLog("calibration_restored").kv("version", message.version()).kv("file", config.state_file);
  }
};

IdentificationNode::IdentificationNode(IdentificationConfig config)
    : impl_(std::make_unique<Impl>(std::move(config))) {}
IdentificationNode::~IdentificationNode() {
  if (impl_) impl_->status.setState(dds::ComponentState::Stopping, "shutting down");
}

int IdentificationNode::run() {
  auto& I = *impl_;
  const auto& st = I.config.settings;
  dds::infoLog("identifier_ready").kv("method", st.method).kv("array_id", st.array_id)
      .kv("manoeuvre", st.use_manoeuvre).kv("target_window", st.use_target_window);
  I.status.setState(dds::ComponentState::Running, "collecting for " + st.method);
  if (!I.config.state_file.empty()) I.restore();
  auto last_sample = std::chrono::steady_clock::now();
  bool idle_reported = true;
  while (!dds::Shutdown::requested()) {
    I.status.tick();
    auto item = I.queue.popFor(100ms);
    if (item) {
      if (auto* raw = std::get_if<m::RawArraySample>(&*item)) {
        I.counters.received();
        const RawSample s = dds::fromMsg(*raw);
        bool finite = true;
        for (const auto& b : s.raw) finite = finite && b.allFinite();
        if (!finite) {
          I.counters.rejected("sample_not_finite");
        } else if (!I.logic.onSample(s)) {
          I.counters.rejected("sample_other_array");
        }
        last_sample = std::chrono::steady_clock::now();
        idle_reported = false;
      } else if (auto* nav = std::get_if<m::NavigationState>(&*item)) {
        if (nav->array_id() == st.array_id) I.logic.onNavigation(nav->sequence_number(), dds::fromMsg(nav->attitude()));
      } else if (auto* req = std::get_if<m::CalibrationRequest>(&*item)) {
        if (req->array_id() != st.array_id) continue;
        auto r = requestOf(req->kind());
        dds::infoLog("request_received").kv("request_id", req->request_id()).kv("kind", static_cast<int>(req->kind()))
            .kv("requester", req->requester().to_string());
        if (r) I.logic.onRequest(*r);
        else I.counters.rejected("request_unknown_kind");
      } else if (auto* v = std::get_if<VersionSeen>(&*item)) {
        if (v->array_id == st.array_id &&
            !I.logic.observeVersion(v->version, dds::wallClockNs() / 1000000, I.config.calibration_limits.version_future_ms)) {
          I.counters.rejected("version_implausible");
          dds::warnLog("version_ignored").kv("version", v->version).kv("from", v->from)
              .kv("detail", "dated beyond the clock-skew limit; an identifier never issues it");
        }
      }
    }
    if (!idle_reported && std::chrono::steady_clock::now() - last_sample > std::chrono::milliseconds(I.config.idle_ms)) {
      I.logic.onIdle();
      idle_reported = true;
    }
    for (const auto& r : I.logic.takeRefusals()) {
      I.counters.rejected("segment_broken");
      dds::warnLog("segment_broken").kv("detail", r);
      I.status.setState(dds::ComponentState::Running, r);
    }
    // Identify once the queue is drained, so that the whole segment is in.
    if (I.queue.size() == 0 && I.logic.shouldIdentify()) I.attempt();
  }
  I.calibration_writer.waitForAcknowledgments(2000ms);
  return 0;
}

}  // namespace magtensor
