#include "utility_controller/mpc/MpcPolicy.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "common/core/Error.h"
#include "common/feeder/BusBlocks.h"
#include "common/feeder/DssParser.h"
#include "common/scenario/ScenarioLoader.h"
#include "common/dynamics/VsgAlgebra.h"
#include "utility_controller/lindist/LinDistModel.h"
#include "utility_controller/milp/BlackStartJson.h"
#include "utility_controller/milp/BlackStartPlanner.h"
#include "utility_controller/milp/FeederNetwork.h"
#include "utility_controller/mpc/PlanVerifier.h"

namespace gei::mpc {

namespace {
std::string lower(std::string v) {
  std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return v;
}
milp::PhaseSet phasesOf(const std::vector<int>& phases) {
  milp::PhaseSet p{};
  for (int ph : phases) p[ph - 1] = true;
  return p;
}
}  // namespace

std::optional<state::FlexRange> heldRange(const milp::BlackStartPlan& previous, const std::string& house_id,
                                          SimSeconds t0_s, int n) {
  if (previous.dt_s <= 0 || t0_s < previous.t0_s) return std::nullopt;
  const auto shift = static_cast<size_t>((t0_s - previous.t0_s) / previous.dt_s);
  for (const auto& h : previous.houses) {
    if (h.id != house_id || h.dispatch_kw.empty()) continue;
    state::FlexRange r;
    for (int j = 0; j < n; ++j) {
      // Past the previous horizon's end its last interval is repeated.
      const size_t at = std::min(shift + static_cast<size_t>(j), h.dispatch_kw.size() - 1);
      r.lower_kw.push_back(h.dispatch_kw[at]);
      r.upper_kw.push_back(h.dispatch_kw[at]);
    }
    return r;
  }
  return std::nullopt;
}

MpcPolicy::MpcPolicy(const scenario::Scenario& s, MpcOptions options, std::shared_ptr<spdlog::logger> log)
    : s_(s), options_(std::move(options)), log_(std::move(log)) {
  const auto feeder = feeder::loadDss(s.feeder_file);
  const auto ld = lindist::buildLinDistModel(feeder);
  milp::FeederRoles roles;
  std::vector<std::string> names;
  for (const auto& w : s.switches) {
    roles.switches.emplace_back(lower(w.name),
                                w.type == scenario::SwitchType::kSsw ? milp::SwitchKind::Ssw : milp::SwitchKind::Esw);
    names.push_back(lower(w.name));
  }
  for (const auto& g : s.gfms) roles.gfm_buses.push_back(g.bus);
  roles.tg_bus = lower(feeder.source.bus);  // the TG is the feeder's source
  auto blocks = feeder::computeBusBlocks(feeder, names);
  std::vector<std::pair<std::string, std::vector<std::string>>> labels;
  for (const auto& b : s.blocks) labels.emplace_back(b.name, b.buses);
  feeder::labelBlocks(feeder, blocks, labels);
  network_ = milp::networkFromLinDist(ld, blocks, roles);
  for (const auto& w : s.switches) {
    int idx = -1;
    for (size_t i = 0; i < network_.switches.size(); ++i)
      if (lower(network_.switches[i].name) == lower(w.name)) idx = static_cast<int>(i);
    if (idx < 0) throw InputError(s.feeder_file + ": switch " + w.name + " of the scenario is not in the feeder");
    switch_of_scenario_.push_back(idx);
  }
  for (const auto& b : s.blocks) {
    int idx = -1;
    for (size_t i = 0; i < network_.blocks.size(); ++i)
      if (network_.blocks[i].name == b.name) idx = static_cast<int>(i);
    if (idx < 0) throw InputError(s.feeder_file + ": block " + b.name + " of the scenario is not in the feeder");
    block_of_scenario_.push_back(idx);
  }
  // The scenario's transmission_grid section must name a bus of the source's block.
  for (size_t i = 0; i < network_.buses.size(); ++i)
    if (lower(network_.buses[i].name) == roles.tg_bus) tg_bus_ = static_cast<int>(i);
  if (tg_bus_ < 0) throw InputError(s.feeder_file + ": the feeder's source bus '" + feeder.source.bus + "' is not in the network");
  if (s.tg.block >= 0 && s.tg.block < static_cast<int>(block_of_scenario_.size()) &&
      network_.buses[tg_bus_].block != block_of_scenario_[s.tg.block])
    throw InputError("scenario transmission_grid.bus '" + s.tg.bus + "': expected a bus of the block of the feeder's source bus '" +
                     feeder.source.bus + "' (" + s.feeder_file + ")");
  for (const auto& g : s.gfms) {
    dynamics::VsgParams p;
    p.s_rated_kva = g.s_rated_kva;
    p.inertia_h_s = g.inertia_h_s;
    p.damping_pu = g.damping_pu;
    p.droop_pu = g.droop_pu;
    p.governor_tau_s = g.governor_tau_s;
    gamma_.push_back(dynamics::nadirFactorGamma(p));
  }
  if (!options_.snapshot_dir.empty()) std::filesystem::create_directories(options_.snapshot_dir);
  verify_limits_.frequency_min_hz = s.limits.frequency_min_hz;
  verify_limits_.frequency_max_hz = s.limits.frequency_max_hz;
  verify_limits_.qss_max_deviation_hz = s.limits.qss_max_deviation_hz;
  verify_limits_.nadir_max_deviation_hz = s.limits.nadir_max_deviation_hz;
  verify_limits_.rocof_hz_per_s = s.limits.rocof_hz_per_s;
  verify_limits_.tolerance = s.mpc.verify_tolerance;
  verify_limits_.mismatch = mismatchOf(s.mpc);
}

milp::BlackStartInput MpcPolicy::buildInput(const state::GridSnapshot& grid,
                                           const std::map<int, state::FlexRange>& ranges,
                                           const std::vector<std::vector<double>>& pv) const {
  milp::BlackStartInput in;
  in.horizon.n = s_.horizon;
  in.horizon.dt_s = s_.dt_s;
  in.horizon.t0_s = grid.time_s;
  in.network = network_;
  for (size_t i = 0; i < s_.switches.size(); ++i)
    in.network.switches[switch_of_scenario_[i]].closed_now = grid.switch_closed[i];
  for (size_t b = 0; b < s_.blocks.size(); ++b) {
    auto& nb = in.network.blocks[block_of_scenario_[b]];
    nb.energized_now = grid.block_energized[b];
    nb.island_now = grid.block_island[b];
  }
  auto busIndex = [&](const std::string& name) {
    for (size_t i = 0; i < in.network.buses.size(); ++i)
      if (lower(in.network.buses[i].name) == lower(name)) return static_cast<int>(i);
    throw InputError(s_.feeder_file + ": bus '" + name + "' of the scenario is not in the feeder");
  };
  for (size_t g = 0; g < s_.gfms.size(); ++g) {
    const auto& spec = s_.gfms[g];
    if (g < grid.gfms.size() && grid.gfms[g].tripped) continue;  // out of service: no source
    milp::Gfm m;
    m.name = spec.name;
    m.bus = busIndex(spec.bus);
    m.s_rated_kva = spec.s_rated_kva;
    m.e_max_kwh = spec.e_max_kwh;
    // The measured energy once grid_sim has reported one (0 is empty, not unknown).
    m.e_now_kwh = g < grid.gfms.size() ? std::clamp(grid.gfms[g].energy_kwh, 0.0, spec.e_max_kwh)
                                       : spec.soc_initial * spec.e_max_kwh;
    // The battery trips at soc_min (grid_sim); the plan keeps a reserve above it of one
    // interval at the capacity margin's share of the rating, against what the realized
    // output differs from the planned one (losses, house tracking).
    const double reserve_kwh = s_.mpc.capacity_margin * spec.s_rated_kva * static_cast<double>(s_.dt_s) / 3600.0;
    m.e_min_kwh = std::min(spec.e_max_kwh, spec.soc_min * spec.e_max_kwh + reserve_kwh);
    m.governor_tau_s = spec.governor_tau_s;
    m.h_s = spec.inertia_h_s;
    m.damping_pu = spec.damping_pu;
    m.droop_pu = spec.droop_pu;
    m.gamma = gamma_[g];
    m.v_ref_pu = spec.v_ref_pu;
    const double f_keep = 1.0 - s_.mpc.frequency_margin;  // constraint tightening, see MpcSpec
    m.rocof_max_hz_per_s = f_keep * s_.limits.rocof_hz_per_s;
    m.nadir_max_dev_hz = f_keep * s_.limits.nadir_max_deviation_hz;
    m.qss_max_dev_hz = f_keep * s_.limits.qss_max_deviation_hz;
    const double nom = 60.0;
    m.f_min_hz = nom - f_keep * (nom - s_.limits.frequency_min_hz);
    m.f_max_hz = nom + f_keep * (s_.limits.frequency_max_hz - nom);
    if (previous_)  // grid_sim keeps the last plan's shift until a new plan changes it
      for (const auto& pg : previous_->gfms)
        if (pg.name == spec.name && !pg.shift_hz.empty()) m.shift_now_hz = pg.shift_hz.front();
    m.syn_min_hz = -s_.limits.qss_max_deviation_hz;
    m.syn_max_hz = s_.limits.qss_max_deviation_hz;
    // The MILP's flows are lossless: its first step counts from the output less the
    // island's losses, or it takes every rise for smaller than it is by those losses.
    m.p_now_kw = g < grid.gfms.size() ? grid.gfms[g].p_kw - grid.gfms[g].loss_kw : 0.0;
    m.f_now_hz = g < grid.gfms.size() ? grid.gfms[g].f_hz : 60.0;
    in.gfms.push_back(m);
  }
  for (size_t i = 0; i < s_.pvs.size(); ++i) {
    milp::Pv p;
    p.name = s_.pvs[i].name;
    p.bus = busIndex(s_.pvs[i].bus);
    p.phases = in.network.buses[p.bus].phases;
    p.forecast_kw = pv[i];
    in.pvs.push_back(p);
  }
  for (const auto& h : s_.houses) {
    const bool served_now = std::binary_search(grid.served_houses.begin(), grid.served_houses.end(), h.id);
    auto it = ranges.find(h.id);
    std::optional<state::FlexRange> held;
    if (it == ranges.end()) {
      // No valid range. A house grid_sim serves now is load on the GFMs whether it is heard
      // or not: dropping it from the plan would be an unplanned load step (a lost range
      // writer broke the RoCoF limit so in a default run). It is planned at the previous plan's
      // dispatch for it; a house that is not served stays out.
      if (!served_now || !previous_) continue;
      held = heldRange(*previous_, std::to_string(h.id), grid.time_s, s_.horizon);
      if (!held) continue;
    }
    const state::FlexRange& range = held ? *held : it->second;
    milp::House m;
    m.id = std::to_string(h.id);
    m.bus = busIndex(h.bus);
    m.phases = phasesOf(h.phases);
    m.has_gei = scenario::hasGei(s_, h.id);
    if (m.has_gei) {
      m.lower_kw = range.lower_kw;
      m.upper_kw = range.upper_kw;
    } else {
      m.forecast_kw = range.lower_kw;  // a passive house's range is [forecast, forecast]
    }
    // Passive houses draw at pf 0.95 (tan(acos(0.95))); GEI houses' inverters supply
    // their reactive power, so their meters show unity power factor.
    m.kvar_per_kw = m.has_gei ? 0.0 : 0.329;
    m.picked_up_now = served_now;
    in.houses.push_back(m);
  }
  // Each GFM's share (by its droop, D + k_f) of its island's stated mismatch, from the
  // houses of the island's blocks (served now or not: the plan may pick them up in
  // interval 1); the plan check recomputes it with those the plan serves.
  {
    auto islandOf = [&](int bus) {
      const auto& b = in.network.blocks[in.network.buses[bus].block];
      return b.energized_now ? b.island_now : -1;
    };
    std::map<int, IslandHouses> houses;
    std::map<int, double> weight;
    for (const auto& h : in.houses) {
      if (islandOf(h.bus) < 0) continue;
      if (h.has_gei) ++houses[islandOf(h.bus)].gei_houses;
      else if (!h.forecast_kw.empty()) houses[islandOf(h.bus)].passive_forecast_sq_sum_kw2 += h.forecast_kw[0] * h.forecast_kw[0];
    }
    auto weightOf = [](const milp::Gfm& g) { return droopWeight(g.s_rated_kva, g.damping_pu, g.droop_pu); };
    for (const auto& g : in.gfms) weight[islandOf(g.bus)] += weightOf(g);
    for (auto& g : in.gfms) {
      const int isl = islandOf(g.bus);
      const double share = isl >= 0 && weight[isl] > 0 ? weightOf(g) / weight[isl] : 1.0;
      g.step_mismatch_kw = share * statedMismatchKw(verify_limits_.mismatch, isl >= 0 ? houses[isl] : IslandHouses{});
    }
  }
  in.tg.bus = tg_bus_;
  in.tg.s_rated_kva = s_.tg.s_rated_kva;
  for (int j = 0; j < s_.horizon; ++j) in.tg.available.push_back(grid.time_s + SimSeconds{j} * s_.dt_s >= s_.tg.returns_at_s);
  in.options.time_limit_s = options_.time_limit_s;
  in.options.rel_gap = options_.rel_gap;
  in.options.threads = options_.threads;
  in.options.capacity_fraction = 1.0 - s_.mpc.capacity_margin;
  return in;
}

state::PlanDecision MpcPolicy::plan(const state::GridSnapshot& grid, const std::map<int, state::FlexRange>& ranges,
                                    const std::vector<std::vector<double>>& pv) {
  const auto in = buildInput(grid, ranges, pv);
  std::string unheard;
  for (int id : grid.served_houses)
    if (!ranges.count(id)) unheard += " " + std::to_string(id);
  if (!unheard.empty())
    log_->warn("step {} mpc: served houses{} sent no range; {}", grid.step, unheard,
               previous_ ? "planned at the previous plan's dispatch for them" : "no previous plan to hold them at: not planned for");
  if (!options_.snapshot_dir.empty()) {
    milp::writeSnapshot(options_.snapshot_dir + "/step_" + std::to_string(grid.step) + ".json", in);
  }
  RepairOptions ro;
  ro.time_limit_s = options_.time_limit_s;
  const auto step = planVerified(in, previous_ ? &*previous_ : nullptr, verify_limits_, ro,
                                 [&](bool warn, const std::string& line) {
                                   if (warn)
                                     log_->warn("step {} mpc: {}", grid.step, line);
                                   else
                                     log_->info("step {} mpc: {}", grid.step, line);
                                 });
  const auto& result = step.result;
  const int repairs = step.repairs;
  MpcStepStats st;
  st.step = grid.step;
  st.solve_s = repairs > 0 ? step.seconds : result.outcome.time_s;
  st.gap = result.outcome.gap;
  st.status = result.plan.status;
  st.fallback = result.plan.source == milp::PlanSource::Fallback;
  st.rows = result.outcome.rows;
  st.columns = result.outcome.columns;
  st.binaries = result.outcome.integers;
  st.repairs = repairs;
  stats_.push_back(st);
  previous_ = result.plan;

  const auto first = result.plan.firstStep();
  state::PlanDecision d;
  d.fallback = st.fallback;
  d.gap = st.gap;
  d.objective = result.plan.objective;
  d.repairs = repairs;
  for (size_t i = 0; i < s_.switches.size(); ++i) {
    const auto& name = network_.switches[switch_of_scenario_[i]].name;
    for (const auto& [sw, closed] : first.switch_closed)
      if (sw == name && closed && !grid.switch_closed[i]) d.close_switches.push_back(s_.switches[i].name);
  }
  for (const auto& g : first.gfms) {
    d.gfms.push_back({g.name, 1.0, g.shift_hz, g.p_kw});
    // A bound only where the plan has outputs to hold it against (the fallback has none).
    for (const auto& v : step.verdict.gfms)
      if (v.name == g.name && v.island >= 0 && !st.fallback) d.gfms.back().mismatch_kw = v.mismatch_kw;
    for (const auto& spec : s_.gfms)
      if (spec.name == g.name) d.gfms.back().v_ref_pu = spec.v_ref_pu;
  }
  for (const auto& [name, kw] : first.pv_kw) d.pv_max_kw[name] = kw;
  for (const auto& h : first.houses) {
    if (!h.picked_up) continue;
    const int id = std::stoi(h.id);
    d.served_houses.push_back(id);
    d.dispatch_kw[id] = h.p_ref_kw;
  }
  std::sort(d.served_houses.begin(), d.served_houses.end());
  return d;
}

void MpcPolicy::saveCheckpoint(io::CheckpointWriter& w) const {
  w.put("mpc.has_previous", previous_.has_value());
  // One line of JSON (dump() escapes line breaks); doubles round-trip exactly.
  if (previous_) w.put("mpc.previous_plan", milp::planToJson(*previous_).dump());
}

void MpcPolicy::restoreCheckpoint(const io::CheckpointReader& r) {
  if (!r.flag("mpc.has_previous")) {
    previous_.reset();
    return;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(r.text("mpc.previous_plan"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(r.origin() + ": mpc.previous_plan is not JSON: " + e.what());
  }
  previous_ = milp::planFromJson(j, r.origin() + ": mpc.previous_plan");
}

}  // namespace gei::mpc
