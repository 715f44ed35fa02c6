#include "manifest.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include <tinyxml2.h>

namespace magtensor::launch {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

std::string defaultParticipantProfile(const std::string& mode) {
  if (mode == "unicast") return "magtensor_participant_unicast";
  if (mode == "server") return "magtensor_participant_discovery_client";
  return "magtensor_participant";
}

namespace {

class Reader {
 public:
  explicit Reader(const std::string& file) : file_(file) {}
  [[noreturn]] void fail(const XMLElement* e, const std::string& problem) const {
    std::string path;
    for (const tinyxml2::XMLNode* n = e; n && n->ToElement(); n = n->Parent())
      path = std::string("/") + n->ToElement()->Name() + path;
    throw ManifestError(file_ + ":" + std::to_string(e ? e->GetLineNum() : 0) + ": " + path + ": " + problem);
  }
  // Every attribute of `e` must be one of `known` (a typo must not fall back to a default).
  void only(const XMLElement* e, std::initializer_list<const char*> known) const {
    for (const auto* a = e->FirstAttribute(); a; a = a->Next()) {
      bool ok = false;
      for (const char* k : known) ok = ok || std::string(a->Name()) == k;
      if (!ok) fail(e, std::string("unknown attribute '") + a->Name() + "'");
    }
  }
  std::optional<std::string> attr(const XMLElement* e, const char* name) const {
    const char* v = e->Attribute(name);
    return v ? std::optional<std::string>(v) : std::nullopt;
  }
  std::string require(const XMLElement* e, const char* name) const {
    auto v = attr(e, name);
    if (!v || v->empty()) fail(e, std::string("missing attribute '") + name + "'");
    return *v;
  }
  long integer(const XMLElement* e, const char* name, long fallback, long lo, long hi) const {
    auto v = attr(e, name);
    if (!v) return fallback;
    char* end = nullptr;
    const double d = std::strtod(v->c_str(), &end);
    if (v->empty() || *end != '\0' || !std::isfinite(d) || d != std::floor(d) || d < lo || d > hi)
      fail(e, std::string("attribute '") + name + "' must be an integer in " + std::to_string(lo) + ".." +
                  std::to_string(hi) + ", not '" + *v + "'");
    return static_cast<long>(d);
  }
  std::string path(const XMLElement* e, const char* name, const std::string& dir, bool must_exist) const {
    const std::string v = require(e, name);
    fs::path p(v);
    if (p.is_relative()) p = fs::path(dir) / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (must_exist && !fs::is_regular_file(p, ec))
      fail(e, std::string(name) + " '" + v + "': no such file (" + p.string() + ")");
    return p.string();
  }

