// libFuzzer: the scenario XML reader. Any input either parses or throws ScenarioError.
#include <cstdint>
#include <string>

#include "magtensor/scenario/scenario_xml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    magtensor::parseScenarioXml(std::string(reinterpret_cast<const char*>(data), size), "fuzz.xml");
  } catch (const magtensor::ScenarioError&) {
  }
  return 0;
}
