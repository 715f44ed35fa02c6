// magtensor-localisation's logic (TargetLocaliser, everything but DDS) publishing an estimate
// for every sample (period 0) of the reference pass at 10 Hz and 100 Hz (issue 12). One
// iteration is the whole pass after the manoeuvre and the calibration (set-up not timed).
// core_fraction: CPU time / the pass's duration, i.e. the share of one core real time needs.
#include <benchmark/benchmark.h>

#include "localisation.hpp"
#include "magtensor/scenario/scenario_xml.hpp"
#include "magtensor/scenario/simulator.hpp"

namespace magtensor {
namespace {

struct Stream {
  Scenario scenario;
  Simulator simulator;
  std::vector<SimulatedSample> samples;
  Calibration calibration;
  static Scenario load(double rate) {
    Scenario s = loadScenarioFile(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml");
    s.sample_rate_hz = rate;
    for (auto& seg : s.segments)
      if (seg.name == "pass") seg.samples = static_cast<std::size_t>(std::lround(rate * 25.0)) + 1;
    return s;
  }
  explicit Stream(double rate) : scenario(load(rate)), simulator(scenario), samples(simulator.run()) {
    calibration.method = "exact";
    calibration.kind = CalibrationKind::SensorLevel;
    calibration.version = 1;
    for (int i = 0; i < kSensorCount; ++i)
      calibration.sensors[i] = SensorCorrection::inverseOf(simulator.responses()[i]);
  }
  TensorInput tensor(std::size_t k, const Calibration* cal) const {  // as the compensator publishes
    const RawSample& s = samples[k].sample;
    TensorInput t;
    t.array_id = s.array_id;
    t.sequence = s.sequence;
    t.source_timestamp_ns = s.timestamp_ns;
    t.raw_gradient = simulator.geometry().gradient(s.raw);
    t.compensated_valid = cal != nullptr;
    t.calibrated_field = cal ? calibratedField(*cal, s.raw) : s.raw[0];
    if (cal) {
      t.compensated = compensatedTensor(*cal, simulator.geometry(), s.raw);
      t.calibration_version = cal->version;
    }
    return t;
  }
  NavigationInput navigation(std::size_t k) const {
    const RawSample& s = samples[k].sample;
    return NavigationInput{s.array_id, s.sequence, s.timestamp_ns, s.pose};
  }
};

void BM_ProcessPerSample(benchmark::State& state) {
  const double rate = static_cast<double>(state.range(0));
  const Stream st(rate);
  const std::size_t manoeuvre = st.scenario.segment("manoeuvre").samples;
  LocalisationSettings settings;
  settings.array_id = st.scenario.array_id;
  settings.positions = st.scenario.nominalPositions();
  settings.localiser.refinement.noise_nT = st.scenario.noise_nT;
  settings.publish_period_s = 0.0;  // an estimate for every sample
  std::size_t published = 0, refined = 0, pass = 0;
  for (auto _ : state) {
    state.PauseTiming();
    TargetLocaliser loc(settings);
    for (std::size_t k = 0; k < manoeuvre; ++k) {
      loc.offerNavigation(st.navigation(k));
      loc.offerTensor(st.tensor(k, nullptr));
    }
    loc.offerCalibration(st.calibration, st.scenario.array_id);
    std::vector<TensorInput> tensors;
    for (std::size_t k = manoeuvre; k < st.samples.size(); ++k) tensors.push_back(st.tensor(k, &st.calibration));
    published = refined = 0;
    pass = tensors.size();
    state.ResumeTiming();
    for (std::size_t k = manoeuvre; k < st.samples.size(); ++k) {
      loc.offerNavigation(st.navigation(k));
      const LocalisationStep s = loc.offerTensor(tensors[k - manoeuvre]);
      if (s.publish) {
        ++published;
        refined += s.publish->kind == "refined";
      }
    }
  }
  state.counters["pass_samples"] = static_cast<double>(pass);
  state.counters["published"] = static_cast<double>(published);
  state.counters["refined"] = static_cast<double>(refined);
  state.counters["us_per_sample"] = benchmark::Counter(
      static_cast<double>(pass) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["core_fraction"] = benchmark::Counter(
      static_cast<double>(pass) / rate, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ProcessPerSample)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace magtensor

BENCHMARK_MAIN();
