#include "localisation_node.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <variant>

#include "calibrationPubSubTypes.h"
#include "magtensor/dds/calibration_intake.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/queue.hpp"
#include "magtensor/dds/shutdown.hpp"
#include "magtensor/dds/status.hpp"
#include "sensorPubSubTypes.h"
#include "targetPubSubTypes.h"
#include "tensorPubSubTypes.h"

namespace magtensor {

using namespace std::chrono_literals;
namespace m = magtensor::msg;

namespace {
// A count attribute that must be at least 1; the error names file, line and element.
std::size_t positiveCount(const dds::XmlConfig& xml, const tinyxml2::XMLElement* e, const char* name,
                          long value) {
  if (value < 1) xml.fail(e, std::string(name) + " must be at least 1");
  return static_cast<std::size_t>(value);
}
}  // namespace

std::optional<LocalisationConfig> localisationConfigFromCommandLine(int argc, char** argv) {
  dds::CommandLine cli("magtensor-localisation",
                       "Locates one dipole target at a time from compensated tensors and navigation\n"
                       "(METHOD §9: closed form, then a least-squares fit over the last metres of track) and publishes\n"
                       "target estimates in the world frame at the configured rate.");
  std::optional<std::string> array_id, period, window;
  cli.add("--array-id", "N", "array served (overrides <array id>)", [&](const std::string& v) { array_id = v; });
  cli.add("--period", "S", "publish period, s (overrides <publish period_s>)", [&](const std::string& v) { period = v; });
  cli.add("--window-m", "M", "refinement window, metres of track (overrides <refinement window_m>)",
          [&](const std::string& v) { window = v; });
  if (!cli.parse(argc, argv)) return std::nullopt;
  dds::XmlConfig xml(cli.config_file, "localisation");
  LocalisationConfig c;
  c.common = xml.common();
  cli.applyCommon(c.common);
  const auto* e = xml.child(xml.root(), "localisation", true);
  const auto array = dds::readArray(xml, xml.child(e, "array", true), c.common);
  auto& s = c.settings;
  s.array_id = array.id;
  s.positions = array.positions;
  c.calibration_limits = dds::readCalibrationLimits(
      xml, e, array.positions, array.scenario ? std::optional<ErrorRanges>(array.scenario->error_ranges) : std::nullopt);
  auto& lo = s.localiser;
  if (const auto* p = xml.child(e, "publish", false)) {
    s.publish_period_s = xml.number(p, "period_s", s.publish_period_s);
    s.publish_closed_form = xml.boolean(p, "closed_form", s.publish_closed_form);
  }
  if (const auto* b = xml.child(e, "background", false)) {
    lo.background.max_gradient_norm_nT_per_m =
        xml.number(b, "max_gradient_nT_per_m", lo.background.max_gradient_norm_nT_per_m);
    lo.background.min_samples = positiveCount(
        xml, b, "min_samples", xml.integer(b, "min_samples", static_cast<long>(lo.background.min_samples)));
    lo.background.attitude_model = xml.boolean(b, "attitude_model", lo.background.attitude_model);
    s.history_samples = positiveCount(
        xml, b, "history_samples", xml.integer(b, "history_samples", static_cast<long>(s.history_samples)));
    lo.correct_absolute_field = xml.boolean(b, "correct_absolute_field", lo.correct_absolute_field);
  }
  if (const auto* f = xml.child(e, "closed_form", false)) {
    lo.closed_form.min_gradient_norm_nT_per_m =
        xml.number(f, "min_gradient_nT_per_m", lo.closed_form.min_gradient_norm_nT_per_m);
    lo.closed_form.max_range_m = xml.positive(f, "max_range_m", lo.closed_form.max_range_m);
    lo.closed_form.baseline_corrections = static_cast<int>(
        xml.integer(f, "baseline_corrections", lo.closed_form.baseline_corrections));
  }
  if (const auto* r = xml.child(e, "refinement", false)) {
    lo.refine = xml.boolean(r, "enabled", lo.refine);
    lo.refinement.window_m = xml.positive(r, "window_m", lo.refinement.window_m);
    lo.refinement.min_window_samples = positiveCount(
        xml, r, "min_samples", xml.integer(r, "min_samples", static_cast<long>(lo.refinement.min_window_samples)));
    lo.refinement.max_window_samples = positiveCount(
        xml, r, "max_samples", xml.integer(r, "max_samples", static_cast<long>(lo.refinement.max_window_samples)));
    if (lo.refinement.max_window_samples < lo.refinement.min_window_samples)
      xml.fail(r, "max_samples must be at least min_samples");
    if (const auto solver = xml.attr(r, "solver")) {
      if (!parseRefinementSolver(*solver, lo.refinement.solver))
        xml.fail(r, "solver '" + *solver + "' unknown (ceres, eigen-lm, ipopt, ipopt-persistent)");
    }
    lo.refinement.noise_nT = xml.number(r, "noise_nT", lo.refinement.noise_nT);
    lo.refinement.max_range_m = xml.positive(r, "max_range_m", lo.refinement.max_range_m);
  }
  if (const auto* l = xml.child(e, "target_list", false)) {
    s.target_list = xml.boolean(l, "enabled", s.target_list);
    s.target_open_period_s = xml.number(l, "open_period_s", s.target_open_period_s);
    s.joint_radius_m = xml.number(l, "joint_radius_m", s.joint_radius_m);
    if (!(s.target_open_period_s >= 0.0)) xml.fail(l, "open_period_s must be >= 0 s");
    if (!(s.joint_radius_m >= 0.0)) xml.fail(l, "joint_radius_m must be >= 0 m");
  }
  if (const auto* f = xml.child(e, "full_scale", false)) {
    auto& fs = c.full_scale;
    fs.range_m = xml.positive(f, "range_m", fs.range_m);
    fs.position_m = xml.positive(f, "position_m", fs.position_m);
    fs.moment_Am2 = xml.positive(f, "moment_Am2", fs.moment_Am2);
    fs.field_nT = xml.positive(f, "field_nT", fs.field_nT);
    // σ² is the covariance bound: it must stay finite.
    fs.position_sigma_m = xml.positive(f, "position_sigma_m", fs.position_sigma_m, 1e150);
    fs.moment_sigma_Am2 = xml.positive(f, "moment_sigma_Am2", fs.moment_sigma_Am2, 1e150);
  }
  if (array_id) s.array_id = static_cast<std::uint32_t>(dds::parseNumber(*array_id, "--array-id"));
  if (period) s.publish_period_s = dds::parseNumber(*period, "--period");
  if (window) {
    const double w = dds::parseNumber(*window, "--window-m");
    if (!(w > 0.0)) throw dds::ConfigError("--window-m must be a positive length in metres");
    lo.refinement.window_m = w;
  }
  if (!(s.publish_period_s >= 0.0)) throw dds::ConfigError("publish period must be >= 0 s");
  xml.refuseUnread();
  return c;
}

namespace {

TensorInput fromMsg(const m::TensorSample& t) {
  TensorInput in;
  in.array_id = t.array_id();
  in.sequence = t.sequence_number();
  in.source_timestamp_ns = t.source_timestamp_ns();
  in.raw_gradient = dds::fromMsg(t.raw_gradient());
  in.compensated_valid = t.compensated_valid();
  in.compensated = dds::fromMsg(t.compensated_gradient());
  in.calibrated_field = dds::fromMsg(t.calibrated_field());
  in.calibration_version = t.calibration_version();
  return in;
}

NavigationInput fromMsg(const m::NavigationState& n) {
  NavigationInput in;
  in.array_id = n.array_id();
  in.sequence = n.sequence_number();
  in.timestamp_ns = n.timestamp_ns();
  in.pose.position = dds::fromMsg(n.position());
  in.pose.attitude = dds::fromMsg(n.attitude());
  return in;
}

m::TargetEstimate toMsg(const TargetEstimateOutput& e) {
  m::TargetEstimate t;
  t.array_id(e.array_id);
  t.target_id(e.target_id);
  t.first_sequence(e.first_sequence);
  t.last_sequence(e.last_sequence);
  t.first_timestamp_ns(e.first_timestamp_ns);
  t.last_timestamp_ns(e.last_timestamp_ns);
  t.estimate_timestamp_ns(dds::wallClockNs());
  t.position(dds::toMsg(e.dipole.position));
  t.moment(dds::toMsg(e.dipole.moment));
  t.position_covariance(dds::toMsg(e.position_covariance));
  t.moment_covariance(dds::toMsg(e.moment_covariance));
  t.quality(e.quality);
  t.residual_rms(e.residual_rms_nT);
  t.calibration_version(e.calibration_version);
  return t;
}

m::Target toMsg(const TargetListEntry& e) {
  const SurveyTarget& g = e.target;
  m::Target t;
  t.array_id(e.array_id);
  t.target_id(g.id);
  t.state(e.state == TargetListEntry::State::Open ? m::TARGET_OPEN : m::TARGET_CLOSED);
  t.first_sequence(g.first_index);
  t.last_sequence(g.last_index);
  t.first_timestamp_ns(g.first_timestamp_ns);
  t.last_timestamp_ns(g.last_timestamp_ns);
  t.update_timestamp_ns(dds::wallClockNs());
  t.position(dds::toMsg(g.dipole.position));
  t.moment(dds::toMsg(g.dipole.moment));
  t.position_covariance(dds::toMsg(Mat3(g.covariance.block<3, 3>(0, 0))));
  t.moment_covariance(dds::toMsg(Mat3(g.covariance.block<3, 3>(3, 3))));
  t.closest_range(g.closest_range_m);
  t.samples(static_cast<std::uint32_t>(g.samples));
  t.fit_samples(static_cast<std::uint32_t>(g.fit_samples));
  t.residual_rms(g.residual_rms_nT);
  t.signal_rms(g.signal_rms_nT);
  t.noise(g.noise_nT);
  t.confident(e.state == TargetListEntry::State::Closed && g.confident());
  t.overlapping(g.overlapping);
  t.overlap_reasons(g.overlap_reasons);
  t.quality_detail(g.quality.substr(0, 255));  // string<256>: N-1 characters (TOPICS.md)
  t.calibration_version(e.calibration_version);
  t.pair_target_id(g.pair_with);
  return t;
}

// Status reasons are short codes: the refusal text up to its first ':' or '(', words joined
// by '_' (e.g. "uncompensated_tensor", "out_of_range", "no_background").
std::string reasonCode(const std::string& text) {
  std::string code;
  for (char ch : text.substr(0, text.find_first_of(":("))) {
    const bool word = std::isalnum(static_cast<unsigned char>(ch)) != 0;
    if (word) code += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    else if (!code.empty() && code.back() != '_') code += '_';
  }
  while (!code.empty() && code.back() == '_') code.pop_back();
  return code.substr(0, 60);
}

}  // namespace

struct LocalisationNode::Impl {
  using Item = std::variant<m::TensorSample, m::NavigationState, m::Calibration>;
  explicit Impl(LocalisationConfig c)
      : config(std::move(c)),
        logic(config.settings),
        gate(config.full_scale),
        participant(config.common),
        // Tensors and navigation: two streams of the tensor reader's history depth.
        queue("localisation_input", 2 * participant.readerHistoryDepth(config.common.topic("tensor").profile),
              participant.events(), [](const Item& i) { return !std::holds_alternative<m::Calibration>(i); }),
        estimates(participant, config.common.topic("target_estimate")),
        targets(participant, config.common.topic("target")),
        status(participant, config.common, counters),
        calibration_reader(participant, config.common.topic("calibration"),
                           [this](const m::Calibration& cal, const auto&) { queue.push(Item(cal)); }),
        nav_reader(participant, config.common.topic("navigation"),
                   [this](const m::NavigationState& n, const auto&) { queue.push(Item(n)); }),
        tensor_reader(participant, config.common.topic("tensor"),
                      [this](const m::TensorSample& t, const auto&) { queue.push(Item(t)); }) {}
  LocalisationConfig config;
  TargetLocaliser logic;
  OutputGate gate;  // full scale of what is published (output_check.hpp)
  dds::Participant participant;
  dds::BoundedQueue<Item> queue;
  dds::Counters counters;
  dds::Publisher<m::TargetEstimate, m::TargetEstimatePubSubType> estimates;
  dds::Publisher<m::Target, m::TargetPubSubType> targets;
  dds::StatusReporter status;
  dds::Subscriber<m::Calibration, m::CalibrationPubSubType> calibration_reader;
  dds::Subscriber<m::NavigationState, m::NavigationStatePubSubType> nav_reader;
  dds::Subscriber<m::TensorSample, m::TensorSamplePubSubType> tensor_reader;
  std::string last_no_estimate;

