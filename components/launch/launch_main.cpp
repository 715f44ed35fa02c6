#include "launch_main.hpp"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "magtensor/dds/log.hpp"
#include "magtensor/dds/paths.hpp"
#include "magtensor/dds/safe_file.hpp"
#include "manifest.hpp"
#include "supervisor.hpp"
#include "systemd_units.hpp"

namespace magtensor::launch {

namespace fs = std::filesystem;

namespace {
const char* kUsage =
    "usage: magtensor-launch [--check | --print | --exec NAME | --systemd DIR] HOST.xml\n"
    "Runs the components of a host manifest (deploy/hosts/FORMAT.md) and keeps them up:\n"
    "restarts a failed one with back-off up to the manifest's limit, stops them in reverse\n"
    "order on SIGINT/SIGTERM, exits 1 when a component cannot be kept up, 0 when stopped or\n"
    "when every component finished cleanly, 2 when the manifest is refused.\n"
    "  --check        read and check the manifest, start nothing\n"
    "  --print        print each component's command line\n"
    "  --exec NAME    replace this process with component NAME (what the systemd units run)\n"
    "  --systemd DIR  write systemd units matching the manifest into DIR\n"
    "HOST.xml may be a path, or a name under the installed share/magtensor/hosts.\n";
}

int launchMain(int argc, char** argv) {
  std::string mode = "run", exec_name, unit_dir, file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--check" || a == "--print") {
      mode = a.substr(2);
    } else if (a == "--exec" || a == "--systemd") {
      if (i + 1 >= argc) {
        std::cerr << "magtensor-launch: " << a << " needs a value\n" << kUsage;
        return 2;
      }
      mode = a.substr(2);
      (a == "--exec" ? exec_name : unit_dir) = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "magtensor-launch: unknown option '" << a << "'\n" << kUsage;
      return 2;
    } else if (file.empty()) {
      file = a;
    } else {
      std::cerr << "magtensor-launch: one manifest only ('" << a << "')\n";
      return 2;
    }
  }
  if (file.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  dds::setLogComponent("launch");
  file = fs::absolute(dds::findDataFile(file, "hosts")).lexically_normal().string();
  HostManifest m;
  try {
    m = loadManifest(file, dds::executableDirectory());
  } catch (const std::exception& e) {
    dds::errorLog("manifest_refused").kv("error", e.what());
    std::cerr << "magtensor-launch: " << e.what() << "\n";
    return 2;
  }
  if (mode == "check") {
    std::cout << file << ": host " << m.host << ", " << m.components.size() << " components, discovery "
              << m.discovery.mode << ": ok\n";
    return 0;
  }
  if (mode == "print") {
    for (const auto& c : m.components) {
      std::cout << c.name << ":";
      for (const auto& a : m.commandLine(c)) std::cout << " " << a;
      std::cout << "\n";
    }
    return 0;
  }
  if (mode == "exec") {
    const ManifestComponent* c = m.find(exec_name);
    if (!c) {
      std::cerr << "magtensor-launch: " << file << ": no component '" << exec_name << "'\n";
      return 2;
    }
    const auto argvs = m.commandLine(*c);
    std::vector<char*> args;
    for (const auto& a : argvs) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::cerr << "magtensor-launch: cannot run " << args[0] << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  if (mode == "systemd") {
    const std::string launcher = (fs::path(dds::executableDirectory()) / "magtensor-launch").string();
    for (const auto& [name, text] : systemdUnits(m, launcher, file)) {
      const fs::path p = fs::path(unit_dir) / name;
      try {
        dds::prepareOutputDirectory(p.parent_path().string());
        dds::writeFileAtomically(p.string(), text);  // never through a planted symlink
      } catch (const std::exception& e) {
        std::cerr << "magtensor-launch: " << e.what() << "\n";
        return 1;
      }
      std::cout << p.string() << "\n";
    }
    return 0;
  }
  Supervisor::blockSignals();
  return Supervisor(std::move(m)).run();
}

}  // namespace magtensor::launch
