#include "common/dds/Participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "common/core/WholeInt.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>

#include <stdexcept>

namespace gei::dds {

using namespace eprosima::fastdds::dds;

namespace {
const std::string kParticipantProfile = "gei_participant";
// Profiles are process-wide in Fast DDS; load the file once.
void loadProfilesOnce(const std::string& file) {
  static std::mutex mutex;
  static std::string loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded == file) return;
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot load DDS QoS profiles from '" + file +
                             "' (expected a Fast DDS XML profiles file)");
  }
  loaded = file;
}
const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != 0 ? v : nullptr;
}

std::vector<std::string> splitCommas(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!part.empty()) out.push_back(part);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// GEI_DISCOVERY_SERVER=host:port (set by the launcher) makes this participant a client
// of the Fast DDS Discovery Server there, with server id 0 or, with
// GEI_DISCOVERY_SERVER_IDS=0,1,..., any of those ids (`fast-discovery-server -i ID`; its
// GUID prefix carries the id). The launchers give a restarted server the next id: a client
// keeps the last sequence number it took from a server dropped by lease, so a server back
// under the same GUID, counting from 1 again, had its endpoint announcements ignored until
// its count passed the old one (a restarted house's readers unknown to a hub for 50 s).
void useDiscoveryServer(DomainParticipantQos& qos, const std::string& address, const std::string& ids) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos) {
    throw std::runtime_error("GEI_DISCOVERY_SERVER='" + address + "': expected host:port");
  }
  const std::string host = address.substr(0, colon);
  const int port = wholeInt(address.substr(colon + 1)).value_or(-1);
  if (port <= 0 || port > 65535) {
    throw std::runtime_error("GEI_DISCOVERY_SERVER='" + address + "': expected a port in 1-65535");
  }
  eprosima::fastrtps::rtps::Locator_t locator;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, host);
  locator.port = static_cast<uint32_t>(port);
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  for (const auto& text : splitCommas(ids)) {
    const int id = wholeInt(text).value_or(-1);
    if (id < 0 || id > 255)
      throw std::runtime_error("GEI_DISCOVERY_SERVER_IDS='" + ids + "': expected server ids 0-255 separated by commas");
    char prefix[40];
    // The GUID prefix `fast-discovery-server -i ID` uses.
    std::snprintf(prefix, sizeof prefix, "44.53.%02x.5f.45.50.52.4f.53.49.4d.41", id);
    eprosima::fastrtps::rtps::RemoteServerAttributes server;
    server.ReadguidPrefix(prefix);
    server.metatrafficUnicastLocatorList.push_back(locator);
    discovery.m_DiscoveryServers.push_back(server);
  }
  if (discovery.m_DiscoveryServers.empty())
    throw std::runtime_error("GEI_DISCOVERY_SERVER_IDS='" + ids + "': no server id in it");
}

// GEI_DDS_INTERFACE=ADDRESS[,ADDRESS...] (set by multinode.sh) binds the profile's UDPv4
// transports to those interfaces only (the profile has no shared memory, which would let
// two network namespaces of one machine talk around their links); the first is the
// participant's own address. A node whose participants talk to each other needs its
// loopback in the list too: Fast DDS 2.9 turns a peer's address that is local into
// 127.0.0.1 and then filters that out, so participants of one node (and the Discovery
// Server's clients on its node) never match without it (eProsima/Fast-DDS#3733). A node
// whose peers are all elsewhere (the houses') leaves it out: Fast DDS tries every datagram
// on each bound socket, and the loopback one refuses (EINVAL) each send to another node.
//
// GEI_DDS_ADDRESS=ADDRESS (multinode.sh, node 0) names the participant's own address without
// binding: the hubs' node talks to itself as well as to its link, and with its loopback in
// the white list Fast DDS 2.9 sent every datagram to another node on the loopback socket
// too, where it failed (EINVAL): 1,900 failed sends a step by grid_sim at 340 houses. In a
// network namespace that holds only its link and its loopback, an unbound socket reaches
// exactly what the two bound ones did, with one send per datagram.
std::vector<std::string> interfaceAddresses(const std::string& list) {
  std::vector<std::string> out;
  for (const auto& address : splitCommas(list)) {
    eprosima::fastrtps::rtps::Locator_t probe;
    if (!eprosima::fastrtps::rtps::IPLocator::setIPv4(probe, address) ||
        eprosima::fastrtps::rtps::IPLocator::toIPv4string(probe) != address) {
      throw std::runtime_error("GEI_DDS_INTERFACE='" + list + "': '" + address +
                               "' is not an IPv4 address (expected e.g. 10.213.0.2 or 10.213.0.1,127.0.0.1)");
    }
    out.push_back(address);
  }
  return out;
}

