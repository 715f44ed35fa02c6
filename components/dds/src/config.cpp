#include "magtensor/dds/config.hpp"

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "magtensor/dds/log.hpp"
#include "magtensor/dds/paths.hpp"
#include "magtensor/scenario/scenario_xml.hpp"

namespace magtensor::dds {

namespace {
const std::map<std::string, TopicSettings>& defaults() {
  // Profile names refer to deploy/qos/magtensor.xml; the config may name others.
  static const std::map<std::string, TopicSettings> d = {
      {"raw_sample", {"magtensor/raw_array_sample", "sensor_10hz"}},
      {"navigation", {"magtensor/navigation", "sensor_10hz"}},
      {"truth", {"magtensor/truth", "sensor_10hz"}},
      {"tensor", {"magtensor/tensor", "tensor_10hz"}},
      {"calibration", {"magtensor/calibration", "calibration"}},
      {"calibration_request", {"magtensor/calibration_request", "calibration_request"}},
      {"target_estimate", {"magtensor/target_estimate", "target_estimate"}},
      {"target", {"magtensor/target", "target"}},
      {"status", {"magtensor/status", "status"}},
  };
  return d;
}
}  // namespace

TopicSettings defaultTopic(const std::string& role) {
  auto it = defaults().find(role);
  if (it == defaults().end()) throw ConfigError("unknown topic role '" + role + "'");
  return it->second;
}

std::vector<std::string> topicRoles() {
  std::vector<std::string> r;
  for (auto& [k, v] : defaults()) r.push_back(k);
  return r;
}

TopicSettings ComponentConfig::topic(const std::string& role) const {
  TopicSettings t = defaultTopic(role);
  auto it = topics.find(role);
  if (it != topics.end()) {
    if (!it->second.name.empty()) t.name = it->second.name;
    if (!it->second.profile.empty()) t.profile = it->second.profile;
  }
  return t;
}

std::string ComponentConfig::resolvePath(const std::string& path) const {
  if (path.empty() || path == "-" || std::filesystem::path(path).is_absolute() || directory.empty())
    return path;
  return (std::filesystem::path(directory) / path).lexically_normal().string();
}

std::string localHostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "unknown";
  return buf;
}

namespace {
std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}
bool isIPv4(const std::string& a) {
  int parts = 0;
  std::istringstream in(a);
  std::string p;
  while (std::getline(in, p, '.')) {
    if (p.empty() || p.size() > 3 || p.find_first_not_of("0123456789") != std::string::npos || std::stoi(p) > 255)
      return false;
    ++parts;
  }
  return parts == 4 && a.back() != '.';
}
}  // namespace

std::vector<std::string> parsePeerList(const std::string& text) {
  auto peers = splitList(text);
  if (peers.empty()) throw ConfigError("peer list '" + text + "' is empty");
  for (const auto& p : peers)
    if (!isIPv4(p)) throw ConfigError("peer '" + p + "' is not an IPv4 address");
  return peers;
}

std::vector<DiscoveryServer> parseServerList(const std::string& text) {
  std::vector<DiscoveryServer> out;
  for (std::string item : splitList(text)) {
    DiscoveryServer s;
    const auto at = item.find('@');
    if (at != std::string::npos) {
      const double id = parseNumber(item.substr(0, at), "discovery server id in '" + item + "'");
      if (id < 0 || id > 255 || id != std::floor(id))
        throw ConfigError("discovery server id in '" + item + "' must be an integer in 0..255");
      s.id = static_cast<int>(id);
      item = item.substr(at + 1);
    }
    const auto colon = item.find(':');
    if (colon != std::string::npos) {
      const double port = parseNumber(item.substr(colon + 1), "discovery server port in '" + item + "'");
      if (port < 1 || port > 65535 || port != std::floor(port))
        throw ConfigError("discovery server port in '" + item + "' must be an integer in 1..65535");
      s.port = static_cast<int>(port);
      item = item.substr(0, colon);
    }
    if (!isIPv4(item)) throw ConfigError("discovery server address '" + item + "' is not an IPv4 address");
    s.address = item;
    out.push_back(s);
  }
  if (out.empty()) throw ConfigError("discovery server list '" + text + "' is empty");
  return out;
}

double parseNumber(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || !std::isfinite(v))
    throw ConfigError(what + ": '" + text + "' is not a finite number");
  return v;
}

