#include "magtensor/dds/participant.hpp"

#include <unistd.h>

#include <filesystem>
#include <set>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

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

std::vector<std::pair<std::string, std::string>> securityProperties(const ComponentConfig& c) {
  if (c.security_dir.empty()) return {};
  const std::string id = c.security_identity.empty() ? c.name : c.security_identity;
  // Names become permission and partition patterns: no pattern characters in them.
  for (const std::string* n : {&id, &c.name})
    if (n->find_first_of("*?[]\\") != std::string::npos)
      throw DdsError("DDS Security: name '" + *n + "' contains a pattern character (* ? [ ] \\)");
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

namespace rtps = eprosima::fastrtps::rtps;

// Remote participants and endpoints as discovered: only to name the remote side of a QoS
// event (an incompatible endpoint is never matched, so discovery is the only place it shows).
// Also logs each remote participant's discovery, departure and (DDS Security) authentication
// once: a pair of processes that never match shows where it stopped (never discovered, not
// authenticated, or authenticated without endpoint matches).
struct Participant::Discovery : fdds::DomainParticipantListener {
  void on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    const auto status = info.status;
    const std::string name = info.info.m_participantName.to_string();
    {
      std::lock_guard<std::mutex> l(mutex);
      const auto& prefix = info.info.m_guid.guidPrefix;
      if (status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
          status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT)
        names.erase(prefix);
      else
        names[prefix] = name;
    }
    const char* event = status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ? "participant_discovered"
                        : status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ? "participant_removed"
                        : status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT ? "participant_dropped"
                                                                                         : nullptr;
    if (event) infoLog(event).kv("remote", guidText(info.info.m_guid)).kv("name", name);
  }
  void onParticipantAuthentication(fdds::DomainParticipant*, rtps::ParticipantAuthenticationInfo&& info) override {
    const bool ok = info.status == rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT;
    (ok ? infoLog("participant_authenticated") : warnLog("participant_authentication_failed"))
        .kv("remote", guidText(info.guid));
  }
  static std::string guidText(const rtps::GUID_t& g) {
    std::ostringstream o;
    o << g.guidPrefix;
    return o.str();
  }
  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    const bool removed = info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER;
    endpoint(writers, info.info.topicName().to_string(), info.info.guid(), removed);
    std::lock_guard<std::mutex> l(mutex);
    if (removed) writer_partitions.erase(info.info.guid());
    else writer_partitions[info.info.guid()] = info.info.m_qos.m_partition.getNames();
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    endpoint(readers, info.info.topicName().to_string(), info.info.guid(),
             info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
  }
  void endpoint(std::map<std::string, std::set<rtps::GUID_t>>& m, const std::string& topic, const rtps::GUID_t& g,
                bool removed) {
    std::lock_guard<std::mutex> l(mutex);
    if (removed) m[topic].erase(g);
    else m[topic].insert(g);
  }
  mutable std::mutex mutex;
  std::map<rtps::GuidPrefix_t, std::string> names;
  std::map<std::string, std::set<rtps::GUID_t>> writers, readers;  // by topic
  std::map<rtps::GUID_t, std::vector<std::string>> writer_partitions;  // as the writer declared them
};

