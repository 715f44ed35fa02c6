// magtensor-recorder: records the tensors (and calibrations) that cross DDS, waits until the
// expected sequences are complete, and prints one JSON summary: sequence completeness,
// versions, the calibrations received, the offline recomputation (scenario simulated again,
// compensatedTensor() with the received calibration) and the §7 score of the DDS tensors.
// Exit code 0 when the expectation was met, 3 on timeout.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>

#include "calibrationPubSubTypes.h"
#include "magtensor/dds/config.hpp"
#include "magtensor/dds/calibration_intake.hpp"
#include "magtensor/dds/convert.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/participant.hpp"
#include "magtensor/dds/safe_file.hpp"
#include "magtensor/dds/process.hpp"
#include "magtensor/dds/shutdown.hpp"
#include "magtensor/dds/status.hpp"
#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/scenario/scenario_xml.hpp"
#include "recorder.hpp"
#include "targetPubSubTypes.h"
#include "tensorPubSubTypes.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace magtensor {
using namespace std::chrono_literals;
namespace m = magtensor::msg;

namespace {

using Json = nlohmann::ordered_json;  // keeps the summary's field order

// Non-finite figures (no samples to score, no estimate in range) are null in the summary.
Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
Json scoreJson(const CompensationScore& s, std::size_t samples) {
  return Json{{"samples", samples},
              {"rms_before_nT_per_m", num(s.before.total)},
              {"rms_after_nT_per_m", num(s.after.total)},
              {"residual_percent", num(s.residual_percent)},
              {"compensated_eq32_percent", num(s.compensated_eq32_percent)}};
}

}  // namespace

