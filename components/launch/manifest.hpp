#pragma once
// Host manifests (deploy/hosts/*.xml, format in deploy/hosts/FORMAT.md): which components
// run on this computer, each one's config, DDS domain, QoS file, participant profile, and how
// its participants discover the other hosts. Read with tinyxml2 and checked completely before
// anything starts; errors read "<file>:<line>: <element path>: <problem>".
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "magtensor/dds/config.hpp"

namespace magtensor::launch {

class ManifestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RestartPolicy {
  int limit = 5;              // restarts allowed within window_s; one more failure gives up
  int window_s = 60;
  int backoff_ms = 500;       // first restart delay, doubled per consecutive failure
  int backoff_max_ms = 8000;
  int stop_timeout_ms = 10000;  // SIGTERM, then SIGKILL after this
};

struct ManifestComponent {
  std::string name;           // unique on this host; the status key and participant name
  std::string type;           // the config's type ("compensation", ...; "discovery-server")
  std::string program;        // absolute path, or a name looked up in PATH
  std::string config;         // absolute path ("" for the discovery server)
  int domain = 0;
  std::string qos_file;
  std::string participant_profile;
  std::string restart = "on-failure";  // on-failure | always | never
  std::vector<std::string> args;       // extra command-line arguments
  int line = 0;
};

struct HostManifest {
  std::string file;
  std::string host;  // host name (status, participant names "component@host")
  dds::DiscoverySettings discovery;
  RestartPolicy restart;
  std::vector<ManifestComponent> components;  // in start order (stopped in reverse)

  // The command line that runs component `c` (argv[0] = program).
  std::vector<std::string> commandLine(const ManifestComponent& c) const;
  const ManifestComponent* find(const std::string& name) const;
};

// Reads and checks a manifest. `bin_dir`: where magtensor programs are looked for first
// (the launcher's own directory); programs not found there are looked up in PATH.
HostManifest loadManifest(const std::string& path, const std::string& bin_dir);

// The participant profile a discovery mode uses unless the manifest names one.
std::string defaultParticipantProfile(const std::string& mode);

}  // namespace magtensor::launch
