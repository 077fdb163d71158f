// The participant really gets the repo's QoS profile (Fast DDS's factory default would
// silently add the shared-memory transport and its own lease times).
#include <gtest/gtest.h>

#include "common/dds/Participant.h"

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
  EXPECT_EQ(qos.name().to_string(), "house_1");
}
