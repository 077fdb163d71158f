// The participant really gets the repo's QoS profile (Fast DDS's factory default would
// silently add the shared-memory transport and its own lease times).
#include <gtest/gtest.h>

#include "common/dds/Participant.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {
constexpr int kDomain = 173;
const std::string kQos = "data/dds/gei_qos.xml";
}  // namespace

TEST(dds_Participant, UsesTheProfilesUdpTransportAndLeaseNotTheFactoryDefault) {
  gei::dds::Participant p({kDomain, "house_1", kQos});
  const auto qos = p.domain().get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.leaseDuration.seconds, 10);
  EXPECT_DOUBLE_EQ(p.lease().count(), 10.0) << "the lease a house compares its silences with";
  EXPECT_EQ(qos.name().to_string(), "house_1");
}

TEST(dds_Participant, AFixedPortInsideTheEphemeralRangeIsRefused) {
  std::ifstream range("/proc/sys/net/ipv4/ip_local_port_range");
  int lo = 0, hi = 0;
  if (!(range >> lo >> hi)) GTEST_SKIP() << "no ephemeral port range to check against";
  const int domain = (lo - 7400) / 250 + 1;  // its ports start inside the range
  if (domain > 232 || gei::dds::metatrafficPort(domain, 0) > hi) GTEST_SKIP() << "no domain's ports in " << lo << "-" << hi;
  gei::dds::ParticipantOptions o{domain, "house_1", kQos};
  o.participant_id = 0;
  o.peers = {"127.0.0.1:7410"};
  try {
    gei::dds::Participant p(o);
    FAIL() << "a participant on domain " << domain << " was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ephemeral port range"), std::string::npos) << e.what();
  }
}

// A restarted Discovery Server comes back under the next server id (Participant.cpp says
// why): a client lists every id it may meet, each with the GUID prefix of its id.
TEST(dds_Participant, ListsEveryDiscoveryServerIdItIsGiven) {
  ::setenv("GEI_DISCOVERY_SERVER", "127.0.0.1:11999", 1);
  ::setenv("GEI_DISCOVERY_SERVER_IDS", "0,1", 1);
  {
    gei::dds::Participant p({kDomain, "house_1", kQos});
    const auto& servers = p.domain().get_qos().wire_protocol().builtin.discovery_config.m_DiscoveryServers;
    ASSERT_EQ(servers.size(), 2u);
    std::vector<std::string> prefixes;
    for (const auto& s : servers) {
      std::ostringstream text;
      text << s.guidPrefix;
      prefixes.push_back(text.str());
    }
    EXPECT_EQ(prefixes[0], "44.53.00.5f.45.50.52.4f.53.49.4d.41");
    EXPECT_EQ(prefixes[1], "44.53.01.5f.45.50.52.4f.53.49.4d.41");
  }
  ::setenv("GEI_DISCOVERY_SERVER_IDS", "0,one", 1);
  try {
    gei::dds::Participant p({kDomain, "house_1", kQos});
    FAIL() << "a participant with server ids '0,one' was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("GEI_DISCOVERY_SERVER_IDS='0,one'"), std::string::npos) << e.what();
  }
  ::unsetenv("GEI_DISCOVERY_SERVER_IDS");
  ::setenv("GEI_DISCOVERY_SERVER", "127.0.0.1:11999x", 1);  // a port is the whole rest
  try {
    gei::dds::Participant p({kDomain, "house_1", kQos});
    FAIL() << "a participant with server '127.0.0.1:11999x' was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("expected a port in 1-65535"), std::string::npos) << e.what();
  }
  ::unsetenv("GEI_DISCOVERY_SERVER");
}