 private:
  std::string file_;
};

std::string findProgram(const std::string& name, const std::string& bin_dir) {
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  if (!bin_dir.empty()) {
    const std::string p = (fs::path(bin_dir) / name).string();
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  const char* env = std::getenv("PATH");
  std::istringstream in(env ? env : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(in, dir, ':')) {
    const std::string p = (fs::path(dir.empty() ? "." : dir) / name).string();
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

// The root type of a component config, read with tinyxml2 (the component reads the rest).
std::string configType(const Reader& r, const XMLElement* where, const std::string& config) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(config.c_str()) != tinyxml2::XML_SUCCESS)
    r.fail(where, "config '" + config + "': line " + std::to_string(doc.ErrorLineNum()) + ": " +
                      (doc.ErrorStr() ? doc.ErrorStr() : "cannot read"));
  const auto* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "magtensor_component" || !root->Attribute("type"))
    r.fail(where, "config '" + config + "' is not a magtensor component config (<magtensor_component type=...>)");
  return root->Attribute("type");
}

}  // namespace

HostManifest loadManifest(const std::string& file, const std::string& bin_dir) {
  HostManifest m;
  m.file = file;
  Reader r(file);
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS)
    throw ManifestError(file + ":" + std::to_string(doc.ErrorLineNum()) + ": cannot read manifest: " +
                        (doc.ErrorStr() ? doc.ErrorStr() : "unknown error"));
  const XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "magtensor_host")
    throw ManifestError(file + ":" + std::to_string(root ? root->GetLineNum() : 1) +
                        ": root element must be <magtensor_host name=\"...\">");
  const std::string dir = fs::path(file).parent_path().string();
  r.only(root, {"name"});
  m.host = r.require(root, "name");
  if (m.host.size() > 63 || m.host.find_first_of(" \t\n@/=\"") != std::string::npos)
    r.fail(root, "name '" + m.host + "' must be 1..63 characters without spaces, '@', '/', '=' or quotes");

  int domain = 0;
  std::string qos, profile;
  bool have_dds = false;
  std::optional<dds::DiscoveryServer> run_server;
  for (const XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "dds") {
      if (have_dds) r.fail(e, "<dds> given twice");
      have_dds = true;
      r.only(e, {"domain", "qos_file", "participant_profile"});
      domain = static_cast<int>(r.integer(e, "domain", 0, 0, 232));
      qos = r.path(e, "qos_file", dir, true);
      profile = r.attr(e, "participant_profile").value_or("");
    } else if (tag == "discovery") {
      r.only(e, {"mode"});
      m.discovery.mode = r.require(e, "mode");
      if (m.discovery.mode != "multicast" && m.discovery.mode != "unicast" && m.discovery.mode != "server")
        r.fail(e, "mode must be multicast, unicast or server, not '" + m.discovery.mode + "'");
      for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        const std::string ctag = c->Name();
        if (ctag == "peer" && m.discovery.mode == "unicast") {
          r.only(c, {"address"});
          try {
            m.discovery.peers.push_back(dds::parsePeerList(r.require(c, "address")).at(0));
          } catch (const dds::ConfigError& err) {
            r.fail(c, err.what());
          }
        } else if (ctag == "server" && m.discovery.mode == "server") {
          r.only(c, {"id", "address", "port", "run"});
          dds::DiscoveryServer s;
          s.id = static_cast<int>(r.integer(c, "id", 0, 0, 255));
          s.port = static_cast<int>(r.integer(c, "port", 11811, 1, 65535));
          try {
            s.address = dds::parseServerList(r.require(c, "address")).at(0).address;
          } catch (const dds::ConfigError& err) {
            r.fail(c, err.what());
          }
          for (const auto& o : m.discovery.servers)
            if (o.id == s.id) r.fail(c, "server id " + std::to_string(s.id) + " given twice");
          const std::string run = r.attr(c, "run").value_or("false");
          if (run != "true" && run != "false") r.fail(c, "run must be true or false, not '" + run + "'");
          if (run == "true") {
            if (run_server) r.fail(c, "only one server per host can be run (run=\"true\")");
            run_server = s;
          }
          m.discovery.servers.push_back(s);
        } else {
          r.fail(c, "unexpected <" + ctag + "> for mode '" + m.discovery.mode +
                        "' (unicast takes <peer address>, server takes <server id address port run>)");
        }
      }
      if (m.discovery.mode == "unicast" && m.discovery.peers.empty())
        r.fail(e, "mode unicast needs at least one <peer address=\"...\"/> (every host's address)");
      if (m.discovery.mode == "server" && m.discovery.servers.empty())
        r.fail(e, "mode server needs at least one <server id=\"0\" address=\"...\" port=\"11811\"/>");
    } else if (tag == "restart") {
      r.only(e, {"limit", "window_s", "backoff_ms", "backoff_max_ms", "stop_timeout_ms"});
      m.restart.limit = static_cast<int>(r.integer(e, "limit", m.restart.limit, 0, 1000));
      m.restart.window_s = static_cast<int>(r.integer(e, "window_s", m.restart.window_s, 1, 86400));
      m.restart.backoff_ms = static_cast<int>(r.integer(e, "backoff_ms", m.restart.backoff_ms, 0, 600000));
      m.restart.backoff_max_ms =
          static_cast<int>(r.integer(e, "backoff_max_ms", m.restart.backoff_max_ms, 0, 600000));
      if (m.restart.backoff_max_ms < m.restart.backoff_ms) r.fail(e, "backoff_max_ms is below backoff_ms");
      m.restart.stop_timeout_ms =
          static_cast<int>(r.integer(e, "stop_timeout_ms", m.restart.stop_timeout_ms, 100, 600000));
    } else if (tag != "component") {
      r.fail(e, "unknown element <" + tag + "> (expected dds, discovery, restart, component)");
    }
  }
  if (!have_dds) r.fail(root, "missing element <dds domain=\"...\" qos_file=\"...\"/>");
  if (m.discovery.mode == "profile") m.discovery.mode = "multicast";
  if (profile.empty()) profile = defaultParticipantProfile(m.discovery.mode);

  std::set<std::string> names;
  if (run_server) {
    ManifestComponent c;
    c.name = "discovery-server";
    c.type = "discovery-server";
    c.program = findProgram("fastdds", bin_dir);
    if (c.program.empty())
      r.fail(root, "discovery server to run but no 'fastdds' program in PATH (Debian package fastdds-tools)");
    c.args = {"discovery", "-i", std::to_string(run_server->id), "-l", run_server->address, "-p",
              std::to_string(run_server->port)};
    c.restart = "always";
    names.insert(c.name);
    m.components.push_back(c);
  }
  for (const XMLElement* e = root->FirstChildElement("component"); e; e = e->NextSiblingElement("component")) {
    r.only(e, {"name", "config", "program", "domain", "qos_file", "participant_profile", "restart"});
    ManifestComponent c;
    c.line = e->GetLineNum();
    c.name = r.require(e, "name");
    if (c.name.size() > 63 || c.name.find_first_of(" \t\n@/=\"") != std::string::npos)
      r.fail(e, "name '" + c.name + "' must be 1..63 characters without spaces, '@', '/', '=' or quotes");
    if (!names.insert(c.name).second) r.fail(e, "component name '" + c.name + "' given twice");
    c.config = r.path(e, "config", dir, true);
    c.type = configType(r, e, c.config);
    const std::string program = r.attr(e, "program").value_or("magtensor-" + c.type);
    c.program = findProgram(program, bin_dir);
    if (c.program.empty())
      r.fail(e, "program '" + program + "' not found (in " + (bin_dir.empty() ? "" : bin_dir + " or ") + "PATH)");
    c.domain = static_cast<int>(r.integer(e, "domain", domain, 0, 232));
    c.qos_file = r.attr(e, "qos_file") ? r.path(e, "qos_file", dir, true) : qos;
    c.participant_profile = r.attr(e, "participant_profile").value_or(profile);
    c.restart = r.attr(e, "restart").value_or("on-failure");
    if (c.restart != "on-failure" && c.restart != "always" && c.restart != "never")
      r.fail(e, "restart must be on-failure, always or never, not '" + c.restart + "'");
    for (const XMLElement* a = e->FirstChildElement(); a; a = a->NextSiblingElement()) {
      if (std::string(a->Name()) != "arg") r.fail(a, std::string("unknown element <") + a->Name() + "> (expected <arg value=\"...\"/>)");
      r.only(a, {"value", "path"});
      auto v = r.attr(a, "value");
      auto p = r.attr(a, "path");
      if (v.has_value() == p.has_value()) r.fail(a, "needs exactly one of 'value' or 'path' (relative to the manifest)");
      c.args.push_back(v ? *v : r.path(a, "path", dir, false));
    }
    m.components.push_back(c);
  }
  if (m.components.empty()) r.fail(root, "no <component> to run on this host");
  return m;
}

std::vector<std::string> HostManifest::commandLine(const ManifestComponent& c) const {
  std::vector<std::string> argv{c.program};
  if (c.type == "discovery-server") {
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    return argv;
  }
  argv.insert(argv.end(), {"--config", c.config, "--name", c.name, "--host", host, "--domain",
                           std::to_string(c.domain), "--qos", c.qos_file, "--participant-profile",
                           c.participant_profile, "--discovery", discovery.mode});
  if (discovery.mode == "unicast") {
    std::string peers;
    for (const auto& p : discovery.peers) peers += (peers.empty() ? "" : ",") + p;
    argv.insert(argv.end(), {"--peers", peers});
  } else if (discovery.mode == "server") {
    std::string servers;
    for (const auto& s : discovery.servers)
      servers += (servers.empty() ? "" : ",") + std::to_string(s.id) + "@" + s.address + ":" + std::to_string(s.port);
    argv.insert(argv.end(), {"--discovery-server", servers});
  }
  argv.insert(argv.end(), c.args.begin(), c.args.end());
  return argv;
}

const ManifestComponent* HostManifest::find(const std::string& name) const {
  for (const auto& c : components)
    if (c.name == name) return &c;
  return nullptr;
}

}  // namespace magtensor::launch