std::optional<std::string> Participant::statusWriterName(const fdds::InstanceHandle_t& handle) const {
  const rtps::GUID_t guid = rtps::iHandle2GUID(handle);
  std::lock_guard<std::mutex> l(discovery_->mutex);
  const auto it = discovery_->writer_partitions.find(guid);
  if (it == discovery_->writer_partitions.end() || it->second.size() != 1) return std::nullopt;
  const std::string& p = it->second.front();
  const std::string prefix = kStatusPartitionPrefix;
  if (p.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  return p.substr(prefix.size());
}

std::string Participant::describeRemote(const rtps::GUID_t& guid) const {
  std::ostringstream o;
  o << guid;
  std::lock_guard<std::mutex> l(discovery_->mutex);
  auto it = discovery_->names.find(guid.guidPrefix);
  if (it != discovery_->names.end()) o << " (" << it->second << ")";
  return o.str();
}

std::string Participant::unmatchedRemotes(const std::string& topic, bool writers,
                                          const std::set<rtps::GUID_t>& matched) const {
  std::vector<rtps::GUID_t> found;
  {
    std::lock_guard<std::mutex> l(discovery_->mutex);
    const auto& m = writers ? discovery_->writers : discovery_->readers;
    auto it = m.find(topic);
    if (it != m.end())
      for (const auto& g : it->second)
        if (!matched.count(g)) found.push_back(g);
  }
  std::string out;
  for (const auto& g : found) out += (out.empty() ? "" : ", ") + describeRemote(g);
  return out.empty() ? "not yet discovered" : out;
}

int Participant::readerHistoryDepth(const std::string& profile) {
  fdds::DataReaderQos q;
  if (subscriber_->get_datareader_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
    throw DdsError("no data_reader profile '" + profile + "' in the loaded QoS files");
  return q.history().kind == fdds::KEEP_LAST_HISTORY_QOS ? q.history().depth : q.resource_limits().max_samples;
}

namespace detail {

EndpointEvents::EndpointEvents(Participant& p, std::string topic, bool writer)
    : participant_(p),
      topic_(std::move(topic)),
      writer_(writer),
      deadline_(writer ? QosEvent::OfferedDeadlineMissed : QosEvent::RequestedDeadlineMissed, topic_),
      liveliness_lost_(QosEvent::LivelinessLost, topic_, std::chrono::seconds(1)),
      lost_(QosEvent::SampleLost, topic_, std::chrono::seconds(1)),
      rejected_(QosEvent::SampleRejected, topic_, std::chrono::seconds(1)),
      ack_(QosEvent::AckTimeout, topic_) {}

void EndpointEvents::matched(const fdds::InstanceHandle_t& remote, int change) {
  const rtps::GUID_t g = rtps::iHandle2GUID(remote);
  std::size_t n;
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (change > 0) matched_.insert(g);
    if (change < 0) matched_.erase(g);
    n = matched_.size();
  }
  // This side's view of the match: a reader may see a writer before the writer sees it (and a
  // VOLATILE writer delivers nothing to a reader it has not matched yet).
  if (change != 0)
    infoLog(change > 0 ? "endpoint_matched" : "endpoint_unmatched").kv("topic", topic_).kv("side", writer_ ? "writer" : "reader")
        .kv(writer_ ? "readers" : "writers", n).kv("remote", participant_.describeRemote(g));
}

int EndpointEvents::matchedCount() const {
  std::lock_guard<std::mutex> l(mutex_);
  return static_cast<int>(matched_.size());
}

std::string EndpointEvents::matchedRemotes() const {
  std::set<rtps::GUID_t> m;
  {
    std::lock_guard<std::mutex> l(mutex_);
    m = matched_;
  }
  std::string out;
  for (const auto& g : m) out += (out.empty() ? "" : ", ") + participant_.describeRemote(g);
  return out.empty() ? "none matched" : out;
}

void EndpointEvents::deadlineMissed(std::uint32_t n) {
  if (deadline_.open()) {  // inside an episode: count only (no string building per period)
    participant_.events().add(writer_ ? QosEvent::OfferedDeadlineMissed : QosEvent::RequestedDeadlineMissed,
                              topic_, n);
    return;
  }
  deadline_.event(participant_.events(), n, {{writer_ ? "readers" : "writers", matchedRemotes()}});
}

void EndpointEvents::incompatible(const fdds::IncompatibleQosStatus& s) {
  // One event per refused remote endpoint: each is logged.
  const QosEvent kind = writer_ ? QosEvent::OfferedIncompatibleQos : QosEvent::RequestedIncompatibleQos;
  std::set<rtps::GUID_t> m;
  {
    std::lock_guard<std::mutex> l(mutex_);
    m = matched_;
  }
  participant_.events().add(kind, topic_, s.total_count_change);
  warnLog(toString(kind)).kv("topic", topic_).kv("policy", qosPolicyName(s.last_policy_id))
      .kv("count", s.total_count).kv("remote", participant_.unmatchedRemotes(topic_, !writer_, m));
}

void EndpointEvents::livelinessLost(std::uint32_t n) {
  liveliness_lost_.event(participant_.events(), n, {{"readers", matchedRemotes()}});
}

void EndpointEvents::livelinessChanged(const fdds::LivelinessChangedStatus& s) {
  const std::string remote = participant_.describeRemote(rtps::iHandle2GUID(s.last_publication_handle));
  if (s.not_alive_count_change > 0) {
    participant_.events().add(QosEvent::LivelinessChanged, topic_, static_cast<std::uint64_t>(s.not_alive_count_change));
    warnLog("writer_not_alive").kv("topic", topic_).kv("remote", remote).kv("alive", s.alive_count)
        .kv("not_alive", s.not_alive_count);
  } else if (s.alive_count_change > 0 && s.not_alive_count_change < 0) {
    infoLog("writer_alive_again").kv("topic", topic_).kv("remote", remote).kv("alive", s.alive_count)
        .kv("not_alive", s.not_alive_count);
  }
}

void EndpointEvents::sampleLost(std::uint32_t n) {
  lost_.event(participant_.events(), n, {{"writers", matchedRemotes()}});
}

void EndpointEvents::sampleRejected(const fdds::SampleRejectedStatus& s) {
  const char* reason = s.last_reason == fdds::REJECTED_BY_INSTANCES_LIMIT ? "instances_limit"
                       : s.last_reason == fdds::REJECTED_BY_SAMPLES_LIMIT ? "samples_limit"
                       : s.last_reason == fdds::REJECTED_BY_SAMPLES_PER_INSTANCE_LIMIT ? "samples_per_instance_limit"
                                                                               : "not_rejected";
  rejected_.event(participant_.events(), s.total_count_change, {{"reason", reason}, {"writers", matchedRemotes()}});
}

void EndpointEvents::ackTimeout(std::uint64_t n, std::chrono::milliseconds waited) {
  ack_.event(participant_.events(), n, {{"waited_ms", std::to_string(waited.count())}, {"readers", matchedRemotes()}});
}

}  // namespace detail

Participant::Participant(int domain_id, const std::string& profile, const std::string& component_name,
                         const std::vector<std::pair<std::string, std::string>>& properties)
    : domain_id_(domain_id), component_(component_name), discovery_(std::make_unique<Discovery>()) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Discovery callbacks only: every endpoint status goes to the endpoint's own listener.
  if (properties.empty()) {
    participant_ = factory->create_participant_with_profile(domain_id, profile, discovery_.get(),
                                                            fdds::StatusMask::none());
  } else {  // the profile's QoS plus the given properties (DDS Security: securityProperties())
    fdds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsError("participant profile '" + profile + "' not found");
    for (const auto& [k, v] : properties) qos.properties().properties().emplace_back(k, v);
    participant_ = factory->create_participant(domain_id, qos, discovery_.get(), fdds::StatusMask::none());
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
      .kv("security", properties.empty() ? "off" : "on").kv("guid", Discovery::guidText(participant_->guid()));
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
  // DDS Security (deploy/security/README.md): on when the config names a security directory.
  for (const auto& [k, v] : securityProperties(c)) qos.properties().properties().emplace_back(k, v);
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
    : domain_id_(common.domain), component_(common.name), discovery_(std::make_unique<Discovery>()) {
  loadQosProfiles(common.qos_file);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // As above: discovery callbacks only.
  participant_ = factory->create_participant(common.domain, participantQos(common), discovery_.get(),
                                             fdds::StatusMask::none());
  if (participant_ == nullptr)
    throw DdsError("cannot create a DomainParticipant in domain " + std::to_string(common.domain) +
                   " from profile '" + common.participant_profile + "' (discovery " + common.discovery.mode + ")");
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!common.security_dir.empty() && publisher_ != nullptr && subscriber_ != nullptr) {
    // "Each component writes only its own status": its status writer goes in the partition of
    // its name, which only its identity's permissions grant (checked again by every reader
    // against the writer's signed permissions); readers take every partition and check that
    // the name in a status is its writer's (statusImpersonation()).
    status_topic_ = common.topic("status").name;
    fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
    pq.partition().push_back((kStatusPartitionPrefix + common.name).c_str());
    fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
    sq.partition().push_back("*");
    status_publisher_ = participant_->create_publisher(pq);
    status_subscriber_ = participant_->create_subscriber(sq);
    if (status_publisher_ == nullptr || status_subscriber_ == nullptr) {
      participant_->delete_contained_entities();
      factory->delete_participant(participant_);
      throw DdsError("cannot create the status publisher/subscriber (partition " + std::string(kStatusPartitionPrefix) +
                     common.name + ") in domain " + std::to_string(common.domain));
    }
  }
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
      .kv("peers", peers).kv("security", common.security_dir.empty() ? "off" : "on")
      .kv("guid", Discovery::guidText(participant_->guid()));  // what the peers' discovery lines name
}

Participant::~Participant() {
  // Publishers/Subscribers (writers, readers) are gone by now: they are declared after us.
  if (participant_ == nullptr) return;
  if (publisher_ != nullptr) participant_->delete_publisher(publisher_);
  if (subscriber_ != nullptr) participant_->delete_subscriber(subscriber_);
  if (status_publisher_ != nullptr) participant_->delete_publisher(status_publisher_);
  if (status_subscriber_ != nullptr) participant_->delete_subscriber(status_subscriber_);
  for (auto& [name, t] : topics_) participant_->delete_topic(t);
  // Anything left over (should be nothing) goes with the participant.
  participant_->delete_contained_entities();
  participant_->set_listener(nullptr);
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
