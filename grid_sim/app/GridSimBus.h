#pragma once
// grid_sim's topics: its participant (and one per group of houses with unicast discovery,
// HouseParticipants.h), what it writes and what it reads. Every subscription is queued on
// Fast DDS's receive thread and rings `bell`, on which the run's thread sleeps.
#include <memory>
#include <string>
#include <vector>

#include "common/dds/ClockPartitions.h"
#include "common/dds/DispatchLog.h"
#include "common/dds/Endpoints.h"
#include "common/dds/HouseParticipants.h"
#include "common/dds/SampleQueue.h"
#include "common/dds/WriterGate.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::gridsim {

struct GridSimBus {
  GridSimBus(const dds::ParticipantOptions& me, const std::vector<int>& house_ids)
      : participant(me),
        houses(participant, me, house_ids),
        clock_to_utility(participant, "SimClock", dds::EndpointOptions::inPartition(dds::kUtilityClockPartition)),
        grid_out(participant, "GridState"),
        events_out(participant, "GridEvents"),
        status_out(houses.ofHouse(), "MeterStatus", house_ids),
        done_in(bell, participant, "StepDone"),
        house_done_in(bell, houses.ofHouse(), "StepDone", house_ids),
        meter_in(bell, houses.ofHouse(), "MeterReading", house_ids),
        plan_in(bell, participant, "ControlPlan"),
        range_in(bell, houses.ofHouse(), "FlexibilityRange", house_ids),
        dispatch_log_in(bell, participant, "DispatchLog"),
        plan_gate(std::make_shared<dds::SingleParticipantGate>()),
        dispatch_gate(std::make_shared<dds::SingleParticipantGate>()) {
    // Each group's houses hear the clock from that group's participant.
    for (auto* p : houses.all())
      clock_to_houses.push_back(std::make_unique<dds::Writer<msg::SimClockPubSubType>>(
          *p, "SimClock", dds::EndpointOptions::inPartition(dds::kHouseClockPartition)));
    // Plans and the dispatches' log from one utility at a time (a restarted one is taken).
    plan_in.reader().setGate(plan_gate);
    dispatch_log_in.reader().setGate(dispatch_gate);
  }

  // The clock to the utility, and to the houses when they hear its phase (ClockPartitions.h).
  void publishClock(const msg::SimClock& c) {
    clock_to_utility.write(c);
    if (dds::housesHearPhase(c.phase()))
      for (auto& w : clock_to_houses) w->write(c);
  }
  // The participant whose plans or dispatches were refused last (a second utility).
  std::string lastRefusedUtility() const {
    const std::string last = plan_gate->lastRefused();
    return last.empty() ? dispatch_gate->lastRefused() : last;
  }
  // Samples refused from a second utility, and samples on a house's topic under another
  // house's id (both dropped by the readers).
  int secondUtilitySamples() const {
    return plan_gate->refused() + dispatch_gate->refused();
  }
  int foreignSamples() {
    return meter_in.reader().foreignSamples() + range_in.reader().foreignSamples() +
           house_done_in.reader().foreignSamples();
  }

  dds::Participant participant;
  dds::HouseParticipants houses;
  std::vector<std::unique_ptr<dds::Writer<msg::SimClockPubSubType>>> clock_to_houses;
  dds::Writer<msg::SimClockPubSubType> clock_to_utility;
  dds::Writer<msg::GridStatePubSubType> grid_out;
  dds::Writer<msg::GridEventsPubSubType> events_out;
  dds::HouseWriter<msg::MeterStatusPubSubType> status_out;
  dds::Doorbell bell;  // declared before the readers that ring it
  // The hubs' StepDone, and each house's on its own topic (what a house writes is its own).
  dds::QueuedReader<dds::Reader<msg::StepDonePubSubType>> done_in;
  dds::QueuedReader<dds::AllHousesReader<msg::StepDonePubSubType>> house_done_in;
  dds::QueuedReader<dds::AllHousesReader<msg::MeterReadingPubSubType>> meter_in;
  dds::QueuedReader<dds::Reader<msg::ControlPlanPubSubType>> plan_in;
  // The recorder's own subscriptions: what the houses and the utility tell each other
  // (the dispatches as the utility's copy of what it sent, DispatchLog).
  dds::QueuedReader<dds::AllHousesReader<msg::FlexibilityRangePubSubType>> range_in;
  dds::QueuedReader<dds::Reader<msg::DispatchLogPubSubType>> dispatch_log_in;
  std::shared_ptr<dds::SingleParticipantGate> plan_gate;
  std::shared_ptr<dds::SingleParticipantGate> dispatch_gate;
};

}  // namespace gei::gridsim