  // Refusals of the full-scale check: each counted (ComponentStatus reject_reasons) and logged
  // at debug level; a warning names topic and field once per episode, an info line ends it.
  void report(const OutputGate::Step& g) {
    for (const auto& r : g.refused) {
      const std::string role = toString(r.topic);
      counters.rejected(role + "_out_of_range");
      const std::string topic = config.common.topic(role).name;
      if (r.episode_start)
        dds::warnLog("output_out_of_range").kv("topic", topic).kv("field", r.what.field).kv("value", r.what.value)
            .kv("min", r.what.min).kv("max", r.what.max).kv("target_id", r.target_id)
            .kv("last_sequence", r.last_sequence).kv("detail", "not published; further refusals on this topic are "
                                                              "counted, not logged, until a valid one");
      dds::debugLog("output_refused").kv("topic", topic).kv("field", r.what.field).kv("value", r.what.value)
          .kv("target_id", r.target_id).kv("last_sequence", r.last_sequence);
    }
    for (const auto& end : g.ended)
      dds::infoLog("output_in_range").kv("topic", config.common.topic(toString(end.topic)).name)
          .kv("refused", end.refused);
  }

  void writeTargets(const std::vector<TargetListEntry>& proposed) {
    const OutputGate::Step checked = gate.targets(proposed);
    report(checked);
    for (const auto& e : checked.writes) {
      const m::Target msg = toMsg(e);
      const char* state = e.state == TargetListEntry::State::Open ? "open"
                          : e.state == TargetListEntry::State::Closed ? "closed" : "withdrawn";
      // A withdrawn open entry (its anomaly gave no target) is disposed: readers see the
      // instance NOT_ALIVE_DISPOSED, a late joiner does not get it.
      const bool ok = e.state == TargetListEntry::State::Withdrawn
                          ? targets.writer()->dispose(const_cast<m::Target*>(&msg), eprosima::fastdds::dds::HANDLE_NIL) ==
                                eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK
                          : targets.write(msg);
      if (!ok) {
        counters.rejected("target_write_failed");
        dds::warnLog("target_write_failed").kv("target_id", e.target.id).kv("state", state);
        continue;
      }
      if (e.state == TargetListEntry::State::Open) continue;  // logged when closed, not every update
      const SurveyTarget& g = e.target;
      dds::infoLog("target").kv("target_id", g.id).kv("state", state)
          .kv("x_m", g.dipole.position.x()).kv("y_m", g.dipole.position.y()).kv("z_m", g.dipole.position.z())
          .kv("moment_Am2", g.dipole.moment.norm()).kv("range_m", g.closest_range_m)
          .kv("first_sequence", g.first_index).kv("last_sequence", g.last_index)
          .kv("confident", g.confident()).kv("overlap_reasons", g.overlap_reasons).kv("quality", g.quality);
    }
  }

