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
  EXPECT_TRUE(parseEvalOptions({"--help"}).help);
}

}  // namespace
}  // namespace magtensor
