#include "dashboard/app/LiveFeed.h"

#include "common/dds/ClockPartitions.h"
#include "common/dds/Endpoints.h"
#include "common/dds/Participant.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::dashboard {

namespace {
using namespace gei::msg;

GridView gridView(const GridState& g) {
  GridView v;
  v.tg_available = g.tg_available();
  v.tg_connected = g.tg_connected();
  for (const auto& b : g.blocks()) v.blocks.push_back({b.name(), b.energized(), b.island()});
  for (const auto& w : g.switches()) v.switches.push_back({w.name(), w.closed()});
  for (const auto& m : g.gfms())
    v.gfms.push_back({m.name(), m.p_kw(), m.q_kvar(), m.f_hz(), m.soc(), m.energy_kwh(), m.rocof_hz_s(), m.nadir_hz(),
                      m.tripped()});
  v.served_houses.assign(g.served_houses().begin(), g.served_houses().end());
  return v;
}

PlanView planView(const ControlPlan& p) {
  PlanView v;
  v.policy = p.policy();
  v.fallback = p.fallback();
  v.solve_s = p.solve_s();
  v.gap = p.gap();
  v.objective = p.objective();
  v.repairs = p.repairs();
  return v;
}

EventsView eventsView(const GridEvents& e) {
  EventsView v;
  v.houses_served = e.houses_served();
  v.gei_houses_served = e.gei_houses_served();
  v.restored_kwh = e.restored_kwh();
  v.refused_commands = e.refused_commands();
  v.absent_houses.assign(e.absent_houses().begin(), e.absent_houses().end());
  for (const auto& w : e.events()) v.events.push_back(w.to_string());
  return v;
}

dds::ParticipantOptions participantOptions(const LiveOptions& o) {
  dds::ParticipantOptions p;
  p.domain_id = o.domain_id;
  p.name = "dashboard";
  p.qos_file = o.qos_file;
  p.security_dir = o.security_dir;
  p.identity = "observer";  // used only with DDS Security: the read-only grant
  return p;
}
}  // namespace

struct LiveFeed::Impl {
  Impl(const LiveOptions& o, DashboardModel& m)
      : participant(participantOptions(o)),
        clock_in(participant, "SimClock", dds::EndpointOptions::inPartition(dds::kUtilityClockPartition)),
        grid_in(participant, "GridState"),
        plan_in(participant, "ControlPlan"),
        events_in(participant, "GridEvents"),
        done_in(participant, "StepDone") {
    clock_in.onSamples([&m](std::vector<SimClock> all) {
      for (const auto& c : all) m.setClock(c.step(), c.sim_time_s(), c.phase());
    });
    grid_in.onSamples([&m](std::vector<GridState> all) {
      for (const auto& g : all) m.setGrid(g.step(), g.sim_time_s(), gridView(g));
    });
    plan_in.onSamples([&m](std::vector<ControlPlan> all) {
      for (const auto& p : all) m.setPlan(p.step(), planView(p));
    });
    events_in.onSamples([&m](std::vector<GridEvents> all) {
      for (const auto& e : all) m.setEvents(e.step(), e.sim_time_s(), eventsView(e));
    });
    done_in.onSamples([&m](std::vector<StepDone> all) {
      for (const auto& d : all) m.setStepDone(d.participant(), d.step(), d.phase(), d.ok(), d.note());
    });
  }
  // Declared in DCPS order: the participant goes last.
  dds::Participant participant;
  dds::Reader<SimClockPubSubType> clock_in;
  dds::Reader<GridStatePubSubType> grid_in;
  dds::Reader<ControlPlanPubSubType> plan_in;
  dds::Reader<GridEventsPubSubType> events_in;
  dds::Reader<StepDonePubSubType> done_in;
};

LiveFeed::LiveFeed(const LiveOptions& options, DashboardModel& model)
    : impl_(std::make_unique<Impl>(options, model)) {}

LiveFeed::~LiveFeed() = default;

}  // namespace gei::dashboard
