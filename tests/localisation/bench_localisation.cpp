// Speed of the localisation estimators (Google Benchmark; speed goals are never timed tests).
// Goal (issue 12): ≤ 1 ms per refined estimate at 10 Hz and 100 Hz, and a per-sample estimate
// at 100 Hz in real time on one core (≤ 10 ms CPU per sample, all included).
//
//   BM_Refinement/<solver>/<rate Hz>/<samples>/<cm>: one refinement of a window of <samples>
//     samples <cm> apart along the reference pass, cold start from the closed form. 10 Hz:
//     20 samples 80 cm apart (16 m, the issue-5 and the new window alike); 100 Hz: 20 samples
//     8 cm apart is the issue-5 window (1.5 m of track), 64 samples 25 cm apart the new one
//     (16 m thinned to max_window_samples), 200 samples 8 cm apart the same 16 m unthinned.
//   BM_LocaliserPerSample/<solver>/<rate Hz>: Localiser::process on every sample of the pass
//     within 60 m of the target (closed form, window upkeep, warm-started refinement).
// Counters: iterations and residual evaluations per solve, converged fraction.
#include <benchmark/benchmark.h>

#include <random>

#include "magtensor/localisation/closed_form.hpp"
#include "magtensor/localisation/localiser.hpp"
#include "magtensor/localisation/refinement.hpp"
#include "test_support.hpp"

namespace magtensor {
namespace {

const Vec3 kEarth(20000, 1000, 45000);
const Dipole kTarget{Vec3::Zero(), Vec3(4e6, 0, 0)};

// Samples at `spacing` m along the reference pass, the newest at x = x_end.
std::vector<ArrayObservation> track(std::size_t n, double spacing, double x_end, std::uint64_t seed = 1) {
  const Tetrahedron g = test::rightAngle();
  std::mt19937_64 rng(seed);
  std::vector<ArrayObservation> w;
  for (std::size_t k = 0; k < n; ++k) {
    Pose pose;
    pose.position = Vec3(x_end - spacing * static_cast<double>(n - 1 - k), 30, 20);
    w.push_back(test::observe(g, pose, kTarget, kEarth, 0.05, rng));
  }
  return w;
}

const RefinementSolver kSolvers[] = {RefinementSolver::Ceres, RefinementSolver::EigenLevenbergMarquardt,
                                     RefinementSolver::Ipopt, RefinementSolver::IpoptPersistent};

void BM_ClosedForm(benchmark::State& state) {
  const Tetrahedron g = test::rightAngle();
  const auto w = track(1, 0.8, 0.0);
  for (auto _ : state) benchmark::DoNotOptimize(closedFormEstimate(w[0], g, kEarth));
}
BENCHMARK(BM_ClosedForm);

void BM_Refinement(benchmark::State& state) {
  const auto solver = kSolvers[state.range(0)];
  const double rate = static_cast<double>(state.range(1));
  const auto n = static_cast<std::size_t>(state.range(2));
  const double spacing = 0.01 * static_cast<double>(state.range(3));
  state.SetLabel(toString(solver));
  const Tetrahedron g = test::rightAngle();
  (void)rate;  // in the name only: the spacing says where the samples are
  // Newest sample 8 m before closest approach, as in the middle of the pass.
  const auto w = track(n, spacing, -8.0);
  const auto cf = closedFormEstimate(w.back(), g, kEarth);
  if (!cf) {
    state.SkipWithError(cf.reason().c_str());
    return;
  }
  RefinementOptions opt;
  opt.solver = solver;
  DipoleRefiner refiner(opt);
  double iterations = 0, evaluations = 0, converged = 0, solves = 0;
  for (auto _ : state) {
    const auto r = refiner.refine(w, g, cf->dipole, kEarth);
    benchmark::DoNotOptimize(r);
    iterations += r->iterations;
    evaluations += r->evaluations;
    converged += r->quality.converged;
    ++solves;
  }
  state.counters["iterations"] = iterations / solves;
  state.counters["evaluations"] = evaluations / solves;
  state.counters["converged"] = converged / solves;
}
BENCHMARK(BM_Refinement)
    ->ArgNames({"solver", "Hz", "samples", "cm"})
    ->Args({0, 10, 20, 80})->Args({1, 10, 20, 80})->Args({2, 10, 20, 80})->Args({3, 10, 20, 80})
    ->Args({0, 100, 20, 8})->Args({1, 100, 20, 8})->Args({2, 100, 20, 8})
    ->Args({0, 100, 64, 25})->Args({1, 100, 64, 25})->Args({2, 100, 64, 25})->Args({3, 100, 64, 25})
    ->Args({0, 100, 200, 8})->Args({1, 100, 200, 8})
    ->Unit(benchmark::kMillisecond);

void BM_LocaliserPerSample(benchmark::State& state) {
  const auto solver = kSolvers[state.range(0)];
  const double rate = static_cast<double>(state.range(1));
  state.SetLabel(toString(solver));
  const Tetrahedron g = test::rightAngle();
  // The pass within ±48 m of closest approach (range ≤ 60 m), at the rate's spacing.
  const double spacing = 8.0 / rate;
  const auto n = static_cast<std::size_t>(96.0 / spacing) + 1;
  const auto pass = track(n, spacing, 48.0, 7);
  LocaliserOptions opt;
  opt.refinement.solver = solver;
  opt.refinement.noise_nT = 0.05;
  BackgroundEstimate bg;
  bg.field_world = kEarth;
  double iterations = 0, converged = 0, solves = 0;
  std::size_t k = 0;
  Localiser loc(g, opt);
  loc.setBackground(bg);
  for (auto _ : state) {
    if (k == pass.size()) {
      k = 0;
      loc.resetWindow();
    }
    const auto out = loc.process(pass[k++]);
    if (out.refined) {
      iterations += out.refined->iterations;
      converged += out.refined->quality.converged;
      ++solves;
    }
  }
  state.counters["iterations"] = solves > 0 ? iterations / solves : 0.0;
  state.counters["converged"] = solves > 0 ? converged / solves : 0.0;
  // Fraction of one core used at this rate in real time.
  state.counters["core_fraction"] = benchmark::Counter(1.0 / rate, benchmark::Counter::kIsIterationInvariantRate |
                                                                  benchmark::Counter::kInvert);
}
BENCHMARK(BM_LocaliserPerSample)
    ->ArgNames({"solver", "Hz"})
    ->Args({0, 10})->Args({0, 100})->Args({1, 100})->Args({3, 100})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace magtensor

BENCHMARK_MAIN();
