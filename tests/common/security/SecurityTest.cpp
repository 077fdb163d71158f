// DDS Security as the launchers set it up (launch_scripts/make_security.sh, unicast
// discovery): what each identity may create, and that a participant without a
// certificate, or with one from another CA, neither receives nor is heard. Over real UDP
// (in-process delivery off: between participants of one process Fast DDS would hand
// samples over in memory).
#include <gtest/gtest.h>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "common/dds/Endpoints.h"
#include "idl/GeiTopicsPubSubTypes.h"

using namespace std::chrono;
using gei::dds::EndpointOptions;
using gei::dds::houseTopic;
using gei::dds::Participant;
using gei::dds::ParticipantOptions;
using Range = gei::msg::FlexibilityRangePubSubType;

namespace {

constexpr int kDomain = 63;  // unicast ports below the ephemeral range
const std::string kQos = "data/dds/gei_qos.xml";
const std::string kScenario = "tests/data/scenarios/five_houses.yaml";  // houses 38, 50, 59, 90, 99

std::string makeSecurity(const std::string& dir) {
  const std::string cmd = "launch_scripts/make_security.sh " + kScenario + " " + dir + " --bin " GEI_BIN_DIR " > /dev/null";
  return std::system(cmd.c_str()) == 0 ? std::string{} : "make_security.sh failed: " + cmd;
}

class security_Dds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    using eprosima::fastrtps::xmlparser::XMLProfileManager;
    auto settings = XMLProfileManager::library_settings();
    settings.intraprocess_delivery = eprosima::fastrtps::IntraprocessDeliveryType::INTRAPROCESS_OFF;
    XMLProfileManager::library_settings(settings);
    const auto base = std::filesystem::temp_directory_path() / ("gei_sec_test_" + std::to_string(::getpid()));
    dir_ = (base / "run").string();
    rogue_ = (base / "rogue").string();  // the same names, another CA
    setup_error_ = makeSecurity(dir_);
    if (setup_error_.empty()) setup_error_ = makeSecurity(rogue_);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(std::filesystem::path(dir_).parent_path()); }
  void SetUp() override { ASSERT_EQ(setup_error_, ""); }

  // Participant `id` (0..5) of the test; every one announces itself to all six.
  static std::unique_ptr<Participant> make(const std::string& name, int id, const std::string& security_dir) {
    ParticipantOptions o;
    o.domain_id = kDomain;
    o.name = name;
    o.qos_file = kQos;
    o.security_dir = security_dir;
    o.participant_id = id;
    for (int k = 0; k < 6; ++k) o.peers.push_back("127.0.0.1:" + std::to_string(gei::dds::metatrafficPort(kDomain, k)));
    return std::make_unique<Participant>(o);
  }
  static gei::msg::FlexibilityRange range(int house, double value) {
    gei::msg::FlexibilityRange r;
    r.house_id(house);
    r.step(0);
    r.lower_kw({value});
    r.upper_kw({value + 1});
    return r;
  }

  static inline std::string dir_, rogue_, setup_error_;
};

template <class Pred>
bool eventually(Pred pred, steady_clock::duration timeout) {
  const auto end = steady_clock::now() + timeout;
  while (steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(50));
  }
  return pred();
}

TEST_F(security_Dds, AHouseMayWriteOnlyItsOwnTopicsAndReadOnlyItsOwn) {
  auto house = make("house_38", 2, dir_);
  const auto own = EndpointOptions::profileOf("FlexibilityRange");
  EXPECT_NO_THROW(gei::dds::Writer<Range>(*house, houseTopic("FlexibilityRange", 38), own));
  EXPECT_NO_THROW(gei::dds::Reader<gei::msg::DispatchSignalPubSubType>(*house, houseTopic("DispatchSignal", 38),
                                                                        EndpointOptions::profileOf("DispatchSignal")));
  // Another house's topics and the utility's plan: refused when the entity is created.
  EXPECT_THROW(gei::dds::Writer<Range>(*house, houseTopic("FlexibilityRange", 50), own), std::runtime_error);
  EXPECT_THROW(gei::dds::Reader<gei::msg::DispatchSignalPubSubType>(*house, houseTopic("DispatchSignal", 50),
                                                                     EndpointOptions::profileOf("DispatchSignal")),
               std::runtime_error);
  EXPECT_THROW(gei::dds::Reader<Range>(*house, houseTopic("FlexibilityRange", 50), own), std::runtime_error);
  EXPECT_THROW(gei::dds::Writer<gei::msg::ControlPlanPubSubType>(*house, "ControlPlan"), std::runtime_error);
  EXPECT_THROW(gei::dds::Reader<gei::msg::GridStatePubSubType>(*house, "GridState"), std::runtime_error);
  EXPECT_THROW(gei::dds::Reader<gei::msg::GridEventsPubSubType>(*house, "GridEvents"), std::runtime_error);
}

