// A hub's participants for groups of houses (GEI_DDS_GROUPS): what the launch scripts write
// is read back exactly, a wrong layout is named, and each house's topics land on its group's
// participant, which discovers only the peers it was given.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>

#include "common/dds/Endpoints.h"
#include "common/dds/HouseParticipants.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace {
constexpr int kDomain = 64;  // unicast ports below the ephemeral range
const std::string kQos = "data/dds/gei_qos.xml";

std::string port(int id) { return "127.0.0.1:" + std::to_string(gei::dds::metatrafficPort(kDomain, id)); }

std::string errorOf(const std::string& text) {
  try {
    gei::dds::parseHouseGroups(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(dds_HouseParticipants, ParsesTheLaunchScriptsGroups) {
  const auto g = gei::dds::parseHouseGroups("2/38,50/127.0.0.1:7414,127.0.0.1:7416;4/59/10.0.0.2:7418");
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].participant_id, 2);
  EXPECT_EQ(g[0].houses, (std::vector<int>{38, 50}));
  EXPECT_EQ(g[0].peers, (std::vector<std::string>{"127.0.0.1:7414", "127.0.0.1:7416"}));
  EXPECT_EQ(g[1].participant_id, 4);
  EXPECT_EQ(g[1].houses, (std::vector<int>{59}));
  EXPECT_EQ(g[1].peers, (std::vector<std::string>{"10.0.0.2:7418"}));
}

TEST(dds_HouseParticipants, NamesWhatIsWrongInTheGroups) {
  EXPECT_NE(errorOf("2/38").find("expected ID/HOUSE"), std::string::npos) << errorOf("2/38");
  EXPECT_NE(errorOf("x/38/127.0.0.1:1").find("participant id 'x'"), std::string::npos);
  EXPECT_NE(errorOf("2/38,5a/127.0.0.1:1").find("house id '5a'"), std::string::npos);
  EXPECT_NE(errorOf("2//127.0.0.1:1").find("names no house"), std::string::npos);
  EXPECT_NE(errorOf("2/38/").find("names no peer"), std::string::npos);
}

TEST(dds_HouseParticipants, EveryHouseInExactlyOneGroupOfTheScenario) {
  gei::dds::Participant main({kDomain, "grid_sim", kQos});
  const gei::dds::ParticipantOptions base{kDomain, "grid_sim", kQos};
  auto layoutError = [&](std::vector<gei::dds::HouseGroup> groups) {
    try {
      gei::dds::HouseParticipants hp(main, base, {38, 50}, std::move(groups));
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(layoutError({{2, {38, 50, 99}, {port(9)}}}).find("house 99 is not in the scenario"), std::string::npos);
  EXPECT_NE(layoutError({{2, {38}, {port(9)}}}).find("house 50 is in no group"), std::string::npos);
  EXPECT_NE(layoutError({{2, {38, 50}, {port(9)}}, {3, {50}, {port(9)}}}).find("house 50 is in two groups"), std::string::npos);
}

TEST(dds_HouseParticipants, EachHousesTopicsOnItsGroupsParticipant) {
  gei::dds::Participant main({kDomain, "grid_sim", kQos});
  const gei::dds::ParticipantOptions base{kDomain, "grid_sim", kQos};
  // Group 0 (id 2) is told of house 38's participant (id 10); group 1 (id 3) of nobody there.
  gei::dds::HouseParticipants hp(main, base, {38, 50}, {{2, {38}, {port(10)}}, {3, {50}, {port(11)}}});
  ASSERT_EQ(hp.all().size(), 2u);
  EXPECT_EQ(&hp.of(38), hp.all()[0]);
  EXPECT_EQ(&hp.of(50), hp.all()[1]);
  EXPECT_EQ(hp.indexOf(50), 1);
  EXPECT_EQ(hp.of(38).name(), "grid_sim.g0");
  EXPECT_NE(hp.of(50).description().find("RTPS participant 3 (1 peers)"), std::string::npos) << hp.of(50).description();

  gei::dds::AllHousesReader<gei::msg::MeterReadingPubSubType> readings(hp.ofHouse(), "MeterReading", {38, 50});
  gei::dds::ParticipantOptions house_38{kDomain, "house_38", kQos};
  house_38.peers = {port(2)};
  house_38.participant_id = 10;
  gei::dds::Participant h38(house_38);
  gei::dds::Writer<gei::msg::MeterReadingPubSubType> out(h38, gei::dds::houseTopic("MeterReading", 38),
                                                         gei::dds::EndpointOptions::profileOf("MeterReading"));
  gei::msg::MeterReading m;
  m.house_id(38);
  m.step(3);
  std::vector<gei::msg::MeterReading> got;
  for (int i = 0; i < 100 && got.empty(); ++i) {
    out.write(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    got = readings.takeAll();
  }
  ASSERT_FALSE(got.empty()) << "house 38's reading never reached its group's participant";
  EXPECT_EQ(got.front().step(), 3);
  EXPECT_EQ(out.matched(), 1) << "matched by group 0's reader only";
}