XmlConfig::XmlConfig(const std::string& path, const std::string& expected_type) : file_(path) {
  if (doc_.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(path + ":" + std::to_string(doc_.ErrorLineNum()) + ": cannot read config: " +
                      (doc_.ErrorStr() ? doc_.ErrorStr() : "unknown error"));
  const auto* r = doc_.RootElement();
  if (r == nullptr || std::string(r->Name()) != "magtensor_component")
    throw ConfigError(path + ": root element must be <magtensor_component>");
  markRead(r);
  const std::string type = requireAttr(r, "type");
  if (type != expected_type) fail(r, "type is '" + type + "', this program reads '" + expected_type + "' configs");
}

void XmlConfig::fail(const tinyxml2::XMLElement* e, const std::string& problem) const {
  std::string path;
  for (const tinyxml2::XMLNode* n = e; n && n->ToElement(); n = n->Parent())
    path = std::string("/") + n->ToElement()->Name() + path;
  throw ConfigError(file_ + ":" + std::to_string(e ? e->GetLineNum() : 0) + ": " + path + ": " + problem);
}

const tinyxml2::XMLElement* XmlConfig::child(const tinyxml2::XMLElement* parent, const char* name,
                                             bool required) const {
  const auto* c = parent->FirstChildElement(name);
  if (c) markRead(c);
  if (!c && required) fail(parent, std::string("missing element <") + name + ">");
  return c;
}

std::optional<std::string> XmlConfig::attr(const tinyxml2::XMLElement* e, const char* name) const {
  if (e) read_attributes_.emplace(e, name);
  const char* v = e ? e->Attribute(name) : nullptr;
  if (!v) return std::nullopt;
  return std::string(v);
}

std::string XmlConfig::requireAttr(const tinyxml2::XMLElement* e, const char* name) const {
  auto v = attr(e, name);
  if (!v) fail(e, std::string("missing attribute '") + name + "'");
  return *v;
}

double XmlConfig::number(const tinyxml2::XMLElement* e, const char* name) const {
  const std::string text = requireAttr(e, name);
  try {
    return parseNumber(text, std::string("attribute '") + name + "'");
  } catch (const ConfigError& err) {
    fail(e, err.what());
  }
}

double XmlConfig::number(const tinyxml2::XMLElement* e, const char* name, double fallback) const {
  return attr(e, name) ? number(e, name) : fallback;
}

double XmlConfig::positive(const tinyxml2::XMLElement* e, const char* name, double fallback, double max) const {
  if (!attr(e, name)) return fallback;
  const double v = number(e, name);  // finite, or refused naming the text
  if (!(v > 0.0 && v <= max)) {
    char bound[64] = "";
    if (max < std::numeric_limits<double>::max()) std::snprintf(bound, sizeof bound, " at most %g", max);
    fail(e, std::string("attribute '") + name + "' must be a positive number" + bound + ", not '" + *attr(e, name) + "'");
  }
  return v;
}

long XmlConfig::integer(const tinyxml2::XMLElement* e, const char* name, long fallback, long min, long max) const {
  if (!attr(e, name)) return fallback;
  const double v = number(e, name);
  // Range before the cast: domain="4294967368" must not wrap to 72.
  if (v != std::floor(v) || v < static_cast<double>(min) || v > static_cast<double>(max))
    fail(e, std::string("attribute '") + name + "' must be an integer in " + std::to_string(min) + ".." +
                std::to_string(max) + ", not '" + *attr(e, name) + "'");
  return static_cast<long>(v);
}

bool XmlConfig::boolean(const tinyxml2::XMLElement* e, const char* name, bool fallback) const {
  auto v = attr(e, name);
  if (!v) return fallback;
  if (*v == "true" || *v == "1") return true;
  if (*v == "false" || *v == "0") return false;
  fail(e, std::string("attribute '") + name + "' must be true or false, not '" + *v + "'");
}

ComponentConfig XmlConfig::common() const {
  ComponentConfig c;
  c.file = file_;
  c.directory = std::filesystem::path(file_).parent_path().string();
  const auto* r = root();
  c.type = requireAttr(r, "type");
  c.name = attr(r, "name").value_or(c.type);
  const auto* d = child(r, "dds", true);
  c.domain = static_cast<int>(integer(d, "domain", 0, 0, 232));
  if (c.domain < 0 || c.domain > 232) fail(d, "domain must be in 0..232");
  c.qos_file = c.resolvePath(requireAttr(d, "qos_file"));
  c.participant_profile = attr(d, "participant_profile").value_or(c.participant_profile);
  for (const auto* t = r->FirstChildElement("topic"); t; t = t->NextSiblingElement("topic")) {
    markRead(t);
    const std::string role = requireAttr(t, "role");
    try {
      defaultTopic(role);
    } catch (const ConfigError& e) {
      fail(t, e.what());
    }
    c.topics[role] = TopicSettings{attr(t, "name").value_or(""), attr(t, "profile").value_or("")};
  }
  if (const auto* sec = child(r, "security", false)) {  // DDS Security (deploy/security/README.md)
    c.security_dir = c.resolvePath(requireAttr(sec, "dir"));
    c.security_identity = attr(sec, "identity").value_or("");
  }
  if (const auto* s = child(r, "status", false)) c.status_period_ms = static_cast<int>(integer(s, "period_ms", 1000, 1, 3600000));
  if (c.status_period_ms <= 0) fail(child(r, "status", true), "period_ms must be positive");
  if (const auto* k = child(r, "clock", false)) {
    c.clock_max_offset_ms = number(k, "max_offset_ms", c.clock_max_offset_ms);
    if (c.clock_max_offset_ms <= 0) fail(k, "max_offset_ms must be positive");
  }
  if (const auto* l = child(r, "log", false)) {
    c.log_level = attr(l, "level").value_or("info");
    try {
      parseLogLevel(c.log_level);
    } catch (const std::exception& e) {
      fail(l, e.what());
    }
  }
  return c;
}

void XmlConfig::refuseUnread() const {
  std::vector<const tinyxml2::XMLElement*> stack{doc_.RootElement()};
  while (!stack.empty()) {
    const auto* e = stack.back();
    stack.pop_back();
    if (!read_elements_.count(e))
      fail(e, std::string("unknown element <") + e->Name() + "> (not read by this program)");
    for (const auto* a = e->FirstAttribute(); a; a = a->Next())
      if (!read_attributes_.count({e, a->Name()}))
        fail(e, std::string("unknown attribute '") + a->Name() + "'");
    for (const auto* c = e->LastChildElement(); c; c = c->PreviousSiblingElement()) stack.push_back(c);
  }
}

ArraySettings readArray(const XmlConfig& xml, const tinyxml2::XMLElement* a, const ComponentConfig& common) {
  ArraySettings s;
  const long id = xml.integer(a, "id", 1, 0, 4294967295L);
  if (id < 0 || id > static_cast<long>(UINT32_MAX)) xml.fail(a, "id must be in 0..4294967295");
  s.id = static_cast<std::uint32_t>(id);
  if (auto sc = xml.attr(a, "scenario")) {
    const std::string path = common.resolvePath(*sc);
    try {
      s.scenario = loadScenarioFile(path);
    } catch (const std::exception& e) {
      xml.fail(a, std::string("scenario: ") + e.what());
    }
    s.positions = s.scenario->nominalPositions();
    if (!xml.attr(a, "id")) s.id = s.scenario->array_id;
    return s;
  }
  bool seen[kSensorCount] = {false, false, false, false};
  for (const auto* e = a->FirstChildElement("sensor"); e; e = e->NextSiblingElement("sensor")) {
    xml.markRead(e);
    const long i = xml.integer(e, "index", 0);
    if (i < 1 || i > kSensorCount) xml.fail(e, "index must be 1..4");
    if (seen[i - 1]) xml.fail(e, "sensor " + std::to_string(i) + " given twice");
    seen[i - 1] = true;
    s.positions[i - 1] = Vec3(xml.number(e, "x"), xml.number(e, "y"), xml.number(e, "z"));
  }
  for (int i = 0; i < kSensorCount; ++i)
    if (!seen[i]) xml.fail(a, "needs a scenario attribute or four <sensor index=\"1..4\" x y z> (m); sensor " +
                                  std::to_string(i + 1) + " missing");
  return s;
}

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

void CommandLine::add(const std::string& flag, const std::string& metavar, const std::string& help,
                      std::function<void(const std::string&)> apply) {
  options_.push_back({flag, metavar, help, std::move(apply)});
}

std::string CommandLine::help() const {
  std::ostringstream s;
  s << "usage: " << program_ << " --config FILE [options]\n" << summary_ << "\n\ncommon options:\n"
    << "  --config FILE        component config (XML, deploy/config/)\n"
    << "  --name NAME          component name (status topic key, log lines)\n"
    << "  --domain N           DDS domain id\n"
    << "  --qos FILE           Fast DDS XML profile file\n"
    << "  --participant-profile NAME  participant profile in that file (e.g. magtensor_participant_loopback)\n"
    << "  --log-level LEVEL    debug, info, warn or error\n"
    << "  --host NAME          host name in status and participant names (default: this computer's)\n"
    << "  --discovery MODE     profile | multicast | unicast | server (default: the profile's)\n"
    << "  --peers A,B,...      unicast initial peers (IPv4 addresses), with --discovery unicast\n"
    << "  --discovery-server [ID@]ADDR[:PORT],...  Discovery Server(s), with --discovery server\n"
    << "  --security-dir DIR   DDS Security material (deploy/security/make-security.sh); turns security on\n"
    << "  --security-identity NAME  identity in DIR (default: the component name)\n"
    << "  --help               this text\n";
  if (!options_.empty()) {
    s << "\n" << program_ << " options (override the config):\n";
    for (const auto& o : options_) {
      std::string left = "  " + o.flag + " " + o.metavar;
      if (left.size() < 23) left.resize(23, ' ');
      else left += " ";
      s << left << o.help << "\n";
    }
  }
  return s.str();
}

bool CommandLine::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << help();
      return false;
    }
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw ConfigError("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--config") config_file = findDataFile(value(), "config");  // installed configs by name
    else if (a == "--name") name = value();
    else if (a == "--qos") qos_file = value();
    else if (a == "--participant-profile") participant_profile = value();
    else if (a == "--log-level") log_level = value();
    else if (a == "--host") {
      host = value();
      if (host->empty() || host->size() > 63) throw ConfigError("--host must be 1..63 characters");
    } else if (a == "--discovery") {
      if (!discovery) discovery = DiscoverySettings{};
      discovery->mode = value();
      if (discovery->mode != "profile" && discovery->mode != "multicast" && discovery->mode != "unicast" &&
          discovery->mode != "server")
        throw ConfigError("--discovery must be profile, multicast, unicast or server, not '" + discovery->mode + "'");
    } else if (a == "--peers") {
      if (!discovery) discovery = DiscoverySettings{};
      discovery->peers = parsePeerList(value());
    } else if (a == "--discovery-server") {
      if (!discovery) discovery = DiscoverySettings{};
      discovery->servers = parseServerList(value());
    }
    else if (a == "--security-dir") security_dir = value();
    else if (a == "--security-identity") security_identity = value();
    else if (a == "--domain") {
      const double d = parseNumber(value(), "--domain");
      if (d < 0 || d > 232 || d != std::floor(d)) throw ConfigError("--domain must be an integer in 0..232");
      domain = static_cast<int>(d);
    } else {
      bool found = false;
      for (auto& o : options_)
        if (o.flag == a) {
          o.apply(value());
          found = true;
          break;
        }
      if (!found) throw ConfigError("unknown option '" + a + "' (see --help)");
    }
  }
  if (config_file.empty()) throw ConfigError("--config FILE is required (see --help)");
  if (discovery) {
    if (discovery->mode == "unicast" && discovery->peers.empty())
      throw ConfigError("--discovery unicast needs --peers");
    if (discovery->mode == "server" && discovery->servers.empty())
      throw ConfigError("--discovery server needs --discovery-server");
    if (discovery->mode != "unicast" && !discovery->peers.empty())
      throw ConfigError("--peers is for --discovery unicast");
    if (discovery->mode != "server" && !discovery->servers.empty())
      throw ConfigError("--discovery-server is for --discovery server");
  }
  return true;
}

void CommandLine::applyCommon(ComponentConfig& c) const {
  if (name) c.name = *name;
  if (domain) c.domain = *domain;
  if (qos_file) c.qos_file = *qos_file;
  if (participant_profile) c.participant_profile = *participant_profile;
  if (host) c.host = *host;
  if (discovery) c.discovery = *discovery;
  if (security_dir) c.security_dir = *security_dir;
  if (security_identity) c.security_identity = *security_identity;
  if (log_level) {
    try {
      parseLogLevel(*log_level);
    } catch (const std::exception& e) {
      throw ConfigError(std::string("--log-level: ") + e.what());
    }
    c.log_level = *log_level;
  }
  setLogLevel(parseLogLevel(c.log_level));  // every component honours the configured level
  setLogComponent(c.name);  // log lines name the instance (two identifiers on one host differ)
}

}  // namespace magtensor::dds