void bindToInterfaces(DomainParticipantQos& qos, const std::vector<std::string>& addresses) {
  bool bound = false;
  for (auto& t : qos.transport().user_transports) {
    auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t);
    if (!udp) continue;
    auto mine = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(*udp);
    mine->interfaceWhiteList = addresses;
    t = mine;
    bound = true;
  }
  if (!bound || qos.transport().use_builtin_transports)
    throw std::runtime_error("GEI_DDS_INTERFACE is set but the QoS profile's transports are not UDPv4 alone");
}

// DDS Security's builtin plugins with the files of make_security.sh: DIR/ca.pem (identity
// and permissions CA), DIR/governance.p7s, DIR/<identity>/{cert.pem,key.pem,permissions.p7s}.
void useSecurity(DomainParticipantQos& qos, const std::string& dir, const std::string& identity) {
  const std::string mine = dir + "/" + identity;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"ca", dir + "/ca.pem"},
      {"governance", dir + "/governance.p7s"},
      {"certificate", mine + "/cert.pem"},
      {"private key", mine + "/key.pem"},
      {"permissions", mine + "/permissions.p7s"}};
  for (const auto& [what, path] : files) {
    if (FILE* f = std::fopen(path.c_str(), "r")) {
      std::fclose(f);
    } else {
      throw std::runtime_error("DDS Security for '" + identity + "': cannot read its " + what + " '" + path +
                               "' (launch_scripts/make_security.sh writes them)");
    }
  }
  auto& p = qos.properties();
  p.properties().emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.properties().emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + files[0].second);
  p.properties().emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + files[2].second);
  p.properties().emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + files[3].second);
  p.properties().emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.properties().emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + files[0].second);
  p.properties().emplace_back("dds.sec.access.builtin.Access-Permissions.governance", "file://" + files[1].second);
  p.properties().emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + files[4].second);
  p.properties().emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

eprosima::fastrtps::rtps::Locator_t ipv4Locator(const std::string& address, int port, const std::string& what) {
  eprosima::fastrtps::rtps::Locator_t l;
  if (!eprosima::fastrtps::rtps::IPLocator::setIPv4(l, address) ||
      eprosima::fastrtps::rtps::IPLocator::toIPv4string(l) != address || port <= 0 || port > 65535) {
    throw std::runtime_error(what + ": expected an IPv4 address and a port in 1-65535, got '" + address + ":" +
                             std::to_string(port) + "'");
  }
  l.port = static_cast<uint32_t>(port);
  return l;
}

// A fixed port inside the machine's ephemeral range (net.ipv4.ip_local_port_range) can be
// taken by any socket's random port first; Fast DDS then listens elsewhere and the peers'
// announcements to the fixed port are lost, so that some pairs never match (seen at
// domain 152: one to six of 85 houses unmatched in two of ten secured runs).
void checkOutsideEphemeralRange(int port, int domain_id) {
  std::ifstream range("/proc/sys/net/ipv4/ip_local_port_range");
  int lo = 0, hi = 0;
  if (!(range >> lo >> hi) || port < lo || port > hi) return;
  const int highest_domain = (lo - 1 - (7400 + 10 + 2 * 119 + 1)) / 250;
  throw std::runtime_error("unicast discovery on domain " + std::to_string(domain_id) + " listens on port " +
                           std::to_string(port) + ", inside this machine's ephemeral port range " + std::to_string(lo) +
                           "-" + std::to_string(hi) + " (net.ipv4.ip_local_port_range), where any socket may take it: "
                           "use a domain id from 0 to " + std::to_string(highest_domain));
}

