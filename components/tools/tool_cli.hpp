#pragma once
// Command-line conveniences of the topic tools (echo, record, replay): positional arguments
// before the options, and a default config from the source tree when --config is not given.
#include <string>
#include <vector>

namespace magtensor::tools {

struct ToolArgs {
  std::vector<std::string> positional;  // leading arguments that are not options
  std::vector<std::string> storage;
  std::vector<char*> argv;              // argv[0] + the options (+ --config DEFAULT)
  int argc() const { return static_cast<int>(argv.size()) - 1; }
};

// `default_config` is a file name in deploy/config of the source tree this was built from.
ToolArgs splitArgs(int argc, char** argv, const std::string& default_config);

// "a,b,c" -> {"a","b","c"} (empty items refused).
std::vector<std::string> splitList(const std::string& text, const std::string& what);

}  // namespace magtensor::tools
