#include "magtensor/dds/paths.hpp"

#include <filesystem>
#include <system_error>

namespace magtensor::dds {

namespace fs = std::filesystem;

std::string executableDirectory() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string dataDirectory() {
  const std::string bin = executableDirectory();
  if (!bin.empty()) {
    const fs::path installed = fs::path(bin) / ".." / MAGTENSOR_INSTALL_DATADIR / "magtensor";
    std::error_code ec;
    if (fs::is_directory(installed / "qos", ec)) return installed.lexically_normal().string();
  }
  return MAGTENSOR_SOURCE_DEPLOY_DIR;
}

std::string findDataFile(const std::string& path, const std::string& subdir) {
  std::error_code ec;
  if (path.empty() || fs::exists(path, ec) || fs::path(path).is_absolute()) return path;
  const fs::path data(dataDirectory());
  for (const fs::path& candidate : {data / path, data / subdir / path})
    if (fs::exists(candidate, ec)) return candidate.lexically_normal().string();
  return path;
}

}  // namespace magtensor::dds
