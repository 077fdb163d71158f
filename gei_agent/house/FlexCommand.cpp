#include "gei_agent/house/FlexCommand.h"

#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"
#include "gei_agent/house/GeiHouse.h"

namespace gei::house {
namespace {

nlohmann::json planJson(const HousePlan& p) {
  nlohmann::json j;
  j["net_kw"] = p.net_kw;
  j["room_temp_c"] = p.room_temp_c;
  j["hvac_setpoint_c"] = p.hvac_setpoint_c;
  j["hvac_heat_kw"] = p.hvac_heat_kw;
  j["hvac_kw"] = p.hvac_kw;
  j["battery_charge_kw"] = p.battery_charge_kw;
  j["battery_discharge_kw"] = p.battery_discharge_kw;
  j["battery_energy_kwh"] = p.battery_energy_kwh;
  j["pv_kw"] = p.pv_kw;
  j["load_kw"] = p.load_kw;
  j["pv_factor"] = p.pv_factor;
  j["load_factor"] = p.load_factor;
  return j;
}

}  // namespace

int runFlex(const FlexOptions& opt) {
  try {
    const SimSeconds t_k = parseClock(opt.at_hhmm, "--at");
    if (opt.dispatch != "none" && opt.dispatch != "lower" && opt.dispatch != "upper" && opt.dispatch != "mid") {
      throw InputError("--dispatch: expected none, lower, upper or mid, got '" + opt.dispatch + "'");
    }
    if (opt.house_file.empty() == (opt.draw_id < 0)) {
      throw InputError("flex: give exactly one of --house FILE and --draw-id ID");
    }
    const HouseParams params = opt.draw_id >= 0 ? drawHouseParams(opt.seed, opt.draw_id) : loadHouseParams(opt.house_file);
    if (!opt.save_house_file.empty()) saveHouseParams(params, opt.save_house_file);
    GeiHouse house(params, loadDayProfiles(opt.data_dir), opt.seed);
    const FlexRange range = house.estimateRange(t_k);
    std::vector<double> ref;
    const bool served = opt.dispatch != "none";
    for (std::size_t j = 0; j < range.lower_kw.size(); ++j) {
      const double lo = range.lower_kw[j], up = range.upper_kw[j];
      ref.push_back(opt.dispatch == "lower" ? lo : opt.dispatch == "upper" ? up : 0.5 * (lo + up));
    }
    const MeterSample m = house.operate(t_k, served, served ? &ref : nullptr);

    nlohmann::json out;
    out["house_id"] = house.params().house_id;
    out["time"] = formatClock(t_k);
    out["dt_s"] = house.config().dt_s;
    out["horizon"] = house.config().horizon;
    out["range"] = {{"lower_kw", range.lower_kw},
                    {"upper_kw", range.upper_kw},
                    {"source", toString(range.source)},
                    {"message", range.message},
                    {"upper_status", toString(range.upper_status)},
                    {"lower_status", toString(range.lower_status)},
                    {"lower_plan", planJson(range.lower_plan)},
                    {"upper_plan", planJson(range.upper_plan)}};
    out["operation"] = {{"mode", m.log.mode},
                        {"dispatch", opt.dispatch},
                        {"dispatch_kw", served ? nlohmann::json(ref) : nlohmann::json()},
                        {"dispatch_status", m.log.dispatch_status},
                        {"source", toString(m.source)},
                        {"status", toString(m.status)},
                        {"plan", planJson(m.plan)}};
    out["meter"] = {{"p_kw", m.p_kw}, {"q_kvar", m.q_kvar}};
    out["iterations"] = m.log.iterations;
    std::ofstream f(opt.out_file);
    if (!f) throw InputError(opt.out_file + ": cannot write the result (--out)");
    f << out.dump(2) << "\n";
    if (!f) throw InputError(opt.out_file + ": write failed (--out)");
    return kExitOk;
  } catch (const InputError& e) {
    std::cerr << "flex: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "flex: " << e.what() << "\n";
    return kExitRuntimeError;
  }
}

void addFlexCommand(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<FlexOptions>();
  CLI::App* cmd = app.add_subcommand("flex", "solve one house step offline: flexibility range and operation plan");
  cmd->add_option("--house", opt->house_file, "house parameter file (JSON)");
  cmd->add_option("--draw-id", opt->draw_id, "draw house ID from --seed instead of --house");
  cmd->add_option("--save-house", opt->save_house_file, "write the house parameters used (JSON)");
  cmd->add_option("--at", opt->at_hhmm, "step time HH:MM")->required();
  cmd->add_option("--out", opt->out_file, "result file (JSON)")->required();
  cmd->add_option("--data", opt->data_dir, "data directory with weather/ and profiles/")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "scenario seed (forecast errors; house draw)")->capture_default_str();
  cmd->add_option("--dispatch", opt->dispatch, "none (unserved) | lower | upper | mid")->capture_default_str();
  cmd->callback([opt, &exit_code]() { exit_code = runFlex(*opt); });
}

}  // namespace gei::house
