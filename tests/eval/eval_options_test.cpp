#include <gtest/gtest.h>

#include "eval_options.hpp"

namespace magtensor {
namespace {

TEST(EvalOptions, ParsesRepeatedMethodsAndJson) {
  const auto o = parseEvalOptions({"--scenario", "s.xml", "--method", "none", "--method", "truth",
                                   "--json", "--seed", "7"});
  EXPECT_EQ(o.scenario, "s.xml");
  EXPECT_EQ(o.methods, (std::vector<std::string>{"none", "truth"}));
  EXPECT_TRUE(o.json);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_FALSE(o.range_model);
  const auto r = parseEvalOptions({"--scenario", "s.xml", "--range-model", "0.2,0.1,3"});
  EXPECT_TRUE(r.range_model);
  EXPECT_EQ(r.range_induced_relative_sd, 0.2);
  EXPECT_EQ(r.range_position_sd_m, 0.1);
  EXPECT_EQ(r.range_seed, 3u);
}

TEST(EvalOptions, RefusesWithAMessageNamingTheArgument) {
  auto message = [](std::vector<std::string> args) {
    try {
      parseEvalOptions(args);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({"--method", "none"}), "--scenario FILE is required");
  EXPECT_EQ(message({"--scenario"}), "--scenario needs a value");
  EXPECT_EQ(message({"--scenario", "s.xml", "--bogus"}), "unknown argument '--bogus'");
  EXPECT_EQ(message({"--scenario", "s.xml", "--seed", "x1"}),
            "--seed: 'x1' is not a non-negative integer");
  EXPECT_EQ(message({"--scenario", "s.xml", "--seed", "-1"}),
            "--seed: '-1' is not a non-negative integer");
  for (const char* bad : {"0.2,0.1", "0.2,0.1,1,4", "-0.2,0.1,1", "0.2,x,1", "0.2,0.1,-1", "0.2,0.1,"})
    EXPECT_EQ(message({"--scenario", "s.xml", "--range-model", bad}),
              "--range-model: '" + std::string(bad) +
                  "' is not CHI_SD,POS_SD_M,SEED (two non-negative numbers and a seed)");
  EXPECT_TRUE(parseEvalOptions({"--help"}).help);
}

}  // namespace
}  // namespace magtensor
