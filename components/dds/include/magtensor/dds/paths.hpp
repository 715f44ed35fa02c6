#pragma once
// Where the shipped data files are, so that programs run from any working directory:
// installed, <prefix>/share/magtensor/{config,qos,scenarios,hosts,systemd} beside
// <prefix>/bin; in a build tree, the source tree's deploy/ folder.
#include <string>

namespace magtensor::dds {

// The data directory (see above); never empty.
std::string dataDirectory();
// A file named on a command line: as given when it exists (absolute, or relative to the
// working directory); otherwise the same relative path under dataDirectory(), then under
// dataDirectory()/subdir ("config", "hosts"). Returns `path` unchanged when none exists (the
// reader then names the missing file).
std::string findDataFile(const std::string& path, const std::string& subdir);
// The directory of the running executable ("" when unknown).
std::string executableDirectory();

}  // namespace magtensor::dds
