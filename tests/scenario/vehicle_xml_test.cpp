// Issue 13: the <vehicle> element and the continuous manoeuvre (FORMAT.md, METHOD §10).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor {
namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }
const std::string kFile = std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/vehicle.xml";

std::string readText(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(VehicleScenario, SourcesAndContinuousManoeuvreReachTheScenario) {
  const Scenario s = loadScenarioFile(kFile);
  ASSERT_TRUE(s.vehicle.has_value());
  ASSERT_EQ(s.vehicle->sources.size(), 3u);
  const VehicleSource& aft = s.vehicle->sources[0];
  EXPECT_EQ(aft.position, Vec3(-2.0, 0.1, 0.4));
  EXPECT_EQ(aft.permanent, Vec3(9.0, -3.5, 4.5));
  EXPECT_DOUBLE_EQ(aft.induced(0, 0), 1.1e-4);
  EXPECT_DOUBLE_EQ(aft.induced(0, 1), 5e-6);  // row-major
  EXPECT_DOUBLE_EQ(aft.induced(2, 0), -2e-6);
  EXPECT_DOUBLE_EQ(aft.eddy(1, 2), 2e-6);
  EXPECT_DOUBLE_EQ(aft.eddy(2, 2), 3e-5);
  for (const auto& src : s.vehicle->sources) {  // FORMAT.md: 0.5-2 m off the array (nearest sensor)
    double nearest = 1e9;
    for (const auto& sensor : s.sensors) nearest = std::min(nearest, (src.position - sensor.position).norm());
    EXPECT_GE(nearest, 0.5);
    EXPECT_LE(nearest, 2.01);  // aft source: 2.005 m
  }
  const auto* m = std::get_if<ContinuousManoeuvre>(&s.segment("manoeuvre").path);
  ASSERT_NE(m, nullptr);
  EXPECT_NEAR(m->heading_amplitude, deg(180), 1e-12);
  EXPECT_DOUBLE_EQ(m->heading_period, 113.0);
  EXPECT_NEAR(m->pitch_amplitude, deg(20), 1e-12);
  EXPECT_NEAR(m->roll_amplitude, deg(20), 1e-12);
  // Issue: turn rates up to ~10 deg/s, at most 10 minutes at the sample rate.
  EXPECT_NEAR(2 * kPi * m->heading_amplitude / m->heading_period, deg(10.0), deg(0.05));
  EXPECT_LE(s.segment("manoeuvre").samples / s.sample_rate_hz, 600.0);
  EXPECT_DOUBLE_EQ(s.noise_nT, 0.1);
  EXPECT_DOUBLE_EQ(s.sensors[1].position.x(), 0.5);
}

TEST(VehicleScenario, ScenariosWithoutTheElementHaveNoVehicle) {
  for (const char* f : {"paper.xml", "equilateral.xml"})
    EXPECT_FALSE(loadScenarioFile(std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/scenarios/" + f).vehicle) << f;
}

struct Bad {
  const char* label;
  std::string find, replace, element, says;
};

TEST(VehicleScenario, BadVehicleOrManoeuvreIsRefusedNamingTheElement) {
  const std::string text = readText(kFile);
  const std::vector<Bad> cases = {
      {"source on a sensor", "<position unit=\"m\">-2.0 0.1 0.4</position>",
       "<position unit=\"m\">0.45 0 0</position>", "scenario/vehicle/source[1]/position",
       "0.05 m from sensor 2"},
      {"missing eddy", "<eddy unit=\"A*m^2*s/nT\">1.5e-6 0 0  0 1.5e-6 0  0 0 1e-6</eddy>", "",
       "scenario/vehicle/source[2]/eddy", "missing element <eddy>"},
      {"wrong induced unit", "<induced unit=\"A*m^2/nT\">1e-6", "<induced unit=\"SI\">1e-6",
       "scenario/vehicle/source[3]/induced", "unknown unit 'SI'"},
      {"8 numbers for a 3x3", "1.5e-6 0 0  0 1.5e-6 0  0 0 1e-6", "1.5e-6 0 0  0 1.5e-6 0  0 0",
       "scenario/vehicle/source[2]/eddy", "expected 9 numbers, got 8"},
      {"unknown child", "<permanent unit=\"A*m^2\">0.1 ", "<moment unit=\"A*m^2\">1 1 1</moment><permanent unit=\"A*m^2\">0.1 ",
       "scenario/vehicle/source[3]/moment", "unknown element"},
      {"zero period", "<pitch_period unit=\"s\">37</pitch_period>", "<pitch_period unit=\"s\">0</pitch_period>",
       "scenario/trajectory/continuous_manoeuvre[manoeuvre]/pitch_period", "period must be positive"},
      {"period without unit", "<roll_period unit=\"s\">23</roll_period>", "<roll_period>23</roll_period>",
       "scenario/trajectory/continuous_manoeuvre[manoeuvre]/roll_period", "missing attribute 'unit'"},
      {"pitch amplitude beyond 90", "<pitch_amplitude unit=\"deg\">20<", "<pitch_amplitude unit=\"deg\">95<",
       "scenario/trajectory/continuous_manoeuvre[manoeuvre]/pitch_amplitude", "outside [0, 90] deg"},
      {"negative heading amplitude", "<heading unit=\"deg\">0 180</heading>", "<heading unit=\"deg\">0 -180</heading>",
       "scenario/trajectory/continuous_manoeuvre[manoeuvre]/heading", "must not be negative"},
      {"unknown response", "<vehicle>", "<vehicle response=\"targets\">", "scenario/vehicle",
       "unknown response 'targets' (accepted: ambient, uniform)"},
      {"empty vehicle", text.substr(text.find("<vehicle>"), text.find("</vehicle>") + 10 - text.find("<vehicle>")),
       "<vehicle></vehicle>", "scenario/vehicle", "at least 1 <source>"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.label);
    const auto pos = text.find(c.find);
    ASSERT_NE(pos, std::string::npos) << c.find;
    std::string t = text;
    t.replace(pos, c.find.size(), c.replace);
    try {
      parseScenarioXml(t, "vehicle.xml");
      ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.element(), c.element) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
      EXPECT_GT(e.line(), 1) << e.what();
    }
  }
}

}  // namespace
}  // namespace magtensor