TEST_F(security_Dds, TheObserverReadsAggregatesAndNoHouseTopic) {
  auto observer = make("observer", 5, dir_);
  EXPECT_NO_THROW(gei::dds::Reader<gei::msg::GridStatePubSubType>(*observer, "GridState"));
  EXPECT_NO_THROW(gei::dds::Reader<gei::msg::ControlPlanPubSubType>(*observer, "ControlPlan"));
  EXPECT_NO_THROW(gei::dds::Reader<gei::msg::GridEventsPubSubType>(*observer, "GridEvents"));
  for (const std::string topic : {"FlexibilityRange", "MeterReading", "MeterStatus", "DispatchSignal"}) {
    SCOPED_TRACE(topic);
    EXPECT_THROW(gei::dds::Reader<Range>(*observer, houseTopic(topic, 38), EndpointOptions::profileOf("FlexibilityRange")),
                 std::runtime_error);
  }
  EXPECT_THROW(gei::dds::Writer<gei::msg::GridStatePubSubType>(*observer, "GridState"), std::runtime_error);
}

TEST_F(security_Dds, NoCertificateOrAnotherCaIsNeitherHeardNorHearing) {
  auto utility = make("utility", 1, dir_);
  auto house = make("house_38", 2, dir_);
  auto plain = make("house_38", 3, "");     // no security at all
  // Valid-looking identities from another CA: a house that writes, a utility that reads.
  auto rogue = make("house_38", 4, rogue_);
  auto rogue_utility = make("utility", 5, rogue_);
  const auto profile = EndpointOptions::profileOf("FlexibilityRange");
  const std::string topic = houseTopic("FlexibilityRange", 38);
  gei::dds::Reader<Range> at_utility(*utility, topic, profile);
  gei::dds::Writer<Range> from_house(*house, topic, profile);
  gei::dds::Writer<Range> from_plain(*plain, topic, profile);
  gei::dds::Writer<Range> from_rogue(*rogue, topic, profile);
  gei::dds::Reader<Range> at_plain(*plain, topic, profile);
  gei::dds::Reader<Range> at_rogue(*rogue_utility, topic, profile);

  // The authenticated house is heard (the control: matching works at all).
  std::vector<gei::msg::FlexibilityRange> got, plain_got, rogue_got;
  auto everyoneWritesAndReads = [&] {
    from_house.write(range(38, 1.5));
    from_plain.write(range(38, 666.0));
    from_rogue.write(range(38, 777.0));
    for (auto& s : at_utility.takeAll()) got.push_back(s);
    for (auto& s : at_plain.takeAll()) plain_got.push_back(s);
    for (auto& s : at_rogue.takeAll()) rogue_got.push_back(s);
    return !got.empty();
  };
  ASSERT_TRUE(eventually(everyoneWritesAndReads, seconds(30))) << "the authenticated house's range never reached the utility";
  // A few more seconds of everyone writing: the intruders' samples are never taken, and
  // they never hear the house.
  eventually([&] { return !everyoneWritesAndReads(); }, seconds(4));
  // (The intruders do hear their own writers: the plain participant itself, and the two
  // rogue identities, which trust each other's CA. Never the run's house.)
  for (const auto& s : got) EXPECT_EQ(s.lower_kw().front(), 1.5) << "the utility took an intruder's sample";
  for (const auto& s : plain_got) EXPECT_NE(s.lower_kw().front(), 1.5) << "a participant without a certificate heard the house";
  for (const auto& s : rogue_got) EXPECT_NE(s.lower_kw().front(), 1.5) << "a participant of another CA heard the house";
  EXPECT_EQ(from_house.matched(), 1);  // the utility's reader only
  EXPECT_EQ(at_utility.matched(), 1);  // the house's writer only
}

TEST_F(security_Dds, AMissingFileIsNamed) {
  try {
    make("house_1234", 2, dir_);
    FAIL() << "a participant without files was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("house_1234/cert.pem"), std::string::npos) << e.what();
  }
}

}  // namespace