// Simple discovery by unicast only: announcements go to the peers' locators, this
// participant listens on its own address at the well-known port of its id, no multicast.
void useUnicastDiscovery(DomainParticipantQos& qos, int domain_id, int participant_id,
                         const std::vector<std::string>& peers, const std::string& own_address) {
  if (participant_id < 0 || participant_id > 119)
    throw std::runtime_error("unicast discovery: the participant id must be in 0..119, got " + std::to_string(participant_id));
  auto& b = qos.wire_protocol().builtin;
  b.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE;
  b.discovery_config.use_SIMPLE_EndpointDiscoveryProtocol = true;
  b.initialPeersList.clear();
  for (const auto& peer : peers) {
    const auto colon = peer.rfind(':');
    int port = -1;
    try {
      port = colon == std::string::npos ? -1 : std::stoi(peer.substr(colon + 1));
    } catch (...) {
      port = -1;
    }
    b.initialPeersList.push_back(ipv4Locator(peer.substr(0, colon), port, "GEI_DDS_PEERS entry '" + peer + "'"));
  }
  // The metatraffic port and the user-data port after it.
  checkOutsideEphemeralRange(metatrafficPort(domain_id, participant_id) + 1, domain_id);
  checkOutsideEphemeralRange(metatrafficPort(domain_id, participant_id), domain_id);
  b.metatrafficMulticastLocatorList.clear();
  b.metatrafficUnicastLocatorList.clear();
  b.metatrafficUnicastLocatorList.push_back(
      ipv4Locator(own_address, metatrafficPort(domain_id, participant_id), "this participant's metatraffic locator"));
  qos.wire_protocol().participant_id = participant_id;
}

}  // namespace

int metatrafficPort(int domain_id, int participant_id) { return 7400 + 250 * domain_id + 10 + 2 * participant_id; }

Participant::Participant(const ParticipantOptions& options) : name_(options.name) {
  loadProfilesOnce(options.qos_file);
  auto* factory = DomainParticipantFactory::get_instance();
  // By name: the factory's default QoS ignores the file's default profile (builtin UDP+SHM).
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS QoS file '" + options.qos_file + "' has no participant profile '" +
                             kParticipantProfile + "'");
  }
  qos.name(options.name);
  if (options.transport) {
    qos.transport().user_transports = {options.transport};
    qos.transport().use_builtin_transports = false;
  }
  std::string own_address = "127.0.0.1";
  if (const char* address = env("GEI_DDS_ADDRESS"); address != nullptr) {
    if (env("GEI_DDS_INTERFACE") != nullptr)
      throw std::runtime_error("GEI_DDS_ADDRESS and GEI_DDS_INTERFACE are both set: choose one");
    const auto addresses = interfaceAddresses(address);
    if (addresses.size() != 1)
      throw std::runtime_error("GEI_DDS_ADDRESS='" + std::string(address) + "': expected one IPv4 address");
    own_address = addresses.front();
  }
  if (const char* nic = env("GEI_DDS_INTERFACE"); nic != nullptr) {
    const auto addresses = interfaceAddresses(nic);
    if (addresses.empty()) throw std::runtime_error("GEI_DDS_INTERFACE='" + std::string(nic) + "': no address in it");
    own_address = addresses.front();
    if (!options.transport) bindToInterfaces(qos, addresses);
  }
  auto peers = options.peers;
  if (const char* p = env("GEI_DDS_PEERS"); peers.empty() && p != nullptr) peers = splitCommas(p);
  int id = options.participant_id;
  if (const char* p = env("GEI_DDS_PARTICIPANT_ID"); id < 0 && p != nullptr) {
    try {
      id = std::stoi(p);
    } catch (...) {
      throw std::runtime_error(std::string("GEI_DDS_PARTICIPANT_ID='") + p + "': expected an integer in 0..119");
    }
  }
  if (!peers.empty() || id >= 0) {
    if (env("GEI_DISCOVERY_SERVER") != nullptr)
      throw std::runtime_error("GEI_DDS_PEERS and GEI_DISCOVERY_SERVER are both set: choose one way of discovery");
    useUnicastDiscovery(qos, options.domain_id, id, peers, own_address);
    description_ = "unicast discovery as RTPS participant " + std::to_string(id) + " (" + std::to_string(peers.size()) + " peers)";
  } else if (const char* ds = env("GEI_DISCOVERY_SERVER")) {
    const char* ids = env("GEI_DISCOVERY_SERVER_IDS");
    useDiscoveryServer(qos, ds, ids != nullptr ? ids : "0");
    description_ = std::string("Discovery Server ") + ds;
  } else {
    description_ = "simple discovery";
  }
  std::string security_dir = options.security_dir;
  std::string identity = options.identity;
  if (const char* d = env("GEI_SECURITY_DIR"); security_dir.empty() && d != nullptr) {
    security_dir = d;
    if (const char* i = env("GEI_SECURITY_IDENTITY"); identity.empty() && i != nullptr) identity = i;
  }
  if (!security_dir.empty()) {
    useSecurity(qos, security_dir, identity.empty() ? options.name : identity);
    description_ += ", DDS Security as '" + (identity.empty() ? options.name : identity) + "'";
  } else {
    description_ += ", no DDS Security";
  }
  const auto& lease = qos.wire_protocol().builtin.discovery_config.leaseDuration;
  lease_ = std::chrono::duration<double>(lease.seconds + lease.nanosec * 1e-9);
  participant_ = factory->create_participant(static_cast<DomainId_t>(options.domain_id), qos);
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant '" + options.name + "' on domain " +
                             std::to_string(options.domain_id) +
                             (security_dir.empty() ? std::string{}
                                                   : " (DDS Security from " + security_dir +
                                                         ": a certificate, key or signed document was refused; "
                                                         "Fast DDS says why on standard output)"));
  }
}

