#pragma once
// Per-process configuration (deploy/config/*.xml, read with tinyxml2) and command-line
// overrides. The common part, shared by every component:
//   <magtensor_component type="compensation" name="compensation">
//     <dds domain="0" qos_file="../qos/magtensor.xml" participant_profile="magtensor_participant"/>
//     <topic role="raw_sample" name="magtensor/raw_array_sample" profile="sensor_10hz"/>   (optional)
//     <status period_ms="1000"/>  <log level="info"/>
//     <compensation> ... component-specific element ... </compensation>
//   </magtensor_component>
// Relative paths are relative to the config file. Errors read "<file>:<line>: <element>: <problem>".
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <tinyxml2.h>

#include "magtensor/core/geometry.hpp"
#include "magtensor/scenario/scenario.hpp"

namespace magtensor::dds {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Topic roles and their defaults (idl/TOPICS.md is the reference for other applications).
struct TopicSettings {
  std::string name;
  std::string profile;
};
// Roles: raw_sample navigation truth tensor calibration calibration_request target_estimate target status.
TopicSettings defaultTopic(const std::string& role);
std::vector<std::string> topicRoles();

// How a participant finds the others (set by a host manifest, deploy/hosts/FORMAT.md, or the
// command line; the profile's own discovery settings when mode is "profile"):
//   multicast  the profile as is (SPDP multicast);
//   unicast    the profile (which should disable multicast, magtensor_participant_unicast)
//              plus one initial peer per address in `peers`;
//   server     a Discovery Server client (magtensor_participant_discovery_client) of `servers`.
struct DiscoveryServer {
  int id = 0;            // server id: its GUID prefix is Fast DDS's default one for this id
  std::string address;   // IPv4
  int port = 11811;
};
struct DiscoverySettings {
  std::string mode = "profile";  // profile | multicast | unicast | server
  std::vector<std::string> peers;
  std::vector<DiscoveryServer> servers;
};
// "10.0.0.1,10.0.0.2" and "0@10.0.0.2:11811,1@..." (id@ and :port optional); throw ConfigError.
std::vector<std::string> parsePeerList(const std::string& text);
std::vector<DiscoveryServer> parseServerList(const std::string& text);
// This computer's name (gethostname), "unknown" when it has none.
std::string localHostName();

struct ComponentConfig {
  std::string file;            // config file read ("" when none)
  std::string directory;       // its directory, for relative paths
  std::string type;            // component type ("acquisition", ...)
  std::string name;            // component name, unique in the domain (status key)
  int domain = 0;
  std::string qos_file;
  std::string participant_profile = "magtensor_participant";
  std::string host = localHostName();  // host name reported in status and participant names
  DiscoverySettings discovery;
  std::map<std::string, TopicSettings> topics;  // overrides by role
  int status_period_ms = 1000;
  double clock_max_offset_ms = 50.0;  // <clock max_offset_ms>: warn when a peer's clock is further off
  std::string log_level = "info";
  // DDS Security: on when security_dir is set (<security dir="" identity=""/>, --security-dir).
  // The identity (default: name) selects identities/<id>.pem/.key and permissions/<id>.p7s.
  std::string security_dir;
  std::string security_identity;

  TopicSettings topic(const std::string& role) const;  // override or default
  std::string resolvePath(const std::string& path) const;
};

// XML helpers that name file, line and element in their errors.
class XmlConfig {
 public:
  // Reads `path`; its root must be <magtensor_component type="expected_type">.
  XmlConfig(const std::string& path, const std::string& expected_type);
  const tinyxml2::XMLElement* root() const { return doc_.RootElement(); }
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const tinyxml2::XMLElement* e, const std::string& problem) const;
  const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* parent, const char* name,
                                    bool required) const;
  std::optional<std::string> attr(const tinyxml2::XMLElement* e, const char* name) const;
  std::string requireAttr(const tinyxml2::XMLElement* e, const char* name) const;
  double number(const tinyxml2::XMLElement* e, const char* name) const;  // required, finite
  double number(const tinyxml2::XMLElement* e, const char* name, double fallback) const;
  // A positive number attribute (a full scale, a limit, a length), at most `max` when given (e.g.
  // a bound that is squared). One message for all: "<file>:<line>: <element path>: attribute
  // 'range_m' must be a positive number[ at most 1e+150], not '0'".
  double positive(const tinyxml2::XMLElement* e, const char* name, double fallback,
                  double max = std::numeric_limits<double>::max()) const;
  // An integer attribute in [min, max] (default: the int range, so a cast to int never wraps).
  long integer(const tinyxml2::XMLElement* e, const char* name, long fallback, long min = -2147483647L - 1,
               long max = 2147483647L) const;
  bool boolean(const tinyxml2::XMLElement* e, const char* name, bool fallback) const;

  ComponentConfig common() const;

  // Refuses the first element or attribute that no reader asked for (a typo such as
  // flow_windw="..." must not fall back to a default silently). Call once all is read.
  void refuseUnread() const;
  // For readers that walk children themselves instead of calling child().
  void markRead(const tinyxml2::XMLElement* e) const { read_elements_.insert(e); }

 private:
  std::string file_;
  tinyxml2::XMLDocument doc_;
  mutable std::set<const tinyxml2::XMLElement*> read_elements_;
  mutable std::set<std::pair<const tinyxml2::XMLElement*, std::string>> read_attributes_;
};

// Tetrahedron geometry of an array, from <array id="1" scenario="..."/> (nominal sensor
// positions of a scenario file) or four <sensor index="1" x="" y="" z=""/> children (m).
struct ArraySettings {
  std::uint32_t id = 1;
  SensorVectors positions{};
  std::optional<Scenario> scenario;  // when read from a scenario file
};
ArraySettings readArray(const XmlConfig& xml, const tinyxml2::XMLElement* array_element,
                        const ComponentConfig& common);

// Command line: common options (--config --name --domain --qos --log-level --help) plus
// component options. Unknown options are refused with their name.
class CommandLine {
 public:
  CommandLine(std::string program, std::string summary);
  // An option with a value: --flag VALUE.
  void add(const std::string& flag, const std::string& metavar, const std::string& help,
           std::function<void(const std::string&)> apply);
  // Parses argv. Returns false when --help was given (help already printed on stdout).
  bool parse(int argc, char** argv);
  std::string help() const;

  // Values of the common options (empty/unset when not given).
  std::string config_file;
  std::optional<std::string> name, qos_file, participant_profile, log_level, host, security_dir, security_identity;
  std::optional<DiscoverySettings> discovery;
  std::optional<int> domain;
  void applyCommon(ComponentConfig& c) const;

 private:
  struct Option {
    std::string flag, metavar, help;
    std::function<void(const std::string&)> apply;
  };
  std::string program_, summary_;
  std::vector<Option> options_;
};

double parseNumber(const std::string& text, const std::string& what);  // throws naming `what`

}  // namespace magtensor::dds

#include "magtensor/core/calibration_check.hpp"
namespace magtensor::dds {
// <calibration_check margin="3" e_max="" f_max_nT_per_m="" m_deviation_max="" offset_max_nT=""
//   condition_max="" residual_max="" version_future_ms=""/> (optional child of the component
// element). Limits derive from `ranges` (margin × the bounds they imply) when given; explicit
// attributes override. Defined in calibration_intake.cpp.
CalibrationLimits readCalibrationLimits(const XmlConfig& xml, const tinyxml2::XMLElement* component,
                                        const SensorVectors& positions, const std::optional<ErrorRanges>& ranges);
}  // namespace magtensor::dds
