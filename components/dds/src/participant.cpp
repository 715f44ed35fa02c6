#include "magtensor/dds/participant.hpp"

#include <unistd.h>

#include <filesystem>
#include <set>

#include "magtensor/dds/log.hpp"

namespace magtensor::dds {

using eprosima::fastrtps::types::ReturnCode_t;

void loadQosProfiles(const std::string& path) {
  static std::mutex m;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(m);
  if (loaded.count(path)) return;
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK)
    throw DdsError("QoS profile file '" + path +
                   "' refused by the Fast DDS XML parser (missing, malformed or a duplicate profile name)");
  loaded.insert(path);
  infoLog("qos_profiles_loaded").kv("file", path);
}

std::vector<std::pair<std::string, std::string>> securityProperties(const ComponentConfig& c) {
  if (c.security_dir.empty()) return {};
  const std::string id = c.security_identity.empty() ? c.name : c.security_identity;
  auto file = [&](const std::string& rel) {
    const std::string path = std::filesystem::absolute(std::filesystem::path(c.security_dir) / rel).string();
    if (::access(path.c_str(), R_OK) != 0)
      throw DdsError("DDS Security: '" + path + "' missing or unreadable (identity '" + id +
                     "'; make it with deploy/security/make-security.sh)");
    return "file://" + path;
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", file("ca.pem")},
      {auth + "identity_certificate", file("identities/" + id + ".pem")},
      {auth + "private_key", file("identities/" + id + ".key")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", file("ca.pem")},
      {access + "governance", file("governance.p7s")},
      {access + "permissions", file("permissions/" + id + ".p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

Participant::Participant(int domain_id, const std::string& profile, const std::string& component_name,
                         const std::vector<std::pair<std::string, std::string>>& properties)
    : domain_id_(domain_id), component_(component_name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (properties.empty()) {
    participant_ = factory->create_participant_with_profile(domain_id, profile);
  } else {
    fdds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsError("participant profile '" + profile + "' not found");
    for (const auto& [k, v] : properties) qos.properties().properties().emplace_back(k, v);
    participant_ = factory->create_participant(domain_id, qos);
  }
  if (participant_ == nullptr)
    throw DdsError("cannot create a DomainParticipant in domain " + std::to_string(domain_id) +
                   " from profile '" + profile + "'");
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("cannot create the publisher/subscriber of the participant in domain " +
                   std::to_string(domain_id));
  }
  infoLog("participant_created").kv("domain", domain_id).kv("profile", profile)
      .kv("security", properties.empty() ? "off" : "on");
}

Participant::Participant(const ComponentConfig& common)
    : Participant((loadQosProfiles(common.qos_file), common.domain), common.participant_profile,
                  common.name, securityProperties(common)) {}

Participant::~Participant() {
  // Publishers/Subscribers (writers, readers) are gone by now: they are declared after us.
  if (participant_ == nullptr) return;
  if (publisher_ != nullptr) participant_->delete_publisher(publisher_);
  if (subscriber_ != nullptr) participant_->delete_subscriber(subscriber_);
  for (auto& [name, t] : topics_) participant_->delete_topic(t);
  // Anything left over (should be nothing) goes with the participant.
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  infoLog("participant_deleted").kv("domain", domain_id_);
}

fdds::Topic* Participant::topic(const std::string& name, fdds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type.get_type_name())
      throw DdsError("topic '" + name + "' already exists with type '" + it->second->get_type_name() +
                     "', not '" + type.get_type_name() + "'");
    return it->second;
  }
  if (participant_->find_type(type.get_type_name()).empty() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw DdsError("cannot register type '" + type.get_type_name() + "'");
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw DdsError("cannot create topic '" + name + "'");
  topics_[name] = t;
  return t;
}

}  // namespace magtensor::dds
