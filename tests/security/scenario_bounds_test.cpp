// Scenario physical bounds (issue 10): the accepted-but-absurd scenarios that printed inf/nan
// (or ended in a bare std::bad_alloc) are refused with file:line and element.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

std::string paper() {
  std::ifstream f(std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/paper.xml");
  return std::string(std::istreambuf_iterator<char>(f), {});
}

int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return at == std::string::npos ? -1 : 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

struct Case {
  const char* name;
  const char* from;
  const char* to;
  const char* says;
};

TEST(ScenarioBounds, AbsurdValuesAreRefusedWithFileAndLine) {
  const std::string base = paper();
  ASSERT_NO_THROW(parseScenarioXml(base, "paper.xml"));
  const Case cases[] = {
      {"earth field", "20000 1000 45000</earth_field>", "1e300 1000 45000</earth_field>", "physical bound"},
      {"moment", "4e6 0 0</moment>", "1e300 0 0</moment>", "physical bound"},
      {"noise", ">0.05</noise>", ">1e200</noise>", "physical bound"},
      {"path through the dipole", "<start unit=\"m\">-100 30 20</start>", "<start unit=\"m\">-100 -30 -20</start>",
       "of dipole[1]"},
      {"far waypoint", "<end unit=\"m\">100 30 20</end>", "<end unit=\"m\">1e300 30 20</end>", "physical bound"},
      {"sample count", "samples=\"250\"", "samples=\"100000000\"", "exceed the bound"},
  };
  for (const auto& c : cases) {
    std::string text = base;
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.name;
    text.replace(at, std::string(c.from).size(), c.to);
    const int line = lineOf(text, c.to);
    try {
      parseScenarioXml(text, "paper.xml");
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("paper.xml:"), std::string::npos) << e.what();
      if (std::string(c.name) != "sample count" && std::string(c.name) != "path through the dipole") {
        EXPECT_EQ(e.line(), line) << c.name << ": " << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace magtensor
