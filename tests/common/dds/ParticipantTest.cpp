// The participant really gets the repo's QoS profile (Fast DDS's factory default would
// silently add the shared-memory transport and its own lease times).
#include <gtest/gtest.h>

#include "common/dds/Endpoints.h"
#include "common/dds/Participant.h"
#include "idl/GeiTopicsPubSubTypes.h"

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

// The topics houses read through HouseReader: their writers must filter, or every house
// receives every house's samples (measured: 7,225 MeterStatus datagrams a step).
TEST(dds_Participant, PerHouseWritersFilterOnTheWriterSide) {
  gei::dds::Participant p({kDomain, "grid_sim", kQos});
  gei::dds::Writer<gei::msg::MeterStatusPubSubType> status(p, "MeterStatus");
  gei::dds::Writer<gei::msg::DispatchSignalPubSubType> dispatch(p, "DispatchSignal");
  EXPECT_TRUE(status.filtersOnWriterSide());
  EXPECT_TRUE(dispatch.filtersOnWriterSide());
}
