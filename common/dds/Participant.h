#pragma once
// RAII owner of one DomainParticipant with its publisher, subscriber, topics and a
// WaitSet. Entities are created in DCPS order from the XML QoS profiles
// (data/dds/gei_qos.xml) and destroyed in reverse order (contained entities, then
// the participant), which avoids Fast DDS's segfault-at-exit.
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/TransportDescriptorInterface.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace gei::dds {

struct ParticipantOptions {
  int domain_id = 0;
  std::string name;      // shown in discovery; also this node's StepDone key
  std::string qos_file;  // XML profiles; loaded once per process
  // Replaces the profile's transports when set: tests put Fast DDS's lossy test transport
  // (test_UDPv4TransportDescriptor) here to show that a lost datagram is repaired.
  std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> transport = nullptr;
  // DDS Security: the folder make_security.sh wrote and the identity in it (default: name).
  // Empty: GEI_SECURITY_DIR and GEI_SECURITY_IDENTITY, if set; else no security.
  std::string security_dir = {};
  std::string identity = {};
  // Unicast-only discovery (no multicast, no Discovery Server): the peers' metatraffic
  // locators "address:port" and this participant's RTPS id, which fixes its own ports.
  // Empty / -1: GEI_DDS_PEERS ("a:p,a:p") and GEI_DDS_PARTICIPANT_ID, if set.
  std::vector<std::string> peers = {};
  int participant_id = -1;
};

// The metatraffic unicast port of RTPS participant `participant_id` in `domain_id` (the
// RTPS well-known ports: 7400 + 250 domain + 10 + 2 id).
int metatrafficPort(int domain_id, int participant_id);

class Participant {
 public:
  // Throws std::runtime_error naming what failed (profile file, participant creation).
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const std::string& name() const { return name_; }
  // How it discovers and whether it is secured, for the process's log: e.g. "unicast
  // discovery as RTPS participant 0 (2 peers), DDS Security as 'grid_sim'".
  const std::string& description() const { return description_; }
  // How long the others keep this participant without hearing from it (its profile's
  // leaseDuration): a peer silent for longer has been dropped by them.
  std::chrono::duration<double> lease() const { return lease_; }
  eprosima::fastdds::dds::DomainParticipant& domain() { return *participant_; }
  // The publisher / subscriber of a DDS partition ("" is the default one), created on first
  // use: a writer reaches only the readers of its partition.
  eprosima::fastdds::dds::Publisher& publisher(const std::string& partition = "");
  eprosima::fastdds::dds::Subscriber& subscriber(const std::string& partition = "");

  // The topic named after its type (one topic per type), registered on first use.
  template <class PubSubType>
  eprosima::fastdds::dds::Topic& topic(const std::string& topic_name) {
    auto it = topics_.find(topic_name);
    if (it != topics_.end()) return *it->second;
    eprosima::fastdds::dds::TypeSupport type(new PubSubType());
    return registerTopic(topic_name, type);
  }

  // Readers attach their status condition here; waitForData() wakes on any.
  void attach(eprosima::fastdds::dds::Condition& condition);
  void detach(eprosima::fastdds::dds::Condition& condition);
  // Blocks until a reader has data or the timeout passes. Returns true on data.
  bool waitForData(std::chrono::milliseconds timeout);

 private:
  eprosima::fastdds::dds::Topic& registerTopic(const std::string& topic_name,
                                               eprosima::fastdds::dds::TypeSupport& type);

  std::string name_;
  std::string description_;
  std::chrono::duration<double> lease_{0};
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Publisher*> publishers_;    // by partition
  std::map<std::string, eprosima::fastdds::dds::Subscriber*> subscribers_;  // by partition
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  eprosima::fastdds::dds::WaitSet waitset_;
};

}  // namespace gei::dds
