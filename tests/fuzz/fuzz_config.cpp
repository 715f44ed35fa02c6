// libFuzzer: the component config reader (XmlConfig + the common part + <array> + the
// calibration-check limits). Any input is read or refused with ConfigError / ScenarioError.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "magtensor/dds/config.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = [] {
    char t[] = "/tmp/magtensor-fuzz-config-XXXXXX";
    const int fd = ::mkstemp(t);
    ::close(fd);
    return std::string(t);
  }();
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    magtensor::dds::XmlConfig xml(path, "compensation");
    auto common = xml.common();
    if (const auto* e = xml.child(xml.root(), "compensation", false)) {
      if (const auto* a = xml.child(e, "array", false)) {
        auto array = magtensor::dds::readArray(xml, a, common);
        magtensor::dds::readCalibrationLimits(xml, e, array.positions, std::nullopt);
      }
    }
    xml.refuseUnread();
  } catch (const magtensor::dds::ConfigError&) {
  } catch (const magtensor::ScenarioError&) {
  } catch (const std::runtime_error&) {  // e.g. a scenario file that cannot be read
  }
  return 0;
}
