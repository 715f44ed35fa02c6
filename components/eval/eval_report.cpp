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

void writeVector(JsonWriter& w, const Vec3& v) {
  w.beginArray();
  for (int i = 0; i < 3; ++i) w.value(v[i]);
  w.endArray();
}

// Issue 12: the target list and the per-target figures (compensated data).
void writeTargets(JsonWriter& w, const LocalisationEvaluation& ev) {
  w.key("targets").beginArray();
  for (const auto& t : ev.targets) {
    w.beginObject();
    w.field("id", static_cast<long long>(t.id));
    w.key("position_m");
    writeVector(w, t.dipole.position);
    w.key("moment_A_m2");
    writeVector(w, t.dipole.moment);
    w.key("position_sigma_m");
    writeVector(w, t.position_sigma_m);
    w.field("closest_range_m", t.closest_range_m);
    w.field("first_sample", static_cast<long long>(t.first_index));
    w.field("last_sample", static_cast<long long>(t.last_index));
    w.field("samples", t.samples).field("fit_samples", t.fit_samples);
    w.field("residual_rms_nT", t.residual_rms_nT).field("signal_rms_nT", t.signal_rms_nT);
    w.field("confident", t.confident()).field("overlapping", t.overlapping);
    w.field("quality", t.quality);
    w.endObject();
  }
  w.endArray();
  w.key("true_targets").beginArray();
  for (const auto& f : ev.true_targets) {
    w.beginObject();
    w.key("position_m");
    writeVector(w, f.truth.position);
    w.key("moment_A_m2");
    writeVector(w, f.truth.moment);
    w.field("closest_range_m", f.closest_range_m);
    w.key("refined");
    writeFigures(w, f.refined);
    w.field("found", f.found).field("nearest_entry", static_cast<long long>(f.entry));
    w.field("nearest_entry_error_percent", f.entry_error_percent);
    w.field("nearest_entry_overlapping", f.entry_overlapping);
    w.endObject();
  }
  w.endArray();
  w.field("confident_wrong_targets", ev.confident_wrong);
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
  if (l.range_model)  // §10 re-radiation correction (absent otherwise: the JSON is unchanged)
    w.key("range_model")
        .beginObject()
        .field("induced_relative_sd", l.range_model->induced_relative_sd)
        .field("position_sd_m", l.range_model->position_sd_m)
        .endObject();
  w.key("closed_form");
  writeFigures(w, l.compensated.closed_form);
  w.key("refined");
  writeFigures(w, l.compensated.refined);
  w.key("uncompensated_closed_form");
  writeFigures(w, l.uncompensated.closed_form);
  w.key("uncompensated_refined");
  writeFigures(w, l.uncompensated.refined);
  writeTargets(w, l.compensated);
  w.endObject();
}

void tableRow(std::ostream& out, const char* name, const LocalisationFigures& f) {
  char line[200];
  std::snprintf(line, sizeof line, "%-28s %4zu/%-4zu %12.3f %12.3f %12.3f\n", name, f.samples,
                f.candidates, f.position_error_median_percent, f.position_error_p90_percent,
                f.moment_error_median_percent);
  out << line;
}

void writeTargetTable(const LocalisationReport& l, std::ostream& out) {
  const LocalisationEvaluation& ev = l.compensated;
  char line[512];
  std::size_t confident = 0;
  for (const auto& t : ev.targets) confident += t.confident();
  out << "\ntarget list (" << l.compensation << "): " << ev.targets.size() << " entries, "
      << confident << " confident, " << ev.confident_wrong << " confident but wrong\n";
  std::snprintf(line, sizeof line, "%-3s %13s %26s %9s %8s %10s  %s\n", "id", "samples",
                "position (m)", "|m| A*m^2", "range m", "resid nT", "quality");
  out << line;
  for (const auto& t : ev.targets) {
    std::snprintf(line, sizeof line, "%-3u %6llu-%-6llu %8.2f %8.2f %8.2f %9.3g %8.1f %10.3f  %s\n",
                  t.id, static_cast<unsigned long long>(t.first_index),
                  static_cast<unsigned long long>(t.last_index), t.dipole.position.x(),
                  t.dipole.position.y(), t.dipole.position.z(), t.dipole.moment.norm(),
                  t.closest_range_m, t.residual_rms_nT, t.quality.c_str());
    out << line;
  }
  out << "\ntrue targets (per-sample refined estimates within 60 m; list entry nearest each)\n";
  std::snprintf(line, sizeof line, "%-26s %9s %8s %9s %12s %6s %10s  %s\n", "position (m)",
                "|m| A*m^2", "range m", "samples", "pos median", "entry", "entry err", "found");
  out << line;
  for (const auto& f : ev.true_targets) {
    std::snprintf(line, sizeof line, "%8.2f %8.2f %8.2f %9.3g %8.1f %4zu/%-4zu %12.3f %6u %10.4f  %s\n",
                  f.truth.position.x(), f.truth.position.y(), f.truth.position.z(),
                  f.truth.moment.norm(), f.closest_range_m, f.refined.samples, f.refined.candidates,
                  f.refined.position_error_median_percent, f.entry, f.entry_error_percent,
                  f.found ? "yes" : (f.entry_overlapping ? "no (flagged overlapping)" : "no"));
    out << line;
  }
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
    if (m.floor) {  // §10 Cramér–Rao floor
      w.field("floor_nT_per_m", m.floor->floor_nT_per_m);
      w.field("floor_noise_nT_per_m", m.floor->noise_nT_per_m);
      w.field("floor_calibration_nT_per_m", m.floor->calibration_nT_per_m);
      w.field("floor_model", m.floor->model);
      w.key("parameter_std").beginArray();
      for (double v : m.floor->parameter_std) w.value(v);
      w.endArray();
      w.field("floor_observable", static_cast<long long>(m.floor->observable));
    }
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
  std::snprintf(line, sizeof line, "%-24s %5s %14s %14s %10s %10s %12s %10s\n", "method", "rank",
                "rms before", "rms after", "residual", "eq.(32)", "identify", "floor");
  out << line;
  std::snprintf(line, sizeof line, "%-24s %5s %14s %14s %10s %10s %12s %10s\n", "", "", "nT/m", "nT/m",
                "%", "%", "ms", "nT/m");
  out << line;
  for (const auto& m : report.methods) {
    if (!m.ok) {
      out << m.name << ": not available: " << m.error << '\n';
      continue;
    }
    char floor[32] = "-";
    if (m.floor) std::snprintf(floor, sizeof floor, "%.4f", m.floor->floor_nT_per_m);
    std::snprintf(line, sizeof line, "%-24s %2d/%-2d %14.4f %14.4f %10.4f %10.3f %12.2f %10s\n",
                  m.name.c_str(), m.calibration.rank, m.calibration.parameter_count,
                  m.score.before.total, m.score.after.total, m.score.residual_percent,
                  m.score.compensated_eq32_percent, m.identify_ms, floor);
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
  writeTargetTable(l, out);
}

}  // namespace magtensor
