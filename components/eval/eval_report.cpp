#include "eval_report.hpp"

#include <cstdio>

#include "json_writer.hpp"

namespace magtensor {
namespace {

void writeMatrix(JsonWriter& w, const Mat3& m) {
  w.beginArray();
  for (int r = 0; r < 3; ++r) {
    w.beginArray();
    for (int c = 0; c < 3; ++c) w.value(m(r, c));
    w.endArray();
  }
  w.endArray();
}

}  // namespace

void writeJson(const EvalReport& report, std::ostream& out) {
  JsonWriter w(out);
  w.beginObject();
  w.field("scenario", report.scenario_name).field("scenario_file", report.scenario_file);
  w.field("samples", report.samples);
  w.key("methods").beginArray();
  for (const auto& m : report.methods) {
    const Calibration& c = m.calibration;
    w.beginObject();
    w.field("name", m.name).field("ok", m.ok);
    if (!m.ok) {
      w.field("error", m.error).endObject();
      continue;
    }
    w.field("kind", toString(c.kind));
    w.field("rank", c.rank).field("parameter_count", c.parameter_count);
    w.field("undetermined_count", c.undetermined.size());
    if (!c.pinning.empty()) w.field("pinning", c.pinning);
    w.field("rms_before_nT_per_m", m.score.before.total);
    w.field("rms_after_nT_per_m", m.score.after.total);
    w.field("residual_percent", m.score.residual_percent);
    w.field("compensated_eq32_percent", m.score.compensated_eq32_percent);
    w.field("identify_ms", m.identify_ms);
    w.field("scored_samples", m.score.samples).field("samples_used", c.samples_used);
    w.field("solver_status", c.solver_status).field("iterations", c.iterations);
    w.key("rms_before_per_component_nT_per_m");
    writeMatrix(w, m.score.before.per_component);
    w.key("rms_after_per_component_nT_per_m");
    writeMatrix(w, m.score.after.per_component);
    w.endObject();
  }
  w.endArray();
  w.endObject();
  out << '\n';
}

void writeTable(const EvalReport& report, std::ostream& out) {
  out << "scenario " << report.scenario_name << " (" << report.scenario_file << "), "
      << report.samples << " samples\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-24s %5s %14s %14s %10s %10s %12s\n", "method", "rank",
                "rms before", "rms after", "residual", "eq.(32)", "identify");
  out << line;
  std::snprintf(line, sizeof line, "%-24s %5s %14s %14s %10s %10s %12s\n", "", "", "nT/m", "nT/m",
                "%", "%", "ms");
  out << line;
  for (const auto& m : report.methods) {
    if (!m.ok) {
      out << m.name << ": not available: " << m.error << '\n';
      continue;
    }
    std::snprintf(line, sizeof line, "%-24s %2d/%-2d %14.4f %14.4f %10.4f %10.3f %12.2f\n",
                  m.name.c_str(), m.calibration.rank, m.calibration.parameter_count,
                  m.score.before.total, m.score.after.total, m.score.residual_percent,
                  m.score.compensated_eq32_percent, m.identify_ms);
    out << line;
  }
}

}  // namespace magtensor
