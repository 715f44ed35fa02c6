#include "magtensor/dds/process.hpp"

#include <exception>

#include "magtensor/dds/config.hpp"
#include "magtensor/dds/log.hpp"
#include "magtensor/dds/shutdown.hpp"

namespace magtensor::dds {

int runProcess(const char* component_type, const std::function<int()>& body) {
  Shutdown::install();
  setLogComponent(component_type);
  try {
    return body();
  } catch (const ConfigError& e) {
    errorLog("config_error").kv("error", e.what());
    return 2;
  } catch (const std::exception& e) {
    errorLog("fatal").kv("error", e.what());
    return 1;
  }
}

}  // namespace magtensor::dds
