// magtensor-eval's work on surveys of growing length (issue 12): time must grow linearly.
// BM_EvalSurvey/N runs what `magtensor-eval --scenario deploy/scenarios/survey.xml` runs
// (simulation, every identification method and its score, localisation with sensor-level
// compensation and without, the target list) on the first N samples of the survey's 100 Hz
// line. Counters: samples in the run, CPU microseconds per line sample, targets listed.
#include <benchmark/benchmark.h>

#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

Scenario survey(std::size_t n) {
  Scenario s = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/survey.xml");
  for (auto& seg : s.segments) {
    if (seg.name != "line") continue;
    auto& pass = std::get<StraightPass>(seg.path);
    const Vec3 step = (pass.end - pass.start) / static_cast<double>(seg.samples - 1);
    pass.end = pass.start + step * static_cast<double>(n - 1);  // same spacing, shorter line
    seg.samples = n;
  }
  s.evaluation.score.count = n;
  if (s.evaluation.target_window) s.evaluation.target_window->count = std::min<std::size_t>(50, n);
  return s;
}

void BM_EvalSurvey(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Scenario scenario = survey(n);
  std::size_t samples = 0, targets = 0;
  for (auto _ : state) {
    const auto run = Simulator(scenario).run();
    samples = run.size();
    for (const auto& m : evaluationMethods()) benchmark::DoNotOptimize(evaluateMethod(m, scenario, run));
    const LocalisationReport l = evaluateLocalisationFor("sensor-level", scenario, run);
    targets = l.compensated.targets.size();
  }
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["targets"] = static_cast<double>(targets);
  state.counters["us_per_line_sample"] =
      benchmark::Counter(static_cast<double>(n) * 1e-6, benchmark::Counter::kIsIterationInvariantRate |
                                                            benchmark::Counter::kInvert);
}
BENCHMARK(BM_EvalSurvey)->Arg(250)->Arg(2500)->Arg(25000)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace magtensor

BENCHMARK_MAIN();
