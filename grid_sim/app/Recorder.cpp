#include "grid_sim/app/Recorder.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <tuple>

namespace gei::gridsim {

Recorder::Recorder(const std::string& dir, const scenario::Scenario& s, std::optional<int> resume_through)
    : dir_(dir), s_(s), resume_through_(resume_through) {
  std::filesystem::create_directories(dir);
  csv_["clock"] = open("SimClock.csv", {"step", "time", "phase", "dt_s", "horizon", "total_steps", "absent_houses"});
  csv_["grid"] = open("GridState.csv", {"step", "time", "tg_available", "tg_connected", "served_houses"});
  csv_["switches"] = open("switches.csv", {"step", "time", "switch", "closed"});
  csv_["blocks"] = open("blocks.csv", {"step", "time", "block", "energized", "island"});
  csv_["gfm"] = open("gfm.csv", {"step", "time", "gfm", "p_kw", "q_kvar", "f_hz", "soc", "energy_kwh", "rocof_hz_s", "nadir_hz", "loss_kw"});
  csv_["voltages"] = open("voltages.csv", {"step", "time", "bus", "phase", "v_pu"});
  csv_["status"] = open("MeterStatus.csv", {"step", "time", "house_id", "energized", "voltage_pu"});
  csv_["range"] = open("FlexibilityRange.csv", {"step", "time", "house_id", "interval", "lower_kw", "upper_kw", "fallback"});
  csv_["dispatch"] = open("DispatchSignal.csv", {"step", "time", "house_id", "served", "interval", "p_ref_kw"});
  csv_["meter"] = open("MeterReading.csv", {"step", "time", "house_id", "p_kw", "q_kvar"});
  csv_["plan"] = open("ControlPlan.csv", {"step", "time", "policy", "fallback", "kind", "name", "value", "value2"});
  csv_["done"] = open("StepDone.csv", {"step", "phase", "participant", "ok", "note"});
  csv_["refused"] = open("refused_commands.csv", {"step", "time", "subject", "reason"});
  csv_["events"] = open("GridEvents.csv", {"step", "time", "houses_served", "gei_houses_served", "restored_kwh",
                                           "refused_commands", "absent_houses", "events"});
  csv_["houses"] = open("houses.csv", {"step", "time", "house", "gei", "served", "lower_kw", "upper_kw", "dispatch_kw", "meter_kw"});
}

void Recorder::recordEvents(const gei::msg::GridEvents& e) {
  std::string absent, events;
  for (int id : e.absent_houses()) absent += (absent.empty() ? "" : " ") + std::to_string(id);
  for (const auto& w : e.events()) events += std::string(events.empty() ? "" : "; ") + w.to_string();
  *csv_["events"] << e.step() << formatClock(e.sim_time_s()) << e.houses_served() << e.gei_houses_served() << e.restored_kwh()
                  << e.refused_commands() << absent << events;
  csv_["events"]->endRow();
  csv_["events"]->flush();
}

std::unique_ptr<io::CsvWriter> Recorder::open(const std::string& file, const std::vector<std::string>& header) {
  if (resume_through_) return std::make_unique<io::CsvWriter>(dir_ + "/" + file, header, *resume_through_);
  return std::make_unique<io::CsvWriter>(dir_ + "/" + file, header);
}

void Recorder::record(const StepRecord& r) {
  const auto t = formatClock(s_.stepTime(r.step));
  const int k = r.step;
  for (const auto& c : r.clocks) {
    std::string absent;
    for (int id : c.absent_houses()) absent += (absent.empty() ? "" : " ") + std::to_string(id);
    *csv_["clock"] << k << t << c.phase() << c.dt_s() << c.horizon() << c.total_steps() << absent;
    csv_["clock"]->endRow();
  }
  const auto& g = r.grid;
  *csv_["grid"] << k << t << g.tg_available() << g.tg_connected() << static_cast<int>(g.served_houses().size());
  csv_["grid"]->endRow();
  for (const auto& w : g.switches()) {
    *csv_["switches"] << k << t << w.name() << w.closed();
    csv_["switches"]->endRow();
  }
  for (const auto& b : g.blocks()) {
    *csv_["blocks"] << k << t << b.name() << b.energized() << b.island();
    csv_["blocks"]->endRow();
  }
  for (const auto& m : g.gfms()) {
    *csv_["gfm"] << k << t << m.name() << m.p_kw() << m.q_kvar() << m.f_hz() << m.soc() << m.energy_kwh()
                 << m.rocof_hz_s() << m.nadir_hz() << m.loss_kw();
    csv_["gfm"]->endRow();
  }
  for (const auto& v : g.voltages()) {
    *csv_["voltages"] << k << t << v.bus() << v.phase() << v.v_pu();
    csv_["voltages"]->endRow();
  }
  for (const auto& [id, st] : r.status) {
    *csv_["status"] << k << t << id << st.energized() << st.voltage_pu();
    csv_["status"]->endRow();
  }
  for (const auto& [id, rg] : r.ranges) {
    for (size_t j = 0; j < rg.lower_kw().size() && j < rg.upper_kw().size(); ++j) {
      *csv_["range"] << k << t << id << static_cast<int>(j + 1) << rg.lower_kw()[j] << rg.upper_kw()[j] << rg.fallback();
      csv_["range"]->endRow();
    }
  }
  for (const auto& [id, d] : r.dispatch) {
    for (size_t j = 0; j < d.p_ref_kw().size(); ++j) {
      *csv_["dispatch"] << k << t << id << d.served() << static_cast<int>(j + 1) << d.p_ref_kw()[j];
      csv_["dispatch"]->endRow();
    }
  }
  for (const auto& [id, m] : r.meter) {
    *csv_["meter"] << k << t << id << m.p_kw() << m.q_kvar();
    csv_["meter"]->endRow();
  }
  if (r.plan) {
    const auto& p = *r.plan;
    auto row = [&](const std::string& kind, const std::string& name, double v, double v2) {
      *csv_["plan"] << k << t << p.policy() << p.fallback() << kind << name << v << v2;
      csv_["plan"]->endRow();
    };
    row("solve", "", p.objective(), p.gap());  // solve wall time is kept out: runs compare equal
    for (const auto& c : p.switches()) row("switch", c.name(), c.close() ? 1 : 0, 0);
    for (const auto& sp : p.gfms()) row("gfm", sp.name(), sp.f_shift_hz(), sp.v_ref_pu());
    for (const auto& pv : p.pvs()) row("pv", pv.name(), pv.p_max_kw(), 0);
    for (int id : p.served_houses()) row("serve", std::to_string(id), 1, 0);
  }
  auto done = r.done;
  std::sort(done.begin(), done.end(), [](const auto& a, const auto& b) {
    return std::make_tuple(a.step(), a.phase(), a.participant()) <
           std::make_tuple(b.step(), b.phase(), b.participant());
  });
  for (const auto& d : done) {
    *csv_["done"] << d.step() << d.phase() << d.participant() << d.ok() << d.note();
    csv_["done"]->endRow();
  }
  for (const auto& [subject, reason] : r.refusals) {
    *csv_["refused"] << k << t << subject << reason;
    csv_["refused"]->endRow();
  }
  for (auto& [_, c] : csv_) c->flush();
}

void Recorder::recordHouses(const StepRecord& r, const std::vector<int>& gei_houses,
                            const std::vector<int>& served) {
  const auto t = formatClock(s_.stepTime(r.step));
  for (const auto& h : s_.houses) {
    const bool gei = std::binary_search(gei_houses.begin(), gei_houses.end(), h.id);
    const bool is_served = std::binary_search(served.begin(), served.end(), h.id);
    auto rg = r.ranges.find(h.id);
    auto dp = r.dispatch.find(h.id);
    auto m = r.meter.find(h.id);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    *csv_["houses"] << r.step << t << h.id << gei << is_served
                    << (rg != r.ranges.end() && !rg->second.lower_kw().empty() ? rg->second.lower_kw()[0] : nan)
                    << (rg != r.ranges.end() && !rg->second.upper_kw().empty() ? rg->second.upper_kw()[0] : nan)
                    << (dp != r.dispatch.end() && !dp->second.p_ref_kw().empty() ? dp->second.p_ref_kw()[0] : nan)
                    << (m != r.meter.end() ? m->second.p_kw() : nan);
    csv_["houses"]->endRow();
  }
  csv_["houses"]->flush();
}

}  // namespace gei::gridsim
