#include "magtensor/dds/participant.hpp"

#include <set>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>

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

Participant::Participant(int domain_id, const std::string& profile, const std::string& component_name)
    : domain_id_(domain_id), component_(component_name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  participant_ = factory->create_participant_with_profile(domain_id, profile);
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
  infoLog("participant_created").kv("domain", domain_id).kv("profile", profile);
}

namespace {
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

// The participant QoS of a component: its profile, named "component@host" (so DDS tools tell
// the processes apart), with the discovery addresses of its host manifest added.
fdds::DomainParticipantQos participantQos(const ComponentConfig& c) {
  fdds::DomainParticipantQos qos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
          c.participant_profile, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError("no participant profile '" + c.participant_profile + "' in the loaded QoS file '" +
                   c.qos_file + "'");
  qos.name(c.name + "@" + c.host);
  auto& builtin = qos.wire_protocol().builtin;
  const auto& d = c.discovery;
  if (d.mode == "unicast") {
    if (builtin.metatrafficUnicastLocatorList.empty() || !builtin.metatrafficMulticastLocatorList.empty())
      throw DdsError("participant profile '" + c.participant_profile +
                     "' does not disable multicast discovery (needs a metatraffic unicast locator and no "
                     "multicast locator, e.g. magtensor_participant_unicast) but discovery is unicast");
    // Each peer at the well-known metatraffic unicast ports of participant ids 0..7
    // (RTPS: 7400 + 250 * domain + 10 + 2 * id): a host runs at most a handful of components.
    for (const auto& peer : d.peers)
      for (std::uint32_t id = 0; id < 8; ++id) {
        Locator_t l;
        IPLocator::setIPv4(l, peer);
        l.port = 7400 + 250 * static_cast<std::uint32_t>(c.domain) + 10 + 2 * id;
        builtin.initialPeersList.push_back(l);
      }
  } else if (d.mode == "server") {
    if (builtin.discovery_config.discoveryProtocol != eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT &&
        builtin.discovery_config.discoveryProtocol != eprosima::fastrtps::rtps::DiscoveryProtocol_t::SUPER_CLIENT)
      throw DdsError("participant profile '" + c.participant_profile +
                     "' is not a Discovery Server client (e.g. magtensor_participant_discovery_client) but "
                     "discovery is server");
    for (const auto& s : d.servers) {
      eprosima::fastdds::rtps::RemoteServerAttributes r;
      r.ReadguidPrefix(eprosima::fastdds::rtps::DEFAULT_ROS2_SERVER_GUIDPREFIX);
      r.guidPrefix.value[2] = static_cast<eprosima::fastrtps::rtps::octet>(s.id);  // `fastdds discovery -i ID`
      Locator_t l;
      IPLocator::setIPv4(l, s.address);
      l.port = static_cast<std::uint32_t>(s.port);
      r.metatrafficUnicastLocatorList.push_back(l);
      builtin.discovery_config.m_DiscoveryServers.push_back(r);
    }
  }
  return qos;
}
}  // namespace

Participant::Participant(const ComponentConfig& common)
    : domain_id_(common.domain), component_(common.name) {
  loadQosProfiles(common.qos_file);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  participant_ = factory->create_participant(common.domain, participantQos(common));
  if (participant_ == nullptr)
    throw DdsError("cannot create a DomainParticipant in domain " + std::to_string(common.domain) +
                   " from profile '" + common.participant_profile + "' (discovery " + common.discovery.mode + ")");
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("cannot create the publisher/subscriber of the participant in domain " +
                   std::to_string(common.domain));
  }
  std::string peers;
  for (const auto& p : common.discovery.peers) peers += (peers.empty() ? "" : ",") + p;
  for (const auto& s : common.discovery.servers)
    peers += (peers.empty() ? "" : ",") + std::to_string(s.id) + "@" + s.address + ":" + std::to_string(s.port);
  infoLog("participant_created").kv("domain", common.domain).kv("profile", common.participant_profile)
      .kv("participant", common.name + "@" + common.host).kv("discovery", common.discovery.mode)
      .kv("peers", peers);
}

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