  void handle(const LocalisationStep& step) {
    writeTargets(step.targets);
    if (step.source_restarted) dds::warnLog("source_restarted").kv("detail", *step.source_restarted);
    if (step.rejected) {
      counters.rejected(step.rejected->reason);
      dds::warnLog("input_rejected").kv("reason", step.rejected->reason).kv("detail", step.rejected->message);
    }
    if (step.no_estimate) {
      // Counted under their reason; logged when the reason changes, not per sample.
      if (*step.no_estimate != "quiet sample (background)") counters.rejected(reasonCode(*step.no_estimate));
      const std::string code = reasonCode(*step.no_estimate);
      if (code != last_no_estimate) {
        dds::infoLog("no_estimate").kv("reason", *step.no_estimate);
        last_no_estimate = code;
      }
    }
    if (step.publish) {
      last_no_estimate.clear();
      const auto& e = *step.publish;
      const OutputGate::Step checked = gate.estimate(e);
      report(checked);
      if (!checked.publish) return;
      if (!estimates.write(toMsg(e))) {
        counters.rejected("write_failed");
        dds::warnLog("write_failed").kv("sequence", e.last_sequence);
        return;
      }
      counters.published();
      dds::infoLog("target_estimate").kv("target_id", e.target_id).kv("kind", e.kind)
          .kv("x_m", e.dipole.position.x()).kv("y_m", e.dipole.position.y()).kv("z_m", e.dipole.position.z())
          .kv("moment_Am2", e.dipole.moment.norm()).kv("range_m", e.range_m).kv("quality", e.quality)
          .kv("detail", e.detail)
          .kv("last_sequence", e.last_sequence);
    }
  }
};

LocalisationNode::LocalisationNode(LocalisationConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
LocalisationNode::~LocalisationNode() {
  if (impl_) impl_->status.setState(dds::ComponentState::Stopping, "shutting down");
}

int LocalisationNode::run() {
  auto& I = *impl_;
  I.status.setState(dds::ComponentState::Running, "waiting for calibration and tensors");
  // A range full scale below the quality gates is allowed (e.g. to publish near targets only),
  // but then estimates between the two are made and refused: say so once.
  const auto& lo = I.config.settings.localiser;
  const double gate_m = std::max(lo.closed_form.max_range_m, lo.refinement.max_range_m);
  if (I.config.full_scale.range_m < gate_m)
    dds::warnLog("full_scale_below_range_gate").kv("range_m", I.config.full_scale.range_m).kv("max_range_m", gate_m)
        .kv("detail", "estimates between the two ranges are made and refused, not published");
  int tensor_writers = 0, nav_writers = 0;
  while (!dds::Shutdown::requested()) {
    I.status.tick();
    // Matching is logged so that operators (and the multi-process test) can see the inputs.
    if (I.tensor_reader.matched() != tensor_writers) {
      tensor_writers = I.tensor_reader.matched();
      dds::infoLog("tensor_writer_matched").kv("count", tensor_writers);
    }
    if (I.nav_reader.matched() != nav_writers) {
      nav_writers = I.nav_reader.matched();
      dds::infoLog("navigation_writer_matched").kv("count", nav_writers);
    }
    auto item = I.queue.popFor(100ms);
    if (!item) continue;
    if (auto* cal = std::get_if<m::Calibration>(&*item)) {
      const auto taken = dds::takeCalibration(
          *cal, I.config.calibration_limits, I.counters, [&](const Calibration& x, std::uint32_t id) { return I.logic.offerCalibration(x, id); });
      if (taken) {
        const Calibration& c = *taken;
        dds::infoLog("calibration_applied").kv("version", c.version).kv("method", c.method)
            .kv("history", I.logic.historySize()).kv("quiet_samples", I.logic.quietSamples());
        I.status.setState(dds::ComponentState::Running,
                          "calibration " + std::to_string(c.version) + " (" + c.method + ")");
      }
      continue;
    }
    I.counters.received();
    LocalisationStep step;
    std::uint64_t sequence = 0;
    if (auto* t = std::get_if<m::TensorSample>(&*item)) {
      sequence = t->sequence_number();
      step = I.logic.offerTensor(fromMsg(*t));
    } else {
      const auto& n = std::get<m::NavigationState>(*item);
      sequence = n.sequence_number();
      step = I.logic.offerNavigation(fromMsg(n));
    }
    I.handle(step);
    // Progress for fast replays that pace themselves by it (tests): every 20th sample processed.
    if (step.processed && sequence % 20 == 0)
      dds::debugLog("processed").kv("sequence", sequence);
  }
  I.writeTargets(I.logic.finishTargets());
  for (const auto& [topic, refused] : I.gate.openEpisodes())  // episodes no valid output ended
    dds::infoLog("output_still_out_of_range").kv("topic", I.config.common.topic(toString(topic)).name)
        .kv("refused", refused);
  I.estimates.waitForAcknowledgments(2000ms);
  I.targets.waitForAcknowledgments(2000ms);
  const auto snap = I.counters.snapshot();
  dds::infoLog("localisation_stopped").kv("received", snap.received).kv("published", snap.published)
      .kv("rejected", snap.rejected);
  return 0;
}

}  // namespace magtensor
