// The accuracy table of issue 3 on the reference scenario (METHOD §8) and on the equilateral
// scenario: thresholds asserted where the issue sets them, the other rows printed.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "magtensor/evaluation/evaluation.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

struct Threshold {
  double max_residual_percent;
  double min_eq32_percent;
};
// Issue 3, "Accuracy to reach".
const std::map<std::string, Threshold> kThresholds = {
    {"uniform-field", {0.7, 98.5}}, {"joint", {0.7, 98.5}}, {"sensor-level", {0.35, 99.8}}};

std::map<std::string, MethodEvaluation> evaluateAll(const std::string& file) {
  const Scenario s = loadScenarioFile(file);
  const std::vector<SimulatedSample> samples = Simulator(s).run();
  std::map<std::string, MethodEvaluation> out;
  std::printf("\n%s\n%-24s %6s %12s %12s %10s %10s\n", file.c_str(), "method", "rank", "rms before",
              "rms after", "residual%", "eq32%");
  // The six methods of issue 3; the §10 eddy method needs a continuous manoeuvre, which these
  // scenarios do not fly (its refusal is tested in vehicle_test.cpp).
  for (const std::string m : {"seed-constraints", "uniform-field", "joint", "sensor-level",
                              "reference-magnetometer", "ga"}) {
    MethodEvaluation e = evaluateMethod(m, s, samples);
    std::printf("%-24s %3d/%-2d %12.4f %12.4f %10.4f %10.3f\n", m.c_str(), e.calibration.rank,
                e.calibration.parameter_count, e.score.before.total, e.score.after.total,
                e.score.residual_percent, e.score.compensated_eq32_percent);
    out.emplace(m, std::move(e));
  }
  return out;
}

void checkTable(const std::map<std::string, MethodEvaluation>& table) {
  for (const auto& [name, e] : table) {
    ASSERT_TRUE(e.ok) << name << ": " << e.error;
    EXPECT_EQ(e.score.samples, 200u) << name;
    EXPECT_LE(e.calibration.rank, e.calibration.parameter_count) << name;
    const auto t = kThresholds.find(name);
    if (t == kThresholds.end()) continue;
    EXPECT_LE(e.score.residual_percent, t->second.max_residual_percent) << name;
    EXPECT_GE(e.score.compensated_eq32_percent, t->second.min_eq32_percent) << name;
  }
  for (const char* m : {"seed-constraints", "ga"}) EXPECT_LE(table.at(m).calibration.rank, 16) << m;
  for (const char* m : {"uniform-field", "joint"}) EXPECT_EQ(table.at(m).calibration.rank, 36) << m;
}

TEST(ReferenceAccuracy, PaperScenario) {
  const auto table = evaluateAll(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/paper.xml");
  checkTable(table);
  // §5: B'_1 varies in a plane along the reference pass, so only 12 combinations are determined.
  EXPECT_EQ(table.at("seed-constraints").calibration.rank, 12);
  EXPECT_EQ(table.at("seed-constraints").calibration.undetermined.size(), 24u);
}

TEST(ReferenceAccuracy, EquilateralScenario) {
  checkTable(evaluateAll(MAGTENSOR_SOURCE_DIR "/deploy/scenarios/equilateral.xml"));
}

}  // namespace
}  // namespace magtensor
