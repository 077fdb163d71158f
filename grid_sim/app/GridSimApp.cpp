#include "grid_sim/app/GridSimApp.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>

#include "common/core/ExitCode.h"
#include "common/dds/Endpoints.h"
#include "common/lockstep/StepBarrier.h"
#include "common/scenario/ScenarioLoader.h"
#include "gei_agent/house/DayProfiles.h"
#include "grid_sim/app/Recorder.h"
#include "grid_sim/app/RunSummary.h"
#include "grid_sim/core/IslandBalance.h"
#include "grid_sim/core/Topology.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::gridsim {

using namespace std::chrono;
using namespace gei::msg;
using lockstep::StepBarrier;

namespace {
std::string houseName(int id) { return "house_" + std::to_string(id); }
const std::string kUtility = "utility";

int houseOf(const std::string& participant) {
  if (participant.rfind("house_", 0) != 0) return -1;
  try {
    return std::stoi(participant.substr(6));
  } catch (...) {
    return -1;
  }
}
}  // namespace

GridSimApp::GridSimApp(const runtime::NodeOptions& options, scenario::Scenario scenario,
                       std::shared_ptr<spdlog::logger> log)
    : options_(options), scenario_(std::move(scenario)), log_(std::move(log)) {}

int GridSimApp::run(const std::atomic<bool>& stop) {
  const auto wall_start = steady_clock::now();
  const auto& s = scenario_;
  const auto profiles = house::loadDayProfiles(s.profiles_dir);
  const auto gei_houses = scenario::geiHouses(s);

  dds::Participant participant({options_.domain_id, "grid_sim", options_.qos_file});
  dds::Writer<SimClockPubSubType> clock_out(participant, "SimClock");
  dds::Writer<GridStatePubSubType> grid_out(participant, "GridState");
  dds::Writer<MeterStatusPubSubType> status_out(participant, "MeterStatus");
  dds::Reader<StepDonePubSubType> done_in(participant, "StepDone");
  dds::Reader<MeterReadingPubSubType> meter_in(participant, "MeterReading");
  dds::Reader<ControlPlanPubSubType> plan_in(participant, "ControlPlan");
  // The recorder's own subscriptions: what the houses and the utility tell each other.
  dds::Reader<FlexibilityRangePubSubType> range_in(participant, "FlexibilityRange");
  dds::Reader<DispatchSignalPubSubType> dispatch_in(participant, "DispatchSignal");

  Recorder recorder(options_.out_dir.empty() ? "results" : options_.out_dir, s);
  RunSummary summary(s);
  Topology topology(s);
  IslandBalance balance(s);

  std::set<int> absent;         // houses declared missing at a barrier deadline
  bool utility_alive = true;
  std::map<int, StepRecord> records;  // by step
  StepBarrier barrier;

  auto record = [&](int k) -> StepRecord& {
    auto& r = records[k];
    r.step = k;
    return r;
  };
  // Takes every waiting sample, validates it, keeps it by step, and feeds the barrier.
  auto pump = [&] {
    for (auto& d : done_in.takeAll()) {
      if (d.step() >= 0) record(d.step()).done.push_back(d);
      if (!barrier.stepDone(d.participant(), d.step(), d.phase(), d.ok()))
        log_->debug("ignored StepDone {} step {} phase {}", d.participant(), d.step(), d.phase());
    }
    for (auto& m : meter_in.takeAll()) {
      if (s.house(m.house_id()) == nullptr || !std::isfinite(m.p_kw()) || !std::isfinite(m.q_kvar())) {
        log_->warn("MeterReading rejected (house {}, step {}): unknown house or non-finite value",
                   m.house_id(), m.step());
        continue;
      }
      record(m.step()).meter[m.house_id()] = m;
      barrier.sample(houseName(m.house_id()), m.step());
    }
    for (auto& p : plan_in.takeAll()) {
      record(p.step()).plan = p;
      barrier.sample(kUtility, p.step());
    }
    for (auto& r : range_in.takeAll())
      if (s.house(r.house_id()) != nullptr) record(r.step()).ranges[r.house_id()] = r;
    for (auto& d : dispatch_in.takeAll())
      if (s.house(d.house_id()) != nullptr) record(d.step()).dispatch[d.house_id()] = d;
  };
  auto liveHouses = [&] {
    std::vector<std::string> names;
    for (const auto& h : s.houses)
      if (!absent.count(h.id)) names.push_back(houseName(h.id));
    return names;
  };
  // Waits for the barrier; returns false on stop. Declares missing houses absent.
  auto await = [&](int k, int phase, std::vector<std::string> expected, bool needs_sample, double deadline_s) {
    barrier.begin(k, phase, expected, needs_sample, lockstep::Clock::now() + duration_cast<lockstep::Clock::duration>(duration<double>(deadline_s)));
    // Samples that arrived before the barrier began still count.
    if (needs_sample) {
      auto& r = record(k);
      for (const auto& [id, _] : r.meter) barrier.sample(houseName(id), k);
      if (r.plan) barrier.sample(kUtility, k);
    }
    for (const auto& d : record(k).done) barrier.stepDone(d.participant(), d.step(), d.phase(), d.ok());
    while (!stop.load()) {
      pump();
      const auto st = barrier.poll(lockstep::Clock::now());
      if (st == StepBarrier::State::kComplete) return true;
      if (st == StepBarrier::State::kTimedOut) {
        for (const auto& m : barrier.missing()) {
          log_->error("step {} phase {}: {} missing at the deadline ({}); going on without it", k, phase,
                      m.participant, m.reason);
          const int id = houseOf(m.participant);
          if (id >= 0) {
            absent.insert(id);
            summary.absent(id, k, "missing at phase " + std::to_string(phase) + ": " + m.reason);
          } else if (m.participant == kUtility) {
            utility_alive = false;
          }
        }
        return true;
      }
      participant.waitForData(milliseconds(50));
    }
    return false;
  };
  auto publishClock = [&](int k, int phase) {
    SimClock c;
    c.step(k);
    c.sim_time_s(s.stepTime(std::max(k, 0)));
    c.dt_s(s.dt_s);
    c.horizon(s.horizon);
    c.phase(phase);
    c.total_steps(s.steps());
    c.absent_houses(std::vector<int32_t>(absent.begin(), absent.end()));
    clock_out.write(c);
    if (k >= 0) record(k).clocks.push_back(c);
  };

  // Start-up: every participant says it is ready (its entities exist).
  std::vector<std::string> everyone = liveHouses();
  everyone.push_back(kUtility);
  log_->info("waiting for {} participants (deadline {:.0f} s)", everyone.size(), s.runtime.startup_deadline_s);
  const auto t_start = steady_clock::now();
  if (!await(-1, 0, everyone, false, s.runtime.startup_deadline_s)) return kExitInterrupted;
  const double startup_s = duration<double>(steady_clock::now() - t_start).count();
  log_->info("all participants ready after {:.2f} s ({} absent)", startup_s, absent.size());

  std::vector<double> f_shift(s.gfms.size(), 0.0);
  double net_served_kwh = 0;
  double phase_s[5] = {0, 0, 0, 0, 0};
  std::string policy;
  for (int k = 0; k < s.steps() && !stop.load(); ++k) {
    const auto t_k = s.stepTime(k);
    topology.setTgAvailable(t_k >= s.tg.returns_at_s);
    auto& rec = record(k);

    // 1. The state at the start of the step.
    GridState g;
    g.step(k);
    g.sim_time_s(t_k);
    g.tg_available(topology.tgAvailable());
    g.tg_connected(topology.tgConnected());
    for (size_t i = 0; i < s.switches.size(); ++i) {
      SwitchState w;
      w.name(s.switches[i].name);
      w.closed(topology.switchClosed(static_cast<int>(i)));
      g.switches().push_back(w);
    }
    for (size_t b = 0; b < s.blocks.size(); ++b) {
      BlockState bs;
      bs.name(s.blocks[b].name);
      bs.energized(topology.blockEnergized(static_cast<int>(b)));
      bs.island(topology.island(static_cast<int>(b)));
      g.blocks().push_back(bs);
    }
    for (size_t i = 0; i < s.gfms.size(); ++i) {
      const auto& st = balance.gfms()[i];
      GfmState m;
      m.name(s.gfms[i].name);
      m.p_kw(st.p_kw);
      m.q_kvar(st.q_kvar);
      m.f_hz(st.f_hz);
      m.energy_kwh(st.energy_kwh);
      m.soc(st.energy_kwh / s.gfms[i].e_max_kwh);
      m.rocof_hz_s(st.rocof_hz_s);
      m.nadir_hz(st.nadir_hz);
      g.gfms().push_back(m);
    }
    const auto served_before = topology.servedHouses();
    g.served_houses(std::vector<int32_t>(served_before.begin(), served_before.end()));
    grid_out.write(g);
    rec.grid = g;

    // 2. Ranges.
    auto tp = steady_clock::now();
    publishClock(k, 2);
    if (!await(k, 2, liveHouses(), false, s.runtime.phase_deadline_s)) break;
    phase_s[2] += duration<double>(steady_clock::now() - tp).count();

    // 3. Plan.
    tp = steady_clock::now();
    publishClock(k, 3);
    if (utility_alive && !await(k, 3, {kUtility}, true, s.runtime.plan_deadline_s)) break;
    phase_s[3] += duration<double>(steady_clock::now() - tp).count();
    if (rec.plan) {
      const auto& p = *rec.plan;
      policy = p.policy();
      std::vector<std::string> closes;
      for (const auto& c : p.switches()) {
        if (c.close()) closes.push_back(c.name());
        else rec.refusals.push_back({c.name(), "opening a switch is not part of black start"});
      }
      for (const auto& r : topology.closeSwitches(closes)) rec.refusals.push_back({r.subject, r.reason});
      std::vector<int> pickups;
      for (int id : p.served_houses()) {
        if (absent.count(id)) rec.refusals.push_back({"house " + std::to_string(id), "house absent"});
        else pickups.push_back(id);
      }
      for (const auto& r : topology.pickUp(pickups)) rec.refusals.push_back({r.subject, r.reason});
      for (const auto& sp : p.gfms())
        for (size_t i = 0; i < s.gfms.size(); ++i)
          if (s.gfms[i].name == sp.name() && std::isfinite(sp.f_shift_hz())) f_shift[i] = sp.f_shift_hz();
    } else {
      log_->warn("step {}: no ControlPlan; keeping the present state", k);
    }
    for (const auto& [subject, reason] : rec.refusals) log_->warn("step {}: refused {}: {}", k, subject, reason);
    summary.refused(static_cast<int>(rec.refusals.size()));

    // Which houses are energized during this step.
    for (const auto& h : s.houses) {
      MeterStatus ms;
      ms.house_id(h.id);
      ms.step(k);
      ms.energized(topology.houseServed(h.id));
      ms.voltage_pu(ms.energized() ? 1.0 : 0.0);
      status_out.write(ms);
      rec.status[h.id] = ms;
    }

    // 4. Operation.
    tp = steady_clock::now();
    publishClock(k, 4);
    if (!await(k, 4, liveHouses(), true, s.runtime.phase_deadline_s)) break;
    phase_s[4] += duration<double>(steady_clock::now() - tp).count();

    // 5. What happens during the step.
    std::map<int, std::pair<double, double>> meter;
    for (const auto& [id, m] : rec.meter)
      if (!absent.count(id)) meter[id] = {m.p_kw(), m.q_kvar()};
    std::vector<double> pv_kw;
    for (const auto& pv : s.pvs) pv_kw.push_back(pvAvailableKw(pv, profiles.ghiWm2(t_k)));
    balance.advance(topology, meter, pv_kw, f_shift, s.dt_s);
    // Restored load: energy the grid delivered to served houses (a house exporting
    // receives none); the signed net energy is kept beside it.
    double served_kwh = 0, net_kwh = 0;
    const auto served = topology.servedHouses();
    for (int id : served)
      if (meter.count(id)) {
        served_kwh += std::max(0.0, meter[id].first) * s.dt_s / 3600.0;
        net_kwh += meter[id].first * s.dt_s / 3600.0;
      }
    net_served_kwh += net_kwh;
    std::vector<bool> blocks(s.blocks.size()), switches(s.switches.size());
    for (size_t b = 0; b < blocks.size(); ++b) blocks[b] = topology.blockEnergized(static_cast<int>(b));
    for (size_t i = 0; i < switches.size(); ++i) switches[i] = topology.switchClosed(static_cast<int>(i));
    summary.step(k, blocks, switches, topology.tgConnected(), static_cast<int>(served.size()), served_kwh);

    // The recorder waits (briefly) for the ranges and dispatches of this step, which
    // travel between the other nodes, so that the files do not depend on timing.
    const auto rec_deadline = steady_clock::now() + seconds(5);
    while (steady_clock::now() < rec_deadline && !stop.load()) {
      pump();
      size_t expected_ranges = 0;
      for (const auto& h : s.houses) expected_ranges += absent.count(h.id) ? 0 : 1;
      if (rec.ranges.size() >= expected_ranges && (!utility_alive || rec.dispatch.size() >= s.houses.size())) break;
      participant.waitForData(milliseconds(20));
    }
    recorder.record(rec);
    recorder.recordHouses(rec, gei_houses, served);
    log_->info("step {}/{} {}: {} blocks energized, {} houses served, {:.1f} kWh", k + 1, s.steps(),
               formatClock(t_k), std::count(blocks.begin(), blocks.end(), true), served.size(), served_kwh);
    records.erase(k);
    if (s.runtime.pacing_s > 0) {
      const auto until = tp + duration_cast<steady_clock::duration>(duration<double>(s.runtime.pacing_s));
      while (steady_clock::now() < until && !stop.load()) std::this_thread::sleep_for(milliseconds(50));
    }
  }
  if (stop.load()) {
    log_->warn("interrupted; results so far are in {}", options_.out_dir);
    return kExitInterrupted;
  }
  publishClock(s.steps(), 0);
  summary.extra()["controller"] = policy;
  summary.extra()["net_served_energy_kwh"] = std::round(net_served_kwh * 1000.0) / 1000.0;
  // Wall-clock figures (not reproducible run to run) are kept together under "timing".
  summary.extra()["timing"] = {{"startup_s", startup_s},
                               {"phase_wall_s", {{"ranges", phase_s[2]}, {"plan", phase_s[3]}, {"operation", phase_s[4]}}}};
  const std::string out = options_.out_dir.empty() ? "results" : options_.out_dir;
  summary.write(out + "/summary.json", duration<double>(steady_clock::now() - wall_start).count());
  log_->info("run finished; summary in {}/summary.json", out);
  // Give reliable delivery of the final clock a moment before the participant goes.
  std::this_thread::sleep_for(milliseconds(500));
  return kExitOk;
}

}  // namespace gei::gridsim
