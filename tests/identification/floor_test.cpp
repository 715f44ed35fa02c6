// Issue 13 (METHOD §10, "Cramér–Rao floor"): the predicted floors against Monte Carlo. One
// noise-free run of a scenario; R copies with seeded white noise (σ of the scenario) on the raw
// readings, each identified by the method; the empirical spread of the parameters and of the
// compensated scored tensors (against the noise-free identification on the noise-free data)
// must match what cramerRaoFloor / tollesLawsonFloor predict. Seeded, not timed.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <random>

#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/evaluation/tolles_lawson.hpp"
#include "magtensor/identification/linear_problem.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

constexpr int kRuns = 300;
// With 300 runs a standard deviation is estimated to ±4 % (1/√(2R)); the largest of up to 84
// such deviations stays within ~3 of those. The RMS figures average over every scored sample
// and run, so they are tighter.
constexpr double kParameterTolerance = 0.2;
constexpr double kResidualTolerance = 0.06;

Scenario load(const char* name) { return loadScenarioFile(std::string(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/") + name); }

std::vector<SimulatedSample> noiseFree(const Scenario& s) {
  Scenario clean = s;
  clean.noise_nT = 0.0;
  return Simulator(clean).run();
}

std::vector<SimulatedSample> withNoise(const std::vector<SimulatedSample>& clean, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, sigma);
  std::vector<SimulatedSample> out = clean;
  for (auto& x : out)
    for (auto& v : x.sample.raw)
      for (int c = 0; c < 3; ++c) v[c] += normal(rng);
  return out;
}

// One identification: its parameters in the floor's layout and the compensated tensors of the
// scored samples for the given raw samples.
struct Identified {
  Eigen::VectorXd parameters;
  std::function<std::vector<Mat3>(const std::vector<SimulatedSample>&)> compensate;
};
using Method = std::function<Identified(const Scenario&, const std::vector<SimulatedSample>&)>;

struct Agreement {
  double worst_parameter_ratio = 1.0;  // empirical / predicted std, farthest from 1
  double calibration_ratio = 0.0;      // empirical / predicted calibration term
  double floor_ratio = 0.0;            // empirical / predicted floor
};

Agreement monteCarlo(const Scenario& s, const CramerRaoFloor& predicted, const Method& method, std::uint64_t seed) {
  const auto clean = noiseFree(s);
  const Identified reference = method(s, clean);
  const std::vector<Mat3> g0 = reference.compensate(clean);
  const auto n = reference.parameters.size();
  EXPECT_EQ(static_cast<std::size_t>(n), predicted.parameter_std.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(n), sum2 = Eigen::VectorXd::Zero(n);
  double cal2 = 0.0, total2 = 0.0;
  std::size_t count = 0;
  std::mt19937_64 rng(seed);
  for (int r = 0; r < kRuns; ++r) {
    const auto noisy = withNoise(clean, s.noise_nT, rng);
    const Identified run = method(s, noisy);
    const Eigen::VectorXd d = run.parameters - reference.parameters;
    sum += d;
    sum2 += d.cwiseAbs2();
    const std::vector<Mat3> g_clean = run.compensate(clean), g_noisy = run.compensate(noisy);
    for (std::size_t k = 0; k < g0.size(); ++k) {
      cal2 += (g_clean[k] - g0[k]).squaredNorm();
      total2 += (g_noisy[k] - g0[k]).squaredNorm();
    }
    count += g0.size();
  }
  Agreement a;
  double max_std = 0.0;
  for (double v : predicted.parameter_std) max_std = std::max(max_std, v);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double p = predicted.parameter_std[static_cast<std::size_t>(k)];
    if (p < 1e-6 * max_std) continue;  // a combination the method pins: no spread predicted
    const double mean = sum[k] / kRuns;
    const double e = std::sqrt(std::max(sum2[k] / kRuns - mean * mean, 0.0) * kRuns / (kRuns - 1));
    if (std::abs(e / p - 1.0) > std::abs(a.worst_parameter_ratio - 1.0)) a.worst_parameter_ratio = e / p;
  }
  a.calibration_ratio = std::sqrt(cal2 / static_cast<double>(count)) / predicted.calibration_nT_per_m;
  a.floor_ratio = std::sqrt(total2 / static_cast<double>(count)) / predicted.floor_nT_per_m;
  std::printf("%s: worst parameter std ratio %.3f, calibration term %.4f nT/m predicted (x%.3f measured), "
              "floor %.4f nT/m predicted (x%.3f measured), %d runs\n",
              predicted.model.substr(0, 40).c_str(), a.worst_parameter_ratio, predicted.calibration_nT_per_m,
              a.calibration_ratio, predicted.floor_nT_per_m, a.floor_ratio, kRuns);
  return a;
}

void expectAgreement(const Agreement& a) {
  EXPECT_NEAR(a.worst_parameter_ratio, 1.0, kParameterTolerance);
  EXPECT_NEAR(a.calibration_ratio, 1.0, kResidualTolerance);
  EXPECT_NEAR(a.floor_ratio, 1.0, kResidualTolerance);
}

// Scored tensors of a Calibration (no eddy terms: stateless).
std::vector<Mat3> compensateScored(const Calibration& cal, const Scenario& s, const std::vector<SimulatedSample>& samples) {
  const Tetrahedron geo(s.nominalPositions());
  std::vector<Mat3> out;
  for (const auto& x : selectRange(s, samples, s.evaluation.score)) out.push_back(compensatedTensor(cal, geo, x.sample.raw));
  return out;
}

Method calibrationMethod(const std::string& name, std::function<Eigen::VectorXd(const Calibration&)> layout) {
  return [name, layout](const Scenario& s, const std::vector<SimulatedSample>& samples) {
    const Calibration cal = identify(name, identificationInput(s, samples));
    return Identified{layout(cal), [cal, s](const std::vector<SimulatedSample>& x) { return compensateScored(cal, s, x); }};
  };
}

Eigen::VectorXd efLayout(const Calibration& cal) { return cal.ef.toVector(); }

// The tensor-level methods' rows are linear (§5, §6): uniform-field (all 36 observable) and the
// paper's constraints (12 of 36 on the reference pass: the pseudo-inverse on the observable part).
TEST(FloorMonteCarlo, UniformFieldMatchesItsCramerRaoBound) {
  const Scenario s = load("paper.xml");
  const auto run = Simulator(s).run();
  const MethodEvaluation e = evaluateMethod("uniform-field", s, run);
  ASSERT_TRUE(e.ok && e.floor) << e.error;
  EXPECT_EQ(e.floor->observable, 36);
  expectAgreement(monteCarlo(s, *e.floor, calibrationMethod("uniform-field", efLayout), 13001));
}

// The paper's constraints observe 12 of 36 combinations on the reference pass (§5): the floor is
// the information on that subspace (pseudo-inverse). Checked against the method's own rank
// analysis and minimum-norm solution without bounds (what identify() returns when none binds).
// With the shipped bounds the estimate sits on some of them and which ones changes with the
// noise: the active-set-fixed floor then describes it only locally (next test, printed).
TEST(FloorMonteCarlo, SeedConstraintsMatchOnTheObservableSubspace) {
  const Scenario s = load("paper.xml");
  const auto run = Simulator(s).run();
  const auto floor = cramerRaoFloor("seed-constraints", Calibration{}, s, run);  // no active bounds
  ASSERT_TRUE(floor);
  EXPECT_EQ(floor->observable, 12);
  const Method unbounded = [](const Scenario& sc, const std::vector<SimulatedSample>& samples) {
    const IdentificationInput in = identificationInput(sc, samples);
    Calibration cal;
    cal.kind = CalibrationKind::Linearised;
    cal.ef = EfParameters::fromVector(analyseRank(seedConstraintRows(in.geometry, in.target_window)).minimumNorm());
    return Identified{cal.ef.toVector(), [cal, sc](const std::vector<SimulatedSample>& x) { return compensateScored(cal, sc, x); }};
  };
  expectAgreement(monteCarlo(s, *floor, unbounded, 13002));
}

TEST(FloorMonteCarlo, SeedConstraintsWithTheShippedBoundsPrinted) {
  for (const char* name : {"paper.xml", "equilateral.xml"}) {
    const Scenario s = load(name);
    const auto run = Simulator(s).run();
    const MethodEvaluation e = evaluateMethod("seed-constraints", s, run);
    ASSERT_TRUE(e.ok && e.floor) << e.error;
    std::printf("%s: %s; %s\n", name, e.calibration.solver_status.c_str(), e.floor->model.c_str());
    const Agreement a = monteCarlo(s, *e.floor, calibrationMethod("seed-constraints", efLayout), 13006);
    EXPECT_GT(a.calibration_ratio, 0.0);  // printed above; the bounded estimator is not linear
  }
}

TEST(FloorMonteCarlo, UniformFieldOnTheVehicleWithActiveBounds) {
  const Scenario s = load("vehicle.xml");
  const auto run = Simulator(s).run();
  const MethodEvaluation e = evaluateMethod("uniform-field", s, run);
  ASSERT_TRUE(e.ok && e.floor) << e.error;
  std::printf("%s\n", e.floor->model.c_str());
  expectAgreement(monteCarlo(s, *e.floor, calibrationMethod("uniform-field", efLayout), 13005));
}

// ga estimates the seed-constraints model: its floor is that model's, and says so.
TEST(FloorMonteCarlo, GaStatesItUsesTheSeedConstraintsFloor) {
  const Scenario s = load("paper.xml");
  const auto run = Simulator(s).run();
  const auto ga = cramerRaoFloor("ga", Calibration{}, s, run);
  const auto seed = cramerRaoFloor("seed-constraints", Calibration{}, s, run);
  ASSERT_TRUE(ga && seed);
  EXPECT_EQ(ga->floor_nT_per_m, seed->floor_nT_per_m);
  EXPECT_NE(ga->model.find("seed-constraints"), std::string::npos) << ga->model;
}

TEST(FloorMonteCarlo, ReferenceMagnetometerMatchesItsLeastSquaresCovariance) {
  const Scenario s = load("paper.xml");
  const auto run = Simulator(s).run();
  const MethodEvaluation e = evaluateMethod("reference-magnetometer", s, run);
  ASSERT_TRUE(e.ok && e.floor) << e.error;
  auto layout = [](const Calibration& cal) {
    Eigen::VectorXd p(36);
    for (int i = 1; i < kSensorCount; ++i) {
      const Mat3& P = cal.sensors[i].M;
      const Vec3 q = -P * cal.sensors[i].offset;
      for (int r = 0; r < 3; ++r) p.segment<4>(12 * (i - 1) + 4 * r) << P.row(r).transpose(), q[r];
    }
    return p;
  };
  expectAgreement(monteCarlo(s, *e.floor, calibrationMethod("reference-magnetometer", layout), 13003));
}

// §10 Tolles–Lawson: the closed-form covariance of its ridge least squares, on the vehicle.
TEST(FloorMonteCarlo, TollesLawsonMatchesItsClosedFormCovariance) {
  const Scenario s = load("vehicle.xml");
  const auto run = Simulator(s).run();
  const MethodEvaluation e = evaluateMethod("tolles-lawson", s, run);
  ASSERT_TRUE(e.ok && e.floor) << e.error;
  const Method tl = [](const Scenario& sc, const std::vector<SimulatedSample>& samples) {
    const TollesLawsonFit fit = fitTollesLawson(identificationInput(sc, samples));
    Eigen::VectorXd p(kSensorCount * 21);
    for (int i = 0; i < kSensorCount; ++i)
      for (int r = 0; r < 3; ++r) p.segment<7>(21 * i + 7 * r) = fit.coefficients[i].col(r);
    auto compensate = [fit, sc](const std::vector<SimulatedSample>& x) {
      const SampleRange& score = sc.evaluation.score;
      std::vector<SensorVectors> raw;
      for (const auto& y : selectRange(sc, x, {score.segment, 0, score.first + score.count})) raw.push_back(y.sample.raw);
      std::vector<Mat3> g = compensateTollesLawson(fit, Tetrahedron(sc.nominalPositions()), raw);
      return std::vector<Mat3>(g.begin() + static_cast<std::ptrdiff_t>(score.first), g.end());
    };
    return Identified{p, compensate};
  };
  expectAgreement(monteCarlo(s, *e.floor, tl, 13004));
}

}  // namespace
}  // namespace magtensor
