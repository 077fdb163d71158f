#include "grid_sim/app/GridSimCheckpoint.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/core/Error.h"

namespace gei::physics {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(GfmPhysics, name, island, tg_tied, p_kw, q_kvar, loss_kw, f_shift_hz, f_start_hz, f_hz,
                                   f_min_hz, f_max_hz, energy_kwh, soc, delivered_kwh, dp_kw, shift_step_hz,
                                   sim_nadir_hz, sim_rocof_hz_s, sim_rocof_window_hz_s, sim_qss_hz, pred_nadir_hz,
                                   pred_rocof_hz_s, pred_qss_hz, over_rating, rating_reason, p_phase_kw, q_phase_kvar)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(NodePhysics, bus, phase, v_pu, angle_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ViolationCounts, voltage, gfm_rating, frequency, rocof, qss, nadir, soc)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(StepPhysics, gfms, voltages, pv_kw, violations, tg_p_kw, tg_q_kvar, loss_kw, v_min_pu,
                                   v_max_pu, ac_converged, ac_iterations, ac_message, notes)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(FeederPhysics::GfmCarry, f_hz, p_m_kw, p_end_kw, phase_deg, energy_kwh, f_shift_hz,
                                   group, tg_tied)
}  // namespace gei::physics

namespace gei::gridsim {
namespace {
using nlohmann::json;

// NaN (no value) is written as null, which nlohmann's get<double> refuses: read it back.
json withNan(const std::vector<double>& v) {
  json j = json::array();
  for (double x : v) j.push_back(std::isfinite(x) || std::isinf(x) ? json(x) : json(nullptr));
  return j;
}
std::vector<double> withNanFrom(const json& j) {
  std::vector<double> v;
  for (const auto& x : j) v.push_back(x.is_null() ? std::nan("") : x.get<double>());
  return v;
}

json physicsSummaryJson(const PhysicsSummary& p) {
  return {{"max_rocof_hz_s", p.max_rocof_hz_s}, {"min_frequency_hz", p.min_frequency_hz},
          {"max_qss_deviation_hz", p.max_qss_deviation_hz}, {"v_min_pu", p.v_min_pu}, {"v_max_pu", p.v_max_pu},
          {"max_nadir_diff_hz", p.max_nadir_diff_hz}, {"max_rocof_diff_hz_s", p.max_rocof_diff_hz_s},
          {"any_voltage", p.any_voltage}, {"violations", p.violations},
          {"merged_at", p.merged_at ? json(*p.merged_at) : json(nullptr)}, {"ac_failures", p.ac_failures},
          {"mismatch", {p.mismatch_island_steps, p.mismatch_beyond_stated, p.mismatch_largest_kw, p.mismatch_largest_of_stated}}};
}

PhysicsSummary physicsSummaryFrom(const json& j) {
  PhysicsSummary p;
  j.at("max_rocof_hz_s").get_to(p.max_rocof_hz_s);
  j.at("min_frequency_hz").get_to(p.min_frequency_hz);
  j.at("max_qss_deviation_hz").get_to(p.max_qss_deviation_hz);
  j.at("v_min_pu").get_to(p.v_min_pu);
  j.at("v_max_pu").get_to(p.v_max_pu);
  j.at("max_nadir_diff_hz").get_to(p.max_nadir_diff_hz);
  j.at("max_rocof_diff_hz_s").get_to(p.max_rocof_diff_hz_s);
  j.at("any_voltage").get_to(p.any_voltage);
  j.at("violations").get_to(p.violations);
  if (!j.at("merged_at").is_null()) p.merged_at = j.at("merged_at").get<SimSeconds>();
  j.at("ac_failures").get_to(p.ac_failures);
  const auto& m = j.at("mismatch");
  m.at(0).get_to(p.mismatch_island_steps);
  m.at(1).get_to(p.mismatch_beyond_stated);
  m.at(2).get_to(p.mismatch_largest_kw);
  m.at(3).get_to(p.mismatch_largest_of_stated);
  return p;
}

json runJson(const RunState& r) {
  return {{"completed_step", r.completed_step}, {"run_id", r.run_id}, {"startup_s", r.startup_s},
          {"startup_since_launch_s", r.startup_since_launch_s},
          {"absent", r.absent}, {"last_p_kw", r.last_p_kw}, {"last_hello", r.last_hello},
          {"utility_alive", r.utility_alive}, {"f_shift", r.f_shift}, {"planned_p_kw", withNan(r.planned_p_kw)},
          {"stated_mismatch_kw", withNan(r.stated_mismatch_kw)},
          {"pv_cap_kw", r.pv_cap_kw}, {"gfm_trips", r.gfm_trips}, {"sync_closes_done", r.sync_closes_done},
          {"net_served_kwh", r.net_served_kwh}, {"plan_solve_s", r.plan_solve_s}, {"plan_gap", r.plan_gap},
          {"plan_repairs", r.plan_repairs}, {"plan_fallbacks", r.plan_fallbacks}, {"phase_step_s", r.phase_step_s},
          {"policy", r.policy}, {"physics_s", r.physics_s}, {"steps_wall_s", r.steps_wall_s},
          {"foreign_seen", r.foreign_seen}, {"second_utility_seen", r.second_utility_seen},
          {"switches_before", r.switches_before}, {"tg_before", r.tg_before}, {"absent_before", r.absent_before},
          {"restored_so_far_kwh", r.restored_so_far_kwh}, {"refused_so_far", r.refused_so_far},
          {"phys_sum", physicsSummaryJson(r.phys_sum)}};
}

RunState runFrom(const json& j) {
  RunState r;
  j.at("completed_step").get_to(r.completed_step);
  j.at("run_id").get_to(r.run_id);
  j.at("startup_s").get_to(r.startup_s);
  j.at("startup_since_launch_s").get_to(r.startup_since_launch_s);
  j.at("absent").get_to(r.absent);
  j.at("last_p_kw").get_to(r.last_p_kw);
  j.at("last_hello").get_to(r.last_hello);
  j.at("utility_alive").get_to(r.utility_alive);
  j.at("f_shift").get_to(r.f_shift);
  r.planned_p_kw = withNanFrom(j.at("planned_p_kw"));
  r.stated_mismatch_kw = withNanFrom(j.at("stated_mismatch_kw"));
  j.at("pv_cap_kw").get_to(r.pv_cap_kw);
  r.gfm_trips = j.at("gfm_trips");
  r.sync_closes_done = j.at("sync_closes_done");
  j.at("net_served_kwh").get_to(r.net_served_kwh);
  j.at("plan_solve_s").get_to(r.plan_solve_s);
  j.at("plan_gap").get_to(r.plan_gap);
  j.at("plan_repairs").get_to(r.plan_repairs);
  j.at("plan_fallbacks").get_to(r.plan_fallbacks);
  j.at("phase_step_s").get_to(r.phase_step_s);
  j.at("policy").get_to(r.policy);
  j.at("physics_s").get_to(r.physics_s);
  j.at("steps_wall_s").get_to(r.steps_wall_s);
  j.at("foreign_seen").get_to(r.foreign_seen);
  j.at("second_utility_seen").get_to(r.second_utility_seen);
  j.at("switches_before").get_to(r.switches_before);
  j.at("tg_before").get_to(r.tg_before);
  j.at("absent_before").get_to(r.absent_before);
  j.at("restored_so_far_kwh").get_to(r.restored_so_far_kwh);
  j.at("refused_so_far").get_to(r.refused_so_far);
  r.phys_sum = physicsSummaryFrom(j.at("phys_sum"));
  return r;
}
}  // namespace

void saveCheckpoint(const std::string& path, const GridSimCheckpoint& c) {
  const json j = {{"format", "gei grid_sim checkpoint 1"},
                  {"run", runJson(c.run)},
                  {"topology",
                   {{"closed", c.topology.closed}, {"tripped", c.topology.tripped}, {"served", c.topology.served},
                    {"tg_available", c.topology.tg_available}}},
                  {"physics",
                   {{"gfms", c.physics.gfms}, {"last_v", c.physics.last_v}, {"last", c.physics.last},
                    {"ac_failures", c.physics.ac_failures}}},
                  {"summary", c.summary}};
  const auto bytes = json::to_cbor(j);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw InputError(tmp + ": cannot write grid_sim's checkpoint");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot replace grid_sim's checkpoint (" + ec.message() + ")");
}

GridSimCheckpoint loadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || !std::filesystem::is_regular_file(path))
    throw InputError(path + ": no grid_sim checkpoint to resume from (it is written after each step of a run)");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    const json j = json::from_cbor(bytes);
    if (j.at("format") != "gei grid_sim checkpoint 1")
      throw InputError(path + ": format '" + j.at("format").dump() + "', expected 'gei grid_sim checkpoint 1'");
    GridSimCheckpoint c;
    c.run = runFrom(j.at("run"));
    const auto& t = j.at("topology");
    t.at("closed").get_to(c.topology.closed);
    t.at("tripped").get_to(c.topology.tripped);
    t.at("served").get_to(c.topology.served);
    t.at("tg_available").get_to(c.topology.tg_available);
    const auto& p = j.at("physics");
    p.at("gfms").get_to(c.physics.gfms);
    p.at("last_v").get_to(c.physics.last_v);
    p.at("last").get_to(c.physics.last);
    p.at("ac_failures").get_to(c.physics.ac_failures);
    c.summary = j.at("summary");
    return c;
  } catch (const json::exception& e) {
    throw InputError(path + ": not a readable grid_sim checkpoint: " + e.what());
  }
}

}  // namespace gei::gridsim
