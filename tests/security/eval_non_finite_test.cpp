// magtensor-eval's rule (issue 10): a non-finite figure is counted as the report is written,
// and main() exits non-zero when the count is not 0.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "eval_report.hpp"
#include "json_writer.hpp"

namespace magtensor {
namespace {

TEST(EvalNonFinite, EveryNonFiniteFigureIsCounted) {
  std::ostringstream out;
  JsonWriter w(out);
  w.beginObject().field("a", 1.5).field("b", std::nan("")).field("c", INFINITY).field("d", -INFINITY).endObject();
  EXPECT_EQ(w.nonFinite(), 3u);
  EXPECT_EQ(out.str().find("nan"), std::string::npos);
}

TEST(EvalNonFinite, AReportWithAnInfiniteScoreIsNotClean) {
  EvalReport r;
  r.scenario_name = "x";
  r.methods.emplace_back();
  r.methods.back().name = "m";
  r.methods.back().ok = true;
  std::ostringstream clean;
  EXPECT_EQ(writeJson(r, clean), 0u);
  r.methods.back().score.residual_percent = INFINITY;
  std::ostringstream bad;
  EXPECT_GE(writeJson(r, bad), 1u);
}

}  // namespace
}  // namespace magtensor
