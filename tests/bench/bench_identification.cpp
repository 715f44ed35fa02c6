// Identification on the reference data (paper.xml: 400 manoeuvre + 50 target-window samples).
// Goal (issue 3): joint under 50 ms on one core. The GA benchmark prints its time relative to
// Ipopt on the same Ψ (seed-constraints) and the accuracy of both.
#include <benchmark/benchmark.h>

#include <chrono>

#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/identification/linear_problem.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace {
using namespace magtensor;

struct Reference {
  Scenario scenario = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml");
  std::vector<SimulatedSample> samples = Simulator(scenario).run();
  IdentificationInput input = identificationInput(scenario, samples);
};
const Reference& reference() {
  static const Reference r;
  return r;
}

void addAccuracy(benchmark::State& state, const Calibration& cal) {
  const CompensationScore score = scoreCalibration(cal, reference().scenario, reference().samples);
  state.counters["rank"] = cal.rank;
  state.counters["residual_pct"] = score.residual_percent;
  state.counters["eq32_pct"] = score.compensated_eq32_percent;
  state.counters["iterations"] = cal.iterations;
}

void BM_Identify(benchmark::State& state, const std::string& method) {
  const IdentificationInput& in = reference().input;
  Calibration cal;
  for (auto _ : state) {
    cal = identify(method, in);
    benchmark::DoNotOptimize(cal);
  }
  addAccuracy(state, cal);
  state.counters["samples"] = static_cast<double>(cal.samples_used);
}

double meanMs(const std::string& method, int runs) {
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < runs; ++i) benchmark::DoNotOptimize(identify(method, reference().input));
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / runs;
}

void BM_GaAgainstIpopt(benchmark::State& state) {
  const IdentificationInput& in = reference().input;
  Calibration cal;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    cal = identify("ga", in);
    benchmark::DoNotOptimize(cal);
  }
  const double ga_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      static_cast<double>(state.iterations());
  const double ipopt_ms = meanMs("seed-constraints", 20);
  addAccuracy(state, cal);
  const Calibration ipopt = identify("seed-constraints", in);
  const LinearProblem rows = seedConstraintRows(in.geometry, in.target_window);
  state.counters["ga_over_ipopt_time"] = ga_ms / ipopt_ms;
  state.counters["ipopt_ms"] = ipopt_ms;
  state.counters["psi_rms_ga"] = rows.residualRms(cal.ef.toVector());
  state.counters["psi_rms_ipopt"] = rows.residualRms(ipopt.ef.toVector());
  state.counters["ipopt_residual_pct"] =
      scoreCalibration(ipopt, reference().scenario, reference().samples).residual_percent;
}

// Parts of joint, to see where its time goes.
void BM_JointRowsAndRank(benchmark::State& state) {
  const IdentificationInput& in = reference().input;
  for (auto _ : state) {
    LinearProblem p = uniformFieldRows(in.geometry, in.manoeuvre);
    p.append(seedConstraintRows(in.geometry, in.target_window));
    benchmark::DoNotOptimize(analyseRank(p));
  }
}

// Issue 13 (METHOD §10): the eddy method on the vehicle scenario's 10-minute manoeuvre (6000
// samples at 10 Hz). Goal: under 1 s.
struct Vehicle {
  Scenario scenario = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/vehicle.xml");
  std::vector<SimulatedSample> samples = Simulator(scenario).run();
  IdentificationInput input = identificationInput(scenario, samples);
};
const Vehicle& vehicle() {
  static const Vehicle v;
  return v;
}

void BM_EddyTenMinuteManoeuvre(benchmark::State& state) {
  const IdentificationInput& in = vehicle().input;
  Calibration cal;
  for (auto _ : state) {
    cal = identify("sensor-level-eddy", in);
    benchmark::DoNotOptimize(cal);
  }
  state.counters["manoeuvre_s"] = static_cast<double>(in.manoeuvre.size()) * in.sample_period_s;
  state.counters["samples"] = static_cast<double>(cal.samples_used);
  state.counters["rank"] = cal.rank;
  state.counters["rms_after_nT_per_m"] =
      scoreCalibration(cal, vehicle().scenario, vehicle().samples).after.total;
}

}  // namespace

BENCHMARK(BM_EddyTenMinuteManoeuvre)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Identify, seed_constraints, std::string("seed-constraints"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Identify, uniform_field, std::string("uniform-field"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Identify, joint, std::string("joint"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Identify, sensor_level, std::string("sensor-level"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Identify, reference_magnetometer, std::string("reference-magnetometer"))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GaAgainstIpopt)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_JointRowsAndRank)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
