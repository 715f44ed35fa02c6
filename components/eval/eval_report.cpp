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

void writeFigures(JsonWriter& w, const LocalisationFigures& f) {
  w.beginObject();
  w.field("samples", f.samples).field("candidates", f.candidates);
  w.field("position_error_median_percent", f.position_error_median_percent);
  w.field("position_error_p90_percent", f.position_error_p90_percent);
  w.field("moment_error_median_percent", f.moment_error_median_percent);
  if (!f.refusals.empty()) w.field("most_frequent_refusal", f.refusals);
  w.endObject();
}

void writeLocalisation(JsonWriter& w, const EvalReport& report) {
  w.key("localisation");
  if (!report.localisation) {
    w.beginObject().field("error", report.localisation_error).endObject();
    return;
  }
  const LocalisationReport& l = *report.localisation;
  w.beginObject();
  w.field("compensation", l.compensation);
  w.key("closed_form");
  writeFigures(w, l.compensated.closed_form);
  w.key("refined");
  writeFigures(w, l.compensated.refined);
  w.key("uncompensated_closed_form");
  writeFigures(w, l.uncompensated.closed_form);
  w.key("uncompensated_refined");
  writeFigures(w, l.uncompensated.refined);
  w.endObject();
}

void tableRow(std::ostream& out, const char* name, const LocalisationFigures& f) {
  char line[200];
  std::snprintf(line, sizeof line, "%-28s %4zu/%-4zu %12.3f %12.3f %12.3f\n", name, f.samples,
                f.candidates, f.position_error_median_percent, f.position_error_p90_percent,
                f.moment_error_median_percent);
  out << line;
}

}  // namespace

std::size_t writeJson(const EvalReport& report, std::ostream& out) {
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
  // Compensation figures must all be finite. In the localisation section NaN means "no
  // estimate" (an empty quantile), so only infinities count there.
  const std::size_t bad = w.nonFinite(), inf_before = w.infinite();
  if (report.localisation || !report.localisation_error.empty()) writeLocalisation(w, report);
  w.endObject();
  out << '\n';
  return bad + (w.infinite() - inf_before);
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
  if (!report.localisation) {
    if (!report.localisation_error.empty())
      out << "\nlocalisation: not available: " << report.localisation_error << '\n';
    return;
  }
  const LocalisationReport& l = *report.localisation;
  out << "\nlocalisation within 60 m of the target (errors in % of range and of |m|)\n";
  std::snprintf(line, sizeof line, "%-28s %9s %12s %12s %12s\n", "estimator", "samples",
                "pos median", "pos p90", "moment med");
  out << line;
  const std::string closed = "closed form (" + l.compensation + ")";
  const std::string refined = "refined (" + l.compensation + ")";
  tableRow(out, closed.c_str(), l.compensated.closed_form);
  tableRow(out, refined.c_str(), l.compensated.refined);
  tableRow(out, "closed form (uncompensated)", l.uncompensated.closed_form);
  tableRow(out, "refined (uncompensated)", l.uncompensated.refined);
}

}  // namespace magtensor
