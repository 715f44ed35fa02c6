// Speed of the localisation estimators (Google Benchmark; speed goals are never timed tests).
// Goal: the process keeps up with the sample rate, i.e. closed form + refinement of a 20-sample
// window well under 100 ms at 10 Hz on one core.
#include <benchmark/benchmark.h>

#include <random>

#include "magtensor/localisation/closed_form.hpp"
#include "magtensor/localisation/refinement.hpp"
#include "test_support.hpp"

namespace magtensor {
namespace {

const Vec3 kEarth(20000, 1000, 45000);
const Dipole kTarget{Vec3::Zero(), Vec3(4e6, 0, 0)};

std::vector<ArrayObservation> window(std::size_t n) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(1);
  std::vector<ArrayObservation> w;
  for (std::size_t k = 0; k < n; ++k) {
    Pose pose;
    pose.position = Vec3(-8.0 + 0.8 * static_cast<double>(k), 30, 20);
    w.push_back(test::observe(g, pose, kTarget, kEarth, 0.05, rng));
  }
  return w;
}

void BM_ClosedForm(benchmark::State& state) {
  const Tetrahedron g = test::rightAngle();
  const auto w = window(1);
  for (auto _ : state) benchmark::DoNotOptimize(closedFormEstimate(w[0], g, kEarth));
}
BENCHMARK(BM_ClosedForm);

void BM_Refinement(benchmark::State& state) {
  const Tetrahedron g = test::rightAngle();
  const auto w = window(static_cast<std::size_t>(state.range(0)));
  const auto cf = closedFormEstimate(w.back(), g, kEarth);
  if (!cf) {
    state.SkipWithError(cf.reason().c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(refineDipole(w, g, cf->dipole, kEarth));
}
BENCHMARK(BM_Refinement)->Arg(5)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace magtensor

BENCHMARK_MAIN();