namespace {
// The publisher or subscriber of `partition` in `made`, created on first use.
template <class Entity, class Qos, class Create>
Entity& ofPartition(std::map<std::string, Entity*>& made, const std::string& partition, Qos qos, Create create,
                    const std::string& what) {
  if (auto it = made.find(partition); it != made.end()) return *it->second;
  if (!partition.empty()) qos.partition().push_back(partition.c_str());
  Entity* e = create(qos);
  if (e == nullptr) throw std::runtime_error("cannot create " + what + " (partition '" + partition + "')");
  return *(made[partition] = e);
}
}  // namespace

Publisher& Participant::publisher(const std::string& partition) {
  return ofPartition(publishers_, partition, PUBLISHER_QOS_DEFAULT,
                     [this](const PublisherQos& q) { return participant_->create_publisher(q); },
                     "a publisher for '" + name_ + "'");
}

Subscriber& Participant::subscriber(const std::string& partition) {
  return ofPartition(subscribers_, partition, SUBSCRIBER_QOS_DEFAULT,
                     [this](const SubscriberQos& q) { return participant_->create_subscriber(q); },
                     "a subscriber for '" + name_ + "'");
}

Participant::~Participant() {
  // Conditions belong to readers that are deleted below; empty the WaitSet first.
  std::vector<Condition*> attached;
  waitset_.get_conditions(attached);
  for (auto* c : attached) waitset_.detach_condition(*c);
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Topic& Participant::registerTopic(const std::string& topic_name, TypeSupport& type) {
  // Types match by name: no TypeObject is generated (idl/CMakeLists.txt), and none may be
  // announced (a Discovery Server, which has none of our types, segfaulted in Fast DDS 2.9
  // building a DynamicType from one with sequences of structs, e.g. GridState).
  type->auto_fill_type_object(false);
  type->auto_fill_type_information(false);
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register DDS type for topic " + topic_name);
  }
  Topic* t = participant_->create_topic(topic_name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("cannot create DDS topic " + topic_name);
  topics_[topic_name] = t;
  return *t;
}

void Participant::attach(Condition& condition) { waitset_.attach_condition(condition); }
void Participant::detach(Condition& condition) { waitset_.detach_condition(condition); }

bool Participant::waitForData(std::chrono::milliseconds timeout) {
  ConditionSeq active;
  const auto ms = timeout.count();
  eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ms / 1000),
                                   static_cast<uint32_t>((ms % 1000) * 1000000));
  return waitset_.wait(active, d) == ReturnCode_t::RETCODE_OK && !active.empty();
}

}  // namespace gei::dds
