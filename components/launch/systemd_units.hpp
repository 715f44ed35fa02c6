#pragma once
// systemd units matching a host manifest, the way a vehicle computer boots into the suite:
// one instance of the template magtensor@.service per component (ExecStart runs
// `magtensor-launch --exec NAME MANIFEST`, the same command line the supervisor would use),
// Restart= from the manifest with its back-off and limit, After= in manifest order (so systemd
// stops them in reverse), journald logging, and magtensor.target wanting them all.
#include <map>
#include <string>

#include "manifest.hpp"

namespace magtensor::launch {

// File name (relative to a unit directory) -> contents. `launcher`: absolute path of
// magtensor-launch; `manifest_path`: absolute path of the manifest on the target computer.
std::map<std::string, std::string> systemdUnits(const HostManifest& m, const std::string& launcher,
                                                const std::string& manifest_path);

}  // namespace magtensor::launch
