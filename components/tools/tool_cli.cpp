#include "tool_cli.hpp"

#include <stdexcept>

namespace magtensor::tools {

ToolArgs splitArgs(int argc, char** argv, const std::string& default_config) {
  ToolArgs a;
  a.storage.push_back(argv[0]);
  int i = 1;
  for (; i < argc && argv[i][0] != '-'; ++i) a.positional.push_back(argv[i]);
  bool has_config = false;
  for (; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--config") has_config = true;
    a.storage.push_back(s);
  }
  if (!has_config) {
    a.storage.push_back("--config");
    a.storage.push_back(std::string(MAGTENSOR_SOURCE_DIR) + "/deploy/config/" + default_config);
  }
  for (auto& s : a.storage) a.argv.push_back(s.data());
  a.argv.push_back(nullptr);
  return a;
}

std::vector<std::string> splitList(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = text.find(',', start);
    const auto item = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (item.empty()) throw std::invalid_argument(what + ": empty item in '" + text + "'");
    out.push_back(item);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

}  // namespace magtensor::tools