int run(int argc, char** argv) {
  dds::CommandLine cli("magtensor-recorder",
                       "Records tensors and calibrations from DDS; verifies them against the offline\n"
                       "computation of a scenario and scores them (METHOD §7). Prints a JSON summary.");
  std::optional<std::string> scenario_file, out_file;
  std::optional<double> expect, min_version, timeout_ms, linger_ms;
  cli.add("--scenario", "FILE", "scenario the samples were simulated from (verify and score)",
          [&](const std::string& v) { scenario_file = v; });
  cli.add("--expect", "N", "distinct tensor sequences to wait for (default: the scenario's samples)",
          [&](const std::string& v) { expect = dds::parseNumber(v, "--expect"); });
  cli.add("--min-version", "V", "count only tensors compensated with calibration version >= V",
          [&](const std::string& v) { min_version = dds::parseNumber(v, "--min-version"); });
  cli.add("--timeout-ms", "T", "give up after T ms (default 60000)",
          [&](const std::string& v) { timeout_ms = dds::parseNumber(v, "--timeout-ms"); });
  cli.add("--linger-ms", "T", "keep recording T ms after the expectation is met (late target estimates)",
          [&](const std::string& v) { linger_ms = dds::parseNumber(v, "--linger-ms"); });
  cli.add("--out", "FILE", "write the recorded tensors as CSV", [&](const std::string& v) { out_file = v; });
  if (!cli.parse(argc, argv)) return 0;
  dds::XmlConfig xml(cli.config_file, "recorder");
  auto common = xml.common();
  cli.applyCommon(common);
  xml.refuseUnread();
  dds::setLogComponent(common.name);
  dds::setLogLevel(dds::parseLogLevel(common.log_level));

  std::optional<Scenario> scenario;
  std::vector<SimulatedSample> samples;
  if (scenario_file) {
    scenario = loadScenarioFile(*scenario_file);
    samples = Simulator(*scenario).run();
  }
  const std::size_t expected = expect ? static_cast<std::size_t>(*expect) : samples.size();
  const std::uint64_t minv = min_version ? static_cast<std::uint64_t>(*min_version) : 0;

  // Opened before recording, so a refused --out fails at once, not after the run. No symlink
  // followed, only our own file replaced (safe_file.hpp).
  std::unique_ptr<dds::OutputFile> out_csv;
  if (out_file) out_csv = std::make_unique<dds::OutputFile>(*out_file);
  Recorder rec(minv);
  const CalibrationLimits limits;  // generous physical limits: the recorder applies none itself
  std::mutex mutex;
  struct Estimate {
    std::uint64_t last_sequence;
    Vec3 position, moment;
    double quality;
  };
  std::vector<Estimate> estimates;  // target estimates made while recording
  const std::int64_t start_ns = dds::wallClockNs();
  dds::Counters counters;
  bool met = false;
  {
    dds::Participant participant(common);
    dds::StatusReporter status(participant, common, counters);
    dds::Subscriber<m::Calibration, m::CalibrationPubSubType> cal_reader(
        participant, common.topic("calibration"),
        [&](const m::Calibration& c, const auto&) {
          dds::infoLog("calibration_received").kv("version", c.version()).kv("method", c.method().to_string());
          // Checked like everywhere else; a bad one is counted and logged, never thrown here.
          auto checked = dds::checkCalibrationMessage(c, limits);
          if (!checked.calibration) return dds::refuseCalibration(counters, c, checked.problem);
          std::lock_guard<std::mutex> l(mutex);
          rec.addCalibration(*checked.calibration, c.identifier().to_string());
        });
    dds::Subscriber<m::TensorSample, m::TensorSamplePubSubType> tensor_reader(
        participant, common.topic("tensor"),
        [&](const m::TensorSample& t, const auto&) {
          RecordedTensor r;
          r.received_ns = dds::wallClockNs();
          r.sequence = t.sequence_number();
          r.source_timestamp_ns = t.source_timestamp_ns();
          r.raw = dds::fromMsg(t.raw_gradient());
          r.valid = t.compensated_valid();
          r.compensated = dds::fromMsg(t.compensated_gradient());
          r.field = dds::fromMsg(t.calibrated_field());
          r.version = t.calibration_version();
          r.method = t.calibration_method().to_string();
          counters.received();
          std::lock_guard<std::mutex> l(mutex);
          if (const auto gap = rec.addTensor(r))
            dds::warnLog("sequence_gap").kv("topic", common.topic("tensor").name).kv("first_missing", gap->first_missing)
                .kv("missing", gap->missing).kv("resumed_at", r.sequence);
        });
    dds::Subscriber<m::TargetEstimate, m::TargetEstimatePubSubType> estimate_reader(
        participant, common.topic("target_estimate"),
        [&](const m::TargetEstimate& e, const auto&) {
          if (e.estimate_timestamp_ns() < start_ns) return;  // history from before this recording
          std::lock_guard<std::mutex> l(mutex);
          estimates.push_back({e.last_sequence(), dds::fromMsg(e.position()), dds::fromMsg(e.moment()), e.quality()});
        });
    status.setState(dds::ComponentState::Running, "recording");
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(
                                                              static_cast<long>(timeout_ms.value_or(60000)));
    bool matched_logged = false;
    while (!dds::Shutdown::waitFor(20ms)) {
      status.tick();
      if (!matched_logged && tensor_reader.matched() > 0) {
        dds::infoLog("tensor_writer_matched").kv("writers", tensor_reader.matched());
        matched_logged = true;
      }
      {
        std::lock_guard<std::mutex> l(mutex);
        if (expected > 0 && rec.distinctSequences() >= expected) {
          met = true;
          break;
        }
      }
      if (std::chrono::steady_clock::now() > until) {
        dds::warnLog("recorder_timeout").kv("expected", expected).kv("distinct", rec.distinctSequences());
        break;
      }
    }
    if (met && linger_ms) dds::Shutdown::waitFor(std::chrono::milliseconds(static_cast<long>(*linger_ms)));
    status.setState(dds::ComponentState::Stopping, met ? "expectation met" : "stopped");
  }

  std::lock_guard<std::mutex> l(mutex);
  if (out_file) {
    auto& out = *out_csv;
    out << Recorder::csvHeader() << "\n";
    for (const auto& t : rec.tensors()) out << Recorder::csvLine(t) << "\n";
    out.close();  // throws naming the file if a write failed
  }
  const auto seq = rec.sequences(expected);
  Json js;
  js["met"] = met;
  js["tensors"] = rec.tensors().size();
  js["expected"] = expected;
  js["distinct_sequences"] = seq.distinct;
  js["missing"] = seq.missing;
  js["duplicates"] = seq.duplicates;
  js["gaps"] = rec.gaps();
  js["missing_in_gaps"] = rec.missingInGaps();
  js["counted_with_min_version"] = rec.distinctSequences();
  Json versions = Json::object();
  for (const auto& [v, n] : rec.versions()) versions[std::to_string(v)] = n;
  js["versions"] = versions;
  Json cals = Json::array();
  for (const auto& [v, rc] : rec.calibrations()) {
    const auto& c = rc.calibration;
    // Exact parameters (doubles print round-trip exact): what the tests look for in packet captures.
    Json e = Json::array(), f = Json::array();
    for (int i = 0; i < 27; ++i) e.push_back(c.ef.E(i / 9, i % 9));
    for (int i = 0; i < 9; ++i) f.push_back(c.ef.F(i / 3, i % 3));
    cals.push_back(Json{{"version", v},
                        {"method", c.method},
                        {"identifier", rc.identifier},
                        {"kind", toString(c.kind)},
                        {"rank", c.rank},
                        {"parameter_count", c.parameter_count},
                        {"undetermined", c.undetermined.size()},
                        {"pinning", c.pinning},
                        {"residual_rms", num(c.residual_rms)},
                        {"samples_used", c.samples_used},
                        {"solver_status", c.solver_status},
                        {"iterations", c.iterations},
                        {"wall_ms", num(c.wall_ms)},
                        {"e", e},
                        {"f", f}});
  }
  js["calibrations"] = cals;
  if (scenario) {
    const auto vr = rec.verify(*scenario, samples);
    js["verify"] = Json{{"checked", vr.checked},
                        {"unverifiable", vr.unverifiable},
                        {"max_abs_diff_compensated_nT_per_m", num(vr.max_abs_diff_compensated)},
                        {"max_abs_diff_raw_nT_per_m", num(vr.max_abs_diff_raw)}};
    if (!rec.calibrations().empty()) {
      const auto& last = rec.calibrations().rbegin()->second.calibration;
      std::size_t n = 0;
      const auto s = rec.score(*scenario, samples, last.version, n);
      js["score"] = Json{{"version", last.version},
                         {"method", last.method},
                         {"dds", scoreJson(s, n)},
                         {"offline", scoreJson(scoreCalibration(last, *scenario, samples),
                                               scenario->evaluation.score.count)}};
    }
  }
  if (scenario && !scenario->environment.dipoles.empty()) {
    // Localisation figures of the estimates that crossed DDS: position error in % of the
    // true range (array centroid at the window's last sample to the dipole), within 60 m.
    const auto& d = scenario->environment.dipoles.front();
    std::vector<double> pos_err, mom_err;
    for (const auto& e : estimates) {
      if (e.last_sequence >= samples.size()) continue;
      const double range = (samples[e.last_sequence].truth.centroid_world - d.position).norm();
      if (range > 60.0) continue;
      pos_err.push_back(100.0 * (e.position - d.position).norm() / range);
      mom_err.push_back(100.0 * std::abs(e.moment.norm() - d.moment.norm()) / d.moment.norm());
    }
    auto median = [](std::vector<double> v) {
      if (v.empty()) return std::nan("");
      std::sort(v.begin(), v.end());
      return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    };
    js["localisation"] = Json{{"estimates", estimates.size()},
                              {"within_60m", pos_err.size()},
                              {"median_position_error_percent_of_range", num(median(pos_err))},
                              {"median_moment_error_percent", num(median(mom_err))}};
  }
  if (out_file) js["out"] = *out_file;
  // Strings from DDS (identifier, method) need not be UTF-8: replace, never throw.
  std::cout << js.dump(-1, ' ', false, Json::error_handler_t::replace) << std::endl;
  return met ? 0 : 3;
}

}  // namespace magtensor

int main(int argc, char** argv) {
  return magtensor::dds::runProcess("recorder", [&] { return magtensor::run(argc, argv); });
}
